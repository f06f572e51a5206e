//! Gear tooth faults and sun-bearing defects at 1200 rpm and 12 N m (`steady-1200`).
//!
//! A damaged tooth strikes once
//! per its own kinematic period, so the envelope of the ring acceleration has lines at the
//! tooth's fault frequency: the sun's N f_m / z_s (50.29 Hz, not the sun shaft's 20 Hz),
//! a planet's f_m / z_p per mesh (8.38 Hz; the tooth meets the sun and the ring, half a
//! planet revolution apart), the ring's N f_m / z_r (= N f_c, the planet-pass frequency).
//!
//! The envelope is taken in 2.5-4.5 kHz, above the mesh harmonics that dominate the
//! healthy vibration. The motor current's lines at |f_e +- k f_sf| are read from the
//! difference to the healthy run (the same deterministic run but for the fault), because
//! a crack's are far below what the healthy current already has at those frequencies.
//!
//! A bearing defect is struck at BPFO (outer race), BPFI (inner race) or twice BSF (a
//! ball, which strikes both races once per spin revolution): the same envelope shows
//! those lines. A fault of zero size changes no recorded number.

use crate::common::*;
use epicycle_params::{
    BearingDefectKind, BearingFault, Chip, Crack, CrackFront, DefectProfile, FaultyGear, GearFault,
    Missing, Spall,
};

/// The band of the envelope [Hz].
const BAND: (f64, f64) = (2500.0, 4500.0);

fn crack(gear: FaultyGear, length_mm: f64) -> GearFault {
    GearFault::Crack(Crack {
        gear,
        planet: 1,
        tooth: 0,
        length_mm,
        angle_deg: 45.0,
        angle_past_centreline_deg: None,
        front: CrackFront::Uniform,
        front_width_mm: None,
    })
}

/// The faulty runs: sun cracks of 1.5 and 3 mm, a planet and a ring crack, a missing sun
/// tooth (each simulated once).
pub(crate) fn faulty(k: usize) -> &'static Recording {
    static RUNS: [std::sync::OnceLock<Recording>; 5] = [const { std::sync::OnceLock::new() }; 5];
    RUNS[k].get_or_init(|| {
        let fault = match k {
            0 => crack(FaultyGear::Sun, 1.5),
            1 => crack(FaultyGear::Sun, 3.0),
            2 => crack(FaultyGear::Planet, 2.5),
            3 => crack(FaultyGear::Ring, 2.5),
            _ => GearFault::Missing(Missing {
                gear: FaultyGear::Sun,
                planet: 1,
                tooth: 0,
            }),
        };
        let cfg = Config {
            gear_faults: vec![fault],
            ..Config::default()
        };
        run_with(&cfg, &built("steady-1200"))
    })
}

fn all_runs() {
    std::thread::scope(|sc| {
        sc.spawn(|| steady(2));
        for k in 0..5 {
            sc.spawn(move || faulty(k));
        }
    });
}

/// The strongest line of the envelope spectrum within +-0.5 Hz of `f0`.
fn envelope_line(r: &Recording, f0: f64) -> f64 {
    let fs = r.sample_rate_hz;
    let env = epicycle_analysis::envelope(ch(r, "ring_acc_y"), fs, Some(BAND)).expect("envelope");
    let m = mean(&env);
    let env: Vec<f64> = env.iter().map(|v| v - m).collect();
    Lines::hann(&env, fs)
        .strongest(f0 - 0.5, f0 + 0.5, 0.05, 0.01)
        .1
}

fn db(x: f64) -> f64 {
    20.0 * x.log10()
}

