//! `modes`: the natural frequencies of the gearbox, at rest and at speed, and the
//! Campbell diagram.

use crate::common::*;

#[test]
fn default_config_modes_and_campbell_diagram() {
    let dir = tmp_dir("modes");
    let v = json(&epicycle(&["modes", "--out", s(&dir), "--json"]));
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
    let svg = assert_figure(
        &dir,
        "campbell",
        (1200, 800),
        &[
            "1x f_m",
            "5x f_m",
            "natural frequencies",
            "sun (motor) speed [rpm]",
        ],
    );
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
    let v = json(&epicycle_out("modes --speed 1200 --json", &dir));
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
    let err = failed(&epicycle(&["modes", "--out", s(&dir), "--max-freq", "0"]));
    assert!(err.contains("--max-freq"), "{err}");
}
