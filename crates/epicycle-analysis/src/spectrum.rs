//! Amplitude spectrum, Welch power spectral density and the zoomed band
//! ("refinement spectrum").
//!
//! Scaling convention (one-sided amplitude spectrum): a sine `A sin(2 pi f t)` shows the
//! value `A` at `f` (peak amplitude, not RMS), whatever the window: bins `1..N/2` are
//! `2 |X_k| / sum(w)`, the DC bin (and the Nyquist bin for even `N`) `|X_k| / sum(w)`.
//! Between bins the value drops by the window's scalloping loss, which
//! [`crate::peaks`] corrects.

use realfft::RealFftPlanner;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::Serialize;

use crate::error::{Result, check_fs, check_samples, invalid};
use crate::window::Window;

/// A one-sided amplitude spectrum on a uniform frequency grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// Frequency of the first value \[Hz\] (0 for a full spectrum, the band start for a zoom).
    pub f0_hz: f64,
    /// Spacing of the values \[Hz\].
    pub df_hz: f64,
    /// Resolution of the record, `fs / n_samples` \[Hz\]: the bin width to which the
    /// window's main lobe refers. Equal to `df_hz` unless zero-padded or zoomed.
    pub resolution_hz: f64,
    /// Sampling rate of the analysed signal \[Hz\].
    pub fs_hz: f64,
    /// Window applied before the transform.
    pub window: Window,
    /// Peak amplitude of each line, in the unit of the signal.
    pub amplitude: Vec<f64>,
}

impl Spectrum {
    /// Number of values.
    pub fn len(&self) -> usize {
        self.amplitude.len()
    }

    /// True when there are no values.
    pub fn is_empty(&self) -> bool {
        self.amplitude.is_empty()
    }

    /// Frequency of value `k` \[Hz\].
    pub fn freq_hz(&self, k: usize) -> f64 {
        self.f0_hz + k as f64 * self.df_hz
    }

    /// All frequencies \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        (0..self.len()).map(|k| self.freq_hz(k)).collect()
    }

    /// Amplitudes in dB relative to `reference` (same unit as the signal):
    /// `20 log10(A / reference)`, floored at -400 dB for zero values.
    pub fn amplitude_db(&self, reference: f64) -> Vec<f64> {
        self.amplitude
            .iter()
            .map(|&a| to_db(a, reference))
            .collect()
    }

    /// Index of the value nearest to `f_hz`, if inside the grid.
    pub fn index_of(&self, f_hz: f64) -> Option<usize> {
        let k = ((f_hz - self.f0_hz) / self.df_hz).round();
        (k >= 0.0 && (k as usize) < self.len()).then_some(k as usize)
    }
}

/// `20 log10(a / reference)`, floored at -400 dB.
pub fn to_db(a: f64, reference: f64) -> f64 {
    let r = a.abs() / reference;
    if r > 0.0 {
        (20.0 * r.log10()).max(-400.0)
    } else {
        -400.0
    }
}

/// Options of [`amplitude_spectrum_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Window.
    pub window: Window,
    /// Transform length; `None` = the signal length, larger = zero padding (finer grid,
    /// same resolution).
    pub n_fft: Option<usize>,
    /// Subtract the mean before windowing (removes the DC leakage around 0 Hz).
    pub remove_mean: bool,
}

impl Default for SpectrumOptions {
    fn default() -> Self {
        SpectrumOptions {
            window: Window::Hann,
            n_fft: None,
            remove_mean: false,
        }
    }
}

/// One-sided amplitude spectrum of `x` sampled at `fs_hz`, with `window`, over the
/// whole record (`N/2 + 1` lines, spacing `fs/N`).
pub fn amplitude_spectrum(x: &[f64], fs_hz: f64, window: Window) -> Result<Spectrum> {
    amplitude_spectrum_with(
        x,
        fs_hz,
        &SpectrumOptions {
            window,
            ..Default::default()
        },
    )
}

