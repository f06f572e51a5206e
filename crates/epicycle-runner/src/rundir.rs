//! Run directories: the recorded signals as CSV, NumPy `.npz` and MATLAB `.mat`, the
//! metadata `run.json`, and what the caller adds (the figures of `epicycle-report`). A directory is written under a temporary name
//! beside its destination and renamed into place only when complete, so a run directory is
//! complete or absent. The signal files depend only on the inputs (no time stamps), so the
//! same inputs give byte-identical files.

use crate::{RunnerError, output};
use epicycle_io::{Signal, SignalSet};
use epicycle_system::Channel;
use epicycle_system::Group;
use epicycle_system::Recording;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A signal file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Comma-separated values with a header of `name [unit]`.
    Csv,
    /// NumPy `.npz`: one array per channel plus `time_s`.
    Npz,
    /// MATLAB v5 `.mat`: one column vector per channel plus `time_s`.
    Mat,
}

impl Format {
    /// Every format, in the order a run directory lists them (the default of `simulate`).
    pub const ALL: [Format; 3] = [Format::Csv, Format::Npz, Format::Mat];

    /// Its name: `csv`, `npz` or `mat`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Npz => "npz",
            Format::Mat => "mat",
        }
    }

    /// Parse `csv`, `npz` or `mat`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "csv" => Some(Format::Csv),
            "npz" => Some(Format::Npz),
            "mat" => Some(Format::Mat),
            _ => None,
        }
    }
}

/// The recording as a signal set with a leading `time_s` channel.
pub fn signal_set(rec: &Recording) -> SignalSet {
    set_of(rec.sample_rate_hz, rec.time(), &rec.channels, &rec.data)
}

/// An acquisition group's channels as a signal set with a leading `time_s` channel.
pub fn group_set(g: &Group) -> SignalSet {
    set_of(g.sample_rate_hz, g.time(), &g.channels, &g.data)
}

/// Channels sampled at `fs` [Hz] at the times `time` [s], as a signal set led by `time_s`.
fn set_of(fs: f64, time: Vec<f64>, channels: &[Channel], data: &[Vec<f64>]) -> SignalSet {
    let mut signals = vec![Signal {
        name: "time_s".into(),
        unit: "s".into(),
        fs_hz: fs,
        samples: time,
    }];
    for (c, d) in channels.iter().zip(data) {
        signals.push(Signal {
            name: c.name.clone(),
            unit: c.unit.to_string(),
            fs_hz: fs,
            samples: d.clone(),
        });
    }
    SignalSet {
        fs_hz: fs,
        signals,
        scalars: Vec::new(),
    }
}

/// The name of the signal file of the acquisition group `group` in `format`:
/// `signals-<group>.<format>`.
pub fn group_file(group: &str, format: Format) -> String {
    format!("signals-{group}.{}", format.name())
}

/// Write a complete run directory at `dir`: the recording's signals in `formats`
/// (`signals.<format>`, and `signals-<group>.<format>` per acquisition group), `run.json`
/// (`metadata`) and what `extra` adds into the temporary directory it is given (the
/// figures); returns the files. It replaces only what [`output::check_replaceable`]
/// allows (an earlier run, an empty directory) unless `force`, and is complete or absent.
pub fn write_run_dir(
    dir: &Path,
    rec: &Recording,
    metadata: &serde_json::Value,
    formats: &[Format],
    force: bool,
    extra: impl FnOnce(&Path, &mut Vec<PathBuf>) -> Result<(), RunnerError>,
) -> Result<Vec<PathBuf>, RunnerError> {
    let set = signal_set(rec);
    write_signal_dir(dir, &set, metadata, formats, force, |tmp, written| {
        for g in &rec.groups {
            let set = group_set(g);
            for f in formats {
                let p = tmp.join(group_file(&g.name, *f));
                write_signals(&p, &set, *f)?;
                written.push(p);
            }
        }
        extra(tmp, written)
    })
}

/// Write a complete directory at `dir` of the signals `set` (one file per format, named
/// `signals.<format>`), `run.json` (`metadata`) and what `extra` adds into the temporary
/// directory it is given (figures); returns the files. Replaces only what
/// [`output::check_replaceable`] allows unless `force`, and is complete or
/// absent.
pub fn write_signal_dir(
    dir: &Path,
    set: &SignalSet,
    metadata: &serde_json::Value,
    formats: &[Format],
    force: bool,
    extra: impl FnOnce(&Path, &mut Vec<PathBuf>) -> Result<(), RunnerError>,
) -> Result<Vec<PathBuf>, RunnerError> {
    let written = output::write_dir(dir, output::OutputKind::Run, force, |tmp| {
        let mut w = fill(tmp, set, metadata, formats)?;
        extra(tmp, &mut w)?;
        Ok::<_, RunnerError>(w)
    })?;
    Ok(written
        .into_iter()
        .filter_map(|p| p.file_name().map(|n| dir.join(n)))
        .collect())
}

/// Write `set` at `p` in `format`.
fn write_signals(p: &Path, set: &SignalSet, format: Format) -> Result<(), RunnerError> {
    match format {
        Format::Csv => epicycle_io::write_csv(p, set),
        Format::Npz => epicycle_io::write_npz_signals(p, set),
        Format::Mat => epicycle_io::write_mat_signals(p, set),
    }
    .map_err(|e| RunnerError::output(p, e))
}

fn fill(
    tmp: &Path,
    set: &SignalSet,
    metadata: &serde_json::Value,
    formats: &[Format],
) -> Result<Vec<PathBuf>, RunnerError> {
    let mut written = Vec::new();
    for f in formats {
        let p = tmp.join(match f {
            Format::Csv => "signals.csv",
            Format::Npz => "signals.npz",
            Format::Mat => "signals.mat",
        });
        write_signals(&p, set, *f)?;
        written.push(p);
    }
    let p = tmp.join(output::RUN_FILE);
    let text = serde_json::to_string_pretty(metadata).map_err(|e| RunnerError::output(&p, e))?;
    std::fs::write(&p, text + "\n").map_err(|e| RunnerError::output(&p, e))?;
    written.push(p);
    Ok(written)
}
