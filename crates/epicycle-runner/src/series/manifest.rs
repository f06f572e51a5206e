//! The manifests: one line per finished run, with the files it recorded ([`ManifestLine`],
//! [`RecordedFile`], [`verify_run`]), appended and fsynced by one writer per shard
//! ([`Manifest`]).

use super::*;

/// How a run of a manifest ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// Simulated and committed: its directory is complete.
    Ok,
    /// Its simulation or its writing failed (`error` says why); run again on resume.
    Failed,
}

/// One line of a manifest (JSON): a run that finished, under a definition.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ManifestLine {
    /// The run's directory name within the series.
    pub run: String,
    /// Its position in the series (0-based).
    pub index: usize,
    /// How it ended.
    pub status: Status,
    /// [`Definition::sha256`] of the series it belongs to; lines of another definition
    /// are ignored.
    pub definition: String,
    /// Why it failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Its `series.json` entry (levels and report), for a run that is ok.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub entry: Option<Box<RawValue>>,
    /// The files of its directory as committed, for a run that is ok.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub files: Option<Vec<RecordedFile>>,
}

/// One file of a committed run's directory, as its manifest line records it: what a
/// resume checks the directory against.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordedFile {
    /// The file's name in the run directory.
    pub name: String,
    /// Its size [bytes].
    pub bytes: u64,
    /// The SHA-256 of its contents (lower-case hex).
    pub sha256: String,
}

/// How closely [`verify_run`] checks a run directory against its manifest line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verify {
    /// Every recorded file present with its size (a `stat` each).
    Sizes,
    /// Sizes and SHA-256 of the contents (reads every file).
    Contents,
}

/// The regular files of the run directory `dir` with their sizes and SHA-256, by name.
pub fn record_files(dir: &Path) -> Result<Vec<RecordedFile>, RunnerError> {
    let entries = std::fs::read_dir(dir).map_err(|e| RunnerError::output(dir, e))?;
    let mut files = Vec::new();
    for e in entries.flatten() {
        let path = e.path();
        if !path.is_file() {
            continue;
        }
        let (bytes, sha256) = digest_file(&path).map_err(|e| RunnerError::output(&path, e))?;
        files.push(RecordedFile {
            name: e.file_name().to_string_lossy().into_owned(),
            bytes,
            sha256,
        });
    }
    files.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(files)
}

/// Size and SHA-256 (hex) of the file at `path`, read in blocks.
pub(super) fn digest_file(path: &Path) -> std::io::Result<(u64, String)> {
    use std::io::Read;
    let mut f = std::fs::File::open(path)?;
    let mut hash = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut bytes = 0u64;
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hash.update(&buf[..n]);
        bytes += n as u64;
    }
    Ok((bytes, hex(&hash.finalize())))
}

pub(super) fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::new(), |mut s, b| {
        let _ = write!(s, "{b:02x}");
        s
    })
}

/// Check the run directory `dir` against the files its manifest line records (`None`: a
/// line of an older manifest, which records none: the directory's `run.json` must be
/// there). `Err` says what differs.
pub fn verify_run(dir: &Path, files: Option<&[RecordedFile]>, how: Verify) -> Result<(), String> {
    let Some(files) = files else {
        return match dir.join(output::RUN_FILE).is_file() {
            true => Ok(()),
            false => Err("its directory or its run.json is missing".into()),
        };
    };
    if !dir.is_dir() {
        return Err("its directory is missing".into());
    }
    for f in files {
        // A name of the run directory itself, never a path out of it (a damaged or
        // forged manifest line reads nothing elsewhere).
        let plain = !f.name.is_empty()
            && f.name != "."
            && f.name != ".."
            && !f.name.contains(['/', '\\', '\0']);
        if !plain {
            return Err(format!(
                "the manifest records a file `{}` that is no file name",
                f.name
            ));
        }
        let path = dir.join(&f.name);
        let size = match std::fs::metadata(&path) {
            Ok(m) if m.is_file() => m.len(),
            _ => return Err(format!("`{}` is missing", f.name)),
        };
        if size != f.bytes {
            return Err(format!(
                "`{}` has {size} bytes, {} when it was recorded",
                f.name, f.bytes
            ));
        }
        if how == Verify::Contents {
            match digest_file(&path) {
                Ok((_, sha)) if sha == f.sha256 => {}
                Ok(_) => {
                    return Err(format!(
                        "`{}` was changed after it was recorded (its SHA-256 differs)",
                        f.name
                    ));
                }
                Err(e) => return Err(format!("`{}` cannot be read: {e}", f.name)),
            }
        }
    }
    Ok(())
}