/// One-sided amplitude spectrum with explicit options (zero padding, mean removal).
pub fn amplitude_spectrum_with(x: &[f64], fs_hz: f64, opt: &SpectrumOptions) -> Result<Spectrum> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    let n = x.len();
    if n < 2 {
        return Err(crate::AnalysisError::TooShort {
            what: "a spectrum",
            need: 2,
            got: n,
        });
    }
    let n_fft = opt.n_fft.unwrap_or(n);
    if n_fft < n {
        return Err(invalid(
            "n_fft",
            format!("must be at least the signal length {n}, got {n_fft}"),
        ));
    }
    let w = opt.window.coefficients(n);
    let sum_w: f64 = w.iter().sum();
    let mean = if opt.remove_mean {
        x.iter().sum::<f64>() / n as f64
    } else {
        0.0
    };
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n_fft);
    let mut input = fft.make_input_vec();
    for (i, (&xi, &wi)) in x.iter().zip(&w).enumerate() {
        input[i] = (xi - mean) * wi;
    }
    let mut out = fft.make_output_vec();
    fft.process(&mut input, &mut out)
        .map_err(|e| invalid("fft", e.to_string()))?;
    let amplitude = one_sided(&out, n_fft, sum_w);
    Ok(Spectrum {
        f0_hz: 0.0,
        df_hz: fs_hz / n_fft as f64,
        resolution_hz: fs_hz / n as f64,
        fs_hz,
        window: opt.window,
        amplitude,
    })
}

/// Scale a half-complex FFT output into one-sided peak amplitudes.
pub(crate) fn one_sided(out: &[Complex64], n_fft: usize, sum_w: f64) -> Vec<f64> {
    let last = out.len() - 1;
    out.iter()
        .enumerate()
        .map(|(k, c)| {
            let single = k == 0 || (n_fft % 2 == 0 && k == last);
            let f = if single { 1.0 } else { 2.0 };
            f * c.norm() / sum_w
        })
        .collect()
}

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Psd {
    /// Spacing of the values \[Hz\] (`fs / segment_len`), first value at 0 Hz.
    pub df_hz: f64,
    /// Number of segments averaged.
    pub segments: usize,
    /// Power spectral density \[unit^2/Hz\]; `sum(psd) * df` is the variance of the signal.
    pub psd: Vec<f64>,
}

impl Psd {
    /// All frequencies \[Hz\].
    pub fn frequencies_hz(&self) -> Vec<f64> {
        (0..self.psd.len()).map(|k| k as f64 * self.df_hz).collect()
    }
}

/// Options of [`welch_psd`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Window of each segment.
    pub window: Window,
    /// Segment length \[samples\].
    pub segment_len: usize,
    /// Overlap between segments \[samples\], less than `segment_len`.
    pub overlap: usize,
}

impl WelchOptions {
    /// Hann segments of `segment_len` samples with 50 % overlap (the usual choice).
    pub fn hann(segment_len: usize) -> Self {
        WelchOptions {
            window: Window::Hann,
            segment_len,
            overlap: segment_len / 2,
        }
    }
}

/// Welch power spectral density: the signal is cut in overlapping segments, each has its
/// mean removed and is windowed; the periodograms `|X_k|^2 / (fs sum w^2)` (doubled
/// except at DC and Nyquist) are averaged. Same scaling as `scipy.signal.welch`
/// with `scaling='density'`.
pub fn welch_psd(x: &[f64], fs_hz: f64, opt: &WelchOptions) -> Result<Psd> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    let l = opt.segment_len;
    if l < 2 {
        return Err(invalid(
            "segment_len",
            format!("must be at least 2, got {l}"),
        ));
    }
    if opt.overlap >= l {
        return Err(invalid(
            "overlap",
            format!("must be less than segment_len {l}, got {}", opt.overlap),
        ));
    }
    if x.len() < l {
        return Err(crate::AnalysisError::TooShort {
            what: "a Welch segment",
            need: l,
            got: x.len(),
        });
    }
    let hop = l - opt.overlap;
    let w = opt.window.coefficients(l);
    let sum_w2: f64 = w.iter().map(|v| v * v).sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(l);
    let mut input = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    let mut acc = vec![0.0; out.len()];
    let mut segments = 0;
    let mut start = 0;
    while start + l <= x.len() {
        let seg = &x[start..start + l];
        let mean = seg.iter().sum::<f64>() / l as f64;
        for i in 0..l {
            input[i] = (seg[i] - mean) * w[i];
        }
        fft.process(&mut input, &mut out)
            .map_err(|e| invalid("fft", e.to_string()))?;
        for (a, c) in acc.iter_mut().zip(&out) {
            *a += c.norm_sqr();
        }
        segments += 1;
        start += hop;
    }
    let last = acc.len() - 1;
    let scale = 1.0 / (fs_hz * sum_w2 * segments as f64);
    let psd = acc
        .iter()
        .enumerate()
        .map(|(k, &p)| {
            let single = k == 0 || (l % 2 == 0 && k == last);
            p * scale * if single { 1.0 } else { 2.0 }
        })
        .collect();
    Ok(Psd {
        df_hz: fs_hz / l as f64,
        segments,
        psd,
    })
}

