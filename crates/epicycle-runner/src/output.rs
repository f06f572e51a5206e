//! Output locations: the rules that keep a run from deleting what it did not make.
//!
//! - One policy for every command that writes: a destination may be replaced only if it
//!   is absent, an empty directory, or a result of the same kind that epicycle wrote
//!   ([`OutputKind`]: a run directory holds `run.json`; a series directory `series.json`
//!   or, while under way, `epicycle-series.json`; the folder of a study such as
//!   `stiffness --out` its `epicycle-study.json` naming the study); anything else (a
//!   file, a directory of the user's, a result of another kind, such as a run directory
//!   given to `analyze --out`) is refused unless forced.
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

use crate::RunnerError;
use std::path::{Path, PathBuf};

/// What marks a run directory: its metadata.
pub const RUN_FILE: &str = "run.json";
/// What marks a series directory while it is under way (and after): the series'
/// definition, written first.
pub const DEFINITION_FILE: &str = "epicycle-series.json";
/// The list of a series' finished runs, rebuilt from the manifests at its end.
pub const SERIES_FILE: &str = "series.json";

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

/// The marker file of a study's folder (`stiffness --out`, `modes --out`, `analyze --out`):
/// a JSON object whose `study` names the command that wrote it.
pub const STUDY_MARKER: &str = "epicycle-study.json";

/// What an epicycle result directory is, told by the file that marks it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputKind {
    /// One run (`run.json`): `simulate` without a series, `drive`.
    Run,
    /// A series of runs (`series.json`, or [`DEFINITION_FILE`] while under
    /// way).
    Series,
    /// The folder of a study, named by its command (`stiffness`, `modes`, `analyze`),
    /// marked by [`STUDY_MARKER`].
    Study(&'static str),
}

impl OutputKind {
    /// What the kind is, in a message: "a run directory", "the folder of `analyze`".
    pub fn describe(self) -> String {
        match self {
            OutputKind::Run => "a run directory".into(),
            OutputKind::Series => "a series directory".into(),
            OutputKind::Study(s) => format!("the folder of an `epicycle {s}` study"),
        }
    }

    /// The kind of the epicycle result at `dir`, if it is one.
    pub fn of(dir: &Path) -> Option<OutputKind> {
        if dir.join(SERIES_FILE).is_file() || dir.join(DEFINITION_FILE).is_file() {
            return Some(OutputKind::Series);
        }
        if dir.join(RUN_FILE).is_file() {
            return Some(OutputKind::Run);
        }
        let marker = std::fs::read(dir.join(STUDY_MARKER)).ok()?;
        let v: serde_json::Value = serde_json::from_slice(&marker).ok()?;
        let study = v.get("study")?.as_str()?;
        STUDIES
            .iter()
            .find(|s| **s == study)
            .map(|&s| OutputKind::Study(s))
    }
}

/// The studies that write a folder marked by [`STUDY_MARKER`].
pub const STUDIES: [&str; 3] = ["stiffness", "modes", "analyze"];

/// Whether `dir` is an epicycle result of any kind.
pub fn is_epicycle_output(dir: &Path) -> bool {
    OutputKind::of(dir).is_some()
}

