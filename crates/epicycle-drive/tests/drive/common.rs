//! What the tests of the drive crate share: the imports and the small helpers.

pub use epicycle_drive::{DriveChain, DriveError, Harness, Sample, SupplyKind, parse_faults};
pub use epicycle_params::{Checked, Config};

/// `cfg` checked: the harness takes a configuration whose rules passed.
pub fn checked(cfg: &Config) -> Checked {
    cfg.clone().checked().expect("a valid configuration")
}
pub use epicycle_testkit::lines::Lines;
pub use std::f64::consts::PI;

pub fn rpm(w: f64) -> f64 {
    w * 30.0 / PI
}
pub fn rad(rpm: f64) -> f64 {
    rpm * PI / 30.0
}

pub fn window(rec: &[Sample], t0: f64, t1: f64) -> Vec<Sample> {
    rec.iter()
        .filter(|s| s.t >= t0 && s.t <= t1)
        .copied()
        .collect()
}

pub fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for x in v {
        s += x;
        n += 1.0;
    }
    s / n
}

pub fn std(v: &[f64]) -> f64 {
    let m = mean(v.iter().copied());
    mean(v.iter().map(|x| (x - m).powi(2))).sqrt()
}
