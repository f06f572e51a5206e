//! What the fuzzing harnesses share: their budget (a `proptest` runner configuration with
//! a fixed number of cases and a fixed seed, so a CI run is bounded in time and
//! repeatable; `PROPTEST_CASES` and `PROPTEST_RNG_SEED` override both for longer
//! searches), the cut of a generated text to its size cap, and the check that a
//! diagnostic points only into the text it was made from.

use proptest::test_runner::{Config, RngSeed};

/// `cases` inputs from the seed `seed` (unless the environment says otherwise), no
/// failure files written, at most 256 shrinking steps.
pub fn config(cases: u32, seed: u64) -> Config {
    let mut c = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 256,
        ..Config::default()
    };
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        c.rng_seed = RngSeed::Fixed(seed);
    }
    if let Some(n) = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
    {
        c.cases = n;
    }
    c
}

/// Cut `text` to at most `max` bytes, on a character boundary.
pub fn truncate_text(text: &mut String, max: usize) {
    let mut end = text.len().min(max);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    text.truncate(end);
}

/// Every label of `e`, and of the diagnostics related to it, lies in `text` on character
/// boundaries (so that rendering it cannot fail); the first that does not, in words.
pub fn labels_in_text(e: &dyn miette::Diagnostic, text: &str) -> Result<(), String> {
    for l in e.labels().into_iter().flatten() {
        let (a, b) = (l.offset(), l.offset() + l.len());
        if b > text.len() || !text.is_char_boundary(a) || !text.is_char_boundary(b) {
            return Err(format!(
                "label {a}..{b} outside the {} bytes of text",
                text.len()
            ));
        }
    }
    for r in e.related().into_iter().flatten() {
        labels_in_text(r, text)?;
    }
    Ok(())
}
