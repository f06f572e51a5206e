//! # epicycle-params
//!
//! One TOML schema for the whole electromechanical drive chain of a planetary gearbox:
//! gear set, planets, meshes and mesh errors, bearings and supports, shafts, load, motor
//! and drive. The paper's Tables 1 and 2 (and documented assumptions for what it leaves
//! out) are the built-in default system, [`Config::default`]; a user file overrides any
//! subset of it.
//!
//! Values are given at this edge in the units a user expects (mm, um, deg, mH, rpm, kW),
//! named in the key (`module_mm`, `clearance_um`); the model crates convert them to SI
//! once, when they build their models.
//!
//! Errors point at the field: [`load_str`] and [`load_file`] return a [`ConfigError`]
//! that carries the source text and the byte span of the offending key or value, with a
//! help text that says how to fix it (a [`miette::Diagnostic`]). Rules that need more
//! than one field (coaxiality, assembly) live in the model crates and report a
//! [`FieldError`], which [`ConfigSource::locate`] turns into the same kind of diagnostic.
//!
//! ```
//! let cfg = epicycle_params::load_str("[gear]\nmodule_mm = 2.5\n", "user.toml").unwrap();
//! assert_eq!(cfg.gear.module_mm, 2.5);
//! assert_eq!(cfg.gear.sun.teeth, 17); // untouched values keep the paper's defaults
//! ```

// A ConfigError carries the file text for its diagnostic; it is built at most once per run,
// so its size on the error path does not matter.
#![allow(clippy::result_large_err)]

mod acquisition;
mod checked;
mod drive;
mod error;
mod faults;
mod gear;
mod motor;
mod sensors;
mod source;
mod support;
mod validate;

pub use acquisition::AcquisitionGroup;
pub use checked::Checked;
pub use drive::{Drive, Gains, Grid, SupplyKind, Tuning, VoltsPerHertz};
pub use error::{ConfigError, FieldError};
pub use faults::{
    BearingDefectKind, BearingFault, Chip, Crack, CrackFront, DefectProfile, FAULT_KINDS,
    FaultField, FaultKind, FaultyGear, Flank, GearFault, Missing, Spall, ToothLocation,
    faults_name,
};
pub use gear::{Gear, GearSet, Mesh, MeshError, Planets, StiffnessModel};
pub use motor::Motor;
pub use sensors::{
    Bandwidth, Clock, EncoderShaft, HighPass, LineVoltage, PathWindow, Phase, Resonance, Sensor,
    SensorDirection, SensorKind, SensorShaft, TorqueShaft,
};
pub use source::ConfigSource;
pub use support::{BearingModel, Carrier, Load, Shaft, Shafts, SunBearing, Support, Supports};

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The complete default parameter file, with the unit and meaning of every value as
/// comments (what `epicycle params` prints). Parsing it gives [`Config::default`].
pub const DEFAULTS_TOML: &str = include_str!("defaults.toml");

/// Every parameter of the drive chain. See [`DEFAULTS_TOML`] for the annotated values.
///
/// [`Config::default`] is the paper's system: it is parsed from [`DEFAULTS_TOML`], the one
/// place where the default values are written. (The nested structs' own `Default` impls
/// are all-zero placeholders used only while a user file's structure is checked.)
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Gear set: tooth system, material and the sun, planet and ring gears.
    #[serde(default)]
    pub gear: GearSet,
    /// The carrier.
    #[serde(default)]
    pub carrier: Carrier,
    /// Number and positions of the planets.
    #[serde(default)]
    pub planets: Planets,
    /// Mesh stiffness model and damping.
    #[serde(default)]
    pub mesh: Mesh,
    /// Mesh errors (Eq. 14).
    #[serde(default)]
    pub mesh_error: MeshError,
    /// The sun's rolling bearing (Eq. 10-13).
    #[serde(default)]
    pub sun_bearing: SunBearing,
    /// Linear supports of every body.
    #[serde(default)]
    pub supports: Supports,
    /// Motor-sun and carrier-load shafts (Eq. 29).
    #[serde(default)]
    pub shafts: Shafts,
    /// Load inertia.
    #[serde(default)]
    pub load: Load,
    /// Induction motor (Table 2).
    #[serde(default)]
    pub motor: Motor,
    /// Supply, inverter and control.
    #[serde(default)]
    pub drive: Drive,
    /// Damaged gear teeth (`[[gear_faults]]`); none: a healthy gear set.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gear_faults: Vec<GearFault>,
    /// Local defects of the sun bearing (`[[bearing_faults]]`); none: a healthy bearing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bearing_faults: Vec<BearingFault>,
    /// Measurement sensors (`[[sensors]]`), each recorded as a channel named after it
    /// (`docs/sensors.md`); the defaults' two, a ring accelerometer and a motor encoder,
    /// unless the file gives its own (`sensors = []`: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub sensors: Vec<Sensor>,
    /// Acquisition groups (`[[acquisition]]`): sample rates of their own for the sensors
    /// that name them; none: every sensor at the run's output rate (`docs/sensors.md`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub acquisition: Vec<AcquisitionGroup>,
}

impl Default for Config {
    fn default() -> Self {
        static DEFAULTS: std::sync::LazyLock<Config> = std::sync::LazyLock::new(|| {
            toml::from_str(DEFAULTS_TOML).expect("the built-in defaults parse (tested)")
        });
        DEFAULTS.clone()
    }
}

impl Config {
    /// Check every single-field and simple cross-field rule; return all violations.
    pub fn check(&self) -> Vec<FieldError> {
        validate::check(self)
    }

    /// Serialise to TOML (without comments). Used for `run.json`-style records.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Config always serialises")
    }
}

/// Parse a user file's text (`name` is used in messages), overlaying it on the defaults,
/// and validate it.
pub fn load_str(text: &str, name: &str) -> Result<Config, ConfigError> {
    let source = ConfigSource::new(name, text);
    source.parse()
}

/// Read, parse and validate a user file.
pub fn load_file(path: &Path) -> Result<Config, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    load_str(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests;
