//! Which integrator allows a larger mechanical step? The table of `docs/performance.md`
//! ("Larger steps with other integrators"):
//! `cargo run --release --example integrator_study -p epicycle-planetary --features study`.
//!
//! The gearbox alone (the paper's set with its mesh errors, 1200 rpm, 12 N m, from its
//! operating point), ring acceleration over 0.1-1.1 s, against RK4 at an eighth of the
//! 9.77e-6 s step: the error of the mesh line f_m - f_c (281.5 Hz) and the relative RMS
//! difference of the whole signal, for RK4, the Cox-Matthews exponential RK4 with the fast
//! modes exact (`fast_modes`), the same with the full linear part at the current mesh phase
//! (dense, tabulated over one mesh cycle), and the 5-stage exponential RK of stiff order 4
//! of Hochbruck and Ostermann (2005) with the full mean-stiffness linear part (dense).
//! Last, the model itself changed: the same fast modes condensed quasi-statically (their
//! modal accelerations held at zero by a Newton solve at every evaluation), RK4 on the rest.

use epicycle_params::Checked;
use epicycle_planetary::{
    CARRIER, FAST_OMEGA_H, Input, Integrator, Outputs, PlanetaryModel, Ports, Run, THETA,
    linear_part, linearised, normal_modes, operating_point, phi_functions, planet, pos,
    relative_rms_error, simulate,
};
use nalgebra::{DMatrix, DVector};

const DURATION: f64 = 1.1;
const FROM: f64 = 0.1;
const H0: f64 = 1.0 / 102_400.0;
/// Recording interval [s]: a whole number of steps for every step compared.
const DT: f64 = 12.0 * H0;

/// Amplitude of the strongest line within 1 Hz of 281.5 Hz (Hann, 0.05 Hz grid).
fn line(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let w = |i: usize| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n).cos();
    let wsum: f64 = (0..x.len()).map(w).sum();
    (-20..=20)
        .map(|k| {
            let f = 281.5 + 0.05 * k as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (i, v) in x.iter().enumerate() {
                let ph = std::f64::consts::TAU * f * i as f64 * DT;
                re += w(i) * (v - mean) * ph.cos();
                im += w(i) * (v - mean) * ph.sin();
            }
            2.0 * (re * re + im * im).sqrt() / wsum
        })
        .fold(0.0, f64::max)
}

/// A dense exponential integrator with its step's weight matrices (all of the step h;
/// `half` those of h/2).
enum Dense<'a> {
    /// Cox-Matthews ETDRK4; `pick` chooses the linear part of the step from the state.
    CoxMatthews(&'a dyn Fn(&[f64]) -> usize, Vec<DMatrix<f64>>),
    /// Hochbruck-Ostermann's 5-stage method with one linear part.
    HochbruckOstermann(DMatrix<f64>),
}

/// The matrices one step of either method applies, for one linear part `a`.
struct Weights {
    a: DMatrix<f64>,
    e: DMatrix<f64>,
    e_half: DMatrix<f64>,
    /// Cox-Matthews: (h/2) phi_1(A h/2) and the final weights f1, f2, f3 (times h).
    /// Hochbruck-Ostermann: a21, a31, a32, a41, a42, a51, a52, a54, b1, b4, b5 (times h).
    w: Vec<DMatrix<f64>>,
}

impl Weights {
    fn new(a: &DMatrix<f64>, h: f64, cox_matthews: bool) -> Self {
        let [e, p1, p2, p3] = phi_functions(a, h);
        let [e_half, q1, q2, q3] = phi_functions(a, h / 2.0);
        let w = if cox_matthews {
            vec![
                &q1 * (h / 2.0),
                (&p1 - &p2 * 3.0 + &p3 * 4.0) * h,
                (&p2 - &p3 * 2.0) * h,
                (-&p2 + &p3 * 4.0) * h,
            ]
        } else {
            let a52 = &q2 * 0.5 - &p3 + &p2 * 0.25 - &q3 * 0.5;
            let a54 = &q2 * 0.25 - &a52;
            let a51 = &q1 * 0.5 - &a52 * 2.0 - &a54;
            [
                &q1 * 0.5,
                &q1 * 0.5 - &q2,
                q2.clone(),
                &p1 - &p2 * 2.0,
                p2.clone(),
                a51,
                a52,
                a54,
                &p1 - &p2 * 3.0 + &p3 * 4.0,
                -&p2 + &p3 * 4.0,
                &p2 * 4.0 - &p3 * 8.0,
            ]
            .map(|m| m * h)
            .into()
        };
        Self {
            a: a.clone(),
            e,
            e_half,
            w,
        }
    }
}

