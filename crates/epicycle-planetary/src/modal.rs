//! Modal analysis: natural frequencies and mode shapes of the linearised, undamped model.
//!
//! The model is linearised about its static operating point with constant (mean, or
//! given) mesh stiffness, every mesh in contact, no mesh errors and no damping; the sun's
//! Hertz bearing enters with its equivalent stiffness (Eq. 13) at the static deflection
//! under the sun's weight. At zero carrier speed the stiffness matrix is obtained from the
//! model's own right-hand side (K = -M d(acceleration)/dq, M the mass matrix of the
//! rotating-frame kinetic energy), so the modes are those of exactly the equations that are
//! integrated; the symmetric problem K phi = w^2 M phi is solved by Cholesky reduction.
//! At a carrier speed the full first-order system with its gyroscopic and centripetal
//! terms is linearised about the rigid rotation and its eigenvalues give the frequencies
//! (for the Campbell diagram).
//!
//! Mode types follow Lin and Parker (1999) for equally spaced planets: rotational (central
//! members only rotate, all planets move alike), translational (central members only
//! translate; pairs of equal frequency) and planet modes (only the planets move;
//! multiplicity N - 3). Shapes are reported with rotations as u = r theta (base radius; the
//! centre distance for the carrier) and planet translations in each planet's radial and
//! tangential directions.

use crate::model::{LinearSupport, PlanetaryModel, Ports};
use crate::state::{self, CARRIER, RING, SUN};
use epicycle_gear::{MeshErrors, MeshStiffnessModel};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The type of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeKind {
    /// Zero frequency: the free rotation of the whole train.
    RigidBody,
    /// Central members rotate only; all planets move alike.
    Rotational,
    /// Central members translate only.
    Translational,
    /// Only the planets move.
    Planet,
    /// None of the above (unequal spacing, anisotropic supports, ...).
    Mixed,
}

/// One natural mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// Natural frequency [Hz].
    pub frequency_hz: f64,
    /// Type.
    pub kind: ModeKind,
    /// Number of modes sharing this frequency (to 1e-6 relative).
    pub multiplicity: usize,
    /// Mass-normalised shape in reporting coordinates (see the module docs), in the order
    /// of [`state::coordinate_names`].
    pub shape: Vec<f64>,
    /// Bodies holding most of the modal kinetic energy, largest first.
    pub dominant: Vec<String>,
}

/// All modes of the model.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModalAnalysis {
    /// Modes, by increasing frequency.
    pub modes: Vec<Mode>,
    /// Names of the shape coordinates.
    pub coordinates: Vec<String>,
}

/// The linear, undamped, error-free version of `model` used for modal analysis.
pub fn linearised(model: &PlanetaryModel) -> PlanetaryModel {
    let mut m = model.clone();
    m.sun_mesh.stiffness = MeshStiffnessModel::constant(model.sun_mesh.stiffness.mean);
    m.ring_mesh.stiffness = MeshStiffnessModel::constant(model.ring_mesh.stiffness.mean);
    m.sun_mesh.damping = 0.0;
    m.ring_mesh.damping = 0.0;
    m.errors = MeshErrors::none(model.planets);
    m.backlash = 0.0;
    let undamped = |s: &LinearSupport| LinearSupport {
        cx: 0.0,
        cy: 0.0,
        ct: 0.0,
        ..*s
    };
    m.support = model.support.map(|s| undamped(&s));
    m.planet_bearing = undamped(&model.planet_bearing);
    if let Some(b) = &model.sun_bearing {
        let (kx, ky) = b.equivalent_stiffness_under(model.mass[SUN] * model.gravity);
        m.support[SUN].kx += kx;
        m.support[SUN].ky += ky;
    }
    m.sun_bearing = None;
    m.gravity = 0.0;
    m
}

