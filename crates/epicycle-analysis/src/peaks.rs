//! Peak finding in amplitude spectra with sub-bin frequency and amplitude correction.
//!
//! A tone between two bins is seen at the nearer bin `k`, lowered by the window's
//! scalloping loss. Two corrections are offered ([`Interpolation`]):
//!
//! * [`Interpolation::WindowKernel`] (default): the ratio of the larger neighbour to the
//!   peak bin, `A1 / A0`, is a known monotonic function of the tone's offset `u` for the
//!   window used: `A1 / A0 = |W(h - u)| / |W(u)|` with `W` the window's kernel
//!   ([`crate::Window::kernel`]) and `h = df / resolution` (1 for a plain FFT, less for a
//!   zero-padded or zoomed grid). It is solved for `u` by bisection, and the amplitude is
//!   `A0 / |W(u)|`. For Hann this is the closed form `u = (2 A1 - A0) / (A0 + A1)`,
//!   for the rectangular window `u = A1 / (A0 + A1)`. Exact for an isolated tone.
//! * [`Interpolation::ParabolicLog`]: a parabola through the logarithms of the three
//!   values around the peak (Gaussian interpolation). Window-independent, biased by a few
//!   hundredths of a bin for Hann; the kernel method is preferred.

use serde::Serialize;

use crate::spectrum::{Spectrum, to_db};
use crate::window::Window;

/// How the frequency and amplitude of a peak are refined between grid points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interpolation {
    /// The grid value and frequency, uncorrected.
    None,
    /// Window-specific correction from the window's kernel (see module docs).
    #[default]
    WindowKernel,
    /// Parabola through the log amplitudes of the peak and its two neighbours.
    ParabolicLog,
}

/// A spectral peak.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// Refined frequency \[Hz\].
    pub freq_hz: f64,
    /// Refined peak amplitude (signal unit).
    pub amplitude: f64,
    /// Index of the grid point at the maximum.
    pub index: usize,
    /// Height above the local median of the spectrum \[dB\].
    pub prominence_db: f64,
}

impl Peak {
    /// Amplitude in dB relative to `reference`.
    pub fn amplitude_db(&self, reference: f64) -> f64 {
        to_db(self.amplitude, reference)
    }
}

/// Options of [`find_peaks`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeakOptions {
    /// Keep at most this many peaks (the strongest).
    pub max_peaks: usize,
    /// Only peaks at least this high above the median of the spectrum within
    /// `±background_bins` \[dB\]; 0 keeps every local maximum.
    pub min_prominence_db: f64,
    /// Half width of the neighbourhood for the background median \[grid points\].
    pub background_bins: usize,
    /// Minimum distance between two reported peaks \[Hz\]; `None` = the window's main-lobe
    /// half width (1, 2 and 5 resolution bins for rectangular, Hann and flat-top).
    pub min_separation_hz: Option<f64>,
    /// Search only in `[lo, hi]` \[Hz\]; `None` = all but the DC line.
    pub band_hz: Option<(f64, f64)>,
    /// Sub-bin refinement.
    pub interpolation: Interpolation,
    /// Ignore peaks more than this far below the largest value of the searched band \[dB\]
    /// (numerical noise of a clean synthetic signal lies some 300 dB down).
    pub range_db: f64,
}

impl Default for PeakOptions {
    fn default() -> Self {
        PeakOptions {
            max_peaks: 10,
            min_prominence_db: 6.0,
            background_bins: 50,
            min_separation_hz: None,
            band_hz: None,
            interpolation: Interpolation::WindowKernel,
            range_db: 120.0,
        }
    }
}

/// Main-lobe half width of a window \[resolution bins\].
fn main_lobe_half_width(w: Window) -> f64 {
    match w {
        Window::Rectangular => 1.0,
        Window::Hann => 2.0,
        Window::FlatTop => 5.0,
    }
}

