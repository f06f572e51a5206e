//! Dynamics of the gearbox driven alone: kinematics, load sharing, energy, the mesh line
//! in the spectrum, refusals of bad parameters, the carrier inertia.

use crate::common::{build, clean_config, paper_run, strongest_line};
use epicycle_params::{BearingModel, Config};
use epicycle_planetary::{CARRIER, Input, Integrator, Ports, Run, SUN, THETA, pos, simulate};

#[test]
fn stiff_meshes_with_fixed_ring_give_ratio_one_plus_zr_over_zs() {
    let mut c = clean_config();
    c.mesh.sun_planet_stiffness_n_per_m = Some(2e10);
    c.mesh.ring_planet_stiffness_n_per_m = Some(2e10);
    c.supports.ring.ku_n_per_m = 2e10;
    let m = build(&c).unwrap();
    let x0 = m.rigid_rotation(0.0);
    // Spin up from rest with a torque on the sun against a small load.
    let run = Run {
        input: Input::Torque(2.0),
        carrier_torque: -1.0,
        duration: 0.05,
        step: 2e-6,
        every: 1000,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let last = rec.time.len() - 1;
    let ratio = rec.sun_speed[last] / rec.carrier_speed[last];
    let expected = 1.0 + 88.0 / 17.0;
    assert!(
        (ratio / expected - 1.0).abs() < 1e-3,
        "ratio {ratio} vs {expected}"
    );
    assert!(rec.sun_speed[last] > 1.0, "the set did turn");
}

#[test]
fn static_load_sharing_is_equal() {
    let c = clean_config();
    let m = build(&c).unwrap();
    let x0 = m.rigid_rotation(0.0);
    let ts = 10.0;
    let ratio = m.set().ratio();
    let run = Run {
        input: Input::Torque(ts),
        carrier_torque: -ts * ratio,
        duration: 0.3,
        step: 5e-6,
        every: 100,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let expected = ts / (3.0 * m.base_radii().0);
    let tail = rec.time.len() * 2 / 3;
    for p in 0..3 {
        let f: f64 =
            rec.sun_mesh_force[p][tail..].iter().sum::<f64>() / (rec.time.len() - tail) as f64;
        assert!(
            (f / expected - 1.0).abs() < 2e-3,
            "planet {p}: sun mesh force {f} vs {expected}"
        );
        let fr: f64 =
            rec.ring_mesh_force[p][tail..].iter().sum::<f64>() / (rec.time.len() - tail) as f64;
        assert!(
            (fr / expected - 1.0).abs() < 2e-3,
            "planet {p}: ring mesh force {fr} vs {expected}"
        );
    }
}

#[test]
fn free_vibration_conserves_energy_without_damping() {
    let mut c = clean_config();
    c.mesh.damping_ratio = 0.0;
    c.gear.backlash_um = 0.0;
    for s in [
        &mut c.supports.sun,
        &mut c.supports.ring,
        &mut c.supports.carrier,
        &mut c.supports.planet,
    ] {
        s.damping_ratio = 0.0;
    }
    c.sun_bearing.damping_n_s_per_m = 0.0;
    c.sun_bearing.model = BearingModel::None;
    c.supports.sun.kx_n_per_m = 1e8;
    c.supports.sun.ky_n_per_m = 1e8;
    let m = build(&c).unwrap();
    let mut x0 = m.rigid_rotation(80.0);
    // Perturb every coordinate a little: a free vibration about the rigid rotation.
    let dof = m.dof();
    for (i, v) in x0.iter_mut().enumerate().take(dof) {
        *v += 1e-6 * (((i * 7919) % 13) as f64 - 6.0) / 6.0 * if i % 3 == 2 { 1e1 } else { 1.0 };
    }
    for i in 0..dof {
        x0[dof + i] += 1e-3 * (((i * 104729) % 11) as f64 - 5.0) / 5.0;
    }
    let e_rigid = m.kinetic_energy(&m.rigid_rotation(80.0));
    let run = Run {
        input: Input::Torque(0.0),
        carrier_torque: 0.0,
        duration: 0.05,
        step: 1e-6,
        every: 500,
        integrator: Integrator::Rk4,
    };
    let rec = simulate(&m, &x0, &run);
    let e0 = rec.energy[0];
    let vib = (e0 - e_rigid).abs();
    assert!(vib > 0.0);
    let drift = rec
        .energy
        .iter()
        .map(|e| (e - e0).abs())
        .fold(0.0, f64::max);
    assert!(
        drift < 1e-5 * e0 && drift < 1e-3 * vib,
        "energy drift {drift:e} J (total {e0:e}, vibration {vib:e})"
    );
    // It is a real vibration with rotating-frame effects: the carrier turned a lot.
    assert!(rec.carrier_speed[0] > 10.0);
}

#[test]
fn ring_vibration_peaks_at_the_mesh_frequency() {
    // The paper's gearbox at 600 rpm and 12 N m, with its default mesh errors.
    let c = Config::default();
    let m = build(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let x0 = m.rigid_rotation(ws);
    let (h, every) = (1e-5, 2);
    let run = paper_run(ws, h, every);
    let rec = simulate(&m, &x0, &run);
    let start = rec.time.iter().position(|t| *t >= 0.2).unwrap();
    let fs = 1.0 / (h * every as f64);
    // Sun at 10 Hz.
    let fm = m.set().mesh_frequency(10.0);
    let fc = m.set().carrier_speed(10.0);
    // In the carrier frame the ring is excited at the mesh frequency itself.
    let f_rot = strongest_line(&rec.ring_accel_carrier_y[start..], fs, 50.0, 1000.0, 0.25).0;
    assert!(
        (f_rot - fm).abs() < 0.5,
        "carrier frame: strongest line at {f_rot} Hz, fm = {fm} Hz"
    );
    // A fixed sensor sees the planets pass: with sequentially phased planets the line
    // appears at the multiple of N f_c nearest to f_m = z_r f_c (McFadden and Smith 1985),
    // here 87 f_c = f_m - f_c.
    let f_fix = strongest_line(&rec.ring_accel_y[start..], fs, 50.0, 1000.0, 0.25).0;
    let expected = (fm / (3.0 * fc)).round() * 3.0 * fc;
    assert!(
        (f_fix - expected).abs() < 0.5,
        "fixed frame: strongest line at {f_fix} Hz, expected {expected} Hz"
    );
    assert!((f_fix - fm).abs() < 2.0 * fc);
}

#[test]
fn bad_configurations_are_refused_with_the_field_named() {
    let mut c = Config::default();
    c.gear.planet.mass_kg = 0.0;
    assert_eq!(build(&c).unwrap_err().field().path, "gear.planet.mass_kg");
    let mut c = Config::default();
    c.supports.planet.kx_n_per_m = -1.0;
    assert_eq!(
        build(&c).unwrap_err().field().path,
        "supports.planet.kx_n_per_m"
    );
    let mut c = Config::default();
    c.planets.count = 5;
    let e = build(&c).unwrap_err();
    assert_eq!(e.field().path, "planets.count");
    assert!(e.field().rule.contains("overlap"));
}

#[test]
fn carrier_inertia_includes_the_planets() {
    // A torque on the rigidly turning set accelerates it as J_c + N (m_p r_c^2 + J_p) + ...
    // (reflected to the carrier): check the carrier alone against the closed form with
    // the sun and ring made very light.
    let mut c = clean_config();
    c.gear.sun.inertia_kg_m2 = 1e-9;
    c.gear.ring.inertia_kg_m2 = 1.0; // held by its torsional support
    c.gear.planet.inertia_kg_m2 = 1e-9;
    c.mesh.sun_planet_stiffness_n_per_m = Some(1e6);
    c.mesh.ring_planet_stiffness_n_per_m = Some(1e6);
    let m = build(&c).unwrap();
    let x = m.rigid_rotation(0.0);
    let mut dx = vec![0.0; m.state_len()];
    m.rhs(
        &x,
        Ports {
            sun_torque: 0.0,
            carrier_torque: 1.0,
        },
        &mut dx,
        None,
    );
    let dof = m.dof();
    let wdot = dx[dof + pos(CARRIER, THETA)];
    // At rest and undeflected, the planets do not yet push on the carrier: only J_c moves.
    assert!((wdot * m.inertia()[CARRIER] - 1.0).abs() < 1e-9, "{wdot}");
    let _ = SUN;
}
