//! # epicycle-analysis
//!
//! Signal analysis for the drive chain of a planetary gearbox: pure functions over
//! sample slices (`&[f64]` plus a sampling rate in Hz), no I/O. Every function checks its
//! input and returns [`AnalysisError`] rather than panicking.
//!
//! ## What is where
//!
//! Everything is at the crate root; the modules (named in the first column) are private.
//!
//! | module | content |
//! |---|---|
//! | `window` | [`Window`] (rectangular, Hann, flat-top), gains, closed-form kernel |
//! | `spectrum` | [`amplitude_spectrum`], [`welch_psd`], [`zoom_spectrum`] (chirp-z band), [`Spectrum`]; [`ToneDft`] and [`tone_amplitude`] (single-frequency DFT at any frequency, also of a complex signal) |
//! | `stft` | [`stft()`] short-time Fourier transform, [`Stft`] |
//! | `envelope` | [`analytic_signal`], [`envelope()`], [`envelope_spectrum`] |
//! | `indices` | [`time_indices`]: mean, RMS, peak, crest, impulse, margin, shape, skewness, kurtosis |
//! | `peaks` | [`find_peaks`] with sub-bin frequency/amplitude correction |
//! | `kinematics` | the planetary stage's kinematics, written once: [`GearTeeth`] (carrier, sun and planet speeds, mesh, planet-pass and tooth-fault frequencies; `epicycle-gear`'s `PlanetarySet` uses them), [`frequency_table`], [`expected_lines`], [`match_lines`] |
//! | `bearing` | the bearing kinematics, written once: [`cage_ratio`], [`spin_ratio`], [`BearingFrequencies`] (FTF, BPFO, BPFI, BSF; `epicycle-planetary`'s sun bearing uses them), [`bearing_frequencies`] of a [`BearingGeometry`] |
//! | `kurtogram` | [`spectral_kurtosis`] (STFT), [`fast_kurtogram`] (Antoni's 1/3-binary tree), [`kurtogram_envelope_spectrum`] |
//! | `angle` | shaft angle from [`tacho_pulses`] / [`angle_from_pulses`], [`angle_from_speed`]; [`resample_to_angle`] (band-limited, anti-aliased) |
//! | `tsa` | [`tsa()`], [`residual`], [`difference`], [`regular`], [`planetary_tsa`] (windowed, per planet and sun) |
//! | `indicators` | [`gear_indicators`]: FM0, FM4, NA4, NB4, M6A, M8A, energy ratio, sideband level factor; [`baseline`] |
//! | `order` | [`order_spectrum`], [`order_map`] |
//! | `cepstrum` | [`real_cepstrum`], [`power_cepstrum`], [`lifter`] (rahmonic comb, short/long pass) |
//! | `error` | [`AnalysisError`], [`Result`] |
//!
//! ## Conventions
//!
//! * Frequencies are in Hz, times in s; names carry the unit (`fs_hz`, `times_s`).
//! * **One-sided amplitude spectrum**: a sine of amplitude `A` (peak, not RMS) shows the
//!   value `A` at its frequency, for every window (the window's coherent gain is divided
//!   out). The DC line shows the mean. dB values are `20 log10(A / reference)`.
//! * The PSD is one-sided, in unit²/Hz: its integral is the variance.
//! * Windows are the periodic (DFT-even) forms.
//! * Kurtosis is the non-excess kurtosis (3 for a Gaussian).
//!
//! ```
//! use epicycle_analysis::{amplitude_spectrum, find_peaks, PeakOptions, Window};
//! let fs = 1000.0;
//! let x: Vec<f64> = (0..1000).map(|i| 2.0 * (std::f64::consts::TAU * 50.3 * i as f64 / fs).sin()).collect();
//! let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
//! let p = find_peaks(&s, &PeakOptions::default());
//! assert!((p[0].freq_hz - 50.3).abs() < 0.01 && (p[0].amplitude - 2.0).abs() < 0.01);
//! ```

#![warn(missing_docs)]

mod angle;
mod bearing;
mod cepstrum;
mod envelope;
mod error;
mod indicators;
mod indices;
mod kinematics;
mod kurtogram;
mod order;
mod peaks;
mod spectrum;
mod stft;
mod tsa;
mod window;

pub use angle::{
    angle_at_constant_speed, angle_from_pulses, angle_from_speed, resample_to_angle, tacho_pulses,
};
pub use bearing::{
    BearingFrequencies, BearingGeometry, bearing_frequencies, cage_ratio, spin_ratio,
};
pub use cepstrum::{Cepstrum, Lifter, lifter, power_cepstrum, real_cepstrum};
pub use envelope::{EnvelopeOptions, analytic_signal, envelope, envelope_spectrum};
pub use error::{AnalysisError, Result};
pub use indicators::{Baseline, GearIndicators, IndicatorOptions, baseline, gear_indicators};
pub use indices::{TimeIndices, time_indices};
pub use kinematics::{
    ExpectedLine, FrequencyTable, GearTeeth, LineKind, LineMatch, LineOptions, expected_lines,
    frequency_table, match_lines, supply_from_slip,
};
pub use kurtogram::{
    Kurtogram, KurtogramBand, KurtogramLevel, KurtogramOptions, SpectralKurtosis, fast_kurtogram,
    kurtogram_envelope_spectrum, max_kurtogram_level, spectral_kurtosis,
};
pub use order::{OrderMap, OrderMapOptions, OrderSpectrum, order_map, order_spectrum};
pub use peaks::{Interpolation, Peak, PeakOptions, find_peaks, interpolate_peak};
pub use spectrum::{
    Psd, Spectrum, SpectrumOptions, ToneDft, WelchOptions, amplitude_spectrum,
    amplitude_spectrum_with, to_db, tone_amplitude, welch_psd, zoom_spectrum,
};
pub use stft::{Stft, StftOptions, stft};
pub use tsa::{
    GearOrders, PlanetaryTsa, PlanetaryTsaOptions, Tsa, TsaOptions, constant_speed_tsa, difference,
    planetary_tsa, regular, residual, tsa,
};
pub use window::Window;
