//! Series of runs: planned, committed, stopped, resumed, sharded and checked against
//! their manifests (`epicycle_runner::series`), and the output policy they write under.

use epicycle_params::{Config, ConfigSource};
use epicycle_runner::RunnerError;
use epicycle_runner::series::{self, CommitRun, NoProgress, PlannedRun, Series};
use epicycle_system::{Recording, Scenario, SystemError};
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Two loads at 600 rpm, 0.05 s each.
fn two_loads(extra: &str) -> Scenario {
    let text = format!(
        "name = \"pair\"\nduration_s = 0.05\n[speed]\npoints = [[0.0, 600.0]]\n[output]\nchannels = [\"i_a\", \"ring_acc_y\"]\n[series]\nload_n_m = [6.0, 12.0]\n{extra}"
    );
    Scenario::parse(&text, "pair.toml").unwrap()
}

fn opts(jobs: usize, stop: &AtomicBool) -> series::Options<'_> {
    series::Options {
        jobs,
        force: false,
        stop,
        max_memory_bytes: f64::INFINITY,
        restart: false,
        shard: None,
    }
}

fn plan(s: &Scenario) -> Result<Series, RunnerError> {
    plan_with(s, ConfigSource::builtin())
}

fn plan_with(s: &Scenario, source: ConfigSource) -> Result<Series, RunnerError> {
    Series::new(s, &source, &source.parse().unwrap())
}

/// `p` run into `out` on one worker by a [`Marker`] that raises `stop` as it commits a
/// run, like a Ctrl-C during the writing.
fn run_raising(
    p: &Series,
    out: &Path,
    stop: &AtomicBool,
) -> Result<series::SeriesReport<First>, RunnerError> {
    let marker = Marker {
        raise: Some(stop),
        ..Marker::default()
    };
    series::run(p, out, &marker, &opts(1, stop), &NoProgress)
}

/// A scratch directory (kept while the guard lives), the two-load series' directory in
/// it, its plan, and a stop flag raised or not.
fn pair(stopped: bool) -> (tempfile::TempDir, std::path::PathBuf, Series, AtomicBool) {
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join("pair");
    let p = plan(&two_loads("")).unwrap();
    (guard, out, p, AtomicBool::new(stopped))
}

/// `p` run into `out` by a [`Marker`] that fails no run, on `jobs` workers.
fn run_marked(
    p: &Series,
    out: &Path,
    jobs: usize,
    stop: &AtomicBool,
) -> Result<series::SeriesReport<First>, RunnerError> {
    series::run(p, out, &Marker::default(), &opts(jobs, stop), &NoProgress)
}

/// The two-load series committed by [`Marker`] into `<tempdir>/<name>`: the guard
/// that keeps the directory, the series directory and its plan.
fn committed(name: &str) -> (tempfile::TempDir, std::path::PathBuf, Series) {
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join(name);
    let p = plan(&two_loads("")).unwrap();
    let stop = AtomicBool::new(false);
    run_marked(&p, &out, 1, &stop).unwrap();
    (guard, out, p)
}

/// The first samples of a run's phase current.
#[derive(Debug, serde::Serialize)]
struct First {
    i_a: Vec<f64>,
}

/// Writes the run's name into `dir/run.txt` (with `renamed`, through a temporary
/// directory renamed into place, as the run directories of `epicycle-report` are) and
/// reports its first samples; fails on the run named `fail` as a diverged run does.
/// With `raise`, it sets that stop flag as it commits a run, like a Ctrl-C during the
/// writing.
#[derive(Default)]
struct Marker<'a> {
    fail: Option<&'static str>,
    renamed: bool,
    raise: Option<&'a AtomicBool>,
}

