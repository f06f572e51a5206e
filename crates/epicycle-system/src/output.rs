//! Output locations: the rules that keep a run from deleting what it did not make.
//!
//! - A destination may be replaced only if it is absent, an empty directory, or a run or
//!   series directory that epicycle wrote (it holds `run.json`, `series.json` or, for a
//!   series under way, `epicycle-series.json`);
//!   anything else (a file, a directory of the user's) is refused unless forced.
//! - Results are built under a temporary name beside the destination,
//!   `.<name>.partial-<pid>`, and renamed into place when complete; an older result moves
//!   aside to `.<name>.old-<pid>` for the moment of the swap. Temporary directories left
//!   by processes that are no longer alive (killed, powered off) are removed by the next
//!   run into the same place.
//! - One writer at a time: `.<name>.lock` beside the destination holds the writer's
//!   process id while it runs; a second run into the same place is refused, a lock of a
//!   dead process is taken over.
//! - The destination's folder is checked for writing before any simulation starts.
//! - What must survive a power loss (a series' runs before their manifest line) is flushed
//!   to disk: [`sync_tree`], [`sync_dir`].

use crate::SystemError;
use std::path::{Path, PathBuf};

/// The folder a destination is in (`.` for a bare name).
pub fn parent_of(dest: &Path) -> &Path {
    dest.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

fn name_of(dest: &Path) -> String {
    dest.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into())
}

/// `.<name>.<kind>-<pid>` beside `dest`, for this process.
pub fn beside(dest: &Path, kind: &str) -> PathBuf {
    parent_of(dest).join(format!(".{}.{kind}-{}", name_of(dest), std::process::id()))
}

/// `kind` with a number of its own in this process (`lock3`), for temporary files that
/// threads of one process may make at the same time.
pub fn unique(kind: &str) -> String {
    static NEXT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    format!("{kind}{n}")
}

/// Whether `dir` is a run or series directory written by epicycle (a series under way
/// holds its definition file, [`crate::series::DEFINITION_FILE`]).
pub fn is_epicycle_output(dir: &Path) -> bool {
    dir.join("run.json").is_file()
        || dir.join("series.json").is_file()
        || dir.join(crate::series::DEFINITION_FILE).is_file()
}

/// May `dest` be replaced by a new result? Absent, an empty directory or an epicycle
/// output: yes; anything else only with `force`.
pub fn check_replaceable(dest: &Path, force: bool) -> Result<(), SystemError> {
    let Ok(meta) = std::fs::symlink_metadata(dest) else {
        return Ok(());
    };
    if force {
        return Ok(());
    }
    let what = if meta.is_dir() {
        let empty = std::fs::read_dir(dest).is_ok_and(|mut d| d.next().is_none());
        if empty || is_epicycle_output(dest) {
            return Ok(());
        }
        "a directory that is not an epicycle run (no run.json, series.json or epicycle-series.json in it)"
    } else {
        "a file"
    };
    Err(SystemError::OutputExists {
        path: dest.display().to_string(),
        what: what.into(),
    })
}

/// Whether the process `pid` is alive. Where that cannot be told (no `/proc`), it is
/// taken to be, so nothing of it is removed.
pub fn alive(pid: u32) -> bool {
    let proc = Path::new("/proc");
    !proc.is_dir() || proc.join(pid.to_string()).exists()
}

/// Remove the temporary directories beside `dest` that processes no longer alive left
/// (`.<name>.partial-<pid>`, `.<name>.old-<pid>`); returns what was removed.
pub fn clean_stale(dest: &Path) -> Vec<PathBuf> {
    let name = name_of(dest);
    let mut removed = Vec::new();
    let Ok(entries) = std::fs::read_dir(parent_of(dest)) else {
        return removed;
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let pid = ["partial", "old"].iter().find_map(|kind| {
            file.strip_prefix(&format!(".{name}.{kind}-"))?
                .parse::<u32>()
                .ok()
        });
        let path = e.path();
        if let Some(pid) = pid
            && pid != std::process::id()
            && !alive(pid)
            && (std::fs::remove_dir_all(&path).is_ok() || std::fs::remove_file(&path).is_ok())
        {
            removed.push(path);
        }
    }
    removed
}

/// Held while a result is written to a destination; removes its lock file when dropped.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Take the lock of `dest` (creating its folder). Refused while another live process
/// holds it.
pub fn lock(dest: &Path) -> Result<OutputLock, SystemError> {
    let parent = parent_of(dest);
    std::fs::create_dir_all(parent).map_err(|e| SystemError::output(parent, e))?;
    let path = parent.join(format!(".{}.lock", name_of(dest)));
    // The process id is written to a file of this process's own and linked into place
    // (atomic, and refused when the lock exists), so a lock is never seen half-written.
    let mine = beside(dest, &unique("lock"));
    std::fs::write(&mine, std::process::id().to_string())
        .map_err(|e| SystemError::output(&mine, e))?;
    let taken = (|| {
        for _ in 0..2 {
            match std::fs::hard_link(&mine, &path) {
                Ok(()) => return Ok(OutputLock { path: path.clone() }),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match holder {
                        Some(pid) if alive(pid) => {
                            return Err(SystemError::OutputBusy {
                                path: dest.display().to_string(),
                                pid,
                            });
                        }
                        // A dead writer's lock: taken over.
                        _ => {
                            let _ = std::fs::remove_file(&path);
                        }
                    }
                }
                Err(e) => return Err(SystemError::output(&path, e)),
            }
        }
        Err(SystemError::output(
            &path,
            "the lock file keeps reappearing",
        ))
    })();
    let _ = std::fs::remove_file(&mine);
    taken
}

