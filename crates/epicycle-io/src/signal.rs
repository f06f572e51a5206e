//! The common signal types.

use std::path::Path;

use serde::Serialize;

use crate::error::{IoError, Result};

/// Whether a channel name is that of a time axis: `t`, `time`, `time_s`, `zeit`, or a
/// name starting with `time` (case-insensitive). The CSV reader takes such a column for
/// the rate; no reader makes one the default channel.
pub(crate) fn is_time_name(name: &str) -> bool {
    let n = name.trim().to_ascii_lowercase();
    matches!(n.as_str(), "t" | "time" | "time_s" | "zeit" | "times") || n.starts_with("time")
}

/// One uniformly sampled channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Signal {
    /// Channel name (column header, variable name, UFF record name).
    pub name: String,
    /// Physical unit of the samples (empty when unknown).
    pub unit: String,
    /// Sampling rate \[Hz\].
    pub fs_hz: f64,
    /// The samples.
    pub samples: Vec<f64>,
}

impl Signal {
    /// Duration `len / fs` \[s\].
    pub fn duration_s(&self) -> f64 {
        self.samples.len() as f64 / self.fs_hz
    }

    /// Every sample is finite, or an [`IoError::NotFinite`] error naming `path`, the
    /// channel and the first sample that is not.
    pub fn check_finite(&self, path: &Path) -> Result<()> {
        match self.samples.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(index) => Err(IoError::NotFinite {
                path: path.to_path_buf(),
                channel: self.name.clone(),
                index,
                value: self.samples[index],
            }),
        }
    }
}

/// Several channels at the same sampling rate (lengths may differ), with the scalar
/// values found beside them (e.g. the `X130RPM` variable of a CWRU MAT file).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct SignalSet {
    /// Sampling rate of every channel \[Hz\].
    pub fs_hz: f64,
    /// The channels, in file order.
    pub signals: Vec<Signal>,
    /// Scalars stored in the file (name, value), in file order.
    pub scalars: Vec<(String, f64)>,
}

impl SignalSet {
    /// Channel names, in order.
    pub fn names(&self) -> Vec<String> {
        self.signals.iter().map(|s| s.name.clone()).collect()
    }

    /// The channel called `name`, if any.
    pub fn get(&self, name: &str) -> Option<&Signal> {
        self.signals.iter().find(|s| s.name == name)
    }

    /// The scalar called `name`, if any.
    pub fn scalar(&self, name: &str) -> Option<f64> {
        self.scalars
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// The channel `name`, or when `name` is `None` the first one that is not a time
    /// axis (`t`, `time`, `time_s`, `zeit`, or a name starting with `time`, in any case);
    /// a typed error naming `path` and the available channels otherwise. The channel is
    /// taken as a signal, so every sample must be finite: a sample that is not (`1e400`
    /// in a CSV, inf or NaN stored in a MAT or npz file) is an [`IoError::NotFinite`]
    /// error naming `path`, the channel and the first such sample.
    pub fn channel(&self, name: Option<&str>, path: &Path) -> Result<&Signal> {
        let found = match name {
            Some(n) => self.get(n),
            None => self.signals.iter().find(|s| !is_time_name(&s.name)),
        };
        let s = found.ok_or_else(|| IoError::NoSuchChannel {
            path: path.to_path_buf(),
            name: name.unwrap_or("<first>").to_string(),
            available: self.names(),
        })?;
        s.check_finite(path)?;
        Ok(s)
    }
}
