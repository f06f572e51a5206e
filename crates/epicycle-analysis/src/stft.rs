//! Short-time Fourier transform (spectrogram).
//!
//! Each frame is `segment_len` samples, windowed, transformed and scaled as a one-sided
//! amplitude spectrum (a tone of amplitude `A` shows `A`); frames start every `hop`
//! samples (overlap = `segment_len - hop`). Frames lie wholly inside the record (no
//! padding at the ends); the time of a frame is the time of its centre.

use realfft::RealFftPlanner;
use serde::Serialize;

use crate::error::{Result, check_fs, check_samples, invalid};
use crate::spectrum::one_sided;
use crate::window::Window;

/// Options of [`stft`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StftOptions {
    /// Window of each frame.
    pub window: Window,
    /// Frame length \[samples\]; the frequency spacing is `fs / segment_len`.
    pub segment_len: usize,
    /// Distance between frame starts \[samples\], `1..=segment_len`.
    pub hop: usize,
}

impl StftOptions {
    /// Options from an overlap fraction in `[0, 1)` (e.g. 0.75 for 75 % overlap).
    pub fn with_overlap(window: Window, segment_len: usize, overlap: f64) -> Result<Self> {
        if !(0.0..1.0).contains(&overlap) {
            return Err(invalid(
                "overlap",
                format!("must be in [0, 1), got {overlap}"),
            ));
        }
        let hop = ((segment_len as f64) * (1.0 - overlap)).round().max(1.0) as usize;
        Ok(StftOptions {
            window,
            segment_len,
            hop,
        })
    }
}

/// A spectrogram: `n_frames` amplitude spectra of `n_bins` lines each.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stft {
    /// Time of the centre of each frame \[s\].
    pub times_s: Vec<f64>,
    /// Frequency spacing \[Hz\]; line `k` is at `k * df_hz`.
    pub df_hz: f64,
    /// Lines per frame (`segment_len / 2 + 1`).
    pub n_bins: usize,
    /// Amplitudes, frame after frame (`n_frames * n_bins` values, row-major).
    pub amplitude: Vec<f64>,
}

impl Stft {
    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.times_s.len()
    }

    /// The amplitude spectrum of frame `i` (panics if `i >= n_frames`; use
    /// [`Stft::n_frames`]).
    pub fn frame(&self, i: usize) -> &[f64] {
        &self.amplitude[i * self.n_bins..(i + 1) * self.n_bins]
    }

    /// Frequency of line `k` \[Hz\].
    pub fn freq_hz(&self, k: usize) -> f64 {
        k as f64 * self.df_hz
    }

    /// The ridge: for each frame, the frequency of its largest line \[Hz\] (DC excluded).
    pub fn ridge_hz(&self) -> Vec<f64> {
        (0..self.n_frames())
            .map(|i| {
                let f = self.frame(i);
                let k = (1..f.len())
                    .max_by(|&a, &b| f[a].total_cmp(&f[b]))
                    .unwrap_or(0);
                self.freq_hz(k)
            })
            .collect()
    }
}

/// Short-time Fourier transform of `x` sampled at `fs_hz`.
pub fn stft(x: &[f64], fs_hz: f64, opt: &StftOptions) -> Result<Stft> {
    check_samples(x)?;
    check_fs(fs_hz)?;
    let l = opt.segment_len;
    if l < 2 {
        return Err(invalid(
            "segment_len",
            format!("must be at least 2, got {l}"),
        ));
    }
    if opt.hop == 0 || opt.hop > l {
        return Err(invalid(
            "hop",
            format!("must be in 1..={l}, got {}", opt.hop),
        ));
    }
    if x.len() < l {
        return Err(crate::AnalysisError::TooShort {
            what: "an STFT frame",
            need: l,
            got: x.len(),
        });
    }
    let n_frames = (x.len() - l) / opt.hop + 1;
    let w = opt.window.coefficients(l);
    let sum_w: f64 = w.iter().sum();
    let mut planner = RealFftPlanner::<f64>::new();
    let fft = planner.plan_fft_forward(l);
    let mut input = fft.make_input_vec();
    let mut out = fft.make_output_vec();
    let n_bins = out.len();
    let mut amplitude = Vec::with_capacity(n_frames * n_bins);
    let mut times_s = Vec::with_capacity(n_frames);
    for i in 0..n_frames {
        let start = i * opt.hop;
        for j in 0..l {
            input[j] = x[start + j] * w[j];
        }
        fft.process(&mut input, &mut out)
            .map_err(|e| invalid("fft", e.to_string()))?;
        amplitude.extend(one_sided(&out, l, sum_w));
        times_s.push((start as f64 + l as f64 / 2.0) / fs_hz);
    }
    Ok(Stft {
        times_s,
        df_hz: fs_hz / l as f64,
        n_bins,
        amplitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chirp_ridge_follows_the_instantaneous_frequency() {
        // f(t) = f0 + k t, phase 2 pi (f0 t + k t^2 / 2)
        let fs = 8000.0;
        let (f0, k) = (200.0, 600.0); // 200 Hz -> 2000 Hz in 3 s
        let n = (3.0 * fs) as usize;
        let x: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (std::f64::consts::TAU * (f0 * t + 0.5 * k * t * t)).sin()
            })
            .collect();
        let opt = StftOptions::with_overlap(Window::Hann, 512, 0.75).unwrap();
        assert_eq!(opt.hop, 128);
        let s = stft(&x, fs, &opt).unwrap();
        assert_eq!(s.n_frames(), (n - 512) / 128 + 1);
        let ridge = s.ridge_hz();
        // the ridge is within one line (15.6 Hz) of f(t) at each frame centre
        for (t, f) in s.times_s.iter().zip(&ridge) {
            let expected = f0 + k * t;
            assert!(
                (f - expected).abs() <= s.df_hz,
                "t = {t}: {f} vs {expected}"
            );
        }
    }

    #[test]
    fn bad_options_are_errors() {
        let x = vec![0.0; 100];
        assert!(
            stft(
                &x,
                10.0,
                &StftOptions {
                    window: Window::Hann,
                    segment_len: 200,
                    hop: 10
                }
            )
            .is_err()
        );
        assert!(
            stft(
                &x,
                10.0,
                &StftOptions {
                    window: Window::Hann,
                    segment_len: 20,
                    hop: 0
                }
            )
            .is_err()
        );
        assert!(StftOptions::with_overlap(Window::Hann, 20, 1.0).is_err());
    }
}
