//! `simulate` of one run: the run directory and what may stand where it goes, the
//! summary and its warnings, interruption, the limits, the scenarios listed.

use crate::common::*;

#[test]
fn a_directory_or_file_that_is_no_run_is_never_replaced_without_force() {
    let dir = tmp_dir("keep");
    let mine = dir.join("thesis");
    std::fs::create_dir(&mine).unwrap();
    write(&mine, "chapter1.tex", "years of work");
    let stderr = failed(&simulate_short("steady-600", "0.02", &mine, &[]));
    assert!(
        flat(&stderr).contains("is a directory that is not an epicycle result"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("chapter1.tex")).unwrap(),
        "years of work"
    );
    let file = write(&dir, "notes.txt", "keep me");
    let stderr = failed(&simulate_short("steady-600", "0.02", &file, &[]));
    assert!(stderr.contains("is a file"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    assert_eq!(
        listing(&dir),
        ["notes.txt", "thesis"],
        "nothing hidden was left"
    );
    // An earlier run is replaced; with --force anything is.
    let run = dir.join("run");
    for _ in 0..2 {
        succeeded(&simulate_short("steady-600", "0.02", &run, &[]));
    }
    succeeded(&simulate_short("steady-600", "0.02", &mine, &["--force"]));
    assert!(mine.join("run.json").exists() && !mine.join("chapter1.tex").exists());
    assert_eq!(listing(&dir), ["notes.txt", "run", "thesis"]);
    // A place that cannot take the run is refused before anything is simulated.
    let stderr = failed(&simulate_short("steady-600", "30", &file.join("run"), &[]));
    assert!(
        stderr.contains("cannot write") && stderr.contains("notes.txt"),
        "{stderr}"
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
}

#[test]
fn a_scenario_name_that_is_no_plain_directory_name_is_refused() {
    let dir = tmp_dir("names");
    for name in ["", "/tmp/elsewhere", "../../x"] {
        let p = write(
            &dir,
            "s.toml",
            &format!("name = {name:?}\nduration_s = 0.02\n[speed]\npoints = [[0.0, 600.0]]\n"),
        );
        let out = epicycle(&["simulate", s(&p), "--no-figures"]);
        let stderr = stderr(&out);
        assert!(!out.status.success(), "{name:?}");
        assert!(
            flat(&stderr).contains("invalid value for `name`: the name")
                && flat(&stderr).contains("is not a plain directory name"),
            "{name:?}: {stderr}"
        );
    }
    assert_eq!(listing(&dir), ["s.toml"]);
}

#[test]
fn leftovers_of_dead_processes_are_removed_and_a_live_writer_is_not_disturbed() {
    let dir = tmp_dir("stale");
    let out = dir.join("x");
    // No process has an id this large (above the kernel's pid_max).
    let dead = u32::MAX - 1;
    for kind in ["partial", "old"] {
        std::fs::create_dir(dir.join(format!(".x.{kind}-{dead}"))).unwrap();
    }
    succeeded(&simulate_short("steady-600", "0.02", &out, &[]));
    if std::path::Path::new("/proc").is_dir() {
        assert_eq!(listing(&dir), ["x"]);
    }
    // A lock held by a live process (this test's) refuses a second writer.
    write(&dir, ".x.lock", &std::process::id().to_string());
    let stderr = failed(&simulate_short("steady-600", "0.02", &out, &[]));
    assert!(
        stderr.contains(&format!("being written by process {}", std::process::id())),
        "{stderr}"
    );
}

#[cfg(unix)]
#[test]
fn sigterm_stops_a_run_like_ctrl_c_and_leaves_nothing() {
    let dir = tmp_dir("term");
    let out = dir.join("long");
    let child = command()
        .args([
            "simulate",
            "steady-600",
            "--duration",
            "60",
            "--no-figures",
            "--out",
        ])
        .arg(&out)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let stderr = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("interrupted") && stderr.contains("no run directory was written"),
        "{stderr}"
    );
    assert!(listing(&dir).is_empty(), "{:?}", listing(&dir));
}

#[test]
fn inputs_that_would_take_gigabytes_are_refused_before_the_run() {
    let dir = tmp_dir("big");
    let out = dir.join("x");
    // A million seconds would hold 3.8 TB of samples.
    let o = simulate_npz("steady-600", &out, &["--duration", "1e6"]);
    let stderr = flat(&self::stderr(&o));
    assert!(!o.status.success());
    assert!(
        stderr.contains("the recordings would take") && stderr.contains("above the limit"),
        "{stderr}"
    );
    // The limit is the user's to set.
    let max_memory = |size: &str| {
        simulate_npz(
            "steady-600",
            &out,
            &["--duration", "0.5", "--max-memory", size],
        )
    };
    assert!(!max_memory("1M").status.success());
    assert!(self::stderr(&max_memory("1X")).contains("is not a size"));
    // One sample per second would need a 29-million-tap anti-alias filter.
    let p = series_file(
        &dir,
        2.0,
        "",
        "[output]\nsample_rate_hz = 1.0\nfrom_s = 0.0\n",
    );
    let stderr = flat(&self::stderr(&simulate_npz(&p, &out, &[])));
    assert!(
        stderr.contains("invalid value for `output.sample_rate_hz`"),
        "{stderr}"
    );
    assert_eq!(listing(&dir), ["series.toml"]);
}

#[test]
fn implausible_runs_say_so_in_the_summary_and_run_json() {
    let dir = tmp_dir("warnings");
    // A brake of 1e6 N m: the drive cannot hold its current.
    let brake = "[load]\ntorque = { points = [[0.0, 1e6]] }\n[output]\nfrom_s = 0.0\n";
    let p = series_file(&dir, 0.3, "", brake);
    let out = dir.join("brake");
    let text = succeeded(&simulate_npz(&p, &out, &[]));
    assert!(text.contains("warning: the phase current reaches"));
    let meta = read_json(&out.join("run.json"));
    let warned = |what: &str| {
        meta["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains(what))
    };
    assert!(
        warned("current limit") && warned("start state"),
        "{}",
        meta["warnings"]
    );
    // A recording of one sample.
    let one = dir.join("one");
    let o = simulate_npz(
        "steady-600",
        &one,
        &["--duration", "0.1", "--from", "0.09999"],
    );
    let text = succeeded(&o);
    assert!(
        !text.contains("NaN") && text.contains("motor not recorded"),
        "{text}"
    );
    let meta = read_json(&one.join("run.json"));
    assert_eq!(meta["samples"], 1);
    // What the run does not know says so: never NaN or null.
    let summary = meta["summary"].to_string();
    assert!(
        !summary.contains("null") && summary.contains("\"not recorded\""),
        "{summary}"
    );
    assert!(
        meta["warnings"][0]
            .as_str()
            .unwrap()
            .contains("1 sample(s)"),
        "{meta}"
    );
    // A plausible run has none.
    let ok = dir.join("ok");
    let o = simulate_short("steady-600", "0.3", &ok, &[]);
    assert!(o.status.success());
    let meta = read_json(&ok.join("run.json"));
    assert_eq!(meta["warnings"], serde_json::json!([]));
}

#[test]
fn a_summary_over_a_ramp_gives_no_slip_or_mesh_frequency() {
    let dir = tmp_dir("ramp");
    let out = dir.join("ss");
    let text = succeeded(&simulate_short("start-stop", "1", &out, &[]));
    assert!(
        text.contains("the reference changes") && text.contains("slip not steady"),
        "{text}"
    );
    let meta = read_json(&out.join("run.json"));
    assert_eq!(meta["summary"]["reference_changing"], true);
    assert_eq!(meta["summary"]["mesh_hz"], "not steady");
}

#[test]
fn short_steady_run_writes_a_complete_run_directory() {
    let base = tmp_dir("simulate");
    let dir = base.join("steady");
    let v = json(&epicycle_out(
        "simulate steady-600 --duration 0.6 --json",
        &dir,
    ));
    assert_eq!(v["scenario"], "steady-600");
    let speed = v["summary"]["motor_speed_rpm"].as_f64().unwrap();
    assert!((speed - 600.0).abs() < 0.5, "{speed}");
    let fm = v["summary"]["mesh_hz"].as_f64().unwrap();
    assert!((fm - 142.48).abs() < 0.2, "{fm}");
    for f in [
        "signals.csv",
        "signals.npz",
        "signals.mat",
        "run.json",
        "current_spectrum.png",
        "vibration_spectrum.svg",
        "speed.png",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let meta = read_json(&dir.join("run.json"));
    assert_eq!(meta["scenario"]["name"], "steady-600");
    assert!(meta["real_time_factor"].as_f64().unwrap() > 0.0);
    assert_eq!(meta["parameters"]["gear"]["sun"]["teeth"], 17);
    // numpy and scipy read the files, when they are installed.
    let py = "import sys, numpy, scipy.io\nd = numpy.load(sys.argv[1] + '/signals.npz')\nm = scipy.io.loadmat(sys.argv[1] + '/signals.mat')\nassert d['i_a'].shape[0] == m['i_a'].shape[0] > 1000\nassert abs(d['time_s'][1] - d['time_s'][0] - 1/12800) < 1e-12\nprint('ok')";
    if epicycle_testkit::python::numpy_and_scipy("the Python read-back of the run") {
        epicycle_testkit::python::python3(py, &[s(&dir)]);
    }
}

#[test]
fn bad_scenario_file_names_the_field_and_writes_nothing() {
    let bad = "name = \"bad\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[output]\nsample_rate_hz = -5.0\n";
    let (dir, file) = dir_with("simulate-bad", "bad.toml", bad);
    let run = dir.join("run");
    let err = failed(&epicycle(&["simulate", s(&file), "--out", s(&run)]));
    assert!(err.contains("output.sample_rate_hz"), "{err}");
    assert!(!run.exists());
    // A duration shorter than the scenario's recording start names the field and the option.
    let err = failed(&epicycle(&[
        "simulate",
        "steady-600",
        "--duration",
        "0.3",
        "--out",
        s(&run),
    ]));
    assert!(
        err.contains("output.from_s") && err.contains("--from"),
        "{err}"
    );
    assert!(!run.exists());
    let err = failed(&epicycle(&["simulate", "no-such-scenario"]));
    assert!(err.contains("steady-1200"));
}

#[test]
fn scenarios_are_listed() {
    let v = json(&epicycle(&["scenarios", "--json"]));
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    for n in [
        "steady-600",
        "steady-900",
        "steady-1200",
        "steady-1500",
        "start-stop",
        "frequency-surge",
        "frequency-drop",
        "load-drop",
        "switch-open",
        "arm-open",
    ] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    // --show with --json is the scenario as JSON, defaults filled in.
    let v = json(&epicycle(&["scenarios", "--show", "switch-open", "--json"]));
    assert_eq!(v["name"], "switch-open");
    assert_eq!(v["faults"][0]["switch"], "a-lower");
    assert_eq!(v["output"]["sample_rate_hz"], 12_800.0);
}
