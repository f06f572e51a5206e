//! A run's start, step, divergence, interruption and schemes.

use crate::{bare, short};
use epicycle_params::Config;
use epicycle_system::{Recording, Scenario, SystemError, simulate};

#[test]
fn a_step_beyond_rk4_stability_for_the_fastest_mode_is_refused_before_the_run() {
    // 3e-5 s puts the gearbox's 18.3 kHz mode at 2 pi f h = 3.4, beyond RK4's 2 sqrt(2):
    // that run did not diverge but ended with a ring vibration 7 times the converged one.
    // 2.5e-5 s (2.87, held by the damping) ran within 0.3 % of 1e-5 s and is refused too;
    // 2e-5 s runs.
    let mut s = short("steady-1200", 0.02);
    s.output.full_rate = true;
    for (step, refused) in [(3e-5, true), (2.5e-5, true), (2e-5, false)] {
        s.solver.step_s = step;
        match simulate(&bare(), &s, &mut |_| true) {
            Err(SystemError::Step(f)) => {
                assert!(refused, "{step}: {f:?}");
                assert_eq!(f.path, "solver.step_s");
                assert!(
                    f.rule.contains("18287 Hz") && f.help.contains("2.462e-5"),
                    "{f:?}"
                );
            }
            Ok(_) => assert!(!refused, "{step} ran"),
            Err(e) => panic!("{step}: {e}"),
        }
    }
}

#[test]
fn divergence_stops_the_run_with_the_time_and_a_suggestion() {
    // A load torque of 1e12 N m: the speeds run away at once.
    let mut s = short("steady-600", 0.05);
    s.load.torque = epicycle_system::Profile::constant(1e12);
    match simulate(&bare(), &s, &mut |_| true) {
        Err(SystemError::Diverged {
            time, suggestion, ..
        }) => {
            assert!(time > 0.0 && time <= 0.05);
            assert!(suggestion.contains("solver.step_s"));
        }
        other => panic!("expected a divergence, got {:?}", other.map(|r| r.len())),
    }
}

#[test]
fn a_mode_too_fast_for_the_step_names_the_part_and_its_parameters() {
    // A planet of 0.1 g on its 1e8 N/m bearing: a mode far beyond the step, refused
    // before the run (it diverged after it started).
    let mut cfg = Config::default();
    cfg.gear.planet.mass_kg = 1e-7;
    match simulate(&cfg, &short("steady-600", 0.05), &mut |_| true) {
        Err(SystemError::Step(f)) => {
            assert!(f.rule.contains("planet"), "{f:?}");
            assert!(f.help.contains("`gear.planet.mass_kg`"), "{f:?}");
        }
        other => panic!("expected a refused step, got {:?}", other.map(|r| r.len())),
    }
}

#[test]
fn interruption_is_reported() {
    let s = short("steady-600", 0.05);
    let r = simulate(&Config::default(), &s, &mut |t| t < 0.01);
    assert!(matches!(r, Err(SystemError::Interrupted { .. })));
}

#[test]
fn operating_point_start_is_steady() {
    // Steady 900 rpm from the operating point: no start-up transient to wait for.
    let s = short("steady-900", 0.3);
    let rec = simulate(&Config::default(), &s, &mut |_| true).unwrap();
    let w = rec.channel("motor_speed_rpm").unwrap();
    let dev = w.iter().map(|v| (v - 900.0).abs()).fold(0.0, f64::max);
    assert!(dev < 0.5, "speed deviates by {dev} rpm from the start");
    let psi = rec.channel("psi_r").unwrap();
    assert!(
        psi.iter().all(|p| (p - 0.8).abs() < 0.005),
        "rotor flux not at its reference"
    );
    // The output rate and the step plan.
    assert_eq!(rec.sample_rate_hz, 12_800.0);
    assert!((rec.step_s - 1.0 / 12_800.0 / 8.0).abs() < 1e-18);
}

