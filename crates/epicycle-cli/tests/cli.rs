//! Integration tests of the `epicycle` binary, one module per subcommand.

use std::path::PathBuf;
use std::process::{Command, Output};

fn epicycle(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
        .args(args)
        .output()
        .expect("run epicycle")
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("epicycle-cli-test-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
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

    /// The measured-data folder: `EPICYCLE_MEASURED_DIR`, or `shared/` beside the clone.
    fn measured_dir() -> PathBuf {
        let dir = std::env::var_os("EPICYCLE_MEASURED_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| {
                PathBuf::from(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/../../../shared/data/measured"
                ))
            });
        assert!(
            dir.join("README.md").is_file(),
            "measured data not found at {} (place shared/ beside the clone or set EPICYCLE_MEASURED_DIR)",
            dir.display()
        );
        dir
    }

    /// A gear-mesh-like CSV: the paper's gearbox at 600 rpm, fm = 142.476 Hz with its
    /// second harmonic and carrier sidebands.
    fn write_mesh_csv() -> PathBuf {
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
        let p = tmp_dir("csv").join("mesh.csv");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn generated_csv_with_kinematics_and_figures() {
        let csv = write_mesh_csv();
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
        assert_eq!(row("fm")["found"], true);
        assert_eq!(row("2fm")["found"], true);
        assert_eq!(row("fm+fc")["found"], true);
        assert_eq!(row("fm-fc")["found"], true);
        assert_eq!(row("3fm")["found"], false);
        // the AM sidebands are 0.3 / 2 = 0.15 of the carrier: -16.5 dB re 1 m/s2
        assert!(
            (row("fm+fc")["amplitude_db"].as_f64().unwrap() - 20.0 * 0.15f64.log10()).abs() < 0.2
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

    #[test]
    fn bad_arguments_give_messages_not_panics() {
        let csv = write_mesh_csv();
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
        ] {
            let out = epicycle(&args);
            let err = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?} succeeded");
            assert!(err.contains(needle), "{args:?}: {err}");
            assert!(!err.contains("panicked"), "{args:?}: {err}");
        }
    }
}