/// May `dest` be replaced by a new result of `kind`? Absent, an empty directory or an
/// epicycle result of the same kind: yes; anything else only with `force`.
pub fn check_replaceable(dest: &Path, kind: OutputKind, force: bool) -> Result<(), RunnerError> {
    let Ok(meta) = std::fs::symlink_metadata(dest) else {
        return Ok(());
    };
    if force {
        return Ok(());
    }
    let what = if meta.is_dir() {
        let empty = std::fs::read_dir(dest).is_ok_and(|mut d| d.next().is_none());
        match OutputKind::of(dest) {
            _ if empty => return Ok(()),
            Some(k) if k == kind => return Ok(()),
            Some(k) => format!("{}, which {} would replace", k.describe(), kind.describe()),
            None => format!(
                "a directory that is not an epicycle result (no run.json, series.json, {} or {STUDY_MARKER} in it)",
                DEFINITION_FILE
            ),
        }
    } else {
        "a file".into()
    };
    Err(RunnerError::OutputExists {
        path: dest.display().to_string(),
        what,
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
pub fn lock(dest: &Path) -> Result<OutputLock, RunnerError> {
    let parent = parent_of(dest);
    std::fs::create_dir_all(parent).map_err(|e| RunnerError::output(parent, e))?;
    let path = parent.join(format!(".{}.lock", name_of(dest)));
    // The process id is written to a file of this process's own and linked into place
    // (atomic, and refused when the lock exists), so a lock is never seen half-written.
    let mine = beside(dest, &unique("lock"));
    std::fs::write(&mine, std::process::id().to_string())
        .map_err(|e| RunnerError::output(&mine, e))?;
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
                            return Err(RunnerError::OutputBusy {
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
                Err(e) => return Err(RunnerError::output(&path, e)),
            }
        }
        Err(RunnerError::output(
            &path,
            "the lock file keeps reappearing",
        ))
    })();
    let _ = std::fs::remove_file(&mine);
    taken
}

/// Flush the directory `dir` itself (its entries: new names, renames) to disk.
pub fn sync_dir(dir: &Path) -> Result<(), RunnerError> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| RunnerError::output(dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Flush the run directory `dir` to disk: every file in it (not below), itself, and its
/// folder (where it was renamed into place).
pub fn sync_tree(dir: &Path) -> Result<(), RunnerError> {
    let entries = std::fs::read_dir(dir).map_err(|e| RunnerError::output(dir, e))?;
    for e in entries.flatten() {
        let p = e.path();
        if p.is_file() {
            std::fs::File::open(&p)
                .and_then(|f| f.sync_all())
                .map_err(|e| RunnerError::output(&p, e))?;
        }
    }
    sync_dir(dir)?;
    sync_dir(parent_of(dir))
}

/// Check that `dest`'s folder takes new files (before any simulation).
pub fn probe_writable(dest: &Path) -> Result<(), RunnerError> {
    let parent = parent_of(dest);
    std::fs::create_dir_all(parent).map_err(|e| RunnerError::output(parent, e))?;
    let probe = beside(dest, "probe");
    std::fs::write(&probe, b"").map_err(|e| {
        RunnerError::output(parent, format!("the folder does not take new files: {e}"))
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Move the complete result `tmp` to `dest`, replacing what [`check_replaceable`] allows
/// there (checked again now); `tmp` is removed if that fails.
pub fn commit(tmp: &Path, dest: &Path, kind: OutputKind, force: bool) -> Result<(), RunnerError> {
    if let Err(e) = check_replaceable(dest, kind, force) {
        let _ = std::fs::remove_dir_all(tmp);
        return Err(e);
    }
    let old = beside(dest, "old");
    let had = std::fs::symlink_metadata(dest).is_ok();
    if had && let Err(e) = std::fs::rename(dest, &old) {
        let _ = std::fs::remove_dir_all(tmp);
        return Err(RunnerError::output(dest, e));
    }
    if let Err(e) = std::fs::rename(tmp, dest) {
        let _ = std::fs::remove_dir_all(tmp);
        if had {
            let _ = std::fs::rename(&old, dest);
        }
        return Err(RunnerError::output(dest, e));
    }
    if had {
        let removed = if old.is_dir() {
            std::fs::remove_dir_all(&old)
        } else {
            std::fs::remove_file(&old)
        };
        removed.map_err(|e| RunnerError::output(&old, e))?;
    }
    Ok(())
}

/// Build a result of `kind` at `dest`, complete or absent: `fill` writes it into a
/// temporary directory beside `dest` (which it is given), and the result is moved into
/// place by [`commit`]; on an error of `fill` nothing is left behind. `dest` must be one
/// [`check_replaceable`] allows (checked before `fill` runs and again at the move).
pub fn write_dir<T, E: From<RunnerError>>(
    dest: &Path,
    kind: OutputKind,
    force: bool,
    fill: impl FnOnce(&Path) -> Result<T, E>,
) -> Result<T, E> {
    let parent = parent_of(dest);
    std::fs::create_dir_all(parent).map_err(|e| RunnerError::output(parent, e))?;
    check_replaceable(dest, kind, force)?;
    clean_stale(dest);
    let tmp = beside(dest, "partial");
    if tmp.exists() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    std::fs::create_dir(&tmp).map_err(|e| RunnerError::output(&tmp, e))?;
    let value = match fill(&tmp) {
        Ok(v) => v,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e);
        }
    };
    commit(&tmp, dest, kind, force)?;
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_absent_empty_or_epicycle_destinations_are_replaceable() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        assert!(check_replaceable(&d.join("absent"), OutputKind::Run, false).is_ok());
        std::fs::create_dir(d.join("empty")).unwrap();
        assert!(check_replaceable(&d.join("empty"), OutputKind::Run, false).is_ok());
        std::fs::create_dir(d.join("mine")).unwrap();
        std::fs::write(d.join("mine/thesis.tex"), "x").unwrap();
        assert!(matches!(
            check_replaceable(&d.join("mine"), OutputKind::Run, false),
            Err(RunnerError::OutputExists { .. })
        ));
        assert!(check_replaceable(&d.join("mine"), OutputKind::Run, true).is_ok());
        std::fs::write(d.join("file"), "x").unwrap();
        assert!(check_replaceable(&d.join("file"), OutputKind::Run, false).is_err());
        std::fs::create_dir(d.join("run")).unwrap();
        std::fs::write(d.join("run/run.json"), "{}").unwrap();
        assert!(check_replaceable(&d.join("run"), OutputKind::Run, false).is_ok());
    }

    #[test]
    fn a_result_replaces_only_a_result_of_its_own_kind() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        std::fs::create_dir(d.join("run")).unwrap();
        std::fs::write(d.join("run/run.json"), "{}").unwrap();
        std::fs::create_dir(d.join("fig")).unwrap();
        std::fs::write(d.join("fig").join(STUDY_MARKER), r#"{"study": "analyze"}"#).unwrap();
        std::fs::create_dir(d.join("odd")).unwrap();
        std::fs::write(d.join("odd").join(STUDY_MARKER), r#"{"study": "rm -rf"}"#).unwrap();
        let may = |dir: &str, kind| check_replaceable(&d.join(dir), kind, false).is_ok();
        assert!(may("run", OutputKind::Run));
        assert!(!may("run", OutputKind::Study("analyze")));
        assert!(!may("run", OutputKind::Series));
        assert!(may("fig", OutputKind::Study("analyze")));
        assert!(!may("fig", OutputKind::Study("stiffness")));
        assert!(!may("fig", OutputKind::Run));
        // A marker naming no study of epicycle's marks nothing.
        assert!(!may("odd", OutputKind::Study("analyze")));
        let e = check_replaceable(&d.join("run"), OutputKind::Study("analyze"), false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("a run directory"), "{e}");
    }

    #[test]
    fn a_directory_is_written_whole_or_not_at_all() {
        let t = tempfile::tempdir().unwrap();
        let dest = t.path().join("out");
        let kind = OutputKind::Study("stiffness");
        let failed: Result<(), RunnerError> = write_dir(&dest, kind, false, |tmp| {
            std::fs::write(tmp.join("a.csv"), "1").unwrap();
            Err(RunnerError::output(tmp, "disk full"))
        });
        assert!(failed.is_err());
        assert!(!dest.exists());
        assert_eq!(std::fs::read_dir(t.path()).unwrap().count(), 0);
        write_dir::<_, RunnerError>(&dest, kind, false, |tmp| {
            std::fs::write(tmp.join(STUDY_MARKER), r#"{"study": "stiffness"}"#).unwrap();
            std::fs::write(tmp.join("a.csv"), "2").unwrap();
            Ok(())
        })
        .unwrap();
        assert_eq!(std::fs::read_to_string(dest.join("a.csv")).unwrap(), "2");
        assert_eq!(std::fs::read_dir(t.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_live_lock_is_refused_and_a_dead_one_taken_over() {
        let t = tempfile::tempdir().unwrap();
        let dest = t.path().join("x");
        let held = lock(&dest).unwrap();
        assert!(matches!(
            lock(&dest),
            Err(RunnerError::OutputBusy { pid, .. }) if pid == std::process::id()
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
