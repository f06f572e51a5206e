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

/// Result of the operating-point search.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The state: static deflections, rigid-rotation speeds.
    pub state: Vec<f64>,
    /// Largest remaining generalised force [N or N m].
    pub residual: f64,
    /// Iterations used.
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
    let mut residual = f64::INFINITY;
    let mut iterations = 0;
    for it in 0..50 {
        iterations = it + 1;
        model.rhs(&x, ports, &mut dx, None);
        // Generalised forces left over: M times the accelerations (velocity part of dx).
        let acc = DVector::from_column_slice(&dx[n..]);
        let f = &m * acc;
        let fr = DVector::from_fn(keep.len(), |i, _| f[keep[i]]);
        residual = fr.amax();
        if residual < 1e-9 * (1.0 + sun_torque.abs() * 1e3) {
            break;
        }
        let step = lu.solve(&fr).unwrap_or_else(|| DVector::zeros(keep.len()));
        for (i, &c) in keep.iter().enumerate() {
            x[c] += step[i];
        }
    }
    OperatingPoint {
        state: x,
        residual,
        iterations,
    }
}
