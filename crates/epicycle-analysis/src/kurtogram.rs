//! Spectral kurtosis and the fast kurtogram (Antoni 2006, 2007).
//!
//! **Spectral kurtosis** (Antoni 2006, eq. 9) of the short-time Fourier transform
//! `X(t, f)`: `SK(f) = <|X(t,f)|^4> / <|X(t,f)|^2>^2 - 2`, averaged over the frames `t`.
//! It is 0 for stationary Gaussian noise at every `f`, about `-1` for a steady tone, and
//! large where transients (bearing impacts ringing a resonance) dominate.
//! [`spectral_kurtosis`] computes it from [`crate::stft`].
//!
//! **Fast kurtogram** (Antoni 2007): the kurtosis of the complex envelope of the signal
//! band-passed in the bands of a 1/3-binary tree over `[0, fs/2]`. Level `k` (`k = 0, 1,
//! ..., levels`) splits the band into `2^k` equal bands, the intermediate level
//! `k + log2(3) - 1` (shown as `k + 0.6`, `k = 1 ... levels - 1`) into `3 * 2^(k-1)`:
//! 1, 2, 3, 4, 6, 8, 12, 16 ... bands of width `fs / 2 / bands`. In each band the
//! kurtosis of the complex envelope `c` (mean removed) is
//!
//! ```text
//! K = mean(|c|^4) / mean(|c|^2)^2 - 2
//! ```
//!
//! (0 for complex Gaussian noise). The band of largest `K` is where the impulsive
//! content is: its envelope spectrum ([`kurtogram_envelope_spectrum`]) shows the fault's
//! repetition frequency.
//!
//! How the band filters are made: Antoni's tree filters with short quasi-analytic FIR
//! filters (16 and 24 taps) and decimates by 2 or 3 at each split. This module uses the
//! ideal (brick-wall) band-pass of the whole record's FFT instead: the FFT bins of the
//! band, transformed back with an inverse FFT of the band's own length, give the complex
//! envelope sampled at the band's width, the same critical decimation as the tree. The
//! cost per level is one pass over the `N/2` bins (`O(N log N)`, like the tree); the
//! band edges are exact and adjacent bands do not overlap (Antoni's filters overlap by
//! their transition band, which smears a narrow resonance into its neighbours). No crate
//! of the ecosystem computes a kurtogram, hence the own code on `rustfft`/`realfft`.
//! Antoni's optional prewhitening (removing the AR-predictable part) is not done.
//!
//! References: J. Antoni, "The spectral kurtosis: a useful tool for characterising
//! non-stationary signals", MSSP 20 (2006) 282-307; J. Antoni, "Fast computation of the
//! kurtogram for the detection of transient faults", MSSP 21 (2007) 108-124.

use realfft::RealFftPlanner;
use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::Serialize;

use crate::envelope::{EnvelopeOptions, envelope_spectrum};
use crate::error::{AnalysisError, Result, check_fs, check_samples, invalid};
use crate::spectrum::Spectrum;
use crate::stft::{StftOptions, stft};
use crate::window::Window;

/// Spectral kurtosis over frequency, from the STFT.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectralKurtosis {
    /// Spacing of the values \[Hz\], first value at 0 Hz.
    pub df_hz: f64,
    /// Number of STFT frames averaged.
    pub frames: usize,
    /// `SK(f)` \[-\] (0 for Gaussian noise); `NaN` where the STFT is zero.
    pub sk: Vec<f64>,
}

impl SpectralKurtosis {
    /// Frequency of value `k` \[Hz\].
    pub fn freq_hz(&self, k: usize) -> f64 {
        k as f64 * self.df_hz
    }
}

/// Spectral kurtosis of `x` sampled at `fs_hz` \[Hz\] with the STFT frames of `opt`
/// (Antoni 2006's STFT estimator). Needs at least 2 frames.
pub fn spectral_kurtosis(x: &[f64], fs_hz: f64, opt: &StftOptions) -> Result<SpectralKurtosis> {
    let s = stft(x, fs_hz, opt)?;
    let frames = s.n_frames();
    if frames < 2 {
        return Err(AnalysisError::TooShort {
            what: "the spectral kurtosis (two STFT frames)",
            need: opt.segment_len + opt.hop,
            got: x.len(),
        });
    }
    let mut m2 = vec![0.0; s.n_bins];
    let mut m4 = vec![0.0; s.n_bins];
    for i in 0..frames {
        for (k, &a) in s.frame(i).iter().enumerate() {
            let p = a * a;
            m2[k] += p;
            m4[k] += p * p;
        }
    }
    let n = frames as f64;
    let sk = m2
        .iter()
        .zip(&m4)
        .map(|(&m2, &m4)| {
            let (m2, m4) = (m2 / n, m4 / n);
            if m2 > 0.0 {
                m4 / (m2 * m2) - 2.0
            } else {
                f64::NAN
            }
        })
        .collect();
    Ok(SpectralKurtosis {
        df_hz: s.df_hz,
        frames,
        sk,
    })
}

