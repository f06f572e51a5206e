//! Natural modes (Lin and Parker), the free train's rigid-body mode, gyroscopic
//! frequencies and Campbell data.

use crate::common::build;
use epicycle_params::{BearingModel, Config, load_str};
use epicycle_planetary::PlanetaryModel;
use epicycle_planetary::{
    C64, ModeKind, campbell, frequencies_at_speed, mac, modes, modes_at_speed, normal_modes,
};

/// A standard set z_s = 40, z_p = 20, z_r = 80 (m = 2, a = 60 mm) that assembles with
/// 3, 4 and 5 equally spaced planets, on isotropic linear supports as in Lin and Parker.
fn lin_parker_like(n: u32) -> PlanetaryModel {
    let mut c: Config = load_str(
        &format!(
            "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 40\n[gear.planet]\nteeth = 20\nprofile_shift = 0.0\nbody_radius_mm = 12.0\n[gear.ring]\nteeth = 80\n[planets]\ncount = {n}\n[mesh]\nsun_planet_stiffness_n_per_m = 5.0e8\nring_planet_stiffness_n_per_m = 5.0e8\n"
        ),
        "lp.toml",
    )
    .unwrap();
    c.sun_bearing.model = BearingModel::None;
    c.supports.gravity_m_per_s2 = 0.0;
    c.supports.sun.kx_n_per_m = 1e8;
    c.supports.sun.ky_n_per_m = 1e8;
    c.supports.sun.ku_n_per_m = 1e8;
    c.supports.carrier.ku_n_per_m = 1e8;
    build(&c).unwrap()
}

#[test]
fn modal_structure_of_lin_and_parker_for_3_4_5_planets() {
    for n in [3usize, 4, 5] {
        let m = lin_parker_like(n as u32);
        let a = modes(&m);
        assert_eq!(a.modes.len(), 3 * (n + 3), "N = {n}");
        let count = |k: ModeKind| a.modes.iter().filter(|m| m.kind == k).count();
        assert_eq!(
            count(ModeKind::Mixed),
            0,
            "N = {n}: {:?}",
            a.modes
                .iter()
                .map(|m| (m.frequency_hz, m.kind))
                .collect::<Vec<_>>()
        );
        assert_eq!(count(ModeKind::RigidBody), 0);
        assert_eq!(count(ModeKind::Rotational), 6, "N = {n}");
        assert_eq!(count(ModeKind::Translational), 12, "N = {n}");
        assert_eq!(count(ModeKind::Planet), 3 * (n - 3), "N = {n}");
        for mode in &a.modes {
            let expected = match mode.kind {
                ModeKind::Rotational => 1,
                ModeKind::Translational => 2,
                ModeKind::Planet => n - 3,
                _ => unreachable!(),
            };
            assert_eq!(
                mode.multiplicity, expected,
                "N = {n}, {} Hz {:?}",
                mode.frequency_hz, mode.kind
            );
            // Central members: translation only in translational modes, rotation only in rotational ones.
            let s = &mode.shape;
            let norm = s.iter().map(|v| v * v).sum::<f64>().sqrt();
            let trans = (0..3)
                .map(|b| s[3 * b].hypot(s[3 * b + 1]))
                .fold(0.0, f64::max)
                / norm;
            let rot = (0..3).map(|b| s[3 * b + 2].abs()).fold(0.0, f64::max) / norm;
            match mode.kind {
                ModeKind::Rotational => assert!(trans < 1e-5),
                ModeKind::Translational => assert!(rot < 1e-5),
                ModeKind::Planet => assert!(trans < 1e-5 && rot < 1e-5),
                _ => {}
            }
        }
    }
}

#[test]
fn free_train_has_one_rigid_body_mode() {
    let m = build(&Config::default()).unwrap();
    let a = modes(&m);
    assert_eq!(a.modes.len(), 18);
    assert_eq!(
        a.modes
            .iter()
            .filter(|m| m.kind == ModeKind::RigidBody)
            .count(),
        1
    );
    assert!(a.modes[1].frequency_hz > 10.0);
}

#[test]
fn gyroscopic_frequencies_reduce_to_the_static_ones_at_zero_speed() {
    let m = lin_parker_like(3);
    let f0: Vec<f64> = modes(&m).modes.iter().map(|m| m.frequency_hz).collect();
    let fz = frequencies_at_speed(&m, 0.0);
    assert_eq!(fz.len(), f0.len());
    for (a, b) in f0.iter().zip(&fz) {
        assert!((a - b).abs() < 1e-4 * a.max(1.0), "{a} vs {b}");
    }
    // At speed the translational pairs split (gyroscopic coupling).
    let fs = frequencies_at_speed(&m, 150.0);
    let split = f0
        .iter()
        .zip(&fs)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(split > 1e-3, "no speed effect: {split}");
    let c = campbell(&m, &[0.0, 1500.0], 3);
    assert_eq!(c.mesh_harmonics_hz[1].len(), 3);
    assert!((c.mesh_harmonics_hz[1][0] - 25.0 * 40.0 * 80.0 / 120.0).abs() < 1e-9);
}

/// Groups of static modes closer than `rel` in frequency (degenerate or nearly so).
fn close_groups(f: &[f64], rel: f64) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (i, &fi) in f.iter().enumerate() {
        match groups.last_mut() {
            Some(g) if (fi - f[*g.last().unwrap()]).abs() <= rel * fi => g.push(i),
            _ => groups.push(vec![i]),
        }
    }
    groups
}

