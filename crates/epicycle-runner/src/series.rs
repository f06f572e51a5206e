//! Series of runs: a scenario's `[series]` expanded into its points (every combination of
//! speeds, loads, inverter-fault sets, gear and bearing fault sets, parameter values and
//! seeds), each point's scenario and parameters built and checked before the first run,
//! and a pool of workers that runs
//! the points and commits each run's directory as soon as it has finished.
//!
//! The unit of work is one point ([`commit_point`]: simulate it and write its directory):
//! what a cluster task or a Python worker runs. [`run`] runs a shard's points on `jobs`
//! threads; what a finished run leaves on disk is up to a [`CommitRun`] (the signal files,
//! `run.json` and figures of `epicycle-report`), so this crate writes no signal file.
//!
//! On disk a series is one directory (`docs/datasets.md` gives the formats):
//!
//! - `epicycle-series.json` ([`DEFINITION_FILE`]), written first: the series'
//!   [`Definition`] (a SHA-256 of the code version, the scenario and the parameter set).
//!   It marks the directory as an epicycle series, so that [`crate::output`]'s rules
//!   replace it, and a series is resumed only under the same definition;
//! - a run directory per point, named by its levels ([`SeriesPoint::dir_name`]), each
//!   built under a temporary name beside it and renamed into place when complete, then
//!   flushed to disk;
//! - `manifest-<label>.jsonl` ([`Manifest`]), one per shard (`1-of-1` unsharded), one
//!   [`ManifestLine`] appended and fsynced per finished run, after its directory: a run is
//!   done when a manifest says so and its directory still holds the files the line
//!   records ([`RecordedFile`]: name, size and SHA-256 of each): a resume checks every
//!   recorded run against them ([`Manifest::done`]) and runs again one whose directory was
//!   removed, truncated or changed since, and `index.csv` calls such a run `damaged`.
//!   Concurrent shards never write the same file (two writers of one run take turns at
//!   its directory); a truncated last line (a crash mid-write) is ignored and its run done
//!   again; a run listed by several manifests counts once;
//! - `series.json` and `index.csv`, rebuilt from every manifest by [`finish`] at the end
//!   of each [`run`] (and whenever a caller asks).
//!
//! A scenario without a series is one run, committed at the destination itself, complete
//! or absent, without manifest.

use crate::RunnerError;
use crate::output;
use epicycle_params::{Config, ConfigSource, FieldError};
use epicycle_system::SystemError;
use epicycle_system::{Recording, recording_bytes, simulate};
use epicycle_system::{Scenario, SeriesPoint};
use serde::{Deserialize, Serialize};
use serde_json::value::RawValue;
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// The index of a series directory: one row per run ([`finish`]).
pub const INDEX_FILE: &str = "index.csv";
pub use crate::output::{DEFINITION_FILE, SERIES_FILE};

/// One run of a series: its levels, and the scenario and parameters they make.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Position in the series (0-based, in the series' order).
    pub index: usize,
    /// The levels of this run.
    pub point: SeriesPoint,
    /// The scenario with the levels in place (no series of its own).
    pub scenario: Scenario,
    /// The parameters: the file's, with the point's parameter values in place and the
    /// phases its seed draws ([`epicycle_system::seeded`]).
    pub config: Config,
    /// The run's directory name within its series (`load-012.0Nm`).
    pub name: String,
    /// "load-series at 12 N m", for progress bars and summaries.
    pub title: String,
}

/// A scenario's runs, expanded and checked.
#[derive(Debug, Clone)]
pub struct Series {
    runs: Vec<PlannedRun>,
    /// Whether the scenario has a `[series]` (its runs get a series directory).
    is_series: bool,
    /// What defines the series (for resuming).
    definition: Definition,
}