/// Options of [`fast_kurtogram`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct KurtogramOptions {
    /// Deepest level `k` (`2^k` bands of `fs / 2^(k+1)` Hz); `None` = the deepest
    /// Antoni's rule allows, `floor(log2 N) - 7`, at most 8. At least 1.
    pub levels: Option<usize>,
}

/// One level (row) of the kurtogram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KurtogramLevel {
    /// Level `log2(bands)` \[-\]: 0, 1, 1.585, 2, 2.585 ... (Antoni writes 1.6, 2.6).
    pub level: f64,
    /// Number of equal bands over `[0, fs/2]`.
    pub bands: usize,
    /// Width of each band \[Hz\].
    pub bandwidth_hz: f64,
    /// Kurtosis of the complex envelope in each band, lowest band first \[-\].
    pub kurtosis: Vec<f64>,
}

/// A band of the kurtogram.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KurtogramBand {
    /// Its level `log2(bands)` \[-\].
    pub level: f64,
    /// Index of the band in its level (0 = lowest).
    pub index: usize,
    /// Lower edge \[Hz\].
    pub lo_hz: f64,
    /// Upper edge \[Hz\].
    pub hi_hz: f64,
    /// Centre frequency \[Hz\].
    pub centre_hz: f64,
    /// Width \[Hz\].
    pub bandwidth_hz: f64,
    /// Kurtosis of its complex envelope \[-\].
    pub kurtosis: f64,
}

/// The fast kurtogram: every level, and the band of largest kurtosis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Kurtogram {
    /// Sampling rate of the analysed signal \[Hz\].
    pub fs_hz: f64,
    /// The levels, coarsest first (0, 1, 1.6, 2, ...).
    pub levels: Vec<KurtogramLevel>,
    /// The band of largest kurtosis (the coarser of equal values).
    pub best: KurtogramBand,
}

/// The deepest level [`fast_kurtogram`] accepts for `n` samples: `floor(log2 n) - 7`
/// (Antoni 2007), so that the finest band's envelope has at least 64 samples.
pub fn max_kurtogram_level(n: usize) -> usize {
    (n.max(1).ilog2() as usize).saturating_sub(7)
}

/// Fast kurtogram of `x` sampled at `fs_hz` \[Hz\] (see the module docs). Needs at least
/// 256 samples (level 1).
pub fn fast_kurtogram(x: &[f64], fs_hz: f64, opt: &KurtogramOptions) -> Result<Kurtogram> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    let n = x.len();
    let max = max_kurtogram_level(n);
    if max < 1 {
        return Err(AnalysisError::TooShort {
            what: "a kurtogram",
            need: 256,
            got: n,
        });
    }
    let levels = opt.levels.unwrap_or(max.min(8));
    if levels < 1 || levels > max {
        return Err(invalid(
            "kurtogram levels",
            format!("must be 1 ..= {max} for {n} samples (floor(log2 N) - 7), got {levels}"),
        ));
    }
    // the one-sided spectrum of the mean-removed record, its ends tapered (see
    // `taper_ends`)
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(n);
    let mut input: Vec<f64> = x.iter().map(|v| v - mean).collect();
    taper_ends(&mut input);
    let mut spec = fft.make_output_vec();
    fft.process(&mut input, &mut spec)
        .map_err(|e| invalid("fft", e.to_string()))?;
    let mut cplanner = FftPlanner::<f64>::new();
    // band counts of the 1/3-binary tree: 1, 2, 3, 4, 6, 8, 12, ...
    let mut counts = vec![1usize];
    for k in 1..=levels {
        if k >= 2 {
            counts.push(3 << (k - 2));
        }
        counts.push(1 << k);
    }
    let nyq = fs_hz / 2.0;
    let df = fs_hz / n as f64;
    let mut out = Vec::with_capacity(counts.len());
    let mut best: Option<KurtogramBand> = None;
    let mut buf = Vec::new();
    for &bands in &counts {
        let bw = nyq / bands as f64;
        let mut kurtosis = Vec::with_capacity(bands);
        for i in 0..bands {
            // bins k with f_k in [lo, hi); the top band keeps the Nyquist bin
            let lo = i as f64 * bw;
            let hi = lo + bw;
            let k_lo = (lo / df).ceil() as usize;
            let k_hi = if i + 1 == bands {
                spec.len()
            } else {
                ((hi / df).ceil() as usize).min(spec.len())
            };
            let k = band_kurtosis(&spec[k_lo..k_hi], &mut cplanner, &mut buf);
            if best.is_none_or(|b| k > b.kurtosis) {
                best = Some(KurtogramBand {
                    level: (bands as f64).log2(),
                    index: i,
                    lo_hz: lo,
                    hi_hz: hi,
                    centre_hz: lo + bw / 2.0,
                    bandwidth_hz: bw,
                    kurtosis: k,
                });
            }
            kurtosis.push(k);
        }
        out.push(KurtogramLevel {
            level: (bands as f64).log2(),
            bands,
            bandwidth_hz: bw,
            kurtosis,
        });
    }
    // a record of all zeros (or NaN kurtosis everywhere) has no maximum: say so
    let best = best
        .filter(|b| b.kurtosis.is_finite())
        .ok_or_else(|| invalid("signal", "has no energy in any band (all samples equal)"))?;
    Ok(Kurtogram {
        fs_hz,
        levels: out,
        best,
    })
}