/// Local maxima of `s`, filtered by prominence and separation, strongest first, each
/// refined by `opt.interpolation`.
pub fn find_peaks(s: &Spectrum, opt: &PeakOptions) -> Vec<Peak> {
    let a = &s.amplitude;
    let n = a.len();
    if n < 3 || opt.max_peaks == 0 {
        return Vec::new();
    }
    let (lo, hi) = opt
        .band_hz
        .unwrap_or((s.f0_hz + 0.5 * s.df_hz, f64::INFINITY));
    let in_band = |k: usize| {
        let f = s.freq_hz(k);
        f >= lo && f <= hi
    };
    let top = (0..n)
        .filter(|&k| in_band(k))
        .map(|k| a[k])
        .fold(0.0, f64::max);
    let floor = top * 10f64.powf(-opt.range_db / 20.0);
    let mut cands: Vec<(usize, f64)> = Vec::new();
    for k in 1..n - 1 {
        let local_max = a[k] > a[k - 1] && a[k] >= a[k + 1];
        if !(in_band(k) && local_max && a[k] > 0.0 && a[k] >= floor) {
            continue;
        }
        let prom = if opt.min_prominence_db > 0.0 {
            let b0 = k.saturating_sub(opt.background_bins);
            let b1 = (k + opt.background_bins + 1).min(n);
            let mut nb: Vec<f64> = a[b0..b1].to_vec();
            let mid = nb.len() / 2;
            let (_, &mut med, _) = nb.select_nth_unstable_by(mid, f64::total_cmp);
            if med > 0.0 { to_db(a[k], med) } else { 400.0 }
        } else {
            0.0
        };
        if prom >= opt.min_prominence_db {
            cands.push((k, prom));
        }
    }
    cands.sort_by(|x, y| a[y.0].total_cmp(&a[x.0]));
    let sep = opt
        .min_separation_hz
        .unwrap_or(main_lobe_half_width(s.window) * s.resolution_hz);
    let mut out: Vec<Peak> = Vec::new();
    for (k, prom) in cands {
        if out.len() >= opt.max_peaks {
            break;
        }
        let f = s.freq_hz(k);
        if out.iter().any(|p| (s.freq_hz(p.index) - f).abs() < sep) {
            continue;
        }
        let mut p = interpolate_peak(s, k, opt.interpolation);
        p.prominence_db = prom;
        out.push(p);
    }
    out
}

