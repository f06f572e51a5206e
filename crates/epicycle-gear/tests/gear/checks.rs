//! Gear sets and parameters that are refused, each with its reason.

use crate::common::*;

#[test]
fn non_coaxial_set_is_refused() {
    let e = set_of(
        "[gear]\n[gear.sun]\nprofile_shift = 0.0\n[gear.planet]\nprofile_shift = 0.0\n[gear.ring]\nprofile_shift = 0.0\n",
    );
    // With the default centre distance (53 mm) given, a ring shift of 0 is inconsistent.
    let f = e.unwrap_err();
    assert_eq!(f.field().path, "gear.sun.profile_shift");
    assert!(f.field().rule.contains("not coaxial"), "{}", f.field().rule);
    let cfg = {
        let mut c = Config::default();
        c.gear.working_center_distance_mm = None;
        c.gear.sun.profile_shift = Some(0.0);
        c.gear.planet.profile_shift = Some(0.0);
        c.gear.ring.profile_shift = Some(0.0);
        c
    };
    let f = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap_err();
    assert_eq!(f.field().path, "gear.ring.profile_shift");
    assert!(
        f.field().rule.contains("51.0000 mm") && f.field().rule.contains("54.0000 mm"),
        "{}",
        f.field().rule
    );
    assert!(
        f.field().help.contains("ring shift must be"),
        "{}",
        f.field().help
    );
}

#[test]
fn set_that_does_not_assemble_is_refused() {
    let f = set_of("[planets]\ncount = 4\n").unwrap_err();
    assert_eq!(f.field().path, "planets.count");
    assert!(f.field().rule.contains("105 / 4"), "{}", f.field().rule);
    assert!(f.field().help.contains("3, 5, 7"), "{}", f.field().help);
    let f = set_of("[planets]\ncount = 3\nangles_deg = [0.0, 120.0, 241.0]\n").unwrap_err();
    assert_eq!(f.field().path, "planets.angles_deg.2");
    // Unequal spacing that does assemble: multiples of 360/105 deg.
    let step = 360.0 / 105.0;
    let ok = set_of(&format!(
        "[planets]\ncount = 3\nangles_deg = [0.0, {}, {}]\n",
        34.0 * step,
        70.0 * step
    ));
    assert!(ok.is_ok(), "{ok:?}");
}

#[test]
fn overlapping_planets_are_refused() {
    let f = set_of("[planets]\ncount = 5\n").unwrap_err();
    assert_eq!(f.field().path, "planets.count");
    assert!(f.field().rule.contains("overlap"), "{}", f.field().rule);
}

#[test]
fn negative_face_width_is_refused_by_the_parameters() {
    let e = load_str("[gear.sun]\nface_width_mm = -26.0\n", "w.toml").unwrap_err();
    assert_eq!(e.field_path(), Some("gear.sun.face_width_mm"));
}

#[test]
fn a_bore_without_a_rim_under_the_teeth_is_refused() {
    // The sun's root circle is 15.76 mm (x = 0.63): a bore of 15 mm leaves 0.76 mm, less
    // than the 2 mm module; 13.7 mm leaves just over a module.
    let f = set_of("[gear.sun]\nbody_radius_mm = 15.0\n").unwrap_err();
    assert_eq!(f.field().path, "gear.sun.body_radius_mm");
    assert!(
        f.field().rule.contains("less than a module"),
        "{}",
        f.field().rule
    );
    assert!(set_of("[gear.sun]\nbody_radius_mm = 13.7\n").is_ok());
    let f = set_of("[gear.planet]\nbody_radius_mm = 31.0\n").unwrap_err();
    assert_eq!(f.field().path, "gear.planet.body_radius_mm");
}

#[test]
fn undercut_is_refused() {
    let f = set_of(
        "[gear]\nworking_center_distance_mm = 51.0\n[gear.sun]\nteeth = 12\n[gear.planet]\nteeth = 39\nprofile_shift = 0.9\n[gear.ring]\nteeth = 90\n[planets]\ncount = 3\n",
    )
    .unwrap_err();
    assert_eq!(f.field().path, "gear.sun.profile_shift");
    assert!(f.field().rule.contains("undercut"), "{}", f.field().rule);
}