/// Zoomed amplitude spectrum ("refinement spectrum") of the whole record on `n_points`
/// frequencies evenly spaced from `f_lo_hz` to `f_hi_hz` (inclusive), computed with the
/// chirp-z transform (Bluestein's algorithm).
///
/// Why chirp-z: it evaluates exactly the same windowed DTFT as the full FFT, but on an
/// arbitrary grid inside the band, in `O((N + M) log(N + M))` operations. A direct DFT
/// over the band costs `O(N M)` (a 2^20-sample record on 2000 points: 2e9 operations);
/// a zoom-FFT by heterodyning + decimation needs an anti-alias filter whose ripple
/// would spoil the amplitude accuracy; zero padding refines the whole axis at the cost
/// of a huge transform. The amplitude scaling is the same as [`amplitude_spectrum`]
/// (a tone of amplitude `A` shows `A`), so the window corrections apply unchanged.
///
/// Note: the grid spacing can be as fine as wanted, but the ability to separate two
/// tones stays the record's `fs/N` times the window's main-lobe width; the finer grid
/// shows the lobe shape and locates peaks precisely.
pub fn zoom_spectrum(
    x: &[f64],
    fs_hz: f64,
    window: Window,
    f_lo_hz: f64,
    f_hi_hz: f64,
    n_points: usize,
) -> Result<Spectrum> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    if !(f_lo_hz.is_finite() && f_hi_hz.is_finite() && f_lo_hz >= 0.0 && f_hi_hz > f_lo_hz) {
        return Err(invalid(
            "band [Hz]",
            format!("need 0 <= lo < hi, got {f_lo_hz}..{f_hi_hz}"),
        ));
    }
    if f_hi_hz > fs_hz / 2.0 {
        return Err(invalid(
            "band [Hz]",
            format!(
                "upper edge {f_hi_hz} Hz is above Nyquist {} Hz",
                fs_hz / 2.0
            ),
        ));
    }
    if n_points < 2 {
        return Err(invalid(
            "n_points",
            format!("must be at least 2, got {n_points}"),
        ));
    }
    let n = x.len();
    let m = n_points;
    let df = (f_hi_hz - f_lo_hz) / (m - 1) as f64;
    let r = df / fs_hz;
    let a = f_lo_hz / fs_hz;
    let w = window.coefficients(n);
    let sum_w: f64 = w.iter().sum();
    let l = (n + m - 1).next_power_of_two();
    let pi = std::f64::consts::PI;
    // chirp phase pi r k^2, with k^2 exact in f64 up to 2^53
    let chirp = |k: f64| pi * r * k * k;
    let mut y = vec![Complex64::new(0.0, 0.0); l];
    for i in 0..n {
        let fi = i as f64;
        let ph = -2.0 * pi * (a * fi).fract() - chirp(fi);
        y[i] = Complex64::from_polar(x[i] * w[i], ph);
    }
    let mut v = vec![Complex64::new(0.0, 0.0); l];
    for (k, vk) in v.iter_mut().enumerate().take(m) {
        *vk = Complex64::from_polar(1.0, chirp(k as f64));
    }
    for k in 1..n {
        v[l - k] = Complex64::from_polar(1.0, chirp(k as f64));
    }
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(l);
    let inv = planner.plan_fft_inverse(l);
    fwd.process(&mut y);
    fwd.process(&mut v);
    for (yi, vi) in y.iter_mut().zip(&v) {
        *yi *= vi;
    }
    inv.process(&mut y);
    let amplitude = (0..m)
        .map(|k| {
            let c = y[k] / l as f64;
            let f = f_lo_hz + k as f64 * df;
            let single = f == 0.0 || (f - fs_hz / 2.0).abs() < 1e-12 * fs_hz;
            let s = if single { 1.0 } else { 2.0 };
            s * c.norm() / sum_w
        })
        .collect();
    Ok(Spectrum {
        f0_hz: f_lo_hz,
        df_hz: df,
        resolution_hz: fs_hz / n as f64,
        fs_hz,
        window,
        amplitude,
    })
}