/// Refine the peak at grid index `k` of `s` (a local maximum) with `method`.
/// At the ends of the grid the uncorrected value is returned.
pub fn interpolate_peak(s: &Spectrum, k: usize, method: Interpolation) -> Peak {
    let a = &s.amplitude;
    let raw = Peak {
        freq_hz: s.freq_hz(k),
        amplitude: a.get(k).copied().unwrap_or(0.0),
        index: k,
        prominence_db: 0.0,
    };
    if k == 0 || k + 1 >= a.len() || a[k] <= 0.0 {
        return raw;
    }
    let (am, a0, ap) = (a[k - 1], a[k], a[k + 1]);
    match method {
        Interpolation::None => raw,
        Interpolation::ParabolicLog => {
            if am <= 0.0 || ap <= 0.0 {
                return raw;
            }
            let (lm, l0, lp) = (am.ln(), a0.ln(), ap.ln());
            let den = lm - 2.0 * l0 + lp;
            if den >= 0.0 {
                return raw;
            }
            let d = (0.5 * (lm - lp) / den).clamp(-0.5, 0.5);
            Peak {
                freq_hz: s.freq_hz(k) + d * s.df_hz,
                amplitude: (l0 - 0.25 * (lm - lp) * d).exp(),
                ..raw
            }
        }
        Interpolation::WindowKernel => {
            let (a1, sign) = if ap >= am { (ap, 1.0) } else { (am, -1.0) };
            let h = s.df_hz / s.resolution_hz; // grid spacing in resolution bins
            let w = s.window;
            let ratio = |u: f64| w.kernel(h - u).abs() / w.kernel(u).abs().max(1e-300);
            let target = a1 / a0;
            let (mut lo, mut hi) = (0.0, h / 2.0);
            let u = if target <= ratio(lo) {
                0.0
            } else if target >= ratio(hi) {
                hi
            } else {
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if ratio(mid) < target {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            };
            Peak {
                freq_hz: s.freq_hz(k) + sign * u * s.resolution_hz,
                amplitude: a0 / w.kernel(u).abs().max(1e-300),
                ..raw
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{SpectrumOptions, amplitude_spectrum, amplitude_spectrum_with};
    use epicycle_testkit::signal::sine;

    fn strongest(s: &Spectrum, m: Interpolation) -> Peak {
        let opt = PeakOptions {
            max_peaks: 1,
            interpolation: m,
            ..Default::default()
        };
        find_peaks(s, &opt)[0]
    }

    /// Off-bin tones: the kernel correction gives the frequency within 0.1 bin and, with
    /// the flat-top window, the amplitude within 1 % (in fact far better).
    #[test]
    fn off_bin_tones_frequency_and_amplitude() {
        let fs = 4096.0;
        let n = 4096; // 1 Hz bins
        for &f in &[200.0, 200.1, 200.25, 200.5, 333.77, 1000.93] {
            let x = sine(n, fs, f, 0.8, 0.4);
            for w in [Window::Rectangular, Window::Hann, Window::FlatTop] {
                let s = amplitude_spectrum(&x, fs, w).unwrap();
                let p = strongest(&s, Interpolation::WindowKernel);
                let err_bins = (p.freq_hz - f).abs() / s.df_hz;
                assert!(
                    err_bins < 0.1,
                    "{w:?} f={f}: {} ({err_bins} bins)",
                    p.freq_hz
                );
                if w == Window::FlatTop {
                    assert!(
                        (p.amplitude / 0.8 - 1.0).abs() < 0.01,
                        "{w:?} f={f}: {}",
                        p.amplitude
                    );
                    // also uncorrected, the flat-top reads within 1 %
                    let raw = strongest(&s, Interpolation::None);
                    assert!(
                        (raw.amplitude / 0.8 - 1.0).abs() < 0.01,
                        "raw f={f}: {}",
                        raw.amplitude
                    );
                }
                if w == Window::Hann {
                    // the Hann correction is exact for an isolated tone
                    assert!(err_bins < 0.01, "f={f}: {err_bins}");
                    assert!(
                        (p.amplitude / 0.8 - 1.0).abs() < 0.005,
                        "hann f={f}: {}",
                        p.amplitude
                    );
                }
            }
        }
    }

    #[test]
    fn parabolic_log_on_hann_is_within_a_tenth_of_a_bin() {
        let fs = 1000.0;
        for &f in &[100.0, 100.2, 100.5, 100.8, 250.33] {
            let x = sine(1000, fs, f, 1.0, 0.0);
            let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
            let p = strongest(&s, Interpolation::ParabolicLog);
            assert!((p.freq_hz - f).abs() < 0.1, "f={f}: {}", p.freq_hz);
        }
    }

    #[test]
    fn kernel_correction_on_zero_padded_grid() {
        let fs = 1000.0;
        let f = 123.456;
        let x = sine(1000, fs, f, 2.0, 1.0);
        let s = amplitude_spectrum_with(
            &x,
            fs,
            &SpectrumOptions {
                window: Window::Hann,
                n_fft: Some(4000),
                remove_mean: false,
            },
        )
        .unwrap();
        let p = strongest(&s, Interpolation::WindowKernel);
        assert!((p.freq_hz - f).abs() < 0.01, "{}", p.freq_hz);
        assert!((p.amplitude - 2.0).abs() < 0.01, "{}", p.amplitude);
    }

    #[test]
    fn two_tones_strongest_first() {
        let fs = 1000.0;
        let mut x = sine(2000, fs, 50.3, 1.0, 0.0);
        for (v, t) in x.iter_mut().zip(sine(2000, fs, 175.6, 0.3, 0.2)) {
            *v += t;
        }
        let s = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        let p = find_peaks(&s, &PeakOptions::default());
        assert_eq!(p.len(), 2, "{p:?}");
        assert!((p[0].freq_hz - 50.3).abs() < 0.05 && (p[1].freq_hz - 175.6).abs() < 0.05);
    }
}