impl ManifestLine {
    /// The line of a committed run of `series`.
    pub fn ok<R: Serialize>(series: &Series, entry: &RunEntry<R>) -> Result<Self, RunnerError> {
        let text = serde_json::to_string(entry)
            .and_then(RawValue::from_string)
            .map_err(|e| RunnerError::output(Path::new(&entry.run), e))?;
        Ok(Self {
            run: entry.run.clone(),
            index: entry.index,
            status: Status::Ok,
            definition: series.definition.sha256.clone(),
            error: None,
            entry: Some(text),
            files: Some(entry.files.clone()),
        })
    }

    /// The line of run `index` of `series` that failed with `error`.
    pub fn failed(series: &Series, index: usize, error: &str) -> Result<Self, RunnerError> {
        let run = series.runs.get(index).ok_or(RunnerError::NoSuchRun {
            index,
            runs: series.len(),
        })?;
        Ok(Self {
            run: run.name.clone(),
            index,
            status: Status::Failed,
            definition: series.definition.sha256.clone(),
            error: Some(error.to_string()),
            entry: None,
            files: None,
        })
    }
}

/// Every line of every manifest in the series directory `dir` (`manifest-*.jsonl`, in
/// name order, each in its order). A last line without its newline (a crash mid-write)
/// and lines that are no manifest line are left out.
pub fn read_manifests(dir: &Path) -> Result<Vec<ManifestLine>, RunnerError> {
    let mut files: Vec<PathBuf> = match std::fs::read_dir(dir) {
        Ok(entries) => entries
            .flatten()
            .map(|e| e.path())
            .filter(|p| {
                p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| n.starts_with("manifest-") && n.ends_with(".jsonl"))
            })
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(RunnerError::output(dir, e)),
    };
    files.sort();
    let mut lines = Vec::new();
    for f in files {
        let bytes = std::fs::read(&f).map_err(|e| RunnerError::output(&f, e))?;
        // Only lines ended by a newline are complete: what follows the last is a write
        // that did not finish.
        let complete = match bytes.iter().rposition(|&b| b == b'\n') {
            Some(end) => &bytes[..end],
            None => continue,
        };
        lines.extend(
            complete
                .split(|&b| b == b'\n')
                .filter_map(|l| serde_json::from_slice::<ManifestLine>(l).ok()),
        );
    }
    Ok(lines)
}

/// The manifest of one shard of a series directory, open for appending; holds the
/// shard's lock (one writer per manifest) until dropped.
#[derive(Debug)]
pub struct Manifest {
    dir: PathBuf,
    path: PathBuf,
    file: std::fs::File,
    definition: String,
    /// The names of the series' runs.
    runs: BTreeSet<String>,
    _lock: output::OutputLock,
}

/// The names of `series`' runs.
pub(super) fn run_names(series: &Series) -> BTreeSet<String> {
    series.runs.iter().map(|r| r.name.clone()).collect()
}