/// Multiply the first and last `n / 128` samples by the halves of a Hann window.
///
/// Why: the FFT filters treat the record as periodic, so the jump from its last sample
/// to its first is a step that every brick-wall band rings with, at both ends of its
/// envelope. In a band with almost no energy (the anti-alias stop band below Nyquist of
/// a measured record) that ringing alone gives a huge kurtosis: on CWRU record 130 the
/// band 5906-6000 Hz, 80 dB below the signal, had a kurtosis of 637 without the taper.
/// The taper makes the wrap smooth. Its own effect on the kurtosis of stationary noise is
/// `2 mean(w^4) / mean(w^2)^2 - 2 = 0.008`.
fn taper_ends(x: &mut [f64]) {
    let n = x.len();
    let l = n / 128;
    for i in 0..l {
        let w = 0.5 - 0.5 * (std::f64::consts::PI * (i as f64 + 0.5) / l as f64).cos();
        x[i] *= w;
        x[n - 1 - i] *= w;
    }
}

/// Kurtosis of the complex envelope whose spectrum is `bins` (mean removed), `NaN` when
/// the band is empty or has no energy. Comparisons with `NaN` are false, so such a band
/// never becomes the best.
fn band_kurtosis(
    bins: &[Complex64],
    planner: &mut FftPlanner<f64>,
    buf: &mut Vec<Complex64>,
) -> f64 {
    let m = bins.len();
    if m < 2 {
        return f64::NAN;
    }
    buf.clear();
    buf.extend_from_slice(bins);
    planner.plan_fft_inverse(m).process(buf);
    let mean = buf.iter().sum::<Complex64>() / m as f64;
    let (mut s2, mut s4) = (0.0, 0.0);
    for c in buf.iter() {
        let p = (c - mean).norm_sqr();
        s2 += p;
        s4 += p * p;
    }
    let (s2, s4) = (s2 / m as f64, s4 / m as f64);
    if s2 > 0.0 {
        s4 / (s2 * s2) - 2.0
    } else {
        f64::NAN
    }
}