impl CommitRun for Marker<'_> {
    type Report = First;

    fn commit(
        &self,
        run: &PlannedRun,
        rec: &Recording,
        _wall_s: f64,
        dir: &Path,
    ) -> Result<First, RunnerError> {
        if self.fail == Some(run.name.as_str()) {
            return Err(RunnerError::System(SystemError::Diverged {
                time: 0.0,
                reason: "refused by the test".into(),
                suggestion: String::new(),
            }));
        }
        if self.renamed {
            epicycle_runner::output::write_dir(
                dir,
                epicycle_runner::OutputKind::Run,
                false,
                |tmp| {
                    std::fs::write(tmp.join("run.json"), "{}").unwrap();
                    std::fs::write(tmp.join("run.txt"), &run.name).unwrap();
                    Ok::<_, RunnerError>(())
                },
            )?;
        } else {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("run.txt"), &run.name).unwrap();
        }
        if let Some(stop) = self.raise {
            stop.store(true, std::sync::atomic::Ordering::SeqCst);
        }
        Ok(First {
            i_a: rec.channel("i_a").unwrap()[..4].to_vec(),
        })
    }
}

#[test]
fn a_series_expands_into_checked_runs_with_their_parameters() {
    let s = two_loads("[series.parameters]\n\"mesh_error.planet_runout_um\" = [1.0, 20.0]\n");
    let p = plan(&s).unwrap();
    assert!(p.is_series());
    assert_eq!(p.len(), 4);
    let r = &p.runs()[3];
    assert_eq!(r.index, 3);
    assert_eq!(r.name, "load-012.0Nm-mesh_error.planet_runout_um-20");
    assert_eq!(r.title, "pair at 12 N m, mesh_error.planet_runout_um = 20");
    assert_eq!(r.config.mesh_error.planet_runout_um, 20.0);
    assert_eq!(p.runs()[0].config.mesh_error.planet_runout_um, 1.0);
    assert!(r.scenario.series.is_none());
    // A scenario without a series is one run.
    let one = plan(&Scenario::built_in("steady-600").unwrap().unwrap()).unwrap();
    assert!(!one.is_series());
    assert_eq!(one.len(), 1);
    assert!(matches!(
        one.simulate_point(1, &mut |_| true),
        Err(RunnerError::NoSuchRun { index: 1, runs: 1 })
    ));
}

#[test]
fn runs_that_would_share_a_directory_are_refused_before_the_first_run() {
    // Close levels have names of their own; equal levels would overwrite each other.
    let text = "name = \"d\"\nduration_s = 0.05\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nspeed_rpm = [600.0, 600.04]\n";
    let p = plan(&Scenario::parse(text, "d.toml").unwrap()).unwrap();
    assert_eq!(p.runs()[1].name, "speed-0600.04rpm");
    let text = text.replace("600.04", "600.0");
    let e = plan(&Scenario::parse(&text, "d.toml").unwrap()).unwrap_err();
    assert!(
        matches!(&e, RunnerError::DuplicateRun { name, .. } if name == "speed-0600.0rpm"),
        "{e}"
    );
}

#[test]
fn a_parameter_value_the_rules_refuse_names_the_run() {
    // Four planets are accepted by the defaults, not by a file with three angles.
    let s = two_loads("[series.parameters]\n\"planets.count\" = [3.0, 4.0]\n");
    let file = ConfigSource::new(
        "three.toml",
        "[planets]\nangles_deg = [0.0, 120.0, 240.0]\n",
    );
    let e = plan_with(&s, file).unwrap_err();
    assert!(
        matches!(&e, RunnerError::SeriesParameters { levels, error }
            if levels == "6 N m, planets.count = 4"
                && error.field_path() == Some("planets.angles_deg")),
        "{e:?}"
    );
}

