//! Where the measured rig files are (`test-data/measured` of the repository: CWRU bearing
//! records, UFF 58 files, with their provenance and licences), for the tests that read
//! them.

use std::path::PathBuf;

/// The measured-data folder: `EPICYCLE_MEASURED_DIR` if set, else the repository's
/// `test-data/measured` (two levels above a crate's manifest directory).
///
/// Panics with a message naming both if the folder (its `README.md`) is not there: a test
/// that needs the files fails rather than passes without them.
pub fn measured_dir() -> PathBuf {
    let dir = std::env::var_os("EPICYCLE_MEASURED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../test-data/measured"
            ))
        });
    assert!(
        dir.join("README.md").is_file(),
        "measured data not found at {} (the repository's test-data/measured, or set EPICYCLE_MEASURED_DIR)",
        dir.display()
    );
    dir
}

/// The file `name` of the measured-data folder ([`measured_dir`]).
pub fn measured_file(name: &str) -> PathBuf {
    measured_dir().join(name)
}

/// The TDMS test files (`test-data/tdms` of the repository: files written by nptdms and
/// built byte by byte by its `make.py`, with `expected.json`, what nptdms reads from them).
///
/// Panics with a message naming the folder if its `README.md` is not there.
pub fn tdms_dir() -> PathBuf {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../test-data/tdms"));
    assert!(
        dir.join("README.md").is_file(),
        "TDMS test files not found at {} (the repository's test-data/tdms)",
        dir.display()
    );
    dir
}