/// Whether `label` may name a manifest (`manifest-<label>.jsonl`).
pub(super) fn check_label(label: &str) -> Result<(), RunnerError> {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_.".contains(c);
    if label.is_empty() || label.len() > 64 || label.starts_with('.') || !label.chars().all(plain) {
        return Err(RunnerError::BadShard {
            text: label.to_string(),
            reason: "a manifest label is 1 to 64 letters, digits, `-`, `_` or `.`, not starting with `.`".into(),
        });
    }
    Ok(())
}

pub(super) fn read_definition(dir: &Path) -> Option<Definition> {
    let text = std::fs::read_to_string(dir.join(DEFINITION_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// The processes alive that hold a manifest lock in `dir` (other shards at work).
pub(super) fn live_writers(dir: &Path) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.starts_with(".manifest-") && n.ends_with(".lock")
        })
        .filter_map(|e| std::fs::read_to_string(e.path()).ok()?.trim().parse().ok())
        .filter(|&pid| output::alive(pid))
        .collect()
}

impl Manifest {
    /// Open the manifest `manifest-<label>.jsonl` of `series` in the series directory
    /// `out`, creating the directory and its [`DEFINITION_FILE`] if need be.
    ///
    /// - `out` absent or empty: a new series;
    /// - `out` a series of the same definition: resumed (what its manifests list is done);
    /// - anything else is refused (`RunnerError::SeriesChanged` says what differs, or
    ///   `OutputExists` for what epicycle did not write), unless `restart`: then what is
    ///   there is removed first, within [`output::check_replaceable`]'s rules (`force`:
    ///   anything), and not while another process writes a manifest there.
    ///
    /// Concurrent opens by several shards (processes) are safe: the definition file is
    /// created atomically by the first and checked by the others. Only one process at a
    /// time holds a label (`OutputBusy`). A truncated last line left by a crash is ended,
    /// so the next line starts afresh.
    pub fn open(
        out: &Path,
        series: &Series,
        label: &str,
        restart: bool,
        force: bool,
    ) -> Result<Self, RunnerError> {
        check_label(label)?;
        if !series.is_series() {
            return Err(RunnerError::output(
                out,
                "the scenario has no [series]: a single run has no manifest",
            ));
        }
        let def = &series.definition;
        let meta = std::fs::symlink_metadata(out).ok();
        if restart && meta.is_some() {
            output::check_replaceable(out, output::OutputKind::Series, force)?;
            if let Some(&pid) = live_writers(out).first() {
                return Err(RunnerError::OutputBusy {
                    path: out.display().to_string(),
                    pid,
                });
            }
            let removed = if out.is_dir() {
                std::fs::remove_dir_all(out)
            } else {
                std::fs::remove_file(out)
            };
            removed.map_err(|e| RunnerError::output(out, e))?;
        } else if let Some(meta) = meta {
            let empty =
                meta.is_dir() && std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_none());
            match read_definition(out) {
                Some(old) if old.sha256 == def.sha256 => {}
                Some(old) => {
                    return Err(RunnerError::SeriesChanged {
                        path: out.display().to_string(),
                        what: def.differences(&old),
                    });
                }
                None if empty => {}
                None if meta.is_dir() && output::is_epicycle_output(out) => {
                    return Err(RunnerError::SeriesChanged {
                        path: out.display().to_string(),
                        what: format!(
                            "an epicycle result that is no resumable series (no {DEFINITION_FILE})"
                        ),
                    });
                }
                None => {
                    // What epicycle did not write: refused as any destination is.
                    output::check_replaceable(out, output::OutputKind::Series, false)?;
                    return Err(RunnerError::OutputExists {
                        path: out.display().to_string(),
                        what: "something epicycle did not write".into(),
                    });
                }
            }
        }
        std::fs::create_dir_all(out).map_err(|e| RunnerError::output(out, e))?;
        write_definition(out, def)?;
        let path = out.join(format!("manifest-{label}.jsonl"));
        let lock = output::lock(&path)?;
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .read(true)
            .open(&path)
            .map_err(|e| RunnerError::output(&path, e))?;
        let len = file.metadata().map(|m| m.len()).unwrap_or(0);
        if len > 0 {
            // End a line a crash cut short: it stays unreadable and is ignored.
            let mut last = [0u8];
            use std::io::{Read, Seek, SeekFrom};
            let ends = file
                .seek(SeekFrom::Start(len - 1))
                .and_then(|_| file.read_exact(&mut last))
                .map(|_| last[0] == b'\n')
                .map_err(|e| RunnerError::output(&path, e))?;
            if !ends {
                file.write_all(b"\n")
                    .and_then(|_| file.sync_data())
                    .map_err(|e| RunnerError::output(&path, e))?;
            }
        }
        Ok(Self {
            dir: out.to_path_buf(),
            path,
            file,
            definition: def.sha256.clone(),
            runs: run_names(series),
            _lock: lock,
        })
    }

    /// The manifest file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every line of this series' definition, over all the directory's manifests.
    pub fn lines(&self) -> Result<Vec<ManifestLine>, RunnerError> {
        let mut l = read_manifests(&self.dir)?;
        l.retain(|l| l.definition == self.definition);
        Ok(l)
    }

    /// The names of the runs committed (status ok) over all the directory's manifests
    /// whose directories still hold what their lines record, contents included
    /// ([`Verify::Contents`]): a run removed, truncated or changed since is not done.
    pub fn done(&self) -> Result<BTreeSet<String>, RunnerError> {
        Ok(
            outcomes_of(&self.dir, &self.runs, self.lines()?, Verify::Contents)
                .into_iter()
                .filter(|(_, o)| matches!(o, Outcome::Ok(_)))
                .map(|(name, _)| name)
                .collect(),
        )
    }

    /// Append `line` and flush it to disk (fsync). Refused for a line of another
    /// definition (a worker given another scenario or parameter file).
    pub fn record(&mut self, line: &ManifestLine) -> Result<(), RunnerError> {
        if line.definition != self.definition {
            return Err(RunnerError::SeriesChanged {
                path: self.dir.display().to_string(),
                what: format!(
                    "a series of another definition than run `{}` (made from another scenario, parameter file or epicycle version)",
                    line.run
                ),
            });
        }
        let mut text =
            serde_json::to_string(line).map_err(|e| RunnerError::output(&self.path, e))?;
        text.push('\n');
        // One write of the whole line (append mode: at the end even if the file grew),
        // then to disk before the run counts as done.
        self.file
            .write_all(text.as_bytes())
            .and_then(|_| self.file.sync_data())
            .map_err(|e| RunnerError::output(&self.path, e))
    }
}