fn dense_run(m: &PlanetaryModel, x0: &[f64], p: Ports, h: f64, method: &Dense) -> Vec<f64> {
    let len = x0.len();
    let steps = (DURATION / h).round() as usize;
    let every = (DT / h).round() as usize;
    let mut out = Outputs::new(m.planets());
    let mut dx = vec![0.0; len];
    let mut ring = Vec::new();
    let mut x = DVector::from_column_slice(x0);
    let tables: Vec<Weights> = match method {
        Dense::CoxMatthews(_, a) => a.iter().map(|a| Weights::new(a, h, true)).collect(),
        Dense::HochbruckOstermann(a) => vec![Weights::new(a, h, false)],
    };
    for i in 0..steps {
        if i % every == 0 && i as f64 * h >= FROM - 1e-12 {
            m.rhs(x.as_slice(), p, &mut dx, Some(&mut out));
            ring.push(out.ring_acceleration.1);
        }
        let t = match method {
            Dense::CoxMatthews(pick, _) => &tables[pick(x.as_slice())],
            Dense::HochbruckOstermann(_) => &tables[0],
        };
        let (e, e2, w) = (&t.e, &t.e_half, &t.w);
        let nl = |y: &DVector<f64>| -> DVector<f64> {
            let mut d = vec![0.0; len];
            m.rhs(y.as_slice(), p, &mut d, None);
            DVector::from_vec(d) - &t.a * y
        };
        let n1 = nl(&x);
        let ex2 = e2 * &x;
        x = match method {
            Dense::CoxMatthews(..) => {
                let q = &w[0];
                let av = &ex2 + q * &n1;
                let na = nl(&av);
                let bv = &ex2 + q * &na;
                let nb = nl(&bv);
                let cv = e2 * &av + q * (&nb * 2.0 - &n1);
                let nc = nl(&cv);
                e * &x + &w[1] * &n1 + &w[2] * (&na + &nb) * 2.0 + &w[3] * &nc
            }
            Dense::HochbruckOstermann(_) => {
                let [a21, a31, a32, a41, a42, a51, a52, a54, b1, b4, b5] = &w[..] else {
                    unreachable!("eleven weights")
                };
                let u2 = &ex2 + a21 * &n1;
                let n2 = nl(&u2);
                let u3 = &ex2 + a31 * &n1 + a32 * &n2;
                let n3 = nl(&u3);
                let u4 = e * &x + a41 * &n1 + a42 * (&n2 + &n3);
                let n4 = nl(&u4);
                let u5 = &ex2 + a51 * &n1 + a52 * (&n2 + &n3) + a54 * &n4;
                let n5 = nl(&u5);
                e * &x + b1 * &n1 + b4 * &n4 + b5 * &n5
            }
        };
    }
    ring
}

/// RK4 with the fast modes (omega H0 >= FAST_OMEGA_H) condensed: at every evaluation their
/// modal coordinates are solved so that their modal accelerations vanish (Newton on a
/// difference Jacobian), their velocities are zero, and the rest moves on.
fn quasi_static_run(m: &PlanetaryModel, x0: &[f64], p: Ports, h: f64) -> Vec<f64> {
    let (w2, phi, mass) = normal_modes(m);
    let (len, dof) = (m.state_len(), m.dof());
    let fast: Vec<usize> = (0..dof)
        .filter(|&i| w2[i].sqrt() * H0 >= FAST_OMEGA_H)
        .collect();
    let shapes = DMatrix::from_fn(dof, fast.len(), |r, c| phi[(r, fast[c])]);
    let projector = shapes.transpose() * &mass;
    let project = |v: &[f64]| &projector * DVector::from_column_slice(&v[..dof]);
    let add = |x: &mut [f64], eta: &DVector<f64>| {
        let d = &shapes * eta;
        for (x, d) in x.iter_mut().zip(d.iter()) {
            *x += d;
        }
    };
    // Solve the fast coordinates of x in place; dx gets the slow derivative.
    let solve = |x: &mut [f64], dx: &mut [f64]| {
        let mut probe = vec![0.0; len];
        let mut dprobe = vec![0.0; len];
        for _ in 0..12 {
            m.rhs(x, p, dx, None);
            let g = project(&dx[dof..]);
            let scale = g.iter().zip(&fast).map(|(g, &i)| (g / w2[i]).abs());
            if scale.fold(0.0, f64::max) < 1e-16 {
                break;
            }
            let d = 1e-11;
            let jac = DMatrix::from_fn(fast.len(), fast.len(), |_, _| 0.0);
            let mut jac = jac;
            for c in 0..fast.len() {
                probe.copy_from_slice(x);
                let mut e = DVector::zeros(fast.len());
                e[c] = d;
                add(&mut probe, &e);
                m.rhs(&probe, p, &mut dprobe, None);
                jac.set_column(c, &((project(&dprobe[dof..]) - &g) / d));
            }
            let Some(step) = jac.lu().solve(&g) else {
                break;
            };
            add(x, &-step);
        }
        m.rhs(x, p, dx, None);
        // The slow parts of the velocity and of the acceleration.
        let (dq, dv) = dx.split_at_mut(dof);
        for part in [dq, dv] {
            let e = project(part);
            let d = &shapes * e;
            for (v, d) in part.iter_mut().zip(d.iter()) {
                *v -= d;
            }
        }
    };
    let mut x = x0.to_vec();
    let v_fast = project(&x[dof..]);
    add(&mut x[dof..], &-v_fast);
    let steps = (DURATION / h).round() as usize;
    let every = (DT / h).round() as usize;
    let mut k: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; len]);
    let mut y = vec![0.0; len];
    let mut out = Outputs::new(m.planets());
    let mut dx = vec![0.0; len];
    let mut ring = Vec::new();
    for i in 0..steps {
        solve(&mut x, &mut k[0]);
        if i % every == 0 && i as f64 * h >= FROM - 1e-12 {
            m.rhs(&x, p, &mut dx, Some(&mut out));
            ring.push(out.ring_acceleration.1);
        }
        for (s, c) in [(1, 0.5 * h), (2, 0.5 * h), (3, h)] {
            for j in 0..len {
                y[j] = x[j] + c * k[s - 1][j];
            }
            solve(&mut y, &mut k[s]);
        }
        for j in 0..len {
            x[j] += h / 6.0 * (k[0][j] + 2.0 * (k[1][j] + k[2][j]) + k[3][j]);
        }
    }
    ring
}

