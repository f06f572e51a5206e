//! Run directories: byte-identical signal files for the same inputs, complete or absent.

use epicycle_params::Config;
use epicycle_report::{Format, RunFiles, write_run_dir};
use epicycle_system::{Channel, Recording, Scenario, simulate};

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
        fault_lines: &[],
        planets: 3,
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
        groups: Vec::new(),
        planet_angles_at_start_deg: Vec::new(),
        acquisition: Vec::new(),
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
    assert!(
        matches!(e, epicycle_runner::RunnerError::Output { .. }),
        "{e}"
    );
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
    use epicycle_runner::series::{self, NoProgress, Series};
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
        restart: false,
        shard: None,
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
        assert!(r.report.summary.motor_speed_rpm.or_nan() > 590.0);
    }
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap()).unwrap();
    assert_eq!(listed[0]["run"], "load-006.0Nm");
    assert_eq!(
        listed[1]["summary"]["motor_speed_rpm"],
        serde_json::to_value(report.runs[1].report.summary.motor_speed_rpm).unwrap()
    );
    // The index: a row per run with its levels and the report's numbers.
    let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
    let rows: Vec<Vec<&str>> = index.lines().map(|l| l.split(',').collect()).collect();
    let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
    assert_eq!(rows.len(), 3);
    for (row, r) in rows[1..].iter().zip(&report.runs) {
        assert_eq!(
            row[col("load_n_m")].parse::<f64>().unwrap(),
            r.point.load_n_m.unwrap()
        );
        assert_eq!(row[col("status")], "ok");
        let rms: f64 = row[col("current_indices.rms")].parse().unwrap();
        assert_eq!(rms, r.report.current_indices.as_ref().unwrap().rms);
        let speed: f64 = row[col("summary.motor_speed_rpm")].parse().unwrap();
        assert_eq!(speed, r.report.summary.motor_speed_rpm.or_nan());
    }
    assert!(rows[0].contains(&"summary.current_rms_a.2"));
    assert!(!rows[0].contains(&"files"));
}

/// A short steady run and a short run with an open switch, recorded from 0.05 s.
fn figure_runs() -> Vec<(Scenario, Recording)> {
    let cfg = Config::default();
    let mut steady = Scenario::built_in("steady-1200").unwrap().unwrap();
    steady.duration_s = 0.35;
    steady.output.from_s = 0.05;
    let mut fault = Scenario::built_in("switch-open").unwrap().unwrap();
    fault.duration_s = 0.35;
    fault.output.from_s = 0.05;
    fault.faults[0].time = 0.2;
    [steady, fault]
        .into_iter()
        .map(|s| {
            let r = simulate(&cfg, &s, &mut |_| true).unwrap();
            (s, r)
        })
        .collect()
}

