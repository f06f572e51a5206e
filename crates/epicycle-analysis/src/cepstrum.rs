//! Cepstrum and liftering (cepstral editing).
//!
//! With `X = FFT(x)` over the whole record (`N` samples):
//!
//! * **real cepstrum** `c = IFFT(ln |X|)` (real and even);
//! * **power cepstrum** `C = |IFFT(ln |X|^2)|^2` (Randall 2017: `(2 c)^2`).
//!
//! Quefrency `q_n = n / fs` \[s\]. A family of harmonics (or sidebands) spaced `df`
//! becomes one line at `1 / df` and its rahmonics. An echo `x(t) + a x(t - tau)`
//! multiplies `X` by `1 + a e^{-j w tau}`, whose log magnitude is
//! `sum_n (-1)^(n+1) a^n cos(n w tau) / n`: the real cepstrum has `a / 2` at `tau`
//! (and `-a^2 / 4` at `2 tau` ...).
//!
//! `ln 0` is avoided by a floor of `1e-12` times the largest `|X|`.
//!
//! **Liftering** ([`lifter`], Randall and Sawalhi 2011, "cepstral editing"): the real
//! cepstrum is edited (a comb removing the rahmonics of a quefrency, or a short- or
//! long-pass lifter), `exp(FFT(c_edited))` gives the edited magnitude, which is combined
//! with the original phase and transformed back. Removing the rahmonics of a gear's
//! rotation period removes its harmonics and sidebands and leaves the bearing signal.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::Serialize;

use crate::error::{AnalysisError, Result, check_fs, check_samples, invalid};

/// A cepstrum over quefrency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cepstrum {
    /// Quefrency spacing `1 / fs` \[s\], first value at 0.
    pub dq_s: f64,
    /// Values (`N`, the whole quefrency axis; the second half mirrors the first).
    pub values: Vec<f64>,
}

impl Cepstrum {
    /// Quefrency of value `n` \[s\].
    pub fn quefrency_s(&self, n: usize) -> f64 {
        n as f64 * self.dq_s
    }
}

/// `(spectrum, ln|X|)` of `x`.
fn log_spectrum(x: &[f64], fs_hz: f64) -> Result<(Vec<Complex64>, Vec<f64>)> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    if x.len() < 4 {
        return Err(AnalysisError::TooShort {
            what: "a cepstrum",
            need: 4,
            got: x.len(),
        });
    }
    let mut spec: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(spec.len())
        .process(&mut spec);
    let max = spec.iter().map(|c| c.norm()).fold(0.0, f64::max);
    if max == 0.0 {
        return Err(invalid(
            "signal",
            "is all zeros: its log spectrum is undefined",
        ));
    }
    let floor = 1e-12 * max;
    let log = spec.iter().map(|c| c.norm().max(floor).ln()).collect();
    Ok((spec, log))
}

fn inverse_real(v: &[f64]) -> Vec<Complex64> {
    let mut buf: Vec<Complex64> = v.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    let n = buf.len() as f64;
    FftPlanner::<f64>::new()
        .plan_fft_inverse(buf.len())
        .process(&mut buf);
    buf.iter_mut().for_each(|c| *c /= n);
    buf
}

/// Real cepstrum `IFFT(ln |X|)` of `x` sampled at `fs_hz` \[Hz\].
pub fn real_cepstrum(x: &[f64], fs_hz: f64) -> Result<Cepstrum> {
    let (_, log) = log_spectrum(x, fs_hz)?;
    Ok(Cepstrum {
        dq_s: 1.0 / fs_hz,
        values: inverse_real(&log).iter().map(|c| c.re).collect(),
    })
}

/// Power cepstrum `|IFFT(ln |X|^2)|^2` of `x` sampled at `fs_hz` \[Hz\].
pub fn power_cepstrum(x: &[f64], fs_hz: f64) -> Result<Cepstrum> {
    let (_, log) = log_spectrum(x, fs_hz)?;
    let log2: Vec<f64> = log.iter().map(|v| 2.0 * v).collect();
    Ok(Cepstrum {
        dq_s: 1.0 / fs_hz,
        values: inverse_real(&log2).iter().map(|c| c.norm_sqr()).collect(),
    })
}

/// How to edit the real cepstrum in [`lifter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lifter {
    /// Zero the rahmonics `m q` (`m = 1 ..= rahmonics`) of the quefrency `quefrency_s`
    /// \[s\], each over `+- half_width_s` \[s\] (at least one sample), on both halves.
    Comb {
        /// Base quefrency \[s\] (the period of the family to remove, `1 / spacing`).
        quefrency_s: f64,
        /// Number of rahmonics removed.
        rahmonics: usize,
        /// Half-width of each notch \[s\].
        half_width_s: f64,
    },
    /// Keep quefrencies below `cutoff_s` \[s\] (the spectral envelope).
    ShortPass {
        /// Cutoff \[s\].
        cutoff_s: f64,
    },
    /// Keep quefrencies from `cutoff_s` \[s\] on (and the mean log level at 0).
    LongPass {
        /// Cutoff \[s\].
        cutoff_s: f64,
    },
}

