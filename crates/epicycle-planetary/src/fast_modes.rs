//! The gearbox's fast modes, propagated exactly over a step: the linear part of an
//! exponential Runge-Kutta integrator (Cox and Matthews 2002, "ETDRK4").
//!
//! Why: with the classical RK4 the step is set by the planets' 10-18 kHz modes, not by
//! anything the recorded signals resolve: their error grows as (omega h)^4 (see
//! `docs/performance.md`). The modes of the linearised model (mean mesh stiffness, no
//! errors or damping, the Hertz bearing at its equivalent stiffness; [`crate::modal`])
//! with omega h at or above [`FAST_OMEGA_H`] are taken out of the explicit part: in their
//! modal coordinates the linear free vibration eta'' = -omega^2 eta is integrated exactly,
//! and only the rest of the acceleration (stiffness variation, mesh errors, contact,
//! damping, the bearing's nonlinearity, inertial terms, port torques) is sampled at the
//! four stages. Every other coordinate and every other mode is integrated by the plain
//! RK4 (ETDRK4 with a zero linear part is RK4).
//!
//! How: a stage state is first formed as RK4 forms it; then, in the fast modal
//! coordinates (eta, zeta) = (P q, P v) with P = phi_f^T M, the difference between the
//! ETDRK4 stage and the RK4 stage is added back through the shapes phi_f. With the modal
//! forcing g = P a + omega^2 eta (a the model's acceleration) and E_c = exp(c A), A =
//! [[0, 1], [-omega^2, 0]]:
//!
//! - a = E_{h/2} u + (h/2) phi_1(A h/2) g_u
//! - b = E_{h/2} u + (h/2) phi_1(A h/2) g_a
//! - c = E_{h/2} a + (h/2) phi_1(A h/2) (2 g_b - g_u)
//! - u' = E_h u + h [(phi_1 - 3 phi_2 + 4 phi_3) g_u + 2 (phi_2 - 2 phi_3) (g_a + g_b)
//!   + (4 phi_3 - phi_2) g_c], the phi_k at A h
//!
//! (the forcing acts on zeta only, so only the second columns of the phi_k enter). The
//! stage times are those of RK4 (t, t + h/2, t + h/2, t + h), so the drive chain supplies
//! its torques exactly as for RK4.
//!
//! Cost per step: six projections and four corrections, each a k x 3(N+3) product (k = 6
//! modes for the paper's three planets).
//!
//! What it buys, measured on the paper's gearbox with its mesh errors at 1200 rpm and 12 N m
//! (`tests/planetary/integrators.rs`, against RK4 at an eighth of the step): the fast modes
//! are carried exactly (a free vibration of the fastest mode at omega h = 2.2: error 3e-13,
//! RK4 1.0),
//! and the whole ring-acceleration signal, dominated by the 10-18 kHz response, is 40 times
//! closer to the reference than RK4's at the same step. But the mesh line in the recorded
//! band (f_m - f_c) has a fourth-order error 2.5 times RK4's (+0.40 % against +0.16 % at
//! 9.77e-6 s, +5.7 % against +2.4 % at 1.95e-5 s), with the damping, the gyroscopic terms
//! or the stiffness at the current mesh phase in the linear part as well. So it does not
//! allow a larger step for the recorded signals, and the drive chain keeps RK4; it is
//! offered by the mechanical driver ([`crate::driver::Integrator::Exponential`]) for the
//! response above the recorded band.

use crate::PlanetaryModel;
use crate::modal::normal_modes;
use nalgebra::DMatrix;

/// The Jacobian of the whole state derivative of `lin` about `x0` (central differences, no
/// port torques): the linear part A of x' = A x + ... for the dense exponential
/// integrators of the integrator study.
pub fn linear_part(lin: &PlanetaryModel, x0: &[f64]) -> DMatrix<f64> {
    let len = lin.state_len();
    crate::modal::jacobian(lin, x0, 0..len, len)
}

/// Modes whose omega h (h the step) is at least this are propagated exactly. The next mode
/// below the paper's fast set (2.9 kHz) has omega h = 0.36 at 1.95e-5 s, where the plain
/// RK4's error is already small.
pub const FAST_OMEGA_H: f64 = 0.5;

/// The step's coefficients of one mode.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ModeStep {
    /// exp(A h/2), row-major.
    half: [f64; 4],
    /// exp(A h), row-major.
    full: [f64; 4],
    /// (h/2) phi_1(A h/2) applied to a unit forcing of zeta: (to eta, to zeta).
    kick: [f64; 2],
    /// h (phi_1 - 3 phi_2 + 4 phi_3) e_2, h (phi_2 - 2 phi_3) e_2, h (4 phi_3 - phi_2) e_2.
    weights: [[f64; 2]; 3],
}

