//! The cross-checks against numpy and scipy: the files written are read where users read
//! them. Where `python3` with both is not installed the check is skipped with a note.

use std::process::{Command, Output};

/// Whether `python3` imports numpy and scipy.io; prints a note naming `what` (the check
/// that is skipped) when it does not.
pub fn numpy_and_scipy(what: &str) -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import numpy, scipy.io"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("note: python3 with numpy and scipy not available: {what} was not checked");
    }
    ok
}

/// `python3 -c SCRIPT ARGS`, asserted to succeed (its standard error in the message); its
/// output.
#[track_caller]
pub fn python3(script: &str, args: &[&str]) -> Output {
    let out = Command::new("python3")
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .expect("run python3");
    assert!(
        out.status.success(),
        "python3: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}