#[test]
fn run_figures_have_no_overlapping_labels_and_axes_that_span_the_record() {
    use epicycle_gear::PlanetarySet;
    use epicycle_report::{is_steady, run_figures, summarise};
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
    for (sc, rec) in figure_runs() {
        let s = summarise(&rec, cfg.motor.pole_pairs as f64, &set, Some(&sc.speed));
        let events = epicycle_report::events_s(&sc);
        let meta = serde_json::json!({});
        let files = RunFiles {
            metadata: &meta,
            formats: &[],
            steady: is_steady(&sc),
            lines: (
                s.mesh_hz.or_nan(),
                set.carrier_speed(s.sun_speed_rpm.or_nan() / 60.0),
                s.supply_hz.or_nan(),
            ),
            events_s: &events,
            fault_lines: &[],
            planets: cfg.planets.count as usize,
            gear_ratio: 1.0 / set.carrier_speed(1.0),
            figures: true,
            force: false,
        };
        let dir = tempfile::tempdir().unwrap();
        let mut written = Vec::new();
        let layouts = run_figures(dir.path(), &rec, &files, &mut written).unwrap();
        let names: Vec<&str> = layouts.iter().map(|l| l.0.as_str()).collect();
        let expected: &[&str] = if files.steady {
            &[
                "speed.png",
                "current.png",
                "torque.png",
                "vibration.png",
                "current_spectrum.png",
                "vibration_spectrum.png",
                "sensors.png",
            ]
        } else {
            &[
                "speed.png",
                "current.png",
                "torque.png",
                "vibration.png",
                "sensors.png",
            ]
        };
        assert_eq!(names, expected, "{}", sc.name);
        let t = rec.time();
        let (t0, t1) = (t[0], t[t.len() - 1]);
        assert!(
            (t0 - 0.05).abs() < 1e-9,
            "the record starts at 0.05 s: {t0}"
        );
        for (name, l) in &layouts {
            if let Some((a, b)) = l.overlap() {
                panic!(
                    "{}/{name}: `{}` {:?} overlaps `{}` {:?}",
                    sc.name, a.text, a.rect, b.text, b.rect
                );
            }
            for c in &l.charts {
                assert!(
                    c.unplaced.is_empty(),
                    "{}/{name}: labels without a place: {:?}",
                    sc.name,
                    c.unplaced
                );
                // One precision per axis, and no two ticks alike.
                for ticks in [&c.x_ticks, &c.y_ticks] {
                    let decimals = |s: &String| s.split('.').nth(1).map_or(0, str::len);
                    assert!(
                        ticks.iter().all(|s| decimals(s) == decimals(&ticks[0])),
                        "{}/{name}: {ticks:?}",
                        sc.name
                    );
                    let mut u = ticks.to_vec();
                    u.dedup();
                    assert_eq!(&u, ticks, "{}/{name}: ticks alike", sc.name);
                }
                // Every text box inside the figure.
                for tb in &l.texts {
                    assert!(
                        tb.rect.0 >= 0 && tb.rect.2 <= 1200 && tb.rect.1 >= 0,
                        "{}/{name}: {tb:?}",
                        sc.name
                    );
                }
            }
            if !name.contains("spectrum") && name != "sensors.png" {
                // The first chart is the whole record: exactly its first to last sample.
                assert_eq!(l.charts[0].x_range, (t0, t1), "{}/{name}", sc.name);
            }
            if name == "current.png" || name == "torque.png" || name == "vibration.png" {
                let (z0, z1) = l.charts[1].x_range;
                assert!(
                    z0 >= t0 && z1 <= t1 && z1 - z0 <= 0.5 * (t1 - t0) + 1e-12,
                    "{}/{name}: zoom {z0}..{z1}",
                    sc.name
                );
                if !files.steady {
                    assert!(
                        z0 < 0.2 && z1 > 0.2,
                        "{}/{name}: the zoom shows the fault at 0.2 s",
                        sc.name
                    );
                }
            }
        }
        if files.steady {
            // The speed varies by far less than 1 %: the deviation from the reference.
            let speed = std::fs::read_to_string(dir.path().join("speed.svg")).unwrap();
            assert!(speed.contains("speed - 1200 rpm [rpm]"));
            // f_e and the mesh lines found; the sidebands f_e +- f_m absent and said so.
            let cs = std::fs::read_to_string(dir.path().join("current_spectrum.svg")).unwrap();
            assert!(
                cs.contains("expected, absent: f_e-f_m, f_e+f_m"),
                "current spectrum note"
            );
            let l = &layouts
                .iter()
                .find(|l| l.0 == "vibration_spectrum.png")
                .unwrap()
                .1;
            assert_eq!(l.charts.len(), 3, "overview and two zooms");
            for label in ["f_m-f_c", "2f_m", "-f_c"] {
                assert!(
                    l.texts.iter().any(|t| t.text == label),
                    "{label} is labelled"
                );
            }
        }
        assert!(written.iter().all(|p| p.exists()));
    }
}

