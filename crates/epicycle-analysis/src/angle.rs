//! Shaft angle and angle-domain resampling: the common step of time-synchronous averaging
//! ([`crate::tsa`](mod@crate::tsa)) and order tracking ([`crate::order`]).
//!
//! **Shaft angle.** The angle of the shaft in revolutions at every sample, from
//!
//! * tachometer pulses ([`tacho_pulses`]: rising crossings of a level, the time of each
//!   interpolated linearly between the two samples around it) and [`angle_from_pulses`]:
//!   pulse `k` is at `k / pulses_per_rev` rev, the angle is linear in time between pulses
//!   (the speed constant over each pulse interval) and extrapolated with the first and
//!   last interval's speed outside them;
//! * a speed channel ([`angle_from_speed`]: the trapezoidal integral of the speed in Hz);
//! * a constant speed ([`angle_at_constant_speed`]).
//!
//! **Resampling** ([`resample_to_angle`]) to `S` samples per revolution: for each target
//! angle `theta_j = theta_0 + j / S` the time is found by linear interpolation of the
//! (strictly increasing) angle, and the signal is evaluated there by band-limited
//! interpolation: a sinc kernel with a Kaiser window (beta 8, half-width 32 input samples
//! divided by the cutoff), cut off at `c = 0.9 min(1, r)` of the input Nyquist rate, where
//! `r = S dtheta` is the number of output samples per input sample at the local speed.
//! When the output is sparser than the input (`r < 1`), the same kernel is the anti-alias
//! filter: content above 0.9 of the output Nyquist rate is removed before it can fold.
//! The kernel weights are normalised to sum to 1 (exact DC, also at the record ends where
//! the kernel is cut). Measured (unit test): a tone at 0.2 `fs` interpolated half-way
//! between samples keeps its amplitude within 1e-4.
//! Why own code: no resampling crate of the ecosystem takes an arbitrary, non-uniform
//! set of output instants (`rubato` resamples by a ratio).

use crate::error::{AnalysisError, Result, check_fs, check_samples, invalid};
use crate::window::sinc;

/// Times \[s\] of the rising crossings of `level` in the tachometer channel `tacho`
/// sampled at `fs_hz` \[Hz\]: where a sample is below `level` and the next one at or
/// above it, the time interpolated linearly between them. May be empty (no pulse).
pub fn tacho_pulses(tacho: &[f64], fs_hz: f64, level: f64) -> Result<Vec<f64>> {
    check_samples(tacho)?;
    check_fs(fs_hz)?;
    if !level.is_finite() {
        return Err(invalid(
            "tacho level",
            format!("must be finite, got {level}"),
        ));
    }
    Ok(tacho
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < level && w[1] >= level)
        .map(|(i, w)| (i as f64 + (level - w[0]) / (w[1] - w[0])) / fs_hz)
        .collect())
}

/// Shaft angle \[rev\] at each of `n` samples (rate `fs_hz`) from the pulse times
/// `pulse_times_s` \[s\] of a tachometer with `pulses_per_rev` pulses per revolution:
/// 0 at the first pulse, linear in time between pulses, extrapolated outside. Needs two
/// pulses or more, strictly increasing.
pub fn angle_from_pulses(
    pulse_times_s: &[f64],
    pulses_per_rev: usize,
    n: usize,
    fs_hz: f64,
) -> Result<Vec<f64>> {
    check_fs(fs_hz)?;
    if pulses_per_rev == 0 {
        return Err(invalid("pulses per revolution", "need at least one"));
    }
    if pulse_times_s.len() < 2 {
        return Err(AnalysisError::TooShort {
            what: "an angle from tachometer pulses (pulses)",
            need: 2,
            got: pulse_times_s.len(),
        });
    }
    check_samples(pulse_times_s)?;
    if let Some(i) = pulse_times_s.windows(2).position(|w| w[1] <= w[0]) {
        return Err(invalid(
            "pulse times [s]",
            format!(
                "must increase strictly, pulse {} is not after pulse {i}",
                i + 1
            ),
        ));
    }
    let step = 1.0 / pulses_per_rev as f64;
    let p = pulse_times_s;
    let last = p.len() - 1;
    let mut k = 0; // interval [p[k], p[k+1]] in use
    Ok((0..n)
        .map(|i| {
            let t = i as f64 / fs_hz;
            while k + 1 < last && t >= p[k + 1] {
                k += 1;
            }
            (k as f64 + (t - p[k]) / (p[k + 1] - p[k])) * step
        })
        .collect())
}

/// Shaft angle \[rev\] at each sample from the shaft speed `speed_hz` \[rev/s\] sampled at
/// `fs_hz`: the trapezoidal integral, 0 at the first sample. The speed must be positive
/// (a strictly increasing angle).
pub fn angle_from_speed(speed_hz: &[f64], fs_hz: f64) -> Result<Vec<f64>> {
    check_samples(speed_hz)?;
    check_fs(fs_hz)?;
    if let Some(i) = speed_hz.iter().position(|&v| v <= 0.0) {
        return Err(invalid(
            "shaft speed [Hz]",
            format!("must be positive, sample {i} is {}", speed_hz[i]),
        ));
    }
    let mut a = 0.0;
    let mut out = Vec::with_capacity(speed_hz.len());
    out.push(0.0);
    for w in speed_hz.windows(2) {
        a += 0.5 * (w[0] + w[1]) / fs_hz;
        out.push(a);
    }
    Ok(out)
}

