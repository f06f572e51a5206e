//! # epicycle-io
//!
//! Readers of measured signals and writers of results.
//!
//! | module | reads | writes |
//! |---|---|---|
//! | [`csv`] | CSV / semicolon / tab, named columns, time column or given rate | CSV with a header |
//! | [`mat`] | MATLAB MAT v5 numeric arrays (compressed or not, both byte orders) | MAT v5 double arrays, `units` struct |
//! | [`uff`] | Universal File Format 58 (ASCII) and 58b (binary) | - |
//! | [`npz`] | NumPy `.npy` / `.npz` | `.npz` of `<f8` arrays, `channels`/`units` string arrays |
//! | [`tdms`] | NI TDMS 2.0 (LabVIEW): groups, channels, properties, contiguous and interleaved data | - |
//!
//! Every reader gives a [`SignalSet`] (channels at one sampling rate, [`Signal`] =
//! name, unit, `fs_hz`, samples as f64); [`read_signals`] picks the reader from the
//! file extension ([`read_signals_for`] also takes the channel wanted, which sets the rate
//! of a TDMS file whose channels have several). Errors are [`IoError`]: they name the file, what was wrong, the
//! channel concerned (column, variable, data set, member) and, for text formats, the
//! line. [`SignalSet::channel`] refuses a channel whose samples are not all finite
//! ([`IoError::NotFinite`]). The sampling-rate rounding rule for increments printed with
//! few digits is in [`rate`].
//!
//! Damaged files: every checksum a format defines is checked (the CRC-32 of each npz
//! member, the Adler-32 of each compressed MAT element: [`IoError::Checksum`]), every
//! length is checked against the file, and a number derived from the file that has a
//! physical range is checked against it (a sampling rate within
//! [`rate::FILE_RATE_RANGE_HZ`], a time column finite and strictly increasing). A file
//! that fails is an error naming it, never values read from damaged bytes.

#![warn(missing_docs)]

/// Numbers of type `$t` (`$n` bytes each, big-endian when `$big`) in the byte slice
/// `$bytes`, as f64: the element decoding shared by the MAT and NPZ readers (a macro, since
/// `from_be_bytes` / `from_le_bytes` belong to no trait). A trailing partial element is
/// ignored.
macro_rules! decode_numbers {
    ($bytes:expr, $t:ty, $n:expr, $big:expr) => {
        $bytes
            .chunks_exact($n)
            .map(|c| {
                let a: [u8; $n] = c.try_into().unwrap_or([0; $n]);
                (if $big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }) as f64
            })
            .collect::<Vec<f64>>()
    };
}

pub mod csv;
pub mod error;
pub mod limits;
pub mod mat;
pub mod npz;
pub mod numscan;
pub mod rate;
pub mod signal;
pub mod tdms;
pub mod uff;

use std::path::Path;

pub use error::{IoError, Result};
pub use signal::{Signal, SignalSet};

/// File formats known to [`read_signals`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Delimited text (`.csv`, `.txt`, `.tsv`, `.dat`).
    Csv,
    /// MATLAB MAT v5 (`.mat`).
    Mat,
    /// Universal File Format 58 / 58b (`.uff`, `.unv`).
    Uff58,
    /// NumPy archive (`.npz`).
    Npz,
    /// NI TDMS (`.tdms`).
    Tdms,
}

impl Format {
    /// The format implied by the extension of `path`, if known.
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "csv" | "txt" | "tsv" | "dat" => Format::Csv,
            "mat" => Format::Mat,
            "uff" | "unv" => Format::Uff58,
            "npz" => Format::Npz,
            "tdms" => Format::Tdms,
            _ => return None,
        })
    }
}

/// Read any supported file. `fs_hz` overrides (CSV) or supplies (MAT, NPZ) the
/// sampling rate; for UFF58 the file's own rate is used and `fs_hz` must be `None`
/// or agree with it; for TDMS it supplies the rate of channels without `wf_increment`
/// and selects the channels at that rate (see [`tdms`]).
pub fn read_signals(path: &Path, fs_hz: Option<f64>) -> Result<SignalSet> {
    read_signals_for(path, fs_hz, None)
}

/// [`read_signals`] for the channel `channel` (when given): a TDMS file whose channels
/// have several rates gives the channels at that channel's rate (without it, at the
/// most common rate); other formats ignore it here (pick it with
/// [`SignalSet::channel`]).
pub fn read_signals_for(
    path: &Path,
    fs_hz: Option<f64>,
    channel: Option<&str>,
) -> Result<SignalSet> {
    let fmt = Format::from_path(path).ok_or_else(|| IoError::Unsupported {
        path: path.to_path_buf(),
        format: "input",
        message: "unknown extension (expected .csv .txt .tsv .dat .mat .uff .unv .npz .tdms)"
            .into(),
    })?;
    match fmt {
        Format::Csv => csv::read_csv(
            path,
            &csv::CsvOptions {
                fs_hz,
                time_column: None,
            },
        ),
        Format::Mat => mat::read_mat_signals(path, fs_hz),
        Format::Npz => npz::read_npz_signals(path, fs_hz),
        Format::Tdms => tdms::read_tdms_signals(path, fs_hz, channel),
        Format::Uff58 => {
            let set = uff::read_uff58(path)?;
            if let Some(f) = fs_hz
                && (f - set.fs_hz).abs() > 1e-9 * set.fs_hz
            {
                return Err(IoError::SamplingRate {
                    path: path.to_path_buf(),
                    message: format!("the file says {} Hz, {f} Hz was given", set.fs_hz),
                });
            }
            Ok(set)
        }
    }
}