impl Series {
    /// Expand `scenario`'s series over the parameters of `source` (already parsed as
    /// `config`). Every point's parameter set is built and checked here (with the phases
    /// of its seed, [`epicycle_system::seeded`]), and run names must be unique, so a series that cannot
    /// run fails before its first run.
    pub fn new(
        scenario: &Scenario,
        source: &ConfigSource,
        config: &Config,
    ) -> Result<Self, RunnerError> {
        epicycle_system::check_channels(scenario, config)?;
        let points = scenario.series_points();
        let mut runs: Vec<PlannedRun> = Vec::with_capacity(points.len());
        // The fault sets (with the parameter values they meet) already built once: a
        // gearbox is built per distinct combination, not per point.
        let mut fitted: BTreeSet<String> = BTreeSet::new();
        for (index, point) in points.into_iter().enumerate() {
            let mut config = if point.parameters.is_empty() {
                config.clone()
            } else {
                let values: Vec<(&str, f64)> = point
                    .parameters
                    .iter()
                    .map(|(k, v)| (k.as_str(), *v))
                    .collect();
                source
                    .parse_with(&values)
                    .map_err(|error| RunnerError::SeriesParameters {
                        levels: point.label().trim_start_matches("at ").to_string(),
                        error: Box::new(error),
                    })?
            };
            if point.gear_faults.is_some() || point.bearing_faults.is_some() {
                if let Some(g) = &point.gear_faults {
                    config.gear_faults = g.clone();
                }
                if let Some(b) = &point.bearing_faults {
                    config.bearing_faults = b.clone();
                }
                // Checked once: a rule of the fault set is named where the set stands in
                // the scenario, any other in the parameter file.
                let checked = config.clone().checked().map_err(|errors| {
                    let (of_faults, others): (Vec<_>, Vec<_>) = errors.into_iter().partition(|f| {
                        f.path.starts_with("gear_faults") || f.path.starts_with("bearing_faults")
                    });
                    match of_faults.first() {
                        Some(f) => fault_error(scenario, &point, f),
                        // `checked` fails with at least one rule: here all are others.
                        None => RunnerError::SeriesParameters {
                            levels: point.label().trim_start_matches("at ").to_string(),
                            error: Box::new(source.locate_all_of(others)),
                        },
                    }
                })?;
                let key = format!(
                    "{:?}\n{:?}\n{:?}",
                    point.gear_faults, point.bearing_faults, point.parameters
                );
                if fitted.insert(key)
                    && let Err(e) = epicycle_planetary::PlanetaryModel::from_config(&checked)
                {
                    return Err(fault_error(scenario, &point, e.field()));
                }
            }
            let name = point.dir_name();
            if let Some(first) = runs.iter().find(|r| r.name == name) {
                return Err(RunnerError::DuplicateRun {
                    name,
                    first: first.point.label(),
                    second: point.label(),
                });
            }
            let title = format!("{} {}", scenario.name, point.label())
                .trim_end()
                .to_string();
            let at = scenario.at_point(&point);
            let config = epicycle_system::seeded(&config, at.seed);
            runs.push(PlannedRun {
                index,
                scenario: at,
                point,
                config,
                name,
                title,
            });
        }
        Ok(Self {
            definition: Definition::new(scenario, config, runs.len())?,
            runs,
            is_series: scenario.series.is_some(),
        })
    }

    /// What defines the series: a series directory is resumed only under the same one.
    pub fn definition(&self) -> &Definition {
        &self.definition
    }