/// Shaft angle \[rev\] of `n` samples at `fs_hz` for a constant speed `shaft_hz` \[Hz\].
pub fn angle_at_constant_speed(shaft_hz: f64, n: usize, fs_hz: f64) -> Result<Vec<f64>> {
    check_fs(fs_hz)?;
    if !(shaft_hz.is_finite() && shaft_hz > 0.0) {
        return Err(invalid(
            "shaft speed [Hz]",
            format!("must be finite and positive, got {shaft_hz}"),
        ));
    }
    Ok((0..n).map(|i| i as f64 * shaft_hz / fs_hz).collect())
}

/// Check an angle track against its signal: same length, finite, strictly increasing.
pub(crate) fn check_angle(x: &[f64], angle_rev: &[f64]) -> Result<()> {
    check_samples(x)?;
    if angle_rev.len() != x.len() {
        return Err(invalid(
            "angle [rev]",
            format!("has {} samples, the signal {}", angle_rev.len(), x.len()),
        ));
    }
    check_samples(angle_rev)?;
    if x.len() < 2 {
        return Err(AnalysisError::TooShort {
            what: "angle-domain resampling",
            need: 2,
            got: x.len(),
        });
    }
    if let Some(i) = angle_rev.windows(2).position(|w| w[1] <= w[0]) {
        return Err(invalid(
            "angle [rev]",
            format!(
                "must increase strictly (the shaft turning one way), sample {} does not",
                i + 1
            ),
        ));
    }
    Ok(())
}

/// `x` (one value per entry of the strictly increasing `angle_rev` \[rev\]) resampled at
/// the angles `start_rev + j / samples_per_rev`, `j = 0 .. count` (see the module docs for
/// the interpolation and anti-alias filter). The angles must lie within the track.
pub fn resample_to_angle(
    x: &[f64],
    angle_rev: &[f64],
    samples_per_rev: usize,
    start_rev: f64,
    count: usize,
) -> Result<Vec<f64>> {
    check_angle(x, angle_rev)?;
    if samples_per_rev < 2 {
        return Err(invalid(
            "samples per revolution",
            format!("need at least 2, got {samples_per_rev}"),
        ));
    }
    let s = samples_per_rev as f64;
    let end = start_rev + (count.max(1) - 1) as f64 / s;
    let (a0, a1) = (angle_rev[0], angle_rev[angle_rev.len() - 1]);
    if !(start_rev.is_finite() && start_rev >= a0 && end <= a1) {
        return Err(invalid(
            "angle range [rev]",
            format!("{start_rev}..{end} is not inside the record's {a0}..{a1}"),
        ));
    }
    let kaiser = KaiserTable::new();
    let mut i = 0;
    Ok((0..count)
        .map(|j| {
            let theta = start_rev + j as f64 / s;
            while i + 2 < angle_rev.len() && angle_rev[i + 1] <= theta {
                i += 1;
            }
            let d = angle_rev[i + 1] - angle_rev[i];
            let t = i as f64 + ((theta - angle_rev[i]) / d).clamp(0.0, 1.0);
            let cutoff = 0.9 * (s * d).min(1.0);
            interpolate(x, t, cutoff, &kaiser)
        })
        .collect())
}

/// Half-width of the interpolation kernel at full cutoff \[input samples\].
const HALF_WIDTH: f64 = 32.0;
/// Kaiser window shape parameter (side lobes about -80 dB).
const BETA: f64 = 8.0;

/// The Kaiser window `I0(beta sqrt(1 - v^2)) / I0(beta)` tabulated on `v in [0, 1]`
/// (linear interpolation between 4097 points: error below 1e-6).
struct KaiserTable(Vec<f64>);

impl KaiserTable {
    const N: usize = 4096;
    fn new() -> Self {
        let i0b = bessel_i0(BETA);
        KaiserTable(
            (0..=Self::N)
                .map(|k| {
                    let v = k as f64 / Self::N as f64;
                    bessel_i0(BETA * (1.0 - v * v).max(0.0).sqrt()) / i0b
                })
                .collect(),
        )
    }
    fn at(&self, v: f64) -> f64 {
        let p = v.abs() * Self::N as f64;
        if p >= Self::N as f64 {
            return 0.0;
        }
        let k = p as usize;
        let f = p - k as f64;
        self.0[k] * (1.0 - f) + self.0[k + 1] * f
    }
}

/// Modified Bessel function of the first kind, order 0 (power series; converges for all
/// arguments, used here up to 8).
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term, q) = (1.0, 1.0, x * x / 4.0);
    for k in 1..60 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Band-limited value of `x` at the fractional index `t`, low-passed at `cutoff` times