/// The fast modes of a gearbox and their exact propagation over one step.
#[derive(Debug, Clone, PartialEq)]
pub struct FastModes {
    dof: usize,
    count: usize,
    /// Step the coefficients are for [s].
    step: f64,
    /// omega^2 of each fast mode [1/s^2].
    omega2: Vec<f64>,
    /// Mass-normalised shapes, one mode after another (`count` x `dof`).
    shapes: Vec<f64>,
    /// P = phi_f^T M by coordinate: coordinate c's column at `[c * count ..][.. count]`.
    projector: Vec<f64>,
    coef: Vec<ModeStep>,
}

/// The first block row of exp([[A h, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]):
/// exp(A h), phi_1(A h), phi_2(A h), phi_3(A h), for any square A (Saad's augmented
/// matrix; one scaling-and-squaring Pade exponential).
pub fn phi_functions(a: &DMatrix<f64>, h: f64) -> [DMatrix<f64>; 4] {
    let n = a.nrows();
    let mut b = DMatrix::zeros(4 * n, 4 * n);
    b.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    for k in 0..3 {
        for i in 0..n {
            b[(k * n + i, (k + 1) * n + i)] = 1.0;
        }
    }
    let e = b.exp();
    std::array::from_fn(|k| e.view((0, k * n), (n, n)).into_owned())
}

impl ModeStep {
    fn new(omega2: f64, h: f64) -> Self {
        // The oscillator eta'' = -omega^2 eta as a first-order system.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -omega2, 0.0]);
        let [full, p1, p2, p3] = phi_functions(&a, h);
        let [half, q1, _, _] = phi_functions(&a, 0.5 * h);
        let row_major = |m: &DMatrix<f64>| [m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]];
        let (full, half) = (row_major(&full), row_major(&half));
        // Second columns (a forcing of zeta).
        let col = |m: &DMatrix<f64>| [m[(0, 1)], m[(1, 1)]];
        let (p1, p2, p3, q1) = (col(&p1), col(&p2), col(&p3), col(&q1));
        let w = |a: f64, b: f64, c: f64| -> [f64; 2] {
            std::array::from_fn(|i| h * (a * p1[i] + b * p2[i] + c * p3[i]))
        };
        Self {
            half,
            full,
            kick: [0.5 * h * q1[0], 0.5 * h * q1[1]],
            weights: [w(1.0, -3.0, 4.0), w(0.0, 1.0, -2.0), w(0.0, -1.0, 4.0)],
        }
    }

    #[inline]
    fn apply(m: [f64; 4], eta: f64, zeta: f64) -> (f64, f64) {
        (m[0] * eta + m[1] * zeta, m[2] * eta + m[3] * zeta)
    }
}

/// Which stage a modal state belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The step start u (t).
    U = 0,
    /// Stage a (t + h/2).
    A = 1,
    /// Stage b (t + h/2).
    B = 2,
    /// Stage c (t + h).
    C = 3,
}

/// Modal buffers of one step (preallocated; a step never allocates).
#[derive(Debug, Clone, PartialEq)]
pub struct ModalWork {
    /// eta of u, a, b, c.
    eta: [Vec<f64>; 4],
    /// zeta of u, a, b, c.
    zeta: [Vec<f64>; 4],
    /// Modal forcing g of u, a, b, c.
    force: [Vec<f64>; 4],
    /// Corrections of eta and zeta.
    d_eta: Vec<f64>,
    d_zeta: Vec<f64>,
}

impl FastModes {
    /// The modes of `model` with omega `h` >= [`FAST_OMEGA_H`], for steps of `h` [s].
    pub fn new(model: &PlanetaryModel, h: f64) -> Self {
        let (w2, phi, m) = normal_modes(model);
        let dof = m.nrows();
        let fast: Vec<usize> = (0..w2.len())
            .filter(|&i| w2[i].sqrt() * h >= FAST_OMEGA_H)
            .collect();
        let count = fast.len();
        let mut shapes = vec![0.0; count * dof];
        let mut projector = vec![0.0; count * dof];
        for (j, &i) in fast.iter().enumerate() {
            let shape = phi.column(i);
            let row = shape.transpose() * &m;
            for c in 0..dof {
                shapes[j * dof + c] = shape[c];
                projector[c * count + j] = row[c];
            }
        }
        let omega2: Vec<f64> = fast.iter().map(|&i| w2[i]).collect();
        let coef = omega2.iter().map(|&w2| ModeStep::new(w2, h)).collect();
        Self {
            dof,
            count,
            step: h,
            omega2,
            shapes,
            projector,
            coef,
        }
    }

    /// The step the propagation is for [s].
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Buffers for [`FastModes`]' stage methods.
    pub fn work(&self) -> ModalWork {
        let v = || vec![0.0; self.count];
        ModalWork {
            eta: std::array::from_fn(|_| v()),
            zeta: std::array::from_fn(|_| v()),
            force: std::array::from_fn(|_| v()),
            d_eta: v(),
            d_zeta: v(),
        }
    }