#[test]
fn tracked_modes_at_zero_speed_are_the_static_ones() {
    for m in [lin_parker_like(3), build(&Config::default()).unwrap()] {
        let f0: Vec<f64> = modes(&m).modes.iter().map(|m| m.frequency_hz).collect();
        let at = modes_at_speed(&m, 0.0);
        assert_eq!(at.frequency_hz.len(), f0.len());
        for (k, (a, b)) in f0.iter().zip(&at.frequency_hz).enumerate() {
            assert!(
                (a - b).abs() < 1e-4 * a.max(1.0),
                "mode {}: {a} vs {b}",
                k + 1
            );
        }
    }
}

#[test]
fn tracked_modes_are_continuous_at_a_small_speed() {
    for (name, m) in [
        ("lin-parker", lin_parker_like(3)),
        ("default", build(&Config::default()).unwrap()),
    ] {
        let a = modes(&m);
        let f0: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
        let (_, phi, mass) = normal_modes(&m);
        // 5 rpm at the sun
        let wc = m.set().carrier_speed(5.0 / 60.0 * std::f64::consts::TAU);
        let at = modes_at_speed(&m, wc);
        assert_eq!(a.modes[0].kind == ModeKind::RigidBody, name == "default");
        if name == "default" {
            assert_eq!(at.frequency_hz[0], 0.0, "the rigid mode stays first");
        }
        for g in close_groups(&f0, 1e-3) {
            for &k in &g {
                let (fs, fz) = (at.frequency_hz[k], f0[k]);
                assert!(
                    (fs - fz).abs() <= 1e-3 * fz.max(1.0),
                    "{name} mode {}: {fz} Hz at rest, {fs} Hz at speed",
                    k + 1
                );
                let c: Vec<f64> = g
                    .iter()
                    .map(|&i| {
                        let p = phi.column(i).map(|x| C64::new(x, 0.0));
                        mac(&mass, &p, &at.shapes[k])
                    })
                    .collect();
                if g.len() == 1 {
                    assert!(c[0] > 0.9, "{name} mode {}: MAC {}", k + 1, c[0]);
                } else {
                    // A close group keeps its subspace: the MAC with the group's static
                    // shapes (M-orthonormal) adds up to the share in their span.
                    let share: f64 = c.iter().sum();
                    assert!(share > 0.9, "{name} mode {} in {g:?}: {c:?}", k + 1);
                }
            }
        }
    }
}

#[test]
fn campbell_columns_follow_the_modes() {
    let m = build(&Config::default()).unwrap();
    let f0: Vec<f64> = modes(&m).modes.iter().map(|m| m.frequency_hz).collect();
    let speeds: Vec<f64> = (0..=40).map(|i| 2000.0 * i as f64 / 40.0).collect();
    let c = campbell(&m, &speeds, 5);
    assert_eq!(c.natural_hz.len(), speeds.len());
    for (row, rpm) in c.natural_hz.iter().zip(&speeds) {
        assert_eq!(row.len(), f0.len(), "{rpm} rpm");
        assert!(row.iter().all(|f| f.is_finite()), "{rpm} rpm: {row:?}");
        assert_eq!(row[0], 0.0, "{rpm} rpm: the rigid mode is first");
    }
    for (k, &fz) in f0.iter().enumerate() {
        assert!((c.natural_hz[0][k] - fz).abs() < 1e-4 * fz.max(1.0));
        for (pair, rpm) in c.natural_hz.windows(2).zip(&speeds[1..]) {
            let (a, b) = (pair[0][k], pair[1][k]);
            assert!(
                (a - b).abs() <= 2e-3 * fz,
                "mode {} jumps from {a} to {b} Hz at {rpm} rpm",
                k + 1
            );
        }
    }
    // The single-speed track lands on the sweep's column values.
    let wc = m.set().carrier_speed(1200.0 / 60.0 * std::f64::consts::TAU);
    let at = modes_at_speed(&m, wc);
    let row = &c.natural_hz[24];
    for (k, (a, b)) in at.frequency_hz.iter().zip(row).enumerate() {
        assert!(
            (a - b).abs() < 1e-6 * f0[k].max(1.0),
            "mode {}: {a} vs {b}",
            k + 1
        );
    }
}

#[test]
fn degenerate_pairs_split_continuously_along_a_sweep() {
    // Isotropic supports, equally spaced planets: the translational modes (and for five
    // planets the planet modes) are exact pairs at rest, split by the gyroscopic terms.
    for n in [3u32, 5] {
        let m = lin_parker_like(n);
        let a = modes(&m);
        let f0: Vec<f64> = a.modes.iter().map(|m| m.frequency_hz).collect();
        let speeds: Vec<f64> = (0..=40).map(|i| 3000.0 * i as f64 / 40.0).collect();
        let c = campbell(&m, &speeds, 3);
        let last = c.natural_hz.last().unwrap();
        for (k, mode) in a.modes.iter().enumerate() {
            for (pair, rpm) in c.natural_hz.windows(2).zip(&speeds[1..]) {
                let (x, y) = (pair[0][k], pair[1][k]);
                assert!(
                    (x - y).abs() <= 2e-3 * f0[k],
                    "N = {n}: mode {} jumps from {x} to {y} Hz at {rpm} rpm",
                    k + 1
                );
            }
            if mode.multiplicity == 2 && k + 1 < f0.len() && (f0[k + 1] - f0[k]) < 1e-6 * f0[k] {
                // the pair splits, the lower mode to the lower frequency
                assert!(
                    last[k] < last[k + 1],
                    "N = {n}: pair {}/{}: {} and {} Hz at speed",
                    k + 1,
                    k + 2,
                    last[k],
                    last[k + 1]
                );
            }
        }
    }
}
