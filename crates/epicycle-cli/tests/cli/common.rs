//! What the tests of every command share: running the binary, reading what it printed and
//! wrote, and the checks most tests make of it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub use epicycle_testkit::files::{TestDir, listing, png_size, read_json};
pub use epicycle_testkit::text::flat;

/// The binary under test, not yet run.
pub fn command() -> Command {
    Command::new(env!("CARGO_BIN_EXE_epicycle"))
}

/// `epicycle ARGS` in a working directory of its own: a command's default output
/// (`runs/...`) never lands in the checkout, and two tests never share it.
pub fn epicycle(args: &[&str]) -> Output {
    epicycle_env(args, &[])
}

/// `epicycle WORDS --out OUT`: the command line `words` split at its spaces, then the
/// output folder.
pub fn epicycle_out(words: &str, out: &Path) -> Output {
    let mut args: Vec<&str> = words.split(' ').collect();
    args.extend(["--out", s(out)]);
    epicycle(&args)
}

/// [`epicycle`] with the environment variables `env` set.
pub fn epicycle_env(args: &[&str], env: &[(&str, &str)]) -> Output {
    let cwd = tempfile::tempdir().expect("a temporary directory");
    command()
        .args(args)
        .envs(env.iter().copied())
        .current_dir(cwd.path())
        .output()
        .expect("run epicycle")
}

/// A fresh directory of its own for one test, removed when it goes out of scope.
pub fn tmp_dir(name: &str) -> TestDir {
    TestDir::new(&format!("epicycle-cli-{name}-"))
}

/// A path as the `&str` an argument list takes.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// What the command wrote on standard error.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts that the command succeeded (naming its standard error if not); its standard
/// output.
#[track_caller]
pub fn succeeded(out: &Output) -> String {
    assert!(out.status.success(), "{}", stderr(out));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Asserts that the command failed; its standard error.
#[track_caller]
pub fn failed(out: &Output) -> String {
    assert!(
        !out.status.success(),
        "succeeded: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    stderr(out)
}

/// `epicycle ARGS` refused, without a panic; its standard error.
#[track_caller]
pub fn refused(args: &[&str]) -> String {
    let out = epicycle(args);
    let err = stderr(&out);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// The JSON the command printed; asserts that it succeeded.
#[track_caller]
pub fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status,
        stderr(out)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

/// `epicycle analyze FILE ARGS --json`: the summary.
#[track_caller]
pub fn analyze(file: &Path, args: &[&str]) -> serde_json::Value {
    let mut all = vec!["analyze", s(file)];
    all.extend_from_slice(args);
    all.push("--json");
    json(&epicycle(&all))
}

/// `epicycle simulate SCENARIO --no-figures --format npz --out OUT` and `extra`.
pub fn simulate_npz(scenario: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        "simulate",
        scenario,
        "--no-figures",
        "--format",
        "npz",
        "--out",
        s(out),
    ];
    args.extend_from_slice(extra);
    epicycle(&args)
}

/// A run of `scenario` of `duration` seconds recorded from 0 into `out` as npz, with
/// `extra`.
pub fn simulate_short(scenario: &str, duration: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["--duration", duration, "--from", "0"];
    args.extend_from_slice(extra);
    simulate_npz(scenario, out, &args)
}

/// A run of `steady-1200` of `duration` seconds (its own recording start) into `run`,
/// npz without figures, with `extra`; asserts that it succeeded; its `signals.npz`.
#[track_caller]
pub fn simulated_1200(run: &Path, duration: &str, extra: &[&str]) -> PathBuf {
    let mut args = vec!["--duration", duration];
    args.extend_from_slice(extra);
    succeeded(&simulate_npz("steady-1200", run, &args));
    run.join("signals.npz")
}

/// The figure files listed under `key` of a summary: each exists and is not trivially
/// small; returns their file names.
pub fn figure_files(v: &serde_json::Value, key: &str) -> Vec<String> {
    v[key]
        .as_array()
        .unwrap_or_else(|| panic!("no `{key}` in {v}"))
        .iter()
        .map(|f| {
            let p = PathBuf::from(f.as_str().unwrap());
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1_000,
                "{}",
                p.display()
            );
            p.file_name().unwrap().to_string_lossy().into_owned()
        })
        .collect()
}

/// Asserts that every text of `texts` is in `haystack`.
#[track_caller]
pub fn assert_contains_all(haystack: &str, texts: &[&str]) {
    for t in texts {
        assert!(haystack.contains(t), "`{t}` not in:\n{haystack}");
    }
}

/// Write `text` to `dir/name`; its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Write `dir/series.toml`: a 600 rpm scenario of `duration` seconds with `top` before
/// its tables and `tables` after them; its path.
pub fn series_file(dir: &Path, duration: f64, top: &str, tables: &str) -> String {
    let text = format!(
        "name = \"series\"\nduration_s = {duration}\n{top}[speed]\npoints = [[0.0, 600.0]]\n{tables}"
    );
    s(&write(dir, "series.toml", &text)).to_string()
}

/// A fresh directory for one test ([`tmp_dir`]) holding the [`series_file`] of
/// `duration` seconds and `tables`; both.
pub fn series_dir(name: &str, duration: f64, tables: &str) -> (TestDir, String) {
    let dir = tmp_dir(name);
    let file = series_file(&dir, duration, "", tables);
    (dir, file)
}

/// A fresh directory for one test ([`tmp_dir`]) holding the file `file` of `text`; both.
pub fn dir_with(name: &str, file: &str, text: &str) -> (TestDir, PathBuf) {
    let dir = tmp_dir(name);
    let p = write(&dir, file, text);
    (dir, p)
}

/// The element of the array `list` whose `name` is `name`.
#[track_caller]
pub fn named<'a>(list: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    list.as_array()
        .unwrap()
        .iter()
        .find(|m| m["name"] == name)
        .unwrap_or_else(|| panic!("no {name}"))
}

/// Asserts that the figure `stem` in `dir` is a PNG of `size` pixels and an SVG holding
/// every text of `texts`; the SVG's text.
#[track_caller]
pub fn assert_figure(dir: &Path, stem: &str, size: (u32, u32), texts: &[&str]) -> String {
    assert_eq!(png_size(&dir.join(format!("{stem}.png"))), size);
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    assert_contains_all(&svg, texts);
    svg
}
