//! The right-hand side: it never allocates, and it agrees with the scalar reference model
//! ([`epicycle_planetary::reference`]) to rounding.

use crate::common::{build, clean_config};
use epicycle_params::{BearingModel, Config, StiffnessModel};
use epicycle_planetary::{
    BearingDefect, CARRIER, DefectProfile, PlanetaryModel, Ports, Reference, SUN, THETA, flatten,
    pos,
};
use epicycle_testkit::alloc::count_allocations;
use epicycle_testkit::rng::SplitMix64;

#[test]
fn rhs_does_not_allocate_and_has_the_state_length() {
    let m = build(&Config::default()).unwrap();
    assert_eq!(m.state_len(), 36);
    let x = m.rigid_rotation(50.0);
    let mut dx = vec![0.0; 36];
    let mut out = epicycle_planetary::Outputs::new(3);
    let ((), allocations) = count_allocations(|| {
        for _ in 0..100 {
            m.rhs(&x, Ports::default(), &mut dx, None);
            m.rhs(&x, Ports::default(), &mut dx, Some(&mut out));
        }
    });
    assert_eq!(allocations, 0, "the right-hand side allocated");
    assert!(dx.iter().all(|v| v.is_finite()));
}

/// Every model the comparison with the reference runs on: N = 3 to 6, the three stiffness
/// models, with and without the Hertz bearing (with and without clearance, with local
/// defects), with and without gravity, and the linearised model of the modal analysis.
fn comparison_models() -> Vec<(String, PlanetaryModel)> {
    let mut v = Vec::new();
    let mut add = |name: &str, c: Config| {
        v.push((name.to_string(), build(&c).unwrap()));
    };
    add("default", Config::default());
    let mut c = Config::default();
    c.sun_bearing.clearance_um = 3.0;
    add("bearing clearance", c);
    let mut c = Config::default();
    c.sun_bearing.model = BearingModel::None;
    c.supports.sun.kx_n_per_m = 1e8;
    c.supports.sun.ky_n_per_m = 1e8;
    c.supports.sun.ku_n_per_m = 1e7;
    c.supports.sun.damping_ratio = 0.05;
    c.supports.carrier.ku_n_per_m = 1e6;
    add("no hertz bearing", c);
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Table;
    c.supports.gravity_m_per_s2 = 0.0;
    add("table stiffness, no gravity", c);
    let mut c = clean_config();
    c.supports.gravity_m_per_s2 = 9.81;
    c.sun_bearing.clearance_um = 1.0;
    add("mean stiffness, no errors", c);
    for n in [3u32, 4, 5, 6] {
        let mut c: Config = epicycle_params::load_str(
            &format!(
                "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 40\n[gear.planet]\nteeth = 20\nprofile_shift = 0.0\nbody_radius_mm = 12.0\n[gear.ring]\nteeth = 80\n[planets]\ncount = {n}\n"
            ),
            "set.toml",
        )
        .unwrap();
        c.mesh_error.planet_runout_phase_deg = (0..n).map(|i| 10.0 + 65.0 * i as f64).collect();
        c.mesh_error.sun_planet_mesh_phase_deg = 30.0;
        c.mesh_error.ring_planet_mesh_phase_deg = -50.0;
        if n % 2 == 0 {
            c.sun_bearing.clearance_um = 2.0;
        } else {
            c.sun_bearing.model = BearingModel::None;
            c.supports.sun.kx_n_per_m = 2e8;
            c.supports.sun.ky_n_per_m = 1e8;
        }
        if n == 5 {
            c.mesh.stiffness_model = StiffnessModel::Table;
        }
        add(&format!("N = {n}"), c);
    }
    // Local bearing defects, deep enough to unload a ball of the larger deflections.
    let defects = vec![
        BearingDefect::outer_race(-1.3, 1.2e-3, 2e-5),
        BearingDefect::inner_race(0.4, 1e-3, 1e-5).with_profile(DefectProfile::Ramped {
            entry: 0.5,
            exit: 0.2,
        }),
        BearingDefect::rolling_element(2, 0.7, 1e-3, 3e-5),
    ];
    let m = build(&Config::default())
        .unwrap()
        .with_sun_bearing_defects(defects, "bearing_faults")
        .unwrap();
    v.push(("bearing defects".to_string(), m));
    let lin = epicycle_planetary::linearised(&v[0].1);
    v.push(("linearised".to_string(), lin));
    v
}

