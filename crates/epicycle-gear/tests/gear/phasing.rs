//! The phases of the planets' meshes.

use crate::common::*;

#[test]
fn parker_lin_values_for_17_88_3() {
    let (_, s) = paper_set();
    let p = MeshPhases::new(&s);
    let expect = [0.0, 2.0 / 3.0, 1.0 / 3.0];
    for (n, e) in expect.iter().enumerate() {
        assert!((p.sun[n] - e).abs() < 1e-12, "sun {n}: {}", p.sun[n]);
        assert!((p.ring[n] - e).abs() < 1e-12, "ring {n}: {}", p.ring[n]);
    }
    assert!((0.0..1.0).contains(&p.ring_sun));
}

#[test]
fn sun_position_advances_one_cycle_per_planet_tooth() {
    let (_, s) = paper_set();
    let p = MeshPhases::new(&s);
    let zp = s.planet.teeth as f64;
    let a = p.sun_position(0, 0.0, zp);
    let b = p.sun_position(0, -std::f64::consts::TAU / zp * 0.25, zp);
    assert!(((b - a).rem_euclid(1.0) - 0.25).abs() < 1e-12);
}
