//! `bench`: the models, planet counts and steps it times, and the requests past its
//! budget it refuses.

use crate::common::*;

#[test]
fn bench_reports_every_model_planet_count_and_step() {
    let v = json(&epicycle(&[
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
    ]));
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
        let err = refused(&all);
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}

#[test]
fn bench_refuses_a_planet_count_out_of_range() {
    let err = failed(&epicycle(&["bench", "--planets", "9", "--no-memory"]));
    assert!(err.contains("--planets 9"), "{err}");
}
