//! # epicycle-system
//!
//! The physics of one run of the coupled electromechanical drive chain, from its
//! scenario to its recorded signals; running many runs and writing their files is
//! `epicycle-runner`'s. A run is [`simulate`]`(config, scenario, progress)`, which returns
//! a [`Recording`]. The modules, in the order of the chain:
//!
//! - `scenario.rs`: scenarios as TOML files ([`Scenario`]: speed reference, load, faults,
//!   supply, solver, outputs; [`BUILT_IN`] the paper's cases), and the points of a
//!   `[series]` ([`SeriesPoint`]); `profile.rs` the piecewise-linear [`Profile`] of the
//!   speed reference and the load torque and the load model ([`LoadSpec`]);
//! - `system.rs`: supply, control and motor coupled through the motor-sun shaft to the
//!   planetary gearbox and through the carrier-load shaft to the load (Eq. 29); one
//!   piecewise-smooth system for the integrator ([`DriveTrain`]), with the state layout
//!   documented there;
//! - `run.rs`: initial conditions (from rest or from the operating point), the fixed-step
//!   integration with the inverter's switching instants as events, the step's stability
//!   check, divergence checks, and what a run records ([`Recording`]);
//!   `multirate.rs` the default scheme: the electrical states stop at every switching
//!   instant, the mechanics take the regular step;
//! - `seed.rs`: what a run's seed changes (the phases of the mesh errors and runouts,
//!   [`seeded`]);
//! - `channels.rs`: the channel table ([`Channel`]: name, unit, meaning, how each value
//!   is read), the one source of every channel list ([`channels`], [`sensor_channels`]);
//! - `analog.rs`: the recorder's analog anti-alias filter on the electrical channels,
//!   integrated with the electrical states before they are sampled; `record.rs` the
//!   digital anti-alias filtering and decimation to the output rate;
//! - `sensors.rs`: the parameter file's sensors (`[[sensors]]`), each a channel of its
//!   own: accelerometers and current, voltage and torque transducers sampled on the
//!   solver grid before the decimation, encoders' held speed readings sampled at the
//!   output instants past it; `angle.rs` their angle reduction;
//! - `acquisition.rs`: what the data acquisition does after the recorder (groups at
//!   their own rates, noise, the ADC: [`Group`], [`Acquired`]).
//!
//! The modules are private. Behind the feature `internals` (the crate's own benches and
//! tests), [`internals`] gives the integrator, filter, decimator and sensor parts they
//! measure one by one.

// Scenario errors carry the file text for their diagnostic; built once per run, their size
// on the error path does not matter.
#![allow(clippy::result_large_err)]

mod acquisition;
mod analog;
mod angle;
mod channels;
mod multirate;
mod profile;
mod record;
mod run;
mod scenario;
mod seed;
mod sensors;
mod system;

pub use acquisition::{Acquired, Adc, Group};
pub use channels::{Channel, MAX_PLANETS, channels, is_known_channel, sensor_channels};
pub use profile::{LoadModel, LoadSpec, Profile};
pub use run::{Recording, check_channels, recording_bytes, simulate};
pub use scenario::{
    BUILT_IN, Initial, OutputSpec, Scenario, Scheme, SeriesPoint, SeriesSpec, SolverSpec,
};
pub use seed::seeded;
pub use system::DriveTrain;

/// The parts of a run the crate's benches and tests measure one by one: the drive train's
/// construction and start state, the multirate integrator, the analog filter's stages,
/// the decimator, the sensors, a state's snapshot.
#[cfg(feature = "internals")]
pub mod internals {
    pub use crate::analog::{Analog, INPUTS, Stages, butterworth_magnitude};
    pub use crate::multirate::Multirate;
    pub use crate::record::Decimator;
    pub use crate::run::{build, initial_state};
    pub use crate::sensors::*;
    pub use crate::system::Snapshot;
}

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
                Some("no run directory was written; the same command starts the run again".into())
            }
            _ => None,
        }
    }
}
