//! # epicycle-io
//!
//! Readers of measured signals and writers of results.
//!
//! | format | reads | writes |
//! |---|---|---|
//! | CSV / semicolon / tab | named columns, time column or given rate: [`read_csv`], [`parse_csv`] ([`CsvOptions`]) | CSV with a header: [`write_csv`] |
//! | MATLAB MAT v5 | numeric arrays, compressed or not, both byte orders: [`read_mat`], [`read_mat_signals`], [`parse_mat`] | double arrays, a `units` struct: [`write_mat`], [`write_mat_with_structs`], [`write_mat_signals`] |
//! | Universal File Format 58 | 58 (ASCII) and 58b (binary): [`read_uff58`], [`parse_uff58`] | - |
//! | NumPy `.npy` / `.npz` | [`read_npz`], [`read_npz_signals`], [`parse_npy_strings`] | `<f8` arrays, `channels`/`units` string arrays: [`write_npz`], [`write_npz_members`], [`write_npz_signals`], [`npy_bytes`] |
//! | NI TDMS 2.0 (LabVIEW) | groups, channels, properties, contiguous and interleaved data: [`read_tdms`], [`parse_tdms`] ([`TdmsFile`]), [`read_tdms_signals`] | - |
//!
//! Every reader gives a [`SignalSet`] (channels at one sampling rate, [`Signal`] =
//! name, unit, `fs_hz`, samples as f64); [`read_signals`] picks the reader from the
//! file extension ([`read_signals_for`] also takes the channel wanted, which sets the rate
//! of a TDMS file whose channels have several). Errors are [`IoError`]: they name the file, what was wrong, the
//! channel concerned (column, variable, data set, member) and, for text formats, the
//! line. [`SignalSet::channel`] refuses a channel whose samples are not all finite
//! ([`IoError::NotFinite`]). A sampling rate derived from an increment printed with few
//! digits is the decimal number with the fewest significant digits within the printed
//! increment's precision (`1.52588E-05` s gives exactly 65536 Hz).
//!
//! Damaged files: every checksum a format defines is checked (the CRC-32 of each npz
//! member, the Adler-32 of each compressed MAT element: [`IoError::Checksum`]), every
//! length is checked against the file, and a number derived from the file that has a
//! physical range is checked against it (a sampling rate within
//! [`FILE_RATE_RANGE_HZ`], a time column finite and strictly increasing). A file
//! that fails is an error naming it, never values read from damaged bytes.
//!
//! Memory: every reader checks the sizes a file declares against the reading limit
//! ([`max_bytes`]: the thread's [`with_max_bytes`], the process's [`set_max_bytes`],
//! `EPICYCLE_MAX_MEMORY` or half of the machine's memory, [`default_max_bytes`]) and
//! refuses with [`IoError::TooLarge`]; a computation on what was read estimates its peak
//! and refuses with [`OverLimit`] ([`check_peak`]).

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

mod csv;
mod error;
mod files;
mod limits;
mod mat;
mod npz;
mod numscan;
mod rate;
mod signal;
mod tdms;
mod uff;

use std::path::Path;

pub use csv::{CsvOptions, parse_csv, read_csv, write_csv};
pub use error::{IoError, Result};
pub use limits::{
    OverLimit, check_peak, default_max_bytes, max_bytes, parse_size, set_max_bytes, with_max_bytes,
};
pub use mat::{
    MAX_FIELD_NAME as MAT_MAX_FIELD_NAME, MatArray, MatTextStruct, MatVariable, matlab_name,
    parse_mat, read_mat, read_mat_signals, write_mat, write_mat_signals, write_mat_with_structs,
};
pub use npz::{
    NpyArray, NpzMember, RESERVED_NAMES as NPZ_RESERVED_NAMES, npy_bytes, parse_npy_strings,
    read_npz, read_npz_signals, write_npz, write_npz_members, write_npz_signals,
};
pub use rate::FILE_RATE_RANGE_HZ;
pub use signal::{Signal, SignalSet};
pub use tdms::{
    Channel as TdmsChannel, DataType as TdmsDataType, Group as TdmsGroup,
    Properties as TdmsProperties, TdmsFile, Timestamp as TdmsTimestamp, Value as TdmsValue,
    parse_tdms, read_tdms, read_tdms_signals,
};
pub use uff::{parse_uff58, read_uff58};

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
/// and selects the channels at that rate (see [`read_tdms_signals`]).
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
        Format::Csv => read_csv(
            path,
            &CsvOptions {
                fs_hz,
                time_column: None,
            },
        ),
        Format::Mat => read_mat_signals(path, fs_hz),
        Format::Npz => read_npz_signals(path, fs_hz),
        Format::Tdms => read_tdms_signals(path, fs_hz, channel),
        Format::Uff58 => {
            let set = read_uff58(path)?;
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