/// Flush the directory `dir` itself (its entries: new names, renames) to disk.
pub fn sync_dir(dir: &Path) -> Result<(), SystemError> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| SystemError::output(dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Flush the run directory `dir` to disk: every file in it (not below), itself, and its
/// folder (where it was renamed into place).
pub fn sync_tree(dir: &Path) -> Result<(), SystemError> {
    let entries = std::fs::read_dir(dir).map_err(|e| SystemError::output(dir, e))?;
    for e in entries.flatten() {
        let p = e.path();
        if p.is_file() {
            std::fs::File::open(&p)
                .and_then(|f| f.sync_all())
                .map_err(|e| SystemError::output(&p, e))?;
        }
    }
    sync_dir(dir)?;
    sync_dir(parent_of(dir))
}

/// Check that `dest`'s folder takes new files (before any simulation).
pub fn probe_writable(dest: &Path) -> Result<(), SystemError> {
    let parent = parent_of(dest);
    std::fs::create_dir_all(parent).map_err(|e| SystemError::output(parent, e))?;
    let probe = beside(dest, "probe");
    std::fs::write(&probe, b"").map_err(|e| {
        SystemError::output(parent, format!("the folder does not take new files: {e}"))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Move the complete result `tmp` to `dest`, replacing what [`check_replaceable`] allows
/// there (checked again now); `tmp` is removed if that fails.
pub fn commit(tmp: &Path, dest: &Path, force: bool) -> Result<(), SystemError> {
    if let Err(e) = check_replaceable(dest, force) {
        let _ = std::fs::remove_dir_all(tmp);
        return Err(e);
    }
    let old = beside(dest, "old");
    let had = std::fs::symlink_metadata(dest).is_ok();
    if had && let Err(e) = std::fs::rename(dest, &old) {
        let _ = std::fs::remove_dir_all(tmp);
        return Err(SystemError::output(dest, e));
    }
    if let Err(e) = std::fs::rename(tmp, dest) {
        let _ = std::fs::remove_dir_all(tmp);
        if had {
            let _ = std::fs::rename(&old, dest);
        }
        return Err(SystemError::output(dest, e));
    }
    if had {
        let removed = if old.is_dir() {
            std::fs::remove_dir_all(&old)
        } else {
            std::fs::remove_file(&old)
        };
        removed.map_err(|e| SystemError::output(&old, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_absent_empty_or_epicycle_destinations_are_replaceable() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        assert!(check_replaceable(&d.join("absent"), false).is_ok());
        std::fs::create_dir(d.join("empty")).unwrap();
        assert!(check_replaceable(&d.join("empty"), false).is_ok());
        std::fs::create_dir(d.join("mine")).unwrap();
        std::fs::write(d.join("mine/thesis.tex"), "x").unwrap();
        assert!(matches!(
            check_replaceable(&d.join("mine"), false),
            Err(SystemError::OutputExists { .. })
        ));
        assert!(check_replaceable(&d.join("mine"), true).is_ok());
        std::fs::write(d.join("file"), "x").unwrap();
        assert!(check_replaceable(&d.join("file"), false).is_err());
        std::fs::create_dir(d.join("run")).unwrap();
        std::fs::write(d.join("run/run.json"), "{}").unwrap();
        assert!(check_replaceable(&d.join("run"), false).is_ok());
    }

    #[test]
    fn a_live_lock_is_refused_and_a_dead_one_taken_over() {
        let t = tempfile::tempdir().unwrap();
        let dest = t.path().join("x");
        let held = lock(&dest).unwrap();
        assert!(matches!(
            lock(&dest),
            Err(SystemError::OutputBusy { pid, .. }) if pid == std::process::id()
        ));
        drop(held);
        let again = lock(&dest).unwrap();
        drop(again);
        // No process has id u32::MAX - 1 (above the kernel's pid_max).
        std::fs::write(t.path().join(".x.lock"), (u32::MAX - 1).to_string()).unwrap();
        if Path::new("/proc").is_dir() {
            assert!(lock(&dest).is_ok());
        }
    }

    #[test]
    fn temporary_directories_of_dead_processes_are_removed() {
        let t = tempfile::tempdir().unwrap();
        let dest = t.path().join("x");
        let dead = t.path().join(format!(".x.partial-{}", u32::MAX - 1));
        let mine = beside(&dest, "partial");
        let other = t.path().join(format!(".y.partial-{}", u32::MAX - 1));
        for d in [&dead, &mine, &other] {
            std::fs::create_dir(d).unwrap();
        }
        let removed = clean_stale(&dest);
        if Path::new("/proc").is_dir() {
            assert_eq!(removed, std::slice::from_ref(&dead));
            assert!(!dead.exists());
        }
        assert!(mine.exists() && other.exists());
    }
}
