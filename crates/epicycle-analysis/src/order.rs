//! Order tracking: the signal resampled to constant samples per revolution
//! ([`crate::angle::resample_to_angle`], with its anti-alias filter) and analysed in the
//! angle domain, where a component locked to the shaft (`k` cycles per revolution, order
//! `k`) is a fixed line whatever the speed does.
//!
//! * [`order_spectrum`]: the amplitude spectrum ([`crate::spectrum`] scaling: a component
//!   of amplitude `A` at order `k` shows `A`) of the whole resampled record, `R` whole
//!   revolutions, on a grid of `1 / R` orders.
//! * [`order_map`]: order spectra of frames of `revs_per_frame` revolutions every
//!   `hop_revs`, each with the mean shaft speed over the frame (revolutions over the
//!   frame's duration): the order map of a run-up (order against speed).

use serde::Serialize;

use crate::angle::{check_angle, resample_to_angle};
use crate::error::{AnalysisError, Result, check_fs, invalid};
use crate::spectrum::{SpectrumOptions, amplitude_spectrum_with};
use crate::window::Window;

/// An amplitude spectrum over orders.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderSpectrum {
    /// Spacing of the values \[orders\] (`1 / revolutions`), first value at order 0.
    pub d_order: f64,
    /// Samples per revolution of the resampled signal (twice its Nyquist order).
    pub samples_per_rev: usize,
    /// Revolutions analysed.
    pub revolutions: usize,
    /// Window.
    pub window: Window,
    /// Peak amplitude at each order, in the unit of the signal.
    pub amplitude: Vec<f64>,
}

impl OrderSpectrum {
    /// Order of value `k`.
    pub fn order(&self, k: usize) -> f64 {
        k as f64 * self.d_order
    }
}

fn whole_revs(angle_rev: &[f64], s: usize) -> (f64, usize) {
    let (a0, a1) = (angle_rev[0], angle_rev[angle_rev.len() - 1]);
    let start = a0.ceil();
    let revs = ((a1 - start) * s as f64 + 1.0).floor() as usize / s;
    (start, revs)
}

fn check_spr(s: usize) -> Result<()> {
    if s < 4 {
        return Err(invalid(
            "samples per revolution",
            format!("need at least 4, got {s}"),
        ));
    }
    Ok(())
}

/// Order spectrum of `x` with the shaft angle `angle_rev` \[rev\] at each sample, over
/// every whole revolution, at `samples_per_rev` samples per revolution (Nyquist order
/// `samples_per_rev / 2`).
pub fn order_spectrum(
    x: &[f64],
    angle_rev: &[f64],
    samples_per_rev: usize,
    window: Window,
) -> Result<OrderSpectrum> {
    check_angle(x, angle_rev)?;
    check_spr(samples_per_rev)?;
    let (start, revs) = whole_revs(angle_rev, samples_per_rev);
    if revs == 0 {
        return Err(AnalysisError::TooShort {
            what: "an order spectrum (whole revolutions)",
            need: 1,
            got: 0,
        });
    }
    let y = resample_to_angle(x, angle_rev, samples_per_rev, start, revs * samples_per_rev)?;
    let s = amplitude_spectrum_with(
        &y,
        samples_per_rev as f64,
        &SpectrumOptions {
            window,
            n_fft: None,
            remove_mean: true,
        },
    )?;
    Ok(OrderSpectrum {
        d_order: s.df_hz,
        samples_per_rev,
        revolutions: revs,
        window,
        amplitude: s.amplitude,
    })
}

/// Options of [`order_map`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrderMapOptions {
    /// Samples per revolution (Nyquist order = half of it).
    pub samples_per_rev: usize,
    /// Revolutions per frame (order resolution `1 / revs_per_frame`).
    pub revs_per_frame: usize,
    /// Revolutions between frame starts.
    pub hop_revs: usize,
    /// Window of each frame.
    pub window: Window,
}

/// An order map: order spectra of successive frames with their shaft speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderMap {
    /// Mean shaft speed of each frame \[Hz\].
    pub speed_hz: Vec<f64>,
    /// Spacing of the orders (`1 / revs_per_frame`).
    pub d_order: f64,
    /// Orders per frame.
    pub n_orders: usize,
    /// Amplitudes, frame-major (`frames x n_orders`).
    pub amplitude: Vec<f64>,
}

impl OrderMap {
    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.speed_hz.len()
    }
    /// Amplitudes of frame `i`.
    pub fn frame(&self, i: usize) -> &[f64] {
        &self.amplitude[i * self.n_orders..(i + 1) * self.n_orders]
    }
}

