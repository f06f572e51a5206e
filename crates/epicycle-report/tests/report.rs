//! Run directories: byte-identical signal files for the same inputs, complete or absent.

use epicycle_params::Config;
use epicycle_report::{Format, RunFiles, write_run_dir};
use epicycle_system::{Channel, Recording, Scenario, SystemError, simulate};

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
        events_s: &[],
        gear_ratio: 6.0,
        figures: false,
        force: false,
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
fn a_series_written_by_the_run_directory_writer() {
    use epicycle_params::ConfigSource;
    use epicycle_report::RunDirWriter;
    use epicycle_system::series::{self, NoProgress, Series};
    let text = "name = \"pair\"\nduration_s = 0.05\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nload_n_m = [6.0, 12.0]\n";
    let scenario = Scenario::parse(text, "pair.toml").unwrap();
    let source = ConfigSource::builtin();
    let plan = Series::new(&scenario, &source, &source.parse().unwrap()).unwrap();
    let writer = RunDirWriter {
        formats: vec![Format::Npz],
        figures: false,
        parameter_source: source.name().into(),
        force: false,
    };
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join("pair");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let options = series::Options {
        jobs: 2,
        force: false,
        stop: &stop,
        max_memory_bytes: f64::INFINITY,
    };
    let report = series::run(&plan, &out, &writer, &options, &NoProgress).unwrap();
    assert_eq!(report.runs.len(), 2);
    for r in &report.runs {
        assert_eq!(r.report.files, ["signals.npz", "run.json"]);
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(r.dir.join("run.json")).unwrap())
                .unwrap();
        assert_eq!(
            meta["scenario"]["load"]["torque"]["points"][0][1],
            r.point.load_n_m.unwrap()
        );
        assert_eq!(meta["parameter_source"], "<built-in defaults>");
        assert!(r.report.summary.motor_speed_rpm > 590.0);
    }
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap()).unwrap();
    assert_eq!(listed[0]["run"], "load-006.0Nm");
    assert_eq!(
        listed[1]["summary"]["motor_speed_rpm"],
        report.runs[1].report.summary.motor_speed_rpm
    );
}
