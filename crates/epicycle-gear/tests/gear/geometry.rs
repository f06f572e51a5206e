//! The gear set made from the parameters: coaxial working centre distance, contact ratios, kinematic speeds and fault frequencies.

use crate::common::*;

#[test]
fn paper_set_is_made_coaxial() {
    let (_, s) = paper_set();
    assert!((s.center_distance - 0.053).abs() < 1e-12);
    let wsp = s.sun_planet.working_pressure_angle.to_degrees();
    let wrp = s.ring_planet.working_pressure_angle.to_degrees();
    assert!(
        (wsp - 25.28).abs() < 0.05,
        "sun-planet working pressure angle {wsp}"
    );
    assert!(
        (wrp - 16.78).abs() < 0.05,
        "ring-planet working pressure angle {wrp}"
    );
    // The solved shifts reproduce the centre distance through the involute function.
    let inv = epicycle_gear::inv;
    let a = 20f64.to_radians();
    let back_sp = inv(a) + 2.0 * a.tan() * (s.sun.shift + s.planet.shift) / 51.0;
    assert!((back_sp - inv(s.sun_planet.working_pressure_angle)).abs() < 1e-14);
    let back_rp = inv(a) - 2.0 * a.tan() * (s.planet.shift + s.ring.shift) / 54.0;
    assert!((back_rp - inv(s.ring_planet.working_pressure_angle)).abs() < 1e-14);
    assert_eq!(s.planet.shift, 0.5);
    // The 17-tooth sun has its root circle inside its base circle.
    assert!(s.sun.root_radius < s.sun.base_radius);
    // Base diameters of Table 1 (printed as "base circle radius").
    assert!((2e3 * s.sun.base_radius - 31.950).abs() < 1e-3);
    assert!((2e3 * s.planet.base_radius - 63.899).abs() < 1e-3);
    assert!((2e3 * s.ring.base_radius - 165.386).abs() < 1e-3);
}

#[test]
fn contact_ratio_matches_closed_form() {
    let (_, s) = paper_set();
    let pb = std::f64::consts::PI * 0.002 * 20f64.to_radians().cos();
    let root = |ra: f64, rb: f64| (ra * ra - rb * rb).sqrt();
    let sp = &s.sun_planet;
    let eps_sp = (root(s.sun.tip_radius, s.sun.base_radius)
        + root(s.planet.tip_radius, s.planet.base_radius)
        - sp.center_distance * sp.working_pressure_angle.sin())
        / pb;
    assert!(
        (sp.contact_ratio() - eps_sp).abs() < 1e-12,
        "{} vs {eps_sp}",
        sp.contact_ratio()
    );
    let rp = &s.ring_planet;
    let eps_rp = (root(s.planet.tip_radius, s.planet.base_radius)
        - root(s.ring.tip_radius, s.ring.base_radius)
        + rp.center_distance * rp.working_pressure_angle.sin())
        / pb;
    assert!((rp.contact_ratio() - eps_rp).abs() < 1e-12);
    assert!(eps_sp > 1.0 && eps_sp < 2.0 && eps_rp > 1.0 && eps_rp < 2.0);
}

#[test]
fn standard_external_pair_contact_ratio() {
    // Standard 20/40 pair, m = 1, no shifts: by hand, r_a = 11 and 21 mm, r_b = r cos 20 deg.
    // Bores of this size's own (the defaults' are for the paper's 2 mm module).
    let (_, s) = valid_set_of(
        "[gear]\nmodule_mm = 1.0\nworking_center_distance_mm = 30.0\n[gear.sun]\nteeth = 20\nbody_radius_mm = 5.0\n[gear.planet]\nteeth = 40\nprofile_shift = 0.0\nbody_radius_mm = 10.0\n[gear.ring]\nteeth = 100\n[planets]\ncount = 3\n",
    );
    assert!(s.sun.shift.abs() < 1e-9 && s.ring.shift.abs() < 1e-9);
    let c = 20f64.to_radians().cos();
    let by_hand = ((11.0f64.powi(2) - (10.0 * c).powi(2)).sqrt()
        + (21.0f64.powi(2) - (20.0 * c).powi(2)).sqrt()
        - 30.0 * 20f64.to_radians().sin())
        / (std::f64::consts::PI * c);
    let eps = s.sun_planet.contact_ratio();
    assert!((eps - by_hand).abs() < 1e-9, "{eps} vs {by_hand}");
    assert!((eps - 1.635).abs() < 1e-3);
}

#[test]
fn kinematic_speeds_and_fault_frequencies_of_the_paper_set() {
    // z_s 17, z_p 34, z_r 88, N 3, at 600 rpm: f_s = 10 Hz.
    let (_, s) = paper_set();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-12 * b.abs().max(1.0);
    let fc = 10.0 * 17.0 / 105.0;
    let fm = 10.0 * 17.0 * 88.0 / 105.0;
    assert!(close(s.carrier_speed(10.0), fc));
    assert!(close(s.sun_speed(s.carrier_speed(10.0)), 10.0));
    assert!(close(s.carrier_speed(10.0) * s.ratio(), 10.0));
    assert!(close(s.planet_speed_relative(10.0), -fc * 88.0 / 34.0));
    assert!(close(s.planet_speed(10.0), fc * (34.0 - 88.0) / 34.0));
    assert!(close(s.mesh_frequency(10.0), fm));
    assert!(close(s.mesh_frequency(10.0), 88.0 * fc));
    // Both meshes meet teeth at f_m: the sun and the planet relative to the carrier.
    assert!(close((10.0 - fc) * 17.0, fm));
    assert!(close(-s.planet_speed_relative(10.0) * 34.0, fm));
    assert!(close(s.planet_pass_frequency(10.0), 3.0 * fc));
    assert!(close(s.sun_fault_frequency(10.0), 3.0 * fm / 17.0));
    assert!(close(s.planet_fault_frequency(10.0), fm / 34.0));
    assert!(close(
        s.planet_fault_frequency_both_flanks(10.0),
        2.0 * fm / 34.0
    ));
    assert!(close(s.ring_fault_frequency(10.0), 3.0 * fm / 88.0));
    assert!(close(
        s.ring_fault_frequency(10.0),
        s.planet_pass_frequency(10.0)
    ));
}
