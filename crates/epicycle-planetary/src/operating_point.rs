//! The static operating point: the deflections under a steady torque at a steady speed,
//! so that a simulation can start in steady state instead of from rest.
//!
//! The train turns rigidly at the given sun speed (ring fixed); a torque T_s on the sun is
//! balanced by -T_s (1 + z_r / z_s) on the carrier. The deflections q solve
//! Q(q) + inertial terms = 0 for every coordinate except the carrier rotation, which is
//! held (it is the free rotation of the train). The residual is driven to zero by a
//! quasi-Newton iteration with the linearised stiffness of [`crate::modal`] as Jacobian, on
//! the full nonlinear right-hand side (actual mesh stiffness at the current mesh positions,
//! Hertz bearing, gravity, centrifugal loads).

use crate::driver::rigid_rotation;
use crate::modal::{linearised, mass_matrix, stiffness_matrix};
use crate::model::{PlanetaryModel, Ports};
use crate::state::{CARRIER, THETA, pos};
use nalgebra::{DMatrix, DVector};

/// Newton steps of the search at most.
const MAX_ITERATIONS: usize = 50;

/// Result of the operating-point search.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The state: static deflections, rigid-rotation speeds.
    pub state: Vec<f64>,
    /// Largest remaining generalised force [N or N m].
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: usize,
}

/// Static operating point at sun speed `sun_speed` [rad/s] under sun torque `sun_torque`
/// [N m] (the carrier carries the reaction).
pub fn operating_point(model: &PlanetaryModel, sun_speed: f64, sun_torque: f64) -> OperatingPoint {
    let n = model.dof();
    let len = model.state_len();
    let ratio = model.set.ratio();
    let ports = Ports {
        sun_torque,
        carrier_torque: -sun_torque * ratio,
    };
    let mut x = rigid_rotation(model, sun_speed);
    let lin = linearised(model);
    let m = mass_matrix(model);
    let k = stiffness_matrix(&lin);
    let fixed = pos(CARRIER, THETA);
    let keep: Vec<usize> = (0..n).filter(|&i| i != fixed).collect();
    let kr = DMatrix::from_fn(keep.len(), keep.len(), |i, j| k[(keep[i], keep[j])]);
    let Some(lu) = kr.clone().lu().try_inverse().map(|_| kr.lu()) else {
        return OperatingPoint {
            state: x,
            residual: f64::INFINITY,
            iterations: 0,
        };
    };
    let mut dx = vec![0.0; len];
    // The largest generalised force left over at `x` (M times the accelerations, the held
    // carrier rotation excepted; infinite when not finite), and those forces.
    let mut residual_at = |x: &[f64]| {
        model.rhs(x, ports, &mut dx, None);
        let f = &m * DVector::from_column_slice(&dx[n..]);
        let fr = DVector::from_fn(keep.len(), |i, _| f[keep[i]]);
        let r = fr.amax();
        (if r.is_finite() { r } else { f64::INFINITY }, fr)
    };
    let tolerance = 1e-9 * (1.0 + sun_torque.abs() * 1e3);
    let (mut residual, mut fr) = residual_at(&x);
    let mut best = (residual, x.clone());
    let mut iterations = 0;
    let mut trial = x.clone();
    while residual >= tolerance && iterations < MAX_ITERATIONS {
        iterations += 1;
        let step = lu.solve(&fr).unwrap_or_else(|| DVector::zeros(keep.len()));
        // The Jacobian is the stiffness with every mesh in contact. Where mesh errors
        // larger than the static deflection open meshes (the default 1 um runouts at a
        // light load), it does not describe the system: the iteration stalls above the
        // tolerance (about 35 N for the defaults at 600 rpm, 12 N m, then a transient
        // settles the rest), and with larger errors full steps run away until the state
        // overflows. A step that raises the residual above ten times the best so far is
        // therefore halved until it does not; steps that stay below are kept as they are.
        let mut scale = 1.0;
        let accepted = loop {
            trial.copy_from_slice(&x);
            for (i, &c) in keep.iter().enumerate() {
                trial[c] += scale * step[i];
            }
            let (r, f) = residual_at(&trial);
            if r <= 10.0 * best.0 {
                break Some((r, f));
            }
            scale *= 0.5;
            if scale < 1e-6 {
                break None;
            }
        };
        let Some((r, f)) = accepted else {
            // No step keeps the residual down: the best state reached is the answer.
            (residual, x) = best;
            break;
        };
        x.copy_from_slice(&trial);
        (residual, fr) = (r, f);
        if residual < best.0 {
            best = (residual, x.clone());
        }
    }
    OperatingPoint {
        state: x,
        residual,
        iterations,
    }
}
