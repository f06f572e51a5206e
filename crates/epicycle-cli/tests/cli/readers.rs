//! `analyze` reading files of every format: our own run directories, measured UFF, MAT
//! and TDMS files.

use crate::common::*;
use epicycle_testkit::measured::measured_dir;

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
            s(&run),
        ]);
        succeeded(&out);
        let csv = std::fs::read_to_string(run.join("signals.csv")).unwrap();
        let header = csv.lines().next().unwrap();
        assert_eq!(header.matches("time_s").count(), 1, "{header}");
        let mut lines = Vec::new();
        for f in ["signals.csv", "signals.npz", "signals.mat"] {
            let p = run.join(f);
            let v = analyze(&p, &["--channel", "i_a"]);
            assert_eq!(v["fs_hz"], 12_800.0, "{f} at {duration} s");
            lines.push(v["peaks"][0]["freq_hz"].as_f64().unwrap());
            let d = analyze(&p, &[]);
            assert_ne!(d["channel"], "time_s", "{f}");
        }
        assert!((lines[0] - 40.18).abs() < 0.01, "{lines:?}");
        assert!(lines.iter().all(|l| *l == lines[0]), "{lines:?}");
    }
}

#[test]
fn measured_uff_file() {
    let p = measured_dir().join("uff58_ascii_65536hz.uff");
    let v = analyze(&p, &["--window", "flat-top", "--band", "100:2000"]);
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
    let v = analyze(&p, &["--channel", "accel/x"]);
    assert_eq!(v["fs_hz"], 51_200.0);
    assert_eq!(v["samples"], 500);
    assert_eq!(v["unit"], "m/s^2");
    // accel/x = 3.25 sin(2 pi 1234.5 t) + 0.125: the strongest peak within 2 bins
    let f0 = v["peaks"][0]["freq_hz"].as_f64().unwrap();
    assert!((f0 - 1234.5).abs() < 2.0 * 51_200.0 / 500.0, "{f0}");
    // a channel at another rate: the set is at its rate
    let v = analyze(&p, &["--channel", "motor/speed"]);
    assert_eq!(v["fs_hz"], 100.0);
    assert_eq!(v["samples"], 40);
    assert_eq!(v["unit"], "rpm");
    // a bare channel name is no TDMS channel name: the message lists the real ones
    let err = failed(&epicycle(&["analyze", s(&p), "--channel", "x"]));
    assert!(
        err.contains("accel/x") && err.contains("contiguous.tdms"),
        "{err}"
    );
}

#[test]
fn measured_mat_file_needs_and_takes_a_rate() {
    let p = measured_dir().join("cwru_130_outer_race_12k.mat");
    let err = failed(&epicycle(&["analyze", s(&p), "--json"]));
    assert!(err.contains("--fs") && err.contains("cwru_130"), "{err}");
    let v = analyze(
        &p,
        &["--fs", "12000", "--channel", "X130_DE_time", "--envelope"],
    );
    assert_eq!(v["fs_hz"], 12_000.0);
    assert_eq!(v["channel"], "X130_DE_time");
    // SKF 6205 outer-race fault at 1796 rpm: BPFO = 9/2 (1 - 7.94/39.04) 29.93 Hz = 107.3 Hz
    let e0 = v["envelope_peaks"][0]["freq_hz"].as_f64().unwrap();
    assert!((e0 - 107.3).abs() < 1.0, "{e0}");
}
