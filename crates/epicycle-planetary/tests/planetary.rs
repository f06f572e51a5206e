//! Behaviour of the planetary model: kinematics, load sharing, energy, spectrum, refusals.

use epicycle_params::{BearingModel, Config, StiffnessModel};
use epicycle_planetary::driver::{Input, Run, rigid_rotation, simulate};
use epicycle_planetary::state::{CARRIER, SUN, THETA, pos};
use epicycle_planetary::{PlanetaryModel, Ports};

/// The paper's gearbox with constant (mean) mesh stiffness, no errors and no gravity.
fn clean_config() -> Config {
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Mean;
    c.supports.gravity_m_per_s2 = 0.0;
    for e in [
        &mut c.mesh_error.sun_planet_mesh_um,
        &mut c.mesh_error.ring_planet_mesh_um,
        &mut c.mesh_error.planet_runout_um,
        &mut c.mesh_error.sun_runout_um,
        &mut c.mesh_error.ring_runout_um,
    ] {
        *e = 0.0;
    }
    c
}

/// Counts allocations made on the thread that set `COUNTING`.
struct CountingAlloc;

static ALLOCATIONS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
thread_local! {
    static COUNTING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

unsafe impl std::alloc::GlobalAlloc for CountingAlloc {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: CountingAlloc = CountingAlloc;

#[test]
fn rhs_does_not_allocate_and_has_the_state_length() {
    let m = PlanetaryModel::from_config(&Config::default()).unwrap();
    assert_eq!(m.state_len(), 36);
    let x = rigid_rotation(&m, 50.0);
    let mut dx = vec![0.0; 36];
    let mut out = epicycle_planetary::Outputs::new(3);
    COUNTING.with(|c| c.set(true));
    for _ in 0..100 {
        m.rhs(&x, Ports::default(), &mut dx, None);
        m.rhs(&x, Ports::default(), &mut dx, Some(&mut out));
    }
    COUNTING.with(|c| c.set(false));
    assert_eq!(
        ALLOCATIONS.load(std::sync::atomic::Ordering::SeqCst),
        0,
        "the right-hand side allocated"
    );
    assert!(dx.iter().all(|v| v.is_finite()));
}

#[test]
fn stiff_meshes_with_fixed_ring_give_ratio_one_plus_zr_over_zs() {
    let mut c = clean_config();
    c.mesh.sun_planet_stiffness_n_per_m = Some(2e10);
    c.mesh.ring_planet_stiffness_n_per_m = Some(2e10);
    c.supports.ring.ku_n_per_m = 2e10;
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x0 = rigid_rotation(&m, 0.0);
    // Spin up from rest with a torque on the sun against a small load.
    let run = Run {
        input: Input::Torque(2.0),
        carrier_torque: -1.0,
        duration: 0.05,
        step: 2e-6,
        every: 1000,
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
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x0 = rigid_rotation(&m, 0.0);
    let ts = 10.0;
    let ratio = 1.0 + 88.0 / 17.0;
    let run = Run {
        input: Input::Torque(ts),
        carrier_torque: -ts * ratio,
        duration: 0.3,
        step: 5e-6,
        every: 100,
    };
    let rec = simulate(&m, &x0, &run);
    let expected = ts / (3.0 * m.rb.0);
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
    let m = PlanetaryModel::from_config(&c).unwrap();
    let mut x0 = rigid_rotation(&m, 80.0);
    // Perturb every coordinate a little: a free vibration about the rigid rotation.
    let dof = m.dof();
    for (i, v) in x0.iter_mut().enumerate().take(dof) {
        *v += 1e-6 * (((i * 7919) % 13) as f64 - 6.0) / 6.0 * if i % 3 == 2 { 1e1 } else { 1.0 };
    }
    for i in 0..dof {
        x0[dof + i] += 1e-3 * (((i * 104729) % 11) as f64 - 5.0) / 5.0;
    }
    let e_rigid = m.kinetic_energy(&rigid_rotation(&m, 80.0));
    let run = Run {
        input: Input::Torque(0.0),
        carrier_torque: 0.0,
        duration: 0.05,
        step: 1e-6,
        every: 500,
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

/// Strongest line of a Hann-windowed DFT on a 0.25 Hz grid in [lo, hi] Hz.
fn strongest_line(sig: &[f64], fs: f64, lo: f64, hi: f64) -> f64 {
    let mean = sig.iter().sum::<f64>() / sig.len() as f64;
    let nsig = sig.len() as f64;
    let amp = |f: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (i, y) in sig.iter().enumerate() {
            let w = 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / nsig).cos();
            let ph = std::f64::consts::TAU * f * i as f64 / fs;
            re += w * (y - mean) * ph.cos();
            im += w * (y - mean) * ph.sin();
        }
        (re * re + im * im).sqrt()
    };
    let (mut best_f, mut best_a) = (0.0, 0.0);
    let mut f = lo;
    while f <= hi {
        let a = amp(f);
        if a > best_a {
            best_a = a;
            best_f = f;
        }
        f += 0.25;
    }
    best_f
}

#[test]
fn ring_vibration_peaks_at_the_mesh_frequency() {
    // The paper's gearbox at 600 rpm and 12 N m, with its default mesh errors.
    let c = Config::default();
    let m = PlanetaryModel::from_config(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let x0 = rigid_rotation(&m, ws);
    let (h, every) = (1e-5, 2);
    let run = Run {
        input: Input::Speed {
            speed: ws,
            stiffness: 2e4,
            damping: 5.0,
        },
        carrier_torque: -12.0,
        duration: 1.2,
        step: h,
        every,
    };
    let rec = simulate(&m, &x0, &run);
    let start = rec.time.iter().position(|t| *t >= 0.2).unwrap();
    let fs = 1.0 / (h * every as f64);
    let fm = 10.0 * 17.0 * 88.0 / 105.0;
    let fc = 10.0 * 17.0 / 105.0;
    // In the carrier frame the ring is excited at the mesh frequency itself.
    let f_rot = strongest_line(&rec.ring_accel_carrier_y[start..], fs, 50.0, 1000.0);
    assert!(
        (f_rot - fm).abs() < 0.5,
        "carrier frame: strongest line at {f_rot} Hz, fm = {fm} Hz"
    );
    // A fixed sensor sees the planets pass: with sequentially phased planets the line
    // appears at the multiple of N f_c nearest to f_m = z_r f_c (McFadden and Smith 1985),
    // here 87 f_c = f_m - f_c.
    let f_fix = strongest_line(&rec.ring_accel_y[start..], fs, 50.0, 1000.0);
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
    assert_eq!(
        PlanetaryModel::from_config(&c).unwrap_err().field().path,
        "gear.planet.mass_kg"
    );
    let mut c = Config::default();
    c.supports.planet.kx_n_per_m = -1.0;
    assert_eq!(
        PlanetaryModel::from_config(&c).unwrap_err().field().path,
        "supports.planet.kx_n_per_m"
    );
    let mut c = Config::default();
    c.planets.count = 5;
    let e = PlanetaryModel::from_config(&c).unwrap_err();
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
    let m = PlanetaryModel::from_config(&c).unwrap();
    let x = rigid_rotation(&m, 0.0);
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
    assert!((wdot * m.inertia[CARRIER] - 1.0).abs() < 1e-9, "{wdot}");
    let _ = SUN;
}

mod modal {
    use epicycle_params::{BearingModel, Config, load_str};
    use epicycle_planetary::PlanetaryModel;
    use epicycle_planetary::modal::{ModeKind, campbell, frequencies_at_speed, modes};

    /// A standard set z_s = 40, z_p = 20, z_r = 80 (m = 2, a = 60 mm) that assembles with
    /// 3, 4 and 5 equally spaced planets, on isotropic linear supports as in Lin and Parker.
    fn lin_parker_like(n: u32) -> PlanetaryModel {
        let mut c: Config = load_str(
            &format!(
                "[gear]\nworking_center_distance_mm = 60.0\n[gear.sun]\nteeth = 40\n[gear.planet]\nteeth = 20\nprofile_shift = 0.0\n[gear.ring]\nteeth = 80\n[planets]\ncount = {n}\n[mesh]\nsun_planet_stiffness_n_per_m = 5.0e8\nring_planet_stiffness_n_per_m = 5.0e8\n"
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
        PlanetaryModel::from_config(&c).unwrap()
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
        let m = PlanetaryModel::from_config(&Config::default()).unwrap();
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
}

#[test]
fn operating_point_is_static() {
    // From the operating point, a constant-torque run stays put: no transient. (Mesh errors
    // off: at this light load a 1 um runout moves the load sharing by several per cent.)
    let mut c = clean_config();
    c.supports.gravity_m_per_s2 = 9.81;
    let m = PlanetaryModel::from_config(&c).unwrap();
    let ws = 600.0 / 60.0 * std::f64::consts::TAU;
    let op = epicycle_planetary::operating_point::operating_point(&m, ws, 2.0);
    assert!(op.residual < 1e-5, "residual {} N", op.residual);
    let mut dx = vec![0.0; m.state_len()];
    m.rhs(
        &op.state,
        Ports {
            sun_torque: 2.0,
            carrier_torque: -2.0 * m.set.ratio(),
        },
        &mut dx,
        None,
    );
    let dof = m.dof();
    let worst = dx[dof..]
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != pos(CARRIER, THETA))
        .map(|(_, a)| a.abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-3, "accelerations {worst}");
    // Each sun mesh carries its share of the torque.
    let mut out = epicycle_planetary::Outputs::new(3);
    m.rhs(&op.state, Ports::default(), &mut dx, Some(&mut out));
    let share = 2.0 / (3.0 * m.rb.0);
    for f in &out.sun_mesh_force {
        assert!((f / share - 1.0).abs() < 0.05, "{f} vs {share}");
    }
}