/// RMS of the difference of channel `name` between two recordings, and the RMS of the
/// channel's variation about its mean in `reference`.
fn rms_difference(a: &Recording, reference: &Recording, name: &str) -> (f64, f64) {
    let (x, r) = (a.channel(name).unwrap(), reference.channel(name).unwrap());
    assert_eq!(x.len(), r.len());
    let n = r.len() as f64;
    let mean = r.iter().sum::<f64>() / n;
    let d = (x.iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
    let s = (r.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / n).sqrt();
    (d, s)
}

/// The multirate scheme against the monolithic one at the same step, with the monolithic
/// scheme's own step error (against half the step) as the yardstick: a steady run and a
/// run through an open-switch fault (diode conduction, state events).
#[test]
fn multirate_scheme_agrees_with_the_monolithic_one() {
    use epicycle_system::Scheme;
    let cfg = Config::default();
    let mut steady = short("steady-1200", 0.3);
    steady.output.from_s = 0.05;
    let mut fault = short("switch-open", 0.3);
    fault.initial = epicycle_system::Initial::OperatingPoint;
    fault.faults[0].time = 0.1;
    fault.output.from_s = 0.05;
    for s in [steady, fault] {
        let run = |scheme: Scheme, step: f64| {
            let mut s = s.clone();
            s.solver.scheme = scheme;
            s.solver.step_s = step;
            simulate(&cfg, &s, &mut |_| true).unwrap()
        };
        let multi = run(Scheme::Multirate, 1e-5);
        let mono = run(Scheme::Monolithic, 1e-5);
        let fine = run(Scheme::Monolithic, 5e-6);
        // Measured (RMS of the difference): speeds 2.7e-5 to 6.6e-5 rpm; currents and T_e
        // 3e-5 to 1e-4 A or N m (the step error of the recorded currents, 6e-3 A, is
        // mostly the PWM ripple aliased differently at the two solver rates); shaft torque
        // 1.0e-5 N m; bearing force 2.5e-5 to 3.3e-5 N; ring acceleration and mesh forces
        // equal to the monolithic step error within 3 %.
        let absolute = [
            ("motor_speed_rpm", 3e-4),
            ("carrier_speed_rpm", 1e-4),
            ("i_a", 3e-4),
            ("i_b", 3e-4),
            ("torque_e", 1e-3),
            ("shaft_torque_motor_sun", 1e-4),
            ("bearing_fy", 3e-4),
        ];
        for (name, bound) in absolute {
            let (d, scale) = rms_difference(&multi, &mono, name);
            println!(
                "{} {name}: RMS difference {d:.3e} (variation {scale:.3e})",
                s.name
            );
            assert!(
                d < bound,
                "{}: {name} differs by {d:.3e} (RMS) between the schemes, bound {bound:e} (variation {scale:.3e})",
                s.name
            );
        }
        for name in ["ring_acc_y", "sun_mesh_force_1", "ring_mesh_force_2"] {
            let (d, _) = rms_difference(&multi, &mono, name);
            let (step, _) = rms_difference(&mono, &fine, name);
            println!(
                "{} {name}: RMS difference {d:.3e}, step error {step:.3e}",
                s.name
            );
            assert!(
                d < 1.5 * step,
                "{}: {name} differs by {d:.3e} between the schemes, more than the step error {step:.3e}",
                s.name
            );
        }
    }
}

/// The data-set example of `docs/scenarios.md` parses and expands to its 27 runs.
#[test]
fn the_documented_fault_data_set_example_is_valid() {
    let s = Scenario::parse(
        include_str!("../../../../docs/examples/fault-dataset.toml"),
        "docs/examples/fault-dataset.toml",
    )
    .unwrap();
    let points = s.series_points();
    assert_eq!(points.len(), 3 * 3 * 3);
    let names: std::collections::BTreeSet<String> = points.iter().map(|p| p.dir_name()).collect();
    assert_eq!(names.len(), points.len(), "run names are unique");
}

#[test]
fn the_last_samples_are_filtered_like_the_others() {
    // The anti-alias filter of the last outputs reaches past the end of the run: the run
    // goes on for it, so a run's samples are those of a longer run, to the bit (the last
    // 15 samples at 12.8 kHz were computed from a repeated last row before).
    let cfg = Config::default();
    let a = simulate(&cfg, &short("steady-600", 0.05), &mut |_| true).unwrap();
    let b = simulate(&cfg, &short("steady-600", 0.06), &mut |_| true).unwrap();
    assert_eq!(a.len(), 641);
    for (name, x) in a.channels.iter().map(|c| c.name.clone()).zip(&a.data) {
        let y = b.channel(&name).unwrap();
        assert_eq!(&y[..x.len()], &x[..], "{name}");
    }
}