/// The right-hand side agrees with the reference (the algorithm before it was restructured
/// for speed) to rounding on random states: meshes in contact, in the backlash and in
/// back-flank contact, bearing balls in and out of contact, several speeds, angles and
/// port torques, with and without outputs. Each component is compared relative to its
/// scale, the largest magnitude it takes over the samples of the same model and
/// deflection class. Worst difference observed: see `RHS_TOLERANCE`.
#[test]
fn rhs_matches_the_reference_to_rounding() {
    let mut rng = SplitMix64::new(0x5EED_1234_ABCD_0001);
    let mut worst = (0.0f64, String::new());
    let mut back_contact = 0usize;
    let mut in_backlash = 0usize;
    let mut partly_loaded = 0usize;
    let mut over_defect = 0usize;
    for (name, m) in comparison_models() {
        let reference = Reference::new(&m);
        let len = m.state_len();
        for amp in [3e-7, 3e-6, 3e-5, 1.5e-4] {
            let mut samples = Vec::new();
            for i in 0..240 {
                let ws = [0.0, 62.8, -150.0, 300.0][i % 4];
                let angle = [0.5, 50.0, 2000.0][i % 3];
                let x = random_state(&m, &mut rng, ws, angle, amp);
                let ports = Ports {
                    sun_torque: 30.0 * rng.sym(),
                    carrier_torque: 200.0 * rng.sym(),
                };
                let with_outputs = i % 2 == 0;
                let (mut dx_ref, mut dx) = (vec![0.0; len], vec![f64::NAN; len]);
                let mut o_ref = epicycle_planetary::Outputs::new(m.planets());
                let mut o = epicycle_planetary::Outputs::new(m.planets());
                if with_outputs {
                    reference.rhs(&m, &x, ports, &mut dx_ref, Some(&mut o_ref));
                    m.rhs(&x, ports, &mut dx, Some(&mut o));
                    if let Some(b) = &m.sun_bearing {
                        let l = o_ref.bearing.loaded;
                        partly_loaded += usize::from(l > 0 && l < b.balls);
                        let theta = x[pos(SUN, THETA)];
                        over_defect +=
                            usize::from((0..b.balls).any(|j| b.ball_drop(j, theta) > 0.0));
                    }
                    for d in o_ref
                        .sun_mesh_deflection
                        .iter()
                        .chain(&o_ref.ring_mesh_deflection)
                    {
                        if *d < -m.backlash {
                            back_contact += 1;
                        } else if *d < 0.0 {
                            in_backlash += 1;
                        }
                    }
                } else {
                    reference.rhs(&m, &x, ports, &mut dx_ref, None);
                    m.rhs(&x, ports, &mut dx, None);
                }
                let (a, b) = if with_outputs {
                    (flatten(&dx_ref, Some(&o_ref)), flatten(&dx, Some(&o)))
                } else {
                    (flatten(&dx_ref, None), flatten(&dx, None))
                };
                samples.push((a, b));
            }
            let width = samples.iter().map(|s| s.0.len()).max().unwrap();
            let mut scale = vec![0.0f64; width];
            for (a, _) in &samples {
                for (s, v) in scale.iter_mut().zip(a) {
                    *s = s.max(v.abs());
                }
            }
            for (a, b) in &samples {
                for (j, (u, v)) in a.iter().zip(b).enumerate() {
                    let err = if u == v {
                        0.0
                    } else {
                        (u - v).abs() / scale[j]
                    };
                    assert!(
                        err <= RHS_TOLERANCE,
                        "{name}, deflections {amp:e} m, component {j}: {v:e} vs reference {u:e} \
                         (scale {:e}, relative difference {err:e})",
                        scale[j]
                    );
                    if err > worst.0 {
                        worst = (err, format!("{name}, deflections {amp:e} m, component {j}"));
                    }
                }
            }
        }
    }
    // The samples do reach every branch: back-flank contact, the backlash, bearings with
    // some balls loaded and others not, and balls over a bearing defect.
    assert!(
        back_contact > 100 && in_backlash > 100 && partly_loaded > 100 && over_defect > 50,
        "{back_contact} {in_backlash} {partly_loaded} {over_defect}"
    );
    println!(
        "worst relative difference against the reference: {:e} ({}); {back_contact} {in_backlash} {partly_loaded} {over_defect}",
        worst.0, worst.1
    );
}

/// Largest difference allowed between `PlanetaryModel::rhs` and the reference, relative to
/// each component's scale. Worst observed: 5.5e-14, in the carrier's angular acceleration
/// (N = 4, back-flank deflections), which no longer forms and removes the moments of the
/// fixed-frame forces; mesh forces, deflections and stiffnesses and the other outputs agree
/// within 2e-15.
const RHS_TOLERANCE: f64 = 1e-12;

/// A random state near the rigid rotation at sun speed `ws` and carrier angle up to
/// `angle`, with deflections of about `amp` [m].
fn random_state(
    m: &PlanetaryModel,
    rng: &mut SplitMix64,
    ws: f64,
    angle: f64,
    amp: f64,
) -> Vec<f64> {
    let mut x = m.rigid_rotation(ws);
    let dof = m.dof();
    // Kinematically consistent angles (ring at rest; turned from zero, the angles keep the
    // speeds' ratios), then perturbed.
    let tc = angle * rng.sym();
    let ts = m.set().sun_speed(tc);
    x[pos(CARRIER, THETA)] = tc;
    x[pos(SUN, THETA)] = ts;
    for n in 0..m.planets() {
        x[pos(3 + n, THETA)] = tc + m.set().planet_speed_relative(ts);
    }
    for b in 0..m.planets() + 3 {
        x[3 * b] += amp * rng.sym();
        x[3 * b + 1] += amp * rng.sym();
        x[3 * b + 2] += amp / 0.02 * rng.sym();
        x[dof + 3 * b] += 1e3 * amp * rng.sym();
        x[dof + 3 * b + 1] += 1e3 * amp * rng.sym();
        x[dof + 3 * b + 2] += 1e3 * amp / 0.02 * rng.sym();
    }
    x
}