/// Central-difference Jacobian of the state derivative about `x0` (no port torques): the
/// given `rows` of the derivative against the first `cols` state entries (steps 1e-9 for
/// positions, 1e-6 for velocities; for the linearised model, which is linear, the
/// differences are exact to rounding).
pub(crate) fn jacobian(
    lin: &PlanetaryModel,
    x0: &[f64],
    rows: std::ops::Range<usize>,
    cols: usize,
) -> DMatrix<f64> {
    let len = lin.state_len();
    let dof = lin.dof();
    let mut a = DMatrix::zeros(rows.len(), cols);
    let (mut fp, mut fm) = (vec![0.0; len], vec![0.0; len]);
    let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
    for j in 0..cols {
        let h = if j < dof { 1e-9 } else { 1e-6 };
        xp[j] = x0[j] + h;
        xm[j] = x0[j] - h;
        lin.rhs(&xp, Ports::default(), &mut fp, None);
        lin.rhs(&xm, Ports::default(), &mut fm, None);
        xp[j] = x0[j];
        xm[j] = x0[j];
        for (r, i) in rows.clone().enumerate() {
            a[(r, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    a
}

/// Mass matrix of the rotating-frame kinetic energy at rest at the nominal positions.
pub fn mass_matrix(model: &PlanetaryModel) -> DMatrix<f64> {
    let n = model.dof();
    let mut m = DMatrix::zeros(n, n);
    let tc = state::pos(CARRIER, state::THETA);
    for b in 0..model.planets + 3 {
        let (x0, y0) = if b >= 3 {
            model.planet[b - 3].center
        } else {
            (0.0, 0.0)
        };
        let (ix, iy, it) = (3 * b, 3 * b + 1, 3 * b + 2);
        m[(ix, ix)] += model.mass[b];
        m[(iy, iy)] += model.mass[b];
        m[(it, it)] += model.inertia[b];
        m[(tc, tc)] += model.mass[b] * (x0 * x0 + y0 * y0);
        m[(ix, tc)] -= model.mass[b] * y0;
        m[(tc, ix)] -= model.mass[b] * y0;
        m[(iy, tc)] += model.mass[b] * x0;
        m[(tc, iy)] += model.mass[b] * x0;
    }
    m
}

/// Stiffness matrix of the linearised model, from its right-hand side.
pub fn stiffness_matrix(lin: &PlanetaryModel) -> DMatrix<f64> {
    let n = lin.dof();
    // d(acceleration)/dq: rows n..2n of the state derivative, columns of the positions.
    let a = jacobian(lin, &vec![0.0; lin.state_len()], n..2 * n, n);
    let k = -(mass_matrix(lin) * a);
    (&k + k.transpose()) * 0.5
}

/// Scale of each coordinate for reporting: 1 for translations, the radius for rotations.
fn report_scale(model: &PlanetaryModel, i: usize) -> f64 {
    let (b, k) = (i / 3, i % 3);
    if k != state::THETA {
        return 1.0;
    }
    match b {
        CARRIER => model.set.center_distance,
        RING => model.rb.2,
        SUN => model.rb.0,
        _ => model.rb.1,
    }
}

/// Reporting shape: u = r theta for rotations (a planet's rotation relative to the
/// carrier), planet translations radial / tangential.
fn reporting_shape(model: &PlanetaryModel, phi: &DVector<f64>) -> Vec<f64> {
    let mut s: Vec<f64> = (0..phi.len())
        .map(|i| phi[i] * report_scale(model, i))
        .collect();
    let tc = phi[state::pos(CARRIER, state::THETA)];
    for (n, pg) in model.planet.iter().enumerate() {
        let b = 3 + n;
        let (c, sn) = (pg.angle.cos(), pg.angle.sin());
        let (x, y) = (phi[3 * b], phi[3 * b + 1]);
        s[3 * b] = c * x + sn * y;
        s[3 * b + 1] = -sn * x + c * y;
        s[3 * b + 2] = (phi[3 * b + 2] - tc) * model.rb.1;
    }
    s
}

fn classify(model: &PlanetaryModel, shape: &[f64], freq: f64, fmax: f64) -> ModeKind {
    if freq < 1e-6 * fmax.max(1.0) {
        return ModeKind::RigidBody;
    }
    let norm = shape.iter().map(|v| v * v).sum::<f64>().sqrt();
    let tol = 1e-5 * norm;
    let central_trans = [CARRIER, RING, SUN]
        .iter()
        .map(|b| shape[3 * b].hypot(shape[3 * b + 1]))
        .fold(0.0, f64::max);
    let central_rot = [CARRIER, RING, SUN]
        .iter()
        .map(|b| shape[3 * b + 2].abs())
        .fold(0.0, f64::max);
    let planets_alike = (1..model.planets)
        .all(|n| (0..3).all(|k| (shape[9 + 3 * n + k] - shape[9 + k]).abs() < 1e-4 * norm));
    match (central_trans < tol, central_rot < tol) {
        (true, true) => ModeKind::Planet,
        (true, false) if planets_alike => ModeKind::Rotational,
        (false, true) => ModeKind::Translational,
        _ => ModeKind::Mixed,
    }
}

fn dominant(model: &PlanetaryModel, phi: &DVector<f64>, mass: &DMatrix<f64>) -> Vec<String> {
    let nb = model.planets + 3;
    let mut share: Vec<(f64, usize)> = (0..nb)
        .map(|b| {
            let e: f64 = (0..3)
                .map(|k| phi[3 * b + k].powi(2) * mass[(3 * b + k, 3 * b + k)])
                .sum();
            (e, b)
        })
        .collect();
    let total: f64 = share.iter().map(|s| s.0).sum();
    share.sort_by(|a, b| b.0.total_cmp(&a.0));
    share
        .iter()
        .filter(|(e, _)| *e > 0.15 * total)
        .map(|(_, b)| state::body_name(*b))
        .collect()
}

/// The undamped normal modes of the linearised model at rest, by increasing frequency:
/// the squared circular frequencies w^2 [1/s^2] (negative rounding of the rigid-body
/// mode clipped to zero), the mass-normalised shapes as columns (phi^T M phi = I,
/// phi^T K phi = diag(w^2)), and the mass matrix M.
pub fn normal_modes(model: &PlanetaryModel) -> (Vec<f64>, DMatrix<f64>, DMatrix<f64>) {
    let lin = linearised(model);
    let m = mass_matrix(&lin);
    let k = stiffness_matrix(&lin);
    // K phi = w^2 M phi  ->  (L^-1 K L^-T) psi = w^2 psi, phi = L^-T psi.
    let chol = m
        .clone()
        .cholesky()
        .expect("the mass matrix is positive definite");
    let l = chol.l();
    let linv = l
        .clone()
        .try_inverse()
        .expect("triangular factor is invertible");
    let a = &linv * &k * linv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let w2 = order.iter().map(|&i| eig.eigenvalues[i].max(0.0)).collect();
    let psi = DMatrix::from_fn(m.nrows(), order.len(), |r, c| {
        eig.eigenvectors[(r, order[c])]
    });
    (w2, linv.transpose() * psi, m)
}

/// Natural modes at zero carrier speed.
pub fn modes(model: &PlanetaryModel) -> ModalAnalysis {
    let lin = linearised(model);
    let (w2, shapes, m) = normal_modes(model);
    let freqs: Vec<f64> = w2
        .iter()
        .map(|w2| w2.sqrt() / std::f64::consts::TAU)
        .collect();
    let fmax = freqs.iter().copied().fold(0.0, f64::max);
    let mut modes: Vec<Mode> = freqs
        .iter()
        .enumerate()
        .map(|(i, &f)| {
            let phi = shapes.column(i).into_owned();
            let shape = reporting_shape(&lin, &phi);
            Mode {
                frequency_hz: f,
                kind: classify(&lin, &shape, f, fmax),
                multiplicity: 1,
                shape,
                dominant: dominant(&lin, &phi, &m),
            }
        })
        .collect();
    let counts: Vec<usize> = freqs
        .iter()
        .map(|f| {
            freqs
                .iter()
                .filter(|g| (*g - f).abs() <= 1e-6 * f.max(1e-3 * fmax) + 1e-9)
                .count()
        })
        .collect();
    for (mode, c) in modes.iter_mut().zip(counts) {
        mode.multiplicity = c;
    }
    ModalAnalysis {
        modes,
        coordinates: state::coordinate_names(model.planets),
    }
}

/// Natural frequencies [Hz] with the carrier turning steadily at `carrier_speed` [rad/s]
/// (gyroscopic and centripetal terms included), ascending, rigid-body modes left out.
pub fn frequencies_at_speed(model: &PlanetaryModel, carrier_speed: f64) -> Vec<f64> {
    let lin = linearised(model);
    let len = lin.state_len();
    let x0 = lin.rigid_rotation(lin.set.sun_speed(carrier_speed));
    let a = jacobian(&lin, &x0, 0..len, len);
    let ev = a.complex_eigenvalues();
    let mut f: Vec<f64> = ev
        .iter()
        .filter(|z| z.im > 1e-3)
        .map(|z| z.im / std::f64::consts::TAU)
        .collect();
    f.sort_by(f64::total_cmp);
    f
}

/// Campbell diagram data: natural frequencies against motor (sun) speed, and the mesh
/// frequency harmonics n f_m over the same speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Campbell {
    /// Sun speeds [rpm].
    pub speed_rpm: Vec<f64>,
    /// Natural frequencies at each speed [Hz].
    pub natural_hz: Vec<Vec<f64>>,
    /// Mesh frequency harmonics 1..=n at each speed [Hz].
    pub mesh_harmonics_hz: Vec<Vec<f64>>,
}

/// Campbell data over sun speeds `speeds_rpm` with `harmonics` mesh harmonics.
pub fn campbell(model: &PlanetaryModel, speeds_rpm: &[f64], harmonics: usize) -> Campbell {
    let mut natural = Vec::new();
    let mut mesh = Vec::new();
    for &rpm in speeds_rpm {
        let fs = rpm / 60.0;
        let wc = model.set.carrier_speed(fs * std::f64::consts::TAU);
        natural.push(frequencies_at_speed(model, wc));
        let fm = model.set.mesh_frequency(fs);
        mesh.push((1..=harmonics).map(|h| h as f64 * fm).collect());
    }
    Campbell {
        speed_rpm: speeds_rpm.to_vec(),
        natural_hz: natural,
        mesh_harmonics_hz: mesh,
    }
}
