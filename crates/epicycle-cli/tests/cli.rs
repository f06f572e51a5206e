//! Integration tests of the `epicycle` binary, one module per subcommand.

use std::path::PathBuf;
use std::process::{Command, Output};

fn epicycle(args: &[&str]) -> Output {
    // A working directory of its own: a command's default output (`runs/...`) never lands
    // in the checkout, and two tests never share it.
    let cwd = tempfile::tempdir().expect("a temporary directory");
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(args)
        .current_dir(cwd.path())
        .output()
        .expect("run epicycle")
}

/// A fresh directory of its own for one test, removed when it goes out of scope.
///
/// Its name is random, not derived from the process id: two checkouts tested at once on
/// one machine (or in containers sharing `/tmp`, where the ids repeat) must not share it.
struct TestDir(tempfile::TempDir);

impl std::ops::Deref for TestDir {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        self.0.path()
    }
}

fn tmp_dir(name: &str) -> TestDir {
    TestDir(
        tempfile::Builder::new()
            .prefix(&format!("epicycle-cli-{name}-"))
            .tempdir()
            .expect("create a temporary directory"),
    )
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

mod analyze {
    use super::*;
    use epicycle_testkit::measured::measured_dir;

    /// A gear-mesh-like CSV: the paper's gearbox at 600 rpm, fm = 142.476 Hz with its
    /// second harmonic and carrier sidebands.
    fn write_mesh_csv(dir: &std::path::Path) -> PathBuf {
        let fs = 12_800.0;
        let fm = 10.0 * 17.0 * 88.0 / 105.0;
        let fc = 10.0 * 17.0 / 105.0;
        let tau = std::f64::consts::TAU;
        let mut text = String::from("time [s],accel [m/s2]\n");
        for i in 0..(8.0 * fs) as usize {
            let t = i as f64 / fs;
            let x = (1.0 + 0.3 * (tau * fc * t).cos()) * (tau * fm * t).sin()
                + 0.2 * (tau * 2.0 * fm * t).sin();
            text.push_str(&format!("{t},{x}\n"));
        }
        let p = dir.join("mesh.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    /// Our own signal files read back at their own rate in every format, with one time
    /// column, and a default channel that is not the time axis.
    #[test]
    fn our_own_files_read_back_at_their_rate_in_every_format() {
        let dir = tmp_dir("own");
        let run = dir.join("run");
        // Round durations are the hard case: the last time printed `1` or `2`.
        for duration in ["1", "0.5"] {
            let out = epicycle(&[
                "simulate",
                "steady-1200",
                "--duration",
                duration,
                "--from",
                "0",
                "--no-figures",
                "--force",
                "--out",
                run.to_str().unwrap(),
            ]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let csv = std::fs::read_to_string(run.join("signals.csv")).unwrap();
            let header = csv.lines().next().unwrap();
            assert_eq!(header.matches("time_s").count(), 1, "{header}");
            let mut lines = Vec::new();
            for f in ["signals.csv", "signals.npz", "signals.mat"] {
                let p = run.join(f);
                let v = json(&epicycle(&[
                    "analyze",
                    p.to_str().unwrap(),
                    "--channel",
                    "i_a",
                    "--json",
                ]));
                assert_eq!(v["fs_hz"], 12_800.0, "{f} at {duration} s");
                lines.push(v["peaks"][0]["freq_hz"].as_f64().unwrap());
                let d = json(&epicycle(&["analyze", p.to_str().unwrap(), "--json"]));
                assert_ne!(d["channel"], "time_s", "{f}");
            }
            assert!((lines[0] - 40.18).abs() < 0.01, "{lines:?}");
            assert!(lines.iter().all(|l| *l == lines[0]), "{lines:?}");
        }
    }

    #[test]
    fn generated_csv_with_kinematics_and_figures() {
        let dir = tmp_dir("csv");
        let csv = write_mesh_csv(&dir);
        let out_dir = tmp_dir("figs");
        let out = epicycle(&[
            "analyze",
            csv.to_str().unwrap(),
            "--rpm",
            "600",
            "--envelope",
            "--stft",
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ]);
        let v = json(&out);
        assert_eq!(v["fs_hz"], 12_800.0);
        assert_eq!(v["samples"], 102_400);
        assert_eq!(v["channel"], "accel");
        assert_eq!(v["unit"], "m/s2");
        let p0 = &v["peaks"][0];
        assert!(
            (p0["freq_hz"].as_f64().unwrap() - 142.476).abs() < 0.01,
            "{p0}"
        );
        assert!(
            (p0["amplitude"].as_f64().unwrap() - 1.0).abs() < 0.01,
            "{p0}"
        );
        let k = &v["kinematics"];
        assert!((k["table"]["mesh_hz"].as_f64().unwrap() - 142.48).abs() < 0.005);
        assert!((k["table"]["carrier_hz"].as_f64().unwrap() - 1.619).abs() < 0.0005);
        let row = |name: &str| {
            k["matches"]
                .as_array()
                .unwrap()
                .iter()
                .find(|m| m["name"] == name)
                .cloned()
                .unwrap_or_else(|| panic!("no {name}"))
        };
        assert_eq!(k["signal_kind"], "vibration");
        assert_eq!(row("f_m")["found"], true);
        assert_eq!(row("2 f_m")["found"], true);
        assert_eq!(row("f_m + f_c")["found"], true);
        assert_eq!(row("f_m - f_c")["found"], true);
        assert_eq!(row("3 f_m")["found"], false);
        // the AM sidebands are 0.3 / 2 = 0.15 of the carrier: -16.5 dB re 1 m/s2
        assert!(
            (row("f_m + f_c")["amplitude_db"].as_f64().unwrap() - 20.0 * 0.15f64.log10()).abs()
                < 0.2
        );
        // the envelope shows the carrier rotation (the modulation)
        let e0 = &v["envelope_peaks"][0];
        assert!(
            (e0["freq_hz"].as_f64().unwrap() - 1.619).abs() < 0.02,
            "{e0}"
        );
        assert!(v["stft"]["frames"].as_u64().unwrap() > 10);
        let figs: Vec<&str> = v["figures"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert_eq!(figs.len(), 4, "{figs:?}");
        for f in figs {
            assert!(std::fs::metadata(f).unwrap().len() > 10_000, "{f}");
        }
    }

    #[test]
    fn measured_uff_file() {
        let p = measured_dir().join("uff58_ascii_65536hz.uff");
        let v = json(&epicycle(&[
            "analyze",
            p.to_str().unwrap(),
            "--json",
            "--window",
            "flat-top",
            "--band",
            "100:2000",
        ]));
        assert_eq!(v["fs_hz"], 65_536.0);
        assert_eq!(v["samples"], 79_292);
        assert_eq!(v["unit"], "Pa");
        assert_eq!(v["window"], "flat-top");
        let k = v["indices"]["kurtosis"].as_f64().unwrap();
        assert!(k.is_finite() && k > 1.0, "{k}");
        for p in v["peaks"].as_array().unwrap() {
            let f = p["freq_hz"].as_f64().unwrap();
            assert!((100.0..=2000.0).contains(&f), "{f}");
        }
    }

    /// A TDMS file written by nptdms (`test-data/tdms/contiguous.tdms`): the channel is
    /// `group/channel`, its rate comes from `wf_increment` and sets the set's rate.
    #[test]
    fn tdms_file_any_channel() {
        let p = epicycle_testkit::measured::tdms_dir().join("contiguous.tdms");
        let v = json(&epicycle(&[
            "analyze",
            p.to_str().unwrap(),
            "--channel",
            "accel/x",
            "--json",
        ]));
        assert_eq!(v["fs_hz"], 51_200.0);
        assert_eq!(v["samples"], 500);
        assert_eq!(v["unit"], "m/s^2");
        // accel/x = 3.25 sin(2 pi 1234.5 t) + 0.125: the strongest peak within 2 bins
        let f0 = v["peaks"][0]["freq_hz"].as_f64().unwrap();
        assert!((f0 - 1234.5).abs() < 2.0 * 51_200.0 / 500.0, "{f0}");
        // a channel at another rate: the set is at its rate
        let v = json(&epicycle(&[
            "analyze",
            p.to_str().unwrap(),
            "--channel",
            "motor/speed",
            "--json",
        ]));
        assert_eq!(v["fs_hz"], 100.0);
        assert_eq!(v["samples"], 40);
        assert_eq!(v["unit"], "rpm");
        // a bare channel name is no TDMS channel name: the message lists the real ones
        let out = epicycle(&["analyze", p.to_str().unwrap(), "--channel", "x"]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("accel/x") && err.contains("contiguous.tdms"),
            "{err}"
        );
    }

    #[test]
    fn measured_mat_file_needs_and_takes_a_rate() {
        let p = measured_dir().join("cwru_130_outer_race_12k.mat");
        let out = epicycle(&["analyze", p.to_str().unwrap(), "--json"]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--fs") && err.contains("cwru_130"), "{err}");
        let v = json(&epicycle(&[
            "analyze",
            p.to_str().unwrap(),
            "--fs",
            "12000",
            "--channel",
            "X130_DE_time",
            "--envelope",
            "--json",
        ]));
        assert_eq!(v["fs_hz"], 12_000.0);
        assert_eq!(v["channel"], "X130_DE_time");
        // SKF 6205 outer-race fault at 1796 rpm: BPFO = 9/2 (1 - 7.94/39.04) 29.93 Hz = 107.3 Hz
        let e0 = v["envelope_peaks"][0]["freq_hz"].as_f64().unwrap();
        assert!((e0 - 107.3).abs() < 1.0, "{e0}");
    }

    /// An npz record of `n` samples at 12.8 kHz: a 300 Hz tone, and a `speed` channel
    /// of `rpm`.
    fn write_tone_npz(dir: &std::path::Path, n: usize, rpm: f64) -> PathBuf {
        let x: Vec<f64> = (0..n)
            .map(|i| (std::f64::consts::TAU * 300.0 * i as f64 / 12_800.0).sin())
            .collect();
        let p = dir.join("tone.npz");
        epicycle_io::write_npz(
            &p,
            &[("x", &x), ("speed", &vec![rpm; n]), ("fs_hz", &[12_800.0])],
        )
        .unwrap();
        p
    }

    fn refused(args: &[&str], env: Option<(&str, &str)>) -> String {
        let mut c = Command::new(env!("CARGO_BIN_EXE_epicycle"));
        c.args(args);
        if let Some((k, v)) = env {
            c.env(k, v);
        }
        let out = c.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(
            !err.contains("panicked") && !err.contains("allocation"),
            "{err}"
        );
        err
    }

    /// A 4 MB record read under a 64 MiB limit: analysed plainly, refused with --band,
    /// --stft and --envelope (about twenty copies of the record at the zoom), the message
    /// naming the estimate and the limit, whether the limit comes from the environment or
    /// --max-memory.
    #[test]
    fn the_peak_of_an_analysis_is_held_to_the_memory_limit() {
        let dir = tmp_dir("peak");
        let f = write_tone_npz(&dir, 1 << 19, 1200.0);
        let f = f.to_str().unwrap();
        let mut plain = Command::new(env!("CARGO_BIN_EXE_epicycle"));
        plain.args(["analyze", f, "--channel", "x", "--json"]);
        plain.env("EPICYCLE_MAX_MEMORY", "64M");
        json(&plain.output().unwrap());
        let heavy = [
            "analyze",
            f,
            "--channel",
            "x",
            "--band",
            "100:2000",
            "--stft",
        ];
        let err = refused(&heavy, Some(("EPICYCLE_MAX_MEMORY", "64M")));
        assert!(
            err.contains("524288 samples")
                && err.contains("would need about")
                && err.contains("memory limit of 67.1 MB"),
            "{err}"
        );
        let mut args = heavy.to_vec();
        args.extend(["--envelope", "--max-memory", "64M"]);
        let err = refused(&args, None);
        assert!(err.contains("memory limit of 67.1 MB"), "{err}");
    }

    /// Requests whose work or memory scales with a number given: a speed channel of
    /// 1e12 rpm, --rpm 1e9 with --tsa planetary or --order, a million samples per mesh
    /// period. Each is refused before it allocates, naming the flag; none aborts or runs
    /// for minutes.
    #[test]
    fn runaway_requests_are_refused_naming_the_flag() {
        let dir = tmp_dir("runaway");
        let f = write_tone_npz(&dir, 25_600, 1e12);
        let f = f.to_str().unwrap();
        let base = ["analyze", f, "--channel", "x"];
        for (extra, needle) in [
            (
                &["--speed-channel", "speed", "--tsa"][..],
                "--speed-channel",
            ),
            (&["--speed-channel", "speed", "--order"], "--speed-channel"),
            (&["--rpm", "1e9", "--tsa", "planetary"], "--rpm"),
            (&["--rpm", "1e9", "--order"], "--rpm"),
            (
                &[
                    "--rpm",
                    "1200",
                    "--tsa",
                    "planetary",
                    "--samples-per-tooth",
                    "1000000",
                ],
                "--samples-per-tooth 1000000",
            ),
        ] {
            let args: Vec<&str> = base.iter().chain(extra).copied().collect();
            let err = refused(&args, None);
            assert!(err.contains(needle), "{args:?}: {err}");
        }
    }

    /// A record near 1e300 overflows its zoomed spectrum to infinity: the figures are
    /// drawn (or refused) at once, not after minutes in the axis's tick search.
    #[test]
    fn figures_of_a_huge_signal_finish() {
        let dir = tmp_dir("huge");
        let x: Vec<f64> = (0..100_000)
            .map(|i| 1e300 * (std::f64::consts::TAU * 300.0 * i as f64 / 12_800.0).sin())
            .collect();
        let f = dir.join("huge.npz");
        epicycle_io::write_npz(&f, &[("x", &x), ("fs_hz", &[12_800.0])]).unwrap();
        let out_dir = dir.join("fig");
        let out = epicycle(&[
            "analyze",
            f.to_str().unwrap(),
            "--band",
            "100:2000",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!err.contains("panicked"), "{err}");
        assert!(out.status.success(), "{err}");
        assert!(out_dir.join("spectrum.png").is_file());
    }

    #[test]
    fn bad_arguments_give_messages_not_panics() {
        let dir = tmp_dir("csv");
        let csv = write_mesh_csv(&dir);
        let c = csv.to_str().unwrap();
        for (args, needle) in [
            (vec!["analyze", "/nonexistent/x.csv"], "/nonexistent/x.csv"),
            (vec!["analyze", c, "--band", "5"], "LO:HI"),
            (vec!["analyze", c, "--band", "300:200"], "LO < HI"),
            (vec!["analyze", c, "--band", "10:9000"], "Nyquist"),
            (vec!["analyze", c, "--fs", "-3"], "positive"),
            (vec!["analyze", c, "--channel", "nope"], "available"),
            (vec!["analyze", c, "--window", "kaiser"], "unknown window"),
            (vec!["analyze", "Cargo.toml"], "unknown extension"),
            // A bearing without fault frequencies is refused as it is read, in its own
            // words, not as a struct when its lines are first needed.
            (
                vec![
                    "analyze",
                    c,
                    "--kurtogram",
                    "--rpm",
                    "1000",
                    "--bearing",
                    "0,7.9,39,0",
                ],
                "0 elements, d = 7.9 mm",
            ),
            (
                vec!["analyze", c, "--bearing", "9,79,39,0"],
                "larger than the element",
            ),
            (
                vec!["analyze", c, "--bearing", "9,7.9,39,95"],
                "contact angle",
            ),
        ] {
            let out = epicycle(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?} succeeded");
            assert!(err.contains(needle), "{args:?}: {err}");
            assert!(!err.contains("panicked"), "{args:?}: {err}");
            assert!(!err.contains("BearingGeometry"), "{args:?}: {err}");
        }
    }
}

mod analyze_cm {
    use super::*;
    use epicycle_testkit::measured::measured_dir;

    /// A shaft at 25 Hz +- 2 Hz (0.5 Hz modulation), 10 kHz, 2 s: a signal of 17 cycles
    /// per revolution (amplitude 1) and 3 Hz in time (amplitude 0.5, not shaft-locked),
    /// a once-per-revolution tachometer (high for the first tenth of each revolution),
    /// the speed in rpm and a constant column.
    fn write_shaft_csv(dir: &std::path::Path) -> PathBuf {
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
        let p = dir.join("shaft.csv");
        std::fs::write(&p, text).unwrap();
        p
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
            let mut args = vec![
                "analyze",
                p.to_str().unwrap(),
                "--fs",
                "12000",
                "--channel",
                "X130_DE_time",
                "--kurtogram",
                "--bearing",
                bearing,
                "--json",
            ];
            if out {
                args.extend(["--out", dir.to_str().unwrap()]);
            }
            json(&epicycle(&args))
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
        let plain = json(&epicycle(&[
            "analyze",
            p.to_str().unwrap(),
            "--fs",
            "12000",
            "--json",
        ]));
        assert!(plain.get("kurtogram").is_none() && plain.get("tsa").is_none());
    }

    /// A simulated run's ring acceleration: TSA over the sun at 1200 rpm and the
    /// indicators, all finite, at least one revolution averaged.
    #[test]
    fn simulated_ring_vibration_tsa_and_indicators() {
        let dir = tmp_dir("cm-sim");
        let run = dir.join("run");
        let out = epicycle(&[
            "simulate",
            "steady-1200",
            "--duration",
            "0.6",
            "--no-figures",
            "--format",
            "npz",
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let figs = dir.join("figs");
        let v = json(&epicycle(&[
            "analyze",
            run.join("signals.npz").to_str().unwrap(),
            "--channel",
            "ring_acc_y",
            "--tsa",
            "--indicators",
            "--rpm",
            "1200",
            "--out",
            figs.to_str().unwrap(),
            "--json",
        ]));
        let t = &v["tsa"];
        assert!(t["revolutions"].as_u64().unwrap() > 0, "{t}");
        assert_eq!(t["teeth"], 17, "the sun of the default gear set");
        assert!((t["mean_rpm"].as_f64().unwrap() - 1200.0).abs() < 1e-6);
        for k in [
            "fm0",
            "fm4",
            "na4",
            "nb4",
            "m6a",
            "m8a",
            "energy_ratio",
            "sideband_level_factor",
            "residual_kurtosis",
        ] {
            let x = v["indicators"][k].as_f64().unwrap_or(f64::NAN);
            assert!(x.is_finite() && x > 0.0, "{k} = {x}");
        }
        assert!(figure_files(&v, "figures").iter().any(|f| f == "tsa.png"));
    }

    /// `--tsa planetary` on a simulated run, the sun's angle from its speed channel: the
    /// sun's and the three planets' windowed averages, their indicators, the tables and
    /// the figure; a bare `--tsa` is still the shaft's.
    #[test]
    fn simulated_ring_vibration_planetary_tsa() {
        let dir = tmp_dir("cm-planetary");
        let run = dir.join("run");
        let out = epicycle(&[
            "simulate",
            "steady-1200",
            "--duration",
            "1.5",
            "--no-figures",
            "--format",
            "npz",
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let figs = dir.join("figs");
        let file = run.join("signals.npz");
        let v = json(&epicycle(&[
            "analyze",
            file.to_str().unwrap(),
            "--channel",
            "ring_acc_y",
            "--tsa",
            "planetary",
            "--speed-channel",
            "sun_speed_rpm",
            "--indicators",
            "--samples-per-tooth",
            "32",
            "--out",
            figs.to_str().unwrap(),
            "--json",
        ]));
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
        for (a, (teeth, samples)) in
            avgs.iter()
                .zip([(17, 544), (34, 1088), (34, 1088), (34, 1088)])
        {
            assert_eq!(a["teeth"], teeth, "{a}");
            assert_eq!(a["samples"], samples, "{a}");
            for k in ["fm4", "na4", "nb4"] {
                let x = a["indicators"][k].as_f64().unwrap_or(f64::NAN);
                assert!(x.is_finite() && x > 0.0, "{k} = {x}");
            }
        }
        let files = figure_files(&v, "figures");
        assert!(files.iter().any(|f| f == "planetary_tsa.png"), "{files:?}");
        assert_eq!(
            p["sensor_rev"], 0.0,
            "the fixed-frame Y channel is no sensor's"
        );
        // the built-in accelerometer's channel: planet 1 passes it (theta_s - phi_1) mod
        // 360 deg of carrier rotation after the first sample, from run.json
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
        let phi_1 = meta["planet_angles_at_start_deg"][0].as_f64().unwrap();
        assert!((0.0..360.0).contains(&phi_1), "{phi_1}");
        // The planetary TSA of acc_top, with `extra` arguments.
        let acc_tsa = |extra: &[&str]| {
            let mut args = vec![
                "analyze",
                file.to_str().unwrap(),
                "--channel",
                "acc_top",
                "--tsa",
                "planetary",
                "--speed-channel",
                "sun_speed_rpm",
                "--json",
            ];
            args.extend_from_slice(extra);
            json(&epicycle(&args))
        };
        let acc = acc_tsa(&[]);
        let want = (90.0 - phi_1).rem_euclid(360.0) / 360.0;
        let got = acc["planetary_tsa"]["sensor_rev"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-12, "{got} {want}");
        // the flag still decides when given
        let given = acc_tsa(&["--sensor-deg", "36"]);
        assert_eq!(given["planetary_tsa"]["sensor_rev"], 0.1);
        // the bare flag: the shaft's TSA, as before
        let plain = json(&epicycle(&[
            "analyze",
            file.to_str().unwrap(),
            "--channel",
            "ring_acc_y",
            "--tsa",
            "--rpm",
            "1200",
            "--json",
        ]));
        assert!(plain.get("planetary_tsa").is_none() && plain["tsa"]["teeth"] == 17);
        // a window too narrow for the record names the flag
        let narrow = epicycle(&[
            "analyze",
            file.to_str().unwrap(),
            "--channel",
            "ring_acc_y",
            "--tsa",
            "planetary",
            "--rpm",
            "1200",
            "--window-teeth",
            "0.5",
        ]);
        assert!(!narrow.status.success());
        let err = String::from_utf8_lossy(&narrow.stderr);
        assert!(
            err.contains("--window-teeth 0.5") && err.contains("not covered"),
            "{err}"
        );
        // an unknown kind names the choices
        let bad = epicycle(&["analyze", file.to_str().unwrap(), "--tsa", "ring"]);
        assert!(!bad.status.success());
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(err.contains("planetary"), "{err}");
    }

    /// `--baseline`: NA4 and NB4 normalised by a healthy run's residual and envelope
    /// variances. The run as its own baseline gives the plain definition (NA4 = the
    /// residual kurtosis); a missing sun tooth's NA4 over the healthy baseline exceeds the
    /// healthy run's, for the shaft TSA and the planetary windowed one.
    #[test]
    fn indicators_with_a_healthy_baseline() {
        let dir = tmp_dir("cm-baseline");
        let faulty_toml = dir.join("faulty.toml");
        std::fs::write(
            &faulty_toml,
            "[[gear_faults]]\nkind = \"missing\"\ngear = \"sun\"\n",
        )
        .unwrap();
        let mut files = Vec::new();
        for (name, config) in [("healthy", None), ("faulty", Some(&faulty_toml))] {
            let run = dir.join(name);
            let mut args = vec![
                "simulate",
                "steady-1200",
                "--duration",
                "1.5",
                "--no-figures",
                "--format",
                "npz",
                "--out",
                run.to_str().unwrap(),
            ];
            if let Some(c) = config {
                args.extend(["--config", c.to_str().unwrap()]);
            }
            let out = epicycle(&args);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            files.push(run.join("signals.npz").to_str().unwrap().to_string());
        }
        let (h, f) = (files[0].as_str(), files[1].as_str());
        let analyze = |file: &str, baseline: Option<&str>, planetary: bool| {
            let mut args = vec![
                "analyze",
                file,
                "--channel",
                "ring_acc_y",
                "--indicators",
                "--json",
            ];
            if planetary {
                args.extend(["--tsa", "planetary", "--speed-channel", "sun_speed_rpm"]);
            } else {
                args.extend(["--rpm", "1200"]);
            }
            if let Some(b) = baseline {
                args.extend(["--baseline", b]);
            }
            json(&epicycle(&args))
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
        let bad = epicycle(&[
            "analyze",
            f,
            "--channel",
            "ring_acc_y",
            "--indicators",
            "--speed-channel",
            "sun_speed_rpm",
            "--baseline",
            dir.join("faulty.toml").to_str().unwrap(),
        ]);
        assert!(!bad.status.success());
        let err = String::from_utf8_lossy(&bad.stderr);
        assert!(err.contains("--baseline"), "{err}");
    }

    /// The tachometer and the speed channel give the same shaft: the TSA keeps the
    /// 17th order (amplitude 1) and drops the 3 Hz tone; the order spectrum's strongest
    /// line is order 17.
    #[test]
    fn tacho_and_speed_channels_give_the_shaft_orders() {
        let dir = tmp_dir("shaft");
        let csv = write_shaft_csv(&dir);
        let c = csv.to_str().unwrap();
        for src in [vec!["--tacho", "tacho"], vec!["--speed-channel", "speed"]] {
            let mut args = vec![
                "analyze",
                c,
                "--channel",
                "accel",
                "--tsa",
                "--shaft-teeth",
                "17",
                "--order",
                "--cepstrum",
                "--json",
            ];
            args.extend(&src);
            let v = json(&epicycle(&args));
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
        let c = csv.to_str().unwrap();
        for (args, needles) in [
            (
                vec!["analyze", c, "--channel", "accel", "--tsa"],
                vec!["--tsa", "shaft speed", "--tacho"],
            ),
            (
                vec!["analyze", c, "--channel", "accel", "--order"],
                vec!["--order", "shaft speed"],
            ),
            (
                vec![
                    "analyze",
                    c,
                    "--channel",
                    "accel",
                    "--tsa",
                    "--tacho",
                    "nope",
                ],
                vec!["--tacho nope", "no channel", "accel, tacho"],
            ),
            (
                vec![
                    "analyze",
                    c,
                    "--channel",
                    "accel",
                    "--tsa",
                    "--tacho",
                    "flat",
                ],
                vec!["--tacho", "0 pulses", "tachometer"],
            ),
            (
                vec![
                    "analyze",
                    c,
                    "--channel",
                    "accel",
                    "--tsa",
                    "--speed-channel",
                    "rpm",
                ],
                vec!["--speed-channel rpm", "no channel"],
            ),
            (
                vec![
                    "analyze",
                    c,
                    "--channel",
                    "accel",
                    "--tsa",
                    "--tacho",
                    "tacho",
                    "--shaft-teeth",
                    "5000",
                ],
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
            let out = epicycle(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?} succeeded");
            let flat: String = err.split_whitespace().collect::<Vec<_>>().join(" ");
            for n in needles {
                assert!(flat.contains(n), "{args:?}: `{n}` not in {flat}");
            }
            assert!(!err.contains("panicked"), "{args:?}: {err}");
        }
    }
}

/// The figure files listed under `key` of a summary: each exists and is not trivially
/// small; returns their file names.
fn figure_files(v: &serde_json::Value, key: &str) -> Vec<String> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("no `{key}` in {v}"))
        .iter()
        .map(|f| {
            let p = PathBuf::from(f.as_str().unwrap());
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1_000,
                "{}",
                p.display()
            );
            p.file_name().unwrap().to_string_lossy().into_owned()
        })
        .collect()
}

/// Width and height of a PNG file (its IHDR chunk).
fn png_size(p: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG", p.display());
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}

mod stiffness {
    use super::*;

    fn mean_sun_planet(v: &serde_json::Value) -> f64 {
        v["pairs"][0]["stiffness_mean_n_per_m"].as_f64().unwrap()
    }

    #[test]
    fn default_gear_set_with_figures() {
        let dir = tmp_dir("stiffness");
        let v = json(&epicycle(&[
            "stiffness",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]));
        let pairs = v["pairs"].as_array().unwrap();
        assert_eq!(pairs.len(), 2);
        assert_eq!(pairs[0]["name"], "sun-planet");
        assert_eq!(pairs[1]["name"], "ring-planet");
        for (p, r2_min) in pairs.iter().zip([0.971, 0.964]) {
            let eps = p["contact_ratio"].as_f64().unwrap();
            assert!(eps > 1.0 && eps < 2.0, "{p}");
            assert!(p["r_squared"].as_f64().unwrap() >= r2_min, "{p}");
            let (lo, mean, hi) = (
                p["stiffness_min_n_per_m"].as_f64().unwrap(),
                p["stiffness_mean_n_per_m"].as_f64().unwrap(),
                p["stiffness_max_n_per_m"].as_f64().unwrap(),
            );
            assert!(lo < mean && mean < hi && lo > 1e7, "{p}");
        }
        let files = figure_files(&v, "files");
        assert_eq!(
            files,
            ["stiffness.csv", "stiffness.svg", "stiffness.png"],
            "{files:?}"
        );
        assert_eq!(png_size(&dir.join("stiffness.png")), (1200, 900));
        let svg = std::fs::read_to_string(dir.join("stiffness.svg")).unwrap();
        for t in [
            "sun-planet",
            "ring-planet",
            "energy method",
            "Fourier fit",
            "R^2",
        ] {
            assert!(svg.contains(t), "{t}");
        }
    }

    #[test]
    fn config_file_changes_the_stiffness() {
        let dir = tmp_dir("stiffness-config");
        let cfg = dir.join("module.toml");
        std::fs::write(
            &cfg,
            "[gear]\nmodule_mm = 2.5\nworking_center_distance_mm = 66.25\n",
        )
        .unwrap();
        let base = json(&epicycle(&[
            "stiffness",
            "--out",
            dir.join("default").to_str().unwrap(),
            "--json",
        ]));
        let changed = json(&epicycle(&[
            "stiffness",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.join("changed").to_str().unwrap(),
            "--json",
        ]));
        let (a, b) = (mean_sun_planet(&base), mean_sun_planet(&changed));
        assert!((a - b).abs() > 1e-3 * a, "{a} vs {b}");
        assert!((changed["pairs"][0]["center_distance_mm"].as_f64().unwrap() - 66.25).abs() < 1e-9);
    }

    #[test]
    fn params_check_refuses_what_stiffness_refuses() {
        let dir = tmp_dir("params-geometry");
        let p = dir.join("bad.toml");
        std::fs::write(&p, "[gear]\nworking_center_distance_mm = 60.0\n").unwrap();
        for cmd in ["params", "stiffness"] {
            let out = epicycle(&[cmd, "--config", p.to_str().unwrap()]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{cmd} accepted it");
            assert!(stderr.contains("gear.sun.profile_shift"), "{cmd}: {stderr}");
        }
    }

    #[test]
    fn misspelt_key_is_an_error_naming_the_key() {
        let dir = tmp_dir("stiffness-bad");
        let cfg = dir.join("bad.toml");
        std::fs::write(&cfg, "[gear]\nmodul_mm = 2.5\n").unwrap();
        let out = epicycle(&[
            "stiffness",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("modul_mm") && err.contains("module_mm"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert!(!dir.join("stiffness.png").exists());
    }
}

mod modes {
    use super::*;

    #[test]
    fn default_config_modes_and_campbell_diagram() {
        let dir = tmp_dir("modes");
        let v = json(&epicycle(&[
            "modes",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]));
        let modes = v["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 18);
        assert_eq!(
            modes.iter().filter(|m| m["kind"] == "rigid-body").count(),
            1
        );
        let files = figure_files(&v, "files");
        assert_eq!(
            files,
            ["modes.csv", "campbell.csv", "campbell.svg", "campbell.png"],
            "{files:?}"
        );
        assert_eq!(png_size(&dir.join("campbell.png")), (1200, 800));
        let svg = std::fs::read_to_string(dir.join("campbell.svg")).unwrap();
        for t in [
            "1x f_m",
            "5x f_m",
            "natural frequencies",
            "sun (motor) speed [rpm]",
        ] {
            assert!(svg.contains(t), "{t}");
        }
        // crossings: a mesh harmonic equals an elastic natural frequency there
        let elastic: Vec<f64> = modes
            .iter()
            .filter(|m| m["kind"] != "rigid-body")
            .map(|m| m["frequency_hz"].as_f64().unwrap())
            .collect();
        // every natural frequency in the diagram's range is labelled with its value at
        // rest (close ones share a label, "634, 643 Hz")
        let labelled: Vec<&str> = svg
            .lines()
            .filter_map(|l| l.trim().strip_suffix(" Hz"))
            .flat_map(|l| l.split(", "))
            .collect();
        for f in elastic.iter().filter(|&&f| f < 2300.0) {
            let label = format!("{f:.0}");
            assert!(
                labelled.contains(&label.as_str()),
                "{label} Hz is not labelled: {labelled:?}"
            );
        }
        let fm_per_rpm = 17.0 * 88.0 / 105.0 / 60.0;
        let crossings = v["crossings"].as_array().unwrap();
        assert!(!crossings.is_empty());
        for c in crossings {
            let (h, n, f) = (
                c["harmonic"].as_f64().unwrap(),
                c["speed_rpm"].as_f64().unwrap(),
                c["frequency_hz"].as_f64().unwrap(),
            );
            assert!((h * fm_per_rpm * n - f).abs() < 0.01 * f, "{c}");
            assert!(n > 0.0 && n <= 2000.0, "{c}");
            assert!(
                elastic.iter().any(|e| (e - f).abs() < 0.02 * e),
                "{c} is no natural frequency"
            );
        }
        // 1x f_m reaches 475 Hz at 2000 rpm, below the lowest elastic mode: no crossing
        assert!(crossings.iter().all(|c| c["harmonic"] != 1));
    }

    #[test]
    fn frequencies_at_speed_and_campbell_columns_follow_the_modes() {
        let dir = tmp_dir("modes-speed");
        let v = json(&epicycle(&[
            "modes",
            "--speed",
            "1200",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]));
        let modes = v["modes"].as_array().unwrap();
        assert_eq!(modes.len(), 18);
        assert_eq!(modes[0]["kind"], "rigid-body");
        for m in modes {
            let f = m["frequency_hz"].as_f64().unwrap();
            let fs = m["frequency_at_speed_hz"].as_f64().unwrap_or(f64::NAN);
            // each mode keeps its own frequency: gyroscopic shifts are a few Hz here
            assert!((fs - f).abs() <= 0.02 * f + 0.01, "{m}");
        }
        assert!(modes[1]["frequency_at_speed_hz"].as_f64().unwrap() > 600.0);

        let csv = std::fs::read_to_string(dir.join("campbell.csv")).unwrap();
        let mut lines = csv.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 1 + 18 + 5, "{header:?}");
        for (k, name) in header.iter().enumerate().skip(1).take(18) {
            assert_eq!(*name, format!("mode_{k}_hz"));
        }
        let rows: Vec<Vec<f64>> = lines
            .map(|l| {
                l.split(',')
                    .map(|c| {
                        c.parse::<f64>()
                            .unwrap_or_else(|_| panic!("cell {c:?} in {l}"))
                    })
                    .collect()
            })
            .collect();
        assert_eq!(rows.len(), 41);
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), header.len());
            assert_eq!(r[1], 0.0, "the rigid mode stays mode 1");
            for k in 2..=18 {
                assert!(
                    (r[k] - rows[0][k]).abs() < 0.02 * rows[0][k],
                    "row {i}: {r:?}"
                );
                if i > 0 {
                    assert!(
                        (r[k] - rows[i - 1][k]).abs() < 0.002 * r[k],
                        "row {i}: {r:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn bad_max_freq_is_an_error() {
        let dir = tmp_dir("modes-bad");
        let out = epicycle(&["modes", "--out", dir.to_str().unwrap(), "--max-freq", "0"]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--max-freq"), "{err}");
    }
}

mod drive {
    use super::*;

    #[test]
    fn a_faulted_run_is_not_called_a_steady_state() {
        let dir = tmp_dir("drive-fault");
        let out_dir = dir.join("run");
        let out = epicycle(&[
            "drive",
            "--duration",
            "1.2",
            "--fault",
            "a-lower@0.5",
            "--format",
            "csv",
            "--no-figures",
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            text.contains("not a steady state: an inverter fault is active"),
            "{text}"
        );
        assert!(
            text.contains("wrote") && text.contains("run.json"),
            "{text}"
        );
        let v = json(&epicycle(&[
            "drive",
            "--duration",
            "0.6",
            "--format",
            "npz",
            "--no-figures",
            "--out",
            out_dir.to_str().unwrap(),
            "--json",
        ]));
        assert_eq!(v["not_steady"], serde_json::json!([]), "{v}");
        // the earlier run directory was replaced, not mixed with the new one
        assert!(!out_dir.join("signals.csv").exists());
        assert!(out_dir.join("signals.npz").is_file());
    }

    #[test]
    fn short_foc_run_writes_a_run_directory_analyze_reads() {
        let dir = tmp_dir("drive");
        let v = json(&epicycle(&[
            "drive",
            "--supply",
            "foc-averaged",
            "--duration",
            "0.3",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]));
        assert_eq!(v["supply"], "foc-averaged");
        assert!((v["duration_s"].as_f64().unwrap() - 0.3).abs() < 1e-6);
        let files = figure_files(&v, "outputs");
        assert_eq!(
            files,
            [
                "signals.csv",
                "signals.npz",
                "signals.mat",
                "run.json",
                "drive.svg",
                "drive.png"
            ],
            "{files:?}"
        );
        // the channel names and units of simulate's files, no empty cells
        let csv = std::fs::read_to_string(dir.join("signals.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        for c in [
            "time_s [s]",
            "motor_speed_rpm [rpm]",
            "i_a [A]",
            "torque_e [N m]",
            "f_supply [Hz]",
        ] {
            assert!(header.contains(c), "{c} not in {header}");
        }
        assert!(!csv.contains(",,") && !csv.contains(",\n"), "empty cells");
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
        assert_eq!(meta["study"], "drive");
        assert_eq!(meta["channels"][2]["name"], "i_a");
        assert_eq!(meta["channels"][2]["unit"], "A");
        // analyze reads each signal file
        for f in ["signals.csv", "signals.npz"] {
            let a = json(&epicycle(&[
                "analyze",
                dir.join(f).to_str().unwrap(),
                "--channel",
                "i_a",
                "--json",
            ]));
            assert_eq!(a["unit"], "A", "{f}");
            assert_eq!(a["samples"], 3001, "{f}");
        }
        // the dB axis is re 1 of the channel's unit
        let figs = tmp_dir("drive-analyze");
        json(&epicycle(&[
            "analyze",
            dir.join("signals.csv").to_str().unwrap(),
            "--channel",
            "i_a",
            "--out",
            figs.to_str().unwrap(),
            "--format",
            "svg",
            "--json",
        ]));
        let svg = std::fs::read_to_string(figs.join("spectrum.svg")).unwrap();
        assert!(
            svg.contains("amplitude [dB re 1 A]"),
            "no unit on the dB axis"
        );
        let a = json(&epicycle(&[
            "analyze",
            dir.join("signals.mat").to_str().unwrap(),
            "--channel",
            "i_a",
            "--fs",
            "10000",
            "--json",
        ]));
        assert_eq!(a["samples"], 3001);
        assert_eq!(png_size(&dir.join("drive.png")), (1200, 1100));
        let svg = std::fs::read_to_string(dir.join("drive.svg")).unwrap();
        for t in [
            "speed [rpm]",
            "phase current [A]",
            "torque [N m]",
            "torque, zoomed [N m]",
            "time [s]",
            "i_a",
        ] {
            assert!(svg.contains(t), "{t}");
        }
        // the figure's text is drawn with the embedded font, not looked up in the system
        assert!(
            !String::from_utf8_lossy(&std::fs::read(dir.join("drive.png")).unwrap())
                .contains("/usr/share/fonts")
        );
    }

    #[test]
    fn fault_times_are_marked_in_the_figure() {
        let dir = tmp_dir("drive-mark");
        let out = epicycle(&[
            "drive",
            "--duration",
            "0.5",
            "--fault",
            "b-upper@0.4",
            "--format",
            "csv",
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let svg = std::fs::read_to_string(dir.join("drive.svg")).unwrap();
        assert!(svg.contains("fault b-upper"), "no fault label");
    }
}

mod simulate {
    use super::*;

    /// `epicycle simulate SCENARIO --no-figures --format npz --out OUT` and `extra`.
    fn simulate_npz(scenario: &str, out: &std::path::Path, extra: &[&str]) -> Output {
        let mut args = vec![
            "simulate",
            scenario,
            "--no-figures",
            "--format",
            "npz",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        epicycle(&args)
    }

    /// A diagnostic as one line: miette's wrapping and margins removed (its continuation
    /// bars are `│`, or `|` where the terminal is not known to show Unicode).
    pub(super) fn flat(s: &str) -> String {
        s.replace(['│', '|'], " ")
            .split_whitespace()
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// Everything in `dir`, sorted, hidden entries included.
    fn listing(dir: &std::path::Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_directory_or_file_that_is_no_run_is_never_replaced_without_force() {
        let dir = tmp_dir("keep");
        let mine = dir.join("thesis");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("chapter1.tex"), "years of work").unwrap();
        let out = simulate_npz("steady-600", &mine, &["--duration", "0.02", "--from", "0"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            flat(&stderr).contains("is a directory that is not an epicycle result"),
            "{stderr}"
        );
        assert_eq!(
            std::fs::read_to_string(mine.join("chapter1.tex")).unwrap(),
            "years of work"
        );
        let file = dir.join("notes.txt");
        std::fs::write(&file, "keep me").unwrap();
        let out = simulate_npz("steady-600", &file, &["--duration", "0.02", "--from", "0"]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("is a file"));
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
        assert_eq!(
            listing(&dir),
            ["notes.txt", "thesis"],
            "nothing hidden was left"
        );
        // An earlier run is replaced; with --force anything is.
        let run = dir.join("run");
        for _ in 0..2 {
            let out = simulate_npz("steady-600", &run, &["--duration", "0.02", "--from", "0"]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let out = simulate_npz(
            "steady-600",
            &mine,
            &["--duration", "0.02", "--from", "0", "--force"],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(mine.join("run.json").exists() && !mine.join("chapter1.tex").exists());
        assert_eq!(listing(&dir), ["notes.txt", "run", "thesis"]);
        // A place that cannot take the run is refused before anything is simulated.
        let o = simulate_npz(
            "steady-600",
            &file.join("run"),
            &["--duration", "30", "--from", "0"],
        );
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(
            stderr.contains("cannot write") && stderr.contains("notes.txt"),
            "{stderr}"
        );
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    }

    #[test]
    fn a_scenario_name_that_is_no_plain_directory_name_is_refused() {
        let dir = tmp_dir("names");
        for name in ["", "/tmp/elsewhere", "../../x"] {
            let p = dir.join("s.toml");
            std::fs::write(
                &p,
                format!("name = {name:?}\nduration_s = 0.02\n[speed]\npoints = [[0.0, 600.0]]\n"),
            )
            .unwrap();
            let out = epicycle(&["simulate", p.to_str().unwrap(), "--no-figures"]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{name:?}");
            assert!(
                flat(&stderr).contains("invalid value for `name`: the name")
                    && flat(&stderr).contains("is not a plain directory name"),
                "{name:?}: {stderr}"
            );
        }
        assert_eq!(listing(&dir), ["s.toml"]);
    }

    #[test]
    fn leftovers_of_dead_processes_are_removed_and_a_live_writer_is_not_disturbed() {
        let dir = tmp_dir("stale");
        let out = dir.join("x");
        // No process has an id this large (above the kernel's pid_max).
        let dead = u32::MAX - 1;
        for kind in ["partial", "old"] {
            std::fs::create_dir(dir.join(format!(".x.{kind}-{dead}"))).unwrap();
        }
        let o = simulate_npz("steady-600", &out, &["--duration", "0.02", "--from", "0"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        if std::path::Path::new("/proc").is_dir() {
            assert_eq!(listing(&dir), ["x"]);
        }
        // A lock held by a live process (this test's) refuses a second writer.
        std::fs::write(dir.join(".x.lock"), std::process::id().to_string()).unwrap();
        let o = simulate_npz("steady-600", &out, &["--duration", "0.02", "--from", "0"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(
            stderr.contains(&format!("being written by process {}", std::process::id())),
            "{stderr}"
        );
    }

    #[cfg(unix)]
    #[test]
    fn sigterm_stops_a_run_like_ctrl_c_and_leaves_nothing() {
        let dir = tmp_dir("term");
        let out = dir.join("long");
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_epicycle"))
            .args([
                "simulate",
                "steady-600",
                "--duration",
                "60",
                "--no-figures",
                "--out",
            ])
            .arg(&out)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let killed = std::process::Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("interrupted") && stderr.contains("no run directory was written"),
            "{stderr}"
        );
        assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
    }

    #[test]
    fn inputs_that_would_take_gigabytes_are_refused_before_the_run() {
        let dir = tmp_dir("big");
        let out = dir.join("x");
        // A million seconds would hold 3.8 TB of samples.
        let o = simulate_npz("steady-600", &out, &["--duration", "1e6"]);
        let stderr = flat(&String::from_utf8_lossy(&o.stderr));
        assert!(!o.status.success());
        assert!(
            stderr.contains("the recordings would take") && stderr.contains("above the limit"),
            "{stderr}"
        );
        // The limit is the user's to set.
        let o = simulate_npz(
            "steady-600",
            &out,
            &["--duration", "0.5", "--max-memory", "1M"],
        );
        assert!(!o.status.success());
        let o = simulate_npz(
            "steady-600",
            &out,
            &["--duration", "0.5", "--max-memory", "1X"],
        );
        assert!(String::from_utf8_lossy(&o.stderr).contains("is not a size"));
        // One sample per second would need a 29-million-tap anti-alias filter.
        let p = series_file(
            &dir,
            2.0,
            "",
            "[output]\nsample_rate_hz = 1.0\nfrom_s = 0.0\n",
        );
        let o = simulate_npz(&p, &out, &[]);
        let stderr = flat(&String::from_utf8_lossy(&o.stderr));
        assert!(
            stderr.contains("invalid value for `output.sample_rate_hz`"),
            "{stderr}"
        );
        assert_eq!(listing(&dir), ["series.toml"]);
    }

    #[test]
    fn implausible_runs_say_so_in_the_summary_and_run_json() {
        let dir = tmp_dir("warnings");
        // A brake of 1e6 N m: the drive cannot hold its current.
        let p = series_file(
            &dir,
            0.3,
            "",
            "[load]\ntorque = { points = [[0.0, 1e6]] }\n[output]\nfrom_s = 0.0\n",
        );
        let out = dir.join("brake");
        let o = simulate_npz(&p, &out, &[]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).contains("warning: the phase current reaches"));
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
        let warned = |what: &str| {
            meta["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .any(|w| w.as_str().unwrap().contains(what))
        };
        assert!(
            warned("current limit") && warned("start state"),
            "{}",
            meta["warnings"]
        );
        // A recording of one sample.
        let one = dir.join("one");
        let o = simulate_npz(
            "steady-600",
            &one,
            &["--duration", "0.1", "--from", "0.09999"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(
            !text.contains("NaN") && text.contains("motor not recorded"),
            "{text}"
        );
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(one.join("run.json")).unwrap()).unwrap();
        assert_eq!(meta["samples"], 1);
        // What the run does not know says so: never NaN or null.
        let summary = meta["summary"].to_string();
        assert!(
            !summary.contains("null") && summary.contains("\"not recorded\""),
            "{summary}"
        );
        assert!(
            meta["warnings"][0]
                .as_str()
                .unwrap()
                .contains("1 sample(s)"),
            "{meta}"
        );
        // A plausible run has none.
        let ok = dir.join("ok");
        let o = simulate_npz("steady-600", &ok, &["--duration", "0.3", "--from", "0"]);
        assert!(o.status.success());
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(ok.join("run.json")).unwrap()).unwrap();
        assert_eq!(meta["warnings"], serde_json::json!([]));
    }

    #[test]
    fn a_summary_over_a_ramp_gives_no_slip_or_mesh_frequency() {
        let dir = tmp_dir("ramp");
        let out = dir.join("ss");
        let o = simulate_npz("start-stop", &out, &["--duration", "1", "--from", "0"]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            text.contains("the reference changes") && text.contains("slip not steady"),
            "{text}"
        );
        let meta: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
        assert_eq!(meta["summary"]["reference_changing"], true);
        assert_eq!(meta["summary"]["mesh_hz"], "not steady");
    }

    /// Write `dir/series.toml`: a 600 rpm scenario of `duration` seconds with `top` before
    /// its tables and `tables` after them; its path.
    fn series_file(dir: &std::path::Path, duration: f64, top: &str, tables: &str) -> String {
        let p = dir.join("series.toml");
        let text = format!(
            "name = \"series\"\nduration_s = {duration}\n{top}[speed]\npoints = [[0.0, 600.0]]\n{tables}"
        );
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    }

    #[test]
    fn a_load_series_gives_the_same_files_with_one_job_or_two() {
        let base = tmp_dir("simulate");
        let run = |jobs: &str| {
            let dir = base.join(format!("series-{jobs}"));
            let out = simulate_npz(
                "load-series",
                &dir,
                &[
                    "--duration",
                    "0.2",
                    "--from",
                    "0.1",
                    "--jobs",
                    jobs,
                    "--json",
                ],
            );
            let v = json(&out);
            assert_eq!(v.as_array().map(Vec::len), Some(5), "five loads");
            dir
        };
        let (one, two) = (run("1"), run("2"));
        let mut compared = 0;
        for e in std::fs::read_dir(&one).unwrap() {
            let name = e.unwrap().file_name();
            let (a, b) = (one.join(&name), two.join(&name));
            if a.is_dir() {
                let fa = std::fs::read(a.join("signals.npz")).unwrap();
                let fb = std::fs::read(b.join("signals.npz")).unwrap();
                assert!(fa == fb, "{name:?} differs between --jobs 1 and --jobs 2");
                compared += 1;
            }
        }
        assert_eq!(compared, 5);
        assert!(two.join("series.json").is_file());
    }

    #[test]
    fn a_speed_and_load_grid_runs_every_combination() {
        let dir = tmp_dir("grid");
        let file = series_file(
            &dir,
            0.25,
            "",
            "[output]\nfrom_s = 0.1\n[series]\nspeed_rpm = [600.0, 900.0]\nload_n_m = [6.0, 18.0]\n",
        );
        let run = dir.join("run");
        let v = json(&simulate_npz(&file, &run, &["--jobs", "2", "--json"]));
        let reports = v.as_array().expect("one report per run");
        assert_eq!(reports.len(), 4);
        let table: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run.join("series.json")).unwrap()).unwrap();
        let rows = table.as_array().unwrap();
        let mut seen = Vec::new();
        for (r, row) in reports.iter().zip(rows) {
            let (speed, load) = (
                r["speed_rpm"].as_f64().unwrap(),
                r["load_n_m"].as_f64().unwrap(),
            );
            seen.push((speed, load));
            assert_eq!(row["speed_rpm"], r["speed_rpm"]);
            assert_eq!(row["load_n_m"], r["load_n_m"]);
            let name = row["run"].as_str().unwrap();
            assert!(run.join(name).join("signals.npz").is_file(), "{name}");
            // Each run holds its own speed (the operating point starts it there).
            let rpm = r["summary"]["motor_speed_rpm"].as_f64().unwrap();
            assert!((rpm - speed).abs() < 0.5, "{name}: {rpm} rpm");
        }
        assert_eq!(
            seen,
            vec![(600.0, 6.0), (600.0, 18.0), (900.0, 6.0), (900.0, 18.0)]
        );
        // More load, more torque at the same speed.
        let torque = |i: usize| reports[i]["summary"]["torque_n_m"].as_f64().unwrap();
        assert!(torque(1) > torque(0) && torque(3) > torque(2));
    }

    #[test]
    fn a_fault_series_runs_the_healthy_and_the_faulty_inverter() {
        let dir = tmp_dir("faults");
        let file = series_file(
            &dir,
            0.25,
            "drive = \"foc-switching\"\n",
            "[output]\nfrom_s = 0.1\n[series]\nfaults = [[], [{ time_s = 0.12, switch = \"a-lower\" }]]\n",
        );
        let run = dir.join("run");
        let v = json(&simulate_npz(&file, &run, &["--jobs", "2", "--json"]));
        let reports = v.as_array().unwrap();
        assert_eq!(reports.len(), 2);
        assert!(run.join("healthy").join("signals.npz").is_file());
        assert!(run.join("a-lower-at-0.120s").join("signals.npz").is_file());
        assert_eq!(reports[0]["faults"], serde_json::json!([]));
        assert_eq!(reports[1]["faults"][0]["switch"], "a-lower");
        // The open lower switch cuts phase a's negative half-waves: its crest factor rises
        // from the sine's 1.41.
        let crest = |i: usize| {
            reports[i]["current_indices"]["crest_factor"]
                .as_f64()
                .unwrap()
        };
        assert!((crest(0) - 2f64.sqrt()).abs() < 0.05, "{}", crest(0));
        assert!(crest(1) > 2.0, "{}", crest(1));
    }

    #[test]
    fn a_parameter_series_runs_each_value_over_the_parameter_file() {
        let dir = tmp_dir("parameters");
        let cfg = dir.join("rig.toml");
        std::fs::write(&cfg, "[sun_bearing]\nclearance_um = 5.0\n").unwrap();
        let scenario = |key: &str| {
            let tables =
                format!("[output]\nfrom_s = 0.1\n[series.parameters]\n\"{key}\" = [2.0, 20.0]\n");
            series_file(&dir, 0.2, "", &tables)
        };
        let file = scenario("mesh_error.planet_runout_um");
        let run = dir.join("run");
        let v = json(&simulate_npz(
            &file,
            &run,
            &["--config", cfg.to_str().unwrap(), "--json"],
        ));
        assert_eq!(v.as_array().unwrap().len(), 2);
        for (name, runout) in [
            ("mesh_error.planet_runout_um-2", 2.0),
            ("mesh_error.planet_runout_um-20", 20.0),
        ] {
            let meta: serde_json::Value =
                serde_json::from_slice(&std::fs::read(run.join(name).join("run.json")).unwrap())
                    .unwrap();
            let p = &meta["parameters"];
            assert_eq!(p["mesh_error"]["planet_runout_um"], runout, "{name}");
            // The parameter file's own values stay.
            assert_eq!(p["sun_bearing"]["clearance_um"], 5.0, "{name}");
        }
        let table: serde_json::Value =
            serde_json::from_slice(&std::fs::read(run.join("series.json")).unwrap()).unwrap();
        assert_eq!(table[1]["parameters"]["mesh_error.planet_runout_um"], 20.0);
        // A misspelt key is refused before any run, with the nearest key.
        let file = scenario("mesh_error.planet_runot_um");
        let out = simulate_npz(&file, &dir.join("run2"), &[]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("series.parameters") && err.contains("planet_runout_um"),
            "{err}"
        );
        assert!(!dir.join("run2").exists());
    }

    #[test]
    fn a_series_with_a_diverging_run_keeps_the_others_and_lists_it() {
        let dir = tmp_dir("series-bad");
        // The middle load (1e12 N m) makes its run diverge at once; the others are fine.
        let file = series_file(&dir, 0.2, "", "[series]\nload_n_m = [6.0, 1e12, 12.0]\n");
        let run = dir.join("run");
        let mut written = None;
        for jobs in ["1", "2"] {
            let out = simulate_npz(&file, &run, &["--jobs", jobs]);
            assert!(!out.status.success());
            let err = flat(&String::from_utf8_lossy(&out.stderr));
            assert!(
                err.contains("1 of 3 runs failed")
                    && err.contains("load-1000000000000.0Nm: the simulation diverged"),
                "{err}"
            );
            // The second time only the failed run is tried again: the others stay as
            // they were written.
            let mtime = std::fs::metadata(run.join("load-006.0Nm/signals.npz"))
                .and_then(|m| m.modified())
                .unwrap();
            assert!(written.is_none_or(|w| w == mtime));
            written = Some(mtime);
            let index = std::fs::read_to_string(run.join("index.csv")).unwrap();
            let status: Vec<&str> = index
                .lines()
                .skip(1)
                .map(|l| l.split(',').nth(5).unwrap())
                .collect();
            assert_eq!(status, ["ok", "failed", "ok"], "{index}");
            assert!(run.join("load-006.0Nm/signals.npz").is_file());
            assert!(run.join("load-012.0Nm/signals.npz").is_file());
            assert!(!run.join("load-1000000000000.0Nm").exists());
            // Nothing beside the series directory.
            assert_eq!(listing(&dir), ["run", "series.toml"]);
        }
    }

    /// Lines of a manifest that are complete.
    fn manifest_lines(path: &std::path::Path) -> usize {
        std::fs::read(path)
            .map(|b| b.iter().filter(|&&c| c == b'\n').count())
            .unwrap_or(0)
    }

    /// Every run directory's `signals.npz` in `dir`, by run name.
    fn signals(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_dir())
            .map(|p| {
                let name = p.file_name().unwrap().to_string_lossy().into_owned();
                (name, std::fs::read(p.join("signals.npz")).unwrap())
            })
            .collect()
    }

    #[cfg(unix)]
    #[test]
    fn a_series_killed_after_some_runs_resumes_to_the_same_runs() {
        let dir = tmp_dir("kill");
        // Four runs of 3 s of which the last 0.05 s are recorded: each takes long enough
        // to be killed in the middle of the series, and writes little.
        let file = series_file(
            &dir,
            3.0,
            "",
            "[output]\nfrom_s = 2.95\n[series]\nload_n_m = [6.0, 12.0]\nrepeats = 2\n",
        );
        let whole = dir.join("whole");
        let out = simulate_npz(&file, &whole, &["--jobs", "1"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let want = signals(&whole);
        assert_eq!(want.len(), 4);
        let killed = dir.join("killed");
        let manifest = killed.join("manifest-1-of-1.jsonl");
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_epicycle"))
            .args([
                "simulate",
                &file,
                "--no-figures",
                "--format",
                "npz",
                "--jobs",
                "1",
                "--out",
            ])
            .arg(&killed)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // SIGKILL as soon as the first run is in the manifest (at most a minute).
        let t0 = std::time::Instant::now();
        while manifest_lines(&manifest) < 1 && t0.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        let k = manifest_lines(&manifest);
        assert!(
            (1..4).contains(&k),
            "killed with {k} of 4 runs in the manifest"
        );
        // Resumed: only the missing runs are run, and every run is what an uninterrupted
        // series gives, byte for byte.
        let out = simulate_npz(&file, &killed, &["--jobs", "1"]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            stdout.contains(&format!("{k} run(s) of the series were already done")),
            "{stdout}"
        );
        assert_eq!(manifest_lines(&manifest), 4, "each run recorded once");
        let got = signals(&killed);
        assert_eq!(
            got.keys().collect::<Vec<_>>(),
            want.keys().collect::<Vec<_>>()
        );
        for (name, bytes) in &want {
            assert!(
                &got[name] == bytes,
                "{name} differs from the uninterrupted series"
            );
        }
        // The killed process's temporary directory and locks are gone.
        let hidden: Vec<String> = listing(&killed)
            .into_iter()
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "{hidden:?}");
        assert_eq!(listing(&dir), ["killed", "series.toml", "whole"]);
        // The index lists the same runs, all ok, in the same order.
        let runs = |d: &std::path::Path| -> Vec<String> {
            let t = std::fs::read_to_string(d.join("index.csv")).unwrap();
            t.lines()
                .map(|l| l.split(',').take(6).collect::<Vec<_>>().join(","))
                .collect()
        };
        assert_eq!(runs(&killed), runs(&whole));
        assert!(runs(&killed)[1..].iter().all(|r| r.ends_with(",ok")));
    }

    #[test]
    fn two_shards_at_once_make_one_series_with_seeds() {
        let dir = tmp_dir("shards");
        let file = series_file(
            &dir,
            0.2,
            "",
            "[output]\nfrom_s = 0.1\n[series]\nload_n_m = [6.0, 12.0]\nseeds = [0, 5]\n",
        );
        let out = dir.join("set");
        let spawn = |k: &str| {
            std::process::Command::new(env!("CARGO_BIN_EXE_epicycle"))
                .args([
                    "simulate",
                    &file,
                    "--no-figures",
                    "--format",
                    "npz",
                    "--jobs",
                    "1",
                    "--shard",
                    k,
                    "--out",
                ])
                .arg(&out)
                .output()
        };
        let (a, b) = std::thread::scope(|s| {
            let a = s.spawn(|| spawn("1/2").unwrap());
            let b = s.spawn(|| spawn("2/2").unwrap());
            (a.join().unwrap(), b.join().unwrap())
        });
        for o in [&a, &b] {
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
        let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
        let rows: Vec<Vec<&str>> = index.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(
            rows[0][..7],
            [
                "run", "index", "load_n_m", "seed", "path", "status", "error"
            ]
        );
        let names: Vec<(&str, &str, &str)> = rows[1..].iter().map(|r| (r[0], r[3], r[5])).collect();
        assert_eq!(
            names,
            [
                ("load-006.0Nm-seed-000", "0", "ok"),
                ("load-006.0Nm-seed-005", "5", "ok"),
                ("load-012.0Nm-seed-000", "0", "ok"),
                ("load-012.0Nm-seed-005", "5", "ok"),
            ]
        );
        let run_json: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join("load-012.0Nm-seed-005/run.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(run_json["seed"], 5);
        assert_ne!(
            run_json["parameters"]["mesh_error"]["sun_runout_phase_deg"],
            0.0
        );
        // Another seed, another realisation of the same condition.
        let s = signals(&out);
        assert!(s["load-012.0Nm-seed-000"] != s["load-012.0Nm-seed-005"]);
        // Shards that are no shard are refused with the reason.
        for (bad, why) in [
            ("0/2", "K counts from 1"),
            ("3/2", "at most N = 2"),
            ("x", "K/N"),
        ] {
            let o = epicycle(&[
                "simulate",
                &file,
                "--shard",
                bad,
                "--out",
                out.to_str().unwrap(),
            ]);
            assert!(!o.status.success());
            let err = flat(&String::from_utf8_lossy(&o.stderr));
            assert!(err.contains(why), "{bad}: {err}");
        }
    }

    #[test]
    fn short_steady_run_writes_a_complete_run_directory() {
        let base = tmp_dir("simulate");
        let dir = base.join("steady");
        let out = epicycle(&[
            "simulate",
            "steady-600",
            "--duration",
            "0.6",
            "--out",
            dir.to_str().unwrap(),
            "--json",
        ]);
        let v = json(&out);
        assert_eq!(v["scenario"], "steady-600");
        let speed = v["summary"]["motor_speed_rpm"].as_f64().unwrap();
        assert!((speed - 600.0).abs() < 0.5, "{speed}");
        let fm = v["summary"]["mesh_hz"].as_f64().unwrap();
        assert!((fm - 142.48).abs() < 0.2, "{fm}");
        for f in [
            "signals.csv",
            "signals.npz",
            "signals.mat",
            "run.json",
            "current_spectrum.png",
            "vibration_spectrum.svg",
            "speed.png",
        ] {
            assert!(dir.join(f).is_file(), "{f} missing");
        }
        let meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(dir.join("run.json")).unwrap()).unwrap();
        assert_eq!(meta["scenario"]["name"], "steady-600");
        assert!(meta["real_time_factor"].as_f64().unwrap() > 0.0);
        assert_eq!(meta["parameters"]["gear"]["sun"]["teeth"], 17);
        // numpy and scipy read the files, when they are installed.
        let py = "import sys, numpy, scipy.io\nd = numpy.load(sys.argv[1] + '/signals.npz')\nm = scipy.io.loadmat(sys.argv[1] + '/signals.mat')\nassert d['i_a'].shape[0] == m['i_a'].shape[0] > 1000\nassert abs(d['time_s'][1] - d['time_s'][0] - 1/12800) < 1e-12\nprint('ok')";
        match Command::new("python3")
            .args(["-c", "import numpy, scipy"])
            .output()
        {
            Ok(o) if o.status.success() => {
                let o = Command::new("python3")
                    .args(["-c", py, dir.to_str().unwrap()])
                    .output()
                    .unwrap();
                assert!(
                    o.status.success(),
                    "python could not read the files: {}",
                    String::from_utf8_lossy(&o.stderr)
                );
            }
            _ => eprintln!("note: numpy/scipy not installed; the Python read-back was not checked"),
        }
    }

    #[test]
    fn bad_scenario_file_names_the_field_and_writes_nothing() {
        let dir = tmp_dir("simulate-bad");
        let file = dir.join("bad.toml");
        std::fs::write(&file, "name = \"bad\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[output]\nsample_rate_hz = -5.0\n").unwrap();
        let run = dir.join("run");
        let out = epicycle(&[
            "simulate",
            file.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("output.sample_rate_hz"), "{err}");
        assert!(!run.exists());
        // A duration shorter than the scenario's recording start names the field and the option.
        let out = epicycle(&[
            "simulate",
            "steady-600",
            "--duration",
            "0.3",
            "--out",
            run.to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("output.from_s") && err.contains("--from"),
            "{err}"
        );
        assert!(!run.exists());
        let out = epicycle(&["simulate", "no-such-scenario"]);
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("steady-1200"));
    }

    #[test]
    fn scenarios_are_listed() {
        let v = json(&epicycle(&["scenarios", "--json"]));
        let names: Vec<&str> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["name"].as_str().unwrap())
            .collect();
        for n in [
            "steady-600",
            "steady-900",
            "steady-1200",
            "steady-1500",
            "start-stop",
            "frequency-surge",
            "frequency-drop",
            "load-drop",
            "switch-open",
            "arm-open",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        // --show with --json is the scenario as JSON, defaults filled in.
        let v = json(&epicycle(&["scenarios", "--show", "switch-open", "--json"]));
        assert_eq!(v["name"], "switch-open");
        assert_eq!(v["faults"][0]["switch"], "a-lower");
        assert_eq!(v["output"]["sample_rate_hz"], 12_800.0);
    }
}

mod faults {
    use super::*;

    #[test]
    fn every_kind_is_listed_with_the_fault_frequencies() {
        let v = json(&epicycle(&["faults", "--rpm", "1200", "--json"]));
        let kinds: Vec<&str> = v["kinds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|k| k["kind"].as_str().unwrap())
            .collect();
        assert_eq!(
            kinds,
            [
                "crack",
                "spall",
                "chip",
                "missing",
                "outer-race",
                "inner-race",
                "rolling-element"
            ]
        );
        let f = |name: &str| {
            v["frequencies"]
                .as_array()
                .unwrap()
                .iter()
                .find(|f| f["name"] == name)
                .and_then(|f| f["hz"].as_f64())
                .unwrap()
        };
        // 1200 rpm: f_m = 20 * 17 * 88 / 105 Hz; the sun tooth meets 3 planets per 17 teeth.
        let fm = 20.0 * 17.0 * 88.0 / 105.0;
        assert!((f("sun tooth") - 3.0 * fm / 17.0).abs() < 1e-9);
        assert!((f("ring tooth") - 3.0 * 20.0 * 17.0 / 105.0).abs() < 1e-9);
        assert!((f("outer race (BPFO)") / 20.0 - 3.5848).abs() < 1e-3);
        let text = epicycle(&["faults"]);
        assert!(text.status.success());
        assert!(String::from_utf8_lossy(&text.stdout).contains("length_mm"));
    }

    #[test]
    fn a_bad_fault_is_pointed_at_in_the_file() {
        let dir = tmp_dir("faults");
        let cfg = dir.join("faults.toml");
        std::fs::write(
            &cfg,
            "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = 9.0\n",
        )
        .unwrap();
        let out = epicycle(&[
            "simulate",
            "steady-1200",
            "--config",
            cfg.to_str().unwrap(),
            "--duration",
            "0.05",
            "--from",
            "0",
            "--out",
            dir.join("run").to_str().unwrap(),
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("gear_faults.0.length_mm") && err.contains("length_mm = 9.0"),
            "{err}"
        );
        assert!(!dir.join("run").exists());
    }

    #[test]
    fn stiffness_shows_the_damaged_pair_and_a_series_sweeps_the_faults() {
        let dir = tmp_dir("faults-series");
        let cfg = dir.join("crack.toml");
        std::fs::write(
            &cfg,
            "[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = 2.0\n",
        )
        .unwrap();
        let v = json(&epicycle(&[
            "stiffness",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            dir.join("st").to_str().unwrap(),
            "--json",
        ]));
        let row = &v["faults"][0];
        assert_eq!(row["fault"], "sun-t0-crack-2.0mm");
        assert_eq!(row["mesh"], "sun-planet");
        let loss = row["pair_loss_max"].as_f64().unwrap();
        assert!(loss > 0.05 && loss < 0.9, "{row}");
        let csv = std::fs::read_to_string(dir.join("st/fault_stiffness.csv")).unwrap();
        assert!(csv.starts_with("cycle_from_entry,sun_t0_crack_2_0mm_sun_planet_healthy_n_per_m"));
        assert!(dir.join("st/fault_stiffness.png").exists());

        let scenario = dir.join("sweep.toml");
        std::fs::write(
            &scenario,
            r#"name = "sweep"
duration_s = 0.1
initial = "operating-point"
speed = { points = [[0.0, 1200.0]] }
[load]
torque = { points = [[0.0, 12.0]] }
[series]
gear_faults = [[], [{ kind = "missing", gear = "ring", tooth = 4 }]]
"#,
        )
        .unwrap();
        let out = dir.join("sweep");
        let v = json(&epicycle(&[
            "simulate",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--format",
            "npz",
            "--no-figures",
            "--json",
        ]));
        assert!(v.to_string().contains("ring-t4-missing"), "{v}");
        let index = std::fs::read_to_string(out.join("index.csv")).unwrap();
        let header: Vec<&str> = index.lines().next().unwrap().split(',').collect();
        let col = header
            .iter()
            .position(|h| *h == "gear_faults")
            .expect("gear_faults column");
        let cells: Vec<String> = index
            .lines()
            .skip(1)
            .map(|l| l.split(',').nth(col).unwrap().to_string())
            .collect();
        assert_eq!(cells, ["healthy", "ring-t4-missing"]);
        assert!(out.join("ring-t4-missing/run.json").exists());
        let run: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("ring-t4-missing/run.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(run["gear_faults"][0], "ring-t4-missing");
    }
}

mod bench {
    use super::*;

    #[test]
    fn bench_reports_every_model_planet_count_and_step() {
        let out = epicycle(&[
            "bench",
            "--runs",
            "1",
            "--duration",
            "0.05",
            "--planets",
            "3,5",
            "--steps",
            "2e-5",
            "--no-memory",
            "--json",
        ]);
        let v = json(&out);
        let rows = v["rows"].as_array().unwrap();
        // Full, full with a cracked sun tooth and averaged for (3, 1e-5), full and averaged
        // for (3, 2e-5) and (5, 2e-5), then the drive alone.
        assert_eq!(rows.len(), 8, "{rows:?}");
        assert!(
            rows[1]["model"]
                .as_str()
                .unwrap()
                .contains("cracked sun tooth")
        );
        for r in rows {
            assert!(r["real_time_factor_median"].as_f64().unwrap() > 0.0, "{r}");
            // Model construction, cold and with the stiffness memo, both reported.
            assert!(r["setup_wall_s"].as_f64().unwrap() >= 0.0, "{r}");
            assert!(r["setup_repeat_wall_s"].as_f64().unwrap() >= 0.0, "{r}");
        }
        let five: Vec<_> = rows.iter().filter(|r| r["planets"] == 5).collect();
        assert_eq!(five.len(), 2);
        assert_eq!(five[0]["gear_set"], "36/18/72");
        let h = five[0]["step_s"].as_f64().unwrap();
        assert!((h - 1.0 / 12_800.0 / 4.0).abs() < 1e-15, "{h}");
        assert!(v["memory"].is_null());
    }

    /// A step too short for the recording's anti-alias filter (1e-12 s asked for
    /// 17.8 GB), a duration or a run count past the bench's budget: refused before any
    /// run, naming the flag.
    #[test]
    fn bench_refuses_runaway_steps_durations_and_runs() {
        for (args, needle) in [
            (&["--steps", "1e-12"][..], "--steps 0.000000000001"),
            (&["--duration", "1e9"], "--duration 1000000000"),
            (&["--runs", "1000000"], "--runs 1000000"),
            (&["--runs", "100", "--duration", "100"], "budget"),
        ] {
            let mut all = vec!["bench", "--no-memory"];
            all.extend(args);
            let out = epicycle(&all);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{all:?}");
            assert!(err.contains(needle), "{all:?}: {err}");
        }
    }

    #[test]
    fn bench_refuses_a_planet_count_out_of_range() {
        let out = epicycle(&["bench", "--planets", "9", "--no-memory"]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("--planets 9"), "{err}");
    }
}

mod output {
    use std::process::{Command, Stdio};

    /// The commands' output into a pipe closed before the first line: a quiet end with
    /// status 0, no panic (Rust's `println!` panics with "failed printing to stdout").
    #[test]
    fn a_closed_pipe_ends_the_output_quietly() {
        for args in [
            &["scenarios", "--channels"][..],
            &["params"],
            &["stiffness", "--json"],
        ] {
            let cwd = tempfile::tempdir().expect("a temporary directory");
            let mut child = Command::new(env!("CARGO_BIN_EXE_epicycle"))
                .args(args)
                .current_dir(cwd.path())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("run epicycle");
            drop(child.stdout.take());
            let out = child.wait_with_output().expect("wait for epicycle");
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
            assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        }
    }

    /// A full disk behind standard output is an error naming it.
    #[test]
    fn a_full_disk_is_an_error_naming_standard_output() {
        let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
            eprintln!("no /dev/full on this system: nothing to test");
            return;
        };
        let out = Command::new(env!("CARGO_BIN_EXE_epicycle"))
            .args(["params"])
            .stdout(full)
            .output()
            .expect("run epicycle");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{stderr}");
        assert!(
            stderr.contains("cannot write to standard output") && !stderr.contains("panicked"),
            "{stderr}"
        );
    }

    /// `stiffness`, `modes` and `analyze --out` follow the output policy of `simulate`:
    /// a folder of the user's, or an epicycle result of another kind (a run directory),
    /// is left as it was unless `--force`; their own earlier folder is replaced whole.
    #[test]
    fn study_folders_replace_only_their_own_earlier_folder() {
        let dir = super::tmp_dir("study-out");
        let mine = dir.join("mine");
        std::fs::create_dir(&mine).unwrap();
        for name in ["stiffness.csv", "modes.csv", "campbell.csv", "spectrum.png"] {
            std::fs::write(mine.join(name), "the user's own").unwrap();
        }
        let run = dir.join("run");
        std::fs::create_dir(&run).unwrap();
        std::fs::write(run.join("run.json"), "{}").unwrap();
        std::fs::write(run.join("spectrum.png"), "the run's own").unwrap();
        let csv = dir.join("x.csv");
        let rows: String = (0..2048)
            .map(|i| format!("{},{}\n", i as f64 / 2048.0, (0.3 * i as f64).sin()))
            .collect();
        std::fs::write(&csv, format!("time_s,x\n{rows}")).unwrap();
        let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
        let commands = |out: &str| -> Vec<Vec<String>> {
            vec![
                vec!["stiffness".into(), "--out".into(), out.into()],
                vec!["modes".into(), "--out".into(), out.into()],
                vec!["analyze".into(), s(&csv), "--out".into(), out.into()],
            ]
        };
        for target in [&mine, &run] {
            for args in commands(&s(target)) {
                let out = super::epicycle(&args.iter().map(String::as_str).collect::<Vec<_>>());
                let stderr = super::simulate::flat(&String::from_utf8_lossy(&out.stderr));
                assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
                assert!(stderr.contains("nothing was written"), "{args:?}: {stderr}");
            }
        }
        for name in ["stiffness.csv", "modes.csv", "campbell.csv", "spectrum.png"] {
            assert_eq!(
                std::fs::read_to_string(mine.join(name)).unwrap(),
                "the user's own"
            );
        }
        assert_eq!(
            std::fs::read_to_string(run.join("spectrum.png")).unwrap(),
            "the run's own"
        );
        // Each study into a folder of its own, twice: the second replaces the first.
        for (k, args) in commands("").into_iter().enumerate() {
            let out_dir = dir.join(format!("study{k}"));
            let mut args = args;
            *args.last_mut().unwrap() = s(&out_dir);
            let argv: Vec<&str> = args.iter().map(String::as_str).collect();
            for _ in 0..2 {
                let out = super::epicycle(&argv);
                let stderr = String::from_utf8_lossy(&out.stderr);
                assert!(out.status.success(), "{args:?}: {stderr}");
            }
            assert!(out_dir.join("epicycle-study.json").is_file());
        }
        // With --force the user's folder is replaced.
        let out = super::epicycle(&["stiffness", "--out", &s(&mine), "--force"]);
        assert!(out.status.success());
        assert!(!mine.join("modes.csv").exists());
    }

    /// Options that would write nothing, or a parameter file that is not there, are
    /// errors, not silently ignored.
    #[test]
    fn a_request_that_would_write_nothing_or_a_missing_file_is_an_error() {
        let dir = super::tmp_dir("nothing");
        let out = dir.join("run");
        let o = super::epicycle(&[
            "simulate",
            "steady-600",
            "--duration",
            "0.02",
            "--from",
            "0",
            "--format",
            "",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = super::simulate::flat(&String::from_utf8_lossy(&o.stderr));
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("no signal format"), "{stderr}");
        assert!(!out.exists());
        let csv = dir.join("x.csv");
        std::fs::write(&csv, "time_s,x\n0,1\n0.001,2\n0.002,3\n0.003,4\n").unwrap();
        let missing = dir.join("no-such-params.toml");
        let o = super::epicycle(&[
            "analyze",
            csv.to_str().unwrap(),
            "--config",
            missing.to_str().unwrap(),
        ]);
        let stderr = super::simulate::flat(&String::from_utf8_lossy(&o.stderr));
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("no-such-params.toml"), "{stderr}");
        let o = super::epicycle(&[
            "drive",
            "--fault",
            "a-lower@100",
            "--duration",
            "0.3",
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = super::simulate::flat(&String::from_utf8_lossy(&o.stderr));
        assert_eq!(o.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("at or after the end"), "{stderr}");
        assert!(!out.exists());
    }
}
