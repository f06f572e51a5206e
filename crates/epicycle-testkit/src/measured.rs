//! Where the measured rig files are (`shared/data/measured`: CWRU bearing records, UFF 58
//! files), for the tests that read them.

use std::path::PathBuf;

/// The measured-data folder: `EPICYCLE_MEASURED_DIR` if set, else `shared/data/measured`
/// beside the checkout (three levels above a crate's manifest directory).
///
/// Panics with a message naming both ways if the folder (its `README.md`) is not there:
/// a test that needs the files fails rather than passes without them.
pub fn measured_dir() -> PathBuf {
    let dir = std::env::var_os("EPICYCLE_MEASURED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/../../../shared/data/measured"
            ))
        });
    assert!(
        dir.join("README.md").is_file(),
        "measured data not found at {} (place shared/ beside the clone or set EPICYCLE_MEASURED_DIR)",
        dir.display()
    );
    dir
}

/// The file `name` of the measured-data folder ([`measured_dir`]).
pub fn measured_file(name: &str) -> PathBuf {
    measured_dir().join(name)
}
