//! Runs, series and failures of the coupled system (the paper's validation is in
//! `validation/`; run directories in `epicycle-report`).

use epicycle_params::Config;
use epicycle_system::{Recording, Scenario, SystemError, simulate};

/// The built-in parameters without their sensors (the model's channels only).
fn bare() -> Config {
    Config {
        sensors: Vec::new(),
        ..Config::default()
    }
}

fn short(name: &str, duration: f64) -> Scenario {
    let mut s = Scenario::built_in(name).unwrap().unwrap();
    s.duration_s = duration;
    s.output.from_s = 0.0;
    s
}

#[test]
fn a_step_beyond_rk4_stability_for_the_fastest_mode_is_refused_before_the_run() {
    // 3e-5 s puts the gearbox's 18.3 kHz mode at 2 pi f h = 3.4, beyond RK4's 2 sqrt(2):
    // that run did not diverge but ended with a ring vibration 7 times the converged one.
    // 2.5e-5 s (2.87, held by the damping) ran within 0.3 % of 1e-5 s and is refused too;
    // 2e-5 s runs.
    let mut s = short("steady-1200", 0.02);
    s.output.full_rate = true;
    for (step, refused) in [(3e-5, true), (2.5e-5, true), (2e-5, false)] {
        s.solver.step_s = step;
        match simulate(&bare(), &s, &mut |_| true) {
            Err(SystemError::Step(f)) => {
                assert!(refused, "{step}: {f:?}");
                assert_eq!(f.path, "solver.step_s");
                assert!(
                    f.rule.contains("18287 Hz") && f.help.contains("2.462e-5"),
                    "{f:?}"
                );
            }
            Ok(_) => assert!(!refused, "{step} ran"),
            Err(e) => panic!("{step}: {e}"),
        }
    }
}

#[test]
fn divergence_stops_the_run_with_the_time_and_a_suggestion() {
    // A load torque of 1e12 N m: the speeds run away at once.
    let mut s = short("steady-600", 0.05);
    s.load.torque = epicycle_system::scenario::Profile::constant(1e12);
    match simulate(&bare(), &s, &mut |_| true) {
        Err(SystemError::Diverged {
            time, suggestion, ..
        }) => {
            assert!(time > 0.0 && time <= 0.05);
            assert!(suggestion.contains("solver.step_s"));
        }
        other => panic!("expected a divergence, got {:?}", other.map(|r| r.len())),
    }
}

#[test]
fn a_mode_too_fast_for_the_step_names_the_part_and_its_parameters() {
    // A planet of 0.1 g on its 1e8 N/m bearing: a mode far beyond the step, refused
    // before the run (it diverged after it started).
    let mut cfg = Config::default();
    cfg.gear.planet.mass_kg = 1e-7;
    match simulate(&cfg, &short("steady-600", 0.05), &mut |_| true) {
        Err(SystemError::Step(f)) => {
            assert!(f.rule.contains("planet"), "{f:?}");
            assert!(f.help.contains("`gear.planet.mass_kg`"), "{f:?}");
        }
        other => panic!("expected a refused step, got {:?}", other.map(|r| r.len())),
    }
}

#[test]
fn interruption_is_reported() {
    let s = short("steady-600", 0.05);
    let r = simulate(&Config::default(), &s, &mut |t| t < 0.01);
    assert!(matches!(r, Err(SystemError::Interrupted { .. })));
}

#[test]
fn operating_point_start_is_steady() {
    // Steady 900 rpm from the operating point: no start-up transient to wait for.
    let s = short("steady-900", 0.3);
    let rec = simulate(&Config::default(), &s, &mut |_| true).unwrap();
    let w = rec.channel("motor_speed_rpm").unwrap();
    let dev = w.iter().map(|v| (v - 900.0).abs()).fold(0.0, f64::max);
    assert!(dev < 0.5, "speed deviates by {dev} rpm from the start");
    let psi = rec.channel("psi_r").unwrap();
    assert!(
        psi.iter().all(|p| (p - 0.8).abs() < 0.005),
        "rotor flux not at its reference"
    );
    // The output rate and the step plan.
    assert_eq!(rec.sample_rate_hz, 12_800.0);
    assert!((rec.step_s - 1.0 / 12_800.0 / 8.0).abs() < 1e-18);
}

