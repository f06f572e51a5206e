//! Behaviour of the gear crate: geometry, checks, stiffness, fit, phasing.

use epicycle_gear::{MeshPhases, PlanetarySet};
use epicycle_gear::{ToothBeam, closed_form_compliance};
use epicycle_gear::{mesh_stiffness, sun_planet_method};
use epicycle_params::{Config, load_str};

fn paper_set() -> (Config, PlanetarySet) {
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).expect("the paper's set is valid");
    (cfg, set)
}

fn set_of(text: &str) -> Result<PlanetarySet, epicycle_gear::GearError> {
    let cfg = load_str(text, "t.toml").expect("parameters parse");
    PlanetarySet::from_params(&cfg.gear, &cfg.planets)
}

mod geometry {
    use super::*;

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
        let cfg = load_str(
            "[gear]\nmodule_mm = 1.0\nworking_center_distance_mm = 30.0\n[gear.sun]\nteeth = 20\nbody_radius_mm = 5.0\n[gear.planet]\nteeth = 40\nprofile_shift = 0.0\nbody_radius_mm = 10.0\n[gear.ring]\nteeth = 100\n[planets]\ncount = 3\n",
            "s.toml",
        )
        .unwrap();
        let s = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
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
}

mod checks {
    use super::*;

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
}

mod stiffness {
    use super::*;

    #[test]
    fn beam_integral_matches_eqs_2_to_4_when_root_is_on_base() {
        // z = 41, x chosen so that r_f = r_b: x = h_f* - z (1 - cos alpha) / 2.
        let z = 41.0;
        let x = 1.25 - z * (1.0 - 20f64.to_radians().cos()) / 2.0;
        let cfg = load_str(
            &format!("[gear]\nworking_center_distance_mm = 62.0\n[gear.sun]\nteeth = 21\n[gear.planet]\nteeth = 41\nprofile_shift = {x}\n[gear.ring]\nteeth = 103\n[planets]\ncount = 4\n"),
            "b.toml",
        )
        .unwrap();
        let s = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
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
        let cfg = load_str(
            "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 20\n[gear.planet]\nteeth = 40\nprofile_shift = 0.0\n[gear.ring]\nteeth = 100\n",
            "s.toml",
        )
        .unwrap();
        let s = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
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
}

mod phasing {
    use super::*;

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
}

mod errors {
    use super::*;
    use epicycle_gear::MeshErrors;

    #[test]
    fn eq14_terms_and_amplitudes() {
        let (mut cfg, s) = paper_set();
        cfg.mesh_error.sun_planet_mesh_um = 2.0;
        cfg.mesh_error.planet_runout_um = 0.0;
        cfg.mesh_error.sun_runout_um = 0.0;
        let e = MeshErrors::new(
            &cfg.mesh_error,
            &s.planet_angles,
            s.sun_planet.working_pressure_angle,
            s.ring_planet.working_pressure_angle,
        );
        let peak = (0..1000)
            .map(|i| e.sun_planet(0, i as f64 / 1000.0, 0.0, 0.0).abs())
            .fold(0.0, f64::max);
        assert!((peak - 2e-6).abs() < 1e-10);
        // Runout term: once per planet revolution.
        cfg.mesh_error.sun_planet_mesh_um = 0.0;
        cfg.mesh_error.planet_runout_um = 4.0;
        let e = MeshErrors::new(
            &cfg.mesh_error,
            &s.planet_angles,
            s.sun_planet.working_pressure_angle,
            s.ring_planet.working_pressure_angle,
        );
        let a = e.sun_planet(1, 0.3, 0.7, 0.0);
        let b = e.sun_planet(1, 0.9, 0.7 + std::f64::consts::TAU, 0.0);
        assert!((a - b).abs() < 1e-15);
        let alpha = s.sun_planet.working_pressure_angle;
        assert!(
            (e.sun_planet(0, 0.0, alpha, 0.0)).abs() < 1e-15,
            "zero where theta_p = alpha_s"
        );
    }
}