    /// The runs, in the series' order.
    pub fn runs(&self) -> &[PlannedRun] {
        &self.runs
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// True without runs (never for a checked scenario).
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Whether the scenario has a `[series]`: its runs are written into one series
    /// directory (a scenario without one is a single run).
    pub fn is_series(&self) -> bool {
        self.is_series
    }

    /// Refuse to start when `jobs` runs at a time could hold more recorded samples than
    /// `limit_bytes` (`RunnerError::TooLarge`): the largest run's samples times channels
    /// times 8, `jobs` times.
    pub fn check_memory(&self, jobs: usize, limit_bytes: f64) -> Result<(), RunnerError> {
        let largest = self
            .runs
            .iter()
            .map(|r| recording_bytes(&r.scenario, &r.config))
            .fold(0.0, f64::max);
        if largest * jobs as f64 > limit_bytes {
            return Err(RunnerError::TooLarge {
                bytes: largest * jobs as f64,
                limit: limit_bytes,
                jobs,
            });
        }
        Ok(())
    }

    /// Simulate run `index` alone. `progress` is called now and then with the simulated
    /// time; returning false stops the run. Returns the recording and the wall time [s].
    pub fn simulate_point(
        &self,
        index: usize,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(Recording, f64), RunnerError> {
        let run = self.runs.get(index).ok_or(RunnerError::NoSuchRun {
            index,
            runs: self.runs.len(),
        })?;
        let t0 = Instant::now();
        let rec = simulate(&run.config, &run.scenario, progress)?;
        Ok((rec, t0.elapsed().as_secs_f64()))
    }
}

/// The rule `f` broken by a point's fault sets or by the gearbox built with them, as an
/// error at the set's place in the scenario file (`gear_faults.0.tooth` of the point's
/// parameters -> `series.gear_faults.2.0.tooth`). The point's gearbox is built as its run
/// will build it, so that a set the parameter file's gearbox cannot take (a tooth it does
/// not have, a crack through its tooth, missing teeth that leave no load path) is refused
/// before the first run.
fn fault_error(scenario: &Scenario, point: &SeriesPoint, f: &FieldError) -> RunnerError {
    let series = scenario.series.as_ref();
    let place = |list: &str, rest: &str, at: Option<usize>| match at {
        Some(k) => format!("series.{list}.{k}{rest}"),
        None => format!("{list}{rest}"),
    };
    let path = if let Some(rest) = f.path.strip_prefix("gear_faults") {
        let at = series.and_then(|s| {
            s.gear_faults
                .iter()
                .position(|g| Some(g) == point.gear_faults.as_ref())
        });
        place("gear_faults", rest, at)
    } else if let Some(rest) = f.path.strip_prefix("bearing_faults") {
        let at = series.and_then(|s| {
            s.bearing_faults
                .iter()
                .position(|b| Some(b) == point.bearing_faults.as_ref())
        });
        place("bearing_faults", rest, at)
    } else {
        f.path.clone()
    };
    RunnerError::SeriesFaults {
        levels: point.label().trim_start_matches("at ").to_string(),
        error: FieldError::new(path, f.rule.clone(), f.help.clone()),
    }
}

/// What a finished run leaves behind: writes its directory (complete or absent) and
/// returns its report (listed in `series.json`).
pub trait CommitRun: Sync {
    /// The report of one run. It serialises as a map (a struct), whose fields join the
    /// run's levels in its `series.json` entry.
    type Report: Serialize + Send;

    /// Write the directory `dir` of `run` from its recording (`wall_s`: the simulation's
    /// wall time [s]).
    fn commit(
        &self,
        run: &PlannedRun,
        rec: &Recording,
        wall_s: f64,
        dir: &Path,
    ) -> Result<Self::Report, RunnerError>;
}

/// Progress of a series, called from the worker threads.
pub trait Progress: Sync {
    /// Before the first run: `already_done` of the shard's `runs` were committed before
    /// (a resumed series) and are not run again.
    fn planned(&self, _already_done: usize, _runs: usize) {}
    /// A run starts.
    fn started(&self, _run: &PlannedRun) {}
    /// A run has reached the simulated time `t` [s].
    fn advanced(&self, _run: &PlannedRun, _t: f64) {}
    /// A run has finished (`ok`: simulated and committed).
    fn finished(&self, _run: &PlannedRun, _ok: bool) {}
}

/// No progress reports.
pub struct NoProgress;

impl Progress for NoProgress {}

/// One finished run of a series (its `series.json` entry).
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry<R> {
    /// Directory name within the series.
    pub run: String,
    /// Position in the series (0-based).
    #[serde(skip)]
    pub index: usize,
    /// "load-series at 12 N m" ([`PlannedRun::title`]).
    #[serde(skip)]
    pub title: String,
    /// Its levels.
    #[serde(flatten)]
    pub point: SeriesPoint,
    /// Where its directory is now.
    #[serde(skip)]
    pub dir: PathBuf,
    /// The files of its directory as committed (recorded in its manifest line).
    #[serde(skip)]
    pub files: Vec<RecordedFile>,
    /// What the commit reported.
    #[serde(flatten)]
    pub report: R,
}

/// What [`run`] did.
#[derive(Debug, Clone)]
pub struct SeriesReport<R> {
    /// The series (or single run) directory.
    pub dir: PathBuf,
    /// Whether `dir` is a series directory (with `series.json` and `index.csv`).
    pub is_series: bool,
    /// The runs this call simulated and committed, in the series' order.
    pub runs: Vec<RunEntry<R>>,
    /// Runs of this call's shard that an earlier call had committed (not run again).
    pub already_done: usize,
}

/// How a series runs.
#[derive(Debug, Clone, Copy)]
pub struct Options<'a> {
    /// Runs simulated at the same time (at least one).
    pub jobs: usize,
    /// Replace whatever is at the destination, not only an earlier epicycle result.
    pub force: bool,
    /// Set to stop: no new run starts and the runs under way end.
    pub stop: &'a AtomicBool,
    /// The most the recordings held at once may take [bytes] (`jobs` runs, each its
    /// samples times channels times 8); a series above it is refused before its first run.
    /// `f64::INFINITY`: no limit.
    pub max_memory_bytes: f64,
    /// Start a series over: remove what the directory holds (what [`crate::output`]'s
    /// rules let be replaced) instead of resuming it.
    pub restart: bool,
    /// Which share of the points to run (`None`: all of them).
    pub shard: Option<Shard>,
}

/// The K-th of N shares of a series' points (`--shard K/N`, K from 1): the points whose
/// index i (0-based, in the series' order) has i mod N = K - 1. Round robin, so that each
/// shard gets every level about equally (runs at one speed take about as long).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, 1 to `n`.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Default for Shard {
    /// The whole series.
    fn default() -> Self {
        Self { k: 1, n: 1 }
    }
}

impl Shard {
    /// The most shards of a series.
    pub const MAX: usize = 1_000_000;

    /// Read `K/N` (e.g. `3/8`; `RunnerError::BadShard` says what is wrong).
    pub fn parse(text: &str) -> Result<Self, RunnerError> {
        let bad = |reason: &str| RunnerError::BadShard {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| bad("write it as K/N, e.g. 2/8 for the second of eight shards"))?;
        let num = |s: &str| s.trim().parse::<usize>().ok();
        let (Some(k), Some(n)) = (num(k), num(n)) else {
            return Err(bad("K and N must be whole numbers, e.g. 2/8"));
        };
        if n == 0 || n > Self::MAX {
            return Err(bad(&format!("N must be 1 to {}", Self::MAX)));
        }
        if k == 0 || k > n {
            return Err(bad(&format!(
                "K counts from 1 and must be at most N = {n} (with Slurm: --shard $((SLURM_ARRAY_TASK_ID + 1))/{n} for --array=0-{})",
                n - 1
            )));
        }
        Ok(Self { k, n })
    }

    /// The shard's manifest label, `K-of-N` (`manifest-K-of-N.jsonl`).
    pub fn label(&self) -> String {
        format!("{}-of-{}", self.k, self.n)
    }

    /// Whether point `index` is in this shard.
    pub fn contains(&self, index: usize) -> bool {
        self.n > 0 && index % self.n == self.k.wrapping_sub(1)
    }
}