/// RMS of the difference of channel `name` between two recordings, and the RMS of the
/// channel's variation about its mean in `reference`.
fn rms_difference(a: &Recording, reference: &Recording, name: &str) -> (f64, f64) {
    let (x, r) = (a.channel(name).unwrap(), reference.channel(name).unwrap());
    assert_eq!(x.len(), r.len());
    let n = r.len() as f64;
    let mean = r.iter().sum::<f64>() / n;
    let d = (x.iter().zip(r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
    let s = (r.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / n).sqrt();
    (d, s)
}

/// The multirate scheme against the monolithic one at the same step, with the monolithic
/// scheme's own step error (against half the step) as the yardstick: a steady run and a
/// run through an open-switch fault (diode conduction, state events).
#[test]
fn multirate_scheme_agrees_with_the_monolithic_one() {
    use epicycle_system::Scheme;
    let cfg = Config::default();
    let mut steady = short("steady-1200", 0.3);
    steady.output.from_s = 0.05;
    let mut fault = short("switch-open", 0.3);
    fault.initial = epicycle_system::scenario::Initial::OperatingPoint;
    fault.faults[0].time = 0.1;
    fault.output.from_s = 0.05;
    for s in [steady, fault] {
        let run = |scheme: Scheme, step: f64| {
            let mut s = s.clone();
            s.solver.scheme = scheme;
            s.solver.step_s = step;
            simulate(&cfg, &s, &mut |_| true).unwrap()
        };
        let multi = run(Scheme::Multirate, 1e-5);
        let mono = run(Scheme::Monolithic, 1e-5);
        let fine = run(Scheme::Monolithic, 5e-6);
        // Measured (RMS of the difference): speeds 2.7e-5 to 6.6e-5 rpm; currents and T_e
        // 3e-5 to 1e-4 A or N m (the step error of the recorded currents, 6e-3 A, is
        // mostly the PWM ripple aliased differently at the two solver rates); shaft torque
        // 1.0e-5 N m; bearing force 2.5e-5 to 3.3e-5 N; ring acceleration and mesh forces
        // equal to the monolithic step error within 3 %.
        let absolute = [
            ("motor_speed_rpm", 3e-4),
            ("carrier_speed_rpm", 1e-4),
            ("i_a", 3e-4),
            ("i_b", 3e-4),
            ("torque_e", 1e-3),
            ("shaft_torque_motor_sun", 1e-4),
            ("bearing_fy", 3e-4),
        ];
        for (name, bound) in absolute {
            let (d, scale) = rms_difference(&multi, &mono, name);
            println!(
                "{} {name}: RMS difference {d:.3e} (variation {scale:.3e})",
                s.name
            );
            assert!(
                d < bound,
                "{}: {name} differs by {d:.3e} (RMS) between the schemes, bound {bound:e} (variation {scale:.3e})",
                s.name
            );
        }
        for name in ["ring_acc_y", "sun_mesh_force_1", "ring_mesh_force_2"] {
            let (d, _) = rms_difference(&multi, &mono, name);
            let (step, _) = rms_difference(&mono, &fine, name);
            println!(
                "{} {name}: RMS difference {d:.3e}, step error {step:.3e}",
                s.name
            );
            assert!(
                d < 1.5 * step,
                "{}: {name} differs by {d:.3e} between the schemes, more than the step error {step:.3e}",
                s.name
            );
        }
    }
}

/// The data-set example of `docs/scenarios.md` parses and expands to its 27 runs.
#[test]
fn the_documented_fault_data_set_example_is_valid() {
    let s = Scenario::parse(
        include_str!("../../../docs/examples/fault-dataset.toml"),
        "docs/examples/fault-dataset.toml",
    )
    .unwrap();
    let points = s.series_points();
    assert_eq!(points.len(), 3 * 3 * 3);
    let names: std::collections::BTreeSet<String> = points.iter().map(|p| p.dir_name()).collect();
    assert_eq!(names.len(), points.len(), "run names are unique");
}

mod series {
    use epicycle_params::ConfigSource;
    use epicycle_system::series::{self, CommitRun, NoProgress, PlannedRun, Series};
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

    fn plan(s: &Scenario) -> Result<Series, SystemError> {
        plan_with(s, ConfigSource::builtin())
    }

    fn plan_with(s: &Scenario, source: ConfigSource) -> Result<Series, SystemError> {
        Series::new(s, &source, &source.parse().unwrap())
    }

    /// The two-load series committed by [`Marker`] into `<tempdir>/<name>`: the guard
    /// that keeps the directory, the series directory and its plan.
    fn committed(name: &str) -> (tempfile::TempDir, std::path::PathBuf, Series) {
        let guard = tempfile::tempdir().unwrap();
        let out = guard.path().join(name);
        let p = plan(&two_loads("")).unwrap();
        let stop = AtomicBool::new(false);
        series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(1, &stop),
            &NoProgress,
        )
        .unwrap();
        (guard, out, p)
    }

    /// The first samples of a run's phase current.
    #[derive(Debug, serde::Serialize)]
    struct First {
        i_a: Vec<f64>,
    }

    /// Writes the run's name into `dir/run.txt` and reports its first samples; fails on
    /// the run named `fail` as a diverged run does.
    struct Marker {
        fail: Option<&'static str>,
    }

    impl CommitRun for Marker {
        type Report = First;

        fn commit(
            &self,
            run: &PlannedRun,
            rec: &Recording,
            _wall_s: f64,
            dir: &Path,
        ) -> Result<First, SystemError> {
            if self.fail == Some(run.name.as_str()) {
                return Err(SystemError::Diverged {
                    time: 0.0,
                    reason: "refused by the test".into(),
                    suggestion: String::new(),
                });
            }
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("run.txt"), &run.name).unwrap();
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
            Err(SystemError::NoSuchRun { index: 1, runs: 1 })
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
            matches!(&e, SystemError::DuplicateRun { name, .. } if name == "speed-0600.0rpm"),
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
            matches!(&e, SystemError::SeriesParameters { levels, error }
                if levels == "6 N m, planets.count = 4"
                    && error.field_path() == Some("planets.angles_deg")),
            "{e:?}"
        );
    }

    #[test]
    fn a_series_commits_every_run_in_order_and_matches_a_run_alone() {
        let guard = tempfile::tempdir().unwrap();
        let out = guard.path().join("pair");
        let p = plan(&two_loads("")).unwrap();
        let stop = AtomicBool::new(false);
        let report = series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(2, &stop),
            &NoProgress,
        )
        .unwrap();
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
            serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap())
                .unwrap();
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
        let guard = tempfile::tempdir().unwrap();
        let out = guard.path().join("pair");
        let p = plan(&two_loads("")).unwrap();
        let stop = AtomicBool::new(false);
        let fail = Marker {
            fail: Some("load-006.0Nm"),
        };
        let e = series::run(&p, &out, &fail, &opts(1, &stop), &NoProgress).unwrap_err();
        assert!(
            matches!(&e, SystemError::SeriesFailed { failed, runs: 2 }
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
        let r = series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(2, &stop),
            &NoProgress,
        )
        .unwrap();
        assert_eq!(r.already_done, 1);
        assert_eq!(r.runs.len(), 1);
        assert_eq!(r.runs[0].run, "load-006.0Nm");
        assert!(index(&out).1.iter().all(|(_, s)| s == "ok"));
    }

    #[test]
    fn a_stopped_series_keeps_what_it_finished() {
        let guard = tempfile::tempdir().unwrap();
        let out = guard.path().join("pair");
        let p = plan(&two_loads("")).unwrap();
        let stop = AtomicBool::new(true);
        let e = series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(2, &stop),
            &NoProgress,
        )
        .unwrap_err();
        assert!(
            matches!(e, SystemError::SeriesInterrupted { done: 0, runs: 2 }),
            "{e}"
        );
        // The series directory, marked as a series, with no run in it.
        assert!(out.join(series::DEFINITION_FILE).is_file());
        assert!(index(&out).1.iter().all(|(_, s)| s == "missing"));
        assert!(
            epicycle_system::output::check_replaceable(
                &out,
                epicycle_system::output::OutputKind::Series,
                false
            )
            .is_ok()
        );
    }

    /// Sets the stop flag as it commits a run, like a Ctrl-C during the writing.
    struct StopWhileWriting<'a>(&'a AtomicBool);

    impl CommitRun for StopWhileWriting<'_> {
        type Report = First;

        fn commit(
            &self,
            run: &PlannedRun,
            rec: &Recording,
            wall_s: f64,
            dir: &Path,
        ) -> Result<First, SystemError> {
            let r = Marker { fail: None }.commit(run, rec, wall_s, dir);
            self.0.store(true, std::sync::atomic::Ordering::SeqCst);
            r
        }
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
        let r = series::run(
            &plan(&one).unwrap(),
            &out,
            &StopWhileWriting(&stop),
            &opts(1, &stop),
            &NoProgress,
        );
        assert!(r.is_ok(), "{:?}", r.err());
        assert!(out.join("run.txt").exists());
        // A series stopped after its first run: the run is kept, and it says so.
        let stop = AtomicBool::new(false);
        let out = guard.path().join("pair");
        let e = series::run(
            &plan(&two_loads("")).unwrap(),
            &out,
            &StopWhileWriting(&stop),
            &opts(1, &stop),
            &NoProgress,
        )
        .unwrap_err();
        assert!(
            matches!(e, SystemError::SeriesInterrupted { done: 1, runs: 2 }),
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
        series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(2, &stop),
            &NoProgress,
        )
        .unwrap();
        // The same definition however it is built (the hash of a second Series).
        assert_eq!(plan(&two_loads("")).unwrap().definition(), p.definition());
        let mut longer = two_loads("");
        longer.duration_s = 0.06;
        let q = plan(&longer).unwrap();
        assert_ne!(q.definition().sha256, p.definition().sha256);
        let e = series::run(
            &q,
            &out,
            &Marker { fail: None },
            &opts(1, &stop),
            &NoProgress,
        )
        .unwrap_err();
        assert!(
            matches!(&e, SystemError::SeriesChanged { what, .. } if what.contains("`duration_s`")),
            "{e}"
        );
        let file = ConfigSource::new("stiff.toml", "[mesh_error]\nplanet_runout_um = 3.0\n");
        let e = series::run(
            &plan_with(&two_loads(""), file).unwrap(),
            &out,
            &Marker { fail: None },
            &opts(1, &stop),
            &NoProgress,
        )
        .unwrap_err();
        assert!(
            matches!(&e, SystemError::SeriesChanged { what, .. }
                if what.contains("`mesh_error.planet_runout_um`")),
            "{e}"
        );
        let r = series::run(
            &q,
            &out,
            &Marker { fail: None },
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
                &Marker { fail: None },
                &series::Options {
                    restart,
                    ..opts(1, &stop)
                },
                &NoProgress,
            )
            .unwrap_err();
            assert!(matches!(e, SystemError::OutputExists { .. }), "{e}");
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
                            &Marker { fail: None },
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
            serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap())
                .unwrap();
        assert_eq!(listed.as_array().unwrap().len(), 6);
        assert_eq!(listed[1]["run"], "load-006.0Nm-seed-001");
        assert_eq!(listed[1]["seed"], 1);
        // Unsharded now: nothing left to run.
        let r = series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(2, &stop),
            &NoProgress,
        )
        .unwrap();
        assert_eq!((r.already_done, r.runs.len()), (6, 0));
        for bad in ["0/2", "3/2", "1/0", "2", "a/b", "-1/2"] {
            assert!(
                matches!(series::Shard::parse(bad), Err(SystemError::BadShard { .. })),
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
        let r = series::run(
            &p,
            &out,
            &Marker { fail: None },
            &opts(1, &stop),
            &NoProgress,
        )
        .unwrap();
        assert_eq!(
            r.runs.iter().map(|e| e.run.as_str()).collect::<Vec<_>>(),
            ["load-012.0Nm"]
        );
        let state = series::finish(&out, &p).unwrap();
        assert_eq!(state.ok, 2);
        let rows = index(&out).1;
        assert_eq!(rows.len(), 2, "{rows:?}");
        let listed: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("series.json")).unwrap())
                .unwrap();
        assert_eq!(listed.as_array().unwrap().len(), 2);
    }

    #[test]
    fn a_run_removed_or_changed_after_it_was_recorded_is_run_again() {
        let (_guard, out, p) = committed("pair");
        let stop = AtomicBool::new(false);
        let marker = Marker { fail: None };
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
            Just(
                "[{\"name\":\"run.txt\",\"bytes\":18446744073709551615,\"sha256\":\"\"}]"
                    .to_string()
            ),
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
                                series::verify_run(
                                    &out.join(name),
                                    Some(f),
                                    series::Verify::Contents,
                                )
                                .is_ok()
                            })
                    });
                    prop_assert!(recorded, "{name} done without a line that checks out");
                }
                let state =
                    series::finish(&out, &p).map_err(|e| TestCaseError::fail(e.to_string()))?;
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

    /// Writes the run's name into `dir/run.txt` through a temporary directory renamed into
    /// place, as the run directories of `epicycle-report` are.
    struct Renamed;

    impl CommitRun for Renamed {
        type Report = First;

        fn commit(
            &self,
            run: &PlannedRun,
            rec: &Recording,
            _wall_s: f64,
            dir: &Path,
        ) -> Result<First, SystemError> {
            use epicycle_system::output;
            output::write_dir(dir, output::OutputKind::Run, false, |tmp| {
                std::fs::write(tmp.join("run.json"), "{}").unwrap();
                std::fs::write(tmp.join("run.txt"), &run.name).unwrap();
                Ok::<_, SystemError>(())
            })?;
            Ok(First {
                i_a: rec.channel("i_a").unwrap()[..4].to_vec(),
            })
        }
    }

    #[test]
    fn an_unsharded_writer_and_a_shard_at_once_take_turns_at_a_run() {
        let p = plan(&two_loads("seeds = [0, 1]\n")).unwrap();
        let stop = AtomicBool::new(false);
        for _ in 0..3 {
            let guard = tempfile::tempdir().unwrap();
            let out = guard.path().join("grid");
            std::thread::scope(|scope| {
                let all =
                    scope.spawn(|| series::run(&p, &out, &Renamed, &opts(1, &stop), &NoProgress));
                let first = scope.spawn(|| {
                    let shard = series::Shard::parse("1/2").unwrap();
                    series::run(
                        &p,
                        &out,
                        &Renamed,
                        &series::Options {
                            shard: Some(shard),
                            ..opts(1, &stop)
                        },
                        &NoProgress,
                    )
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
            Err(SystemError::OutputBusy { .. })
        ));
        let worker = plan(&two_loads("")).unwrap();
        let entry =
            series::commit_point(&worker, 1, &out, &Marker { fail: None }, &mut |_| true).unwrap();
        let sent =
            serde_json::to_string(&series::ManifestLine::ok(&worker, &entry).unwrap()).unwrap();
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
            Err(SystemError::SeriesChanged { .. })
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
        single.load.torque = epicycle_system::scenario::Profile::constant(6.0);
        single.seed = 3;
        let (d, _) = plan(&single)
            .unwrap()
            .simulate_point(0, &mut |_| true)
            .unwrap();
        assert_eq!(vib(&a), vib(&d));
    }
}

/// Fuzzing the scenario parser: random text and line edits of the built-in scenarios
/// into `Scenario::parse`, 1024 inputs of at most 16 KiB (fixed seed; `PROPTEST_RNG_SEED`
/// and `PROPTEST_CASES` override it). Properties: no panic, and every place an error
/// points at lies in the text, on character boundaries.
mod fuzz_scenario {
    use epicycle_system::Scenario;
    use epicycle_system::scenario::BUILT_IN;
    use epicycle_testkit::fuzz::{labels_in_text, truncate_text};
    use proptest::prelude::*;
    use proptest::test_runner::TestRunner;

    const MAX_INPUT: usize = 16 << 10;

    fn config() -> proptest::test_runner::Config {
        epicycle_testkit::fuzz::config(1024, 0x5ce_a1e)
    }

    fn value() -> impl Strategy<Value = String> {
        prop_oneof![
            proptest::sample::select(vec![
                "nan",
                "inf",
                "-inf",
                "0",
                "-1",
                "0.0",
                "1e308",
                "-1e308",
                "1e-320",
                "9223372036854775807",
                "18446744073709551616",
                "true",
                "\"\"",
                "\"operating-point\"",
                "\"brake\"",
                "[]",
                "[[]]",
                "[[0.0]]",
                "[[nan, 1.0]]",
                "[[1.0, 0.0], [0.0, 1.0]]",
                "{ points = [] }",
                "{}",
                "[1, 2]",
            ])
            .prop_map(str::to_string),
            any::<f64>().prop_map(|v| format!("{v:?}")),
            "[ -~]{0,12}",
        ]
    }

    /// (line, kind, value): 0 delete the line, 1 duplicate it, 2..=5 replace its value,
    /// 6 insert the value as a line.
    fn edits() -> impl Strategy<Value = Vec<(usize, u8, String)>> {
        proptest::collection::vec((any::<usize>(), 0u8..7, value()), 1..6)
    }

    fn apply(text: &str, edits: &[(usize, u8, String)]) -> String {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        for (i, kind, v) in edits {
            let n = lines.len().max(1);
            let i = i % n;
            match kind {
                0 if !lines.is_empty() => {
                    lines.remove(i);
                }
                1 if !lines.is_empty() => {
                    let l = lines[i].clone();
                    lines.insert(i, l);
                }
                2..=5 if i < lines.len() && lines[i].contains('=') => {
                    let key = lines[i].split('=').next().unwrap_or("").to_string();
                    lines[i] = format!("{key}= {v}");
                }
                _ => lines.insert(i.min(lines.len()), v.clone()),
            }
        }
        let mut t = lines.join("\n");
        truncate_text(&mut t, MAX_INPUT);
        t
    }

    #[test]
    fn scenario_parse() {
        let t0 = std::time::Instant::now();
        let input = prop_oneof![
            1 => proptest::collection::vec(any::<char>(), 0..512)
                .prop_map(|c| c.into_iter().collect::<String>()),
            6 => (0..BUILT_IN.len(), edits()).prop_map(|(k, e)| apply(BUILT_IN[k].1, &e)),
        ];
        let (ran, parsed) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
        let r = TestRunner::new(config()).run(&input, |text| {
            ran.set(ran.get() + 1);
            match Scenario::parse(&text, "fuzz.toml") {
                Ok(_) => parsed.set(parsed.get() + 1),
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    labels_in_text(&e, &text).map_err(TestCaseError::fail)?;
                }
            }
            Ok(())
        });
        eprintln!(
            "fuzz scenario: {} inputs ({} valid) in {:.2?}",
            ran.get(),
            parsed.get(),
            t0.elapsed()
        );
        if let Err(e) = r {
            panic!("fuzz scenario: {e}");
        }
    }
}

#[test]
fn the_last_samples_are_filtered_like_the_others() {
    // The anti-alias filter of the last outputs reaches past the end of the run: the run
    // goes on for it, so a run's samples are those of a longer run, to the bit (the last
    // 15 samples at 12.8 kHz were computed from a repeated last row before).
    let cfg = Config::default();
    let a = simulate(&cfg, &short("steady-600", 0.05), &mut |_| true).unwrap();
    let b = simulate(&cfg, &short("steady-600", 0.06), &mut |_| true).unwrap();
    assert_eq!(a.len(), 641);
    for (name, x) in a.channels.iter().map(|c| c.name.clone()).zip(&a.data) {
        let y = b.channel(&name).unwrap();
        assert_eq!(&y[..x.len()], &x[..], "{name}");
    }
}

/// The recorder's analog anti-alias filter (`epicycle_system::analog`).
mod anti_alias {
    use super::short;
    use epicycle_params::Config;
    use epicycle_system::analog::{Analog, INPUTS, Stages, butterworth_magnitude};
    use epicycle_system::simulate;
    use epicycle_testkit::lines::Lines;
    use std::f64::consts::PI;

    #[test]
    fn the_modal_form_is_the_butterworth_response() {
        let a = Analog::for_output_rate(12_800.0);
        let fc = a.cutoff_hz();
        assert_eq!(fc, 12_800.0);
        for f in [
            0.0,
            40.0,
            2_000.0,
            5_120.0,
            0.5 * fc,
            fc,
            2.0 * fc,
            97_600.0,
            1e6,
        ] {
            let (re, im) = a.response(f);
            let want = butterworth_magnitude(f, fc);
            let got = re.hypot(im);
            // The partial fractions cancel as (fc / f)^4 far above the cut-off.
            assert!((got - want).abs() <= 1e-9 * want, "{f} Hz: {got} vs {want}");
        }
        // -3 dB at the cut-off; the pass band to 0.4 f_out within 0.05 %.
        assert!((butterworth_magnitude(fc, fc) - 0.5f64.sqrt()).abs() < 1e-15);
        assert!(1.0 - butterworth_magnitude(5_120.0, fc) < 5e-4);
    }

    /// A sine through the stepped filter, on sub-steps of uneven length (as the electrical
    /// sub-steps, which end at the switching instants), follows the analytic steady state
    /// Im(H(f) e^(i 2 pi f t)), at 40 Hz to 1e-10 of the gain. The filter takes its input as
    /// the quadratic through the stage values of each sub-step, which misses a sine by
    /// about (2 pi f dt)^3 / 5000: 5.5e-6 at 5 kHz on sub-steps up to 9.8 us, so 20 kHz
    /// and the tenth carrier harmonic (100 kHz, 71 dB down) are checked to 1e-5 of their
    /// gain on sub-steps 4 and 20 times shorter. (Between switching instants the motor's
    /// currents are nearly straight lines: the quadratic is far closer to them.)
    #[test]
    fn the_stepped_filter_follows_the_analytic_response() {
        let fc = 12_800.0;
        for (f, scale, tol) in [
            (40.0, 1.0, 1e-10),
            (5_000.0, 1.0, 1e-5),
            (20_000.0, 0.25, 1e-5),
            (100_000.0, 0.05, 1e-5),
        ] {
            let mut a = Analog::new(fc);
            let stages = Stages::default();
            let w = 2.0 * PI * f;
            let u = |t: f64| -> [f64; INPUTS] { [(w * t).sin(); INPUTS] };
            let (re, im) = a.response(f);
            let gain = re.hypot(im);
            assert!((gain - butterworth_magnitude(f, fc)).abs() < 1e-12 * gain);
            let (mut t, mut k, mut worst) = (0.0, 0usize, 0.0f64);
            // Settled after 1 ms (the slowest mode decays as exp(-2 pi fc 0.38 t)).
            while t < 3e-3 {
                let dt = scale * [9.765625e-6, 3.1e-6, 6.6e-6, 0.3e-6, 8.0e-6][k % 5];
                for s in [t, t + 0.5 * dt, t + 0.5 * dt, t + dt] {
                    stages.record(u(s));
                }
                a.advance(dt, &stages);
                t += dt;
                k += 1;
                if t > 1e-3 {
                    let (sn, cs) = (w * t).sin_cos();
                    let want = re * sn + im * cs;
                    worst = worst.max((a.output(3) - want).abs());
                }
            }
            assert!(worst <= tol * gain, "{f} Hz: error {worst}, gain {gain}");
        }
    }

    /// The folds of the tenth carrier harmonic, 102.4 kHz - (100 kHz -/+ f_e) = 2400 Hz
    /// +/- f_e, in the recorded phase current: -70 dB re f_e on the solver grid without the
    /// filter (the full-rate samples), under -120 dB with it; f_e itself the same to
    /// 0.1 %.
    #[test]
    fn pwm_folds_are_removed_and_the_fundamental_kept() {
        let mut s = short("steady-1200", 0.3);
        s.output.from_s = 0.1;
        s.output.channels = vec!["i_a".into()];
        let cfg = Config::default();
        let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
        // The unfiltered samples on the same grid (full rate takes the requested step).
        s.output.full_rate = true;
        s.solver.step_s = rec.step_s;
        let raw = simulate(&cfg, &s, &mut |_| true).unwrap();
        let filtered = Lines::hann(rec.channel("i_a").unwrap(), rec.sample_rate_hz);
        let unfiltered = Lines::hann(raw.channel("i_a").unwrap(), raw.sample_rate_hz);
        let (fe, a_fe) = filtered.strongest(30.0, 50.0, 1.0, 0.01);
        let a_raw = unfiltered.amplitude(fe);
        assert!(
            (a_fe / a_raw - 1.0).abs() < 1e-3,
            "f_e {fe} Hz: {a_fe} A filtered, {a_raw} A unfiltered"
        );
        let fs = raw.sample_rate_hz;
        for fold in [fs - (100_000.0 + fe), fs - (100_000.0 - fe)] {
            let before = 20.0 * (unfiltered.amplitude(fold) / a_raw).log10();
            let after = 20.0 * (filtered.amplitude(fold) / a_fe).log10();
            assert!(before > -80.0, "{fold} Hz without the filter: {before} dB");
            assert!(after < -120.0, "{fold} Hz with the filter: {after} dB");
        }
    }
}

/// The sensors of the parameter file (`epicycle_system::sensors`, `docs/sensors.md`).
mod sensors {
    use super::short;
    use epicycle_params::{
        Bandwidth, Clock, Config, EncoderShaft, HighPass, PathWindow, Phase, Resonance, Sensor,
        SensorKind, SensorShaft, TorqueShaft,
    };
    use epicycle_system::SystemError;
    use epicycle_system::sensors::{
        Accelerometer, Encoder, HighPassFilter, Lowpass, Measurand, Resonator, Transducer, Window,
        high_pass_magnitude, lowpass_magnitude, resonance_magnitude,
    };
    use epicycle_system::simulate;
    use std::f64::consts::PI;

    /// An ideal accelerometer at `angle_deg`: flat (no mounted resonance) and DC-coupled
    /// (no high-pass), Hann window of b = 180 deg.
    fn sensor(name: &str, angle_deg: f64) -> Sensor {
        Sensor {
            angle_deg: Some(angle_deg),
            resonance_hz: Resonance(None),
            high_pass_hz: HighPass(None),
            ..Sensor::new(name, SensorKind::Accelerometer)
        }
    }

    #[test]
    fn the_window_coefficients_are_its_fourier_series() {
        // c_k = 1/(2 pi) int w(d) e^(-i k d) dd by the midpoint rule (the windows are
        // continuous, their kinks at +/- b and 0 cost O(1/M^2)).
        let m = 200_000;
        for w in [
            Window::Hann { half_width: PI },
            Window::Hann {
                half_width: PI / 3.0,
            },
            Window::Hann {
                half_width: PI / 4.0,
            },
            Window::Exponential {
                decay: 0.5,
                floor: 0.05,
            },
            Window::Exponential {
                decay: 2.0,
                floor: 0.0,
            },
        ] {
            for k in 0..12i64 {
                let sum: f64 = (0..m)
                    .map(|j| {
                        let d = -PI + 2.0 * PI * (j as f64 + 0.5) / m as f64;
                        w.weight(d) * (k as f64 * d).cos()
                    })
                    .sum();
                let numeric = sum / m as f64;
                let closed = w.coefficient(k);
                assert!(
                    (numeric - closed).abs() < 1e-9,
                    "{w:?}, k = {k}: {numeric} vs {closed}"
                );
                assert_eq!(w.coefficient(-k), closed);
            }
        }
        // Feng and Zuo's raised cosine: 1/2, 1/4, and nothing else.
        let h = Window::Hann { half_width: PI };
        assert_eq!((h.coefficient(0), h.coefficient(1)), (0.5, 0.25));
        assert!(h.coefficient(2).abs() < 1e-17 && h.coefficient(5).abs() < 1e-17);
    }

    /// Synthetic ring-planet mesh forces of a fixed ring, F_n = F(z_r phi_n): the mesh
    /// position of planet n is that of the ring tooth it stands at, so the set is
    /// sequentially phased when the planets are equally spaced and N does not divide z_r.
    /// F(x) = sum_m A_m e^(i m x), A_0 the mean, A_-m = conj(A_m).
    fn mesh_force(x: f64, harmonics: &[(f64, f64)], mean: f64) -> f64 {
        mean + harmonics
            .iter()
            .enumerate()
            .map(|(m, (a, ph))| a * ((m + 1) as f64 * x + ph).cos())
            .sum::<f64>()
    }

    /// The synthetic gear set and sensor of the line test.
    struct Synthetic<'a> {
        /// Ring teeth.
        z_r: i64,
        /// Planet angles on the carrier [rad].
        psi: &'a [f64],
        /// Mesh harmonics (amplitude [N], phase [rad]), the first mesh harmonic first.
        harmonics: &'a [(f64, f64)],
        /// Mean mesh force [N].
        mean: f64,
        /// Sensor angle [rad].
        theta_s: f64,
        /// c_e / m_p [1/kg].
        scale: f64,
    }

    /// The closed-form line of the path term at q f_c:
    ///
    /// ```text
    /// y(t) = c_e / m_p sum_q e^(i q w_c t) [sum_n g_n e^(i q psi_n)]
    ///                           sum_m A_m c_(q - m z_r) e^(-i (q - m z_r) theta_s)
    /// ```
    ///
    /// (the product of the window's series and the mesh force's, summed over the
    /// planets), whose real line at q > 0 has the amplitude 2 |X_q|.
    fn predicted(q: i64, w: &Window, set: &Synthetic, gains: &[f64]) -> f64 {
        let Synthetic {
            z_r,
            psi,
            harmonics,
            mean,
            theta_s,
            scale,
        } = *set;
        let (mut pr, mut pi) = (0.0, 0.0);
        for (p, g) in psi.iter().zip(gains) {
            pr += g * (q as f64 * p).cos();
            pi += g * (q as f64 * p).sin();
        }
        let (mut sr, mut si) = (0.0, 0.0);
        let mut add = |a_re: f64, a_im: f64, m: i64| {
            let k = q - m * z_r;
            let c = w.coefficient(k);
            let (s, co) = (-(k as f64) * theta_s).sin_cos();
            sr += c * (a_re * co - a_im * s);
            si += c * (a_re * s + a_im * co);
        };
        add(mean, 0.0, 0);
        for (i, (a, ph)) in harmonics.iter().enumerate() {
            let m = (i + 1) as i64;
            add(0.5 * a * ph.cos(), 0.5 * a * ph.sin(), m);
            add(0.5 * a * ph.cos(), -0.5 * a * ph.sin(), -m);
        }
        2.0 * scale * (pr * sr - pi * si).hypot(pr * si + pi * sr)
    }

    /// Amplitude of the line q of one period of `y` (a rectangular DFT: exact for whole
    /// periods).
    fn line(y: &[f64], q: i64) -> f64 {
        let n = y.len() as f64;
        let (mut re, mut im) = (0.0, 0.0);
        for (j, v) in y.iter().enumerate() {
            let (s, c) = (2.0 * PI * q as f64 * j as f64 / n).sin_cos();
            re += v * c;
            im -= v * s;
        }
        2.0 * re.hypot(im) / n
    }

    /// McFadden and Smith (1985): a fixed sensor on the ring of a set of identical,
    /// equally spaced, sequentially phased planets hears only multiples of N f_c near each
    /// mesh harmonic; unequal path gains bring f_m +/- f_c back. The path term of the
    /// accelerometer on synthetic mesh forces, one carrier revolution sampled at 2048
    /// points, against the closed form above: every line to 1e-9 of the largest.
    #[test]
    fn a_fixed_sensor_hears_multiples_of_n_fc_unless_the_planets_differ() {
        let (z_r, n_p) = (88i64, 3usize);
        let psi: Vec<f64> = (0..n_p).map(|n| 2.0 * PI * n as f64 / n_p as f64).collect();
        let harmonics = [(100.0, 0.3), (40.0, -1.1)];
        let mean = 500.0;
        let (a_r, m_ring, theta_s) = (20f64.to_radians(), 2.0, 0.7f64);
        let samples = 2048;
        for (half_width_deg, gains) in [
            (180.0, vec![1.0, 1.0, 1.0]),
            (60.0, vec![1.0, 1.0, 1.0]),
            (180.0, vec![1.0, 0.8, 1.15]),
            (60.0, vec![1.0, 0.8, 1.15]),
        ] {
            let mut s = sensor("acc", theta_s.to_degrees());
            s.half_width_deg = half_width_deg;
            s.planet_gains = gains.clone();
            let acc = Accelerometer::new(&s, &psi, a_r, m_ring, 1e-5, "sensors.0").unwrap();
            let w = Window::of(&s);
            let y: Vec<f64> = (0..samples)
                .map(|j| {
                    let theta_c = 2.0 * PI * j as f64 / samples as f64;
                    let f: Vec<f64> = psi
                        .iter()
                        .map(|p| mesh_force(z_r as f64 * (p + theta_c), &harmonics, mean))
                        .collect();
                    acc.path_acceleration(theta_c, &f)
                })
                .collect();
            let scale = a_r.sin() / m_ring;
            let set = Synthetic {
                z_r,
                psi: &psi,
                harmonics: &harmonics,
                mean,
                theta_s,
                scale,
            };
            let lines: Vec<(i64, f64, f64)> = (1..=2 * z_r + 20)
                .map(|q| {
                    let p = predicted(q, &w, &set, &gains);
                    (q, line(&y, q), p)
                })
                .collect();
            let largest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
            let agreement = lines
                .iter()
                .map(|l| (l.1 - l.2).abs() / largest)
                .fold(0.0, f64::max);
            eprintln!(
                "b = {half_width_deg} deg, gains {gains:?}: lines against the closed form, worst {agreement:.2e} of the largest ({largest:.4e} m/s^2)"
            );
            for &(q, got, want) in &lines {
                assert!(
                    (got - want).abs() <= 1e-9 * largest,
                    "b = {half_width_deg}, gains {gains:?}, q = {q}: {got} vs {want}"
                );
            }
            let at = |q: i64| lines[(q - 1) as usize].1;
            let equal = gains.iter().all(|g| *g == 1.0);
            if equal {
                // Only multiples of N f_c: nothing at f_m = 88 f_c or f_m + f_c = 89 f_c
                // (f_m - f_c = 87 f_c = 29 N f_c is heard). What is left off them is
                // rounding for the raised cosine (three coefficients), and for b = 60 deg
                // the fold of the window's tail (c_k ~ k^-3) past the 2048 points of the
                // sampled revolution.
                let worst = lines
                    .iter()
                    .filter(|l| l.0 % n_p as i64 != 0)
                    .map(|l| l.1 / largest)
                    .fold(0.0, f64::max);
                eprintln!(
                    "b = {half_width_deg} deg, equal gains: largest line off the multiples of N f_c {worst:.2e} of the largest"
                );
                let tol = if half_width_deg == 180.0 { 1e-12 } else { 1e-9 };
                assert!(worst <= tol, "b = {half_width_deg}: {worst}");
                if half_width_deg == 180.0 {
                    // One line per mesh harmonic, N a_m c_1 c_e / m_p: at 87 f_c =
                    // f_m - f_c (z_r = 88 = 1 mod 3) and 177 f_c = 2 f_m + f_c.
                    assert!((at(87) - 3.0 * 100.0 * 0.25 * scale).abs() < 1e-9 * largest);
                    assert!((at(177) - 3.0 * 40.0 * 0.25 * scale).abs() < 1e-9 * largest);
                    assert!(at(90) < 1e-12 * largest && at(84) < 1e-12 * largest);
                }
            } else {
                // f_m +/- f_c appear, with the gains' DFT: |sum g_n e^(i q psi_n)| / N.
                assert!(at(89) > 1e-3 * largest && at(88) > 1e-3 * largest);
                eprintln!(
                    "b = {half_width_deg} deg, gains {gains:?}: lines 86..=90 f_c: {:.4e} {:.4e} {:.4e} {:.4e} {:.4e} m/s^2",
                    at(86),
                    at(87),
                    at(88),
                    at(89),
                    at(90)
                );
            }
        }
    }

    /// The discrete resonance: gain 1 at DC and 1 / (2 zeta) at f_n exactly (bilinear,
    /// prewarped at f_n), within 1.6 % of the analog gain over the recorded band of the
    /// defaults (to 5.12 kHz, f_n = 25 kHz, 102.4 kHz grid), and a stepped sine settles
    /// to the discrete gain.
    #[test]
    fn the_transducer_is_the_mounted_resonance() {
        let h = 1.0 / 102_400.0;
        let (f_n, zeta) = (25_000.0, 0.02);
        let r = Resonator::new(f_n, zeta, h);
        assert!((r.magnitude(0.0, h) - 1.0).abs() < 1e-12);
        assert!((r.magnitude(f_n, h) - 1.0 / (2.0 * zeta)).abs() < 1e-9 / zeta);
        let mut worst = 0.0f64;
        for i in 0..=512 {
            let f = 5_120.0 * i as f64 / 512.0;
            let e = r.magnitude(f, h) / resonance_magnitude(f, f_n, zeta) - 1.0;
            worst = worst.max(e.abs());
        }
        eprintln!("bilinear resonance, f_n 25 kHz: largest gain error to 5.12 kHz {worst:.4e}");
        assert!(worst < 0.016, "{worst}");
        // The peak of the discrete response is at f_n (to 10 Hz).
        let peak = (0..5000)
            .map(|i| 20_000.0 + i as f64 * 2.0)
            .max_by(|a, b| r.magnitude(*a, h).total_cmp(&r.magnitude(*b, h)))
            .unwrap();
        assert!((peak - f_n).abs() <= 10.0, "{peak}");
        // A sine at 3 kHz through the stepped filter, settled on its first value.
        let mut s = Resonator::new(3_000.0, 0.05, h);
        let w = 2.0 * PI * 3_000.0;
        s.settle(0.0);
        let y: Vec<f64> = (0..20_000)
            .map(|j| s.step((w * j as f64 * h).sin()))
            .collect();
        let amp = y[10_000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!((amp - s.magnitude(3_000.0, h)).abs() < 2e-3 * amp, "{amp}");
        // Settled on a constant, it stays there.
        let mut c = Resonator::new(25_000.0, 0.02, h);
        c.settle(3.0);
        assert!((0..100).all(|_| (c.step(3.0) - 3.0).abs() < 1e-12));
    }

    /// The discrete high-pass (bilinear, prewarped at f_c = 0.5 Hz, 102.4 kHz grid): gain
    /// 0 at DC, 1 / sqrt(2) at f_c and 1 at the grid's Nyquist frequency; the analog gain
    /// f / sqrt(f^2 + f_c^2) to 1e-9 from 0.01 Hz to Nyquist; the stepped filter's gain
    /// for sines of 0.1, 0.5, 2, 10 and 1000 Hz; a constant gives 0 from the first sample
    /// on; a step decays with tau = 1 / w_c.
    #[test]
    fn the_high_pass_is_the_discharge_corner() {
        let h = 1.0 / 102_400.0;
        let f_c = 0.5;
        let hp = HighPassFilter::new(f_c, h);
        assert_eq!(hp.magnitude(0.0, h), 0.0);
        assert!((hp.magnitude(f_c, h) - 0.5f64.sqrt()).abs() < 1e-12);
        assert!((hp.magnitude(51_200.0, h) - 1.0).abs() < 1e-12);
        // The formula's gain on a logarithmic grid, 0.01 Hz to the Nyquist frequency.
        let mut worst = 0.0f64;
        for i in 0..=700 {
            let f = 0.01 * 10f64.powf(i as f64 / 100.0);
            let f = f.min(51_200.0);
            let e = hp.magnitude(f, h) / high_pass_magnitude(f, f_c) - 1.0;
            worst = worst.max(e.abs());
        }
        eprintln!(
            "bilinear high-pass, f_c 0.5 Hz: largest gain error, 0.01 Hz to 51.2 kHz {worst:.2e}"
        );
        assert!(worst < 1e-9, "{worst}");
        // Stepped sines: 8 s (25 tau) to settle, then the amplitude over 10 s (a whole
        // number of periods of each, so sine and cosine are orthogonal on the samples).
        let (settle, len) = (8 * 102_400, 10 * 102_400);
        let mut worst_formula = 0.0f64;
        let mut worst_analog = 0.0f64;
        for f in [0.1, 0.5, 2.0, 10.0, 1_000.0] {
            let mut s = HighPassFilter::new(f_c, h);
            let w = 2.0 * PI * f * h;
            s.settle(0.0);
            let (mut re, mut im) = (0.0, 0.0);
            for j in 0..settle + len {
                let y = s.step((w * j as f64).sin());
                if j >= settle {
                    let (sn, cs) = (w * j as f64).sin_cos();
                    re += y * cs;
                    im += y * sn;
                }
            }
            let amp = 2.0 * re.hypot(im) / len as f64;
            let (d, a) = (hp.magnitude(f, h), high_pass_magnitude(f, f_c));
            eprintln!("high-pass at {f} Hz: stepped gain {amp:.9}, discrete {d:.9}, analog {a:.9}");
            worst_formula = worst_formula.max((amp / d - 1.0).abs());
            worst_analog = worst_analog.max((amp / a - 1.0).abs());
        }
        eprintln!(
            "high-pass, stepped sines: against the discrete gain {worst_formula:.2e}, against the analog {worst_analog:.2e}"
        );
        assert!(worst_formula < 1e-8, "{worst_formula}");
        assert!(worst_analog < 1e-8, "{worst_analog}");
        // Settled on a constant, exactly 0 from the first sample on.
        let mut c = HighPassFilter::new(f_c, h);
        c.settle(2.87);
        assert!((0..100_000).all(|_| c.step(2.87) == 0.0));
        // A step of 1 after it: y_n = b p^n, e^(-1) at t = tau = 1 / w_c (to 1e-4).
        let tau = 1.0 / (2.0 * PI * f_c);
        let n = (tau / h).round() as usize;
        let mut y = 0.0;
        for _ in 0..=n {
            y = c.step(3.87);
        }
        eprintln!(
            "high-pass step response at tau = {tau:.4} s: {y:.6} (e^-1 = {:.6})",
            (-1.0f64).exp()
        );
        assert!(
            (y / (-(n as f64 * h) / tau).exp() - 1.0).abs() < 1e-4,
            "{y}"
        );
    }

    /// In a run of steady-1200 the default sensor's high-pass (0.5 Hz) takes the mean mesh
    /// force's DC part out of the channel; DC-coupled, the channel keeps it.
    ///
    /// The bound: the filter removes the first sample's instantaneous value u_0, not the
    /// DC D, and the difference decays with tau = 1 / w_c = 0.318 s. Over the last 0.5 s
    /// of a 1 s run its mean is at most (tau / 0.5) (e^(-0.5 / tau) - e^(-1 / tau)) =
    /// 0.105 of |u_0 - D|, which is within the channel's swing about its mean; the lines
    /// at multiples of f_c (3.24 Hz), which the high-pass passes (gain 0.988 at f_c),
    /// leave in either channel the same mean over a window that is not a whole number of
    /// their periods: |mean of the DC-coupled channel there - D|.
    #[test]
    fn the_high_pass_removes_the_mean_mesh_force() {
        let mut ac = sensor("acc_ac", 90.0);
        ac.high_pass_hz = HighPass::default();
        assert_eq!(ac.high_pass_hz, HighPass(Some(0.5)));
        let cfg = Config {
            sensors: vec![ac, sensor("acc_dc", 90.0)],
            ..Config::default()
        };
        let s = short("steady-1200", 1.0);
        let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
        let (x, y) = (
            rec.channel("acc_ac").unwrap(),
            rec.channel("acc_dc").unwrap(),
        );
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        // D: the DC-coupled channel's mean over the whole second (3.2 carrier periods).
        let d = mean(y);
        let swing = y.iter().fold(0.0f64, |m, v| m.max((v - d).abs()));
        let last = x.len() - (0.5 * rec.sample_rate_hz) as usize;
        let (m_ac, m_dc) = (mean(&x[last..]), mean(&y[last..]));
        let tau = 1.0 / (2.0 * PI * 0.5);
        let decay = tau / 0.5 * ((-0.5 / tau).exp() - (-1.0 / tau).exp());
        let bound = decay * swing + (m_dc - d).abs();
        eprintln!(
            "steady-1200, last 0.5 s of 1 s: mean {m_ac:.4} mV high-passed, {m_dc:.4} mV DC-coupled (whole record {d:.4} mV, swing {swing:.2} mV); bound {bound:.3} mV"
        );
        // The DC-coupled channel keeps the DC (28.7 mV over the 2 s of the scenario).
        assert!((m_dc - 28.7).abs() < 0.5, "{m_dc}");
        assert!(m_ac.abs() < bound, "{m_ac} against {bound}");
        assert!(m_ac.abs() < 0.05 * m_dc, "{m_ac}");
        // What the high-pass leaves: the lines, about as large as in the DC-coupled channel.
        let std = |v: &[f64], m: f64| {
            (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
        };
        let (s_ac, s_dc) = (std(&x[last..], m_ac), std(&y[last..], m_dc));
        eprintln!("std over the last 0.5 s: {s_ac:.4} mV high-passed, {s_dc:.4} mV DC-coupled");
        assert!((s_ac / s_dc - 1.0).abs() < 0.01, "{s_ac} against {s_dc}");
    }

    /// The Hann-windowed DFT of the segment [start, start + len) of `x` at `f` [Hz]
    /// (sampled at `fs`).
    fn dft(x: &[f64], fs: f64, f: f64, start: usize, len: usize) -> (f64, f64) {
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..len {
            let w = 0.5 - 0.5 * (2.0 * PI * j as f64 / len as f64).cos();
            let (s, c) = (2.0 * PI * f * j as f64 / fs).sin_cos();
            re += w * x[start + j] * c;
            im -= w * x[start + j] * s;
        }
        (re, im)
    }

    /// H1 = sum conj(X) Y / sum |X|^2 over half-overlapping Hann segments.
    fn h1(x: &[f64], y: &[f64], fs: f64, f: f64, len: usize) -> f64 {
        let (mut cr, mut ci, mut pxx) = (0.0, 0.0, 0.0);
        let mut start = 0;
        while start + len <= x.len() {
            let (xr, xi) = dft(x, fs, f, start, len);
            let (yr, yi) = dft(y, fs, f, start, len);
            cr += xr * yr + xi * yi;
            ci += xr * yi - xi * yr;
            pxx += xr * xr + xi * xi;
            start += len / 2;
        }
        cr.hypot(ci) / pxx
    }

    /// The transducer's resonance where it is configured: a missing sun tooth's impacts
    /// excite the ring broadly; two sensors at one place, one flat and one with a mounted
    /// resonance at 3 kHz (zeta 0.05), give the transducer's response as the ratio of
    /// their spectra. Its peak is at 3 kHz, of height 1 / (2 zeta) = 10, and its shape
    /// the discrete resonance's.
    #[test]
    fn the_mounted_resonance_shows_in_a_broadband_spectrum() {
        let mut cfg: Config = epicycle_params::load_str(
            "[[gear_faults]]\nkind = \"missing\"\ngear = \"sun\"\n",
            "fault.toml",
        )
        .unwrap();
        let mut res = sensor("acc_resonant", 90.0);
        res.resonance_hz = Resonance(Some(3_000.0));
        res.damping_ratio = 0.05;
        cfg.sensors = vec![sensor("acc_flat", 90.0), res];
        let mut s = short("steady-1200", 0.35);
        s.output.from_s = 0.05;
        let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
        let (x, y) = (
            rec.channel("acc_flat").unwrap(),
            rec.channel("acc_resonant").unwrap(),
        );
        let c = rec
            .channels
            .iter()
            .find(|c| c.name == "acc_resonant")
            .unwrap();
        assert_eq!(c.unit, "mV");
        let fs = rec.sample_rate_hz;
        let h = rec.step_s;
        let len = 1024;
        let (peak, height) = (0..=400)
            .map(|i| {
                let f = 1_000.0 + 10.0 * i as f64;
                (f, h1(x, y, fs, f, len))
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let want = Resonator::new(3_000.0, 0.05, h);
        // Where the resonance is: the centre of its half-power band (interpolated on the
        // 10 Hz grid), in the estimate and in the discrete resonator. The peak of |H1|
        // itself is not it: the band is 300 Hz wide and flat to 2 % within 30 Hz of its
        // top, where the estimate from six segments scatters by about as much.
        let band_centre = |g: &dyn Fn(f64) -> f64| {
            let grid: Vec<(f64, f64)> = (0..=400)
                .map(|i| {
                    let f = 1_000.0 + 10.0 * i as f64;
                    (f, g(f))
                })
                .collect();
            let top = grid.iter().fold(0.0f64, |m, p| m.max(p.1));
            let half = top / 2f64.sqrt();
            let cross =
                |a: (f64, f64), b: (f64, f64)| a.0 + (b.0 - a.0) * (half - a.1) / (b.1 - a.1);
            let up = grid.windows(2).find(|w| w[0].1 < half && w[1].1 >= half);
            let down = grid
                .windows(2)
                .rev()
                .find(|w| w[0].1 >= half && w[1].1 < half);
            match (up, down) {
                (Some(u), Some(d)) => 0.5 * (cross(u[0], u[1]) + cross(d[0], d[1])),
                _ => f64::NAN,
            }
        };
        let centre = band_centre(&|f| h1(x, y, fs, f, len));
        let centre_want = band_centre(&|f| want.magnitude(f, h));
        eprintln!(
            "mounted resonance: peak of |H1| at {peak} Hz, {height:.3}; half-power centre {centre:.1} Hz against the discrete resonator's {centre_want:.1} Hz (configured 3000 Hz, 1/(2 zeta) = 10)"
        );
        assert!(
            (centre - centre_want).abs() <= 20.0,
            "{centre} {centre_want}"
        );
        assert!((peak - 3_000.0).abs() <= 50.0, "{peak}");
        assert!((height - 10.0).abs() < 0.5, "{height}");
        let mut worst = 0.0f64;
        for f in [500.0, 1_000.0, 2_000.0, 2_500.0, 3_500.0, 4_000.0, 5_000.0] {
            let e = h1(x, y, fs, f, len) / want.magnitude(f, h) - 1.0;
            worst = worst.max(e.abs());
        }
        eprintln!("mounted resonance: |H1| against the discrete resonance, worst {worst:.3e}");
        assert!(worst < 0.05, "{worst}");
    }

    fn encoder(name: &str, shaft: EncoderShaft, clock: Option<f64>) -> Sensor {
        Sensor {
            kind: SensorKind::Encoder,
            angle_deg: None,
            shaft: Some(SensorShaft::Rotor(shaft)),
            clock_hz: Clock(clock),
            ..sensor(name, 0.0)
        }
    }

    /// Each line interval's IAS [rad/s] of an encoder fed the angle `angle(t)` every `h`
    /// seconds for `n` steps (the step is shorter than a line interval: at most one edge
    /// a step), from the second edge on.
    fn intervals(mut e: Encoder, h: f64, n: usize, angle: impl Fn(f64) -> f64) -> Vec<f64> {
        e.start(0.0, angle(0.0), 0.0);
        let mut out = Vec::new();
        let mut seen = 0;
        for i in 1..=n {
            let t = i as f64 * h;
            let w = e.advance(t, angle(t));
            assert!(e.edges() <= seen + 1, "two edges in one step");
            if e.edges() > seen && e.edges() >= 2 {
                out.push(w);
            }
            seen = e.edges();
        }
        out
    }

    fn mean_std(x: &[f64]) -> (f64, f64) {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
        (m, v.sqrt())
    }

    /// An ideal counter at constant speed reads the true speed on every interval, to
    /// rounding; the edges are interpolated between the grid points.
    #[test]
    fn an_ideal_encoder_reads_the_true_speed() {
        let w = 1200.0 * PI / 30.0;
        let h = 1.0 / 102_400.0;
        let ias = intervals(Encoder::with(0, 1024, None), h, 102_400, |t| 0.3 + w * t);
        assert_eq!(ias.len(), 20_479);
        let worst = ias.iter().map(|v| (v / w - 1.0).abs()).fold(0.0, f64::max);
        eprintln!("ideal encoder, 1200 rpm, 1024 lines: worst relative error {worst:.2e}");
        assert!(worst < 1e-9, "{worst}");
    }

    /// A 1 MHz counter at 1200 rpm and 1024 lines: the line interval is T = 48.83 us and
    /// the tick q = 1 us. Every interval is within q / T of the speed (2.05 %), the mean
    /// IAS within its quantisation; at one constant speed the interval reads
    /// floor(T / q) or that plus one tick, std q sqrt(p (1 - p)), p = frac(T / q)
    /// (successive edges are not independent), and over a sweep of speeds, where p takes
    /// every value, the std of the interval's error is sqrt(2) q / sqrt(12), as for
    /// independent uniform quantisation of each edge.
    #[test]
    fn the_counter_quantises_the_line_interval() {
        let (lines, q) = (1024, 1e-6);
        let w = 1200.0 * PI / 30.0;
        let pitch = 2.0 * PI / lines as f64;
        let period = pitch / w;
        let h = 1.0 / 102_400.0;
        let ias = intervals(Encoder::with(0, lines, Some(1.0 / q)), h, 204_800, |t| {
            0.3 + w * t
        });
        let worst = ias.iter().map(|v| (v / w - 1.0).abs()).fold(0.0, f64::max);
        let bound = q / (period - q);
        let (m, sd) = mean_std(&ias);
        // Interval errors in ticks.
        let dt: Vec<f64> = ias.iter().map(|v| (pitch / v - period) / q).collect();
        let (_, sd_dt) = mean_std(&dt);
        let p = (period / q).fract();
        let want = (p * (1.0 - p)).sqrt();
        eprintln!(
            "1 MHz, 1024 lines, 1200 rpm: T = {:.3} us, worst relative error {worst:.4} (bound q / (T - q) = {bound:.4}), mean error {:.2e}, relative std {:.4}; interval std {sd_dt:.4} q (q sqrt(p (1 - p)) = {want:.4} q, p = {p}; sqrt(2/12) = {:.4})",
            period * 1e6,
            m / w - 1.0,
            sd / w,
            (2.0f64 / 12.0).sqrt()
        );
        assert!(worst <= bound * (1.0 + 1e-9), "{worst}");
        assert!((sd_dt / want - 1.0).abs() < 0.01, "{sd_dt} {want}");
        // The mean of 1 / dt is biased by the interval's variance, var / T^2 = 6e-5.
        assert!(
            (m / w - 1.0).abs() < 2.0 * (sd_dt * q / period).powi(2),
            "{m}"
        );

        // A sweep 1100 to 1300 rpm over 2 s: the interval's error against the exact edges.
        let (w0, a) = (1100.0 * PI / 30.0, 100.0 * PI / 30.0);
        let theta = |t: f64| 0.3 + w0 * t + 0.5 * a * t * t;
        let n = 2 * 102_400;
        let exact = intervals(Encoder::with(0, lines, None), h, n, theta);
        let quant = intervals(Encoder::with(0, lines, Some(1.0 / q)), h, n, theta);
        assert_eq!(exact.len(), quant.len());
        let err: Vec<f64> = exact
            .iter()
            .zip(&quant)
            .map(|(e, k)| (pitch / k - pitch / e) / q)
            .collect();
        let (me, sde) = mean_std(&err);
        let rel: Vec<f64> = exact.iter().zip(&quant).map(|(e, k)| k / e - 1.0).collect();
        let (_, sd_rel) = mean_std(&rel);
        let predicted = (2.0f64).sqrt() / 12.0f64.sqrt();
        eprintln!(
            "sweep 1100-1300 rpm, {} intervals: interval error mean {me:.2e} q, std {sde:.4} q (sqrt(2) / sqrt(12) = {predicted:.4}); relative speed std {sd_rel:.5} (sqrt(2) q / (sqrt(12) T) at 1200 rpm = {:.5})",
            err.len(),
            predicted * q / period
        );
        assert!((sde / predicted - 1.0).abs() < 0.02, "{sde}");
        assert!(me.abs() < 0.01, "{me}");
        assert!(
            (sd_rel / (predicted * q / period) - 1.0).abs() < 0.05,
            "{sd_rel}"
        );
    }

    /// An angle that is not a number or jumps by more than any rotation (a diverging
    /// state) does not hang the counter: it resynchronises and counts on.
    #[test]
    fn a_diverging_angle_does_not_stop_the_counter() {
        let mut e = Encoder::with(0, 1024, Some(80e6));
        e.start(0.0, 0.0, 10.0);
        let h = 1e-5;
        assert!(e.advance(h, f64::NAN).is_nan());
        assert!(e.advance(2.0 * h, 1e12).is_nan());
        let jump = e.advance(3.0 * h, 1e13);
        assert!((jump / ((1e13 - 1e12) / h) - 1.0).abs() < 1e-9, "{jump}");
        let w = 100.0;
        let mut a = 5.0;
        e.start(4.0 * h, a, w);
        let mut last = 0.0;
        for i in 5..10_000 {
            a += w * h;
            last = e.advance(i as f64 * h, a);
        }
        assert!((last / w - 1.0).abs() < 1e-3, "{last}");
    }

    /// In a run, an encoder on each shaft: its channel in rpm, sampled (not filtered)
    /// from the held reading, with the mean speed of the shaft's channel within the
    /// counter's quantisation; the table's channels are untouched.
    #[test]
    fn encoders_in_a_run_read_the_shaft_speeds() {
        let mut s = short("steady-1200", 0.3);
        s.output.from_s = 0.1;
        let plain = simulate(&super::bare(), &s, &mut |_| true).unwrap();
        let cfg = Config {
            sensors: vec![
                encoder("enc_motor", EncoderShaft::Motor, Some(80e6)),
                encoder("enc_motor_ideal", EncoderShaft::Motor, None),
                encoder("enc_sun", EncoderShaft::Sun, Some(80e6)),
                encoder("enc_carrier", EncoderShaft::Carrier, Some(80e6)),
                encoder("enc_load", EncoderShaft::Load, Some(80e6)),
            ],
            ..Config::default()
        };
        let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
        assert_eq!(rec.channels[..plain.channels.len()], plain.channels[..]);
        assert_eq!(rec.data[..plain.data.len()], plain.data[..]);
        for (enc, shaft) in [
            ("enc_motor", "motor_speed_rpm"),
            ("enc_motor_ideal", "motor_speed_rpm"),
            ("enc_sun", "sun_speed_rpm"),
            ("enc_carrier", "carrier_speed_rpm"),
            ("enc_load", "load_speed_rpm"),
        ] {
            let c = rec.channels.iter().find(|c| c.name == enc).unwrap();
            assert_eq!(c.unit, "rpm");
            let (x, y) = (rec.channel(enc).unwrap(), rec.channel(shaft).unwrap());
            let (mx, sx) = mean_std(x);
            let (my, sy) = mean_std(y);
            eprintln!(
                "{enc}: mean {mx:.4} rpm, std {sx:.4} rpm; {shaft}: mean {my:.4} rpm, std {sy:.4} rpm"
            );
            // Sampled once a line interval or more: the mean of the held interval speeds
            // against the mean of the speed, within 0.1 % (the shaft's ripple within an
            // interval and the sampling of the held value).
            assert!((mx / my - 1.0).abs() < 1e-3, "{enc}: {mx} against {my}");
        }
    }

    /// A sensor costs nothing where it is not configured: without one the channels are
    /// the table's; with one, the table's channels are the same to the bit and the
    /// sensor's channel is appended.
    #[test]
    fn sensors_not_configured_cost_nothing() {
        let s = short("steady-600", 0.03);
        let plain = simulate(&super::bare(), &s, &mut |_| true).unwrap();
        let cfg = Config {
            sensors: vec![sensor("acc_ring", 45.0)],
            ..Config::default()
        };
        let with = simulate(&cfg, &s, &mut |_| true).unwrap();
        assert_eq!(with.channels.len(), plain.channels.len() + 1);
        assert_eq!(with.channels[..plain.channels.len()], plain.channels[..]);
        assert_eq!(with.data[..plain.data.len()], plain.data[..]);
        assert_eq!(with.channels.last().unwrap().name, "acc_ring");
        assert!(
            with.channel("acc_ring")
                .unwrap()
                .iter()
                .all(|v| v.is_finite())
        );
        assert!(plain.channels.iter().all(|c| c.unit != "mV"));
        // A chosen list records what it names, sensors among them, in its order; a
        // sensor it leaves out is not recorded.
        let mut chosen = short("steady-600", 0.03);
        chosen.output.channels = vec!["acc_ring".into(), "ring_acc_y".into()];
        let r = simulate(&cfg, &chosen, &mut |_| true).unwrap();
        let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["acc_ring", "ring_acc_y"]);
        assert_eq!(r.channel("acc_ring"), with.channel("acc_ring"));
        assert_eq!(r.channel("ring_acc_y"), with.channel("ring_acc_y"));
        chosen.output.channels = vec!["ring_acc_y".into()];
        let r = simulate(&cfg, &chosen, &mut |_| true).unwrap();
        let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["ring_acc_y"]);
        // A name that is neither the table's nor a sensor's: refused before the run, and
        // by the series that plans it.
        chosen.output.channels = vec!["ring_acc_y".into(), "acc_rign".into()];
        assert!(chosen.check().is_empty(), "a sensor's name may be listed");
        for e in [
            simulate(&cfg, &chosen, &mut |_| true).unwrap_err(),
            epicycle_system::series::Series::new(
                &chosen,
                &epicycle_params::ConfigSource::builtin(),
                &cfg,
            )
            .err()
            .unwrap(),
        ] {
            match e {
                SystemError::UnknownChannel {
                    index,
                    name,
                    sensors,
                    nearest,
                } => assert_eq!(
                    (index, name.as_str(), sensors.as_str(), nearest.as_deref()),
                    (1, "acc_rign", "acc_ring", Some("acc_ring"))
                ),
                other => panic!("{other:?}"),
            }
        }
    }

    #[global_allocator]
    static A: epicycle_testkit::alloc::CountingAlloc = epicycle_testkit::alloc::CountingAlloc;

    /// The recorder samples the sensors at every grid point: after the first sample, which
    /// sizes the snapshot's outputs, that allocates nothing.
    #[test]
    fn sampling_the_sensors_does_not_allocate() {
        use epicycle_planetary::{Outputs, PlanetaryModel};
        use epicycle_system::sensors::Sensors;
        use epicycle_system::system::Snapshot;
        let mut far = sensor("acc_far", 200.0);
        far.window = PathWindow::Exponential;
        far.planet_gains = vec![1.0, 0.9, 1.1];
        far.resonance_hz = Resonance(Some(25_000.0));
        far.high_pass_hz = HighPass(Some(0.5));
        let cfg = Config {
            sensors: vec![
                sensor("acc", 10.0),
                far,
                encoder("enc", EncoderShaft::Motor, Some(80e6)),
                transducer("i_sense", SensorKind::Current, 0.01, 0.02, Some(20e3)),
                transducer("t_sense", SensorKind::Torque, 0.0, 0.0, None),
            ],
            ..Config::default()
        };
        let gear = PlanetaryModel::from_config(&cfg.clone().checked().unwrap()).unwrap();
        let mut sensors = Sensors::new(&cfg, &gear, 1.0 / 102_400.0).unwrap();
        let mut snap = Snapshot {
            gear: Outputs::new(3),
            ..Default::default()
        };
        snap.gear.ring_mesh_force = vec![400.0, 410.0, 390.0];
        sensors.sample(&mut snap);
        let (sum, n) = epicycle_testkit::alloc::count_allocations(|| {
            let mut sum = 0.0;
            for i in 0..10_000 {
                snap.carrier_angle = 1e-3 * i as f64;
                snap.gear.ring_acceleration = (0.1, (1e-2 * i as f64).sin());
                snap.time = i as f64 / 102_400.0;
                snap.angles[0] = 125.0 * snap.time;
                snap.drive.i_abc[0] = (300.0 * snap.time).sin();
                snap.shaft_motor_sun = 50.0 + snap.time;
                sensors.sample(&mut snap);
                sum += snap.sensors.iter().sum::<f64>();
            }
            sum
        });
        assert!(sum.is_finite() && sum != 0.0);
        assert_eq!(n, 0, "allocations while sampling the sensors");
    }

    /// Rules that need the channel table or the solver step are the run's.
    #[test]
    fn a_sensor_may_not_take_a_channel_name_or_resonate_above_the_grid() {
        let s = short("steady-600", 0.01);
        let cfg = Config {
            sensors: vec![sensor("acc", 0.0), sensor("ring_acc_y", 0.0)],
            ..Config::default()
        };
        match simulate(&cfg, &s, &mut |_| true) {
            Err(SystemError::Sensor(e)) => assert_eq!(e.path, "sensors.1.name"),
            other => panic!("expected a sensor error, got {other:?}"),
        }
        // The run refuses `sensors`, naming `path`, for a frequency above the grid's
        // Nyquist frequency.
        let refused_above_nyquist = |sensors: Vec<Sensor>, path: &str| {
            let cfg = Config {
                sensors,
                ..Config::default()
            };
            match simulate(&cfg, &s, &mut |_| true) {
                Err(SystemError::Sensor(e)) => {
                    assert_eq!(e.path, path);
                    assert!(e.rule.contains("Nyquist"), "{}", e.rule);
                }
                other => panic!("{path}: expected a sensor error, got {other:?}"),
            }
        };
        let mut fast = sensor("acc", 0.0);
        fast.resonance_hz = Resonance(Some(60_000.0));
        refused_above_nyquist(vec![fast], "sensors.0.resonance_hz");
        // A DC-coupled transducer without resonance: the high-pass corner alone.
        let mut fast = sensor("acc", 0.0);
        fast.high_pass_hz = HighPass(Some(60_000.0));
        refused_above_nyquist(vec![fast], "sensors.0.high_pass_hz");
        // A bandwidth at or above the grid's Nyquist frequency (51.2 kHz at the default
        // step): refused by the run, naming the field.
        for (kind, f) in [
            (SensorKind::Current, 51_200.0),
            (SensorKind::Voltage, 80_000.0),
        ] {
            refused_above_nyquist(
                vec![
                    transducer("ok", SensorKind::Torque, 0.0, 0.0, Some(10e3)),
                    transducer("fast", kind, 0.0, 0.0, Some(f)),
                ],
                "sensors.1.bandwidth_hz",
            );
        }
        // One that is not positive: refused by the parameter checks the run makes, and
        // by the transducer itself where it is built without them.
        for f in [-10.0, 0.0, f64::NAN] {
            let cfg = Config {
                sensors: vec![
                    transducer("ok", SensorKind::Torque, 0.0, 0.0, Some(10e3)),
                    transducer("bad", SensorKind::Torque, 0.0, 0.0, Some(f)),
                ],
                ..Config::default()
            };
            let e = simulate(&cfg, &s, &mut |_| true).unwrap_err();
            assert!(e.to_string().contains("sensors.1.bandwidth_hz"), "{f}: {e}");
            let e = Transducer::new(&cfg.sensors[1], 1.0 / 102_400.0, "sensors.1").unwrap_err();
            assert_eq!(e.path, "sensors.1.bandwidth_hz", "{f}");
        }
        let mut bad = transducer("bad", SensorKind::Current, -1.0, 0.0, None);
        let e = Transducer::new(&bad, 1.0 / 102_400.0, "sensors.0").unwrap_err();
        assert_eq!(e.path, "sensors.0.gain_error");
        bad.gain_error = 0.0;
        bad.offset = f64::INFINITY;
        let e = Transducer::new(&bad, 1.0 / 102_400.0, "sensors.0").unwrap_err();
        assert_eq!(e.path, "sensors.0.offset");
    }

    /// A current, voltage or torque sensor of `kind` with the gain error `g`, the offset
    /// `o` and the bandwidth `f_c` [Hz] (none: ideal), on its kind's default phase, line
    /// voltage or shaft.
    fn transducer(name: &str, kind: SensorKind, g: f64, o: f64, f_c: Option<f64>) -> Sensor {
        Sensor {
            kind,
            angle_deg: None,
            gain_error: g,
            offset: o,
            bandwidth_hz: Bandwidth(f_c),
            ..sensor(name, 0.0)
        }
    }

    /// Amplitude and phase [rad] of the sine at `f` [Hz] in `y` (sampled every `h`,
    /// starting at t = 0 of the input sin(2 pi f t)), by projection on sin and cos over a
    /// whole number of periods.
    fn sine_fit(y: &[f64], f: f64, h: f64, from: usize) -> (f64, f64) {
        let (mut ss, mut sc) = (0.0, 0.0);
        for (j, v) in y.iter().enumerate().skip(from) {
            let (sn, cs) = (2.0 * PI * f * j as f64 * h).sin_cos();
            ss += v * sn;
            sc += v * cs;
        }
        let n = (y.len() - from) as f64;
        (2.0 * ss.hypot(sc) / n, sc.atan2(ss))
    }

    /// The bandwidth's first-order low-pass on the grid: unit gain at DC, 1 / sqrt 2 and
    /// -45 deg at f_c, the measured gain of sines through the stepped filter equal to its
    /// frequency response, which is the analog |H| = 1 / sqrt(1 + (f / f_c)^2) at the
    /// prewarped frequency f_c tan(pi f h) / tan(pi f_c h).
    #[test]
    fn the_bandwidth_is_a_first_order_lowpass() {
        let h = 1.0 / 102_400.0;
        for f_c in [2_000.0, 20_000.0] {
            let l = Lowpass::new(f_c, h);
            assert!((l.magnitude(0.0, h) - 1.0).abs() < 1e-14);
            assert!((l.magnitude(f_c, h) - 0.5f64.sqrt()).abs() < 1e-12);
            let mut worst = 0.0f64;
            for f in [
                100.0, 400.0, 1_000.0, 2_000.0, 5_000.0, 10_000.0, 20_000.0, 40_000.0,
            ] {
                let mut s = Lowpass::new(f_c, h);
                s.settle(0.0);
                // 0.1 s to settle (the time constant is 80 us at 2 kHz), then 1 s: a
                // whole number of periods of every integer frequency.
                let y: Vec<f64> = (0..112_640)
                    .map(|j| s.step((2.0 * PI * f * j as f64 * h).sin()))
                    .collect();
                let (amp, phase) = sine_fit(&y, f, h, 10_240);
                let discrete = l.magnitude(f, h);
                let warped = f_c * (PI * f * h).tan() / (PI * f_c * h).tan();
                let analog = lowpass_magnitude(f, f_c);
                eprintln!(
                    "low-pass f_c {f_c} Hz at {f} Hz: measured {amp:.6}, discrete {discrete:.6}, analog {analog:.6} ({:+.3} %), phase {:.3} deg",
                    100.0 * (amp / analog - 1.0),
                    phase.to_degrees()
                );
                assert!(
                    (amp / discrete - 1.0).abs() < 1e-9,
                    "{f}: {amp} against {discrete}"
                );
                assert!((discrete / lowpass_magnitude(warped, f_c) - 1.0).abs() < 1e-12);
                // The analog phase -atan(f / f_c) at the prewarped frequency.
                let expected = -(warped / f_c).atan();
                assert!(
                    (phase - expected).abs() < 1e-9,
                    "{f}: {phase} against {expected}"
                );
                if f <= 5_120.0 {
                    worst = worst.max((amp / analog - 1.0).abs());
                }
                if f == f_c {
                    assert!((amp - 0.5f64.sqrt()).abs() < 1e-9, "{amp}");
                    assert!((phase + PI / 4.0).abs() < 1e-9, "{phase}");
                }
            }
            eprintln!(
                "low-pass f_c {f_c} Hz: largest gain error against the analog one to 5.12 kHz {worst:.3e}"
            );
            assert!(worst < 0.01, "{worst}");
        }
        // Settled on a constant, it stays there.
        let mut c = Lowpass::new(20_000.0, h);
        c.settle(3.0);
        assert!((0..100).all(|_| (c.step(3.0) - 3.0).abs() < 1e-14));
    }

    /// Gain error and offset: y = (1 + g) x + o of the sample, to the bit, without and
    /// after the low-pass; an ideal transducer returns its input as it is.
    #[test]
    fn the_gain_error_and_offset_are_applied_exactly() {
        use epicycle_system::system::Snapshot;
        let mut snap = Snapshot::default();
        let (g, o) = (0.013, -0.25);
        let h = 1.0 / 102_400.0;
        let mut exact = Transducer::with(Measurand::PhaseCurrent(1), 0.0, 0.0, None);
        let mut off = Transducer::with(Measurand::PhaseCurrent(1), g, o, None);
        let mut filtered = Transducer::with(
            Measurand::ShaftCarrierLoad,
            g,
            o,
            Some(Lowpass::new(3e3, h)),
        );
        let mut reference = Lowpass::new(3e3, h);
        for j in 0..1000 {
            let x = 12.0 * (0.37 * j as f64).sin() - 1.0;
            snap.drive.i_abc = [f64::NAN, x, f64::NAN];
            snap.shaft_carrier_load = 3.0 * x;
            assert_eq!(exact.sample(&snap, j == 0).to_bits(), x.to_bits());
            assert_eq!(
                off.sample(&snap, j == 0).to_bits(),
                ((1.0 + g) * x + o).to_bits()
            );
            if j == 0 {
                reference.settle(3.0 * x);
            }
            let l = reference.step(3.0 * x);
            assert_eq!(
                filtered.sample(&snap, j == 0).to_bits(),
                ((1.0 + g) * l + o).to_bits()
            );
        }
        snap.drive.i_abc[1] = -0.0;
        assert_eq!(exact.sample(&snap, false).to_bits(), (-0.0f64).to_bits());
    }

    /// In a run: ideal current, voltage and torque sensors record the table's channels
    /// to the bit; with a gain error and an offset, the affine map of them (through the
    /// decimation filter, to rounding); with a bandwidth, the channel within the
    /// low-pass's attenuation of the signal; the table's channels untouched.
    #[test]
    fn current_voltage_and_torque_sensors_in_a_run_read_their_signals() {
        let s = short("steady-1200", 0.05);
        let plain = simulate(&super::bare(), &s, &mut |_| true).unwrap();
        let on = |mut t: Sensor, phase: Option<Phase>, shaft: Option<TorqueShaft>| {
            t.phase = phase;
            t.shaft = shaft.map(SensorShaft::Shaft);
            t
        };
        let cur = SensorKind::Current;
        let cfg = Config {
            sensors: vec![
                on(
                    transducer("cs_a", cur, 0.0, 0.0, None),
                    Some(Phase::A),
                    None,
                ),
                on(
                    transducer("cs_b", cur, 0.0, 0.0, None),
                    Some(Phase::B),
                    None,
                ),
                on(
                    transducer("cs_c", cur, 0.0, 0.0, None),
                    Some(Phase::C),
                    None,
                ),
                transducer("vs_ab", SensorKind::Voltage, 0.0, 0.0, None),
                transducer("ts_in", SensorKind::Torque, 0.0, 0.0, None),
                on(
                    transducer("ts_out", SensorKind::Torque, 0.0, 0.0, None),
                    None,
                    Some(TorqueShaft::CarrierLoad),
                ),
                transducer("cs_err", cur, 0.01, 0.05, None),
                on(
                    transducer("ts_err", SensorKind::Torque, -0.02, 0.3, None),
                    None,
                    Some(TorqueShaft::CarrierLoad),
                ),
                transducer("cs_bw", cur, 0.0, 0.0, Some(20e3)),
                transducer("ts_bw", SensorKind::Torque, 0.0, 0.0, Some(2e3)),
            ],
            ..Config::default()
        };
        let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
        assert_eq!(rec.channels.len(), plain.channels.len() + cfg.sensors.len());
        assert_eq!(rec.channels[..plain.channels.len()], plain.channels[..]);
        assert_eq!(rec.data[..plain.data.len()], plain.data[..]);
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        for (sensor, signal, unit) in [
            ("cs_a", "i_a", "A"),
            ("cs_b", "i_b", "A"),
            ("cs_c", "i_c", "A"),
            ("vs_ab", "v_ab", "V"),
            ("ts_in", "shaft_torque_motor_sun", "N m"),
            ("ts_out", "shaft_torque_carrier_load", "N m"),
        ] {
            let c = rec.channels.iter().find(|c| c.name == sensor).unwrap();
            assert_eq!(c.unit, unit);
            assert!(c.description.ends_with(", ideal"), "{}", c.description);
            let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
            assert!(x.len() > 600, "{}", x.len());
            assert_eq!(bits(x), bits(y), "{sensor} against {signal}");
        }
        for (sensor, signal, g, o) in [
            ("cs_err", "i_a", 0.01, 0.05),
            ("ts_err", "shaft_torque_carrier_load", -0.02, 0.3),
        ] {
            let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = x
                .iter()
                .zip(y)
                .map(|(x, y)| (x - ((1.0 + g) * y + o)).abs())
                .fold(0.0f64, f64::max);
            eprintln!(
                "{sensor}: largest deviation from (1 + g) {signal} + o {worst:.2e} (signal up to {scale:.3})"
            );
            assert!(worst < 1e-12 * scale.max(1.0), "{sensor}: {worst}");
        }
        let d = &rec
            .channels
            .iter()
            .find(|c| c.name == "cs_err")
            .unwrap()
            .description;
        assert_eq!(
            d,
            "current sensor on phase a, gain error 1 %, offset 0.05 A"
        );
        let d = &rec
            .channels
            .iter()
            .find(|c| c.name == "cs_bw")
            .unwrap()
            .description;
        assert_eq!(d, "current sensor on phase a, bandwidth 20 kHz");
        // With a bandwidth: the channel follows the signal within what the low-pass takes
        // from it (its content is at the supply frequency and the mesh's, well below f_c).
        for (sensor, signal) in [("cs_bw", "i_a"), ("ts_bw", "shaft_torque_motor_sun")] {
            let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
            let rms = |v: &mut dyn Iterator<Item = f64>| {
                let (s, n) = v.fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
                (s / n as f64).sqrt()
            };
            let diff = rms(&mut x.iter().zip(y).map(|(x, y)| x - y));
            let size = rms(&mut y.iter().copied());
            eprintln!("{sensor}: rms of the difference to {signal} {diff:.3e} of rms {size:.3}");
            assert!(
                diff > 0.0 && diff < 0.02 * size,
                "{sensor}: {diff} against {size}"
            );
        }
    }
}

mod memory {
    use epicycle_system::Scenario;
    use epicycle_system::run::recording_bytes;

    #[test]
    fn the_memory_estimate_counts_each_sensor_channel() {
        let s = Scenario::built_in("steady-1200").unwrap().unwrap();
        let plain = recording_bytes(&s, &super::bare());
        let cfg = epicycle_params::load_str(
            "[[sensors]]\nname = \"acc\"\nkind = \"accelerometer\"\nangle_deg = 90.0\n\n[[sensors]]\nname = \"ias\"\nkind = \"encoder\"\nshaft = \"motor\"\n",
            "sensors.toml",
        )
        .unwrap();
        let with = recording_bytes(&s, &cfg);
        // 2 s recorded at 12.8 kHz: 25 601 samples of 8 bytes, per sensor.
        let samples = ((s.duration_s - s.output.from_s) * s.output.sample_rate_hz).round() + 1.0;
        assert!(
            (with - plain - 2.0 * samples * 8.0).abs() < 16.0,
            "{plain} {with}"
        );
    }
}

/// The acquisition stage (`epicycle_system::acquisition`): group rates, noise, ADC, seeds.
mod acquisition {
    use super::short;
    use epicycle_params::{AcquisitionGroup, Config, Resonance, Sensor, SensorKind};
    use epicycle_system::{Recording, SystemError, simulate};

    fn acc(name: &str) -> Sensor {
        Sensor {
            angle_deg: Some(90.0),
            resonance_hz: Resonance(None),
            ..Sensor::new(name, SensorKind::Accelerometer)
        }
    }

    fn std(x: &[f64]) -> f64 {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
    }

    /// `steady-1200` over `duration` from t = 0 with the sensors `sensors`, seeds
    /// `seed` and `noise_seed`.
    fn run(
        sensors: Vec<Sensor>,
        groups: Vec<AcquisitionGroup>,
        duration: f64,
        seed: u64,
        noise_seed: Option<u64>,
    ) -> Result<Recording, SystemError> {
        let cfg = Config {
            sensors,
            acquisition: groups,
            ..Config::default()
        };
        assert!(cfg.check().is_empty(), "{:?}", cfg.check());
        let mut s = short("steady-1200", duration);
        s.seed = seed;
        s.noise_seed = noise_seed;
        simulate(&cfg, &s, &mut |_| true)
    }

    #[test]
    fn noise_adc_and_seeds_do_what_the_configuration_says() {
        let (sigma, density, bits) = (0.5, 0.01, 8);
        let sensors = |range: f64, clip: f64| {
            vec![
                acc("acc"),
                Sensor {
                    noise_rms: Some(sigma),
                    ..acc("acc_rms")
                },
                Sensor {
                    noise_density: Some(density),
                    ..acc("acc_density")
                },
                Sensor {
                    adc_range: Some(range),
                    adc_bits: bits,
                    ..acc("acc_adc")
                },
                Sensor {
                    adc_range: Some(clip),
                    adc_bits: bits,
                    ..acc("acc_clip")
                },
            ]
        };
        // The ranges from the deterministic channel of a first run: one 1.2 times its
        // largest value, one that clips.
        let first = run(sensors(1.0, 1.0), Vec::new(), 0.2, 7, None).unwrap();
        let ideal = first.channel("acc").unwrap().to_vec();
        let peak = ideal.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (range, clip) = (1.2 * peak, 0.7 * peak);
        let a = run(sensors(range, clip), Vec::new(), 0.2, 7, None).unwrap();
        let n = a.len() as f64;
        let fs = a.sample_rate_hz;
        assert_eq!(a.channel("acc").unwrap(), ideal.as_slice());

        // White noise of the configured level: std within 4.2 standard errors
        // (1 / sqrt(2 n) relative), mean and lag-one correlation within 4 / sqrt(n).
        let noise = |name: &str| -> Vec<f64> {
            a.channel(name)
                .unwrap()
                .iter()
                .zip(&ideal)
                .map(|(y, x)| y - x)
                .collect()
        };
        for (name, want) in [
            ("acc_rms", sigma),
            ("acc_density", density * (fs / 2.0).sqrt()),
        ] {
            let e = noise(name);
            let s = std(&e);
            let mean = e.iter().sum::<f64>() / n;
            let r1 = e.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n * s * s);
            eprintln!(
                "{name}: std {s:.4} (configured {want:.4}), mean {mean:.2e}, lag-1 correlation {r1:.3}, {n} samples"
            );
            assert!(
                (s / want - 1.0).abs() < 4.2 / (2.0 * n).sqrt(),
                "{s} {want}"
            );
            assert!(mean.abs() < 4.0 * want / n.sqrt(), "{mean}");
            assert!(r1.abs() < 4.0 / n.sqrt(), "{r1}");
            let reported = a.acquisition.iter().find(|x| x.sensor == name).unwrap();
            assert_eq!(reported.noise_rms, want);
        }

        // The ADC: every sample a whole number of steps, within half a step of the input,
        // as many levels as the input's codes span; the clipped samples counted.
        let step = 2.0 * range / 2f64.powi(bits as i32);
        let q = a.channel("acc_adc").unwrap();
        let mut levels: Vec<i64> = q.iter().map(|v| (v / step).round() as i64).collect();
        for (v, k) in q.iter().zip(&levels) {
            assert_eq!(*v, *k as f64 * step);
        }
        let worst = q
            .iter()
            .zip(&ideal)
            .fold(0.0f64, |m, (y, x)| m.max((y - x).abs()));
        assert!(worst <= 0.5 * step * (1.0 + 1e-12), "{worst} {step}");
        let mut expected: Vec<i64> = ideal.iter().map(|v| (v / step).round() as i64).collect();
        levels.sort_unstable();
        levels.dedup();
        expected.sort_unstable();
        expected.dedup();
        eprintln!(
            "ADC: {} distinct levels of {} codes (step {step:.4} mV, range +-{range:.3} mV), worst error {worst:.4} mV",
            levels.len(),
            1 << bits
        );
        assert_eq!(levels, expected);
        assert!(levels.len() <= 1 << bits);
        let report = |name: &str| {
            let r = a.acquisition.iter().find(|x| x.sensor == name).unwrap();
            r.adc.clone().unwrap()
        };
        assert_eq!(report("acc_adc").clipped_samples, 0);
        let cstep = 2.0 * clip / 2f64.powi(bits as i32);
        let top = 2f64.powi(bits as i32 - 1);
        let beyond = ideal
            .iter()
            .filter(|v| !(-top..=top - 1.0).contains(&(*v / cstep).round()))
            .count() as u64;
        let c = report("acc_clip");
        eprintln!(
            "ADC at +-{clip:.3} mV: {} samples clipped, the first at {:?} s",
            c.clipped_samples, c.first_clipped_s
        );
        assert!(beyond > 0);
        assert_eq!(c.clipped_samples, beyond);
        let cq = a.channel("acc_clip").unwrap();
        assert!(cq.iter().all(|v| *v >= -clip && *v < clip));

        // Seeds: the same seed gives the same recording to the bit; another noise seed
        // other noise over the same deterministic part.
        let b = run(sensors(range, clip), Vec::new(), 0.2, 7, None).unwrap();
        assert_eq!(a.data, b.data);
        let c = run(sensors(range, clip), Vec::new(), 0.2, 7, Some(8)).unwrap();
        for (k, ch) in a.channels.iter().enumerate() {
            let noisy = ch.name == "acc_rms" || ch.name == "acc_density";
            assert_eq!(a.data[k] == c.data[k], !noisy, "{}", ch.name);
        }
        let other = noise("acc_rms");
        let again: Vec<f64> = c
            .channel("acc_rms")
            .unwrap()
            .iter()
            .zip(&ideal)
            .map(|(y, x)| y - x)
            .collect();
        let r = other.iter().zip(&again).map(|(x, y)| x * y).sum::<f64>() / (n * sigma * sigma);
        eprintln!("noise of seeds 7 and 8: correlation {r:.3}");
        assert!(r.abs() < 4.0 / n.sqrt(), "{r}");
    }

    #[test]
    fn a_group_records_its_sensors_at_its_own_rate() {
        let groups = vec![AcquisitionGroup {
            name: "slow".into(),
            rate_hz: 6400.0,
        }];
        let enc = |name: &str| Sensor::new(name, SensorKind::Encoder);
        let in_slow = |s: Sensor| Sensor {
            group: Some("slow".into()),
            ..s
        };
        let rec = run(
            vec![
                acc("acc"),
                in_slow(acc("acc_slow")),
                enc("enc"),
                in_slow(enc("enc_slow")),
            ],
            groups.clone(),
            0.3,
            0,
            None,
        )
        .unwrap();
        assert!(rec.channel("acc_slow").is_none());
        let g = &rec.groups[0];
        assert_eq!((g.name.as_str(), g.sample_rate_hz), ("slow", 6400.0));
        assert_eq!(g.len(), rec.len().div_ceil(2));
        assert_eq!(g.start_s, rec.start_s);
        // The encoder's held reading sampled at every second instant.
        let (fast, slow) = (rec.channel("enc").unwrap(), g.channel("enc_slow").unwrap());
        for (j, v) in slow.iter().enumerate() {
            assert_eq!(*v, fast[2 * j]);
        }
        // In band, the group's channel is the record's: the amplitude at a few
        // frequencies of both over the same last 0.2 s, Hann-windowed in time (the sums
        // of one integral at two rates).
        let line = |x: &[f64], t0: f64, fs: f64, f: f64| {
            let (tb, span) = (t0 + (x.len() - 1) as f64 / fs, 0.2);
            let ta = tb - span;
            let (mut re, mut im) = (0.0, 0.0);
            for (i, v) in x.iter().enumerate() {
                let t = t0 + i as f64 / fs;
                if t < ta {
                    continue;
                }
                let w = (std::f64::consts::PI * (t - ta) / span).sin().powi(2);
                let p = std::f64::consts::TAU * f * t;
                re += v * w * p.cos() / fs;
                im += v * w * p.sin() / fs;
            }
            4.0 * (re * re + im * im).sqrt() / span
        };
        let slow_end = g.start_s + (g.len() - 1) as f64 / g.sample_rate_hz;
        let fast = rec.channel("acc").unwrap();
        let fast = &fast[..=((slow_end - rec.start_s) * rec.sample_rate_hz).round() as usize];
        for f in [285.0, 570.0, 1000.0, 2000.0] {
            let (a, b) = (
                line(fast, rec.start_s, rec.sample_rate_hz, f),
                line(
                    g.channel("acc_slow").unwrap(),
                    g.start_s,
                    g.sample_rate_hz,
                    f,
                ),
            );
            eprintln!("group at 6400 Hz: {f} Hz, {a:.5e} at 12.8 kHz, {b:.5e} in the group");
            assert!((a - b).abs() <= 1e-4 * a, "{f}: {a} {b}");
        }

        // A rate that is not the output rate over a whole number is refused before the run.
        let bad = vec![AcquisitionGroup {
            name: "slow".into(),
            rate_hz: 5000.0,
        }];
        match run(vec![in_slow(acc("acc_slow"))], bad, 0.3, 0, None) {
            Err(SystemError::Sensor(e)) => {
                assert_eq!(e.path, "acquisition.0.rate_hz");
            }
            other => panic!("{other:?}"),
        }
    }
}
