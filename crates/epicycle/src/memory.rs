//! The memory limit of a call: the shell's option, else `EPICYCLE_MAX_MEMORY`, else half
//! of the machine's memory (no limit where that is unknown). The recordings of a run or a
//! series are checked against it before the first run starts. The signal readers keep to
//! the same policy: without an option they find the same default themselves; a process
//! that makes one call (the command line) gives them its option too
//! ([`limit_for_process`]), while a process of many calls (Python) keeps the option to the
//! call it was given to.

use crate::Error;

/// The limit [bytes] for a call with the option `option` (bytes; `None`: not given).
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
    Ok(bytes)
}

/// [`limit`] for a process that makes one call: the readers of the process keep to it too.
pub fn limit_for_process(option: Option<f64>) -> Result<f64, Error> {
    let bytes = limit(option)?;
    epicycle_io::set_max_bytes(bytes.min(u64::MAX as f64) as u64);
    Ok(bytes)
}

/// A size in bytes as the shells take it: `4G`, `512M` (powers of 1024) or bytes.
pub fn parse_size(s: &str) -> Result<f64, String> {
    epicycle_io::parse_size(s).map(|b| b as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A call's option is that call's: it leaves the readers' limit of a process of many
    /// calls as it was, and only a positive size is a limit.
    #[test]
    fn a_calls_limit_stays_with_the_call() {
        let readers = epicycle_io::max_bytes();
        assert_eq!(limit(Some(1000.0)).unwrap(), 1000.0);
        assert_eq!(epicycle_io::max_bytes(), readers);
        assert!(matches!(limit(Some(0.0)), Err(Error::Memory(_))));
        assert!(matches!(limit(Some(-5.0)), Err(Error::Memory(_))));
        assert_eq!(parse_size("4K").unwrap(), 4096.0);
    }
}