/// What defines a series: the code version, the scenario (with its `[series]`) and the
/// parameter set (the file merged over the defaults). Runs made under one definition are
/// only resumed under the same one. Stored in [`DEFINITION_FILE`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// Format of this file (1).
    pub epicycle_series: u32,
    /// SHA-256 (hex) of `epicycle <version>\n`, the scenario's JSON, `\n` and the
    /// parameters' JSON: the same on every machine for the same inputs.
    pub sha256: String,
    /// The epicycle version (`CARGO_PKG_VERSION`).
    pub epicycle_version: String,
    /// SHA-256 (hex) of the scenario's JSON.
    pub scenario_sha256: String,
    /// SHA-256 (hex) of the parameter set's JSON.
    pub parameters_sha256: String,
    /// Runs in the series.
    pub runs: usize,
    /// The scenario (for the record, and to say what changed).
    pub scenario: serde_json::Value,
    /// The parameter set.
    pub parameters: serde_json::Value,
}

fn sha256_hex(parts: &[&[u8]]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Definition {
    /// The definition of `scenario`'s series over `config`, of `runs` runs.
    pub fn new(scenario: &Scenario, config: &Config, runs: usize) -> Result<Self, RunnerError> {
        let json = |what: &str, r: Result<String, serde_json::Error>| {
            r.map_err(|e| RunnerError::output(Path::new(DEFINITION_FILE), format!("{what}: {e}")))
        };
        let sc = json("the scenario", serde_json::to_string(scenario))?;
        let cfg = json("the parameters", serde_json::to_string(config))?;
        let version = env!("CARGO_PKG_VERSION");
        let value = |text: &str| serde_json::from_str(text).unwrap_or(serde_json::Value::Null);
        Ok(Self {
            epicycle_series: 1,
            sha256: sha256_hex(&[
                format!("epicycle {version}\n").as_bytes(),
                sc.as_bytes(),
                b"\n",
                cfg.as_bytes(),
            ]),
            epicycle_version: version.to_string(),
            scenario_sha256: sha256_hex(&[sc.as_bytes()]),
            parameters_sha256: sha256_hex(&[cfg.as_bytes()]),
            runs,
            scenario: value(&sc),
            parameters: value(&cfg),
        })
    }

    /// What differs between the definition `old` on disk and this one, in words.
    pub fn differences(&self, old: &Definition) -> String {
        let mut what = Vec::new();
        if old.epicycle_version != self.epicycle_version {
            what.push(format!(
                "epicycle {} wrote it, this is epicycle {}",
                old.epicycle_version, self.epicycle_version
            ));
        }
        if old.scenario_sha256 != self.scenario_sha256 {
            what.push(match first_difference("", &old.scenario, &self.scenario) {
                Some(p) => format!("the scenario differs at `{p}`"),
                None => "the scenario differs".into(),
            });
        }
        if old.parameters_sha256 != self.parameters_sha256 {
            what.push(
                match first_difference("", &old.parameters, &self.parameters) {
                    Some(p) => format!("the parameters differ at `{p}`"),
                    None => "the parameters differ".into(),
                },
            );
        }
        if what.is_empty() {
            what.push("its definition differs".into());
        }
        format!("a series of another definition ({})", what.join("; "))
    }
}

/// The dotted path of the first place where `a` and `b` differ.
fn first_difference(path: &str, a: &serde_json::Value, b: &serde_json::Value) -> Option<String> {
    use serde_json::Value;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(&join(k), u, v),
                _ => Some(join(k)),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(&join(&i.to_string()), u, v)),
        _ if a == b => None,
        _ => Some(if path.is_empty() {
            "(all)".into()
        } else {
            path.into()
        }),
    }
}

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
fn digest_file(path: &Path) -> std::io::Result<(u64, String)> {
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

fn hex(bytes: &[u8]) -> String {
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
fn run_names(series: &Series) -> BTreeSet<String> {
    series.runs.iter().map(|r| r.name.clone()).collect()
}

/// Whether `label` may name a manifest (`manifest-<label>.jsonl`).
fn check_label(label: &str) -> Result<(), RunnerError> {
    let plain = |c: char| c.is_ascii_alphanumeric() || "-_.".contains(c);
    if label.is_empty() || label.len() > 64 || label.starts_with('.') || !label.chars().all(plain) {
        return Err(RunnerError::BadShard {
            text: label.to_string(),
            reason: "a manifest label is 1 to 64 letters, digits, `-`, `_` or `.`, not starting with `.`".into(),
        });
    }
    Ok(())
}

fn read_definition(dir: &Path) -> Option<Definition> {
    let text = std::fs::read_to_string(dir.join(DEFINITION_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// The processes alive that hold a manifest lock in `dir` (other shards at work).
fn live_writers(dir: &Path) -> Vec<u32> {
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
fn write_definition(dir: &Path, def: &Definition) -> Result<(), RunnerError> {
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

/// Simulate point `index` of `series` and commit it with `commit` into the series
/// directory `out` (a single run: at `out` itself), then flush its files to disk; returns
/// its entry, which [`ManifestLine::ok`] turns into its manifest line.
///
/// Self-contained: a process given the same scenario and parameter file (so the same
/// [`Series`]) can call it for any point, e.g. a cluster task or a Python worker, while
/// another process holds the manifest and records the line. Temporary directories dead
/// processes left for this run are removed first. `progress` is called now and then with
/// the simulated time [s]; returning false stops the run (`RunnerError::Interrupted`).
pub fn commit_point<C: CommitRun>(
    series: &Series,
    index: usize,
    out: &Path,
    commit: &C,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<RunEntry<C::Report>, RunnerError> {
    let run = series.runs.get(index).ok_or(RunnerError::NoSuchRun {
        index,
        runs: series.len(),
    })?;
    let dir = if series.is_series {
        out.join(&run.name)
    } else {
        out.to_path_buf()
    };
    if series.is_series {
        output::clean_stale(&dir);
    }
    let (rec, wall) = series.simulate_point(index, progress)?;
    // Two writers of one run (an unsharded process and a shard) take turns at its
    // directory: each replaces it whole, and records what it wrote. A single run's
    // destination is held by its caller's lock already.
    let _turn = match series.is_series {
        true => Some(wait_lock(&dir)?),
        false => None,
    };
    let report = commit.commit(run, &rec, wall, &dir)?;
    output::sync_tree(&dir)?;
    let files = record_files(&dir)?;
    Ok(RunEntry {
        run: run.name.clone(),
        index,
        title: run.title.clone(),
        point: run.point.clone(),
        dir,
        files,
        report,
    })
}

/// The manifest line of run `index` of `series` in the series directory `out`, when a
/// manifest records it as committed and its directory still holds what the line records
/// (contents checked). A task run again after its first result was recorded (a worker
/// that held that result died, and the scheduler recomputes it) returns this line instead
/// of writing the directory again, which would leave files other than the recorded ones.
pub fn recorded(
    series: &Series,
    index: usize,
    out: &Path,
) -> Result<Option<ManifestLine>, RunnerError> {
    let run = series.runs.get(index).ok_or(RunnerError::NoSuchRun {
        index,
        runs: series.len(),
    })?;
    let mut lines = read_manifests(out)?;
    lines.retain(|l| l.definition == series.definition.sha256 && l.run == run.name);
    let names = BTreeSet::from([run.name.clone()]);
    Ok(
        match outcomes_of(out, &names, lines, Verify::Contents).remove(&run.name) {
            Some(Outcome::Ok(line)) => Some(line),
            _ => None,
        },
    )
}

/// A series directory's state, from its manifests ([`finish`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SeriesState {
    /// Runs in the series.
    pub runs: usize,
    /// Runs committed.
    pub ok: usize,
    /// (name, error) of the runs whose last try failed (none ok), in the series' order.
    pub failed: Vec<(String, String)>,
    /// Names of the runs not finished yet, in the series' order.
    pub missing: Vec<String>,
    /// (name, what differs) of the runs committed whose directories no longer hold what
    /// their manifest lines record (removed, truncated or changed since), in the series'
    /// order: run again on resume.
    pub damaged: Vec<(String, String)>,
}

/// How a run of a series directory stands, by its manifest lines.
#[derive(Debug, Clone)]
enum Outcome {
    /// Committed, and its directory holds what the line records.
    Ok(ManifestLine),
    /// Committed, but its directory no longer holds what any of its lines records (the
    /// reason, for the last of them).
    Damaged(String),
    /// Its last try failed (the line says why).
    Failed(ManifestLine),
}

/// Each run's outcome over the manifest lines `lines` of the series directory `dir`: of
/// its ok lines, the last whose directory checks out (`how`) wins; ok lines none of which
/// checks out make it damaged; else the last failure read.
fn outcomes_of(
    dir: &Path,
    names: &BTreeSet<String>,
    lines: Vec<ManifestLine>,
    how: Verify,
) -> BTreeMap<String, Outcome> {
    // Lines of the series' own runs (`names`) only: the name of a line is a directory of
    // the series only when the series has a run of that name.
    let mut by_run: BTreeMap<String, Vec<ManifestLine>> = BTreeMap::new();
    for l in lines {
        if names.contains(l.run.as_str()) {
            by_run.entry(l.run.clone()).or_default().push(l);
        }
    }
    by_run
        .into_iter()
        .filter_map(|(name, lines)| {
            let run_dir = dir.join(&name);
            let mut why = None;
            for l in lines.iter().rev().filter(|l| l.status == Status::Ok) {
                match verify_run(&run_dir, l.files.as_deref(), how) {
                    Ok(()) => return Some((name, Outcome::Ok(l.clone()))),
                    Err(e) => {
                        why.get_or_insert(e);
                    }
                }
            }
            let outcome = match why {
                Some(why) => Outcome::Damaged(why),
                None => Outcome::Failed(lines.into_iter().next_back()?),
            };
            Some((name, outcome))
        })
        .collect()
}

/// Each run's outcome over the manifests of `series` in `dir` (lines of another
/// definition left out), the directories checked by size.
fn outcomes(dir: &Path, series: &Series) -> Result<BTreeMap<String, Outcome>, RunnerError> {
    let mut lines = read_manifests(dir)?;
    lines.retain(|l| l.definition == series.definition.sha256);
    Ok(outcomes_of(dir, &run_names(series), lines, Verify::Sizes))
}

/// Rebuild `series.json` (the entries of the committed runs, in the series' order, one
/// per line) and `index.csv` (a row per run of the series: its levels, path, status,
/// error and report) in the series directory `out` from every manifest, and return the
/// series' state. Callable any time, by any process (one at a time: it waits for another
/// one rebuilding, at most a minute); the files are replaced atomically.
pub fn finish(out: &Path, series: &Series) -> Result<SeriesState, RunnerError> {
    let _lock = wait_lock(&out.join(INDEX_FILE))?;
    let by_run = outcomes(out, series)?;
    let mut state = SeriesState {
        runs: series.len(),
        ..SeriesState::default()
    };
    let mut entries: Vec<&str> = Vec::new();
    for r in &series.runs {
        match by_run.get(&r.name) {
            Some(Outcome::Ok(l)) => {
                state.ok += 1;
                if let Some(e) = &l.entry {
                    entries.push(e.get());
                }
            }
            Some(Outcome::Failed(l)) => state
                .failed
                .push((r.name.clone(), l.error.clone().unwrap_or_default())),
            Some(Outcome::Damaged(why)) => state.damaged.push((r.name.clone(), why.clone())),
            None => state.missing.push(r.name.clone()),
        }
    }
    let mut json = String::from("[");
    for (i, e) in entries.iter().enumerate() {
        json.push_str(if i == 0 { "\n  " } else { ",\n  " });
        json.push_str(e);
    }
    json.push_str("\n]\n");
    replace_file(&out.join(SERIES_FILE), json.as_bytes())?;
    let csv =
        index_csv(series, &by_run).map_err(|e| RunnerError::output(&out.join(INDEX_FILE), e))?;
    replace_file(&out.join(INDEX_FILE), &csv)?;
    Ok(state)
}

/// The lock of `dest`, waiting (20 ms at a time, a minute at most) while another
/// process holds it.
fn wait_lock(dest: &Path) -> Result<output::OutputLock, RunnerError> {
    let t0 = Instant::now();
    loop {
        match output::lock(dest) {
            Err(RunnerError::OutputBusy { .. }) if t0.elapsed().as_secs() < 60 => {
                std::thread::sleep(std::time::Duration::from_millis(20));
            }
            other => return other,
        }
    }
}

/// Write `bytes` to `path` through a temporary file beside it, flushed and renamed.
fn replace_file(path: &Path, bytes: &[u8]) -> Result<(), RunnerError> {
    let tmp = output::beside(path, "partial");
    let written = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.map_err(|e| RunnerError::output(path, e))?;
    output::sync_dir(output::parent_of(path))
}

/// The columns a run's report adds to the index: its fields flattened to dotted names
/// (`summary.motor_speed_rpm`, `current_indices.rms`), an array to `name.0`, `name.1`,
/// ..., a list of words only (or an empty list) joined by `; `, null empty; a value the
/// summary does not know is its reason (`not recorded`, `not steady`). The levels and the file list
/// are left out (the levels have columns of their own).
fn report_cells(entry: &str) -> Vec<(String, String)> {
    use serde_json::Value;
    fn walk(prefix: String, v: &Value, out: &mut Vec<(String, String)>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    let p = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(p, v, out);
                }
            }
            Value::Array(a) if a.iter().all(|x| x.is_string()) => {
                let words: Vec<String> = a
                    .iter()
                    .map(|x| x.as_str().map_or_else(|| x.to_string(), str::to_string))
                    .collect();
                out.push((prefix, words.join("; ")));
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    walk(format!("{prefix}.{i}"), x, out);
                }
            }
            Value::Null => out.push((prefix, String::new())),
            Value::String(s) => out.push((prefix, s.clone())),
            other => out.push((prefix, other.to_string())),
        }
    }
    let mut cells = Vec::new();
    if let Ok(Value::Object(mut m)) = serde_json::from_str::<Value>(entry) {
        for level in [
            "run",
            "speed_rpm",
            "load_n_m",
            "faults",
            "gear_faults",
            "bearing_faults",
            "parameters",
            "seed",
            "files",
        ] {
            m.remove(level);
        }
        walk(String::new(), &Value::Object(m), &mut cells);
    }
    cells
}

/// `index.csv`: a row per run in the series' order; the columns are `run`, `index`, a
/// column per level the series sets (`speed_rpm`, `load_n_m`, `faults` as in the run
/// names, one per parameter by its dotted path), `seed` (every run's), `path` (relative to
/// the series directory), `status` (`ok`, `failed`, `damaged`: committed, but its
/// directory no longer holds what was recorded, or `missing`), `error`, then the
/// report's fields ([`report_cells`]), empty for a run without report.
fn index_csv(series: &Series, by_run: &BTreeMap<String, Outcome>) -> Result<Vec<u8>, csv::Error> {
    let runs = &series.runs;
    let speed = runs.iter().any(|r| r.point.speed_rpm.is_some());
    let load = runs.iter().any(|r| r.point.load_n_m.is_some());
    let faults = runs.iter().any(|r| r.point.faults.is_some());
    let gear_faults = runs.iter().any(|r| r.point.gear_faults.is_some());
    let bearing_faults = runs.iter().any(|r| r.point.bearing_faults.is_some());
    let keys: BTreeSet<&String> = runs
        .iter()
        .flat_map(|r| r.point.parameters.keys())
        .collect();
    let cells: Vec<Vec<(String, String)>> = runs
        .iter()
        .map(|r| match by_run.get(&r.name) {
            Some(Outcome::Ok(ManifestLine { entry: Some(e), .. })) => report_cells(e.get()),
            _ => Vec::new(),
        })
        .collect();
    let mut report_columns: Vec<&str> = Vec::new();
    let mut seen = BTreeSet::new();
    for c in cells.iter().flatten() {
        if seen.insert(c.0.as_str()) {
            report_columns.push(&c.0);
        }
    }
    let mut header: Vec<String> = vec!["run".into(), "index".into()];
    header.extend(speed.then(|| "speed_rpm".to_string()));
    header.extend(load.then(|| "load_n_m".to_string()));
    header.extend(faults.then(|| "faults".to_string()));
    header.extend(gear_faults.then(|| "gear_faults".to_string()));
    header.extend(bearing_faults.then(|| "bearing_faults".to_string()));
    header.extend(keys.iter().map(|k| k.to_string()));
    header.extend(["seed", "path", "status", "error"].map(String::from));
    header.extend(report_columns.iter().map(|c| c.to_string()));
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&header)?;
    let num = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:?}"));
    for (r, cells) in runs.iter().zip(&cells) {
        let line = by_run.get(&r.name);
        let mut row = vec![r.name.clone(), r.index.to_string()];
        row.extend(speed.then(|| num(r.point.speed_rpm)));
        row.extend(load.then(|| num(r.point.load_n_m)));
        row.extend(faults.then(|| {
            r.point
                .faults
                .as_deref()
                .map(SeriesPoint::faults_name)
                .unwrap_or_default()
        }));
        row.extend(gear_faults.then(|| {
            r.point
                .gear_faults
                .as_deref()
                .map(epicycle_params::faults_name)
                .unwrap_or_default()
        }));
        row.extend(bearing_faults.then(|| {
            r.point
                .bearing_faults
                .as_deref()
                .map(epicycle_params::faults_name)
                .unwrap_or_default()
        }));
        row.extend(
            keys.iter()
                .map(|k| num(r.point.parameters.get(*k).copied())),
        );
        row.push(r.scenario.seed.to_string());
        row.push(r.name.clone());
        let (status, error) = match line {
            Some(Outcome::Ok(_)) => ("ok", String::new()),
            Some(Outcome::Failed(l)) => ("failed", l.error.clone().unwrap_or_default()),
            Some(Outcome::Damaged(why)) => ("damaged", why.clone()),
            None => ("missing", String::new()),
        };
        row.push(status.into());
        row.push(error);
        let by_name: BTreeMap<&str, &str> = cells
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        row.extend(
            report_columns
                .iter()
                .map(|c| by_name.get(c).copied().unwrap_or("").to_string()),
        );
        w.write_record(&row)?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}

/// Run the points of `series` (those of `options.shard`) on `options.jobs` threads and
/// commit them at `out`.
///
/// A single run (no `[series]`) is committed at `out` itself, complete or absent, as
/// [`crate::output`] allows (only an absent place, an empty directory or an earlier
/// epicycle result is replaced unless `options.force`; one writer at a time); a failure or
/// `stop` leaves nothing.
///
/// A series resumes: [`Manifest::open`] creates or checks the series directory (a changed
/// definition is refused unless `options.restart`), the runs its manifests list are
/// skipped, and each other run is committed as it finishes ([`commit_point`]) and
/// recorded in the shard's manifest, so an interruption of any kind keeps every finished
/// run. A run that fails is recorded as failed with its error and the others go on (a
/// failure to write stops new runs: the disk would refuse them too); failed runs are tried
/// again by the next call. `stop` ends the runs under way (not recorded) and starts no
/// new one. At the end `series.json` and `index.csv` are rebuilt from every manifest
/// ([`finish`]), whatever happened. Errors: `SeriesInterrupted` after a stop,
/// `SeriesFailed` listing the failed runs of this call, or the error that stopped it.
pub fn run<C: CommitRun>(
    series: &Series,
    out: &Path,
    commit: &C,
    options: &Options,
    progress: &dyn Progress,
) -> Result<SeriesReport<C::Report>, RunnerError> {
    let stop = options.stop;
    let jobs = options.jobs.clamp(1, series.len().max(1));
    series.check_memory(jobs, options.max_memory_bytes)?;
    if !series.is_series() {
        return run_single(series, out, commit, options, progress);
    }
    let shard = options.shard.unwrap_or_default();
    let manifest = Manifest::open(out, series, &shard.label(), options.restart, options.force)?;
    let done = manifest.done()?;
    let mine: Vec<usize> = (0..series.len()).filter(|&i| shard.contains(i)).collect();
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|&i| !done.contains(&series.runs[i].name))
        .collect();
    let already_done = mine.len() - todo.len();
    progress.planned(already_done, mine.len());
    let manifest = Mutex::new(manifest);
    let next = AtomicUsize::new(0);
    // Set when writing fails: no new run starts.
    let halt = AtomicBool::new(false);
    type Slot<R> = Option<Result<RunEntry<R>, RunnerError>>;
    let results: Mutex<Vec<Slot<C::Report>>> = Mutex::new((0..todo.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(todo.len().max(1)) {
            scope.spawn(|| {
                loop {
                    if halt.load(Ordering::SeqCst) || stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let slot = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&i) = todo.get(slot) else {
                        break;
                    };
                    let run = &series.runs[i];
                    progress.started(run);
                    let mut report = |t: f64| {
                        progress.advanced(run, t);
                        !stop.load(Ordering::SeqCst)
                    };
                    let mut result = commit_point(series, i, out, commit, &mut report);
                    let line = match &result {
                        Ok(entry) => Some(ManifestLine::ok(series, entry)),
                        // Stopped, not failed: done again next time.
                        Err(RunnerError::System(SystemError::Interrupted { .. }))
                            if stop.load(Ordering::SeqCst) =>
                        {
                            None
                        }
                        Err(e) => {
                            if matches!(
                                e,
                                RunnerError::Output { .. }
                                    | RunnerError::OutputExists { .. }
                                    | RunnerError::OutputBusy { .. }
                            ) {
                                halt.store(true, Ordering::SeqCst);
                            }
                            Some(ManifestLine::failed(series, i, &e.to_string()))
                        }
                    };
                    if let Some(line) = line {
                        let recorded = line.and_then(|l| match manifest.lock() {
                            Ok(mut m) => m.record(&l),
                            Err(_) => {
                                Err(RunnerError::output(out, "a worker of the series failed"))
                            }
                        });
                        if let Err(e) = recorded {
                            halt.store(true, Ordering::SeqCst);
                            result = Err(e);
                        }
                    }
                    progress.finished(run, result.is_ok());
                    if let Ok(mut r) = results.lock() {
                        r[slot] = Some(result);
                    }
                }
            });
        }
    });
    drop(manifest);
    let state = finish(out, series)?;
    let results = results
        .into_inner()
        .map_err(|_| RunnerError::output(out, "a worker of the series failed"))?;
    let mut runs = Vec::new();
    let mut failed = Vec::new();
    let mut fatal = None;
    let mut interrupted = false;
    for (slot, r) in results.into_iter().enumerate() {
        match r {
            Some(Ok(entry)) => runs.push(entry),
            Some(Err(RunnerError::System(SystemError::Interrupted { .. })))
                if stop.load(Ordering::SeqCst) =>
            {
                interrupted = true
            }
            Some(Err(e)) => {
                let name = series.runs[todo[slot]].name.clone();
                if halt.load(Ordering::SeqCst) && fatal.is_none() && is_write_error(&e) {
                    fatal = Some(e);
                } else {
                    failed.push((name, e.to_string()));
                }
            }
            None => interrupted = true,
        }
    }
    if let Some(e) = fatal {
        return Err(e);
    }
    if interrupted {
        return Err(RunnerError::SeriesInterrupted {
            done: state.ok,
            runs: series.len(),
        });
    }
    if !failed.is_empty() {
        return Err(RunnerError::SeriesFailed {
            failed,
            runs: series.len(),
        });
    }
    Ok(SeriesReport {
        dir: out.to_path_buf(),
        is_series: true,
        runs,
        already_done,
    })
}