/// Envelope spectrum of `x` in the kurtogram's best band (the band-passed analytic
/// signal's magnitude, mean removed, its amplitude spectrum with `window`).
pub fn kurtogram_envelope_spectrum(
    x: &[f64],
    fs_hz: f64,
    kurtogram: &Kurtogram,
    window: Window,
) -> Result<Spectrum> {
    envelope_spectrum(
        x,
        fs_hz,
        &EnvelopeOptions {
            band: Some((kurtogram.best.lo_hz, kurtogram.best.hi_hz)),
            window,
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_testkit::rng::gaussian_noise;
    use std::f64::consts::TAU;

    /// Impacts every 1/37 s ringing a 3 kHz resonance (damping 3 %) in white noise: the
    /// best band contains 3 kHz, is wide enough for the ringing and the envelope
    /// spectrum's strongest line is at 37 Hz.
    #[test]
    fn impacts_on_a_resonance_are_found() {
        let fs = 20_000.0;
        let n = 1 << 16;
        let (fr, zeta, rate) = (3000.0, 0.03, 37.0);
        let mut x = gaussian_noise(n, 1.0, 7);
        let period = fs / rate;
        let mut t0 = 0.0;
        while (t0 as usize) < n {
            let i0 = t0 as usize;
            for (i, xi) in x.iter_mut().enumerate().skip(i0).take(400) {
                let t = (i - i0) as f64 / fs;
                *xi += 4.0 * (-zeta * TAU * fr * t).exp() * (TAU * fr * t).sin();
            }
            t0 += period;
        }
        let k = fast_kurtogram(&x, fs, &KurtogramOptions::default()).unwrap();
        let b = k.best;
        assert!(b.lo_hz <= fr && fr <= b.hi_hz, "{b:?}");
        assert!(b.kurtosis > 1.0, "{b:?}");
        let s = kurtogram_envelope_spectrum(&x, fs, &k, Window::Hann).unwrap();
        let lo = s.index_of(5.0).unwrap();
        let (i, _) = s.amplitude[lo..]
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!(
            (s.freq_hz(lo + i) - rate).abs() < 2.0 * s.df_hz,
            "{}",
            s.freq_hz(lo + i)
        );
        // the tree: 1, 2, 3, 4, 6, 8 ... bands
        let counts: Vec<usize> = k.levels.iter().map(|l| l.bands).collect();
        assert_eq!(&counts[..6], &[1, 2, 3, 4, 6, 8]);
    }

    /// Gaussian noise: every band's kurtosis is near 0. The sample kurtosis of `m`
    /// complex Gaussian values has a standard deviation of about `2 / sqrt(m)`; the
    /// finest level here has `m = 256` (0.125), so 0.7 is more than 5 sigma.
    #[test]
    fn gaussian_noise_has_no_kurtosis() {
        let x = gaussian_noise(1 << 16, 1.0, 3);
        let k = fast_kurtogram(&x, 1000.0, &KurtogramOptions { levels: Some(7) }).unwrap();
        for l in &k.levels {
            for &v in &l.kurtosis {
                assert!(v.abs() < 0.7, "level {} kurtosis {v}", l.level);
            }
        }
        let sk = spectral_kurtosis(
            &x,
            1000.0,
            &StftOptions::with_overlap(Window::Hann, 256, 0.5).unwrap(),
        )
        .unwrap();
        // SK of noise: 0 +- 2/sqrt(frames) (frames = 511 here: 0.09); DC and Nyquist
        // bins are real (SK 1 there), left out
        for &v in &sk.sk[2..sk.sk.len() - 2] {
            assert!(v.abs() < 0.5, "{v}");
        }
    }

    #[test]
    fn a_steady_tone_has_spectral_kurtosis_minus_one() {
        let fs = 1000.0;
        let x: Vec<f64> = (0..8192)
            .map(|i| (TAU * 125.0 * i as f64 / fs).sin())
            .collect();
        let sk = spectral_kurtosis(
            &x,
            fs,
            &StftOptions::with_overlap(Window::Hann, 64, 0.5).unwrap(),
        )
        .unwrap();
        let v = sk.sk[(125.0 / sk.df_hz) as usize];
        assert!((v + 1.0).abs() < 1e-6, "{v}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let o = KurtogramOptions::default();
        assert!(fast_kurtogram(&[], 1000.0, &o).is_err());
        assert!(fast_kurtogram(&[0.0; 100], 1000.0, &o).is_err());
        assert!(fast_kurtogram(&[1.0; 4096], 1000.0, &o).is_err()); // no energy
        assert!(fast_kurtogram(&gaussian_noise(4096, 1.0, 1), 0.0, &o).is_err());
        assert!(
            fast_kurtogram(
                &gaussian_noise(4096, 1.0, 1),
                1000.0,
                &KurtogramOptions { levels: Some(6) }
            )
            .is_err()
        );
        assert!(
            fast_kurtogram(
                &gaussian_noise(4096, 1.0, 1),
                1000.0,
                &KurtogramOptions { levels: Some(0) }
            )
            .is_err()
        );
        let mut x = gaussian_noise(4096, 1.0, 1);
        x[10] = f64::NAN;
        assert!(fast_kurtogram(&x, 1000.0, &o).is_err());
        let s = StftOptions::with_overlap(Window::Hann, 256, 0.5).unwrap();
        assert!(spectral_kurtosis(&gaussian_noise(300, 1.0, 1), 1000.0, &s).is_err());
    }
}
