//! The error type of the analysis functions.

/// Why an analysis could not be computed. Every function of this crate checks its
/// input and returns one of these instead of panicking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The signal has no samples.
    #[error("the signal is empty")]
    Empty,
    /// The signal is shorter than the operation needs.
    #[error("the signal has {got} samples, {what} needs at least {need}")]
    TooShort {
        /// What needed the samples.
        what: &'static str,
        /// Minimum number of samples.
        need: usize,
        /// Number of samples given.
        got: usize,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Index of the first offending sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A parameter is out of its valid range.
    #[error("invalid {name}: {reason}")]
    InvalidParameter {
        /// Name of the parameter (with its unit).
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, AnalysisError>;

/// Check that `x` is non-empty and all finite.
pub(crate) fn check_samples(x: &[f64]) -> Result<()> {
    if x.is_empty() {
        return Err(AnalysisError::Empty);
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(AnalysisError::NonFinite { index, value });
    }
    Ok(())
}

/// Check that a sampling rate is finite and positive.
pub(crate) fn check_fs(fs_hz: f64) -> Result<()> {
    if fs_hz.is_finite() && fs_hz > 0.0 {
        Ok(())
    } else {
        Err(AnalysisError::InvalidParameter {
            name: "sampling rate fs_hz",
            reason: format!("must be finite and positive, got {fs_hz}"),
        })
    }
}

/// Shorthand for an [`AnalysisError::InvalidParameter`].
pub(crate) fn invalid(name: &'static str, reason: impl Into<String>) -> AnalysisError {
    AnalysisError::InvalidParameter {
        name,
        reason: reason.into(),
    }
}