/// `sensors.png` and `.svg` are drawn for a run with sensor channels (the built-in
/// `acc_top` and `enc_motor`), also for a record too short for their spectra, and not for
/// a run without sensors (`sensors = []`).
#[test]
fn the_sensor_figure_is_drawn_only_for_runs_with_sensors() {
    let none = epicycle_params::load_str("sensors = []\n", "no-sensors.toml").unwrap();
    let guard = tempfile::Builder::new()
        .prefix("epicycle-sensors-")
        .tempdir()
        .expect("create a temporary directory");
    let meta = serde_json::json!({});
    let formats = [Format::Npz];
    // 0.1 s: 1281 samples; 0.004 s: 52, fewer than a spectrum panel needs.
    for (name, cfg, duration, expect) in [
        ("with", Config::default(), 0.1, true),
        ("short", Config::default(), 0.004, true),
        ("without", none, 0.1, false),
    ] {
        let rec = simulate(&cfg, &short("steady-1200", duration), &mut |_| true).unwrap();
        assert_eq!(
            rec.channels.iter().any(|c| c.sensor().is_some()),
            expect,
            "{name}: sensor channels"
        );
        let mut f = files(&meta, &formats);
        f.figures = true;
        // steady-1200's mesh, carrier and supply frequencies.
        f.lines = (285.1, 3.24, 40.0);
        let dir = guard.path().join(name);
        let written = write_run_dir(&dir, &rec, &f).unwrap();
        for ext in ["png", "svg"] {
            let p = dir.join(format!("sensors.{ext}"));
            assert_eq!(p.exists(), expect, "{name}: {}", p.display());
            assert_eq!(written.contains(&p), expect, "{name}: listed");
        }
        // The other figures are drawn either way.
        assert!(dir.join("vibration.png").exists(), "{name}");
        if expect {
            let svg = std::fs::read_to_string(dir.join("sensors.svg")).unwrap();
            assert!(svg.contains("acc_top"), "{name}: the accelerometer's panel");
            assert!(svg.contains("enc_motor"), "{name}: the encoder's panel");
            assert_eq!(
                svg.contains("too short for a spectrum"),
                name == "short",
                "{name}: a record too short for a spectrum says so"
            );
        }
    }
}

/// The layout of `sensors.png` among a run's figures, checked: no two texts overlap,
/// every label placed, every text inside the 1200 px wide figure.
fn sensors_layout(layouts: &[(String, epicycle_plot::Layout)]) -> &epicycle_plot::Layout {
    let (_, l) = layouts
        .iter()
        .find(|l| l.0 == "sensors.png")
        .expect("sensors.png drawn");
    if let Some((a, b)) = l.overlap() {
        panic!(
            "`{}` {:?} overlaps `{}` {:?}",
            a.text, a.rect, b.text, b.rect
        );
    }
    for c in &l.charts {
        assert!(
            c.unplaced.is_empty(),
            "labels without a place: {:?}",
            c.unplaced
        );
    }
    for tb in &l.texts {
        assert!(
            tb.rect.0 >= 0 && tb.rect.2 <= 1200 && tb.rect.1 >= 0,
            "{tb:?}"
        );
    }
    l
}

/// The sensors' figure of the gallery's faulty case (`docs/examples/sun-missing-tooth.toml`),
/// 0.1 s: the envelope spectrum beside the waveform, the fault lines marked, no label on
/// another and every label placed.
#[test]
fn the_sensor_figure_of_a_missing_sun_tooth_has_its_labels_apart() {
    use epicycle_report::run_figures;
    let cfg = epicycle_params::load_str(
        include_str!("../../../docs/examples/sun-missing-tooth.toml"),
        "sun-missing-tooth.toml",
    )
    .unwrap();
    assert_eq!(cfg.gear_faults.len(), 1);
    let rec = simulate(&cfg, &short("steady-1200", 0.1), &mut |_| true).unwrap();
    let meta = serde_json::json!({});
    // steady-1200's lines and the sun tooth's fault frequency N f_m / z_s.
    let fsf = 3.0 * 285.1 / 17.0;
    let fault_lines = [
        ("f_sun,fault".to_string(), fsf),
        ("2 f_sun,fault".to_string(), 2.0 * fsf),
        ("3 f_sun,fault".to_string(), 3.0 * fsf),
    ];
    let mut f = files(&meta, &[]);
    f.figures = true;
    f.lines = (285.1, 3.24, 40.0);
    f.fault_lines = &fault_lines;
    let dir = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    let layouts = run_figures(dir.path(), &rec, &f, &mut written).unwrap();
    let l = sensors_layout(&layouts);
    // Spectrum, two zooms, waveform and envelope spectrum, IAS and its spectrum.
    assert_eq!(l.charts.len(), 7);
    assert!(l.texts.iter().any(|t| t.text == "f_sun,fault"));
    assert!(
        l.texts
            .iter()
            .any(|t| t.text == "acc_top: envelope spectrum")
    );
}