/// A windowed record prepared for its discrete-time Fourier transform at any frequency,
/// one frequency at a time (a single-frequency DFT, as in Goertzel's algorithm).
///
/// Where [`zoom_spectrum`] gives a whole band at once on an even grid, this evaluates
/// exact, arbitrary frequencies, also negative ones of a complex signal `x + i y` (a
/// vector turning clockwise), at `O(N)` per frequency. The mean is removed and the window
/// applied once, when the record is prepared.
///
/// Scaling as [`amplitude_spectrum`]: a real tone `A sin(2 pi f t)` shows `A` at `+-f`; a
/// complex vector of length `A` turning at `f` (negative: clockwise) shows `A` at `f`.
#[derive(Debug, Clone)]
pub struct ToneDft {
    re: Vec<f64>,
    im: Option<Vec<f64>>,
    fs_hz: f64,
    gain: f64,
}

impl ToneDft {
    /// Prepare the real signal `x` sampled at `fs_hz`: mean removed, `window` applied.
    pub fn real(x: &[f64], fs_hz: f64, window: Window) -> Result<Self> {
        check_samples(x)?;
        check_fs(fs_hz)?;
        let w = window.coefficients(x.len());
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        // A real tone splits between +f and -f.
        let gain = 0.5 * w.iter().sum::<f64>();
        Ok(Self {
            re: x.iter().zip(&w).map(|(v, w)| w * (v - mean)).collect(),
            im: None,
            fs_hz,
            gain,
        })
    }

    /// Prepare the complex signal `re + i im` (of equal lengths) sampled at `fs_hz`: the
    /// mean of each part removed, `window` applied.
    pub fn complex(re: &[f64], im: &[f64], fs_hz: f64, window: Window) -> Result<Self> {
        check_samples(re)?;
        check_samples(im)?;
        check_fs(fs_hz)?;
        if re.len() != im.len() {
            return Err(invalid(
                "imaginary part",
                format!("has {} samples, the real part {}", im.len(), re.len()),
            ));
        }
        let w = window.coefficients(re.len());
        let prepared = |x: &[f64]| -> Vec<f64> {
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            x.iter().zip(&w).map(|(v, w)| w * (v - mean)).collect()
        };
        Ok(Self {
            re: prepared(re),
            im: Some(prepared(im)),
            fs_hz,
            gain: w.iter().sum::<f64>(),
        })
    }

    /// Sampling rate of the record \[Hz\].
    pub fn fs_hz(&self) -> f64 {
        self.fs_hz
    }

    /// Number of samples of the record.
    pub fn len(&self) -> usize {
        self.re.len()
    }

    /// True when the record has no samples (never: construction refuses them).
    pub fn is_empty(&self) -> bool {
        self.re.is_empty()
    }