#[test]
fn tooth_faults_strike_at_their_fault_frequencies_in_the_ring_envelope() {
    all_runs();
    let healthy = steady(2);
    let kin = Kin::of(healthy);
    let f_sf = PLANETS * kin.f_m / ZS;
    let f_pf = kin.f_m / 34.0;
    let f_rf = PLANETS * kin.f_m / ZR;
    eprintln!(
        "Gear faults, envelope {}-{} Hz | fault | line | f [Hz] | healthy [m/s^2] | faulty [m/s^2] | gain [dB]",
        BAND.0, BAND.1
    );
    let mut gains = Vec::new();
    for (k, name, f, harmonics) in [
        (0, "sun crack 1.5 mm", f_sf, [1.0, 2.0, 3.0]),
        (1, "sun crack 3.0 mm", f_sf, [1.0, 2.0, 3.0]),
        (2, "planet crack 2.5 mm", f_pf, [1.0, 2.0, 4.0]),
        (3, "ring crack 2.5 mm", f_rf, [1.0, 2.0, 3.0]),
        (4, "missing sun tooth", f_sf, [1.0, 2.0, 3.0]),
    ] {
        let r = faulty(k);
        let mut best: f64 = f64::NEG_INFINITY;
        for h in harmonics {
            let (a, b) = (envelope_line(healthy, h * f), envelope_line(r, h * f));
            let gain = db(b / a);
            best = best.max(gain);
            eprintln!(
                "Gear faults | {name} | {h} f | {:.2} | {a:.3e} | {b:.3e} | {gain:+.1}",
                h * f
            );
        }
        gains.push(best);
    }
    // Each fault raises its own line family well above the healthy run's level there.
    for (g, name) in gains
        .iter()
        .zip(["sun 1.5", "sun 3.0", "planet", "ring", "missing"])
    {
        assert!(*g > 10.0, "{name}: strongest gain {g:.1} dB");
    }
    // The longer crack strikes harder.
    assert!(gains[1] > gains[0] + 6.0, "{gains:?}");
}

#[test]
fn tooth_faults_put_sidebands_of_the_fault_frequency_into_the_current() {
    all_runs();
    let healthy = steady(2);
    let kin = Kin::of(healthy);
    let f_sf = PLANETS * kin.f_m / ZS;
    let fs = healthy.sample_rate_hz;
    let i_h = ch(healthy, "i_a");
    let f_e = kin.f_e;
    let fe_amp = Lines::hann(i_h, fs)
        .strongest(f_e - 0.5, f_e + 0.5, 0.05, 0.01)
        .1;
    let line = |x: &[f64], f0: f64| {
        Lines::hann(x, fs)
            .strongest(f0 - 0.5, f0 + 0.5, 0.05, 0.01)
            .1
    };
    eprintln!(
        "Gear faults, current | fault | line | f [Hz] | healthy [dB re f_e] | fault's own (difference) [dB re f_e]"
    );
    let mut own = Vec::new();
    let mut healthy_level = Vec::new();
    for (k, name) in [
        (0, "sun crack 1.5 mm"),
        (1, "sun crack 3.0 mm"),
        (4, "missing sun tooth"),
    ] {
        let i_f = ch(faulty(k), "i_a");
        let diff: Vec<f64> = i_f.iter().zip(i_h).map(|(a, b)| a - b).collect();
        let mut row = Vec::new();
        for j in [-2.0, -1.0, 1.0, 2.0] {
            let f0 = (f_e + j * f_sf).abs();
            let (h, d) = (db(line(i_h, f0) / fe_amp), db(line(&diff, f0) / fe_amp));
            eprintln!("Gear faults, current | {name} | fe{j:+} fsf | {f0:.2} | {h:.1} | {d:.1}");
            if k == 0 {
                healthy_level.push(h);
            }
            row.push(d);
        }
        // The speed loop's view: the torque-producing current i_sq at k f_sf itself.
        let (q_h, q_f) = (ch(healthy, "i_sq"), ch(faulty(k), "i_sq"));
        let q0 = mean(q_h).abs();
        let dq: Vec<f64> = q_f.iter().zip(q_h).map(|(a, b)| a - b).collect();
        for j in [1.0, 2.0, 3.0] {
            let f0 = j * f_sf;
            let (h, d) = (db(line(q_h, f0) / q0), db(line(&dq, f0) / q0));
            eprintln!(
                "Gear faults, i_sq | {name} | {j} fsf | {f0:.2} | {h:.1} | {d:.1} (dB re mean i_sq)"
            );
            // In the controller's frame the fault's lines stand clear of the healthy
            // current's (no supply line, no inverter folds at k f_sf).
            if j > 1.0 {
                assert!(
                    d > h + 20.0,
                    "{name}: i_sq at {j} f_sf {d:.1} dB, healthy {h:.1} dB"
                );
            }
        }
        own.push(row);
    }
    // The crack's own sidebands grow with its length; a missing tooth's stand 80 to 100
    // dB below f_e, above what the healthy current has there.
    // With the recorder's analog filter the healthy current is clean at f_e + 2 f_sf: the
    // 3 mm crack's line stands above it there.
    assert!(
        own[1][3] > healthy_level[3] + 6.0,
        "{own:?} {healthy_level:?}"
    );
    for j in 0..4 {
        assert!(own[1][j] > own[0][j] + 3.0, "{own:?}");
        assert!(own[2][j] > -100.0 && own[2][j] < -70.0, "{own:?}");
    }
}

