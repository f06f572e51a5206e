//! How much a reader may allocate. A compressed MAT element or npz member can inflate to
//! thousands of times its size on disk; each reader checks the sizes a file declares (and
//! the file's own size) against this limit before it allocates, and reads no more than
//! declared, so a small damaged or hostile file is a typed error ([`IoError::TooLarge`]),
//! not an abort.
//!
//! The limit is, in order: the one set for the calling thread ([`with_max_bytes`]), the
//! one set for the process ([`set_max_bytes`]), `EPICYCLE_MAX_MEMORY`, half of the
//! machine's memory, or none where that is unknown.
//!
//! A computation on what was read (the analysis of a signal) holds several arrays of the
//! record's length at once: it estimates its peak before it allocates and refuses with
//! [`OverLimit`] ([`check_peak`]), so that the limit bounds the peak, not only the file.

use crate::error::{IoError, Result};
use std::cell::Cell;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

/// 0: not set.
static PROCESS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    static THREAD: Cell<u64> = const { Cell::new(0) };
}

/// A size in bytes: a number with an optional `K`, `M`, `G` or `T` (powers of 1024; a
/// trailing `B` or `iB` is allowed), e.g. `4G`, `512M`, `1000000`.
pub fn parse_size(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim().to_ascii_uppercase();
    let t = t.trim_end_matches("IB").trim_end_matches('B');
    let (num, scale) = match t.chars().last() {
        Some('K') => (&t[..t.len() - 1], 1024f64),
        Some('M') => (&t[..t.len() - 1], 1024f64.powi(2)),
        Some('G') => (&t[..t.len() - 1], 1024f64.powi(3)),
        Some('T') => (&t[..t.len() - 1], 1024f64.powi(4)),
        _ => (t, 1.0),
    };
    match num.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 1.0 && v * scale < u64::MAX as f64 => Ok((v * scale) as u64),
        _ => Err(format!(
            "`{s}` is not a size: give bytes or a number with K, M, G or T, e.g. 4G"
        )),
    }
}

/// The limit without a setting: `EPICYCLE_MAX_MEMORY` (an error if it is not a size),
/// else half of the machine's memory (`/proc/meminfo`), else none (`u64::MAX`).
pub fn default_max_bytes() -> std::result::Result<u64, String> {
    if let Ok(v) = std::env::var("EPICYCLE_MAX_MEMORY") {
        return parse_size(&v).map_err(|e| format!("EPICYCLE_MAX_MEMORY: {e}"));
    }
    let total_kib = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        m.lines()
            .find_map(|l| l.strip_prefix("MemTotal:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
    });
    Ok(total_kib.map_or(u64::MAX, |k| k.saturating_mul(1024) / 2))
}

/// Set the limit of the process \[bytes\].
pub fn set_max_bytes(bytes: u64) {
    PROCESS.store(bytes.max(1), Ordering::SeqCst);
}

/// The limit in force on this thread \[bytes\].
pub fn max_bytes() -> u64 {
    let t = THREAD.with(Cell::get);
    if t > 0 {
        return t;
    }
    match PROCESS.load(Ordering::SeqCst) {
        0 => {
            let d = default_max_bytes().unwrap_or(u64::MAX);
            // Racing first calls compute the same value.
            PROCESS.store(d, Ordering::SeqCst);
            d
        }
        p => p,
    }
}

/// Run `f` with the limit `bytes` on this thread (tests, and callers with a budget of
/// their own).
pub fn with_max_bytes<R>(bytes: u64, f: impl FnOnce() -> R) -> R {
    let before = THREAD.with(|t| t.replace(bytes.max(1)));
    let r = f();
    THREAD.with(|t| t.set(before));
    r
}

/// A computation whose estimated peak memory is above the limit.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{what} would need about {:.1} MB at its peak, above the memory limit of {:.1} MB (set EPICYCLE_MAX_MEMORY, or --max-memory, to allow more)", *bytes as f64 / 1e6, *limit as f64 / 1e6)]
pub struct OverLimit {
    /// What would be computed.
    pub what: String,
    /// Its estimated peak \[bytes\].
    pub bytes: u64,
    /// The limit \[bytes\].
    pub limit: u64,
}

/// `bytes` at the peak of `what` fit the limit in force, or [`OverLimit`].
pub fn check_peak(what: &str, bytes: u64) -> std::result::Result<(), OverLimit> {
    let limit = max_bytes();
    if bytes > limit {
        return Err(OverLimit {
            what: what.to_string(),
            bytes,
            limit,
        });
    }
    Ok(())
}

/// `bytes` of `what` in `path` fit the limit, or a typed error.
pub(crate) fn check(path: &Path, what: &str, bytes: u64) -> Result<()> {
    let limit = max_bytes();
    if bytes > limit {
        return Err(IoError::TooLarge {
            path: path.to_path_buf(),
            what: what.to_string(),
            bytes,
            limit,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_their_units() {
        assert_eq!(parse_size("4G"), Ok(4 << 30));
        assert_eq!(parse_size("512MiB"), Ok(512 << 20));
        assert_eq!(parse_size(" 1.5k "), Ok(1536));
        assert_eq!(parse_size("1000"), Ok(1000));
        for bad in ["", "x", "-1G", "0", "1Q", "nanG"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_thread_limit_applies_inside_its_scope_only() {
        let outside = max_bytes();
        with_max_bytes(1000, || {
            assert_eq!(max_bytes(), 1000);
            assert!(check(Path::new("f"), "x", 1001).is_err());
            assert!(check(Path::new("f"), "x", 1000).is_ok());
        });
        assert_eq!(max_bytes(), outside);
    }

    #[test]
    fn a_peak_above_the_limit_names_both() {
        let e = with_max_bytes(2_000_000, || check_peak("the analysis", 3_500_000)).unwrap_err();
        assert_eq!((e.bytes, e.limit), (3_500_000, 2_000_000));
        let m = e.to_string();
        assert!(
            m.contains("the analysis would need about 3.5 MB") && m.contains("2.0 MB"),
            "{m}"
        );
        assert!(with_max_bytes(2_000_000, || check_peak("x", 2_000_000)).is_ok());
    }
}
