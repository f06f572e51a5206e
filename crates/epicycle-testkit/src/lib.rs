//! # epicycle-testkit
//!
//! What the integration tests of several epicycle crates share, in one place. It is a
//! development dependency only (`[dev-dependencies]`, `publish = false`) and depends on
//! nothing of the workspace but `epicycle-analysis`, so any crate's tests can use it.
//!
//! | module | content |
//! |---|---|
//! | [`alloc`] | [`CountingAlloc`](alloc::CountingAlloc), the global allocator of the no-allocation tests, and [`count_allocations`](alloc::count_allocations) on the current thread |
//! | [`fuzz`] | [`config`](fuzz::config): the fuzzing harnesses' fixed budget and seed (`PROPTEST_CASES`, `PROPTEST_RNG_SEED` override) |
//! | [`measured`] | [`measured_dir`](measured::measured_dir): the measured rig files (the repository's `test-data/measured`, or `EPICYCLE_MEASURED_DIR`) |
//! | [`rng`] | [`SplitMix64`](rng::SplitMix64): a small seeded generator, uniform numbers and vectors in a range; [`gaussian_noise`](rng::gaussian_noise): seeded Gaussian white noise (ChaCha8) |
//! | [`scenarios`] | [`FAULT_SETS`](scenarios::FAULT_SETS): a series over gear- and bearing-fault sets |
//! | [`signal`] | [`sine`](signal::sine): a sampled sine of given frequency, amplitude and phase |
//! | [`files`] | [`TestDir`](files::TestDir), a folder of one test's own; [`listing`](files::listing) of a folder, [`read_json`](files::read_json), [`png_size`](files::png_size) |
//! | [`python`] | [`numpy_and_scipy`](python::numpy_and_scipy) available, [`python3`](python::python3) running a script: the cross-checks against numpy and scipy |
//! | [`text`] | [`flat`](text::flat): a diagnostic as one line, for checking its words |
//! | [`lines`] | [`Lines`](lines::Lines): the strongest line in a band and the amplitude at a frequency, on `epicycle_analysis`'s single-frequency DFT |

pub mod alloc;
pub mod files;
pub mod fuzz;
pub mod lines;
pub mod measured;
pub mod python;
pub mod rng;
pub mod scenarios;
pub mod signal;
pub mod text;
