//! What every command does with its output: a closed pipe, a full disk, the folders it
//! may replace, a request that would write nothing.

use crate::common::*;
use std::process::Stdio;

/// The commands' output into a pipe closed before the first line: a quiet end with
/// status 0, no panic (Rust's `println!` panics with "failed printing to stdout").
#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    for args in [
        &["scenarios", "--channels"][..],
        &["params"],
        &["stiffness", "--json"],
    ] {
        let cwd = tempfile::tempdir().expect("a temporary directory");
        let mut child = command()
            .args(args)
            .current_dir(cwd.path())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("run epicycle");
        drop(child.stdout.take());
        let out = child.wait_with_output().expect("wait for epicycle");
        let stderr = stderr(&out);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    }
}

/// A full disk behind standard output is an error naming it.
#[test]
fn a_full_disk_is_an_error_naming_standard_output() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("no /dev/full on this system: nothing to test");
        return;
    };
    let out = command()
        .args(["params"])
        .stdout(full)
        .output()
        .expect("run epicycle");
    let stderr = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("cannot write to standard output") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

/// Asserts that `epicycle ARGS` failed with status 1; its standard error as one line.
#[track_caller]
fn error_1(args: &[&str]) -> String {
    let out = epicycle(args);
    let stderr = flat(&stderr(&out));
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    stderr
}

/// `stiffness`, `modes` and `analyze --out` follow the output policy of `simulate`:
/// a folder of the user's, or an epicycle result of another kind (a run directory),
/// is left as it was unless `--force`; their own earlier folder is replaced whole.
#[test]
fn study_folders_replace_only_their_own_earlier_folder() {
    let dir = tmp_dir("study-out");
    let mine = dir.join("mine");
    std::fs::create_dir(&mine).unwrap();
    for name in ["stiffness.csv", "modes.csv", "campbell.csv", "spectrum.png"] {
        write(&mine, name, "the user's own");
    }
    let run = dir.join("run");
    std::fs::create_dir(&run).unwrap();
    write(&run, "run.json", "{}");
    write(&run, "spectrum.png", "the run's own");
    let rows: String = (0..2048)
        .map(|i| format!("{},{}\n", i as f64 / 2048.0, (0.3 * i as f64).sin()))
        .collect();
    let csv = write(&dir, "x.csv", &format!("time_s,x\n{rows}"));
    let commands = |out: &str| -> Vec<Vec<String>> {
        vec![
            vec!["stiffness".into(), "--out".into(), out.into()],
            vec!["modes".into(), "--out".into(), out.into()],
            vec!["analyze".into(), s(&csv).into(), "--out".into(), out.into()],
        ]
    };
    for target in [&mine, &run] {
        for args in commands(s(target)) {
            let argv: Vec<&str> = args.iter().map(String::as_str).collect();
            let stderr = error_1(&argv);
            assert!(stderr.contains("nothing was written"), "{args:?}: {stderr}");
        }
    }
    for name in ["stiffness.csv", "modes.csv", "campbell.csv", "spectrum.png"] {
        assert_eq!(
            std::fs::read_to_string(mine.join(name)).unwrap(),
            "the user's own"
        );
    }
    assert_eq!(
        std::fs::read_to_string(run.join("spectrum.png")).unwrap(),
        "the run's own"
    );
    // Each study into a folder of its own, twice: the second replaces the first.
    for (k, args) in commands("").into_iter().enumerate() {
        let out_dir = dir.join(format!("study{k}"));
        let mut args = args;
        *args.last_mut().unwrap() = s(&out_dir).to_string();
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        for _ in 0..2 {
            let out = epicycle(&argv);
            let stderr = stderr(&out);
            assert!(out.status.success(), "{args:?}: {stderr}");
        }
        assert!(out_dir.join("epicycle-study.json").is_file());
    }
    // With --force the user's folder is replaced.
    let out = epicycle(&["stiffness", "--out", s(&mine), "--force"]);
    assert!(out.status.success());
    assert!(!mine.join("modes.csv").exists());
}

/// Options that would write nothing, or a parameter file that is not there, are
/// errors, not silently ignored.
#[test]
fn a_request_that_would_write_nothing_or_a_missing_file_is_an_error() {
    let (dir, csv) = dir_with(
        "nothing",
        "x.csv",
        "time_s,x\n0,1\n0.001,2\n0.002,3\n0.003,4\n",
    );
    let out = dir.join("run");
    let missing = dir.join("no-such-params.toml");
    let no_format = ["--duration", "0.02", "--from", "0", "--format", ""];
    for (args, needle) in [
        (
            [
                &["simulate", "steady-600"][..],
                &no_format,
                &["--out", s(&out)],
            ]
            .concat(),
            "no signal format",
        ),
        (
            vec!["analyze", s(&csv), "--config", s(&missing)],
            "no-such-params.toml",
        ),
        (
            vec![
                "drive",
                "--fault",
                "a-lower@100",
                "--duration",
                "0.3",
                "--out",
                s(&out),
            ],
            "at or after the end",
        ),
    ] {
        let stderr = error_1(&args);
        assert!(stderr.contains(needle), "{stderr}");
        assert!(!out.exists());
    }
}