#[test]
fn a_series_commits_every_run_in_order_and_matches_a_run_alone() {
    let (guard, out, p, stop) = pair(false);
    let report = run_marked(&p, &out, 2, &stop).unwrap();
    assert!(report.is_series);
    let names: Vec<&str> = report.runs.iter().map(|r| r.run.as_str()).collect();
    assert_eq!(names, ["load-006.0Nm", "load-012.0Nm"]);
    for r in &report.runs {
        assert_eq!(r.dir, out.join(&r.run));
        assert_eq!(
            std::fs::read_to_string(r.dir.join("run.txt")).unwrap(),
            r.run
        );
    }
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap()).unwrap();
    assert_eq!(listed[1]["run"], "load-012.0Nm");
    assert_eq!(listed[1]["load_n_m"], 12.0);
    // Nothing else beside the series directory.
    assert_eq!(std::fs::read_dir(guard.path()).unwrap().count(), 1);
    // A point run alone gives the same signals as in the series.
    let (rec, _) = p.simulate_point(1, &mut |_| true).unwrap();
    assert_eq!(
        rec.channel("i_a").unwrap()[..4],
        report.runs[1].report.i_a[..]
    );
    assert_eq!(listed[1]["i_a"].as_array().unwrap().len(), 4);
}

/// The rows of `out/index.csv` as (run, status) pairs, and its header.
fn index(out: &Path) -> (Vec<String>, Vec<(String, String)>) {
    let text = std::fs::read_to_string(out.join("index.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let status = header.iter().position(|c| c == "status").unwrap();
    let rows = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[status].to_string())
        })
        .collect();
    (header, rows)
}

#[test]
fn a_failed_run_is_recorded_the_others_kept_and_a_rerun_retries_it() {
    let (_guard, out, p, stop) = pair(false);
    let fail = Marker {
        fail: Some("load-006.0Nm"),
        ..Marker::default()
    };
    let e = series::run(&p, &out, &fail, &opts(1, &stop), &NoProgress).unwrap_err();
    assert!(
        matches!(&e, RunnerError::SeriesFailed { failed, runs: 2 }
            if failed.len() == 1 && failed[0].0 == "load-006.0Nm" && failed[0].1.contains("refused by the test")),
        "{e}"
    );
    // The run after the failed one was run and kept.
    assert!(out.join("load-012.0Nm/run.txt").is_file());
    assert!(!out.join("load-006.0Nm").exists());
    let (header, rows) = index(&out);
    assert_eq!(&header[..4], ["run", "index", "load_n_m", "seed"]);
    assert_eq!(
        rows,
        [
            ("load-006.0Nm".into(), "failed".into()),
            ("load-012.0Nm".into(), "ok".into())
        ]
    );
    // Run again: only the failed run is run.
    let r = run_marked(&p, &out, 2, &stop).unwrap();
    assert_eq!(r.already_done, 1);
    assert_eq!(r.runs.len(), 1);
    assert_eq!(r.runs[0].run, "load-006.0Nm");
    assert!(index(&out).1.iter().all(|(_, s)| s == "ok"));
}

#[test]
fn a_stopped_series_keeps_what_it_finished() {
    let (_guard, out, p, stop) = pair(true);
    let e = run_marked(&p, &out, 2, &stop).unwrap_err();
    assert!(
        matches!(e, RunnerError::SeriesInterrupted { done: 0, runs: 2 }),
        "{e}"
    );
    // The series directory, marked as a series, with no run in it.
    assert!(out.join(series::DEFINITION_FILE).is_file());
    assert!(index(&out).1.iter().all(|(_, s)| s == "missing"));
    assert!(
        epicycle_runner::output::check_replaceable(
            &out,
            epicycle_runner::output::OutputKind::Series,
            false
        )
        .is_ok()
    );
}

#[test]
fn a_stop_after_the_last_run_was_written_keeps_what_was_written() {
    let guard = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(false);
    // A single run: written, so reported as written.
    let one = Scenario::parse(
        "name = \"one\"\nduration_s = 0.02\n[speed]\npoints = [[0.0, 600.0]]\n",
        "one.toml",
    )
    .unwrap();
    let out = guard.path().join("one");
    let r = run_raising(&plan(&one).unwrap(), &out, &stop);
    assert!(r.is_ok(), "{:?}", r.err());
    assert!(out.join("run.txt").exists());
    // A series stopped after its first run: the run is kept, and it says so.
    let stop = AtomicBool::new(false);
    let out = guard.path().join("pair");
    let e = run_raising(&plan(&two_loads("")).unwrap(), &out, &stop).unwrap_err();
    assert!(
        matches!(e, RunnerError::SeriesInterrupted { done: 1, runs: 2 }),
        "{e}"
    );
    assert!(out.join("load-006.0Nm/run.txt").is_file());
    assert_eq!(index(&out).1[0].1, "ok");
}

