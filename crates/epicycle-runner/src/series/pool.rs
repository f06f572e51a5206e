//! Running a series: what a finished run leaves ([`CommitRun`]), progress, the options
//! and shards of a run of the series, one point committed ([`commit_point`]) and the pool
//! of workers ([`run`]).

use super::*;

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

pub(super) fn is_write_error(e: &RunnerError) -> bool {
    matches!(
        e,
        RunnerError::Output { .. }
            | RunnerError::OutputExists { .. }
            | RunnerError::OutputBusy { .. }
    )
}

/// A scenario without a series: one run committed at `out`, complete or absent.
pub(super) fn run_single<C: CommitRun>(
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
