//! Behaviour of the planetary model: kinematics, load sharing, energy, spectrum, refusals.

use epicycle_params::{BearingModel, Config, StiffnessModel};
use epicycle_planetary::driver::{Input, Integrator, Run, rigid_rotation, simulate};
use epicycle_planetary::state::{CARRIER, SUN, THETA, pos};
use epicycle_planetary::{PlanetaryModel, Ports};

/// The paper's gearbox with constant (mean) mesh stiffness, no errors and no gravity.
fn clean_config() -> Config {
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Mean;
    c.supports.gravity_m_per_s2 = 0.0;
    for e in [
        &mut c.mesh_error.sun_planet_mesh_um,
        &mut c.mesh_error.ring_planet_mesh_um,
        &mut c.mesh_error.planet_runout_um,
        &mut c.mesh_error.sun_runout_um,
        &mut c.mesh_error.ring_runout_um,
    ] {
        *e = 0.0;
    }
    c
}

/// Counts allocations made on the thread that set `COUNTING`.
struct CountingAlloc;

static ALLOCATIONS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

#[test]
fn rhs_does_not_allocate_and_has_the_state_length() {
    let m = PlanetaryModel::from_config(&Config::default()).unwrap();
    assert_eq!(m.state_len(), 36);
    let x = rigid_rotation(&m, 50.0);
    let mut dx = vec![0.0; 36];
    let mut out = epicycle_planetary::Outputs::new(3);
    COUNTING.with(|c| c.set(true));
    for _ in 0..100 {
        m.rhs(&x, Ports::default(), &mut dx, None);
        m.rhs(&x, Ports::default(), &mut dx, Some(&mut out));
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(
        ALLOCATIONS.load(std::sync::atomic::Ordering::SeqCst),
        0,
        "the right-hand side allocated"
    );
    assert!(dx.iter().all(|v| v.is_finite()));
}

#[test]
fn stiff_meshes_with_fixed_ring_give_ratio_one_plus_zr_over_zs() {
    let mut c = clean_config();
    c.mesh.sun_planet_stiffness_n_per_m = Some(2e10);
    c.mesh.ring_planet_stiffness_n_per_m = Some(2e10);
    c.supports.ring.ku_n_per_m = 2e10;
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x0 = rigid_rotation(&m, 0.0);
    // Spin up from rest with a torque on the sun against a small load.
    let run = Run {
        input: Input::Torque(2.0),
        carrier_torque: -1.0,
        duration: 0.05,
        step: 2e-6,
        every: 1000,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let last = rec.time.len() - 1;
    let ratio = rec.sun_speed[last] / rec.carrier_speed[last];
    let expected = 1.0 + 88.0 / 17.0;
    assert!(
        (ratio / expected - 1.0).abs() < 1e-3,
        "ratio {ratio} vs {expected}"
    );
    assert!(rec.sun_speed[last] > 1.0, "the set did turn");
}

#[test]
fn static_load_sharing_is_equal() {
    let c = clean_config();
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x0 = rigid_rotation(&m, 0.0);
    let ts = 10.0;
    let ratio = 1.0 + 88.0 / 17.0;
    let run = Run {
        input: Input::Torque(ts),
        carrier_torque: -ts * ratio,
        duration: 0.3,
        step: 5e-6,
        every: 100,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let expected = ts / (3.0 * m.rb.0);
    let tail = rec.time.len() * 2 / 3;
    for p in 0..3 {
        let f: f64 =
            rec.sun_mesh_force[p][tail..].iter().sum::<f64>() / (rec.time.len() - tail) as f64;
        assert!(
            (f / expected - 1.0).abs() < 2e-3,
            "planet {p}: sun mesh force {f} vs {expected}"
        );
        let fr: f64 =
            rec.ring_mesh_force[p][tail..].iter().sum::<f64>() / (rec.time.len() - tail) as f64;
        assert!(
            (fr / expected - 1.0).abs() < 2e-3,
            "planet {p}: ring mesh force {fr} vs {expected}"
        );
    }
}

#[test]
fn free_vibration_conserves_energy_without_damping() {
    let mut c = clean_config();
    c.mesh.damping_ratio = 0.0;
    c.gear.backlash_um = 0.0;
    for s in [
        &mut c.supports.sun,
        &mut c.supports.ring,
        &mut c.supports.carrier,
        &mut c.supports.planet,
    ] {
        s.damping_ratio = 0.0;
    }
    c.sun_bearing.damping_n_s_per_m = 0.0;
    c.sun_bearing.model = BearingModel::None;
    c.supports.sun.kx_n_per_m = 1e8;
    c.supports.sun.ky_n_per_m = 1e8;
    let m = PlanetaryModel::from_config(&c).unwrap();
    let mut x0 = rigid_rotation(&m, 80.0);
    // Perturb every coordinate a little: a free vibration about the rigid rotation.
    let dof = m.dof();
    for (i, v) in x0.iter_mut().enumerate().take(dof) {
        *v += 1e-6 * (((i * 7919) % 13) as f64 - 6.0) / 6.0 * if i % 3 == 2 { 1e1 } else { 1.0 };
    }
    for i in 0..dof {
        x0[dof + i] += 1e-3 * (((i * 104729) % 11) as f64 - 5.0) / 5.0;
    }
    let e_rigid = m.kinetic_energy(&rigid_rotation(&m, 80.0));
    let run = Run {
        input: Input::Torque(0.0),
        carrier_torque: 0.0,
        duration: 0.05,
        step: 1e-6,
        every: 500,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let e0 = rec.energy[0];
    let vib = (e0 - e_rigid).abs();
    assert!(vib > 0.0);
    let drift = rec
        .energy
        .iter()
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    assert!(
        drift < 1e-5 * e0 && drift < 1e-3 * vib,
        "energy drift {drift:e} J (total {e0:e}, vibration {vib:e})"
    );
    // It is a real vibration with rotating-frame effects: the carrier turned a lot.
    assert!(rec.carrier_speed[0] > 10.0);
}

/// The strongest line of a Hann-windowed DFT on a grid of `df` Hz in [lo, hi] Hz: its
/// frequency [Hz] and amplitude (the amplitude of the sine it stands for).
fn strongest_line(sig: &[f64], fs: f64, lo: f64, hi: f64, df: f64) -> (f64, f64) {
    let n = sig.len() as f64;
    let mean = sig.iter().sum::<f64>() / n;
    let w = |i: usize| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / n).cos();
    let wsum: f64 = (0..sig.len()).map(w).sum();
    let steps = ((hi - lo) / df).round() as usize;
    (0..=steps)
        .map(|k| {
            let f = lo + df * k as f64;
            let (mut re, mut im) = (0.0, 0.0);
            for (i, y) in sig.iter().enumerate() {
                let ph = std::f64::consts::TAU * f * i as f64 / fs;
                re += w(i) * (y - mean) * ph.cos();
                im += w(i) * (y - mean) * ph.sin();
            }
            (f, 2.0 * (re * re + im * im).sqrt() / wsum)
        })
        .fold(
            (0.0, 0.0),
            |best, line| if line.1 > best.1 { line } else { best },
        )
}

#[test]
fn ring_vibration_peaks_at_the_mesh_frequency() {
    // The paper's gearbox at 600 rpm and 12 N m, with its default mesh errors.
    let c = Config::default();
    let m = PlanetaryModel::from_config(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let x0 = rigid_rotation(&m, ws);
    let (h, every) = (1e-5, 2);
    let run = Run {
        input: Input::Speed {
            speed: ws,
            stiffness: 2e4,
            damping: 5.0,
        },
        carrier_torque: -12.0,
        duration: 1.2,
        step: h,
        every,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let start = rec.time.iter().position(|t| *t >= 0.2).unwrap();
    let fs = 1.0 / (h * every as f64);
    let fm = 10.0 * 17.0 * 88.0 / 105.0;
    let fc = 10.0 * 17.0 / 105.0;
    // In the carrier frame the ring is excited at the mesh frequency itself.
    let f_rot = strongest_line(&rec.ring_accel_carrier_y[start..], fs, 50.0, 1000.0, 0.25).0;
    assert!(
        (f_rot - fm).abs() < 0.5,
        "carrier frame: strongest line at {f_rot} Hz, fm = {fm} Hz"
    );
    // A fixed sensor sees the planets pass: with sequentially phased planets the line
    // appears at the multiple of N f_c nearest to f_m = z_r f_c (McFadden and Smith 1985),
    // here 87 f_c = f_m - f_c.
    let f_fix = strongest_line(&rec.ring_accel_y[start..], fs, 50.0, 1000.0, 0.25).0;
    let expected = (fm / (3.0 * fc)).round() * 3.0 * fc;
    assert!(
        (f_fix - expected).abs() < 0.5,
        "fixed frame: strongest line at {f_fix} Hz, expected {expected} Hz"
    );
    assert!((f_fix - fm).abs() < 2.0 * fc);
}

#[test]
fn bad_configurations_are_refused_with_the_field_named() {
    let mut c = Config::default();
    c.gear.planet.mass_kg = 0.0;
    assert_eq!(
        PlanetaryModel::from_config(&c).unwrap_err().field().path,
        "gear.planet.mass_kg"
    );
    let mut c = Config::default();
    c.supports.planet.kx_n_per_m = -1.0;
    assert_eq!(
        PlanetaryModel::from_config(&c).unwrap_err().field().path,
        "supports.planet.kx_n_per_m"
    );
    let mut c = Config::default();
    c.planets.count = 5;
    let e = PlanetaryModel::from_config(&c).unwrap_err();
    assert_eq!(e.field().path, "planets.count");
    assert!(e.field().rule.contains("overlap"));
}

#[test]
fn carrier_inertia_includes_the_planets() {
    // A torque on the rigidly turning set accelerates it as J_c + N (m_p r_c^2 + J_p) + ...
    // (reflected to the carrier): check the carrier alone against the closed form with
    // the sun and ring made very light.
    let mut c = clean_config();
    c.gear.sun.inertia_kg_m2 = 1e-9;
    c.gear.ring.inertia_kg_m2 = 1.0; // held by its torsional support
    c.gear.planet.inertia_kg_m2 = 1e-9;
    c.mesh.sun_planet_stiffness_n_per_m = Some(1e6);
    c.mesh.ring_planet_stiffness_n_per_m = Some(1e6);
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x = rigid_rotation(&m, 0.0);
    let mut dx = vec![0.0; m.state_len()];
    m.rhs(
        &x,
        Ports {
            sun_torque: 0.0,
            carrier_torque: 1.0,
        },
        &mut dx,
        None,
    );
    let dof = m.dof();
    let wdot = dx[dof + pos(CARRIER, THETA)];
    // At rest and undeflected, the planets do not yet push on the carrier: only J_c moves.
    assert!((wdot * m.inertia[CARRIER] - 1.0).abs() < 1e-9, "{wdot}");
    let _ = SUN;
}

mod modal {
    use epicycle_params::{BearingModel, Config, load_str};
    use epicycle_planetary::PlanetaryModel;
    use epicycle_planetary::modal::{ModeKind, campbell, frequencies_at_speed, modes};

    /// A standard set z_s = 40, z_p = 20, z_r = 80 (m = 2, a = 60 mm) that assembles with
    /// 3, 4 and 5 equally spaced planets, on isotropic linear supports as in Lin and Parker.
    fn lin_parker_like(n: u32) -> PlanetaryModel {
        let mut c: Config = load_str(
            &format!(
                "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 40\n[gear.planet]\nteeth = 20\nprofile_shift = 0.0\n[gear.ring]\nteeth = 80\n[planets]\ncount = {n}\n[mesh]\nsun_planet_stiffness_n_per_m = 5.0e8\nring_planet_stiffness_n_per_m = 5.0e8\n"
            ),
            "lp.toml",
        )
        .unwrap();
        c.sun_bearing.model = BearingModel::None;
        c.supports.gravity_m_per_s2 = 0.0;
        c.supports.sun.kx_n_per_m = 1e8;
        c.supports.sun.ky_n_per_m = 1e8;
        c.supports.sun.ku_n_per_m = 1e8;
        c.supports.carrier.ku_n_per_m = 1e8;
        PlanetaryModel::from_config(&c).unwrap()
    }

    #[test]
    fn modal_structure_of_lin_and_parker_for_3_4_5_planets() {
        for n in [3usize, 4, 5] {
            let m = lin_parker_like(n as u32);
            let a = modes(&m);
            assert_eq!(a.modes.len(), 3 * (n + 3), "N = {n}");
            let count = |k: ModeKind| a.modes.iter().filter(|m| m.kind == k).count();
            assert_eq!(
                count(ModeKind::Mixed),
                0,
                "N = {n}: {:?}",
                a.modes
                    .iter()
                    .map(|m| (m.frequency_hz, m.kind))
                    .collect::<Vec<_>>()
            );
            assert_eq!(count(ModeKind::RigidBody), 0);
            assert_eq!(count(ModeKind::Rotational), 6, "N = {n}");
            assert_eq!(count(ModeKind::Translational), 12, "N = {n}");
            assert_eq!(count(ModeKind::Planet), 3 * (n - 3), "N = {n}");
            for mode in &a.modes {
                let expected = match mode.kind {
                    ModeKind::Rotational => 1,
                    ModeKind::Translational => 2,
                    ModeKind::Planet => n - 3,
                    _ => unreachable!(),
                };
                assert_eq!(
                    mode.multiplicity, expected,
                    "N = {n}, {} Hz {:?}",
                    mode.frequency_hz, mode.kind
                );
                // Central members: translation only in translational modes, rotation only in rotational ones.
                let s = &mode.shape;
                let norm = s.iter().map(|v| v * v).sum::<f64>().sqrt();
                let trans = (0..3)
                    .map(|b| s[3 * b].hypot(s[3 * b + 1]))
                    .fold(0.0, f64::max)
                    / norm;
                let rot = (0..3).map(|b| s[3 * b + 2].abs()).fold(0.0, f64::max) / norm;
                match mode.kind {
                    ModeKind::Rotational => assert!(trans < 1e-5),
                    ModeKind::Translational => assert!(rot < 1e-5),
                    ModeKind::Planet => assert!(trans < 1e-5 && rot < 1e-5),
                    _ => {}
                }
            }
        }
    }

    #[test]
    fn free_train_has_one_rigid_body_mode() {
        let m = PlanetaryModel::from_config(&Config::default()).unwrap();
        let a = modes(&m);
        assert_eq!(a.modes.len(), 18);
        assert_eq!(
            a.modes
                .iter()
                .filter(|m| m.kind == ModeKind::RigidBody)
                .count(),
            1
        );
        assert!(a.modes[1].frequency_hz > 10.0);
    }

    #[test]
    fn gyroscopic_frequencies_reduce_to_the_static_ones_at_zero_speed() {
        let m = lin_parker_like(3);
        let f0: Vec<f64> = modes(&m).modes.iter().map(|m| m.frequency_hz).collect();
        let fz = frequencies_at_speed(&m, 0.0);
        assert_eq!(fz.len(), f0.len());
        for (a, b) in f0.iter().zip(&fz) {
            assert!((a - b).abs() < 1e-4 * a.max(1.0), "{a} vs {b}");
        }
        // At speed the translational pairs split (gyroscopic coupling).
        let fs = frequencies_at_speed(&m, 150.0);
        let split = f0
            .iter()
            .zip(&fs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(split > 1e-3, "no speed effect: {split}");
        let c = campbell(&m, &[0.0, 1500.0], 3);
        assert_eq!(c.mesh_harmonics_hz[1].len(), 3);
        assert!((c.mesh_harmonics_hz[1][0] - 25.0 * 40.0 * 80.0 / 120.0).abs() < 1e-9);
    }
}

#[test]
fn operating_point_search_does_not_run_away_when_errors_open_the_meshes() {
    // 20 um planet runouts at different phases, against a static mesh deflection of about
    // 0.1 um at this load: full Newton steps with the all-in-contact Jacobian ran away and
    // overflowed (the run then stopped at t = 0 as diverged).
    let mut c = Config::default();
    c.mesh_error.planet_runout_um = 20.0;
    c.mesh_error.planet_runout_phase_deg = vec![0.0, 120.0, 240.0];
    let m = PlanetaryModel::from_config(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let op = epicycle_planetary::operating_point::operating_point(&m, ws, 2.0);
    assert!(op.state.iter().all(|v| v.is_finite()));
    // No worse than the rigid rotation it starts from.
    let start = epicycle_planetary::driver::rigid_rotation(&m, ws);
    let ports = Ports {
        sun_torque: 2.0,
        carrier_torque: -2.0 * m.set.ratio(),
    };
    let force = |x: &[f64]| {
        let mut dx = vec![0.0; m.state_len()];
        m.rhs(x, ports, &mut dx, None);
        let dof = m.dof();
        (0..dof)
            .filter(|&i| i != pos(CARRIER, THETA))
            .map(|i| {
                let inertia = if i % 3 == THETA {
                    m.inertia[i / 3]
                } else {
                    m.mass[i / 3]
                };
                (dx[dof + i] * inertia).abs()
            })
            .fold(0.0, f64::max)
    };
    assert!(
        op.residual.is_finite() && op.residual <= force(&start),
        "{}",
        op.residual
    );
}

#[test]
fn operating_point_converges_where_mesh_errors_open_the_meshes() {
    // The default 1 um runouts at a light load (0.5 N m on the sun, 600 rpm) open meshes:
    // the all-in-contact quasi-Newton iteration stalled at 12 N; the Newton steps on the
    // residual's own Jacobian that follow it converge. So do 20 um runouts at per-planet
    // phases (from 10^2 N).
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let mut big = Config::default();
    big.mesh_error.planet_runout_um = 20.0;
    big.mesh_error.planet_runout_phase_deg = vec![0.0, 120.0, 240.0];
    for (c, ts) in [(Config::default(), 0.5), (big, 2.0)] {
        let m = PlanetaryModel::from_config(&c).unwrap();
        let op = epicycle_planetary::operating_point::operating_point(&m, ws, ts);
        let tolerance = 1e-9 * (1.0 + ts * 1e3);
        assert!(
            op.residual < tolerance,
            "{ts} N m: residual {} N after {} steps",
            op.residual,
            op.iterations
        );
    }
}

#[test]
fn operating_point_is_static() {
    // From the operating point, a constant-torque run stays put: no transient. (Mesh errors
    // off: at this light load a 1 um runout moves the load sharing by several per cent.)
    let mut c = clean_config();
    c.supports.gravity_m_per_s2 = 9.81;
    let m = PlanetaryModel::from_config(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let op = epicycle_planetary::operating_point::operating_point(&m, ws, 2.0);
    assert!(op.residual < 1e-5, "residual {} N", op.residual);
    let mut dx = vec![0.0; m.state_len()];
    m.rhs(
        &op.state,
        Ports {
            sun_torque: 2.0,
            carrier_torque: -2.0 * m.set.ratio(),
        },
        &mut dx,
        None,
    );
    let dof = m.dof();
    let worst = dx[dof..]
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != pos(CARRIER, THETA))
        .map(|(_, a)| a.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "accelerations {worst}");
    // Each sun mesh carries its share of the torque.
    let mut out = epicycle_planetary::Outputs::new(3);
    m.rhs(&op.state, Ports::default(), &mut dx, Some(&mut out));
    let share = 2.0 / (3.0 * m.rb.0);
    for f in &out.sun_mesh_force {
        assert!((f / share - 1.0).abs() < 0.05, "{f} vs {share}");
    }
}

/// The right-hand side as it was before it was restructured for speed, kept verbatim (on
/// the model's public fields, with its own copies of the table-based sine and cosine, the
/// stiffness-table interpolation and the Hertz bearing) so that every later change of
/// `PlanetaryModel::rhs` can be checked against it to rounding.
mod reference {
    use epicycle_gear::fourier::Interpolation;
    use epicycle_gear::{MeshStiffnessModel, PeriodicTable};
    use epicycle_planetary::model::{Outputs, PlanetaryModel, Ports};
    use epicycle_planetary::state::{CARRIER, RING, SUN, THETA};
    use epicycle_planetary::{BearingForce, HertzBearing};
    use std::f64::consts::TAU;

    const N: usize = 256;

    fn floor(x: f64) -> f64 {
        let t = x as i64 as f64;
        if t > x { t - 1.0 } else { t }
    }

    /// The 256-node table sine and cosine of `epicycle_gear::trig`.
    pub struct Trig {
        table: Vec<(f64, f64)>,
    }

    impl Trig {
        pub fn new() -> Self {
            Self {
                table: (0..N)
                    .map(|k| (TAU * k as f64 / N as f64).sin_cos())
                    .collect(),
            }
        }

        fn sin_cos_cycles(&self, cycles: f64) -> (f64, f64) {
            let x = cycles * N as f64;
            let k = floor(x + 0.5);
            let d = (x - k) * (TAU / N as f64);
            let (sa, ca) = self.table[(k as i64 as usize) & (N - 1)];
            let d2 = d * d;
            let sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
            let cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
            (sa * cd + ca * sd, ca * cd - sa * sd)
        }

        fn sin_cos(&self, angle: f64) -> (f64, f64) {
            self.sin_cos_cycles(angle * (1.0 / TAU))
        }
    }

    /// `PeriodicTable::eval` on a copy of the table's padded data.
    struct Table {
        data: Vec<f64>,
        n: usize,
        interpolation: Interpolation,
    }

    impl Table {
        fn new(t: &PeriodicTable) -> Self {
            let v = t.values();
            let n = v.len();
            let mut data = vec![v[n - 1]];
            data.extend_from_slice(v);
            data.push(v[0]);
            data.push(v[1]);
            Self {
                data,
                n,
                interpolation: t.interpolation(),
            }
        }

        fn eval(&self, tau: f64) -> f64 {
            let x = (tau - floor(tau)) * self.n as f64;
            let i = (x as usize).min(self.n - 1);
            let t = x - i as f64;
            let d = &self.data[i..i + 4];
            match self.interpolation {
                Interpolation::Linear => d[1] + t * (d[2] - d[1]),
                Interpolation::Cubic => {
                    let (p0, p1, p2, p3) = (d[0], d[1], d[2], d[3]);
                    let a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
                    let b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
                    let c = 0.5 * (p2 - p0);
                    ((a * t + b) * t + c) * t + p1
                }
            }
        }
    }

    /// `HertzBearing::force_at`, with the ball offsets rebuilt from the ball count.
    struct Bearing {
        offsets: Vec<(f64, f64)>,
        contact_stiffness: f64,
        clearance: f64,
        damping: f64,
        cage_ratio: f64,
    }

    impl Bearing {
        fn new(b: &HertzBearing) -> Self {
            let step = TAU / b.balls as f64;
            Self {
                offsets: (0..b.balls)
                    .map(|i| (step * i as f64).sin_cos())
                    .map(|(s, c)| (c, s))
                    .collect(),
                contact_stiffness: b.contact_stiffness,
                clearance: b.clearance,
                damping: b.damping,
                cage_ratio: b.cage_ratio,
            }
        }

        fn force_at(&self, x: f64, y: f64, vx: f64, vy: f64, cage: (f64, f64)) -> BearingForce {
            let (sc, cc) = cage;
            let mut out = BearingForce::default();
            for &(co, so) in &self.offsets {
                let c = cc * co - sc * so;
                let s = sc * co + cc * so;
                let d = x * c + y * s - self.clearance;
                if d > 0.0 {
                    let r = d.sqrt();
                    let f = self.contact_stiffness * d * r;
                    let k = 1.5 * self.contact_stiffness * r;
                    out.fx -= f * c;
                    out.fy -= f * s;
                    out.kx += k * c * c;
                    out.ky += k * s * s;
                    out.loaded += 1;
                }
            }
            out.fx -= self.damping * vx;
            out.fy -= self.damping * vy;
            out
        }
    }

    fn contact(delta: f64, rate: f64, k: f64, c: f64, backlash: f64) -> f64 {
        if delta > 0.0 {
            k * delta + c * rate
        } else if delta < -backlash {
            k * (delta + backlash) + c * rate
        } else {
            0.0
        }
    }

    fn nominal(m: &PlanetaryModel, b: usize) -> (f64, f64) {
        if b >= 3 {
            m.planet[b - 3].center
        } else {
            (0.0, 0.0)
        }
    }

    /// What the reference needs besides the model's public fields.
    pub struct Reference {
        trig: Trig,
        sun_k: Table,
        ring_k: Table,
        bearing: Option<Bearing>,
    }

    impl Reference {
        pub fn new(m: &PlanetaryModel) -> Self {
            let table = |k: &MeshStiffnessModel| Table::new(&k.table);
            Self {
                trig: Trig::new(),
                sun_k: table(&m.sun_mesh.stiffness),
                ring_k: table(&m.ring_mesh.stiffness),
                bearing: m.sun_bearing.as_ref().map(Bearing::new),
            }
        }

        /// `PlanetaryModel::rhs` as it was.
        pub fn rhs(
            &self,
            m: &PlanetaryModel,
            x: &[f64],
            ports: Ports,
            dx: &mut [f64],
            mut out: Option<&mut Outputs>,
        ) {
            let nb = m.planets + 3;
            let dof = 3 * nb;
            assert!(x.len() == 2 * dof && dx.len() == 2 * dof && m.planet.len() == m.planets);
            let (q, v) = x.split_at(dof);
            let (dq, dv) = dx.split_at_mut(dof);
            dq.copy_from_slice(v);
            dv.fill(0.0);
            let tc = q[3 * CARRIER + THETA];
            let w = v[3 * CARRIER + THETA];
            let trig = &self.trig;
            let (sc, cc) = trig.sin_cos(tc);
            let (rbs, rbp, rbr) = m.rb;
            let zp_cycles = m.set.planet.teeth as f64 * (1.0 / TAU);

            let sun_rel = q[3 * SUN + THETA] - tc;
            let ring_rel = q[3 * RING + THETA] - tc;
            let sun_rel_rate = v[3 * SUN + THETA] - w;
            let ring_rel_rate = v[3 * RING + THETA] - w;
            let (ss, cs) = trig.sin_cos(sun_rel);
            let (sr, cr) = trig.sin_cos(ring_rel);
            let e = &m.errors;

            let mut central = [0.0f64; 9];
            for (n, pg) in m.planet.iter().enumerate() {
                let p = 3 + n;
                let (xp, yp, tp) = (q[3 * p], q[3 * p + 1], q[3 * p + 2]);
                let (vxp, vyp, vtp) = (v[3 * p], v[3 * p + 1], v[3 * p + 2]);
                let rel = tp - tc;
                let rel_rate = vtp - w;
                let tau_s = pg.sun_phase0 - zp_cycles * rel;
                let tau_r = tau_s + m.ring_sun_phase;
                let tau_rate = -zp_cycles * rel_rate;
                let (spn, cpn) = trig.sin_cos(rel);
                let (sms, cms) = trig.sin_cos_cycles(tau_s);
                let (sg, cg) = m.ring_sun_rotation;
                let (smr, cmr) = (sms * cg + cms * sg, cms * cg - sms * sg);

                let err_s = e.sun_mesh.at(sms, cms)
                    + e.planet_sun[n].at(spn, cpn)
                    + e.sun_runout[n].at(ss, cs);
                let err_s_rate = e.sun_mesh.rate(sms, cms, TAU * tau_rate)
                    + e.planet_sun[n].rate(spn, cpn, rel_rate)
                    + e.sun_runout[n].rate(ss, cs, sun_rel_rate);
                let (nx, ny) = pg.n_sun;
                let d_s =
                    (q[3 * SUN] - xp) * nx + (q[3 * SUN + 1] - yp) * ny + rbs * sun_rel + rbp * rel
                        - err_s;
                let dd_s = (v[3 * SUN] - vxp) * nx
                    + (v[3 * SUN + 1] - vyp) * ny
                    + rbs * sun_rel_rate
                    + rbp * rel_rate
                    - err_s_rate;
                let k_s = self.sun_k.eval(tau_s);
                let f_s = contact(d_s, dd_s, k_s, m.sun_mesh.damping, m.backlash);
                central[3 * SUN] -= f_s * nx;
                central[3 * SUN + 1] -= f_s * ny;
                central[3 * SUN + THETA] -= f_s * rbs;
                dv[3 * p] += f_s * nx;
                dv[3 * p + 1] += f_s * ny;
                dv[3 * p + THETA] -= f_s * rbp;
                central[3 * CARRIER + THETA] += f_s * (rbs + rbp);

                let err_r = e.ring_mesh.at(smr, cmr)
                    + e.planet_ring[n].at(spn, cpn)
                    + e.ring_runout[n].at(sr, cr);
                let err_r_rate = e.ring_mesh.rate(smr, cmr, TAU * tau_rate)
                    + e.planet_ring[n].rate(spn, cpn, rel_rate)
                    + e.ring_runout[n].rate(sr, cr, ring_rel_rate);
                let (mx, my) = pg.n_ring;
                let d_r = (xp - q[3 * RING]) * mx + (yp - q[3 * RING + 1]) * my + rbr * ring_rel
                    - rbp * rel
                    - err_r;
                let dd_r =
                    (vxp - v[3 * RING]) * mx + (vyp - v[3 * RING + 1]) * my + rbr * ring_rel_rate
                        - rbp * rel_rate
                        - err_r_rate;
                let k_r = self.ring_k.eval(tau_r);
                let f_r = contact(d_r, dd_r, k_r, m.ring_mesh.damping, m.backlash);
                dv[3 * p] -= f_r * mx;
                dv[3 * p + 1] -= f_r * my;
                dv[3 * p + THETA] += f_r * rbp;
                central[3 * RING] += f_r * mx;
                central[3 * RING + 1] += f_r * my;
                central[3 * RING + THETA] -= f_r * rbr;
                central[3 * CARRIER + THETA] += f_r * (rbr - rbp);

                let pb = &m.planet_bearing;
                let fx = -pb.kx * (xp - q[3 * CARRIER]) - pb.cx * (vxp - v[3 * CARRIER]);
                let fy = -pb.ky * (yp - q[3 * CARRIER + 1]) - pb.cy * (vyp - v[3 * CARRIER + 1]);
                dv[3 * p] += fx;
                dv[3 * p + 1] += fy;
                central[3 * CARRIER] -= fx;
                central[3 * CARRIER + 1] -= fy;

                if let Some(o) = out.as_deref_mut() {
                    o.sun_mesh_force[n] = f_s;
                    o.ring_mesh_force[n] = f_r;
                    o.sun_mesh_stiffness[n] = k_s;
                    o.ring_mesh_stiffness[n] = k_r;
                    o.sun_mesh_deflection[n] = d_s;
                    o.ring_mesh_deflection[n] = d_r;
                }
            }

            dv[..9].copy_from_slice(&central);

            let to_rot = |fx: f64, fy: f64| (cc * fx + sc * fy, -sc * fx + cc * fy);
            for b in [CARRIER, RING, SUN] {
                let s = &m.support[b];
                let (xb, yb) = (q[3 * b], q[3 * b + 1]);
                let (vx, vy) = (v[3 * b] - w * yb, v[3 * b + 1] + w * xb);
                let (dxf, dyf) = (cc * xb - sc * yb, sc * xb + cc * yb);
                let (vxf, vyf) = (cc * vx - sc * vy, sc * vx + cc * vy);
                let mut fx = -s.kx * dxf - s.cx * vxf;
                let mut fy = -s.ky * dyf - s.cy * vyf - m.mass[b] * m.gravity;
                if b == SUN {
                    if let Some(bearing) = &self.bearing {
                        let cage = trig.sin_cos(bearing.cage_ratio * q[3 * SUN + THETA]);
                        let bf = bearing.force_at(dxf, dyf, vxf, vyf, cage);
                        fx += bf.fx;
                        fy += bf.fy;
                        if let Some(o) = out.as_deref_mut() {
                            o.bearing = bf;
                        }
                    }
                    if let Some(o) = out.as_deref_mut() {
                        o.sun_displacement = (dxf, dyf);
                    }
                }
                let (qx, qy) = to_rot(fx, fy);
                dv[3 * b] += qx;
                dv[3 * b + 1] += qy;
                dv[3 * CARRIER + THETA] += xb * qy - yb * qx;
                let th = q[3 * b + THETA];
                dv[3 * b + THETA] -= s.kt * th + s.ct * v[3 * b + THETA];
            }
            if m.gravity != 0.0 {
                let (gx, gy) = to_rot(0.0, -m.mass[3] * m.gravity);
                for (n, pg) in m.planet.iter().enumerate() {
                    let p = 3 + n;
                    dv[3 * p] += gx;
                    dv[3 * p + 1] += gy;
                    let (xx, yy) = (pg.center.0 + q[3 * p], pg.center.1 + q[3 * p + 1]);
                    dv[3 * CARRIER + THETA] += xx * gy - yy * gx;
                }
            }
            dv[3 * SUN + THETA] += ports.sun_torque;
            dv[3 * CARRIER + THETA] += ports.carrier_torque;

            let mut moment = 0.0;
            for b in 0..nb {
                let (x0, y0) = nominal(m, b);
                moment += (x0 + q[3 * b]) * dv[3 * b + 1] - (y0 + q[3 * b + 1]) * dv[3 * b];
            }
            let wdot = (dv[3 * CARRIER + THETA] - moment) / m.inertia[CARRIER];
            if let Some(o) = out {
                let (ax, ay) = (dv[3 * RING] / m.mass[RING], dv[3 * RING + 1] / m.mass[RING]);
                o.ring_acceleration = (cc * ax - sc * ay, sc * ax + cc * ay);
                o.ring_acceleration_carrier = (ax, ay);
            }
            for b in 0..nb {
                let (x0, y0) = nominal(m, b);
                let (xx, yy) = (x0 + q[3 * b], y0 + q[3 * b + 1]);
                // The model keeps 1 / mass and 1 / inertia, computed as here.
                let inv_m = 1.0 / m.mass[b];
                let (vx, vy) = (v[3 * b], v[3 * b + 1]);
                dv[3 * b] = dv[3 * b] * inv_m + 2.0 * w * vy + w * w * xx + wdot * yy;
                dv[3 * b + 1] = dv[3 * b + 1] * inv_m - 2.0 * w * vx + w * w * yy - wdot * xx;
                dv[3 * b + THETA] *= 1.0 / m.inertia[b];
            }
            dv[3 * CARRIER + THETA] = wdot;
        }
    }
}

/// A small deterministic generator (SplitMix64), so that the test needs no dependency.
struct SplitMix(u64);

impl SplitMix {
    /// Uniform in [-1, 1).
    fn sym(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Every model the comparison with the reference runs on: N = 3 to 6, the three stiffness
/// models, with and without the Hertz bearing (with and without clearance), with and
/// without gravity, and the linearised model of the modal analysis.
fn comparison_models() -> Vec<(String, PlanetaryModel)> {
    let mut v = Vec::new();
    let mut add = |name: &str, c: Config| {
        v.push((name.to_string(), PlanetaryModel::from_config(&c).unwrap()));
    };
    add("default", Config::default());
    let mut c = Config::default();
    c.sun_bearing.clearance_um = 3.0;
    add("bearing clearance", c);
    let mut c = Config::default();
    c.sun_bearing.model = BearingModel::None;
    c.supports.sun.kx_n_per_m = 1e8;
    c.supports.sun.ky_n_per_m = 1e8;
    c.supports.sun.ku_n_per_m = 1e7;
    c.supports.sun.damping_ratio = 0.05;
    c.supports.carrier.ku_n_per_m = 1e6;
    add("no hertz bearing", c);
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Table;
    c.supports.gravity_m_per_s2 = 0.0;
    add("table stiffness, no gravity", c);
    let mut c = clean_config();
    c.supports.gravity_m_per_s2 = 9.81;
    c.sun_bearing.clearance_um = 1.0;
    add("mean stiffness, no errors", c);
    for n in [3u32, 4, 5, 6] {
        let mut c: Config = epicycle_params::load_str(
            &format!(
                "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 40\n[gear.planet]\nteeth = 20\nprofile_shift = 0.0\n[gear.ring]\nteeth = 80\n[planets]\ncount = {n}\n"
            ),
            "set.toml",
        )
        .unwrap();
        c.mesh_error.planet_runout_phase_deg = (0..n).map(|i| 10.0 + 65.0 * i as f64).collect();
        c.mesh_error.sun_planet_mesh_phase_deg = 30.0;
        c.mesh_error.ring_planet_mesh_phase_deg = -50.0;
        if n % 2 == 0 {
            c.sun_bearing.clearance_um = 2.0;
        } else {
            c.sun_bearing.model = BearingModel::None;
            c.supports.sun.kx_n_per_m = 2e8;
            c.supports.sun.ky_n_per_m = 1e8;
        }
        if n == 5 {
            c.mesh.stiffness_model = StiffnessModel::Table;
        }
        add(&format!("N = {n}"), c);
    }
    let lin = epicycle_planetary::modal::linearised(&v[0].1);
    v.push(("linearised".to_string(), lin));
    v
}

/// A random state near the rigid rotation at sun speed `ws` and carrier angle up to
/// `angle`, with deflections of about `amp` [m].
fn random_state(m: &PlanetaryModel, rng: &mut SplitMix, ws: f64, angle: f64, amp: f64) -> Vec<f64> {
    let mut x = rigid_rotation(m, ws);
    let dof = m.dof();
    let zs = m.set.sun.teeth as f64;
    let zr = m.set.ring.teeth as f64;
    let zp = m.set.planet.teeth as f64;
    // Kinematically consistent angles (ring at rest), then perturbed.
    let tc = angle * rng.sym();
    let ts = tc * (zs + zr) / zs;
    x[pos(CARRIER, THETA)] = tc;
    x[pos(SUN, THETA)] = ts;
    for n in 0..m.planets {
        x[pos(3 + n, THETA)] = tc - zs / zp * (ts - tc);
    }
    for b in 0..m.planets + 3 {
        x[3 * b] += amp * rng.sym();
        x[3 * b + 1] += amp * rng.sym();
        x[3 * b + 2] += amp / 0.02 * rng.sym();
        x[dof + 3 * b] += 1e3 * amp * rng.sym();
        x[dof + 3 * b + 1] += 1e3 * amp * rng.sym();
        x[dof + 3 * b + 2] += 1e3 * amp / 0.02 * rng.sym();
    }
    x
}

/// Everything an evaluation gives, in one vector: dx, then the outputs.
fn flatten(dx: &[f64], o: Option<&epicycle_planetary::Outputs>) -> Vec<f64> {
    let mut v = dx.to_vec();
    if let Some(o) = o {
        for s in [
            &o.sun_mesh_force,
            &o.ring_mesh_force,
            &o.sun_mesh_stiffness,
            &o.ring_mesh_stiffness,
            &o.sun_mesh_deflection,
            &o.ring_mesh_deflection,
        ] {
            v.extend_from_slice(s);
        }
        v.extend_from_slice(&[
            o.ring_acceleration.0,
            o.ring_acceleration.1,
            o.ring_acceleration_carrier.0,
            o.ring_acceleration_carrier.1,
            o.sun_displacement.0,
            o.sun_displacement.1,
            o.bearing.fx,
            o.bearing.fy,
            o.bearing.kx,
            o.bearing.ky,
            o.bearing.loaded as f64,
        ]);
    }
    v
}

/// The right-hand side agrees with the reference (the algorithm before it was restructured
/// for speed) to rounding on random states: meshes in contact, in the backlash and in
/// back-flank contact, bearing balls in and out of contact, several speeds, angles and
/// port torques, with and without outputs. Each component is compared relative to its
/// scale, the largest magnitude it takes over the samples of the same model and
/// deflection class. Worst difference observed: see `RHS_TOLERANCE`.
#[test]
fn rhs_matches_the_reference_to_rounding() {
    let mut rng = SplitMix(0x5EED_1234_ABCD_0001);
    let mut worst = (0.0f64, String::new());
    let mut back_contact = 0usize;
    let mut in_backlash = 0usize;
    let mut partly_loaded = 0usize;
    for (name, m) in comparison_models() {
        let reference = reference::Reference::new(&m);
        let len = m.state_len();
        for amp in [3e-7, 3e-6, 3e-5, 1.5e-4] {
            let mut samples = Vec::new();
            for i in 0..240 {
                let ws = [0.0, 62.8, -150.0, 300.0][i % 4];
                let angle = [0.5, 50.0, 2000.0][i % 3];
                let x = random_state(&m, &mut rng, ws, angle, amp);
                let ports = Ports {
                    sun_torque: 30.0 * rng.sym(),
                    carrier_torque: 200.0 * rng.sym(),
                };
                let with_outputs = i % 2 == 0;
                let (mut dx_ref, mut dx) = (vec![0.0; len], vec![f64::NAN; len]);
                let mut o_ref = epicycle_planetary::Outputs::new(m.planets);
                let mut o = epicycle_planetary::Outputs::new(m.planets);
                if with_outputs {
                    reference.rhs(&m, &x, ports, &mut dx_ref, Some(&mut o_ref));
                    m.rhs(&x, ports, &mut dx, Some(&mut o));
                    if let Some(b) = &m.sun_bearing {
                        let l = o_ref.bearing.loaded;
                        partly_loaded += usize::from(l > 0 && l < b.balls);
                    }
                    for d in o_ref
                        .sun_mesh_deflection
                        .iter()
                        .chain(&o_ref.ring_mesh_deflection)
                    {
                        if *d < -m.backlash {
                            back_contact += 1;
                        } else if *d < 0.0 {
                            in_backlash += 1;
                        }
                    }
                } else {
                    reference.rhs(&m, &x, ports, &mut dx_ref, None);
                    m.rhs(&x, ports, &mut dx, None);
                }
                let (a, b) = if with_outputs {
                    (flatten(&dx_ref, Some(&o_ref)), flatten(&dx, Some(&o)))
                } else {
                    (flatten(&dx_ref, None), flatten(&dx, None))
                };
                samples.push((a, b));
            }
            let width = samples.iter().map(|s| s.0.len()).max().unwrap();
            let mut scale = vec![0.0f64; width];
            for (a, _) in &samples {
                for (s, v) in scale.iter_mut().zip(a) {
                    *s = s.max(v.abs());
                }
            }
            for (a, b) in &samples {
                for (j, (u, v)) in a.iter().zip(b).enumerate() {
                    let err = if u == v {
                        0.0
                    } else {
                        (u - v).abs() / scale[j]
                    };
                    assert!(
                        err <= RHS_TOLERANCE,
                        "{name}, deflections {amp:e} m, component {j}: {v:e} vs reference {u:e} \
                         (scale {:e}, relative difference {err:e})",
                        scale[j]
                    );
                    if err > worst.0 {
                        worst = (err, format!("{name}, deflections {amp:e} m, component {j}"));
                    }
                }
            }
        }
    }
    // The samples do reach every branch: back-flank contact, the backlash, and bearings
    // with some balls loaded and others not.
    assert!(
        back_contact > 100 && in_backlash > 100 && partly_loaded > 100,
        "{back_contact} {in_backlash} {partly_loaded}"
    );
    println!(
        "worst relative difference against the reference: {:e} ({}); {back_contact} {in_backlash} {partly_loaded}",
        worst.0, worst.1
    );
}

/// Largest difference allowed between `PlanetaryModel::rhs` and the reference, relative to
/// each component's scale. Worst observed: 5.5e-14, in the carrier's angular acceleration
/// (N = 4, back-flank deflections), which no longer forms and removes the moments of the
/// fixed-frame forces; mesh forces, deflections and stiffnesses and the other outputs agree
/// within 2e-15.
const RHS_TOLERANCE: f64 = 1e-12;

/// Relative RMS difference of `a` from `reference` (against the reference's own
/// fluctuation).
fn relative_rms_error(a: &[f64], reference: &[f64]) -> f64 {
    let n = a.len().min(reference.len());
    let mean = reference[..n].iter().sum::<f64>() / n as f64;
    let d: f64 = (0..n).map(|i| (a[i] - reference[i]).powi(2)).sum();
    let s: f64 = (0..n).map(|i| (reference[i] - mean).powi(2)).sum();
    (d / s).sqrt()
}

#[test]
fn exponential_integrator_carries_the_fastest_mode_exactly() {
    // The linearised gearbox (mean stiffness, no errors, no damping) vibrating in its
    // fastest mode (18.3 kHz) at a step of omega h = 2.2: the exponential integrator takes
    // the mode exactly, RK4 (near its stability limit 2.83) does not.
    let m = epicycle_planetary::modal::linearised(
        &PlanetaryModel::from_config(&Config::default()).unwrap(),
    );
    let (w2, shapes, _) = epicycle_planetary::modal::normal_modes(&m);
    let top = w2.len() - 1;
    let omega = w2[top].sqrt();
    assert!(
        (omega / std::f64::consts::TAU - 18.3e3).abs() < 0.1e3,
        "{omega}"
    );
    let mut x0 = vec![0.0; m.state_len()];
    // A small amplitude: the rotating-frame terms are quadratic in it.
    let scale = 1e-12 / shapes.column(top).amax();
    for (i, v) in shapes.column(top).iter().enumerate() {
        x0[i] = v * scale;
    }
    let h = 1.0 / 51_200.0;
    let err = |integrator| {
        let run = Run {
            input: Input::Torque(0.0),
            carrier_torque: 0.0,
            duration: 0.02,
            step: h,
            every: 1,
            integrator,
        };
        let rec = simulate(&m, &x0, &run);
        let f0 = rec.sun_mesh_force[0][0];
        let exact: Vec<f64> = rec.time.iter().map(|t| f0 * (omega * t).cos()).collect();
        relative_rms_error(&rec.sun_mesh_force[0], &exact)
    };
    let (exp, rk4) = (err(Integrator::Exponential), err(Integrator::Rk4));
    // Measured: 3.3e-13 and 1.0.
    assert!(exp < 1e-9, "exponential: {exp:e}");
    assert!(rk4 > 0.1, "RK4: {rk4:e}");
}

#[test]
fn exponential_integrator_is_exact_above_the_band_but_not_in_it() {
    // The paper's gearbox with its mesh errors at 1200 rpm and 12 N m, started at its
    // operating point; ring acceleration over 0.1-1.1 s against RK4 at an eighth of the
    // step. The exponential integrator carries the 10-18 kHz modes exactly, so the whole
    // signal (dominated by them) is far closer to the reference than RK4's; the mesh line
    // in the band (f_m - f_c = 281.5 Hz) is not: its fourth-order error is 2.5 times RK4's.
    // This is why the drive chain keeps RK4 (`docs/performance.md`).
    let m = PlanetaryModel::from_config(&Config::default()).unwrap();
    let ws = 1200.0 / 60.0 * std::f64::consts::TAU;
    let ratio = m.set.ratio();
    let op = epicycle_planetary::operating_point::operating_point(&m, ws, 12.0 / ratio);
    let h0 = 1.0 / 102_400.0;
    let fs = 1.0 / (4.0 * h0);
    let run = |step: f64, integrator| {
        let r = Run {
            input: Input::Torque(12.0 / ratio),
            carrier_torque: -12.0,
            duration: 1.1,
            step,
            every: (4.0 * h0 / step).round() as usize,
            integrator,
        };
        let rec = simulate(&m, &op.state, &r);
        let from = rec.time.iter().position(|&t| t >= 0.1).unwrap();
        rec.ring_accel_y[from..].to_vec()
    };
    let reference = run(h0 / 8.0, Integrator::Rk4);
    let line0 = strongest_line(&reference, fs, 280.5, 282.5, 0.05).1;
    let err = |ring: Vec<f64>| {
        (
            relative_rms_error(&ring, &reference),
            strongest_line(&ring, fs, 280.5, 282.5, 0.05).1 / line0 - 1.0,
        )
    };
    let rk4 = err(run(h0, Integrator::Rk4));
    let exp = err(run(h0, Integrator::Exponential));
    let exp_half = err(run(0.5 * h0, Integrator::Exponential));
    // Measured: whole signal 8.4e-2 (RK4) and 2.0e-3 (exponential); the line +0.155 %
    // (RK4), +0.395 % (exponential) and +0.023 % (exponential at half the step).
    assert!(exp.0 < 0.05 * rk4.0, "whole signal: {exp:?} vs RK4 {rk4:?}");
    assert!(
        rk4.1 > 0.0 && exp.1 > 2.0 * rk4.1,
        "line: {exp:?} vs RK4 {rk4:?}"
    );
    assert!(exp_half.1.abs() < exp.1 / 10.0, "converges: {exp_half:?}");
}
