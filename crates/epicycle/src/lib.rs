//! # epicycle
//!
//! The library entry both shells call: the command line (`epicycle-cli`) and the Python
//! package (`epicycle-python`) parse their arguments, call these functions and present
//! what they return; neither assembles a run itself.
//!
//! - [`scenario`]: a scenario by built-in name or file ([`scenario::load`]), and the
//!   fields a shell may replace, checked once ([`Overrides`]), their errors naming the
//!   shell's own argument ([`Shell`]);
//! - [`parameters`]: a parameter set from the defaults, a file or text, checked with the
//!   gear set built from it, and where its errors point ([`Parameters`]);
//! - [`analysis`]: an analysis as a user asks for it ([`AnalysisRequest`]) and the
//!   options it makes with the parameters, the sensor angle from a run's `run.json`;
//! - [`memory`]: the one memory-limit policy (the shell's option, else
//!   `EPICYCLE_MAX_MEMORY`, else half of the machine's memory), which the readers keep
//!   to as well;
//! - [`Error`]: what these calls refuse, with its help; the library crates' own errors
//!   ([`RunnerError`], [`StudyError`], [`ConfigError`]) carry their help too
//!   (`help()`), so that a shell only renders.
//!
//! The physics of one run is `epicycle-system`'s, the runner of many runs and their files
//! `epicycle-runner`'s, the studies and figures `epicycle-report`'s; the types a caller
//! meets are re-exported here.

// Configuration errors carry the file text for their diagnostic; built once per call,
// their size on the error path does not matter.
#![allow(clippy::result_large_err)]

pub mod analysis;
pub mod memory;
pub mod parameters;
pub mod scenario;

pub use analysis::{AnalysisRequest, Tsa};
pub use epicycle_params::{Config, ConfigError, ConfigSource, FieldError};
pub use epicycle_report::{RunDirWriter, RunReport, StudyError};
pub use epicycle_runner::{RunnerError, Series};
pub use epicycle_system::{Recording, Scenario, SystemError};
pub use parameters::Parameters;
pub use scenario::{Overrides, Shell};

/// What the front door refuses.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A scenario named neither a built-in one nor an existing file.
    #[error("`{name}` is neither a built-in scenario nor a file")]
    UnknownScenario {
        /// What was given.
        name: String,
    },
    /// A file that could not be read.
    #[error("cannot read `{path}`: {message}")]
    Read {
        /// The file.
        path: String,
        /// What the system said.
        message: String,
    },
    /// A scenario or parameter text that breaks a rule (located in its text).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Fields a shell set that break a rule: every rule broken, each with its fix naming
    /// the shell's argument.
    #[error("{}", .0.iter().map(|e| format!("`{}`: {}", e.path, e.rule)).collect::<Vec<_>>().join("\n"))]
    Fields(Vec<FieldError>),
    /// A memory limit that is not a size.
    #[error("{0}")]
    Memory(String),
}

impl Error {
    /// How to fix it, where the error knows (the shells print it under the message).
    pub fn help(&self) -> Option<String> {
        match self {
            Error::UnknownScenario { .. } => Some(format!(
                "built-in scenarios: {}; or give the path of a scenario file",
                scenario::built_in_names().join(", ")
            )),
            Error::Fields(errors) => errors.first().map(|e| e.help.clone()),
            Error::Memory(_) => Some("set EPICYCLE_MAX_MEMORY to e.g. 8G, or unset it".into()),
            Error::Read { .. } | Error::Config(_) => None,
        }
    }
}