    /// Amplitude at `f_hz` (any real frequency; negative ones matter for a complex
    /// signal, a real one is symmetric).
    ///
    /// The phasor `exp(-i 2 pi f n / fs)` turns by recurrence, renormalised every 1024
    /// samples: the values agree with a direct evaluation to about `1e-12` relative.
    pub fn amplitude(&self, f_hz: f64) -> f64 {
        let d = -std::f64::consts::TAU * f_hz / self.fs_hz;
        let (ds, dc) = d.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        let (mut ar, mut ai) = (0.0, 0.0);
        let turn = |i: usize, c: &mut f64, s: &mut f64| {
            let nc = *c * dc - *s * ds;
            *s = *s * dc + *c * ds;
            *c = nc;
            if i % 1024 == 1023 {
                let g = 1.0 / (*c * *c + *s * *s).sqrt();
                *c *= g;
                *s *= g;
            }
        };
        match &self.im {
            None => {
                for (i, &xr) in self.re.iter().enumerate() {
                    ar += xr * c;
                    ai += xr * s;
                    turn(i, &mut c, &mut s);
                }
            }
            Some(im) => {
                for (i, (&xr, &xi)) in self.re.iter().zip(im).enumerate() {
                    ar += xr * c - xi * s;
                    ai += xr * s + xi * c;
                    turn(i, &mut c, &mut s);
                }
            }
        }
        (ar * ar + ai * ai).sqrt() / self.gain
    }
}