/// Every kind of sensor at once, two accelerometers among them: a block of charts per
/// kind (the accelerometer's four, the encoder's two, one spectrum each for the current,
/// voltage and torque sensors), the second accelerometer named, no label on another.
#[test]
fn the_sensor_figure_has_a_block_per_kind_of_sensor() {
    use epicycle_report::run_figures;
    let cfg = epicycle_params::load_str(
        "[[sensors]]\nname = \"acc_top\"\nkind = \"accelerometer\"\nangle_deg = 90.0\n\n\
         [[sensors]]\nname = \"acc_side\"\nkind = \"accelerometer\"\nangle_deg = 0.0\n\n\
         [[sensors]]\nname = \"enc_carrier\"\nkind = \"encoder\"\nshaft = \"carrier\"\n\n\
         [[sensors]]\nname = \"i_sense\"\nkind = \"current\"\nbandwidth_hz = 20e3\n\n\
         [[sensors]]\nname = \"v_sense\"\nkind = \"voltage\"\n\n\
         [[sensors]]\nname = \"torque_in\"\nkind = \"torque\"\n",
        "all-kinds.toml",
    )
    .unwrap();
    let rec = simulate(&cfg, &short("steady-1200", 0.1), &mut |_| true).unwrap();
    let meta = serde_json::json!({});
    let mut f = files(&meta, &[]);
    f.figures = true;
    f.lines = (285.1, 3.24, 40.0);
    let dir = tempfile::tempdir().unwrap();
    let mut written = Vec::new();
    let layouts = run_figures(dir.path(), &rec, &f, &mut written).unwrap();
    let l = sensors_layout(&layouts);
    assert_eq!(l.charts.len(), 4 + 2 + 3);
    assert!(
        l.texts
            .iter()
            .any(|t| t.text == "also recorded, not drawn: acc_side")
    );
    for name in ["i_sense (", "v_sense (", "torque_in ("] {
        assert!(
            l.texts.iter().any(|t| t.text.starts_with(name)),
            "{name} has its chart"
        );
    }
}

#[test]
fn summaries_of_a_few_channels_say_what_holds_and_never_nan() {
    use epicycle_gear::PlanetarySet;
    use epicycle_report::{Fact, Missing, summarise};
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
    let mut all = Scenario::built_in("steady-1200").unwrap().unwrap();
    all.duration_s = 0.6;
    all.output.from_s = 0.1;
    let mut few = all.clone();
    few.output.channels = vec!["i_a".into(), "motor_speed_rpm".into(), "ring_acc_y".into()];
    let full = summarise(
        &simulate(&cfg, &all, &mut |_| true).unwrap(),
        cfg.motor.pole_pairs as f64,
        &set,
        Some(&all.speed),
    );
    let part = summarise(
        &simulate(&cfg, &few, &mut |_| true).unwrap(),
        cfg.motor.pole_pairs as f64,
        &set,
        Some(&few.speed),
    );
    assert!(full.derived.is_empty(), "{:?}", full.derived);
    let close = |a: Fact, b: Fact, tol: f64| {
        let (a, b) = (a.value().unwrap(), b.value().unwrap());
        assert!((a - b).abs() <= tol, "{a} against {b}");
    };
    // Derived from the motor speed and the current, within what the shaft's twist and
    // the line's interpolation leave.
    close(part.carrier_speed_rpm, full.carrier_speed_rpm, 1e-3);
    close(part.sun_speed_rpm, full.sun_speed_rpm, 1e-2);
    close(part.supply_hz, full.supply_hz, 0.05);
    close(part.speed_ref_rpm, full.speed_ref_rpm, 1e-9);
    for k in [
        "carrier_speed_rpm",
        "sun_speed_rpm",
        "supply_hz",
        "speed_ref_rpm",
    ] {
        assert!(part.derived.contains_key(k), "{k} said to be derived");
    }
    assert_eq!(part.torque_n_m, Fact::Missing(Missing::NotRecorded));
    assert_eq!(part.current_rms_a[1], Fact::Missing(Missing::NotRecorded));
    let json = serde_json::to_string(&part).unwrap();
    assert!(!json.contains("null") && !json.contains("NaN"), "{json}");
    assert!(json.contains("\"torque_n_m\":\"not recorded\""), "{json}");
    // A ramp: slip and mesh frequency are not steady, not NaN.
    let mut ramp = Scenario::built_in("start-stop").unwrap().unwrap();
    ramp.duration_s = 0.4;
    ramp.output.channels = vec!["speed_ref_rpm".into(), "motor_speed_rpm".into()];
    let s = summarise(
        &simulate(&cfg, &ramp, &mut |_| true).unwrap(),
        cfg.motor.pole_pairs as f64,
        &set,
        Some(&ramp.speed),
    );
    assert!(s.reference_changing);
    assert_eq!(s.slip, Fact::Missing(Missing::NotSteady));
    assert_eq!(s.mesh_hz, Fact::Missing(Missing::NotSteady));
    let json = serde_json::to_string(&s).unwrap();
    assert!(!json.contains("null") && !json.contains("NaN"), "{json}");
}