#[test]
fn a_changed_definition_is_refused_and_restart_starts_over() {
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join("pair");
    let stop = AtomicBool::new(false);
    let p = plan(&two_loads("")).unwrap();
    run_marked(&p, &out, 2, &stop).unwrap();
    // The same definition however it is built (the hash of a second Series).
    assert_eq!(plan(&two_loads("")).unwrap().definition(), p.definition());
    let mut longer = two_loads("");
    longer.duration_s = 0.06;
    let q = plan(&longer).unwrap();
    assert_ne!(q.definition().sha256, p.definition().sha256);
    let e = run_marked(&q, &out, 1, &stop).unwrap_err();
    assert!(
        matches!(&e, RunnerError::SeriesChanged { what, .. } if what.contains("`duration_s`")),
        "{e}"
    );
    let file = ConfigSource::new("stiff.toml", "[mesh_error]\nplanet_runout_um = 3.0\n");
    let e = series::run(
        &plan_with(&two_loads(""), file).unwrap(),
        &out,
        &Marker::default(),
        &opts(1, &stop),
        &NoProgress,
    )
    .unwrap_err();
    assert!(
        matches!(&e, RunnerError::SeriesChanged { what, .. }
            if what.contains("`mesh_error.planet_runout_um`")),
        "{e}"
    );
    let r = series::run(
        &q,
        &out,
        &Marker::default(),
        &series::Options {
            restart: true,
            ..opts(1, &stop)
        },
        &NoProgress,
    )
    .unwrap();
    assert_eq!((r.already_done, r.runs.len()), (0, 2));
    // A directory epicycle did not write is never removed, even on restart.
    let mine = guard.path().join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), "x").unwrap();
    for restart in [false, true] {
        let e = series::run(
            &p,
            &mine,
            &Marker::default(),
            &series::Options {
                restart,
                ..opts(1, &stop)
            },
            &NoProgress,
        )
        .unwrap_err();
        assert!(matches!(e, RunnerError::OutputExists { .. }), "{e}");
    }
    assert!(mine.join("thesis.tex").is_file());
}

