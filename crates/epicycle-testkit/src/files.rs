//! Folders and files of the tests: a temporary folder of one test's own, what a folder
//! holds, a JSON file, the size of a PNG image.

use std::path::Path;

/// A fresh folder of its own for one test, named `PREFIX` and random characters; removed
/// when the value is dropped. It derefs to its path.
///
/// Its name is random, not derived from the process id: two checkouts tested at once on
/// one machine (or in containers sharing `/tmp`, where the ids repeat) must not share it.
pub struct TestDir(tempfile::TempDir);

impl TestDir {
    pub fn new(prefix: &str) -> TestDir {
        TestDir(
            tempfile::Builder::new()
                .prefix(prefix)
                .tempdir()
                .expect("create a temporary directory"),
        )
    }
}

impl std::ops::Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        self.0.path()
    }
}

/// Everything in `dir`, sorted, hidden entries included.
pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The JSON file at `path` (a run's `run.json`, a series' `series.json`).
pub fn read_json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is no JSON: {e}", path.display()))
}

/// Width and height of a PNG file (its IHDR chunk).
pub fn png_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{}: not a PNG", p.display());
    let be = |k: usize| u32::from_be_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]]);
    (be(16), be(20))
}
