//! Series of runs: a scenario's `[series]` expanded into its points (every combination of
//! speeds, loads, inverter-fault sets and parameter values), each point's scenario and
//! parameters built and checked before the first run, and a pool of workers that runs the
//! points and commits each run's directory as soon as it has finished.
//!
//! The unit of work is one point ([`Series::simulate_point`]): what a cluster task or a
//! Python call runs. [`run`] runs them all on `jobs` threads; what a finished run leaves
//! on disk is up to a [`CommitRun`] (the signal files, `run.json` and figures of
//! `epicycle-report`), so this crate writes no signal file itself.
//!
//! On disk a series is one directory: a run directory per point, named by its levels
//! ([`SeriesPoint::dir_name`]), and `series.json` listing every run's levels and report.
//! It is built under a temporary name beside its destination and renamed into place when
//! every run has finished, so a series directory is complete or absent. A scenario without
//! a series is one run, committed at the destination itself.

use crate::SystemError;
use crate::output;
use crate::run::{Recording, recording_bytes, simulate};
use crate::scenario::{Scenario, SeriesPoint};
use epicycle_params::{Config, ConfigSource};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// One run of a series: its levels, and the scenario and parameters they make.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Position in the series (0-based, in the series' order).
    pub index: usize,
    /// The levels of this run.
    pub point: SeriesPoint,
    /// The scenario with the levels in place (no series of its own).
    pub scenario: Scenario,
    /// The parameters: the file's, with the point's parameter values in place.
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
}