#[test]
fn shards_split_the_points_and_write_one_directory_at_once() {
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join("grid");
    let p = plan(&two_loads("seeds = [0, 1, 2]\n")).unwrap();
    assert_eq!(p.len(), 6);
    let stop = AtomicBool::new(false);
    // Two shards at once, as two processes of a job array would.
    let reports: Vec<_> = std::thread::scope(|scope| {
        let shards: Vec<_> = (1..=2)
            .map(|k| {
                let (p, out, stop) = (&p, &out, &stop);
                scope.spawn(move || {
                    let shard = series::Shard::parse(&format!("{k}/2")).unwrap();
                    series::run(
                        p,
                        out,
                        &Marker::default(),
                        &series::Options {
                            shard: Some(shard),
                            ..opts(1, stop)
                        },
                        &NoProgress,
                    )
                    .unwrap()
                })
            })
            .collect();
        shards.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let names = |r: &series::SeriesReport<First>| -> Vec<usize> {
        r.runs.iter().map(|e| e.index).collect()
    };
    assert_eq!(names(&reports[0]), [0, 2, 4]);
    assert_eq!(names(&reports[1]), [1, 3, 5]);
    assert!(out.join("manifest-1-of-2.jsonl").is_file());
    assert!(out.join("manifest-2-of-2.jsonl").is_file());
    // Every run once in the index and series.json, in the series' order.
    let state = series::finish(&out, &p).unwrap();
    assert_eq!(
        (state.ok, state.failed.len(), state.missing.len()),
        (6, 0, 0)
    );
    let rows = index(&out).1;
    let want: Vec<String> = p.runs().iter().map(|r| r.name.clone()).collect();
    assert_eq!(rows.iter().map(|r| r.0.clone()).collect::<Vec<_>>(), want);
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap()).unwrap();
    assert_eq!(listed.as_array().unwrap().len(), 6);
    assert_eq!(listed[1]["run"], "load-006.0Nm-seed-001");
    assert_eq!(listed[1]["seed"], 1);
    // Unsharded now: nothing left to run.
    let r = run_marked(&p, &out, 2, &stop).unwrap();
    assert_eq!((r.already_done, r.runs.len()), (6, 0));
    for bad in ["0/2", "3/2", "1/0", "2", "a/b", "-1/2"] {
        assert!(
            matches!(series::Shard::parse(bad), Err(RunnerError::BadShard { .. })),
            "{bad}"
        );
    }
}

#[test]
fn a_truncated_last_line_is_ignored_and_a_run_in_two_manifests_counts_once() {
    let (_guard, out, p) = committed("pair");
    let stop = AtomicBool::new(false);
    let manifest = out.join("manifest-1-of-1.jsonl");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2);
    // A crash in the middle of the second line: that run is not done.
    let cut = format!("{}\n{}", lines[0], &lines[1][..lines[1].len() / 2]);
    std::fs::write(&manifest, &cut).unwrap();
    // The first line again in another shard's manifest.
    std::fs::write(out.join("manifest-2-of-2.jsonl"), format!("{}\n", lines[0])).unwrap();
    let m = series::Manifest::open(&out, &p, "1-of-1", false, false).unwrap();
    let done = m.done().unwrap();
    assert_eq!(done.into_iter().collect::<Vec<_>>(), ["load-006.0Nm"]);
    // The cut line was ended, so the next line is whole.
    drop(m);
    assert!(std::fs::read_to_string(&manifest).unwrap().ends_with('\n'));
    let r = run_marked(&p, &out, 1, &stop).unwrap();
    assert_eq!(
        r.runs.iter().map(|e| e.run.as_str()).collect::<Vec<_>>(),
        ["load-012.0Nm"]
    );
    let state = series::finish(&out, &p).unwrap();
    assert_eq!(state.ok, 2);
    let rows = index(&out).1;
    assert_eq!(rows.len(), 2, "{rows:?}");
    let listed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap()).unwrap();
    assert_eq!(listed.as_array().unwrap().len(), 2);
}

#[test]
fn a_run_removed_or_changed_after_it_was_recorded_is_run_again() {
    let (_guard, out, p) = committed("pair");
    let stop = AtomicBool::new(false);
    let marker = Marker::default();
    // The first run's directory removed; one byte of the second's file changed, its
    // size kept.
    std::fs::remove_dir_all(out.join("load-006.0Nm")).unwrap();
    let file = out.join("load-012.0Nm/run.txt");
    let mut bytes = std::fs::read(&file).unwrap();
    bytes[0] ^= 0x20;
    std::fs::write(&file, &bytes).unwrap();
    // The index checks sizes: the removed run is damaged, the other still ok.
    let state = series::finish(&out, &p).unwrap();
    assert_eq!(state.ok, 1);
    assert_eq!(state.damaged.len(), 1, "{state:?}");
    assert_eq!(state.damaged[0].0, "load-006.0Nm");
    assert!(state.damaged[0].1.contains("missing"), "{state:?}");
    assert_eq!(
        index(&out).1,
        [
            ("load-006.0Nm".to_string(), "damaged".to_string()),
            ("load-012.0Nm".to_string(), "ok".to_string())
        ]
    );
    // A resume checks the contents too: both are run again.
    let m = series::Manifest::open(&out, &p, "1-of-1", false, false).unwrap();
    assert!(m.done().unwrap().is_empty());
    drop(m);
    let r = series::run(&p, &out, &marker, &opts(1, &stop), &NoProgress).unwrap();
    assert_eq!((r.already_done, r.runs.len()), (0, 2));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "load-012.0Nm");
    let state = series::finish(&out, &p).unwrap();
    assert_eq!((state.ok, state.damaged.len()), (2, 0));
    // A truncated file is damaged by its size alone.
    std::fs::write(&file, "load").unwrap();
    let state = series::finish(&out, &p).unwrap();
    assert!(
        state.damaged[0]
            .1
            .contains("`run.txt` has 4 bytes, 12 when it was recorded"),
        "{state:?}"
    );
}

