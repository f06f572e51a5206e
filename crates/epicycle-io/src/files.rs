//! Whole files read and written, with the errors that name them: a read is checked
//! against the reading limit ([`crate::limits`]) before it allocates.

use crate::error::{IoError, Result};
use crate::limits;
use std::path::Path;

/// The bytes of the file at `path`, once its size fits the reading limit.
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    let err = |source| IoError::Read {
        path: path.to_path_buf(),
        source,
    };
    let len = std::fs::metadata(path).map_err(err)?.len();
    limits::check(path, "the file", len)?;
    std::fs::read(path).map_err(err)
}

/// Write `bytes` to the file at `path`, replacing it.
pub(crate) fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|source| IoError::Write {
        path: path.to_path_buf(),
        source,
    })
}
