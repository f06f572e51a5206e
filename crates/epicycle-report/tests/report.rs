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

mod studies {
    use epicycle_analysis::GearTeeth;
    use epicycle_params::Config;
    use epicycle_report::analyze::{AnalyzeOptions, KinematicsOptions, SignalKind, analyze};
    use epicycle_report::drive::{DriveOptions, drive_channels, drive_until};
    use epicycle_report::modes::{ModesOptions, modes};
    use epicycle_report::stiffness::{StiffnessOptions, stiffness};
    use epicycle_report::{ErrorKind, StudyError};
    use std::sync::atomic::AtomicBool;

    /// Vibration-like record at `fs` for `seconds`: a line exactly at the mesh frequency of
    /// the paper's gearbox at 600 rpm and one 1.3 Hz above its second harmonic.
    fn mesh_record(fs: f64, seconds: f64) -> (Vec<f64>, f64) {
        let fm = 10.0 * 17.0 * 88.0 / 105.0;
        let tau = std::f64::consts::TAU;
        let x = (0..(fs * seconds) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                (tau * fm * t).sin() + 0.5 * (tau * (2.0 * fm + 1.3) * t).sin()
            })
            .collect();
        (x, fm)
    }

    fn vibration_lines(x: &[f64], fs: f64) -> epicycle_report::analyze::Kinematics {
        let opts = AnalyzeOptions {
            kinematics: Some(KinematicsOptions {
                rpm: 600.0,
                supply_hz: None,
                slip: None,
                tolerance_hz: None,
                signal_kind: Some(SignalKind::Vibration),
                teeth: GearTeeth::PAPER,
                pole_pairs: 2,
                bearing: None,
            }),
            ..Default::default()
        };
        analyze(x, fs, &opts).unwrap().summary.kinematics.unwrap()
    }

    #[test]
    fn a_line_on_its_frequency_is_found_one_1_3_hz_off_is_not() {
        // 10 s: 0.1 Hz resolution; 2 s: 0.5 Hz (where the former three-bin tolerance,
        // 1.5 Hz, took the line 1.3 Hz off for 2 f_m)
        for seconds in [10.0, 2.0] {
            let (x, fm) = mesh_record(2048.0, seconds);
            let k = vibration_lines(&x, 2048.0);
            assert!(
                (k.tolerance_hz - 2.0 / seconds).abs() < 1e-9,
                "{}",
                k.tolerance_hz
            );
            let row = |n: &str| k.matches.iter().find(|m| m.name == n).unwrap();
            assert!(row("f_m").found, "{seconds} s");
            assert!((row("f_m").found_hz.unwrap() - fm).abs() < 0.05);
            assert!(!row("2 f_m").found, "{seconds} s: {:?}", row("2 f_m"));
            // each frequency once, lowest first
            for w in k.matches.windows(2) {
                assert!(w[1].expected_hz > w[0].expected_hz + 1e-9, "{w:?}");
            }
            // no current lines in a vibration table
            assert!(k.matches.iter().all(|m| !m.name.contains("f_e")));
            // the ring fault frequency is the planet-pass frequency: one row, both names
            assert!(
                k.matches
                    .iter()
                    .any(|m| m.name == "f_planet_pass = f_ring,fault"),
                "{:?}",
                k.matches.iter().map(|m| &m.name).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn a_current_table_has_the_supply_and_its_sidebands() {
        let (x, _) = mesh_record(2048.0, 2.0);
        let opts = AnalyzeOptions {
            kinematics: Some(KinematicsOptions {
                // not a multiple of the 10 Hz sun speed: 2 f_e is a row of its own
                supply_hz: Some(23.0),
                signal_kind: Some(SignalKind::Current),
                ..KinematicsOptions::from_config(&Config::default(), 600.0)
            }),
            ..Default::default()
        };
        let k = analyze(&x, 2048.0, &opts)
            .unwrap()
            .summary
            .kinematics
            .unwrap();
        let names: Vec<&str> = k.matches.iter().map(|m| m.name.as_str()).collect();
        for n in [
            "f_e",
            "2 f_e",
            "f_e + f_m",
            "f_m - f_e",
            "f_e - 2 f_planet,fault",
        ] {
            assert!(names.contains(&n), "{n} not in {names:?}");
        }
        assert!(names.iter().all(|n| !n.contains("f_c")), "{names:?}");
        // the sun bearing of the defaults is modelled: its lines are given
        let b = k.bearing.unwrap();
        assert!(b.cage_hz > 0.0 && b.cage_hz < 10.0 && b.inner_race_hz > b.outer_race_hz);
    }

    #[test]
    fn bad_inputs_are_argument_errors_that_say_the_value() {
        let opts = AnalyzeOptions::default();
        let kind = |r: Result<_, StudyError>| r.map(|_| ()).unwrap_err().kind();
        assert_eq!(kind(analyze(&[1.0; 64], 0.0, &opts)), ErrorKind::Argument);
        assert_eq!(
            kind(analyze(&[1.0; 64], f64::NAN, &opts)),
            ErrorKind::Argument
        );
        assert_eq!(kind(analyze(&[], 100.0, &opts)), ErrorKind::Argument);
        assert_eq!(
            kind(analyze(&[1.0, f64::NAN, 2.0, 3.0], 100.0, &opts)),
            ErrorKind::Argument
        );
        let band = AnalyzeOptions {
            band_hz: Some((10.0, 80.0)),
            ..Default::default()
        };
        let e = analyze(&[0.5; 256], 100.0, &band).map(|_| ()).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Argument);
        let m = e.to_string();
        assert!(
            m.contains("80") && m.contains("Nyquist") && m.contains("50"),
            "{m}"
        );
        assert!(e.help().unwrap().contains("50"), "{:?}", e.help());
        let e = stiffness(&Config::default(), &StiffnessOptions { harmonics: Some(0) })
            .map(|_| ())
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Argument, "{e}");
        let e = modes(
            &Config::default(),
            &ModesOptions {
                max_speed_rpm: -1.0,
                ..Default::default()
            },
        )
        .map(|_| ())
        .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Argument, "{e}");
        assert!(e.to_string().contains("-1"), "{e}");
    }

    #[test]
    fn a_bad_parameter_is_a_config_error_naming_the_field() {
        let mut cfg = Config::default();
        cfg.gear.sun.teeth = 0;
        for e in [
            stiffness(&cfg, &StiffnessOptions::default()).map(|_| ()),
            modes(&cfg, &ModesOptions::default()).map(|_| ()),
            drive_until(&cfg, &DriveOptions::default(), &AtomicBool::new(false)).map(|_| ()),
        ] {
            let e = e.unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Config, "{e}");
            match e {
                StudyError::Config(f) => assert!(f.path.starts_with("gear.sun"), "{}", f.path),
                other => panic!("{other}"),
            }
        }
    }

    #[test]
    fn a_drive_stops_when_asked() {
        let stop = AtomicBool::new(true);
        let e = drive_until(&Config::default(), &DriveOptions::default(), &stop).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Stopped, "{e}");
    }

    /// What a binding does with any study: the summary as JSON and every column.
    fn columns_of<S: epicycle_report::Study>(s: &S) -> (serde_json::Value, Vec<String>) {
        let names = s
            .tables()
            .iter()
            .flat_map(|t| {
                t.columns
                    .iter()
                    .map(move |c| format!("{}.{}", t.name, c.name))
            })
            .collect();
        (s.summary_json(), names)
    }

    #[test]
    fn any_study_gives_its_summary_and_columns_alike() {
        let (j, names) =
            columns_of(&stiffness(&Config::default(), &StiffnessOptions::default()).unwrap());
        assert_eq!(j["pairs"][0]["name"], "sun-planet");
        assert!(
            names.contains(&"stiffness.planet_angle_deg".to_string()),
            "{names:?}"
        );
        let (x, _) = mesh_record(1024.0, 1.0);
        let (j, names) = columns_of(&analyze(&x, 1024.0, &AnalyzeOptions::default()).unwrap());
        assert_eq!(j["samples"], 1024);
        assert_eq!(names, ["spectrum.frequency_hz", "spectrum.amplitude"]);
    }

    #[test]
    fn studies_give_tables_of_named_columns() {
        let st = stiffness(&Config::default(), &StiffnessOptions::default()).unwrap();
        let t = &st.tables()[0];
        assert_eq!(t.columns[0].name, "mesh_cycle");
        assert_eq!(t.column("sun_planet_energy_n_per_m").unwrap().unit, "N/m");
        assert!(t.columns.iter().all(|c| c.values.len() == t.rows()) && t.rows() > 10);
        let mo = modes(&Config::default(), &ModesOptions::default()).unwrap();
        let tables = mo.tables();
        assert_eq!(tables[1].name, "campbell");
        assert_eq!(tables[1].rows(), 41);
        assert_eq!(
            tables[0].column("frequency_hz").unwrap().values.len(),
            mo.summary.modes.len()
        );
        // the drive's channels that the drive train records too have its name and unit
        for c in drive_channels() {
            assert!(!c.unit.is_empty(), "{}", c.name);
            if let Some(t) = epicycle_system::channels::Channel::named(&c.name, 3) {
                assert_eq!(t.unit, c.unit, "{}", c.name);
            }
        }
    }
}
