//! The error type of the readers and writers.

use std::path::PathBuf;

/// Why a file could not be read or written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// A file, or what it declares it holds, is larger than the reading limit.
    #[error("{}: {what} would take {:.1} MB, above the reading limit of {:.1} MB (set EPICYCLE_MAX_MEMORY, or --max-memory, to allow more)", path.display(), *bytes as f64 / 1e6, *limit as f64 / 1e6)]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What would be read.
        what: String,
        /// Its size \[bytes\].
        bytes: u64,
        /// The limit \[bytes\].
        limit: u64,
    },
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The content is not valid for its format.
    #[error("{}: invalid {format} file{}: {message}", path.display(), line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Format {
        /// The file.
        path: PathBuf,
        /// The format being read (`CSV`, `MAT`, `UFF58`, `NPZ`).
        format: &'static str,
        /// 1-based line for text formats, when known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// A checksum the format stores (the CRC-32 of a zip member, the Adler-32 of a zlib
    /// stream) does not match the data read: the file is damaged.
    #[error("{}: {member}: the {kind} checksum does not match (computed {found:#010x}, stored {expected:#010x}): the file is damaged", path.display())]
    Checksum {
        /// The file.
        path: PathBuf,
        /// The part of the file checked (an npz member, a MAT element).
        member: String,
        /// The checksum (`CRC-32`, `Adler-32`).
        kind: &'static str,
        /// The checksum stored in the file.
        expected: u32,
        /// The checksum of the data read.
        found: u32,
    },
    /// The content is valid but uses a feature this reader does not handle.
    #[error("{}: unsupported {format} content: {message}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// The format being read.
        format: &'static str,
        /// What is not supported.
        message: String,
    },
    /// A requested channel or variable is not in the file.
    #[error("{}: no channel `{name}` (available: {})", path.display(), available.join(", "))]
    NoSuchChannel {
        /// The file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The names that exist.
        available: Vec<String>,
    },
    /// A channel read as a signal holds a sample that is not a finite number (a value
    /// that overflowed f64 when read, such as `1e400`, or an inf/NaN stored in the file).
    #[error("{}: channel `{channel}`: sample {index} is not finite ({value}); the channel cannot be analysed", path.display())]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// 0-based index of the first sample that is not finite.
        index: usize,
        /// That sample.
        value: f64,
    },
    /// The sampling rate is unknown or invalid.
    #[error("{}: {message}", path.display())]
    SamplingRate {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The data handed to a writer cannot be written (bad name, ragged channels...).
    #[error("cannot write {}: {message}", path.display())]
    InvalidData {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, IoError>;

pub(crate) fn format_err(
    path: &std::path::Path,
    format: &'static str,
    line: Option<usize>,
    message: impl Into<String>,
) -> IoError {
    IoError::Format {
        path: path.to_path_buf(),
        format,
        line,
        message: message.into(),
    }
}