mod studies {
    use epicycle_analysis::GearTeeth;
    use epicycle_params::Config;
    use epicycle_report::{AnalyzeOptions, KinematicsOptions, SignalKind, analyze};
    use epicycle_report::{DriveOptions, drive_channels, drive_until};
    use epicycle_report::{ErrorKind, StudyError};
    use epicycle_report::{ModesOptions, modes};
    use epicycle_report::{StiffnessOptions, stiffness};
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

    fn vibration_lines(x: &[f64], fs: f64) -> epicycle_report::Kinematics {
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

    /// The memory limit bounds the analysis's estimated peak, not only the record: a
    /// record of 2 MB under a limit of 32 MiB is refused with --band (the zoom's chirp-z
    /// buffers hold about twenty copies of it), naming the estimate and the limit, and
    /// analysed without.
    #[test]
    fn the_peak_of_an_analysis_is_held_to_the_memory_limit() {
        let fs = 12_800.0;
        let x: Vec<f64> = (0..1 << 18)
            .map(|i| (std::f64::consts::TAU * 300.0 * i as f64 / fs).sin())
            .collect();
        let band = AnalyzeOptions {
            band_hz: Some((100.0, 2000.0)),
            envelope: true,
            stft: true,
            ..Default::default()
        };
        let limit = 32 << 20;
        let r = epicycle_io::with_max_bytes(limit, || analyze(&x, fs, &band));
        let e = r.map(|_| ()).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Memory, "{e}");
        let StudyError::Memory(m) = &e else {
            panic!("{e}")
        };
        assert_eq!(m.limit, limit);
        assert!(
            m.bytes > limit && m.bytes < 40 * 8 * x.len() as u64,
            "{m:?}"
        );
        let text = e.to_string();
        assert!(
            text.contains(&format!("{:.1} MB", m.bytes as f64 / 1e6))
                && text.contains("33.6 MB")
                && text.contains("262144 samples"),
            "{text}"
        );
        let plain =
            epicycle_io::with_max_bytes(limit, || analyze(&x, fs, &AnalyzeOptions::default()));
        assert!(plain.is_ok(), "{:?}", plain.err());
    }

    /// A shaft speed above Nyquist (1e12 rpm at 12.8 kHz), or a planetary TSA whose
    /// angle grid would be many times the record (1e9 rpm, or a million samples per mesh
    /// period), is refused before the grid is allocated, naming the option.
    #[test]
    fn an_angle_grid_beyond_the_record_is_refused_naming_the_option() {
        use epicycle_report::{PlanetaryChoice, ShaftSpeed, TsaChoice};
        let fs = 12_800.0;
        let n = 25_600;
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin()).collect();
        let cfg = Config::default();
        let tsa = Some(TsaChoice::from_config(&cfg));
        let planetary = Some(TsaChoice {
            planetary: Some(PlanetaryChoice::from_config(&cfg)),
            ..TsaChoice::from_config(&cfg)
        });
        let name = |r: Result<_, StudyError>| match r.map(|_| ()) {
            Err(StudyError::Argument { name, rule, .. }) => (name, rule),
            other => panic!("{other:?}"),
        };
        let speed = Some(ShaftSpeed::Speed { rpm: vec![1e12; n] });
        for (tsa, order) in [(tsa, false), (None, true)] {
            let opts = AnalyzeOptions {
                shaft: speed.clone(),
                tsa,
                order,
                ..Default::default()
            };
            let (n, rule) = name(analyze(&x, fs, &opts));
            assert_eq!(n, "speed");
            assert!(rule.contains("Nyquist"), "{rule}");
        }
        let at = |rpm: f64, q: usize| AnalyzeOptions {
            shaft: Some(ShaftSpeed::Constant { rpm }),
            tsa: planetary.map(|mut t| {
                if let Some(p) = t.planetary.as_mut() {
                    p.samples_per_tooth = q;
                }
                t
            }),
            ..Default::default()
        };
        let (n, rule) = name(analyze(&x, fs, &at(1e9, 16)));
        assert_eq!(n, "rpm", "{rule}");
        let (n, rule) = name(analyze(&x, fs, &at(1200.0, 1_000_000)));
        assert_eq!(n, "samples_per_tooth", "{rule}");
        let (n, rule) = name(analyze(&x, fs, &at(3000.0, 1024)));
        assert_eq!(n, "samples_per_tooth", "{rule}");
        assert!(rule.contains("angle grid"), "{rule}");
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
            if let Some(t) = epicycle_system::Channel::named(&c.name, 3) {
                assert_eq!(t.unit, c.unit, "{}", c.name);
            }
        }
    }
}

