//! Mesh stiffness: the energy method, its memo, the ISO range, the table and constant models.

use crate::common::*;

#[test]
fn beam_integral_matches_eqs_2_to_4_when_root_is_on_base() {
    // z = 41, x chosen so that r_f = r_b: x = h_f* - z (1 - cos alpha) / 2.
    let z = 41.0;
    let x = 1.25 - z * (1.0 - 20f64.to_radians().cos()) / 2.0;
    let (_, s) = valid_set_of(&format!(
        "[gear]\nworking_center_distance_mm = 62.0\n[gear.sun]\nteeth = 21\n[gear.planet]\nteeth = 41\nprofile_shift = {x}\n[gear.ring]\nteeth = 103\n[planets]\ncount = 4\n"
    ));
    let g = &s.planet;
    assert!((g.root_radius - g.base_radius).abs() < 1e-12);
    let (e, nu, l) = (2.06e11, 0.3, 0.02);
    let beam = ToothBeam::new(g, e, nu, l);
    let alpha2 = g.base_half_angle();
    for frac in [0.15, 0.4, 0.7, 0.95] {
        let rc = g.base_radius + frac * (g.tip_radius - g.base_radius);
        let c = beam.compliance(rc);
        let (kb, ks, ka) = closed_form_compliance(c.load_angle, alpha2, e, nu, l);
        for (name, ours, theirs) in [
            ("bending", c.bending, kb),
            ("shear", c.shear, ks),
            ("axial", c.axial, ka),
        ] {
            let rel = (ours / theirs - 1.0).abs();
            assert!(
                rel < 0.01,
                "{name} at {frac}: beam {ours:e} vs Eq. {theirs:e} ({rel:e})"
            );
        }
    }
}

#[test]
fn double_pair_share_is_contact_ratio_minus_one() {
    let (cfg, s) = paper_set();
    let (sp, rp) = mesh_stiffness(&s, &cfg.mesh);
    for (pair, curve) in [
        (&s.sun_planet, sp.curve.unwrap()),
        (&s.ring_planet, rp.curve.unwrap()),
    ] {
        let share = curve.multi_pair_share();
        let expected = pair.contact_ratio() - 1.0;
        // Resolution of the sampling grid: one sample per transition.
        assert!(
            (share - expected).abs() <= 2.0 / curve.samples.len() as f64,
            "{share} vs {expected}"
        );
        assert!(curve.pairs.iter().all(|p| *p == 1 || *p == 2));
    }
}

#[test]
fn memo_gives_the_computed_stiffness_and_tells_gear_sets_apart() {
    use epicycle_gear::compute_mesh_stiffness;
    let (cfg, s) = paper_set();
    let direct = compute_mesh_stiffness(&s, &cfg.mesh);
    // First call (computed or, with other tests in this process, found) and a repeat.
    assert_eq!(mesh_stiffness(&s, &cfg.mesh), direct);
    assert_eq!(mesh_stiffness(&s, &cfg.mesh), direct);
    // A parameter that changes the stiffness is not answered from the memo.
    let mut other = cfg.clone();
    other.mesh.internal_foundation = !cfg.mesh.internal_foundation;
    let (_, rp_other) = mesh_stiffness(&s, &other.mesh);
    assert_eq!(rp_other, compute_mesh_stiffness(&s, &other.mesh).1);
    assert_ne!(rp_other, direct.1);
    let mut harmonics = cfg.clone();
    harmonics.mesh.harmonics = cfg.mesh.harmonics / 2;
    let (sp_h, _) = mesh_stiffness(&s, &harmonics.mesh);
    assert_ne!(sp_h.model.series.cos.len(), direct.0.model.series.cos.len());
    epicycle_gear::clear_stiffness_memo();
    assert_eq!(mesh_stiffness(&s, &cfg.mesh), direct);
}

/// Mean stiffness per face width in N/(mm um) (1 N/(mm um) = 1e6 N/m per mm).
fn per_width(c: &epicycle_gear::MeshStiffnessCurve) -> f64 {
    c.mean() / (c.face_width * 1e3) / 1e6
}