fn defect(kind: BearingDefectKind) -> BearingFault {
    BearingFault {
        kind,
        angle_deg: 270.0,
        ball: 1,
        width_mm: 1.0,
        depth_mm: 0.05,
        profile: DefectProfile::Rectangular,
        entry_fraction: 0.5,
        exit_fraction: 0.1,
    }
}

/// Runs with one sun-bearing defect: outer race (at the bottom), inner race, ball 1.
fn bearing_run(k: usize) -> &'static Recording {
    static RUNS: [std::sync::OnceLock<Recording>; 3] = [const { std::sync::OnceLock::new() }; 3];
    RUNS[k].get_or_init(|| {
        let kind = [
            BearingDefectKind::OuterRace,
            BearingDefectKind::InnerRace,
            BearingDefectKind::RollingElement,
        ][k];
        let cfg = Config {
            bearing_faults: vec![defect(kind)],
            ..Config::default()
        };
        run_with(&cfg, &built("steady-1200"))
    })
}

#[test]
fn bearing_defects_are_struck_at_bpfo_bpfi_and_twice_bsf() {
    std::thread::scope(|sc| {
        sc.spawn(|| steady(2));
        for k in 0..3 {
            sc.spawn(move || bearing_run(k));
        }
    });
    let healthy = steady(2);
    let f_sun = mean(ch(healthy, "sun_speed_rpm")) / 60.0;
    let bearing = epicycle_planetary::HertzBearing::from_params(&Config::default().sun_bearing)
        .expect("the default sun bearing is modelled");
    let fr = bearing.fault_frequencies(f_sun);
    eprintln!(
        "Bearing defects, envelope {}-{} Hz | defect | line | f [Hz] | healthy [m/s^2] | faulty [m/s^2] | gain [dB]",
        BAND.0, BAND.1
    );
    for (k, name, lines) in [
        (
            0,
            "outer race",
            vec![("BPFO", fr.bpfo_hz), ("2 BPFO", 2.0 * fr.bpfo_hz)],
        ),
        (
            1,
            "inner race",
            vec![("BPFI", fr.bpfi_hz), ("BPFI - f_s", fr.bpfi_hz - f_sun)],
        ),
        (
            2,
            "ball",
            vec![("2 BSF", 2.0 * fr.bsf_hz), ("BSF", fr.bsf_hz)],
        ),
    ] {
        let r = bearing_run(k);
        for (j, (line, f)) in lines.iter().enumerate() {
            let (a, b) = (envelope_line(healthy, *f), envelope_line(r, *f));
            eprintln!(
                "Bearing defects | {name} | {line} | {f:.2} | {a:.3e} | {b:.3e} | {:+.1}",
                db(b / a)
            );
            // The defect's own line stands well above the healthy run's level there.
            if j == 0 {
                assert!(db(b / a) > 20.0, "{name}: {line} gains {:.1} dB", db(b / a));
            }
        }
    }
}

#[test]
fn faults_of_zero_size_change_no_recorded_number() {
    let mut s = built("steady-1200");
    s.duration_s = 0.3;
    s.output.from_s = 0.0;
    let healthy = run(&s);
    let mut cfg = Config::default();
    let mut cracked = crack(FaultyGear::Sun, 0.0);
    if let GearFault::Crack(c) = &mut cracked {
        c.front = CrackFront::Parabolic;
    }
    cfg.gear_faults = vec![
        cracked,
        GearFault::Spall(Spall {
            gear: FaultyGear::Planet,
            planet: 2,
            tooth: 3,
            flank: epicycle_params::Flank::Ring,
            start_radius_mm: 33.5,
            length_mm: 1.0,
            width_mm: 0.0,
            depth_mm: 0.1,
        }),
        GearFault::Chip(Chip {
            gear: FaultyGear::Ring,
            planet: 1,
            tooth: 7,
            height_mm: 0.0,
            width_mm: None,
        }),
    ];
    cfg.bearing_faults = vec![BearingFault {
        depth_mm: 0.0,
        ..defect(BearingDefectKind::InnerRace)
    }];
    let zero = run_with(&cfg, &s);
    assert_eq!(healthy.channels.len(), zero.channels.len());
    for c in &healthy.channels {
        let name = c.name.as_str();
        let (a, b) = (ch(&healthy, name), ch(&zero, name));
        assert!(
            a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()),
            "{name} differs"
        );
    }
}
