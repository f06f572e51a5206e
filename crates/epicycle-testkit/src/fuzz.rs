//! The fuzzing harnesses' budget: a `proptest` runner configuration with a fixed number of
//! cases and a fixed seed, so a CI run is bounded in time and repeatable;
//! `PROPTEST_CASES` and `PROPTEST_RNG_SEED` override both for longer searches.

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
