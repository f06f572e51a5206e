//! `simulate` of a series: loads, grids, faults, parameters and seeds, in parallel and in
//! shards; a failed run, a killed series resumed.

use crate::common::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Lines of a manifest that are complete.
fn manifest_lines(path: &Path) -> usize {
    std::fs::read(path)
        .map(|b| b.iter().filter(|&&c| c == b'\n').count())
        .unwrap_or(0)
}

/// Every run directory's `signals.npz` in `dir`, by run name.
fn signals(dir: &Path) -> BTreeMap<String, Vec<u8>> {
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

/// The series in `file` simulated into `out` with `extra`: the JSON reports.
#[track_caller]
fn series_json(file: &str, out: &Path, extra: &[&str]) -> Vec<serde_json::Value> {
    let mut args = extra.to_vec();
    args.push("--json");
    let v = json(&simulate_npz(file, out, &args));
    v.as_array().expect("one report per run").clone()
}

/// The series of `tables` (`top` before them) of 0.25 s recorded from 0.1 s, simulated
/// into `run` of a fresh directory with two jobs: the directory, `run` and the reports.
#[track_caller]
fn two_jobs(name: &str, top: &str, tables: &str) -> (TestDir, PathBuf, Vec<serde_json::Value>) {
    let dir = tmp_dir(name);
    let file = series_file(
        &dir,
        0.25,
        top,
        &format!("[output]\nfrom_s = 0.1\n{tables}"),
    );
    let run = dir.join("run");
    let reports = series_json(&file, &run, &["--jobs", "2"]);
    (dir, run, reports)
}

/// The series `file` as `simulate` runs it with `--jobs 1` into `out`, not yet started.
fn series_command(file: &str, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = command();
    c.args([
        "simulate",
        file,
        "--no-figures",
        "--format",
        "npz",
        "--jobs",
        "1",
    ])
    .args(extra)
    .arg("--out")
    .arg(out);
    c
}

#[test]
fn a_load_series_gives_the_same_files_with_one_job_or_two() {
    let base = tmp_dir("simulate");
    let run = |jobs: &str| {
        let dir = base.join(format!("series-{jobs}"));
        let reports = series_json(
            "load-series",
            &dir,
            &["--duration", "0.2", "--from", "0.1", "--jobs", jobs],
        );
        assert_eq!(reports.len(), 5, "five loads");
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
    let grid = "[series]\nspeed_rpm = [600.0, 900.0]\nload_n_m = [6.0, 18.0]\n";
    let (_dir, run, reports) = two_jobs("grid", "", grid);
    assert_eq!(reports.len(), 4);
    let table = read_json(&run.join("series.json"));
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
    let faults = "[series]\nfaults = [[], [{ time_s = 0.12, switch = \"a-lower\" }]]\n";
    let (_dir, run, reports) = two_jobs("faults", "drive = \"foc-switching\"\n", faults);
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
    let cfg = write(&dir, "rig.toml", "[sun_bearing]\nclearance_um = 5.0\n");
    let scenario = |key: &str| {
        let tables =
            format!("[output]\nfrom_s = 0.1\n[series.parameters]\n\"{key}\" = [2.0, 20.0]\n");
        series_file(&dir, 0.2, "", &tables)
    };
    let file = scenario("mesh_error.planet_runout_um");
    let run = dir.join("run");
    let reports = series_json(&file, &run, &["--config", s(&cfg)]);
    assert_eq!(reports.len(), 2);
    for (name, runout) in [
        ("mesh_error.planet_runout_um-2", 2.0),
        ("mesh_error.planet_runout_um-20", 20.0),
    ] {
        let meta = read_json(&run.join(name).join("run.json"));
        let p = &meta["parameters"];
        assert_eq!(p["mesh_error"]["planet_runout_um"], runout, "{name}");
        // The parameter file's own values stay.
        assert_eq!(p["sun_bearing"]["clearance_um"], 5.0, "{name}");
    }
    let table = read_json(&run.join("series.json"));
    assert_eq!(table[1]["parameters"]["mesh_error.planet_runout_um"], 20.0);
    // A misspelt key is refused before any run, with the nearest key.
    let file = scenario("mesh_error.planet_runot_um");
    let err = failed(&simulate_npz(&file, &dir.join("run2"), &[]));
    assert!(
        err.contains("series.parameters") && err.contains("planet_runout_um"),
        "{err}"
    );
    assert!(!dir.join("run2").exists());
}

#[test]
fn a_series_with_a_diverging_run_keeps_the_others_and_lists_it() {
    // The middle load (1e12 N m) makes its run diverge at once; the others are fine.
    let (dir, file) = series_dir(
        "series-bad",
        0.2,
        "[series]\nload_n_m = [6.0, 1e12, 12.0]\n",
    );
    let run = dir.join("run");
    let mut written = None;
    for jobs in ["1", "2"] {
        let err = flat(&failed(&simulate_npz(&file, &run, &["--jobs", jobs])));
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

#[cfg(unix)]
#[test]
fn a_series_killed_after_some_runs_resumes_to_the_same_runs() {
    // Four runs of 3 s of which the last 0.05 s are recorded: each takes long enough
    // to be killed in the middle of the series, and writes little.
    let tables = "[output]\nfrom_s = 2.95\n[series]\nload_n_m = [6.0, 12.0]\nrepeats = 2\n";
    let (dir, file) = series_dir("kill", 3.0, tables);
    let whole = dir.join("whole");
    succeeded(&simulate_npz(&file, &whole, &["--jobs", "1"]));
    let want = signals(&whole);
    assert_eq!(want.len(), 4);
    let killed = dir.join("killed");
    let manifest = killed.join("manifest-1-of-1.jsonl");
    let mut child = series_command(&file, &killed, &[])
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
    let stdout = succeeded(&simulate_npz(&file, &killed, &["--jobs", "1"]));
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
    let runs = |d: &Path| -> Vec<String> {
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
    let seeds = "[output]\nfrom_s = 0.1\n[series]\nload_n_m = [6.0, 12.0]\nseeds = [0, 5]\n";
    let (dir, file) = series_dir("shards", 0.2, seeds);
    let out = dir.join("set");
    let spawn = |k: &str| series_command(&file, &out, &["--shard", k]).output();
    let (a, b) = std::thread::scope(|s| {
        let a = s.spawn(|| spawn("1/2").unwrap());
        let b = s.spawn(|| spawn("2/2").unwrap());
        (a.join().unwrap(), b.join().unwrap())
    });
    for o in [&a, &b] {
        succeeded(o);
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
    let run_json = read_json(&out.join("load-012.0Nm-seed-005/run.json"));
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
        let err = flat(&failed(&o));
        assert!(err.contains(why), "{bad}: {err}");
    }
}
