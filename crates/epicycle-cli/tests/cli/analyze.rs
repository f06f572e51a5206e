//! `analyze` of a generated record: the spectrum, the kinematics and figures, the memory
//! limit, and the requests it refuses.

use crate::common::*;
use std::path::{Path, PathBuf};

/// A gear-mesh-like CSV: the paper's gearbox at 600 rpm, fm = 142.476 Hz with its
/// second harmonic and carrier sidebands.
fn write_mesh_csv(dir: &Path) -> PathBuf {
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
    write(dir, "mesh.csv", &text)
}

#[test]
fn generated_csv_with_kinematics_and_figures() {
    let dir = tmp_dir("csv");
    let csv = write_mesh_csv(&dir);
    let out_dir = tmp_dir("figs");
    let v = analyze(
        &csv,
        &["--rpm", "600", "--envelope", "--stft", "--out", s(&out_dir)],
    );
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
    let row = |name: &str| named(&k["matches"], name);
    assert_eq!(k["signal_kind"], "vibration");
    assert_eq!(row("f_m")["found"], true);
    assert_eq!(row("2 f_m")["found"], true);
    assert_eq!(row("f_m + f_c")["found"], true);
    assert_eq!(row("f_m - f_c")["found"], true);
    assert_eq!(row("3 f_m")["found"], false);
    // the AM sidebands are 0.3 / 2 = 0.15 of the carrier: -16.5 dB re 1 m/s2
    assert!(
        (row("f_m + f_c")["amplitude_db"].as_f64().unwrap() - 20.0 * 0.15f64.log10()).abs() < 0.2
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

/// An npz record of `n` samples at 12.8 kHz: a 300 Hz tone, and a `speed` channel
/// of `rpm`.
fn write_tone_npz(dir: &Path, n: usize, rpm: f64) -> PathBuf {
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

/// `epicycle ARGS` (with `env`) refused before it allocates: no panic, no failed
/// allocation; its standard error.
fn refused_early(args: &[&str], env: &[(&str, &str)]) -> String {
    let out = epicycle_env(args, env);
    let err = stderr(&out);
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
    let f = s(&f);
    let limit = [("EPICYCLE_MAX_MEMORY", "64M")];
    json(&epicycle_env(
        &["analyze", f, "--channel", "x", "--json"],
        &limit,
    ));
    let heavy = [
        "analyze",
        f,
        "--channel",
        "x",
        "--band",
        "100:2000",
        "--stft",
    ];
    let err = refused_early(&heavy, &limit);
    assert!(
        err.contains("524288 samples")
            && err.contains("would need about")
            && err.contains("memory limit of 67.1 MB"),
        "{err}"
    );
    let mut args = heavy.to_vec();
    args.extend(["--envelope", "--max-memory", "64M"]);
    let err = refused_early(&args, &[]);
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
    let base = ["analyze", s(&f), "--channel", "x"];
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
        let err = refused_early(&args, &[]);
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
    let out = epicycle(&["analyze", s(&f), "--band", "100:2000", "--out", s(&out_dir)]);
    let err = stderr(&out);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.success(), "{err}");
    assert!(out_dir.join("spectrum.png").is_file());
}

#[test]
fn bad_arguments_give_messages_not_panics() {
    let dir = tmp_dir("csv");
    let csv = write_mesh_csv(&dir);
    let c = s(&csv);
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
        let err = refused(&args);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("BearingGeometry"), "{args:?}: {err}");
    }
}