/// Amplitude of the real signal `x` (sampled at `fs_hz`, mean removed, `window` applied)
/// at the single frequency `f_hz`, on or between bins: [`ToneDft::amplitude`] of a record
/// prepared for one frequency. A sine of amplitude `A` at `f_hz` shows `A` (within the
/// window's leakage of other lines).
pub fn tone_amplitude(x: &[f64], fs_hz: f64, window: Window, f_hz: f64) -> Result<f64> {
    Ok(ToneDft::real(x, fs_hz, window)?.amplitude(f_hz))
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_testkit::signal::sine;

    #[test]
    fn on_bin_tone_shows_its_amplitude() {
        let fs = 1000.0;
        let x = sine(1000, fs, 50.0, 2.5, 0.0);
        for w in [Window::Rectangular, Window::Hann, Window::FlatTop] {
            let s = amplitude_spectrum(&x, fs, w).unwrap();
            assert_eq!(s.len(), 501);
            assert!(
                (s.amplitude[50] - 2.5).abs() < 1e-9,
                "{w:?} {}",
                s.amplitude[50]
            );
        }
    }

    #[test]
    fn dc_is_not_doubled() {
        let x = vec![3.0; 64];
        let s = amplitude_spectrum(&x, 64.0, Window::Rectangular).unwrap();
        assert!((s.amplitude[0] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn flat_top_reads_off_bin_amplitude_within_1_percent_without_correction() {
        let fs = 2048.0;
        for f in [100.0, 100.25, 100.5, 100.73] {
            let x = sine(2048, fs, f, 1.7, 0.0);
            let s = amplitude_spectrum(&x, fs, Window::FlatTop).unwrap();
            let max = s.amplitude.iter().cloned().fold(0.0, f64::max);
            assert!((max / 1.7 - 1.0).abs() < 0.01, "f = {f}: {max}");
        }
    }

    #[test]
    fn welch_of_white_noise_integrates_to_the_variance() {
        // deterministic pseudo-random sequence (LCG), variance checked against the sample variance
        let mut s: u64 = 12345;
        let x: Vec<f64> = (0..1 << 16)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((s >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            })
            .collect();
        let fs = 1000.0;
        let p = welch_psd(&x, fs, &WelchOptions::hann(1024)).unwrap();
        let total: f64 = p.psd.iter().sum::<f64>() * p.df_hz;
        let var = 1.0 / 12.0;
        assert!((total / var - 1.0).abs() < 0.02, "{total} vs {var}");
        assert_eq!(p.segments, 127);
        // flat: the level is var / (fs/2)
        let mid: f64 = p.psd[100..400].iter().sum::<f64>() / 300.0;
        assert!((mid / (var / 500.0) - 1.0).abs() < 0.05);
    }

    #[test]
    fn zoom_matches_the_fft_on_its_bins_and_finds_the_true_peak() {
        let fs = 1000.0;
        let n = 1000;
        let x = sine(n, fs, 123.37, 1.0, 0.0);
        let full = amplitude_spectrum(&x, fs, Window::Hann).unwrap();
        // the zoom spectrum keeps the mean: give it the record without
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let xm: Vec<f64> = x.iter().map(|v| v - m).collect();
        let z = zoom_spectrum(&xm, fs, Window::Hann, 120.0, 126.0, 601).unwrap();
        // on-bin values agree with the FFT
        for f in [120.0, 123.0, 124.0, 126.0] {
            let a = full.amplitude[full.index_of(f).unwrap()];
            let b = z.amplitude[z.index_of(f).unwrap()];
            assert!((a - b).abs() < 1e-9, "{f}: {a} {b}");
        }
        // the fine grid peaks at the true frequency with the true amplitude
        let (k, &a) = z
            .amplitude
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!(
            (z.freq_hz(k) - 123.37).abs() <= 0.005 + 1e-9,
            "{}",
            z.freq_hz(k)
        );
        assert!((a - 1.0).abs() < 1e-3, "{a}");
    }

    #[test]
    fn tone_dft_agrees_with_the_zoom_spectrum_and_a_direct_sum() {
        let fs = 1000.0;
        let x: Vec<f64> = sine(3000, fs, 123.37, 1.0, 0.0)
            .iter()
            .zip(sine(3000, fs, 301.1, 0.25, 0.0))
            .map(|(a, b)| a + b + 0.7)
            .collect();
        let t = ToneDft::real(&x, fs, Window::Hann).unwrap();
        // the zoom spectrum keeps the mean: give it the record without
        let m = x.iter().sum::<f64>() / x.len() as f64;
        let xm: Vec<f64> = x.iter().map(|v| v - m).collect();
        let z = zoom_spectrum(&xm, fs, Window::Hann, 120.0, 126.0, 601).unwrap();
        for k in (0..601).step_by(37) {
            let (a, b) = (t.amplitude(z.freq_hz(k)), z.amplitude[k]);
            assert!((a - b).abs() < 1e-9, "{}: {a} {b}", z.freq_hz(k));
        }
        // a direct sum at an off-grid frequency, mean removed
        let f = 301.1;
        let w = Window::Hann.coefficients(x.len());
        let (mut re, mut im) = (0.0, 0.0);
        for (i, (v, w)) in x.iter().zip(&w).enumerate() {
            let ph = std::f64::consts::TAU * f * i as f64 / fs;
            re += w * (v - m) * ph.cos();
            im -= w * (v - m) * ph.sin();
        }
        let direct = 2.0 * re.hypot(im) / w.iter().sum::<f64>();
        assert!((t.amplitude(f) - direct).abs() < 1e-12, "{direct}");
        assert!((t.amplitude(f) - 0.25).abs() < 1e-3);
        assert!((t.amplitude(-f) - t.amplitude(f)).abs() < 1e-12);
        let one = tone_amplitude(&x, fs, Window::Rectangular, 123.37).unwrap();
        assert!((one - 1.0).abs() < 1e-2, "{one}");
        assert_eq!(t.len(), 3000);
    }

    #[test]
    fn complex_tone_dft_tells_the_turning_direction() {
        let (fs, f, a) = (1000.0, -47.3, 2.0);
        let (re, im): (Vec<f64>, Vec<f64>) = (0..4000)
            .map(|i| {
                let ph = std::f64::consts::TAU * f * i as f64 / fs;
                (a * ph.cos(), a * ph.sin())
            })
            .unzip();
        let t = ToneDft::complex(&re, &im, fs, Window::Hann).unwrap();
        assert!((t.amplitude(f) - a).abs() < 1e-9, "{}", t.amplitude(f));
        assert!(t.amplitude(-f) < 1e-6 * a, "{}", t.amplitude(-f));
        assert!(ToneDft::complex(&re, &im[1..], fs, Window::Hann).is_err());
        assert!(ToneDft::real(&[], fs, Window::Hann).is_err());
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(amplitude_spectrum(&[], 1.0, Window::Hann).is_err());
        assert!(amplitude_spectrum(&[1.0, f64::NAN], 1.0, Window::Hann).is_err());
        assert!(amplitude_spectrum(&[1.0, 2.0], 0.0, Window::Hann).is_err());
        assert!(zoom_spectrum(&[1.0; 16], 10.0, Window::Hann, 3.0, 2.0, 10).is_err());
        assert!(welch_psd(&[1.0; 16], 10.0, &WelchOptions::hann(32)).is_err());
    }
}
