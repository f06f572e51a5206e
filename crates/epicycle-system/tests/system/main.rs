//! Runs and failures of the coupled system, one module per part (the paper's validation
//! is in `validation/`; series of runs in `epicycle-runner`, run directories in
//! `epicycle-report`).

use epicycle_params::Config;
use epicycle_system::Scenario;

/// The built-in parameters without their sensors (the model's channels only).
pub(crate) fn bare() -> Config {
    Config {
        sensors: Vec::new(),
        ..Config::default()
    }
}

pub(crate) fn short(name: &str, duration: f64) -> Scenario {
    let mut s = Scenario::built_in(name).unwrap().unwrap();
    s.duration_s = duration;
    s.output.from_s = 0.0;
    s
}

mod acquisition;
mod anti_alias;
mod fuzz_scenario;
mod memory;
mod runs;
mod sensors;