/// Write `def` as `dir`'s definition file unless one is there (then it must be `def`).
pub(super) fn write_definition(dir: &Path, def: &Definition) -> Result<(), RunnerError> {
    let path = dir.join(DEFINITION_FILE);
    if let Some(old) = read_definition(dir) {
        return match old.sha256 == def.sha256 {
            true => Ok(()),
            false => Err(RunnerError::SeriesChanged {
                path: dir.display().to_string(),
                what: def.differences(&old),
            }),
        };
    }
    let text = serde_json::to_string_pretty(def).map_err(|e| RunnerError::output(&path, e))?;
    // Written beside the directory, flushed, and linked into place: atomic, and refused
    // when another shard was first (then its definition is checked).
    let tmp = output::beside(dir, &output::unique("definition"));
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.write_all(b"\n")?;
        f.sync_all()
    })();
    let linked = written.and_then(|_| std::fs::hard_link(&tmp, &path));
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => output::sync_dir(dir),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => match read_definition(dir) {
            Some(old) if old.sha256 == def.sha256 => Ok(()),
            Some(old) => Err(RunnerError::SeriesChanged {
                path: dir.display().to_string(),
                what: def.differences(&old),
            }),
            None => Err(RunnerError::output(&path, "unreadable series definition")),
        },
        Err(e) => Err(RunnerError::output(&path, e)),
    }
}
