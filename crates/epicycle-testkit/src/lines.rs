//! Spectral lines of a test signal: the strongest line in a band and the amplitude at a
//! given frequency, on [`epicycle_analysis::ToneDft`] (a windowed single-frequency DFT, so
//! any frequency is evaluated exactly, not the nearest FFT bin).
//!
//! Amplitudes follow the analysis crate's convention: a sine of amplitude `A` shows `A` at
//! its frequency (a complex vector of length `A` turning at `f` shows `A` at `f`, negative
//! `f` for clockwise). The mean is removed before the window.
//!
//! Frequency grids: [`Lines::strongest_on_grid`] looks at `lo + k df` for
//! `k = 0..=round((hi - lo) / df)`, so the frequency it returns is a grid point (within
//! `df / 2` of the true peak); [`Lines::strongest`] walks a grid of `df` and refines its
//! strongest point on a finer grid over `+- df` around it. With a Hann window a line is
//! resolved when `df` is below the record's resolution `fs / n`; the finer grid locates it
//! to that grid's step. No zero padding and no interpolation: every value is the windowed
//! DTFT at that exact frequency.

use epicycle_analysis::{ToneDft, Window};

/// A record prepared for line finding (windowed once, evaluated at any frequency).
#[derive(Debug, Clone)]
pub struct Lines {
    dft: ToneDft,
}

impl Lines {
    /// The real signal `x` sampled at `fs_hz`, with `window`. Panics on a signal the
    /// analysis refuses (empty, not finite) or a non-positive rate: these are test inputs.
    pub fn new(x: &[f64], fs_hz: f64, window: Window) -> Self {
        Self {
            dft: ToneDft::real(x, fs_hz, window).expect("a finite signal and sampling rate"),
        }
    }

    /// The real signal `x` with a Hann window.
    pub fn hann(x: &[f64], fs_hz: f64) -> Self {
        Self::new(x, fs_hz, Window::Hann)
    }

    /// The real signal `x` without a window (a plain DFT: exact for whole periods).
    pub fn rectangular(x: &[f64], fs_hz: f64) -> Self {
        Self::new(x, fs_hz, Window::Rectangular)
    }

    /// The complex signal `re + i im` with a Hann window.
    pub fn hann_complex(re: &[f64], im: &[f64], fs_hz: f64) -> Self {
        Self {
            dft: ToneDft::complex(re, im, fs_hz, Window::Hann)
                .expect("finite parts of equal length and a finite sampling rate"),
        }
    }

    /// Amplitude at `f_hz`.
    pub fn amplitude(&self, f_hz: f64) -> f64 {
        self.dft.amplitude(f_hz)
    }

    /// The strongest point in `[lo_hz, hi_hz]` on the grid `lo_hz + k df_hz`: its
    /// frequency \[Hz\] and amplitude. The first of equal maxima wins.
    pub fn strongest_on_grid(&self, lo_hz: f64, hi_hz: f64, df_hz: f64) -> (f64, f64) {
        assert!(
            df_hz > 0.0 && hi_hz >= lo_hz,
            "a band lo <= hi and a positive step"
        );
        let steps = ((hi_hz - lo_hz) / df_hz).round() as usize;
        let mut best = (lo_hz, self.amplitude(lo_hz));
        for k in 1..=steps {
            let f = lo_hz + df_hz * k as f64;
            let a = self.amplitude(f);
            if a > best.1 {
                best = (f, a);
            }
        }
        best
    }