/// `x` with its real cepstrum edited by `lifter`, the edited magnitude recombined with
/// the original phase (module docs). Same length as `x`.
pub fn lifter(x: &[f64], fs_hz: f64, lifter: &Lifter) -> Result<Vec<f64>> {
    let (spec, log) = log_spectrum(x, fs_hz)?;
    let n = x.len();
    let mut c: Vec<Complex64> = inverse_real(&log);
    let idx = |q: f64| (q * fs_hz).round();
    // `keep(n)` for the first half; the second half mirrors it
    let keep: Box<dyn Fn(usize) -> bool> = match *lifter {
        Lifter::Comb {
            quefrency_s,
            rahmonics,
            half_width_s,
        } => {
            if !(quefrency_s.is_finite()
                && quefrency_s > 0.0
                && half_width_s.is_finite()
                && half_width_s >= 0.0)
            {
                return Err(invalid(
                    "comb lifter [s]",
                    format!(
                        "need a positive quefrency and a non-negative half-width, got {quefrency_s}, {half_width_s}"
                    ),
                ));
            }
            let q = quefrency_s * fs_hz;
            let hw = idx(half_width_s).max(0.0);
            if q - hw < 1.0 {
                return Err(invalid(
                    "comb lifter [s]",
                    "the first notch reaches quefrency 0 (the mean log level)",
                ));
            }
            Box::new(move |k| {
                let m = (k as f64 / q).round();
                !(m >= 1.0 && m <= rahmonics as f64 && (k as f64 - m * q).abs() <= hw + 0.5)
            })
        }
        Lifter::ShortPass { cutoff_s } | Lifter::LongPass { cutoff_s } => {
            if !(cutoff_s.is_finite() && cutoff_s > 0.0) {
                return Err(invalid(
                    "lifter cutoff [s]",
                    format!("must be positive, got {cutoff_s}"),
                ));
            }
            let k0 = idx(cutoff_s);
            if matches!(lifter, Lifter::ShortPass { .. }) {
                Box::new(move |k| (k as f64) < k0)
            } else {
                Box::new(move |k| k == 0 || (k as f64) >= k0)
            }
        }
    };
    for (k, ck) in c.iter_mut().enumerate().skip(1) {
        if !keep(k.min(n - k)) {
            *ck = Complex64::default();
        }
    }
    // back to the log magnitude, then the magnitude with the original phase
    FftPlanner::<f64>::new().plan_fft_forward(n).process(&mut c);
    let mut y: Vec<Complex64> = spec
        .iter()
        .zip(&c)
        .map(|(s, l)| {
            let mag = l.re.exp();
            let phase = if s.norm() > 0.0 {
                s / s.norm()
            } else {
                Complex64::new(1.0, 0.0)
            };
            phase * mag
        })
        .collect();
    FftPlanner::<f64>::new().plan_fft_inverse(n).process(&mut y);
    Ok(y.iter().map(|v| v.re / n as f64).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_testkit::rng::gaussian_noise;

    /// White noise plus its echo `0.5 x(t - 250 samples)`: the real cepstrum has `a/2`
    /// = 0.25 at 250 samples (and `-a^2/4` at 500). The noise's own cepstrum scatters:
    /// `ln |X|` of Gaussian noise has a standard deviation `pi / sqrt 24` = 0.64 per bin,
    /// each cepstral value `0.64 / sqrt N` = 0.0025 for `N = 2^16`; 0.01 is 4 of them.
    #[test]
    fn an_echo_gives_a_rahmonic_at_its_delay() {
        let n = 1 << 16;
        let fs = 1000.0;
        let (a, d) = (0.5, 250);
        let s = gaussian_noise(n + d, 1.0, 5);
        let x: Vec<f64> = (0..n).map(|i| s[i + d] + a * s[i]).collect();
        let c = real_cepstrum(&x, fs).unwrap();
        let (k, &v) = c.values[20..n / 2]
            .iter()
            .enumerate()
            .max_by(|p, q| p.1.abs().total_cmp(&q.1.abs()))
            .unwrap();
        assert_eq!(k + 20, d);
        assert!((c.quefrency_s(k + 20) - 0.25).abs() < 1e-12);
        assert!((v - a / 2.0).abs() < 0.01, "{v}");
        assert!(
            (c.values[2 * d] + a * a / 4.0).abs() < 0.01,
            "{}",
            c.values[2 * d]
        );
        let p = power_cepstrum(&x, fs).unwrap();
        assert!((p.values[d] - (2.0 * c.values[d]).powi(2)).abs() < 1e-9);

        // the comb lifter at the delay removes the echo's rahmonics
        let y = lifter(
            &x,
            fs,
            &Lifter::Comb {
                quefrency_s: 0.25,
                rahmonics: 5,
                half_width_s: 0.0,
            },
        )
        .unwrap();
        let cy = real_cepstrum(&y, fs).unwrap();
        for m in 1..=5 {
            assert!(
                cy.values[m * d].abs() < 0.01,
                "rahmonic {m}: {}",
                cy.values[m * d]
            );
        }
        // a short-pass lifter keeps only the smooth envelope
        let z = lifter(&x, fs, &Lifter::ShortPass { cutoff_s: 0.1 }).unwrap();
        let cz = real_cepstrum(&z, fs).unwrap();
        assert!(cz.values[d].abs() < 0.01);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(real_cepstrum(&[], 1.0).is_err());
        assert!(real_cepstrum(&[1.0, 2.0], 1.0).is_err());
        assert!(real_cepstrum(&[0.0; 16], 1.0).is_err());
        assert!(power_cepstrum(&[1.0; 16], -1.0).is_err());
        let x = gaussian_noise(64, 1.0, 1);
        assert!(
            lifter(
                &x,
                10.0,
                &Lifter::Comb {
                    quefrency_s: 0.0,
                    rahmonics: 1,
                    half_width_s: 0.0
                }
            )
            .is_err()
        );
        assert!(
            lifter(
                &x,
                10.0,
                &Lifter::Comb {
                    quefrency_s: 0.1,
                    rahmonics: 1,
                    half_width_s: 0.1
                }
            )
            .is_err()
        );
        assert!(lifter(&x, 10.0, &Lifter::ShortPass { cutoff_s: f64::NAN }).is_err());
    }
}
