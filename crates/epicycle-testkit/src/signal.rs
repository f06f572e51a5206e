//! Test signals.

use std::f64::consts::TAU;

/// `n` samples at `fs_hz` [Hz] of the sine `amplitude sin(2 pi freq_hz t + phase_rad)`,
/// t = i / fs_hz.
pub fn sine(n: usize, fs_hz: f64, freq_hz: f64, amplitude: f64, phase_rad: f64) -> Vec<f64> {
    (0..n)
        .map(|i| amplitude * (TAU * freq_hz * i as f64 / fs_hz + phase_rad).sin())
        .collect()
}
