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
pub mod profile;
pub mod record;
pub mod run;
pub mod scenario;
pub mod seed;
pub mod sensors;
pub mod system;

pub use channels::{Channel, is_known_channel};
pub use run::{Recording, check_channels, recording_bytes, simulate};
pub use scenario::SeriesPoint;
pub use scenario::{Scenario, Scheme};
pub use seed::seeded;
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
    #[error("`{}`: {}", .0.path, .0.rule)]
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
    /// Stopped on request (Ctrl-C).
    #[error("interrupted at t = {time:.3} s")]
    Interrupted {
        /// Time [s].
        time: f64,
    },
}

impl SystemError {
    /// The parameter this error is about, to be pointed at in the parameter file the run
    /// was built from (`ConfigSource::locate`); `None` for errors that are not about one
    /// parameter of that file (the step is the scenario's).
    pub fn field(&self) -> Option<epicycle_params::FieldError> {
        match self {
            SystemError::Planetary(p) => Some(p.field().clone()),
            SystemError::Sensor(f) => Some(f.clone()),
            SystemError::Drive(epicycle_drive::DriveError::Invalid { path, rule, help }) => Some(
                epicycle_params::FieldError::new(path.clone(), rule.clone(), help.clone()),
            ),
            _ => None,
        }
    }

    /// How to fix it, where the error knows (the shells print it under the message).
    pub fn help(&self) -> Option<String> {
        match self {
            SystemError::Step(f) => Some(f.help.clone()),
            SystemError::Diverged { suggestion, .. } => Some(suggestion.clone()),
            SystemError::UnknownChannel { .. } => Some(
                "list a channel of `epicycle scenarios --channels --config FILE` \
                 (Python: `epicycle.channels(config)`), or define the sensor in [[sensors]]"
                    .into(),
            ),
            SystemError::Interrupted { .. } => {
                Some("nothing was written: run the same command again to start over".into())
            }
            _ => None,
        }
    }
}
