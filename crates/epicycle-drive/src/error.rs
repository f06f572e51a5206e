//! Typed errors of the drive crate.

use epicycle_params::FieldError;
use miette::Diagnostic;
use thiserror::Error;

/// Why a drive cannot be built or run.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum DriveError {
    /// A parameter breaks a rule; `path` names the field in the TOML file.
    #[error("invalid value for `{path}`: {rule}")]
    #[diagnostic(code(drive::invalid))]
    Invalid {
        /// Dotted path of the field, e.g. `drive.pwm_frequency_hz`.
        path: String,
        /// The rule and the offending value.
        rule: String,
        /// How to fix it.
        #[help]
        help: String,
    },
    /// A fault specification that cannot be parsed.
    #[error("cannot read the fault specification `{item}`: {reason}")]
    #[diagnostic(
        code(drive::fault_spec),
        help(
            "write faults as LEG-SWITCH@TIME, comma-separated, e.g. `a-lower@1.0,b-arm@2.5`; LEG is a, b or c, SWITCH is upper, lower or arm (both), TIME in seconds"
        )
    )]
    FaultSpec {
        /// The offending item.
        item: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The requested combination is not modelled.
    #[error("{0}")]
    #[diagnostic(code(drive::unsupported))]
    Unsupported(String),
}

impl From<FieldError> for DriveError {
    fn from(e: FieldError) -> Self {
        DriveError::Invalid {
            path: e.path,
            rule: e.rule,
            help: e.help,
        }
    }
}

pub(crate) fn positive(path: &str, v: f64, what: &str) -> Result<(), DriveError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(DriveError::Invalid {
            path: path.into(),
            rule: format!("{what} must be a positive number, got {v}"),
            help: format!("set `{path}` to a value greater than zero"),
        })
    }
}
