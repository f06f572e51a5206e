//! The memory limit of a call: the shell's option, else `EPICYCLE_MAX_MEMORY`, else half
//! of the machine's memory (no limit where that is unknown). The recordings of a run or a
//! series are checked against it before the first run starts, and the signal readers of
//! the process keep to the same limit.

use crate::Error;

/// The limit [bytes] for a call with the option `option` (bytes; `None`: not given), set
/// for the readers of the process as well.
pub fn limit(option: Option<f64>) -> Result<f64, Error> {
    let bytes = match option {
        Some(v) if v > 0.0 => v,
        Some(v) => {
            return Err(Error::Memory(format!(
                "a memory limit of {v} bytes: give a positive number of bytes"
            )));
        }
        None => epicycle_io::default_max_bytes().map_err(Error::Memory)? as f64,
    };
    epicycle_io::set_max_bytes(bytes.min(u64::MAX as f64) as u64);
    Ok(bytes)
}

/// A size in bytes as the shells take it: `4G`, `512M` (powers of 1024) or bytes.
pub fn parse_size(s: &str) -> Result<f64, String> {
    epicycle_io::parse_size(s).map(|b| b as f64)
}