/// Manifests damaged in every way a crash, a full disk or a hand edit can (bytes
/// changed, lines cut, fields of a line replaced, run names and recorded files that
/// point out of the series directory): reading them, resuming and rebuilding the index
/// never panic, and a run is done only when its directory holds what its line records.
#[test]
fn fuzz_manifests() {
    use proptest::prelude::*;
    use proptest::test_runner::TestRunner;
    let (guard, good, p) = committed("good");
    let text = std::fs::read_to_string(good.join("manifest-1-of-1.jsonl")).unwrap();
    let lines: Vec<String> = text.lines().map(str::to_string).collect();
    let outside = guard.path().join("secret.txt");
    std::fs::write(&outside, "not the series'").unwrap();
    #[derive(Debug, Clone)]
    enum Edit {
        Byte(usize, u8),
        Cut(usize),
        Field(usize, &'static str, String),
        Line(String),
    }
    let field_value = prop_oneof![
        Just("\"../secret.txt\"".to_string()),
        Just("\"load-006.0Nm\"".to_string()),
        Just("[{\"name\":\"../secret.txt\",\"bytes\":15,\"sha256\":\"x\"}]".to_string()),
        Just("[{\"name\":\"run.txt\",\"bytes\":18446744073709551615,\"sha256\":\"\"}]".to_string()),
        Just("[]".to_string()),
        Just("null".to_string()),
        Just("\"ok\"".to_string()),
        Just("\"failed\"".to_string()),
        Just("-1".to_string()),
        Just("1e400".to_string()),
        "[ -~]{0,16}",
    ];
    let edit = prop_oneof![
        3 => (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Byte(i, b)),
        1 => any::<usize>().prop_map(Edit::Cut),
        4 => (
            any::<usize>(),
            proptest::sample::select(vec!["run", "index", "status", "definition", "files", "entry", "error"]),
            field_value,
        )
            .prop_map(|(i, f, v)| Edit::Field(i, f, v)),
        1 => "[ -~]{0,64}".prop_map(Edit::Line),
    ];
    let t0 = std::time::Instant::now();
    let ran = std::cell::Cell::new(0);
    let r = TestRunner::new(epicycle_testkit::fuzz::config(256, 0x3a_11f3)).run(
        &proptest::collection::vec(edit, 1..5),
        |edits| {
            ran.set(ran.get() + 1);
            let mut text = lines.join("\n") + "\n";
            for e in &edits {
                match e {
                    Edit::Byte(i, b) => {
                        let mut bytes = text.into_bytes();
                        let n = bytes.len().max(1);
                        if let Some(x) = bytes.get_mut(i % n) {
                            *x = *b;
                        }
                        text = String::from_utf8_lossy(&bytes).into_owned();
                    }
                    Edit::Cut(i) => {
                        let mut end = i % (text.len() + 1);
                        while !text.is_char_boundary(end) {
                            end -= 1;
                        }
                        text.truncate(end);
                    }
                    Edit::Field(i, f, v) => {
                        let mut ls: Vec<String> = text.lines().map(str::to_string).collect();
                        let n = ls.len().max(1);
                        if let Some(l) = ls.get_mut(i % n)
                            && let Ok(serde_json::Value::Object(mut m)) =
                                serde_json::from_str::<serde_json::Value>(l)
                        {
                            let value = serde_json::from_str(v)
                                .unwrap_or(serde_json::Value::String(v.clone()));
                            m.insert(f.to_string(), value);
                            *l = serde_json::Value::Object(m).to_string();
                        }
                        text = ls.join("\n") + "\n";
                    }
                    Edit::Line(l) => text.push_str(&format!("{l}\n")),
                }
            }
            let out = guard.path().join(format!("case{}", ran.get()));
            std::fs::create_dir(&out).unwrap();
            for e in std::fs::read_dir(&good).unwrap().flatten() {
                let (from, to) = (e.path(), out.join(e.file_name()));
                if from.is_dir() {
                    std::fs::create_dir(&to).unwrap();
                    for f in std::fs::read_dir(&from).unwrap().flatten() {
                        std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
                    }
                } else {
                    std::fs::copy(&from, &to).unwrap();
                }
            }
            std::fs::write(out.join("manifest-1-of-1.jsonl"), &text).unwrap();
            let lines =
                series::read_manifests(&out).map_err(|e| TestCaseError::fail(e.to_string()))?;
            let m = series::Manifest::open(&out, &p, "1-of-1", false, false)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let done = m.done().map_err(|e| TestCaseError::fail(e.to_string()))?;
            drop(m);
            for name in &done {
                prop_assert!(p.runs().iter().any(|r| &r.name == name), "{name}");
                // A run done has a line whose recorded files are its directory's.
                let recorded = lines.iter().any(|l| {
                    &l.run == name
                        && l.files.as_deref().is_some_and(|f| {
                            series::verify_run(&out.join(name), Some(f), series::Verify::Contents)
                                .is_ok()
                        })
                });
                prop_assert!(recorded, "{name} done without a line that checks out");
            }
            let state = series::finish(&out, &p).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(
                state.ok + state.failed.len() + state.missing.len() + state.damaged.len(),
                state.runs
            );
            prop_assert_eq!(
                std::fs::read_to_string(&outside).unwrap(),
                "not the series'"
            );
            std::fs::remove_dir_all(&out).unwrap();
            Ok(())
        },
    );
    eprintln!(
        "fuzz manifests: {} inputs in {:.2?}",
        ran.get(),
        t0.elapsed()
    );
    if let Err(e) = r {
        panic!("fuzz manifests: {e}");
    }
}

#[test]
fn an_unsharded_writer_and_a_shard_at_once_take_turns_at_a_run() {
    let p = plan(&two_loads("seeds = [0, 1]\n")).unwrap();
    let stop = AtomicBool::new(false);
    // Both write each run through a temporary directory renamed into place.
    let renamed = Marker {
        renamed: true,
        ..Marker::default()
    };
    for _ in 0..3 {
        let guard = tempfile::tempdir().unwrap();
        let out = guard.path().join("grid");
        std::thread::scope(|scope| {
            let all = scope.spawn(|| series::run(&p, &out, &renamed, &opts(1, &stop), &NoProgress));
            let first = scope.spawn(|| {
                let shard = series::Shard::parse("1/2").unwrap();
                let options = series::Options {
                    shard: Some(shard),
                    ..opts(1, &stop)
                };
                series::run(&p, &out, &renamed, &options, &NoProgress)
            });
            for h in [all, first] {
                let r = h.join().unwrap();
                assert!(r.is_ok(), "{:?}", r.err());
            }
        });
        let state = series::finish(&out, &p).unwrap();
        assert_eq!((state.ok, state.damaged.len()), (4, 0), "{state:?}");
    }
}

#[test]
fn a_worker_commits_a_point_and_another_holder_records_it() {
    // What a Dask sweep does: the client holds the manifest, a worker (here a Series
    // built again from the same inputs) simulates and writes the run directory, and
    // sends the line back as JSON.
    let guard = tempfile::tempdir().unwrap();
    let out = guard.path().join("pair");
    let client = plan(&two_loads("")).unwrap();
    let mut m = series::Manifest::open(&out, &client, "dask", false, false).unwrap();
    assert!(matches!(
        series::Manifest::open(&out, &client, "dask", false, false),
        Err(RunnerError::OutputBusy { .. })
    ));
    let worker = plan(&two_loads("")).unwrap();
    let entry = series::commit_point(&worker, 1, &out, &Marker::default(), &mut |_| true).unwrap();
    let sent = serde_json::to_string(&series::ManifestLine::ok(&worker, &entry).unwrap()).unwrap();
    let line: series::ManifestLine = serde_json::from_str(&sent).unwrap();
    m.record(&line).unwrap();
    assert_eq!(
        m.done().unwrap().into_iter().collect::<Vec<_>>(),
        ["load-012.0Nm"]
    );
    // A worker of another scenario is refused.
    let mut other = two_loads("");
    other.duration_s = 0.04;
    let other = plan(&other).unwrap();
    let bad = series::ManifestLine::failed(&other, 0, "x").unwrap();
    assert!(matches!(
        m.record(&bad),
        Err(RunnerError::SeriesChanged { .. })
    ));
    let state = series::finish(&out, &client).unwrap();
    assert_eq!(state.missing, ["load-006.0Nm"]);
}

#[test]
fn a_seed_draws_the_phases_and_reproduces_the_run() {
    let p = plan(&two_loads("seeds = [0, 3]\n")).unwrap();
    let file = ConfigSource::builtin().parse().unwrap();
    let [s0, s3] = [&p.runs()[0], &p.runs()[1]];
    assert_eq!((s0.scenario.seed, s3.scenario.seed), (0, 3));
    // Seed 0 keeps the file's parameters; seed 3 only the phases change.
    assert_eq!(s0.config, file);
    assert_ne!(s3.config.mesh_error, file.mesh_error);
    assert_eq!(
        s3.config.mesh_error.planet_runout_um,
        file.mesh_error.planet_runout_um
    );
    let (a, _) = p.simulate_point(1, &mut |_| true).unwrap();
    let (b, _) = plan(&two_loads("seeds = [0, 3]\n"))
        .unwrap()
        .simulate_point(1, &mut |_| true)
        .unwrap();
    let (c, _) = p.simulate_point(0, &mut |_| true).unwrap();
    let vib = |r: &Recording| r.channel("ring_acc_y").unwrap().to_vec();
    assert_eq!(vib(&a), vib(&b), "a seed reproduces its run");
    assert_ne!(vib(&a), vib(&c), "another seed gives another realisation");
    // A single run with the scenario's own seed is the same realisation.
    let mut single = two_loads("");
    single.series = None;
    single.load.torque = epicycle_system::Profile::constant(6.0);
    single.seed = 3;
    let (d, _) = plan(&single)
        .unwrap()
        .simulate_point(0, &mut |_| true)
        .unwrap();
    assert_eq!(vib(&a), vib(&d));
}

/// Which teeth there are is the parameter file's: the series checks each fault set
/// against its gearbox, before the first run, and names the set in the scenario.
#[test]
fn a_series_checks_each_fault_set_against_the_parameter_files_gearbox() {
    let text = epicycle_testkit::scenarios::FAULT_SETS;
    let series = |text: &str, params: &str| {
        let s = Scenario::parse(text, "gf.toml").unwrap();
        let source = ConfigSource::new("p.toml", params);
        let config = source.parse().unwrap();
        Series::new(&s, &source, &config).err()
    };
    let path = |e: Option<RunnerError>| match e {
        Some(RunnerError::SeriesFaults { error, .. }) => error.path,
        other => format!("{other:?}"),
    };
    let teeth = Config::default().gear.planet.teeth;
    let beyond = text.replace("tooth = 3", &format!("tooth = {teeth}"));
    assert_eq!(path(series(&beyond, "")), "series.gear_faults.2.0.tooth");
    let through = text.replace("length_mm = 1.0", "length_mm = 12.0");
    assert_eq!(
        path(series(&through, "")),
        "series.gear_faults.1.0.length_mm"
    );
    let all_sun: Vec<String> = (0..Config::default().gear.sun.teeth)
        .map(|t| format!("{{ kind = \"missing\", gear = \"sun\", tooth = {t} }}"))
        .collect();
    let unloadable = text.replace(
        r#"[{ kind = "missing", gear = "planet", planet = 2, tooth = 3 }]"#,
        &format!("[{}]", all_sun.join(", ")),
    );
    assert_eq!(path(series(&unloadable, "")), "series.gear_faults.2");
    assert!(series(text, "").is_none());
}
