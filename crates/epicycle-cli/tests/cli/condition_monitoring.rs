//! `analyze`'s condition-monitoring options: kurtogram and bearing lines, time-synchronous
//! averages of the shaft and of the planetary set, indicators and their baseline, order
//! spectra from a tachometer or a speed channel.

use crate::common::*;
use epicycle_testkit::measured::measured_dir;
use std::path::{Path, PathBuf};

/// A shaft at 25 Hz +- 2 Hz (0.5 Hz modulation), 10 kHz, 2 s: a signal of 17 cycles
/// per revolution (amplitude 1) and 3 Hz in time (amplitude 0.5, not shaft-locked),
/// a once-per-revolution tachometer (high for the first tenth of each revolution),
/// the speed in rpm and a constant column.
fn write_shaft_csv(dir: &Path) -> PathBuf {
    let fs = 10_000.0;
    let tau = std::f64::consts::TAU;
    let mut text = String::from("time [s],accel [m/s2],tacho [V],speed [rpm],flat [V]\n");
    for i in 0..(2.0 * fs) as usize {
        let t = i as f64 / fs;
        // angle [rev] of f(t) = 25 + 2 sin(2 pi 0.5 t)
        let rev = 25.0 * t + 2.0 * (1.0 - (tau * 0.5 * t).cos()) / (tau * 0.5);
        let f = 25.0 + 2.0 * (tau * 0.5 * t).sin();
        let x = (tau * 17.0 * rev).sin() + 0.5 * (tau * 3.0 * t).sin();
        let tacho = if rev.fract() < 0.1 { 5.0 } else { 0.0 };
        text.push_str(&format!("{t},{x},{tacho},{},1\n", 60.0 * f));
    }
    write(dir, "shaft.csv", &text)
}

/// Asserts that each indicator `keys` of `indicators` is finite and positive.
#[track_caller]
fn assert_positive(indicators: &serde_json::Value, keys: &[&str]) {
    for k in keys {
        let x = indicators[k].as_f64().unwrap_or(f64::NAN);
        assert!(x.is_finite() && x > 0.0, "{k} = {x}");
    }
}

/// CWRU record 130 (outer-race fault of the SKF 6205 at 1796 rpm, the file's
/// `X130RPM`): the kurtogram's band has the strongest envelope line within 1.5 % of
/// BPFO (107.30 Hz), and BPFO is the strongest of the bearing lines; the geometry
/// given as numbers gives the same lines; the figures are written.
#[test]
fn cwru_130_kurtogram_finds_the_outer_race_line() {
    let p = measured_dir().join("cwru_130_outer_race_12k.mat");
    let dir = tmp_dir("kurtogram");
    let run = |bearing: &str, out: bool| {
        let mut args = vec!["--fs", "12000", "--channel", "X130_DE_time"];
        args.extend(["--kurtogram", "--bearing", bearing]);
        if out {
            args.extend(["--out", s(&dir)]);
        }
        analyze(&p, &args)
    };
    let v = run("skf-6205", true);
    let k = &v["kurtogram"];
    let b = &k["bearing"];
    assert_eq!(b["rpm"], 1796.0);
    assert_eq!(b["rpm_source"], "file scalar X130RPM");
    let bpfo = b["frequencies"]["bpfo_hz"].as_f64().unwrap();
    assert!((bpfo - 107.30).abs() < 0.01, "{bpfo}");
    let e0 = k["envelope_peaks"][0]["freq_hz"].as_f64().unwrap();
    assert!((e0 / bpfo - 1.0).abs() < 0.015, "{e0} vs BPFO {bpfo}");
    assert_eq!(b["strongest"], "BPFO");
    let kurt = k["best"]["kurtosis"].as_f64().unwrap();
    assert!(kurt > 1.0, "{kurt}");
    let files = figure_files(&v, "figures");
    for f in ["kurtogram.png", "kurtogram_envelope.png"] {
        assert!(files.iter().any(|x| x == f), "{f} not in {files:?}");
    }
    let g = run("9,7.94,39.04,0", false);
    // the explicit geometry of the 6205 (mm to m rounds in the last digits)
    for f in ["ftf_hz", "bpfo_hz", "bpfi_hz", "bsf_hz"] {
        let (x, y) = (
            g["kurtogram"]["bearing"]["frequencies"][f]
                .as_f64()
                .unwrap(),
            b["frequencies"][f].as_f64().unwrap(),
        );
        assert!((x / y - 1.0).abs() < 1e-12, "{f}: {x} vs {y}");
    }
    // without the new flags no kurtogram key
    let plain = analyze(&p, &["--fs", "12000"]);
    assert!(plain.get("kurtogram").is_none() && plain.get("tsa").is_none());
}