/// Order map of `x` sampled at `fs_hz` \[Hz\] with the shaft angle `angle_rev` \[rev\].
pub fn order_map(
    x: &[f64],
    fs_hz: f64,
    angle_rev: &[f64],
    opt: &OrderMapOptions,
) -> Result<OrderMap> {
    check_fs(fs_hz)?;
    check_angle(x, angle_rev)?;
    check_spr(opt.samples_per_rev)?;
    if opt.revs_per_frame == 0 || opt.hop_revs == 0 {
        return Err(invalid(
            "revolutions per frame and hop",
            "must be at least 1",
        ));
    }
    let s = opt.samples_per_rev;
    let (start, revs) = whole_revs(angle_rev, s);
    if revs < opt.revs_per_frame {
        return Err(AnalysisError::TooShort {
            what: "an order map (revolutions per frame)",
            need: opt.revs_per_frame,
            got: revs,
        });
    }
    let y = resample_to_angle(x, angle_rev, s, start, revs * s)?;
    // the time of each whole revolution: the sample index where the angle crosses it
    let time_of = |rev: f64| -> f64 {
        let i = angle_rev
            .partition_point(|&a| a < rev)
            .clamp(1, angle_rev.len() - 1);
        let (a, b) = (angle_rev[i - 1], angle_rev[i]);
        ((i - 1) as f64 + (rev - a) / (b - a)) / fs_hz
    };
    let (mut speed_hz, mut amplitude, mut n_orders, mut d_order) = (Vec::new(), Vec::new(), 0, 0.0);
    let mut r = 0;
    while r + opt.revs_per_frame <= revs {
        let frame = &y[r * s..(r + opt.revs_per_frame) * s];
        let sp = amplitude_spectrum_with(
            frame,
            s as f64,
            &SpectrumOptions {
                window: opt.window,
                n_fft: None,
                remove_mean: true,
            },
        )?;
        let t0 = time_of(start + r as f64);
        let t1 = time_of(start + (r + opt.revs_per_frame) as f64);
        speed_hz.push(opt.revs_per_frame as f64 / (t1 - t0));
        n_orders = sp.amplitude.len();
        d_order = sp.df_hz;
        amplitude.extend(sp.amplitude);
        r += opt.hop_revs;
    }
    Ok(OrderMap {
        speed_hz,
        d_order,
        n_orders,
        amplitude,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::angle_from_speed;
    use std::f64::consts::TAU;

    /// A run-up from 5 to 25 Hz in 20 s with a component at order 7.5 (a chirp from
    /// 37.5 to 187.5 Hz): in the order domain one line at 7.5 of amplitude 1 (flat-top
    /// window), nothing above 1 % elsewhere; in the order map the line stays at 7.5 in
    /// every frame, and the frames' speeds follow the run-up.
    #[test]
    fn a_chirp_at_a_fixed_order_is_one_order_line() {
        let fs = 2000.0;
        let n = 40_000;
        let speed: Vec<f64> = (0..n).map(|i| 5.0 + 20.0 * i as f64 / n as f64).collect();
        let angle = angle_from_speed(&speed, fs).unwrap();
        let x: Vec<f64> = angle.iter().map(|a| (TAU * 7.5 * a).sin()).collect();
        let o = order_spectrum(&x, &angle, 64, Window::FlatTop).unwrap();
        let (k, &a) = o
            .amplitude
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap();
        assert!((o.order(k) - 7.5).abs() < 1e-9, "{}", o.order(k));
        assert!((a - 1.0).abs() < 2e-3, "{a}");
        for (i, &v) in o.amplitude.iter().enumerate() {
            if (o.order(i) - 7.5).abs() > 0.2 {
                assert!(v < 0.01, "order {}: {v}", o.order(i));
            }
        }
        // in the time domain the same component is smeared over 37.5 .. 187.5 Hz
        let sp = crate::spectrum::amplitude_spectrum(&x, fs, Window::FlatTop).unwrap();
        let max = sp.amplitude.iter().cloned().fold(0.0, f64::max);
        assert!(max < 0.2, "{max}");

        let m = order_map(
            &x,
            fs,
            &angle,
            &OrderMapOptions {
                samples_per_rev: 64,
                revs_per_frame: 20,
                hop_revs: 10,
                window: Window::Hann,
            },
        )
        .unwrap();
        assert!(m.n_frames() > 20);
        for i in 0..m.n_frames() {
            let f = m.frame(i);
            let (k, _) = f
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .unwrap();
            assert!((k as f64 * m.d_order - 7.5).abs() < 1e-9);
        }
        assert!(m.speed_hz.windows(2).all(|w| w[1] > w[0]));
        assert!(m.speed_hz[0] > 5.0 && *m.speed_hz.last().unwrap() < 25.0);
    }

    #[test]
    fn bad_input_is_an_error() {
        let a: Vec<f64> = (0..100).map(|i| i as f64 / 10.0).collect();
        assert!(order_spectrum(&[0.0; 100], &a, 2, Window::Hann).is_err());
        assert!(order_spectrum(&[0.0; 99], &a, 16, Window::Hann).is_err());
        assert!(order_spectrum(&[0.0; 100], &a[..1].repeat(100), 16, Window::Hann).is_err());
        let o = OrderMapOptions {
            samples_per_rev: 16,
            revs_per_frame: 20,
            hop_revs: 1,
            window: Window::Hann,
        };
        assert!(order_map(&[0.0; 100], 10.0, &a, &o).is_err()); // 9 revolutions < 20
        assert!(
            order_map(
                &[0.0; 100],
                0.0,
                &a,
                &OrderMapOptions {
                    revs_per_frame: 2,
                    ..o
                }
            )
            .is_err()
        );
        assert!(order_map(&[0.0; 100], 10.0, &a, &OrderMapOptions { hop_revs: 0, ..o }).is_err());
    }
}
