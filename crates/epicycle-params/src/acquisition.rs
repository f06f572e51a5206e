//! Acquisition groups (`[[acquisition]]`): the data-acquisition modules a rig samples its
//! sensors with, each at its own rate.
//!
//! A sensor that names a group (`group = "..."`) is recorded at the group's rate, in a
//! signal file of its own (`signals-<group>.npz`, ...); a sensor without one is recorded
//! at the run's output rate beside the model's channels. A group's rate is the output rate
//! divided by a whole number: the group's channels are decimated from the output rate by
//! the recorder's anti-alias filter (`docs/sensors.md`, "Acquisition").

use serde::{Deserialize, Serialize};

/// One acquisition group (`[[acquisition]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AcquisitionGroup {
    /// The group's name, which its sensors give as `group` and its signal files carry
    /// (`signals-<name>.npz`): letters, digits and `_`, starting with a letter; unique.
    pub name: String,
    /// Sample rate of the group's channels [Hz]: the run's output rate divided by a
    /// whole number (1 included).
    pub rate_hz: f64,
}
