//! `drive`: the inverter and motor alone, its run directory, faults and figure.

use crate::common::*;

#[test]
fn a_faulted_run_is_not_called_a_steady_state() {
    let dir = tmp_dir("drive-fault");
    let out_dir = dir.join("run");
    let faulted = "drive --duration 1.2 --fault a-lower@0.5 --format csv --no-figures";
    let text = succeeded(&epicycle_out(faulted, &out_dir));
    assert!(
        text.contains("not a steady state: an inverter fault is active"),
        "{text}"
    );
    assert!(
        text.contains("wrote") && text.contains("run.json"),
        "{text}"
    );
    let healthy = "drive --duration 0.6 --format npz --no-figures --json";
    let v = json(&epicycle_out(healthy, &out_dir));
    assert_eq!(v["not_steady"], serde_json::json!([]), "{v}");
    // the earlier run directory was replaced, not mixed with the new one
    assert!(!out_dir.join("signals.csv").exists());
    assert!(out_dir.join("signals.npz").is_file());
}

#[test]
fn short_foc_run_writes_a_run_directory_analyze_reads() {
    let dir = tmp_dir("drive");
    let v = json(&epicycle_out(
        "drive --supply foc-averaged --duration 0.3 --json",
        &dir,
    ));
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
    let meta = read_json(&dir.join("run.json"));
    assert_eq!(meta["study"], "drive");
    assert_eq!(meta["channels"][2]["name"], "i_a");
    assert_eq!(meta["channels"][2]["unit"], "A");
    // analyze reads each signal file
    for f in ["signals.csv", "signals.npz"] {
        let a = analyze(&dir.join(f), &["--channel", "i_a"]);
        assert_eq!(a["unit"], "A", "{f}");
        assert_eq!(a["samples"], 3001, "{f}");
    }
    // the dB axis is re 1 of the channel's unit
    let figs = tmp_dir("drive-analyze");
    analyze(
        &dir.join("signals.csv"),
        &["--channel", "i_a", "--out", s(&figs), "--format", "svg"],
    );
    let svg = std::fs::read_to_string(figs.join("spectrum.svg")).unwrap();
    assert!(
        svg.contains("amplitude [dB re 1 A]"),
        "no unit on the dB axis"
    );
    let a = analyze(
        &dir.join("signals.mat"),
        &["--channel", "i_a", "--fs", "10000"],
    );
    assert_eq!(a["samples"], 3001);
    assert_figure(
        &dir,
        "drive",
        (1200, 1100),
        &[
            "speed [rpm]",
            "phase current [A]",
            "torque [N m]",
            "torque, zoomed [N m]",
            "time [s]",
            "i_a",
        ],
    );
    // the figure's text is drawn with the embedded font, not looked up in the system
    assert!(
        !String::from_utf8_lossy(&std::fs::read(dir.join("drive.png")).unwrap())
            .contains("/usr/share/fonts")
    );
}

#[test]
fn fault_times_are_marked_in_the_figure() {
    let dir = tmp_dir("drive-mark");
    let marked = "drive --duration 0.5 --fault b-upper@0.4 --format csv";
    succeeded(&epicycle_out(marked, &dir));
    let svg = std::fs::read_to_string(dir.join("drive.svg")).unwrap();
    assert!(svg.contains("fault b-upper"), "no fault label");
}
