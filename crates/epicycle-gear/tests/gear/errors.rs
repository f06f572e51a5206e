//! The transmission errors of eq. 14: mesh and runout terms.

use crate::common::*;
use epicycle_gear::MeshErrors;

#[test]
fn eq14_terms_and_amplitudes() {
    let (mut cfg, s) = paper_set();
    let errors = |m: &_| {
        MeshErrors::new(
            m,
            &s.planet_angles,
            s.sun_planet.working_pressure_angle,
            s.ring_planet.working_pressure_angle,
        )
    };
    cfg.mesh_error.sun_planet_mesh_um = 2.0;
    cfg.mesh_error.planet_runout_um = 0.0;
    cfg.mesh_error.sun_runout_um = 0.0;
    let e = errors(&cfg.mesh_error);
    let peak = (0..1000)
        .map(|i| e.sun_planet(0, i as f64 / 1000.0, 0.0, 0.0).abs())
        .fold(0.0, f64::max);
    assert!((peak - 2e-6).abs() < 1e-10);
    // Runout term: once per planet revolution.
    cfg.mesh_error.sun_planet_mesh_um = 0.0;
    cfg.mesh_error.planet_runout_um = 4.0;
    let e = errors(&cfg.mesh_error);
    let a = e.sun_planet(1, 0.3, 0.7, 0.0);
    let b = e.sun_planet(1, 0.9, 0.7 + std::f64::consts::TAU, 0.0);
    assert!((a - b).abs() < 1e-15);
    let alpha = s.sun_planet.working_pressure_angle;
    assert!(
        (e.sun_planet(0, 0.0, alpha, 0.0)).abs() < 1e-15,
        "zero where theta_p = alpha_s"
    );
}