/// the Nyquist rate (`0 < cutoff <= 1`), kernel weights normalised.
fn interpolate(x: &[f64], t: f64, cutoff: f64, kaiser: &KaiserTable) -> f64 {
    let half = (HALF_WIDTH / cutoff).min(x.len() as f64);
    let lo = ((t - half).ceil().max(0.0)) as usize;
    let hi = ((t + half).floor() as usize).min(x.len() - 1);
    let (mut acc, mut wsum) = (0.0, 0.0);
    for (k, &xk) in x.iter().enumerate().take(hi + 1).skip(lo) {
        let u = t - k as f64;
        let w = sinc(cutoff * u) * kaiser.at(u / half);
        acc += w * xk;
        wsum += w;
    }
    if wsum != 0.0 { acc / wsum } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    #[test]
    fn band_limited_interpolation_keeps_a_tone() {
        // a tone at 0.2 fs, evaluated half-way between the samples (angle track at one
        // "revolution" per sample, two samples per revolution offset by a half)
        let n = 2000;
        let x: Vec<f64> = (0..n).map(|i| (TAU * 0.2 * i as f64).cos()).collect();
        let angle: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let y = resample_to_angle(&x, &angle, 2, 100.25, 3000).unwrap();
        for (j, &v) in y.iter().enumerate() {
            let t = 100.25 + j as f64 / 2.0;
            let want = (TAU * 0.2 * t).cos();
            assert!((v - want).abs() < 1e-4, "{j}: {v} vs {want}");
        }
    }

    #[test]
    fn downsampling_removes_what_would_alias() {
        // one input sample = 1/64 rev; 16 samples per rev out: output Nyquist = 8 orders
        // = 1/8 of the input Nyquist. A tone at order 2 passes, one at order 14 (which
        // would fold to order 2) is removed.
        let n = 64 * 200;
        let angle: Vec<f64> = (0..n).map(|i| i as f64 / 64.0).collect();
        let pass: Vec<f64> = angle.iter().map(|a| (TAU * 2.0 * a).sin()).collect();
        let stop: Vec<f64> = angle.iter().map(|a| (TAU * 14.0 * a).sin()).collect();
        let yp = resample_to_angle(&pass, &angle, 16, 50.0, 16 * 100).unwrap();
        let ys = resample_to_angle(&stop, &angle, 16, 50.0, 16 * 100).unwrap();
        let rms = |v: &[f64]| (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt();
        assert!((rms(&yp) - 0.5f64.sqrt()).abs() < 1e-3, "{}", rms(&yp));
        assert!(rms(&ys) < 1e-3, "{}", rms(&ys));
    }

    #[test]
    fn pulses_and_speed_give_the_angle() {
        let fs = 1000.0;
        // a tacho pulse of 10 samples each 0.1 s: 10 Hz, one pulse per rev
        let tacho: Vec<f64> = (0..1000)
            .map(|i| if i % 100 < 10 { 5.0 } else { 0.0 })
            .collect();
        let p = tacho_pulses(&tacho, fs, 2.5).unwrap();
        assert_eq!(p.len(), 9); // the first pulse starts at sample 0: no crossing
        assert!((p[0] - 0.0995).abs() < 1e-12, "{}", p[0]);
        let a = angle_from_pulses(&p, 1, 1000, fs).unwrap();
        assert!((a[500] - (0.5 - 0.0995) * 10.0).abs() < 1e-9, "{}", a[500]);
        let s = angle_from_speed(&vec![10.0; 1000], fs).unwrap();
        assert!((s[999] - 9.99).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(tacho_pulses(&[], 1.0, 0.0).is_err());
        assert!(tacho_pulses(&[0.0, 1.0], -1.0, 0.5).is_err());
        assert!(tacho_pulses(&[0.0, 1.0], 1.0, f64::NAN).is_err());
        assert!(tacho_pulses(&[0.0; 10], 1.0, 0.5).unwrap().is_empty());
        assert!(angle_from_pulses(&[], 1, 10, 1.0).is_err());
        assert!(angle_from_pulses(&[0.5], 1, 10, 1.0).is_err());
        assert!(angle_from_pulses(&[0.5, 0.4], 1, 10, 1.0).is_err());
        assert!(angle_from_pulses(&[0.1, 0.4], 0, 10, 1.0).is_err());
        assert!(angle_from_speed(&[1.0, 0.0], 1.0).is_err());
        assert!(angle_at_constant_speed(0.0, 10, 1.0).is_err());
        let x = [0.0; 10];
        let a: Vec<f64> = (0..10).map(f64::from).collect();
        assert!(resample_to_angle(&x, &a[..9], 4, 0.0, 4).is_err());
        assert!(resample_to_angle(&x, &a, 1, 0.0, 4).is_err());
        assert!(resample_to_angle(&x, &a, 4, 8.0, 40).is_err());
        assert!(resample_to_angle(&x, &[0.0; 10], 4, 0.0, 4).is_err());
    }
}