    /// out = P v (the fast modal coordinates of a vector of `dof` values).
    #[inline]
    fn project(&self, v: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        for (pc, &vc) in self.projector.chunks_exact(self.count).zip(&v[..self.dof]) {
            for (o, &p) in out.iter_mut().zip(pc) {
                *o += p * vc;
            }
        }
    }

    /// q += phi_f d_eta, v += phi_f d_zeta.
    #[inline]
    fn add_shapes(&self, q: &mut [f64], v: &mut [f64], d_eta: &[f64], d_zeta: &[f64]) {
        let (q, v) = (&mut q[..self.dof], &mut v[..self.dof]);
        for ((shape, &a), &b) in self.shapes.chunks_exact(self.dof).zip(d_eta).zip(d_zeta) {
            for ((q, v), &s) in q.iter_mut().zip(v.iter_mut()).zip(shape) {
                *q += s * a;
                *v += s * b;
            }
        }
    }

    /// The step start: the modal coordinates of positions `q` and velocities `v`.
    pub fn start(&self, w: &mut ModalWork, q: &[f64], v: &[f64]) {
        self.project(q, &mut w.eta[0]);
        self.project(v, &mut w.zeta[0]);
    }

    /// The modal forcing of a stage from the model's accelerations `acc` at its state.
    pub fn forcing(&self, w: &mut ModalWork, stage: Stage, acc: &[f64]) {
        let s = stage as usize;
        self.project(acc, &mut w.force[s]);
        for ((g, &e), &w2) in w.force[s].iter_mut().zip(&w.eta[s]).zip(&self.omega2) {
            *g += w2 * e;
        }
    }

    /// Turn the RK4 stage state (`q`, `v`) of `stage` (A: u + h/2 k_u, B: u + h/2 k_a,
    /// C: u + h k_b) into the exponential one. The forcings of the earlier stages must be
    /// in `w`. The step start (`Stage::U`) is left as it is.
    pub fn stage(&self, w: &mut ModalWork, stage: Stage, q: &mut [f64], v: &mut [f64]) {
        let h = self.step;
        let s = stage as usize;
        if stage == Stage::U {
            return;
        }
        for j in 0..self.count {
            let (c, w2) = (&self.coef[j], self.omega2[j]);
            let (eu, zu, gu) = (w.eta[0][j], w.zeta[0][j], w.force[0][j]);
            let (ea, za, ga) = (w.eta[1][j], w.zeta[1][j], w.force[1][j]);
            let (eb, zb, gb) = (w.eta[2][j], w.zeta[2][j], w.force[2][j]);
            // The state exp(A h/2) acts on, the forcing, and the RK4 stage's modal
            // coordinates.
            let ((e0, z0), g, (er, zr)) = match stage {
                Stage::A => (
                    (eu, zu),
                    gu,
                    (eu + 0.5 * h * zu, zu + 0.5 * h * (gu - w2 * eu)),
                ),
                Stage::B => (
                    (eu, zu),
                    ga,
                    (eu + 0.5 * h * za, zu + 0.5 * h * (ga - w2 * ea)),
                ),
                _ => (
                    (ea, za),
                    2.0 * gb - gu,
                    (eu + h * zb, zu + h * (gb - w2 * eb)),
                ),
            };
            let (e, z) = ModeStep::apply(c.half, e0, z0);
            let (e, z) = (e + c.kick[0] * g, z + c.kick[1] * g);
            w.eta[s][j] = e;
            w.zeta[s][j] = z;
            w.d_eta[j] = e - er;
            w.d_zeta[j] = z - zr;
        }
        self.add_shapes(q, v, &w.d_eta, &w.d_zeta);
    }

    /// Turn the RK4 update (`q`, `v`) = u + h/6 (k_u + 2 k_a + 2 k_b + k_c) into the
    /// exponential one. Every stage's forcing must be in `w`.
    pub fn update(&self, w: &mut ModalWork, q: &mut [f64], v: &mut [f64]) {
        let h = self.step;
        for j in 0..self.count {
            let (c, w2) = (&self.coef[j], self.omega2[j]);
            let e = |s: usize| w.eta[s][j];
            let z = |s: usize| w.zeta[s][j];
            let g = |s: usize| w.force[s][j];
            let a = |s: usize| g(s) - w2 * e(s);
            let (en, zn) = ModeStep::apply(c.full, e(0), z(0));
            let gab = g(1) + g(2);
            let [w1, w2c, w3] = c.weights;
            let en = en + w1[0] * g(0) + 2.0 * w2c[0] * gab + w3[0] * g(3);
            let zn = zn + w1[1] * g(0) + 2.0 * w2c[1] * gab + w3[1] * g(3);
            let er = e(0) + h / 6.0 * (z(0) + 2.0 * (z(1) + z(2)) + z(3));
            let zr = z(0) + h / 6.0 * (a(0) + 2.0 * (a(1) + a(2)) + a(3));
            w.d_eta[j] = en - er;
            w.d_zeta[j] = zn - zr;
        }
        self.add_shapes(q, v, &w.d_eta, &w.d_zeta);
    }
}