fn main() {
    let m = PlanetaryModel::from_config(&Checked::default()).expect("default config");
    let ws = 1200.0 / 60.0 * std::f64::consts::TAU;
    let ts = 12.0 / m.set().ratio();
    let p = Ports {
        sun_torque: ts,
        carrier_torque: -12.0,
    };
    let x0 = operating_point(&m, ws, ts).state;
    let driver = |step: f64, integrator| {
        let run = Run {
            input: Input::Torque(ts),
            carrier_torque: -12.0,
            duration: DURATION,
            step,
            every: (DT / step).round() as usize,
            integrator,
        };
        let rec = simulate(&m, &x0, &run);
        let from = rec.time.iter().position(|&t| t >= FROM).unwrap_or(0);
        rec.ring_accel_y[from..].to_vec()
    };
    let reference = driver(H0 / 8.0, Integrator::Rk4);
    let line0 = line(&reference);

    // The full linear part: mean stiffness, and at 64 phases of one mesh cycle.
    let lin = linearised(&m);
    let len = m.state_len();
    let mean = linear_part(&lin, &vec![0.0; len]);
    let mut phased = lin.clone();
    phased.sun_mesh.stiffness = m.sun_mesh.stiffness.clone();
    phased.ring_mesh.stiffness = m.ring_mesh.stiffness.clone();
    let rigid = m.rigid_rotation(ws);
    let dof = m.dof();
    let phase = |x: &[f64]| m.mesh_positions(x, 0).0.rem_euclid(1.0);
    // One mesh cycle: the planet turns one tooth relative to the carrier.
    let (tc, tp) = (pos(CARRIER, THETA), pos(planet(0), THETA));
    let rel = (rigid[dof + tp] - rigid[dof + tc]).abs();
    let cycle = std::f64::consts::TAU / (m.set().planet.teeth as f64 * rel);
    const PHASES: usize = 64;
    let mut phase0 = 0.0;
    let tables: Vec<DMatrix<f64>> = (0..PHASES)
        .map(|i| {
            let t = cycle * i as f64 / PHASES as f64;
            let mut xi = vec![0.0; m.state_len()];
            for c in 0..dof {
                xi[c] = rigid[dof + c] * t;
            }
            if i == 0 {
                phase0 = phase(&xi);
            }
            linear_part(&phased, &xi)
        })
        .collect();
    let pick =
        |x: &[f64]| ((phase(x) - phase0).rem_euclid(1.0) * PHASES as f64).round() as usize % PHASES;

    println!(
        "mesh line f_m - f_c: {line0:.6} m/s^2 (RK4 at {:.3e} s)",
        H0 / 8.0
    );
    println!(
        "{:<46} {:>10} {:>10} {:>10}",
        "integrator", "step [s]", "line", "whole"
    );
    for k in [0.5, 1.0, 2.0, 3.0] {
        let h = k * H0;
        let runs: [(&str, Vec<f64>); 4] = [
            ("RK4", driver(h, Integrator::Rk4)),
            (
                "Cox-Matthews, fast modes exact",
                driver(h, Integrator::Exponential),
            ),
            (
                "Cox-Matthews, linear part at the mesh phase",
                dense_run(&m, &x0, p, h, &Dense::CoxMatthews(&pick, tables.clone())),
            ),
            (
                "Hochbruck-Ostermann 5-stage, mean stiffness",
                dense_run(&m, &x0, p, h, &Dense::HochbruckOstermann(mean.clone())),
            ),
        ];
        for (name, ring) in runs {
            let e = 100.0 * (line(&ring) / line0 - 1.0);
            println!(
                "{name:<46} {h:>10.3e} {e:>+9.3}% {:>10.2e}",
                relative_rms_error(&ring, &reference)
            );
        }
    }
    for k in [2.0, 4.0] {
        let h = k * H0;
        let ring = quasi_static_run(&m, &x0, p, h);
        let e = 100.0 * (line(&ring) / line0 - 1.0);
        let name = "fast modes condensed (another model)";
        println!(
            "{name:<46} {h:>10.3e} {e:>+9.3}% {:>10.2e}",
            relative_rms_error(&ring, &reference)
        );
    }
}