#[test]
fn mean_stiffness_per_width_of_a_standard_pair_is_in_the_iso_range() {
    // A standard, unshifted steel pair 20/40, m = 2: ISO 6336-1 gives c_gamma about 20
    // N/(mm um) (range about 10-25); the energy method with foundation lies somewhat below.
    let (cfg, s) = valid_set_of(
        "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 20\n[gear.planet]\nteeth = 40\nprofile_shift = 0.0\n[gear.ring]\nteeth = 100\n",
    );
    let (sp, _) = mesh_stiffness(&s, &cfg.mesh);
    let k = per_width(&sp.curve.unwrap());
    assert!((10.0..=25.0).contains(&k), "standard pair: {k} N/(mm um)");
    // The paper's sun-planet pair, with foundation, is in the range too.
    let (cfg, s) = paper_set();
    let (sp, rp) = mesh_stiffness(&s, &cfg.mesh);
    let k_sp = per_width(sp.curve.as_ref().unwrap());
    assert!(
        (10.0..=25.0).contains(&k_sp),
        "paper sun-planet: {k_sp} N/(mm um)"
    );
    // The internal pair is stiffer than the external one (conformal contact, ring teeth
    // thickening towards the root), with or without its foundation term.
    let k_rp = per_width(rp.curve.as_ref().unwrap());
    assert!(k_rp > k_sp, "ring-planet {k_rp} vs sun-planet {k_sp}");
    let mut cfg_f = cfg.clone();
    cfg_f.mesh.internal_foundation = true;
    let (_, rp_f) = mesh_stiffness(&s, &cfg_f.mesh);
    assert!(per_width(rp_f.curve.as_ref().unwrap()) > k_sp);
}

#[test]
fn curve_is_periodic_and_fits_reach_the_papers_r2() {
    let (cfg, s) = paper_set();
    let (sp, rp) = mesh_stiffness(&s, &cfg.mesh);
    for (name, p, paper) in [("sun-planet", &sp, 0.971), ("ring-planet", &rp, 0.964)] {
        let curve = p.curve.as_ref().unwrap();
        let method = sun_planet_method(&s);
        if name == "sun-planet" {
            let (k0, _) = method.mesh_stiffness(0.123);
            let (k1, _) = method.mesh_stiffness(1.123);
            assert!((k0 - k1).abs() <= 1e-9 * k0);
        }
        assert!(
            p.model.r_squared >= paper,
            "{name}: R^2 = {}",
            p.model.r_squared
        );
        // The series evaluated through its table agrees with the exact series.
        for i in 0..50 {
            let t = i as f64 / 50.0 + 0.0037;
            let exact = p.model.series.eval(t);
            assert!(
                (p.model.eval(t) - exact).abs() < 1e-6 * curve.mean(),
                "{name} at {t}"
            );
        }
    }
}

#[test]
fn table_model_reproduces_the_energy_curve_at_its_nodes() {
    let (mut cfg, s) = paper_set();
    cfg.mesh.stiffness_model = epicycle_params::StiffnessModel::Table;
    let (sp, _) = mesh_stiffness(&s, &cfg.mesh);
    let curve = sp.curve.unwrap();
    let n = curve.samples.len();
    for (i, k) in curve.samples.iter().enumerate() {
        let t = sp.model.eval(i as f64 / n as f64);
        assert!((t / k - 1.0).abs() < 1e-6, "node {i}: {t} vs {k}");
    }
}

#[test]
fn internal_foundation_option_lowers_the_ring_stiffness() {
    let (mut cfg, s) = paper_set();
    let (_, without) = mesh_stiffness(&s, &cfg.mesh);
    cfg.mesh.internal_foundation = true;
    let (_, with) = mesh_stiffness(&s, &cfg.mesh);
    assert!(with.model.mean < without.model.mean);
}

#[test]
fn constant_stiffness_replaces_the_energy_method() {
    let (mut cfg, s) = paper_set();
    cfg.mesh.sun_planet_stiffness_n_per_m = Some(5e8);
    let (sp, _) = mesh_stiffness(&s, &cfg.mesh);
    assert!(sp.curve.is_none());
    assert_eq!(sp.model.eval(0.37), 5e8);
}