/// A simulated run's ring acceleration: TSA over the sun at 1200 rpm and the
/// indicators, all finite, at least one revolution averaged.
#[test]
fn simulated_ring_vibration_tsa_and_indicators() {
    let dir = tmp_dir("cm-sim");
    let file = simulated_1200(&dir.join("run"), "0.6", &[]);
    let figs = dir.join("figs");
    let v = analyze(
        &file,
        &[
            "--channel",
            "ring_acc_y",
            "--tsa",
            "--indicators",
            "--rpm",
            "1200",
            "--out",
            s(&figs),
        ],
    );
    let t = &v["tsa"];
    assert!(t["revolutions"].as_u64().unwrap() > 0, "{t}");
    assert_eq!(t["teeth"], 17, "the sun of the default gear set");
    assert!((t["mean_rpm"].as_f64().unwrap() - 1200.0).abs() < 1e-6);
    assert_positive(
        &v["indicators"],
        &[
            "fm0",
            "fm4",
            "na4",
            "nb4",
            "m6a",
            "m8a",
            "energy_ratio",
            "sideband_level_factor",
            "residual_kurtosis",
        ],
    );
    assert!(figure_files(&v, "figures").iter().any(|f| f == "tsa.png"));
}

/// `--tsa planetary` on a simulated run, the sun's angle from its speed channel: the
/// sun's and the three planets' windowed averages, their indicators, the tables and
/// the figure; a bare `--tsa` is still the shaft's.
#[test]
fn simulated_ring_vibration_planetary_tsa() {
    let dir = tmp_dir("cm-planetary");
    let run = dir.join("run");
    let file = simulated_1200(&run, "1.5", &[]);
    let figs = dir.join("figs");
    // The planetary TSA of `channel` with the sun's speed channel, and `extra`.
    let planetary = |channel: &str, extra: &[&str]| {
        let mut args = vec![
            "--channel",
            channel,
            "--tsa",
            "planetary",
            "--speed-channel",
            "sun_speed_rpm",
        ];
        args.extend_from_slice(extra);
        analyze(&file, &args)
    };
    let v = planetary(
        "ring_acc_y",
        &[
            "--indicators",
            "--samples-per-tooth",
            "32",
            "--out",
            s(&figs),
        ],
    );
    assert!(v.get("tsa").is_none(), "{v}");
    let p = &v["planetary_tsa"];
    assert_eq!(p["samples_per_tooth"], 32);
    assert!((p["window_teeth"].as_f64().unwrap() - 88.0 / 3.0).abs() < 1e-9);
    assert!(p["carrier_revolutions"].as_u64().unwrap() >= 2, "{p}");
    let rpm = p["mean_carrier_rpm"].as_f64().unwrap();
    assert!((rpm - 1200.0 * 17.0 / 105.0).abs() < 2.0, "{rpm}");
    let avgs = p["averages"].as_array().unwrap();
    let names: Vec<&str> = avgs.iter().map(|a| a["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["sun", "planet 1", "planet 2", "planet 3"]);
    for (a, (teeth, samples)) in avgs
        .iter()
        .zip([(17, 544), (34, 1088), (34, 1088), (34, 1088)])
    {
        assert_eq!(a["teeth"], teeth, "{a}");
        assert_eq!(a["samples"], samples, "{a}");
        assert_positive(&a["indicators"], &["fm4", "na4", "nb4"]);
    }
    let files = figure_files(&v, "figures");
    assert!(files.iter().any(|f| f == "planetary_tsa.png"), "{files:?}");
    assert_eq!(
        p["sensor_rev"], 0.0,
        "the fixed-frame Y channel is no sensor's"
    );
    // the built-in accelerometer's channel: planet 1 passes it (theta_s - phi_1) mod
    // 360 deg of carrier rotation after the first sample, from run.json
    let meta = read_json(&run.join("run.json"));
    let phi_1 = meta["planet_angles_at_start_deg"][0].as_f64().unwrap();
    assert!((0.0..360.0).contains(&phi_1), "{phi_1}");
    let acc = planetary("acc_top", &[]);
    let want = (90.0 - phi_1).rem_euclid(360.0) / 360.0;
    let got = acc["planetary_tsa"]["sensor_rev"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-12, "{got} {want}");
    // the flag still decides when given
    let given = planetary("acc_top", &["--sensor-deg", "36"]);
    assert_eq!(given["planetary_tsa"]["sensor_rev"], 0.1);
    // the bare flag: the shaft's TSA, as before
    let plain = analyze(
        &file,
        &["--channel", "ring_acc_y", "--tsa", "--rpm", "1200"],
    );
    assert!(plain.get("planetary_tsa").is_none() && plain["tsa"]["teeth"] == 17);
    // a window too narrow for the record names the flag
    let err = failed(&epicycle(&[
        "analyze",
        s(&file),
        "--channel",
        "ring_acc_y",
        "--tsa",
        "planetary",
        "--rpm",
        "1200",
        "--window-teeth",
        "0.5",
    ]));
    assert!(
        err.contains("--window-teeth 0.5") && err.contains("not covered"),
        "{err}"
    );
    // an unknown kind names the choices
    let err = failed(&epicycle(&["analyze", s(&file), "--tsa", "ring"]));
    assert!(err.contains("planetary"), "{err}");
}

/// `--baseline`: NA4 and NB4 normalised by a healthy run's residual and envelope
/// variances. The run as its own baseline gives the plain definition (NA4 = the
/// residual kurtosis); a missing sun tooth's NA4 over the healthy baseline exceeds the
/// healthy run's, for the shaft TSA and the planetary windowed one.
#[test]
fn indicators_with_a_healthy_baseline() {
    let missing = "[[gear_faults]]\nkind = \"missing\"\ngear = \"sun\"\n";
    let (dir, faulty_toml) = dir_with("cm-baseline", "faulty.toml", missing);
    let healthy = simulated_1200(&dir.join("healthy"), "1.5", &[]);
    let faulty = simulated_1200(&dir.join("faulty"), "1.5", &["--config", s(&faulty_toml)]);
    let (h, f) = (healthy.as_path(), faulty.as_path());
    let analyze = |file: &Path, baseline: Option<&Path>, planetary: bool| {
        let mut args = vec!["--channel", "ring_acc_y", "--indicators"];
        if planetary {
            args.extend(["--tsa", "planetary", "--speed-channel", "sun_speed_rpm"]);
        } else {
            args.extend(["--rpm", "1200"]);
        }
        if let Some(b) = baseline {
            args.extend(["--baseline", s(b)]);
        }
        analyze(file, &args)
    };
    let plain = analyze(h, None, false);
    let own = analyze(h, Some(h), false);
    let faulty = analyze(f, Some(h), false);
    let na4 = |v: &serde_json::Value| v["indicators"]["na4"].as_f64().unwrap();
    let (p, o) = (na4(&plain), na4(&own));
    eprintln!(
        "NA4 healthy {p:.4}, healthy over itself {o:.4}, missing tooth over healthy {:.4}",
        na4(&faulty)
    );
    assert!((o / p - 1.0).abs() < 1e-12, "{o} vs {p}");
    let rk = own["indicators"]["residual_kurtosis"].as_f64().unwrap();
    assert!(
        (o / rk - 1.0).abs() < 1e-12,
        "{o} vs residual kurtosis {rk}"
    );
    let b = own["indicators"]["baseline"].as_str().unwrap();
    assert!(b.contains("baseline record"), "{b}");
    assert!(na4(&faulty) > o, "{} vs {o}", na4(&faulty));
    // planetary: the sun's windowed average
    let sun = |v: &serde_json::Value| {
        v["planetary_tsa"]["averages"][0]["indicators"]["na4"]
            .as_f64()
            .unwrap()
    };
    let (po, pf) = (analyze(h, Some(h), true), analyze(f, Some(h), true));
    let pp = analyze(h, None, true);
    eprintln!(
        "windowed sun NA4: healthy {:.4}, over itself {:.4}, missing tooth over healthy {:.4}",
        sun(&pp),
        sun(&po),
        sun(&pf)
    );
    assert!((sun(&po) / sun(&pp) - 1.0).abs() < 1e-12);
    assert!(sun(&pf) > sun(&po));
    // a baseline file without the speed channel names it
    let err = failed(&epicycle(&[
        "analyze",
        s(f),
        "--channel",
        "ring_acc_y",
        "--indicators",
        "--speed-channel",
        "sun_speed_rpm",
        "--baseline",
        s(&faulty_toml),
    ]));
    assert!(err.contains("--baseline"), "{err}");
}

/// The tachometer and the speed channel give the same shaft: the TSA keeps the
/// 17th order (amplitude 1) and drops the 3 Hz tone; the order spectrum's strongest
/// line is order 17.
#[test]
fn tacho_and_speed_channels_give_the_shaft_orders() {
    let dir = tmp_dir("shaft");
    let csv = write_shaft_csv(&dir);
    for src in [vec!["--tacho", "tacho"], vec!["--speed-channel", "speed"]] {
        let mut args = vec![
            "--channel",
            "accel",
            "--tsa",
            "--shaft-teeth",
            "17",
            "--order",
            "--cepstrum",
        ];
        args.extend(&src);
        let v = analyze(&csv, &args);
        let t = &v["tsa"];
        let revs = t["revolutions"].as_u64().unwrap();
        assert!((48..=50).contains(&revs), "{src:?}: {revs} revolutions");
        let rpm = t["mean_rpm"].as_f64().unwrap();
        assert!((rpm / 60.0 - 25.0).abs() < 0.5, "{src:?}: {rpm}");
        // the 17th order is all the average holds: RMS 1/sqrt(2); the 3 Hz tone
        // (RMS 0.35) falls by about sqrt(revolutions)
        let ra = t["rms_average"].as_f64().unwrap();
        assert!((ra - 0.5f64.sqrt()).abs() < 0.02, "{src:?}: RMS {ra}");
        let o = v["order"]["peaks"][0]["order"].as_f64().unwrap();
        assert!((o - 17.0).abs() < 0.05, "{src:?}: order {o}");
        assert!(v["cepstrum"]["peaks"].as_array().is_some());
    }
}

#[test]
fn bad_condition_monitoring_options_name_the_flag_and_the_fix() {
    let dir = tmp_dir("cm-bad");
    let csv = write_shaft_csv(&dir);
    let c = s(&csv);
    let tsa = ["analyze", c, "--channel", "accel", "--tsa"];
    let tsa_with = |extra: &[&'static str]| [&tsa[..], extra].concat();
    for (args, needles) in [
        (tsa_with(&[]), vec!["--tsa", "shaft speed", "--tacho"]),
        (
            vec!["analyze", c, "--channel", "accel", "--order"],
            vec!["--order", "shaft speed"],
        ),
        (
            tsa_with(&["--tacho", "nope"]),
            vec!["--tacho nope", "no channel", "accel, tacho"],
        ),
        (
            tsa_with(&["--tacho", "flat"]),
            vec!["--tacho", "0 pulses", "tachometer"],
        ),
        (
            tsa_with(&["--speed-channel", "rpm"]),
            vec!["--speed-channel rpm", "no channel"],
        ),
        (
            tsa_with(&["--tacho", "tacho", "--shaft-teeth", "5000"]),
            vec!["--shaft-teeth 5000", "Nyquist order"],
        ),
        (
            vec!["analyze", c, "--kurtogram", "--levels", "20"],
            vec!["--levels 20", "floor(log2 N) - 7", "7 levels or fewer"],
        ),
        (
            vec!["analyze", c, "--kurtogram", "--bearing", "ball"],
            vec!["unknown bearing", "skf-6205"],
        ),
        (
            vec![
                "analyze",
                c,
                "--kurtogram",
                "--bearing",
                "9,40,39,0",
                "--rpm",
                "1500",
            ],
            vec!["--bearing", "pitch diameter"],
        ),
    ] {
        let err = refused(&args);
        let flat: String = err.split_whitespace().collect::<Vec<_>>().join(" ");
        for n in needles {
            assert!(flat.contains(n), "{args:?}: `{n}` not in {flat}");
        }
    }
}