impl Series {
    /// Expand `scenario`'s series over the parameters of `source` (already parsed as
    /// `config`). Every point's parameter set is built and checked here, and run names
    /// must be unique, so a series that cannot run fails before its first run.
    pub fn new(
        scenario: &Scenario,
        source: &ConfigSource,
        config: &Config,
    ) -> Result<Self, SystemError> {
        let points = scenario.series_points();
        let mut runs: Vec<PlannedRun> = Vec::with_capacity(points.len());
        for (index, point) in points.into_iter().enumerate() {
            let config = if point.parameters.is_empty() {
                config.clone()
            } else {
                let values: Vec<(&str, f64)> = point
                    .parameters
                    .iter()
                    .map(|(k, v)| (k.as_str(), *v))
                    .collect();
                source
                    .parse_with(&values)
                    .map_err(|error| SystemError::SeriesParameters {
                        levels: point.label().trim_start_matches("at ").to_string(),
                        error: Box::new(error),
                    })?
            };
            let name = point.dir_name();
            if let Some(first) = runs.iter().find(|r| r.name == name) {
                return Err(SystemError::DuplicateRun {
                    name,
                    first: first.point.label(),
                    second: point.label(),
                });
            }
            let title = format!("{} {}", scenario.name, point.label())
                .trim_end()
                .to_string();
            runs.push(PlannedRun {
                index,
                scenario: scenario.at_point(&point),
                point,
                config,
                name,
                title,
            });
        }
        Ok(Self {
            runs,
            is_series: scenario.series.is_some(),
        })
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
    /// `limit_bytes` (`SystemError::TooLarge`): the largest run's samples times channels
    /// times 8, `jobs` times.
    pub fn check_memory(&self, jobs: usize, limit_bytes: f64) -> Result<(), SystemError> {
        let largest = self
            .runs
            .iter()
            .map(|r| recording_bytes(&r.scenario, r.config.planets.count as usize))
            .fold(0.0, f64::max);
        if largest * jobs as f64 > limit_bytes {
            return Err(SystemError::TooLarge {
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
    ) -> Result<(Recording, f64), SystemError> {
        let run = self.runs.get(index).ok_or(SystemError::NoSuchRun {
            index,
            runs: self.runs.len(),
        })?;
        let t0 = Instant::now();
        let rec = simulate(&run.config, &run.scenario, progress)?;
        Ok((rec, t0.elapsed().as_secs_f64()))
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
    ) -> Result<Self::Report, SystemError>;
}

/// Progress of a series, called from the worker threads.
pub trait Progress: Sync {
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

/// One finished run of a series.
#[derive(Debug, Clone, Serialize)]
pub struct RunEntry<R> {
    /// Directory name within the series.
    pub run: String,
    /// "load-series at 12 N m" ([`PlannedRun::title`]).
    #[serde(skip)]
    pub title: String,
    /// Its levels.
    #[serde(flatten)]
    pub point: SeriesPoint,
    /// Where its directory is now.
    #[serde(skip)]
    pub dir: PathBuf,
    /// What the commit reported.
    #[serde(flatten)]
    pub report: R,
}

/// A finished series: every run, in the series' order.
#[derive(Debug, Clone)]
pub struct SeriesReport<R> {
    /// The series (or single run) directory.
    pub dir: PathBuf,
    /// Whether `dir` is a series directory (with `series.json`).
    pub is_series: bool,
    /// The runs.
    pub runs: Vec<RunEntry<R>>,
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
}

/// Run every point of `series` on `options.jobs` threads and commit the results at `out`.
///
/// Before the first run the destination is checked ([`crate::output`]: only an absent
/// place, an empty directory or an earlier epicycle result is replaced unless
/// `options.force`; its folder must take new files; no other process may be writing
/// there), and temporary directories that dead processes left beside it are removed. A
/// run that fails stops new runs from starting (those under way finish) and the series
/// leaves nothing; so does `stop`, which also ends the runs under way. The first error in
/// the series' order is returned. Once every run has finished, the result is committed
/// even if `stop` is set meanwhile.
pub fn run<C: CommitRun>(
    series: &Series,
    out: &Path,
    commit: &C,
    options: &Options,
    progress: &dyn Progress,
) -> Result<SeriesReport<C::Report>, SystemError> {
    let stop = options.stop;
    let jobs = options.jobs.clamp(1, series.len().max(1));
    series.check_memory(jobs, options.max_memory_bytes)?;
    output::check_replaceable(out, options.force)?;
    let _lock = output::lock(out)?;
    output::clean_stale(out);
    output::probe_writable(out)?;
    let staging = if series.is_series() {
        Some(staging_dir(out)?)
    } else {
        None
    };
    let dirs: Vec<PathBuf> = series
        .runs()
        .iter()
        .map(|r| match &staging {
            Some(s) => s.join(&r.name),
            None => out.to_path_buf(),
        })
        .collect();
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    // The runs are independent: each worker takes the next one and commits it as soon as
    // it has finished, so no more than `jobs` recordings are held at a time however long
    // the series.
    type Slot<R> = Option<Result<R, SystemError>>;
    let results: Mutex<Vec<Slot<C::Report>>> =
        Mutex::new((0..series.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| {
                loop {
                    if failed.load(Ordering::SeqCst) || stop.load(Ordering::SeqCst) {
                        break;
                    }
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(run) = series.runs().get(i) else {
                        break;
                    };
                    progress.started(run);
                    let mut report = |t: f64| {
                        progress.advanced(run, t);
                        !stop.load(Ordering::SeqCst)
                    };
                    let result = series
                        .simulate_point(i, &mut report)
                        .and_then(|(rec, wall)| commit.commit(run, &rec, wall, &dirs[i]));
                    if result.is_err() {
                        failed.store(true, Ordering::SeqCst);
                    }
                    progress.finished(run, result.is_ok());
                    if let Ok(mut r) = results.lock() {
                        r[i] = Some(result);
                    }
                }
            });
        }
    });
    let discard = || {
        if let Some(s) = &staging {
            let _ = std::fs::remove_dir_all(s);
        }
    };
    let results = match results.into_inner() {
        Ok(r) => r,
        Err(_) => {
            discard();
            return Err(SystemError::output(out, "a worker of the series failed"));
        }
    };
    let mut reports = Vec::with_capacity(results.len());
    let mut missing = false;
    for r in results {
        match r {
            Some(Ok(rep)) => reports.push(rep),
            Some(Err(e)) => {
                discard();
                return Err(e);
            }
            None => missing = true,
        }
    }
    if missing {
        discard();
        return Err(SystemError::SeriesInterrupted {
            done: reports.len(),
            runs: series.len(),
        });
    }
    let runs: Vec<RunEntry<C::Report>> = series
        .runs()
        .iter()
        .zip(reports)
        .map(|(r, report)| RunEntry {
            run: r.name.clone(),
            title: r.title.clone(),
            point: r.point.clone(),
            dir: match &staging {
                Some(_) => out.join(&r.name),
                None => out.to_path_buf(),
            },
            report,
        })
        .collect();
    if let Some(s) = &staging {
        let p = s.join("series.json");
        let written = serde_json::to_string_pretty(&runs)
            .map_err(|e| e.to_string())
            .and_then(|text| std::fs::write(&p, text + "\n").map_err(|e| e.to_string()));
        if let Err(e) = written {
            discard();
            return Err(SystemError::output(&p, e));
        }
        output::commit(s, out, options.force)?;
    }
    Ok(SeriesReport {
        dir: out.to_path_buf(),
        is_series: staging.is_some(),
        runs,
    })
}

/// A fresh temporary directory beside `out`, where the series is built.
fn staging_dir(out: &Path) -> Result<PathBuf, SystemError> {
    let tmp = output::beside(out, "partial");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).map_err(|e| SystemError::output(&tmp, e))?;
    Ok(tmp)
}