/// The condition-monitoring algorithms of `epicycle-analysis` on the real CWRU record 130
/// (drive-end SKF 6205 bearing with a 0.007 in outer-race fault, 12 kHz, 0 hp).
mod cwru {
    use epicycle_analysis::{
        BearingGeometry, KurtogramOptions, WelchOptions, Window, bearing_frequencies,
        fast_kurtogram, kurtogram_envelope_spectrum, welch_psd,
    };
    use epicycle_io::read_signals;
    use epicycle_testkit::measured::measured_file;

    /// The fast kurtogram picks a band that holds a resonance the fault excites, and the
    /// envelope spectrum in that band has its strongest line at BPFO.
    ///
    /// The resonances are found independently of the kurtogram, from the Welch PSD of the
    /// faulty record over that of the healthy record 097 (same drive-end sensor, same
    /// speed, 48 kHz), both on an 11.7 Hz grid, smoothed over 8 lines: the ratio peaks at
    /// 3480 Hz (x 10^4) and, above 4.5 kHz, at 5240 Hz (x 250). The kurtogram chooses
    /// the band 4500-6000 Hz (kurtosis 3.9; the band 2000-4000 Hz round the stronger
    /// resonance has 3.2: it holds more energy, but its impacts ring longer and overlap
    /// more, so its envelope is less peaky).
    #[test]
    fn kurtogram_band_holds_a_fault_resonance_and_envelope_peaks_at_bpfo() {
        let set = read_signals(
            &measured_file("cwru_130_outer_race_12k.mat"),
            Some(12_000.0),
        )
        .unwrap();
        let de = set.get("X130_DE_time").unwrap();
        let rpm = set.scalar("X130RPM").unwrap();
        let f = bearing_frequencies(&BearingGeometry::SKF_6205, rpm / 60.0).unwrap();

        let k = fast_kurtogram(&de.samples, de.fs_hz, &KurtogramOptions::default()).unwrap();
        let b = k.best;

        // the PSD ratio faulty / healthy, smoothed over 8 lines
        let healthy =
            read_signals(&measured_file("cwru_097_normal_48k.mat"), Some(48_000.0)).unwrap();
        let h = healthy.get("X097_DE_time").unwrap();
        let pf = welch_psd(&de.samples, de.fs_hz, &WelchOptions::hann(1024)).unwrap();
        let ph = welch_psd(&h.samples, h.fs_hz, &WelchOptions::hann(4096)).unwrap();
        assert!((pf.df_hz - ph.df_hz).abs() < 1e-9);
        let ratio = |kk: usize| {
            pf.psd[kk - 4..kk + 4].iter().sum::<f64>() / ph.psd[kk - 4..kk + 4].iter().sum::<f64>()
        };
        let peak_ratio = |lo: f64, hi: f64| {
            let (lo, hi) = ((lo / pf.df_hz).ceil() as usize, (hi / pf.df_hz) as usize);
            (lo.max(4)..hi.min(pf.psd.len() - 4))
                .map(|kk| (kk as f64 * pf.df_hz, ratio(kk)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
        };
        let (f_all, r_all) = peak_ratio(0.0, 6000.0);
        let (f_res, r_res) = peak_ratio(b.lo_hz, b.hi_hz);

        let s = kurtogram_envelope_spectrum(&de.samples, de.fs_hz, &k, Window::Hann).unwrap();
        // strongest line of the envelope spectrum between 20 Hz and 500 Hz
        let lo = s.index_of(20.0).unwrap();
        let hi = s.index_of(500.0).unwrap();
        let (i, a) = s.amplitude[lo..=hi]
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        let f_line = s.freq_hz(lo + i);
        eprintln!(
            "CWRU 130: {rpm} rpm, BPFO {:.2} Hz; kurtogram best level {:.3} band {:.1}..{:.1} Hz \
             (kurtosis {:.2}); envelope line \
             {f_line:.3} Hz amplitude {a:.4} g (resolution {:.3} Hz); PSD ratio peak \
             {f_all:.0} Hz (x {r_all:.0}), in the band {f_res:.0} Hz (x {r_res:.0})",
            f.bpfo_hz, b.level, b.lo_hz, b.hi_hz, b.kurtosis, s.resolution_hz
        );
        // the band holds a resonance the fault raised by more than 20 dB
        assert!(
            r_res > 100.0,
            "{b:?}: PSD ratio at most {r_res} in the band"
        );
        assert!(b.kurtosis > 2.0, "{b:?}");
        // BPFO within 1.5 % (the rolling elements slip: Randall and Antoni 2011) and
        // within two lines of the grid
        assert!(
            (f_line - f.bpfo_hz).abs() < 0.015 * f.bpfo_hz,
            "{f_line} vs {}",
            f.bpfo_hz
        );
    }
}

/// The analysis options fuzzed over short records: every combination of spectra, bands,
/// kinematics, kurtogram, TSA (shaft and planetary), order and cepstrum with numbers
/// from the sensible to the absurd (negative, zero, NaN, 1e300 rpm, a million samples per
/// tooth, teeth counts of 0). Each input gives an analysis or a typed error, under a
/// memory limit of 256 MiB, never a panic or an allocation abort; the work of each is
/// bounded by the options' own limits.
mod fuzz_analysis {
    use epicycle_analysis as an;
    use epicycle_report::{
        AnalyzeOptions, KinematicsOptions, PlanetaryChoice, ShaftSpeed, TsaChoice, analyze_signal,
    };
    use proptest::prelude::*;
    use proptest::test_runner::TestRunner;

    fn number() -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => 0.0..3000.0f64,
            1 => proptest::sample::select(vec![
                0.0, -1.0, f64::NAN, f64::INFINITY, -f64::INFINITY, 1e-300, 1e9, 1e12, 1e300,
                f64::MAX, f64::MIN_POSITIVE,
            ]),
            1 => any::<f64>(),
        ]
    }

