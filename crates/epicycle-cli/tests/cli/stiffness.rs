//! `stiffness`: the mesh stiffness of the gear set, its figures, and the parameter checks
//! it shares with `params`.

use crate::common::*;

/// A module of 2.5 mm at the centre distance that keeps the set coaxial.
const MODULE_2_5: &str = "[gear]\nmodule_mm = 2.5\nworking_center_distance_mm = 66.25\n";

/// A centre distance the default teeth cannot meet without an impossible profile shift.
const NOT_COAXIAL: &str = "[gear]\nworking_center_distance_mm = 60.0\n";

fn mean_sun_planet(v: &serde_json::Value) -> f64 {
    v["pairs"][0]["stiffness_mean_n_per_m"].as_f64().unwrap()
}

/// `epicycle stiffness ARGS --json`: the summary.
fn stiffness(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["stiffness"];
    all.extend_from_slice(args);
    all.push("--json");
    json(&epicycle(&all))
}

#[test]
fn default_gear_set_with_figures() {
    let dir = tmp_dir("stiffness");
    let v = stiffness(&["--out", s(&dir)]);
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
    assert_figure(
        &dir,
        "stiffness",
        (1200, 900),
        &[
            "sun-planet",
            "ring-planet",
            "energy method",
            "Fourier fit",
            "R^2",
        ],
    );
}

#[test]
fn config_file_changes_the_stiffness() {
    let (dir, cfg) = dir_with("stiffness-config", "module.toml", MODULE_2_5);
    let base = stiffness(&["--out", s(&dir.join("default"))]);
    let changed = stiffness(&["--config", s(&cfg), "--out", s(&dir.join("changed"))]);
    let (a, b) = (mean_sun_planet(&base), mean_sun_planet(&changed));
    assert!((a - b).abs() > 1e-3 * a, "{a} vs {b}");
    assert!((changed["pairs"][0]["center_distance_mm"].as_f64().unwrap() - 66.25).abs() < 1e-9);
}

#[test]
fn params_check_refuses_what_stiffness_refuses() {
    let (_dir, p) = dir_with("params-geometry", "bad.toml", NOT_COAXIAL);
    for cmd in ["params", "stiffness"] {
        let out = epicycle(&[cmd, "--config", s(&p)]);
        let stderr = stderr(&out);
        assert!(!out.status.success(), "{cmd} accepted it");
        assert!(stderr.contains("gear.sun.profile_shift"), "{cmd}: {stderr}");
    }
}

#[test]
fn misspelt_key_is_an_error_naming_the_key() {
    let (dir, cfg) = dir_with("stiffness-bad", "bad.toml", "[gear]\nmodul_mm = 2.5\n");
    let err = failed(&epicycle(&[
        "stiffness",
        "--config",
        s(&cfg),
        "--out",
        s(&dir),
    ]));
    assert!(
        err.contains("modul_mm") && err.contains("module_mm"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!dir.join("stiffness.png").exists());
}