    /// The strongest line in `[lo_hz, hi_hz]`, located to `fine_hz`: frequency \[Hz\] and
    /// amplitude. First the strongest point of the walk `lo_hz, lo_hz + df_hz, ...` (the step
    /// added to the previous frequency) while it is at most `hi_hz`; then, from that point
    /// `f`, the walk of `fine_hz` over `[f - df_hz, f + df_hz]`, which may reach `df_hz` beyond
    /// the band. A point of the fine walk replaces the coarse one only if it is stronger.
    ///
    /// The walks add the step rather than multiply it, so a point within rounding of a
    /// walk's end may fall on either side of it; this only matters when the strongest point
    /// is at the edge of the band (no line inside it). The validation tables are computed
    /// this way.
    pub fn strongest(&self, lo_hz: f64, hi_hz: f64, df_hz: f64, fine_hz: f64) -> (f64, f64) {
        assert!(
            df_hz > 0.0 && fine_hz > 0.0 && hi_hz >= lo_hz,
            "a band lo <= hi and positive steps"
        );
        let walk = |best: (f64, f64), from: f64, to: f64, step: f64| {
            let mut best = best;
            let mut f = from;
            while f <= to {
                let a = self.amplitude(f);
                if a > best.1 {
                    best = (f, a);
                }
                f += step;
            }
            best
        };
        let coarse = walk((lo_hz, 0.0), lo_hz, hi_hz, df_hz);
        walk(coarse, coarse.0 - df_hz, coarse.0 + df_hz, fine_hz)
    }
}

/// The strongest line of `sig` (sampled at `fs_hz`, Hann window) on the grid `lo + k df`
/// in `[lo, hi]` Hz: its frequency \[Hz\] and amplitude.
pub fn strongest_line(sig: &[f64], fs_hz: f64, lo: f64, hi: f64, df: f64) -> (f64, f64) {
    Lines::hann(sig, fs_hz).strongest_on_grid(lo, hi, df)
}

/// The amplitude of `sig` (sampled at `fs_hz`, Hann window) at `f_hz`.
pub fn amplitude_at(sig: &[f64], fs_hz: f64, f_hz: f64) -> f64 {
    Lines::hann(sig, fs_hz).amplitude(f_hz)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn signal(n: usize, fs: f64) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                0.3 + 1.5 * (TAU * 281.37 * t).sin() + 0.2 * (TAU * 852.1 * t + 1.0).sin()
            })
            .collect()
    }

    #[test]
    fn finds_the_strongest_line_to_the_grid_step() {
        let fs = 12_800.0;
        let x = signal(25_600, fs);
        let (f, a) = strongest_line(&x, fs, 50.0, 1000.0, 0.1);
        assert!((f - 281.4).abs() < 1e-9, "{f}");
        assert!((a - 1.5).abs() < 0.02, "{a}");
        let l = Lines::hann(&x, fs);
        let (f, a) = l.strongest(50.0, 1000.0, 0.1, 0.01);
        assert!((f - 281.37).abs() < 1e-9, "{f}");
        assert!((a - 1.5).abs() < 1e-3, "{a}");
        let (f, a) = l.strongest(500.0, 1000.0, 0.1, 0.01);
        assert!(
            (f - 852.1).abs() < 1e-9 && (a - 0.2).abs() < 1e-3,
            "{f} {a}"
        );
        assert!((amplitude_at(&x, fs, 852.1) - 0.2).abs() < 1e-3);
        // A plain DFT over whole periods reads the amplitude exactly.
        let y: Vec<f64> = (0..1000)
            .map(|i| 2.0 * (TAU * 80.0 * i as f64 / 1e4).cos())
            .collect();
        assert!((Lines::rectangular(&y, 1e4).amplitude(80.0) - 2.0).abs() < 1e-9);
    }

    #[test]
    fn a_complex_line_is_found_on_its_side() {
        let fs = 1000.0;
        let (re, im): (Vec<f64>, Vec<f64>) = (0..4000)
            .map(|i| (TAU * -123.45 * i as f64 / fs).sin_cos())
            .map(|(s, c)| (0.5 * c, 0.5 * s))
            .unzip();
        let l = Lines::hann_complex(&re, &im, fs);
        let (f, a) = l.strongest(-400.0, -50.0, 0.1, 0.01);
        assert!(
            (f + 123.45).abs() < 1e-9 && (a - 0.5).abs() < 1e-6,
            "{f} {a}"
        );
        assert!(l.strongest(50.0, 400.0, 0.1, 0.01).1 < 1e-3);
    }
}
