//! # epicycle-system
//!
//! The coupled electromechanical drive chain and what it takes to run it:
//!
//! - [`system`]: supply, control and motor coupled through the motor-sun shaft to the
//!   planetary gearbox and through the carrier-load shaft to the load (Eq. 29); one
//!   piecewise-smooth system for the integrator, with the state layout documented there;
//! - [`scenario`]: scenarios as TOML files (speed reference, load, faults, supply, solver,
//!   outputs) and the paper's cases built in;
//! - [`run`]: initial conditions (from rest or from the operating point), the fixed-step
//!   integration with the inverter's switching instants as events, divergence checks;
//! - [`multirate`]: the default scheme: the electrical states stop at every switching
//!   instant, the mechanics take the regular step;
//! - [`output`]: what a result may replace, temporary names, one writer per destination;
//! - [`series`]: a scenario's series expanded into runs, run on a pool of workers, each
//!   run's directory committed as it finishes (what is written is up to the caller:
//!   `epicycle-report` writes the signal files and figures), with a manifest per shard so
//!   that an interrupted series resumes, and `series.json` and `index.csv` rebuilt from
//!   the manifests;
//! - [`seed`]: what a run's seed changes (the phases of the mesh errors and runouts);
//! - [`channels`]: the channel table (name, unit, meaning, how each value is read), the
//!   one source of every channel list;
//! - [`analog`]: the recorder's analog anti-alias filter on the electrical channels,
//!   integrated with the electrical states before they are sampled;
//! - [`record`]: the digital anti-alias filtering and decimation to the output rate;
//! - [`sensors`]: the parameter file's sensors (`[[sensors]]`), each a channel of its own:
//!   accelerometers and current, voltage and torque transducers sampled on the solver
//!   grid before the decimation, encoders' held speed readings sampled at the output
//!   instants past it.

// Scenario errors carry the file text for their diagnostic; built once per run, their size
// on the error path does not matter.
#![allow(clippy::result_large_err)]

pub mod acquisition;
pub mod analog;
pub mod angle;
pub mod channels;
pub mod multirate;
pub mod output;
pub mod record;
pub mod run;
pub mod scenario;
pub mod seed;
pub mod sensors;
pub mod series;
pub mod system;

pub use channels::{Channel, is_known_channel};
pub use run::{Recording, simulate};
pub use scenario::{Scenario, Scheme};
pub use system::DriveTrain;

/// Why a run cannot be made or did not finish.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    /// The gearbox parameters are invalid.
    #[error(transparent)]
    Planetary(#[from] epicycle_planetary::PlanetaryError),
    /// The motor or drive parameters are invalid.
    #[error(transparent)]
    Drive(#[from] epicycle_drive::DriveError),
    /// A sensor of the parameter file cannot be recorded: its name is taken by another
    /// channel, or its resonance lies above the solver grid's Nyquist frequency.
    #[error("{}: {}", .0.path, .0.rule)]
    Sensor(epicycle_params::FieldError),
    /// The solver's step is too long for the model: RK4 is unstable on the gearbox's
    /// fastest mode (`path` names the step, the rule gives the longest stable one).
    #[error("{}: {}", .0.path, .0.rule)]
    Step(epicycle_params::FieldError),
    /// A scenario's channel list names what the run does not record: neither a channel of
    /// the recorder nor a sensor of the parameters.
    #[error(
        "output.channels.{index}: unknown channel `{name}`, neither a channel of the recorder (`epicycle scenarios --channels`) nor a sensor of the parameters ({sensors}){}",
        .nearest.as_ref().map_or(String::new(), |n| format!("; did you mean `{n}`?"))
    )]
    UnknownChannel {
        /// Its place in the list.
        index: usize,
        /// The name.
        name: String,
        /// The parameters' sensors, listed (or "none").
        sensors: String,
        /// The channel or sensor with the nearest name, if one is near.
        nearest: Option<String>,
    },
    /// The solution diverged.
    #[error("the simulation diverged at t = {time:.6} s: {reason}")]
    Diverged {
        /// Time [s].
        time: f64,
        /// What was seen.
        reason: String,
        /// What to try.
        suggestion: String,
    },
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
    /// Stopped on request (Ctrl-C).
    #[error("interrupted at t = {time:.3} s")]
    Interrupted {
        /// Time [s].
        time: f64,
    },
    /// A series stopped on request before all its runs had started (the runs finished
    /// are kept: the same series into the same directory resumes).
    #[error("interrupted after {done} of {runs} runs")]
    SeriesInterrupted {
        /// Runs finished (over every shard).
        done: usize,
        /// Runs in the series.
        runs: usize,
    },
    /// Runs of a series failed; the others were run and kept, and `index.csv` lists the
    /// failures with their errors.
    #[error("{} of {runs} runs of the series failed: {}", failed.len(), failed.iter().map(|(n, e)| format!("{n}: {e}")).collect::<Vec<_>>().join("; "))]
    SeriesFailed {
        /// (run name, error) of each failed run, in the series' order.
        failed: Vec<(String, String)>,
        /// Runs in the series.
        runs: usize,
    },
    /// The destination holds a series of another definition (or a result that is no
    /// resumable series): resuming into it would mix two data sets.
    #[error(
        "`{path}` holds {what}: nothing was run. Restart the series there (`--restart`, `restart=True`), which removes what it holds, or write to another directory"
    )]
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

impl SystemError {
    /// A result file or directory at `path` could not be written: `message` says why.
    pub fn output(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        SystemError::Output {
            path: path.display().to_string(),
            message: message.to_string(),
        }
    }
}
