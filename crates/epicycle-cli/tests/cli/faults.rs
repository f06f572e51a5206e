//! Gear and bearing faults: `faults` listing them, a bad one pointed at in its file, the
//! damaged pair's stiffness and a series sweeping fault sets.

use crate::common::*;

/// A parameter file with a crack of `length_mm` in the sun's first tooth.
fn sun_crack(length_mm: f64) -> String {
    format!("[[gear_faults]]\nkind = \"crack\"\ngear = \"sun\"\nlength_mm = {length_mm:.1}\n")
}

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
    let f = |name: &str| named(&v["frequencies"], name)["hz"].as_f64().unwrap();
    // 1200 rpm: f_m = 20 * 17 * 88 / 105 Hz; the sun tooth meets 3 planets per 17 teeth.
    let fm = 20.0 * 17.0 * 88.0 / 105.0;
    assert!((f("sun tooth") - 3.0 * fm / 17.0).abs() < 1e-9);
    assert!((f("ring tooth") - 3.0 * 20.0 * 17.0 / 105.0).abs() < 1e-9);
    assert!((f("outer race (BPFO)") / 20.0 - 3.5848).abs() < 1e-3);
    let text = succeeded(&epicycle(&["faults"]));
    assert!(text.contains("length_mm"));
}

#[test]
fn a_bad_fault_is_pointed_at_in_the_file() {
    let (dir, cfg) = dir_with("faults", "faults.toml", &sun_crack(9.0));
    let err = failed(&epicycle(&[
        "simulate",
        "steady-1200",
        "--config",
        s(&cfg),
        "--duration",
        "0.05",
        "--from",
        "0",
        "--out",
        s(&dir.join("run")),
    ]));
    assert_contains_all(&err, &["gear_faults.0.length_mm", "length_mm = 9.0"]);
    assert!(!dir.join("run").exists());
}

#[test]
fn stiffness_shows_the_damaged_pair_and_a_series_sweeps_the_faults() {
    let (dir, cfg) = dir_with("faults-series", "crack.toml", &sun_crack(2.0));
    let st = dir.join("st");
    let v = json(&epicycle(&[
        "stiffness",
        "--config",
        s(&cfg),
        "--out",
        s(&st),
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

    let scenario = write(
        &dir,
        "sweep.toml",
        r#"name = "sweep"
duration_s = 0.1
initial = "operating-point"
speed = { points = [[0.0, 1200.0]] }
[load]
torque = { points = [[0.0, 12.0]] }
[series]
gear_faults = [[], [{ kind = "missing", gear = "ring", tooth = 4 }]]
"#,
    );
    let out = dir.join("sweep");
    let v = json(&simulate_npz(s(&scenario), &out, &["--json"]));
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
    let run = read_json(&out.join("ring-t4-missing/run.json"));
    assert_eq!(run["gear_faults"][0], "ring-t4-missing");
}