    fn count() -> impl Strategy<Value = usize> {
        prop_oneof![
            4 => 0usize..64,
            1 => proptest::sample::select(vec![0usize, 1, 2, 1 << 20, 1_000_000, usize::MAX]),
        ]
    }

    fn teeth() -> impl Strategy<Value = an::GearTeeth> {
        (0u32..120, 0u32..120, 0u32..240, 0u32..9).prop_map(|(sun, planet, ring, planets)| {
            an::GearTeeth {
                sun,
                planet,
                ring,
                planets,
            }
        })
    }

    fn options() -> impl Strategy<Value = AnalyzeOptions> {
        let spectra = (
            proptest::sample::select(vec![
                an::Window::Hann,
                an::Window::Rectangular,
                an::Window::FlatTop,
            ]),
            proptest::option::of((number(), number())),
            any::<bool>(),
            any::<bool>(),
            proptest::option::of(count()),
            count(),
        );
        let kinematics = proptest::option::of(
            (
                number(),
                proptest::option::of(number()),
                proptest::option::of(number()),
                proptest::option::of(number()),
                teeth(),
                0u32..6,
            )
                .prop_map(|(rpm, supply_hz, slip, tolerance_hz, teeth, pole_pairs)| {
                    KinematicsOptions {
                        rpm,
                        supply_hz,
                        slip,
                        tolerance_hz,
                        signal_kind: None,
                        teeth,
                        pole_pairs,
                        bearing: None,
                    }
                }),
        );
        let cm = (
            any::<bool>(),
            proptest::option::of(count()),
            proptest::option::of(number().prop_map(|rpm| ShaftSpeed::Constant { rpm })),
            proptest::option::of(
                (
                    0u32..200,
                    any::<bool>(),
                    proptest::option::of(
                        (teeth(), count(), proptest::option::of(number()), number()).prop_map(
                            |(teeth, samples_per_tooth, window_teeth, sensor_rev)| {
                                PlanetaryChoice {
                                    teeth,
                                    samples_per_tooth,
                                    window_teeth,
                                    sensor_rev,
                                }
                            },
                        ),
                    ),
                )
                    .prop_map(|(teeth, indicators, planetary)| TsaChoice {
                        teeth,
                        indicators,
                        planetary,
                    }),
            ),
            any::<bool>(),
            any::<bool>(),
        );
        (spectra, kinematics, cm).prop_map(
            |(
                (window, band_hz, envelope, stft, segment, peaks),
                kinematics,
                (kurtogram, kurtogram_levels, shaft, tsa, order, cepstrum),
            )| {
                AnalyzeOptions {
                    window,
                    band_hz,
                    envelope,
                    stft,
                    segment,
                    peaks,
                    kinematics,
                    kurtogram,
                    kurtogram_levels,
                    shaft,
                    tsa,
                    order,
                    cepstrum,
                    ..AnalyzeOptions::default()
                }
            },
        )
    }

