//! # epicycle-runner
//!
//! The runner of many runs and the owner of their files; the physics of one run is
//! `epicycle-system`'s.
//!
//! - [`output`]: what a result may replace (the kinds of result, [`OutputKind`]), temporary
//!   names beside the destination, one writer per destination, leftovers of dead
//!   processes, flushing to disk, and [`output::write_dir`], a result directory built
//!   under a temporary name and renamed into place;
//! - [`rundir`]: a run directory: the signal files (CSV, NumPy `.npz`, MATLAB `.mat`),
//!   `run.json` and what the caller adds (the figures of `epicycle-report`), complete or
//!   absent;
//! - [`series`]: a scenario's series expanded into checked runs, each simulated and
//!   committed by its index ([`series::commit_point`]), the manifest of each shard, the
//!   recorded files a resume checks, `series.json` and `index.csv` rebuilt from the
//!   manifests, and the worker pool that resumes a series ([`series::run`]); the formats
//!   are in `docs/datasets.md`.

// Series errors carry the parameter file's diagnostic; built once per series, their size on
// the error path does not matter.
#![allow(clippy::result_large_err)]

pub mod output;
pub mod rundir;
pub mod series;

pub use output::OutputKind;
pub use rundir::{Format, signal_set};
pub use series::{CommitRun, PlannedRun, Series};

use epicycle_system::SystemError;

/// Why a series (or a single run) could not be planned, run or written.
#[derive(Debug, thiserror::Error)]
pub enum RunnerError {
    /// A run could not be built or did not finish.
    #[error(transparent)]
    System(#[from] SystemError),
    /// A result file could not be written.
    #[error("cannot write `{path}`: {message}")]
    Output {
        /// The file or directory.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// The destination holds something epicycle did not write.
    #[error("`{path}` exists and is {what}: nothing was written")]
    OutputExists {
        /// The destination.
        path: String,
        /// What is there.
        what: String,
    },
    /// Another process is writing to the destination.
    #[error("`{path}` is being written by process {pid}: nothing was written")]
    OutputBusy {
        /// The destination.
        path: String,
        /// The process holding its lock.
        pid: u32,
    },
    /// The recordings would not fit in the memory allowed.
    #[error(
        "the recordings would take {:.1} MB at once ({jobs} run(s) at a time), above the limit of {:.1} MB: shorten the run or the recorded window (output.from_s), record fewer channels (output.channels) or at a lower rate, run fewer at once (--jobs), or raise the limit (--max-memory, EPICYCLE_MAX_MEMORY)",
        bytes / 1e6,
        limit / 1e6
    )]
    TooLarge {
        /// Bytes the recordings would take.
        bytes: f64,
        /// The limit [bytes].
        limit: f64,
        /// Runs at a time.
        jobs: usize,
    },
    /// A series stopped on request before all its runs had started (the runs finished
    /// are kept: the same series into the same directory resumes).
    #[error("interrupted with {done} of {runs} runs done: the finished runs are kept")]
    SeriesInterrupted {
        /// Runs finished (over every shard).
        done: usize,
        /// Runs in the series.
        runs: usize,
    },
    /// Runs of a series failed; the others were run and kept, and `index.csv` lists the
    /// failures with their errors.
    #[error("{} of {runs} runs failed:\n{}", failed.len(), failed.iter().map(|(n, e)| format!("  {n}: {e}")).collect::<Vec<_>>().join("\n"))]
    SeriesFailed {
        /// (run name, error) of each failed run, in the series' order.
        failed: Vec<(String, String)>,
        /// Runs in the series.
        runs: usize,
    },
    /// The destination holds a series of another definition (or a result that is no
    /// resumable series): resuming into it would mix two data sets.
    #[error("`{path}` holds {what}: nothing was run")]
    SeriesChanged {
        /// The series directory.
        path: String,
        /// What is there, and what differs from this series.
        what: String,
    },
    /// A shard (`K/N`) or manifest label that cannot be used.
    #[error("bad shard `{text}`: {reason}")]
    BadShard {
        /// What was given.
        text: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A series' parameter values make a parameter set the rules refuse.
    #[error("the series' parameters {levels} do not make a valid parameter set")]
    SeriesParameters {
        /// The point's levels, e.g. `mesh_error.planet_runout_um = 40`.
        levels: String,
        /// What the parameter file's rules say.
        #[source]
        error: Box<epicycle_params::ConfigError>,
    },
    /// A series' fault set does not fit the gearbox of the parameter file (a tooth it does
    /// not have, a crack through its tooth, missing teeth that leave no load path).
    #[error("the series' fault set at {levels} does not fit the parameter file's gearbox: `{}`: {}", .error.path, .error.rule)]
    SeriesFaults {
        /// The point's levels.
        levels: String,
        /// The rule, its path in the scenario file (`series.gear_faults.2.0.tooth`).
        error: epicycle_params::FieldError,
    },
    /// Two points of a series would write the same run directory.
    #[error("two runs of the series are both named `{name}` ({first}; {second})")]
    DuplicateRun {
        /// The directory name.
        name: String,
        /// The first point's levels.
        first: String,
        /// The second point's levels.
        second: String,
    },
    /// A run index past the end of the series.
    #[error("the series has {runs} runs; there is no run {index}")]
    NoSuchRun {
        /// The index asked for (0-based).
        index: usize,
        /// Runs in the series.
        runs: usize,
    },
}

impl RunnerError {
    /// How to fix it, where the error knows (the shells print it under the message).
    pub fn help(&self) -> Option<String> {
        match self {
            RunnerError::System(e) => e.help(),
            RunnerError::SeriesInterrupted { .. } => {
                Some("run the same command again to resume: only the missing runs are run".into())
            }
            RunnerError::SeriesFailed { .. } => Some(
                "the other runs are kept, and index.csv lists every run's status; the same \
                 command runs the failed ones again"
                    .into(),
            ),
            RunnerError::SeriesChanged { .. } => Some(
                "restart the series there (`--restart`; Python: `restart=True`), which removes \
                 what it holds and starts over; or write to another directory"
                    .into(),
            ),
            RunnerError::SeriesFaults { error, .. } => Some(error.help.clone()),
            RunnerError::OutputExists { .. } => Some(
                "choose another folder, or replace it with --force (Python: force=True)".into(),
            ),
            _ => None,
        }
    }

    /// The parameter this error is about, to be pointed at in the parameter file
    /// (see [`SystemError::field`]).
    pub fn field(&self) -> Option<epicycle_params::FieldError> {
        match self {
            RunnerError::System(e) => e.field(),
            _ => None,
        }
    }

    /// A result file or directory at `path` could not be written: `message` says why.
    pub fn output(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        RunnerError::Output {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}