fn is_write_error(e: &RunnerError) -> bool {
    matches!(
        e,
        RunnerError::Output { .. }
            | RunnerError::OutputExists { .. }
            | RunnerError::OutputBusy { .. }
    )
}

/// A scenario without a series: one run committed at `out`, complete or absent.
fn run_single<C: CommitRun>(
    series: &Series,
    out: &Path,
    commit: &C,
    options: &Options,
    progress: &dyn Progress,
) -> Result<SeriesReport<C::Report>, RunnerError> {
    output::check_replaceable(out, output::OutputKind::Run, options.force)?;
    let _lock = output::lock(out)?;
    output::clean_stale(out);
    output::probe_writable(out)?;
    progress.planned(0, 1);
    let run = &series.runs[0];
    progress.started(run);
    let mut report = |t: f64| {
        progress.advanced(run, t);
        !options.stop.load(Ordering::SeqCst)
    };
    let result = commit_point(series, 0, out, commit, &mut report);
    progress.finished(run, result.is_ok());
    Ok(SeriesReport {
        dir: out.to_path_buf(),
        is_series: false,
        runs: vec![result?],
        already_done: 0,
    })
}

#[cfg(test)]
mod fault_sets {
    use super::*;
    use epicycle_params::{Config, ConfigSource};

    /// Which teeth there are is the parameter file's: the series checks each fault set
    /// against its gearbox, before the first run, and names the set in the scenario.
    #[test]
    fn a_series_checks_each_fault_set_against_the_parameter_files_gearbox() {
        let text = r#"
name = "gf"
duration_s = 0.2
speed = { points = [[0.0, 1200.0]] }
[series]
load_n_m = [12.0]
gear_faults = [[], [{ kind = "crack", gear = "sun", length_mm = 1.0 }], [{ kind = "missing", gear = "planet", planet = 2, tooth = 3 }]]
bearing_faults = [[], [{ kind = "outer-race", width_mm = 1.0, depth_mm = 0.05 }]]
"#;
        // Which teeth there are is the parameter file's: the series checks each set
        // against its gearbox, before the first run, and names the set in the scenario.
        let series = |text: &str, params: &str| {
            let s = Scenario::parse(text, "gf.toml").unwrap();
            let source = ConfigSource::new("p.toml", params);
            let config = source.parse().unwrap();
            Series::new(&s, &source, &config).err()
        };
        let path = |e: Option<crate::RunnerError>| match e {
            Some(crate::RunnerError::SeriesFaults { error, .. }) => error.path,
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
}