    fn signal() -> impl Strategy<Value = epicycle_io::Signal> {
        (
            prop_oneof![4 => 0usize..8192, 1 => Just(0usize), 1 => Just(1usize)],
            prop_oneof![4 => Just(12_800.0), 1 => number()],
            prop_oneof![4 => Just(1.0), 1 => number()],
        )
            .prop_map(|(n, fs_hz, scale)| epicycle_io::Signal {
                name: "acc_top".into(),
                unit: "mV".into(),
                fs_hz,
                samples: (0..n)
                    .map(|i| {
                        let t = i as f64 / 12_800.0;
                        scale
                            * ((std::f64::consts::TAU * 285.0 * t).sin()
                                + 0.1 * (i as f64 * 0.7).sin())
                    })
                    .collect(),
            })
    }

    #[test]
    fn analysis_options() {
        let t0 = std::time::Instant::now();
        let (ran, analysed) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
        let r = TestRunner::new(epicycle_testkit::fuzz::config(1024, 0xa4_a1f5)).run(
            &(signal(), options()),
            |(sig, opts)| {
                ran.set(ran.get() + 1);
                let out = epicycle_io::with_max_bytes(256 << 20, || analyze_signal(&sig, &opts));
                match out {
                    Ok(_) => analysed.set(analysed.get() + 1),
                    Err(e) => prop_assert!(!e.to_string().is_empty()),
                }
                Ok(())
            },
        );
        eprintln!(
            "fuzz analysis: {} inputs ({} analysed) in {:.2?}",
            ran.get(),
            analysed.get(),
            t0.elapsed()
        );
        if let Err(e) = r {
            panic!("fuzz analysis: {e}");
        }
    }
}

/// The summary's means and RMS values are over whole supply periods: the three phase
/// currents of `steady-1200`, a balanced set, have one RMS (over the last quarter as it
/// was, 20.09 periods, they differed by 0.027 A).
#[test]
fn the_summary_takes_the_phase_rms_over_whole_supply_periods() {
    use epicycle_gear::PlanetarySet;
    use epicycle_report::summarise;
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
    let mut sc = Scenario::built_in("steady-1200").unwrap().unwrap();
    sc.output.channels = [
        "i_a",
        "i_b",
        "i_c",
        "f_supply",
        "motor_speed_rpm",
        "speed_ref_rpm",
    ]
    .map(String::from)
    .to_vec();
    let rec = simulate(&cfg, &sc, &mut |_| true).unwrap();
    let s = summarise(&rec, cfg.motor.pole_pairs as f64, &set, Some(&sc.speed));
    let rms = s.current_rms_a.map(|f| f.value().unwrap());
    println!("RMS {rms:?} over {:?} periods", s.periods);
    assert_eq!(s.periods, Some(20));
    for r in &rms[1..] {
        assert!((r - rms[0]).abs() < 1e-4, "{rms:?}");
    }
    assert!((rms[0] - 8.3484).abs() < 1e-3, "{rms:?}");
}
