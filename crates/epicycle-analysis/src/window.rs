//! Spectral windows and their corrections.
//!
//! All windows are the *periodic* (DFT-even) form, `w[n]` for `n = 0..N`, which is the
//! right one for spectral analysis: the cosine-sum windows then have an exact DFT with
//! `2M+1` non-zero bins, and the closed-form kernel [`Window::kernel`] holds.
//!
//! | window | coherent gain | ENBW (bins) | max. scalloping loss |
//! |---|---|---|---|
//! | rectangular | 1 | 1 | 3.92 dB (36 %) |
//! | Hann | 0.5 | 1.5 | 1.42 dB (15 %) |
//! | flat-top (5 terms, `a = 0.21557895, 0.41663158, 0.277263158, 0.083578947, 0.006947368`) | 0.2156 | 3.77 | < 0.01 dB (0.1 %) |

use serde::Serialize;

/// A spectral window of the cosine-sum family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Window {
    /// No weighting (`w = 1`). Best resolution, worst leakage and amplitude error.
    Rectangular,
    /// Hann window `0.5 - 0.5 cos(2 pi n / N)`. The default for frequency analysis.
    #[default]
    Hann,
    /// Five-term flat-top window (the coefficients of MATLAB's `flattopwin`):
    /// the amplitude of a tone is read within 0.1 % wherever it falls between bins.
    FlatTop,
}

impl Window {
    /// Coefficients `a_m` of the cosine sum `w[n] = sum_m (-1)^m a_m cos(2 pi m n / N)`.
    pub fn cosine_coefficients(self) -> &'static [f64] {
        match self {
            Window::Rectangular => &[1.0],
            Window::Hann => &[0.5, 0.5],
            Window::FlatTop => &[
                0.215_578_95,
                0.416_631_58,
                0.277_263_158,
                0.083_578_947,
                0.006_947_368,
            ],
        }
    }

    /// The `n` window samples (periodic form).
    pub fn coefficients(self, n: usize) -> Vec<f64> {
        let a = self.cosine_coefficients();
        (0..n)
            .map(|i| {
                let x = std::f64::consts::TAU * i as f64 / n as f64;
                a.iter()
                    .enumerate()
                    .map(|(m, &am)| {
                        let s = if m % 2 == 0 { 1.0 } else { -1.0 };
                        s * am * (m as f64 * x).cos()
                    })
                    .sum()
            })
            .collect()
    }

    /// Coherent gain `mean(w)` for a long window: the factor by which a tone's DFT
    /// peak is reduced. Amplitude spectra divide by `sum(w)` to undo it.
    pub fn coherent_gain(self) -> f64 {
        self.cosine_coefficients()[0]
    }

    /// Equivalent noise bandwidth in bins, `N sum(w^2) / (sum w)^2`, for a long window.
    pub fn enbw_bins(self) -> f64 {
        let a = self.cosine_coefficients();
        let s2: f64 = a[0] * a[0] + a[1..].iter().map(|v| v * v / 2.0).sum::<f64>();
        s2 / (a[0] * a[0])
    }

    /// Normalised magnitude response of the window at `d` bins from a tone (real, can be
    /// negative in the side lobes; `kernel(0) = 1`). Closed form for a long window:
    /// `W(d) = [a0 sinc(d) + sum_m a_m/2 (sinc(d-m) + sinc(d+m))] / a0`,
    /// `sinc(x) = sin(pi x)/(pi x)`. Used for the sub-bin peak correction.
    pub fn kernel(self, d: f64) -> f64 {
        let a = self.cosine_coefficients();
        let mut s = a[0] * sinc(d);
        for (m, &am) in a.iter().enumerate().skip(1) {
            let m = m as f64;
            s += am / 2.0 * (sinc(d - m) + sinc(d + m));
        }
        s / a[0]
    }

    /// Short lowercase name (`rectangular`, `hann`, `flat-top`).
    pub fn name(self) -> &'static str {
        match self {
            Window::Rectangular => "rectangular",
            Window::Hann => "hann",
            Window::FlatTop => "flat-top",
        }
    }
}

impl std::str::FromStr for Window {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "rect" | "rectangular" | "boxcar" | "none" => Ok(Window::Rectangular),
            "hann" | "hanning" => Ok(Window::Hann),
            "flattop" | "flat-top" | "flat_top" => Ok(Window::FlatTop),
            other => Err(format!(
                "unknown window `{other}` (expected rectangular, hann or flat-top)"
            )),
        }
    }
}

/// `sin(pi x) / (pi x)`, 1 at 0.
pub(crate) fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-12 {
        1.0
    } else {
        let px = std::f64::consts::PI * x;
        px.sin() / px
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gains_match_the_samples() {
        for w in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let n = 4096;
            let c = w.coefficients(n);
            let sum: f64 = c.iter().sum();
            let sum2: f64 = c.iter().map(|v| v * v).sum();
            assert!((sum / n as f64 - w.coherent_gain()).abs() < 1e-9, "{w:?}");
            let enbw = n as f64 * sum2 / (sum * sum);
            assert!((enbw - w.enbw_bins()).abs() < 1e-9, "{w:?}");
            assert!((w.kernel(0.0) - 1.0).abs() < 1e-12);
        }
        assert!((Window::Hann.enbw_bins() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn hann_kernel_closed_form() {
        for d in [0.1, 0.3, 0.5, 0.77] {
            let exact = sinc(d) / (1.0 - d * d);
            assert!((Window::Hann.kernel(d) - exact).abs() < 1e-12);
        }
    }
}
