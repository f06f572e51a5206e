//! Runs, run directories and failures of the coupled system (the paper's validation is in
//! `validation.rs`).

use epicycle_params::Config;
use epicycle_system::Channel;
use epicycle_system::rundir::{Format, RunFiles, write_run_dir};
use epicycle_system::{Recording, Scenario, SystemError, simulate};

fn short(name: &str, duration: f64) -> Scenario {
    let mut s = Scenario::built_in(name).unwrap().unwrap();
    s.duration_s = duration;
    s.output.from_s = 0.0;
    s
}

fn files<'a>(meta: &'a serde_json::Value, formats: &'a [Format]) -> RunFiles<'a> {
    RunFiles {
        metadata: meta,
        formats,
        steady: true,
        lines: (100.0, 1.0, 20.0),
        figures: false,
    }
}

#[test]
fn same_inputs_give_byte_identical_signal_files() {
    let s = short("steady-600", 0.1);
    let cfg = Config::default();
    let a = simulate(&cfg, &s, &mut |_| true).unwrap();
    let b = simulate(&cfg, &s, &mut |_| true).unwrap();
    let guard = tempfile::Builder::new()
        .prefix("epicycle-ident-")
        .tempdir()
        .expect("create a temporary directory");
    let tmp = guard.path();
    let meta = serde_json::json!({});
    let formats = [Format::Csv, Format::Npz, Format::Mat];
    write_run_dir(&tmp.join("a"), &a, &files(&meta, &formats)).unwrap();
    write_run_dir(&tmp.join("b"), &b, &files(&meta, &formats)).unwrap();
    for f in ["signals.csv", "signals.npz", "signals.mat"] {
        let x = std::fs::read(tmp.join("a").join(f)).unwrap();
        let y = std::fs::read(tmp.join("b").join(f)).unwrap();
        assert!(x.len() > 1000, "{f} is empty");
        assert!(x == y, "{f} differs between two identical runs");
    }
}

#[test]
fn a_failed_write_leaves_no_directory_and_keeps_the_old_one() {
    let guard = tempfile::Builder::new()
        .prefix("epicycle-atomic-")
        .tempdir()
        .expect("create a temporary directory");
    let tmp = guard.path();
    let good = Recording {
        channels: vec![Channel::named("sun_x", 3).unwrap()],
        sample_rate_hz: 10.0,
        start_s: 0.0,
        data: vec![vec![1.0, 2.0, 3.0]],
        step_s: 0.1,
        scheme: epicycle_system::Scheme::Multirate,
        steps: 0,
        rhs_evals: 0,
        electrical_steps: 0,
        events: 0,
        setup_wall_s: 0.0,
        integration_wall_s: 0.0,
        crossings: 0,
        start_residual: None,
    };
    // Channels of unequal length make the CSV writer fail after NPZ and MAT were written.
    let mut bad = good.clone();
    bad.channels.push(Channel::named("sun_y", 3).unwrap());
    bad.data.push(vec![1.0]);
    let meta = serde_json::json!({"run": 1});
    let formats = [Format::Npz, Format::Mat, Format::Csv];
    let dir = tmp.join("run");
    let e = write_run_dir(&dir, &bad, &files(&meta, &formats)).unwrap_err();
    assert!(matches!(e, SystemError::Output { .. }), "{e}");
    assert!(!dir.exists(), "a half-written run directory was left");
    assert_eq!(
        std::fs::read_dir(tmp).unwrap().count(),
        0,
        "temporary files were left"
    );
    // An existing run survives a failed rewrite.
    write_run_dir(&dir, &good, &files(&meta, &formats)).unwrap();
    let before = std::fs::read(dir.join("signals.csv")).unwrap();
    assert!(write_run_dir(&dir, &bad, &files(&meta, &formats)).is_err());
    assert_eq!(std::fs::read(dir.join("signals.csv")).unwrap(), before);
}

#[test]
fn divergence_stops_the_run_with_the_time_and_a_suggestion() {
    // The grid supply has no switching events to shorten the steps: 2e-4 s is far beyond
    // the stability limit of RK4 for the gearbox's kHz modes.
    let mut s = short("steady-600", 0.05);
    s.drive = Some(epicycle_params::SupplyKind::Grid);
    s.solver.step_s = 2e-4;
    s.output.full_rate = true;
    match simulate(&Config::default(), &s, &mut |_| true) {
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
    fault.initial = epicycle_system::scenario::Initial::OperatingPoint;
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

/// The data-set example of `docs/scenarios.md` parses and expands to its 54 runs.
#[test]
fn the_documented_fault_data_set_example_is_valid() {
    let s = Scenario::parse(
        include_str!("../../../docs/examples/fault-dataset.toml"),
        "docs/examples/fault-dataset.toml",
    )
    .unwrap();
    let points = s.series_points();
    assert_eq!(points.len(), 3 * 3 * 3 * 2);
    let names: std::collections::BTreeSet<String> = points.iter().map(|p| p.dir_name()).collect();
    assert_eq!(names.len(), points.len(), "run names are unique");
}
