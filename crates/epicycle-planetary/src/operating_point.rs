//! The static operating point: the deflections under a steady torque at a steady speed,
//! so that a simulation can start in steady state instead of from rest.
//!
//! The train turns rigidly at the given sun speed (ring fixed); a torque T_s on the sun is
//! balanced by -T_s (1 + z_r / z_s) on the carrier. The deflections q solve
//! Q(q) + inertial terms = 0 for every coordinate except the carrier rotation, which is
//! held (it is the free rotation of the train). The residual is driven to zero by a
//! quasi-Newton iteration with the linearised stiffness of [`crate::modal`] as Jacobian, on
//! the full nonlinear right-hand side (actual mesh stiffness at the current mesh positions,
//! Hertz bearing, gravity, centrifugal loads). Where mesh errors open meshes (light loads)
//! that Jacobian is wrong and the iteration stalls; the search then goes on with Newton
//! steps on a central-difference Jacobian of the residual itself, which has the meshes'
//! actual contact states (a semismooth Newton iteration).

use crate::modal::{linearised, mass_matrix, stiffness_matrix};
use crate::model::{PlanetaryModel, Ports};
use crate::state::{CARRIER, THETA, pos};
use nalgebra::{DMatrix, DVector};

/// Quasi-Newton steps of the search at most.
const MAX_ITERATIONS: usize = 50;
/// Newton steps on the difference Jacobian at most, after a stalled quasi-Newton search.
const MAX_NEWTON: usize = 20;

/// `x + scale step` in the coordinates `keep` into `trial`, the scale halved from 1 until
/// `accept` takes the residual there or it falls below `min_scale` (then `None`). Returns
/// the residual and forces at the accepted `trial`.
fn backtrack(
    residual_at: &mut impl FnMut(&[f64]) -> (f64, DVector<f64>),
    x: &[f64],
    keep: &[usize],
    step: &DVector<f64>,
    trial: &mut [f64],
    min_scale: f64,
    accept: impl Fn(f64) -> bool,
) -> Option<(f64, DVector<f64>)> {
    let mut scale = 1.0;
    loop {
        trial.copy_from_slice(x);
        for (i, &c) in keep.iter().enumerate() {
            trial[c] += scale * step[i];
        }
        let (r, f) = residual_at(trial);
        if accept(r) {
            return Some((r, f));
        }
        scale *= 0.5;
        if scale < min_scale {
            return None;
        }
    }
}

/// Result of the operating-point search.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint {
    /// The state: static deflections, rigid-rotation speeds.
    pub state: Vec<f64>,
    /// Largest remaining generalised force [N or N m].
    pub residual: f64,
    /// Steps taken: quasi-Newton, then Newton on the difference Jacobian if needed.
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
    let mut x = model.rigid_rotation(sun_speed);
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
    // The best state so far, with its residual and forces.
    let mut best = (residual, x.clone(), fr.clone());
    let mut iterations = 0;
    let mut trial = x.clone();
    while residual >= tolerance && iterations < MAX_ITERATIONS {
        iterations += 1;
        let step = lu.solve(&fr).unwrap_or_else(|| DVector::zeros(keep.len()));
        // The Jacobian is the stiffness with every mesh in contact. Where mesh errors
        // larger than the static deflection open meshes (light loads: 0.5 N m on the sun
        // at 600 rpm with the default 1 um runouts), it does not describe the system: the
        // iteration stalls above the tolerance (12 N there), and with larger errors full
        // steps run away until the state overflows. A step that raises the residual above
        // ten times the best so far is therefore halved until it does not; steps that stay
        // below are kept as they are.
        let bound = 10.0 * best.0;
        let accepted = backtrack(&mut residual_at, &x, &keep, &step, &mut trial, 1e-6, |r| {
            r <= bound
        });
        let Some((r, f)) = accepted else {
            // No step keeps the residual down: the best state reached is the answer.
            (residual, x, fr) = best.clone();
            break;
        };
        x.copy_from_slice(&trial);
        (residual, fr) = (r, f);
        if residual < best.0 {
            best = (residual, x.clone(), fr.clone());
        }
    }
    if residual >= tolerance && best.0.is_finite() {
        // Newton on the residual's own Jacobian (central differences, 1e-10 m or rad),
        // from the best state, each step halved until the residual falls.
        if best.0 < residual {
            (residual, x, fr) = best;
        }
        let kn = keep.len();
        let (mut xp, mut xm) = (x.clone(), x.clone());
        for _ in 0..MAX_NEWTON {
            if residual < tolerance {
                break;
            }
            iterations += 1;
            let d = 1e-10;
            let mut jac = DMatrix::zeros(kn, kn);
            for (jj, &j) in keep.iter().enumerate() {
                xp.copy_from_slice(&x);
                xm.copy_from_slice(&x);
                xp[j] += d;
                xm[j] -= d;
                let (_, fp) = residual_at(&xp);
                let (_, fm) = residual_at(&xm);
                jac.set_column(jj, &((fp - fm) / (2.0 * d)));
            }
            // Least squares through the SVD: a planet out of contact on both meshes leaves
            // its rotation free, and the Jacobian singular.
            let svd = jac.svd(true, true);
            let eps = 1e-12 * svd.singular_values.max();
            let Ok(step) = svd.solve(&fr, eps) else {
                break;
            };
            let current = residual;
            let improved = backtrack(&mut residual_at, &x, &keep, &-step, &mut trial, 1e-4, |r| {
                r < current
            });
            let Some((r, f)) = improved else {
                break;
            };
            x.copy_from_slice(&trial);
            (residual, fr) = (r, f);
        }
    }
    OperatingPoint {
        state: x,
        residual,
        iterations,
    }
}
