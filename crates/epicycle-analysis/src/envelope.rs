//! Analytic signal (Hilbert transform), envelope and envelope spectrum.
//!
//! The analytic signal `z = x + j H{x}` is built in the frequency domain: the FFT of `x`
//! has its negative-frequency half set to zero and its positive half doubled (DC and
//! Nyquist kept once), then is transformed back (the method of MATLAB's `hilbert` and
//! `scipy.signal.hilbert`). An optional band-pass `[lo, hi]` Hz is applied in the same
//! step by zeroing the positive bins outside the band (an ideal, zero-phase filter): this
//! is the usual way to isolate a resonance excited by impacts before demodulation.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;

use crate::error::{Result, check_fs, check_samples, invalid};
use crate::spectrum::{Spectrum, SpectrumOptions, amplitude_spectrum_with};
use crate::window::Window;

/// Analytic signal of `x`. With `band = Some((lo, hi))` \[Hz\] (requires `fs_hz`), only
/// the content inside the band is kept.
pub fn analytic_signal(x: &[f64], fs_hz: f64, band: Option<(f64, f64)>) -> Result<Vec<Complex64>> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    let n = x.len();
    if let Some((lo, hi)) = band
        && !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo && lo < fs_hz / 2.0)
    {
        return Err(invalid(
            "band [Hz]",
            format!(
                "need 0 <= lo < hi and lo below Nyquist {} Hz, got {lo}..{hi}",
                fs_hz / 2.0
            ),
        ));
    }
    let mut buf: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let mut planner = FftPlanner::<f64>::new();
    planner.plan_fft_forward(n).process(&mut buf);
    let half = n / 2;
    for (k, c) in buf.iter_mut().enumerate() {
        let gain = if k == 0 || (n % 2 == 0 && k == half) {
            1.0
        } else if k <= half {
            2.0
        } else {
            0.0
        };
        let pass = match band {
            None => true,
            Some((lo, hi)) => {
                let f = k as f64 * fs_hz / n as f64;
                f >= lo && f <= hi
            }
        };
        *c *= if pass { gain / n as f64 } else { 0.0 };
    }
    planner.plan_fft_inverse(n).process(&mut buf);
    Ok(buf)
}

/// Envelope `|z|` of the (optionally band-passed) analytic signal.
pub fn envelope(x: &[f64], fs_hz: f64, band: Option<(f64, f64)>) -> Result<Vec<f64>> {
    Ok(analytic_signal(x, fs_hz, band)?
        .iter()
        .map(|c| c.norm())
        .collect())
}

/// Options of [`envelope_spectrum`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnvelopeOptions {
    /// Band-pass before demodulation \[Hz\]; `None` = the whole band.
    pub band: Option<(f64, f64)>,
    /// Window of the envelope's amplitude spectrum.
    pub window: Window,
}

/// Envelope spectrum: the one-sided amplitude spectrum of the envelope with its mean
/// removed. For `x = (1 + m cos(2 pi fm t)) cos(2 pi fc t)` it shows `m` at `fm`.
pub fn envelope_spectrum(x: &[f64], fs_hz: f64, opt: &EnvelopeOptions) -> Result<Spectrum> {
    let env = envelope(x, fs_hz, opt.band)?;
    amplitude_spectrum_with(
        &env,
        fs_hz,
        &SpectrumOptions {
            window: opt.window,
            n_fft: None,
            remove_mean: true,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn hilbert_of_cosine_is_sine() {
        let n = 1000;
        let x: Vec<f64> = (0..n)
            .map(|i| (TAU * 10.0 * i as f64 / n as f64).cos())
            .collect();
        let z = analytic_signal(&x, 1000.0, None).unwrap();
        for (i, c) in z.iter().enumerate() {
            let s = (TAU * 10.0 * i as f64 / n as f64).sin();
            assert!((c.re - x[i]).abs() < 1e-9 && (c.im - s).abs() < 1e-9);
        }
    }

    #[test]
    fn envelope_spectrum_shows_the_modulation_frequency() {
        let fs = 20_000.0;
        let n = 40_000;
        let (fc, fm, m) = (3000.0, 37.0, 0.4);
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (1.0 + m * (TAU * fm * t).cos()) * (TAU * fc * t).cos()
            })
            .collect();
        for band in [None, Some((2500.0, 3500.0))] {
            let s = envelope_spectrum(
                &x,
                fs,
                &EnvelopeOptions {
                    band,
                    window: Window::FlatTop,
                },
            )
            .unwrap();
            let (k, &a) = s
                .amplitude
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap();
            assert!(
                (s.freq_hz(k) - fm).abs() <= s.df_hz,
                "{band:?}: {}",
                s.freq_hz(k)
            );
            assert!((a - m).abs() < 0.01 * m, "{band:?}: amplitude {a}");
            // the carrier is gone from the envelope
            let at_fc = s.amplitude[s.index_of(fc).unwrap()];
            assert!(at_fc < 1e-3 * m, "{at_fc}");
        }
    }

    #[test]
    fn bad_band_is_an_error() {
        assert!(envelope(&[1.0; 10], 100.0, Some((30.0, 20.0))).is_err());
        assert!(envelope(&[1.0; 10], 100.0, Some((60.0, 70.0))).is_err());
    }
}
