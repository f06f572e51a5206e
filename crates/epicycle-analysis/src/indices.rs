//! Time-domain condition indicators.
//!
//! With `N` samples `x_i`, `mu = mean(x)`, `sigma^2 = mean((x - mu)^2)` (population
//! moments, no Bessel correction):
//!
//! | index | definition |
//! |---|---|
//! | mean | `mu` |
//! | RMS | `sqrt(mean(x^2))` (includes the mean) |
//! | peak | `max |x|` |
//! | peak-to-peak | `max x - min x` |
//! | crest factor | `peak / RMS` (sine: `sqrt 2`) |
//! | impulse (pulse) factor | `peak / mean|x|` (sine: `pi/2`) |
//! | margin (clearance) factor | `peak / (mean sqrt|x|)^2` |
//! | shape factor | `RMS / mean|x|` (sine: `pi / (2 sqrt 2)`) |
//! | skewness | `mean((x - mu)^3) / sigma^3` |
//! | kurtosis | `mean((x - mu)^4) / sigma^4`, non-excess: 3 for Gaussian, 1.5 for a sine |

use serde::Serialize;

use crate::error::{AnalysisError, Result, check_samples};

/// The time-domain indices of a signal (see the module docs for the definitions).
/// Ratios whose denominator is zero (an all-zero signal) are `NaN`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeIndices {
    /// Arithmetic mean.
    pub mean: f64,
    /// Root mean square (including the mean).
    pub rms: f64,
    /// Largest absolute value.
    pub peak: f64,
    /// Maximum minus minimum.
    pub peak_to_peak: f64,
    /// Peak / RMS.
    pub crest_factor: f64,
    /// Peak / mean of |x|.
    pub impulse_factor: f64,
    /// Peak / (mean of sqrt|x|)^2.
    pub margin_factor: f64,
    /// RMS / mean of |x|.
    pub shape_factor: f64,
    /// Third standardised central moment.
    pub skewness: f64,
    /// Fourth standardised central moment (non-excess; Gaussian = 3).
    pub kurtosis: f64,
}

/// Compute all indices of `x` (at least 2 samples, all finite).
pub fn time_indices(x: &[f64]) -> Result<TimeIndices> {
    check_samples(x)?;
    if x.len() < 2 {
        return Err(AnalysisError::TooShort {
            what: "the time indices",
            need: 2,
            got: x.len(),
        });
    }
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let (mut s_abs, mut s_sqrt, mut s2, mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in x {
        let a = v.abs();
        s_abs += a;
        s_sqrt += a.sqrt();
        s2 += v * v;
        let d = v - mean;
        let d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let mean_abs = s_abs / n;
    let mean_sqrt = s_sqrt / n;
    let rms = (s2 / n).sqrt();
    let (m2, m3, m4) = (m2 / n, m3 / n, m4 / n);
    let peak = lo.abs().max(hi.abs());
    let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { f64::NAN };
    Ok(TimeIndices {
        mean,
        rms,
        peak,
        peak_to_peak: hi - lo,
        crest_factor: ratio(peak, rms),
        impulse_factor: ratio(peak, mean_abs),
        margin_factor: ratio(peak, mean_sqrt * mean_sqrt),
        shape_factor: ratio(rms, mean_abs),
        skewness: ratio(m3, m2.powf(1.5)),
        kurtosis: ratio(m4, m2 * m2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_testkit::rng::gaussian_noise;
    use std::f64::consts::{PI, SQRT_2, TAU};

    #[test]
    fn sine_closed_form() {
        // an integer number of periods, 1000 samples each: the sample moments are exact
        let a = 3.0;
        let x: Vec<f64> = (0..50_000)
            .map(|i| a * (TAU * i as f64 / 1000.0 + 0.3).sin())
            .collect();
        let t = time_indices(&x).unwrap();
        assert!(t.mean.abs() < 1e-9);
        assert!((t.rms - a / SQRT_2).abs() < 1e-9);
        assert!((t.peak - a).abs() < 1e-4);
        assert!((t.peak_to_peak - 2.0 * a).abs() < 1e-4);
        assert!((t.crest_factor - SQRT_2).abs() < 1e-4);
        assert!((t.impulse_factor - PI / 2.0).abs() < 1e-4);
        assert!((t.shape_factor - PI / (2.0 * SQRT_2)).abs() < 1e-6);
        // mean of sqrt|sin| over a period = Gamma(3/4) / (sqrt(pi) Gamma(5/4)), so
        // margin = A / (sqrt(A) mean sqrt|sin|)^2 = 1 / (mean sqrt|sin|)^2
        let (gamma_3_4, gamma_5_4) = (1.225_416_702_465_178, 0.906_402_477_055_477);
        let mean_sqrt = gamma_3_4 / (PI.sqrt() * gamma_5_4);
        assert!(
            (t.margin_factor - 1.0 / (mean_sqrt * mean_sqrt)).abs() < 1e-4,
            "{}",
            t.margin_factor
        );
        assert!(t.skewness.abs() < 1e-6);
        assert!((t.kurtosis - 1.5).abs() < 1e-9);
    }

    #[test]
    fn gaussian_noise_kurtosis_is_three() {
        // mean 1, standard deviation 2
        let x: Vec<f64> = gaussian_noise(1_000_000, 2.0, 7)
            .into_iter()
            .map(|e| 1.0 + e)
            .collect();
        let t = time_indices(&x).unwrap();
        // standard errors for n = 1e6: kurtosis sqrt(24/n) = 0.005, skewness sqrt(6/n) = 0.0025
        assert!((t.kurtosis - 3.0).abs() < 0.025, "{}", t.kurtosis);
        assert!(t.skewness.abs() < 0.0125, "{}", t.skewness);
        assert!((t.mean - 1.0).abs() < 0.01);
        assert!((t.rms - 5f64.sqrt()).abs() < 0.01);
    }

    #[test]
    fn degenerate_input() {
        assert!(time_indices(&[]).is_err());
        assert!(time_indices(&[1.0]).is_err());
        assert!(time_indices(&[1.0, f64::INFINITY]).is_err());
        let z = time_indices(&[0.0, 0.0]).unwrap();
        assert!(z.crest_factor.is_nan() && z.kurtosis.is_nan());
    }
}
