//! Time-synchronous averaging (TSA), the residual and difference signals, and the
//! planetary windowed TSA.
//!
//! **TSA** ([`tsa()`](tsa)): the signal is resampled to `S` samples per revolution of the
//! shaft ([`crate::angle::resample_to_angle`]: band-limited interpolation, its own
//! anti-alias filter when the output is sparser than the input) from the first whole
//! revolution of the angle track (angle 0 mod 1: the tachometer pulse) over `N` whole
//! revolutions, and the `N` revolutions are averaged sample by sample:
//! `a[j] = (1/N) sum_r x(r + j/S)`. Whatever repeats every revolution stays; the rest
//! falls: stationary noise of RMS `sigma` leaves `sigma / sqrt(N)` (McFadden 1987,
//! Braun 1975).
//!
//! **Residual and difference** (Stewart 1977; Zakrajsek 1993; Lebold et al. 2000): in the
//! DFT of the average (one revolution, bin `k` = order `k`), with `Z` teeth on the
//! averaged gear,
//!
//! * *regular* components: the shaft orders `1 ..= shaft_harmonics`, the mesh orders
//!   `h Z` (`h = 1 ..= mesh_harmonics`) and their sidebands `h Z +- s`
//!   (`s = 1 ..= sidebands`);
//! * [`residual`] = the average with the mean, the shaft orders and the mesh orders
//!   removed (the sidebands kept);
//! * [`difference`] = the residual with the sidebands removed as well (average minus the
//!   regular signal, [`regular`]).
//!
//! Bins are zeroed (an ideal notch on whole orders: the average is exactly periodic).
//!
//! **Planetary windowed TSA** ([`planetary_tsa`], McFadden 1991 and 1994, Samuel and
//! Pines 2005): a sensor on the ring sees each planet's mesh mostly while that planet
//! passes it. The signal is resampled to `q` samples per tooth of the carrier's rotation
//! (`S_c = Zr q` per carrier revolution; one carrier-domain sample is one mesh period /
//! `q`, for every gear). Each time planet `p` passes the sensor (carrier angle
//! `sensor_rev + p / N` mod 1) a Hann window `w` of `W` mesh periods centred on that
//! instant cuts a piece of the carrier-domain signal; the piece is added into the
//! position buffers of
//!
//! * planet `p` (`Zp q` positions, one planet revolution): sample `j` goes to position
//!   `j mod (Zp q)`, since the planet tooth in mesh with the ring advances one tooth per
//!   mesh period (position 0: the tooth in mesh at the start of the first averaged
//!   carrier revolution, a reference of its own for each planet);
//! * the sun (`Zs q` positions, one sun revolution): sample `j` goes to
//!   `(j - round(p Zs q / N)) mod (Zs q)` (the sun tooth meeting planet `p` is the tooth
//!   that met planet 0 `Zs / N` teeth earlier; positions in the order the teeth come
//!   into mesh).
//!
//! Each position is the window-weighted mean of what fell on it,
//! `sum(w x) / sum(w)`. Successive passes of a planet land `Zr mod Zp` teeth further on
//! its positions, so with `g = gcd(Zr, Zp)` the window must be wider than `g` teeth and
//! enough carrier revolutions (`Zp / g`) averaged for every position to be covered;
//! otherwise it is an error. Default width `W = Zr / N` mesh periods: the windows of
//! neighbouring planets meet at zero halfway between them.

use realfft::RealFftPlanner;
use serde::Serialize;

use crate::angle::{check_angle, resample_to_angle};
use crate::error::{AnalysisError, Result, check_fs, invalid};
use crate::kinematics::GearTeeth;

/// Options of [`tsa()`](tsa).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TsaOptions {
    /// Samples per revolution `S`; `None` = the power of two at or above the mean number
    /// of input samples per revolution (no loss of bandwidth).
    pub samples_per_rev: Option<usize>,
    /// Revolutions to average `N`; `None` = every whole revolution of the record.
    pub revolutions: Option<usize>,
}

/// A time-synchronous average.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tsa {
    /// Samples per revolution `S`.
    pub samples_per_rev: usize,
    /// Revolutions averaged `N`.
    pub revolutions: usize,
    /// Angle of the first averaged sample \[rev\] (a whole number).
    pub start_rev: f64,
    /// The average over one revolution, `S` values in the unit of the signal; value `j`
    /// at the angle `j / S` rev after the reference.
    pub average: Vec<f64>,
}

/// Time-synchronous average of `x` over the shaft whose angle at each sample is
/// `angle_rev` \[rev\] (from [`crate::angle`]). Needs at least one whole revolution.
pub fn tsa(x: &[f64], angle_rev: &[f64], opt: &TsaOptions) -> Result<Tsa> {
    check_angle(x, angle_rev)?;
    let (a0, a1) = (angle_rev[0], angle_rev[angle_rev.len() - 1]);
    let start = a0.ceil();
    // the last sample must lie at or beyond the end of the last revolution's last point
    let s = match opt.samples_per_rev {
        Some(s) => s,
        None => ((x.len() - 1) as f64 / (a1 - a0)).ceil().max(2.0) as usize,
    };
    let s = if opt.samples_per_rev.is_none() {
        s.next_power_of_two()
    } else {
        s
    };
    if s < 2 {
        return Err(invalid(
            "samples per revolution",
            format!("need at least 2, got {s}"),
        ));
    }
    let available = ((a1 - start) * s as f64 + 1.0).floor() as usize / s;
    let revs = opt.revolutions.unwrap_or(available);
    if revs == 0 || revs > available {
        return Err(AnalysisError::TooShort {
            what: "a time-synchronous average (whole revolutions)",
            need: revs.max(1),
            got: available,
        });
    }
    let y = resample_to_angle(x, angle_rev, s, start, revs * s)?;
    let mut average = vec![0.0; s];
    for rev in y.chunks_exact(s) {
        for (a, v) in average.iter_mut().zip(rev) {
            *a += v;
        }
    }
    average.iter_mut().for_each(|a| *a /= revs as f64);
    Ok(Tsa {
        samples_per_rev: s,
        revolutions: revs,
        start_rev: start,
        average,
    })
}

/// The orders of a gear on the averaged shaft, for [`residual`], [`difference`] and the
/// indicators of [`crate::indicators`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GearOrders {
    /// Teeth `Z` of the gear: its mesh order (mesh periods per revolution of the averaged
    /// shaft).
    pub teeth: u32,
    /// Mesh harmonics `h Z` to treat as regular, `h = 1 ..= mesh_harmonics` (those below
    /// the Nyquist order `S/2` only).
    pub mesh_harmonics: usize,
    /// Shaft orders `1 ..= shaft_harmonics` to treat as regular.
    pub shaft_harmonics: usize,
    /// Sideband orders `s = 1 ..= sidebands` about each mesh harmonic removed from the
    /// difference signal.
    pub sidebands: usize,
}

impl GearOrders {
    /// `teeth` with all mesh harmonics below Nyquist, the first shaft order and the
    /// first-order sidebands: the usual choice (Zakrajsek 1993).
    pub fn new(teeth: u32) -> Self {
        GearOrders {
            teeth,
            mesh_harmonics: usize::MAX,
            shaft_harmonics: 1,
            sidebands: 1,
        }
    }

    /// The mesh harmonics `h` present below the Nyquist order of `samples_per_rev`.
    pub fn harmonics(&self, samples_per_rev: usize) -> usize {
        let z = self.teeth.max(1) as usize;
        self.mesh_harmonics.min(samples_per_rev / 2 / z)
    }

    /// Is order `k` regular (mean, shaft, mesh or, with `with_sidebands`, a sideband)?
    pub(crate) fn is_regular(
        &self,
        k: usize,
        samples_per_rev: usize,
        with_sidebands: bool,
    ) -> bool {
        if k == 0 || k <= self.shaft_harmonics {
            return true;
        }
        let z = self.teeth as usize;
        let h_max = self.harmonics(samples_per_rev);
        // nearest mesh harmonic
        let h = (k + z / 2) / z;
        if h == 0 || h > h_max {
            // sidebands of the first or last harmonic outside 1..=h_max
            return with_sidebands && (1..=h_max).any(|h| k.abs_diff(h * z) <= self.sidebands);
        }
        let d = k.abs_diff(h * z);
        d == 0 || (with_sidebands && d <= self.sidebands)
    }

    pub(crate) fn check(&self, samples_per_rev: usize) -> Result<()> {
        if self.teeth == 0 || self.teeth as usize > samples_per_rev / 2 {
            return Err(invalid(
                "teeth (mesh order)",
                format!(
                    "must be 1 ..= {} (the Nyquist order of {samples_per_rev} samples per revolution), got {}",
                    samples_per_rev / 2,
                    self.teeth
                ),
            ));
        }
        Ok(())
    }
}

/// The average with the orders for which `drop(k)` holds set to zero.
fn filter_orders(average: &[f64], drop: impl Fn(usize) -> bool) -> Result<Vec<f64>> {
    let s = average.len();
    crate::error::check_samples(average)?;
    if s < 4 {
        return Err(AnalysisError::TooShort {
            what: "the orders of an average",
            need: 4,
            got: s,
        });
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(s);
    let inv = planner.plan_fft_inverse(s);
    let mut input = average.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut input, &mut spec)
        .map_err(|e| invalid("fft", e.to_string()))?;
    for (k, c) in spec.iter_mut().enumerate() {
        if drop(k) {
            *c = Default::default();
        }
    }
    // realfft wants the imaginary parts of DC and Nyquist zero
    spec[0].im = 0.0;
    if s % 2 == 0 {
        spec[s / 2].im = 0.0;
    }
    let mut out = inv.make_output_vec();
    inv.process(&mut spec, &mut out)
        .map_err(|e| invalid("fft", e.to_string()))?;
    out.iter_mut().for_each(|v| *v /= s as f64);
    Ok(out)
}

/// Residual signal: the average (one revolution) without its mean, shaft orders and mesh
/// harmonics (module docs).
pub fn residual(average: &[f64], gear: &GearOrders) -> Result<Vec<f64>> {
    gear.check(average.len())?;
    filter_orders(average, |k| gear.is_regular(k, average.len(), false))
}

/// Difference signal: the residual without the sidebands `h Z +- s` as well.
pub fn difference(average: &[f64], gear: &GearOrders) -> Result<Vec<f64>> {
    gear.check(average.len())?;
    filter_orders(average, |k| gear.is_regular(k, average.len(), true))
}

/// Regular signal: the shaft orders, mesh harmonics and their sidebands alone (the
/// average minus the difference signal, its mean removed).
pub fn regular(average: &[f64], gear: &GearOrders) -> Result<Vec<f64>> {
    gear.check(average.len())?;
    filter_orders(average, |k| {
        k == 0 || !gear.is_regular(k, average.len(), true)
    })
}

/// Options of [`planetary_tsa`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanetaryTsaOptions {
    /// Samples per mesh period `q` (the carrier domain has `Zr q` per carrier revolution).
    pub samples_per_tooth: usize,
    /// Width of the Hann window \[mesh periods\]; `None` = `Zr / N`.
    pub window_teeth: Option<f64>,
    /// Carrier angle \[rev\] at which planet 0 is under the sensor (planet `p` at
    /// `sensor_rev + p / N`).
    pub sensor_rev: f64,
}

impl Default for PlanetaryTsaOptions {
    fn default() -> Self {
        PlanetaryTsaOptions {
            samples_per_tooth: 16,
            window_teeth: None,
            sensor_rev: 0.0,
        }
    }
}

/// The planetary windowed average: one average per planet and one of the sun.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetaryTsa {
    /// Samples per mesh period `q`.
    pub samples_per_tooth: usize,
    /// Width of the window \[mesh periods\].
    pub window_teeth: f64,
    /// Carrier revolutions used.
    pub carrier_revolutions: usize,
    /// Per planet: one planet revolution, `Zp q` positions (module docs).
    pub planets: Vec<Vec<f64>>,
    /// One sun revolution, `Zs q` positions, from all the planets' windows.
    pub sun: Vec<f64>,
}

/// Planetary windowed TSA of `x` (a sensor fixed on the ring) with the carrier angle
/// `carrier_angle_rev` \[rev\] at each sample, for the gear set `teeth` (module docs).
pub fn planetary_tsa(
    x: &[f64],
    carrier_angle_rev: &[f64],
    teeth: &GearTeeth,
    opt: &PlanetaryTsaOptions,
) -> Result<PlanetaryTsa> {
    check_angle(x, carrier_angle_rev)?;
    if teeth.sun == 0 || teeth.planet == 0 || teeth.ring == 0 || teeth.planets == 0 {
        return Err(invalid(
            "teeth",
            format!("every count must be positive, got {teeth:?}"),
        ));
    }
    let q = opt.samples_per_tooth;
    if q < 2 {
        return Err(invalid(
            "samples per tooth",
            format!("need at least 2, got {q}"),
        ));
    }
    let (zs, zp, zr, n_pl) = (
        teeth.sun as usize,
        teeth.planet as usize,
        teeth.ring as usize,
        teeth.planets as usize,
    );
    let width = opt.window_teeth.unwrap_or(zr as f64 / n_pl as f64);
    if !(width.is_finite() && width > 0.0 && width <= zr as f64) {
        return Err(invalid(
            "window width [mesh periods]",
            format!("must be in (0, Zr = {zr}], got {width}"),
        ));
    }
    // Within one turn either way: a larger angle loses its fraction of a turn to
    // rounding (1e20 deg reads as 0), so it is refused rather than reduced.
    if !(opt.sensor_rev.is_finite() && opt.sensor_rev.abs() <= 1.0) {
        return Err(invalid(
            "sensor angle [rev]",
            format!(
                "must lie within one turn, -360 to 360 deg, got {} deg",
                360.0 * opt.sensor_rev
            ),
        ));
    }
    let sc = zr * q;
    let (a0, a1) = (
        carrier_angle_rev[0],
        carrier_angle_rev[carrier_angle_rev.len() - 1],
    );
    let start = a0.ceil();
    let revs = ((a1 - start) * sc as f64 + 1.0).floor() as usize / sc;
    if revs == 0 {
        return Err(AnalysisError::TooShort {
            what: "a planetary TSA (whole carrier revolutions)",
            need: 1,
            got: 0,
        });
    }
    let y = resample_to_angle(x, carrier_angle_rev, sc, start, revs * sc)?;
    let half = width * q as f64 / 2.0;
    let (sp, ss) = (zp * q, zs * q);
    let mut planets = vec![(vec![0.0; sp], vec![0.0; sp]); n_pl];
    let mut sun = (vec![0.0; ss], vec![0.0; ss]);
    let sensor = opt.sensor_rev.rem_euclid(1.0);
    // centres one carrier revolution before the first and after the last too, so the
    // windows that straddle the ends of the record contribute their inside parts
    for (p, planet) in planets.iter_mut().enumerate() {
        let phase = (sensor + p as f64 / n_pl as f64).rem_euclid(1.0);
        let sun_shift = ((p * zs * q) as f64 / n_pl as f64).round() as usize % ss;
        for k in -1..=(revs as i64) {
            let centre = (k as f64 + phase) * sc as f64;
            let lo = (centre - half).ceil().max(0.0) as usize;
            let hi = ((centre + half).floor().max(-1.0) + 1.0) as usize;
            for (j, &v) in y.iter().enumerate().take(hi.min(y.len())).skip(lo) {
                let u = (j as f64 - centre) / (2.0 * half);
                let w = 0.5 + 0.5 * (std::f64::consts::TAU * u).cos();
                planet.0[j % sp] += w * v;
                planet.1[j % sp] += w;
                let js = (j + ss - sun_shift) % ss;
                sun.0[js] += w * v;
                sun.1[js] += w;
            }
        }
    }
    let finish = |(acc, w): (Vec<f64>, Vec<f64>), what: &str| -> Result<Vec<f64>> {
        if let Some(i) = w.iter().position(|&w| w <= 1e-9) {
            return Err(invalid(
                "window width [mesh periods]",
                format!(
                    "position {i} of the {what} is not covered: widen the window (gcd(Zr, Zp) = {} teeth) or average more carrier revolutions (have {revs})",
                    gcd(zr, zp)
                ),
            ));
        }
        Ok(acc.iter().zip(&w).map(|(a, w)| a / w).collect())
    };
    let planets = planets
        .into_iter()
        .enumerate()
        .map(|(p, b)| finish(b, &format!("planet {p}")))
        .collect::<Result<Vec<_>>>()?;
    let sun = finish(sun, "sun")?;
    Ok(PlanetaryTsa {
        samples_per_tooth: q,
        window_teeth: width,
        carrier_revolutions: revs,
        planets,
        sun,
    })
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// Check a sampling rate and build the angle of a constant speed: a shorthand of the
/// tests and of callers with a known speed.
pub fn constant_speed_tsa(x: &[f64], fs_hz: f64, shaft_hz: f64, opt: &TsaOptions) -> Result<Tsa> {
    check_fs(fs_hz)?;
    let a = crate::angle::angle_at_constant_speed(shaft_hz, x.len(), fs_hz)?;
    tsa(x, &a, opt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::{angle_from_pulses, angle_from_speed, tacho_pulses};
    use epicycle_testkit::rng::gaussian_noise;
    use std::f64::consts::TAU;

    /// The shaft-synchronous part, as a function of the angle [rev].
    fn periodic(a: f64) -> f64 {
        (TAU * a).sin() + 0.5 * (TAU * 7.0 * a + 0.3).cos() + 0.2 * (TAU * 23.0 * a).sin()
    }

    /// A varying speed (10 Hz +- 10 %), a once-per-rev tachometer, white noise of RMS 1:
    /// the TSA recovers the periodic part, and what is left has the RMS of the noise over
    /// `sqrt(N)` (times the resampling's noise gain, see below).
    ///
    /// Tolerance: the residual error of `S` samples is white with variance
    /// `sigma^2 g / N`; its sample RMS has a relative standard deviation of
    /// `1 / sqrt(2 S)` = 1.6 % for S = 2048; the test allows 8 %. The gain `g` is the
    /// fraction of the noise power below the interpolator's cutoff: 0.9 of the input
    /// Nyquist rate where the output (2048 per rev) is denser than the input (above
    /// 9.77 Hz), 0.9 of the output's below (0.83 at 9 Hz); the test takes `g = 0.9`.
    #[test]
    fn tsa_reduces_the_noise_by_sqrt_n() {
        let fs = 20_000.0;
        let n = 400_000; // 20 s, about 200 revolutions
        let speed: Vec<f64> = (0..n)
            .map(|i| 10.0 * (1.0 + 0.1 * (TAU * 0.13 * i as f64 / fs).sin()))
            .collect();
        let angle = angle_from_speed(&speed, fs).unwrap();
        let sigma = 1.0;
        let e = gaussian_noise(n, sigma, 42);
        let x: Vec<f64> = angle
            .iter()
            .zip(&e)
            .map(|(&a, &e)| periodic(a) + e)
            .collect();
        // the tachometer: a pulse where the angle passes a whole revolution
        let tacho: Vec<f64> = angle
            .iter()
            .map(|a| if a.fract() < 0.01 { 1.0 } else { 0.0 })
            .collect();
        let pulses = tacho_pulses(&tacho, fs, 0.5).unwrap();
        let from_tacho = angle_from_pulses(&pulses, 1, n, fs).unwrap();
        for (what, a) in [("speed", &angle), ("tacho", &from_tacho)] {
            let t = tsa(
                &x,
                a,
                &TsaOptions {
                    samples_per_rev: Some(2048),
                    revolutions: None,
                },
            )
            .unwrap();
            let s = t.samples_per_rev as f64;
            // the tacho pulses are late by up to one sample (0.0005 rev at 10 Hz): the
            // periodic part is compared at the angle the pulses define
            let err: Vec<f64> = t
                .average
                .iter()
                .enumerate()
                .map(|(j, v)| v - periodic(j as f64 / s))
                .collect();
            let rms = (err.iter().map(|v| v * v).sum::<f64>() / s).sqrt();
            let want = sigma * (0.9f64 / t.revolutions as f64).sqrt();
            eprintln!(
                "TSA from {what}: {} revolutions, residual noise RMS {rms:.5}, sigma sqrt(0.9/N) {want:.5}",
                t.revolutions
            );
            if what == "speed" {
                assert!((rms / want - 1.0).abs() < 0.08, "{what}: {rms} vs {want}");
            } else {
                // the tacho pulses are quantised to the sample clock: the angle error
                // (up to 1/2000 rev) adds a small periodic error to the noise
                assert!(rms < 1.3 * want, "{what}: {rms} vs {want}");
            }
        }
    }

    #[test]
    fn residual_and_difference_remove_their_orders() {
        let s = 1024;
        let z = 20;
        let a: Vec<f64> = (0..s)
            .map(|j| {
                let th = TAU * j as f64 / s as f64;
                2.0 + (th).cos()                      // shaft order 1
                    + (z as f64 * th).sin()           // mesh
                    + 0.3 * ((z + 1) as f64 * th).cos() // sideband
                    + 0.1 * (5.0 * th).sin() // order 5: stays everywhere
            })
            .collect();
        let g = GearOrders::new(z);
        let r = residual(&a, &g).unwrap();
        let d = difference(&a, &g).unwrap();
        let reg = regular(&a, &g).unwrap();
        for j in 0..s {
            let th = TAU * j as f64 / s as f64;
            let o5 = 0.1 * (5.0 * th).sin();
            assert!((d[j] - o5).abs() < 1e-12);
            assert!((r[j] - o5 - 0.3 * ((z + 1) as f64 * th).cos()).abs() < 1e-12);
            assert!((reg[j] + d[j] + 2.0 - a[j]).abs() < 1e-12);
        }
        assert!(residual(&a, &GearOrders::new(0)).is_err());
        assert!(residual(&a, &GearOrders::new(600)).is_err());
        assert!(residual(&[1.0, f64::NAN, 0.0, 0.0], &GearOrders::new(1)).is_err());
    }

    /// Three planets, one with a damaged tooth: an impulse each time that planet's tooth
    /// 5 meets the ring. The sensor sees each planet through a Hann-shaped transmission
    /// path centred on its pass. The windowed TSA puts the impulse on planet 1's tooth 5
    /// and on no other planet.
    #[test]
    fn planetary_tsa_separates_the_planets() {
        let teeth = GearTeeth {
            sun: 17,
            planet: 34,
            ring: 89,
            planets: 3,
        };
        let q = 8;
        let fs = 10_000.0;
        let fc = 1.0; // carrier [Hz]
        let n = (fs * 40.0) as usize; // 40 carrier revolutions
        let angle: Vec<f64> = (0..n).map(|i| i as f64 * fc / fs).collect();
        let zr = teeth.ring as f64;
        let x: Vec<f64> = angle
            .iter()
            .map(|&a| {
                let mesh = (TAU * zr * a).sin();
                let mut v = 0.0;
                for p in 0..3 {
                    // distance of planet p from the sensor [rev], transmission path
                    let d = (a - p as f64 / 3.0 + 0.5).rem_euclid(1.0) - 0.5;
                    let path = if d.abs() < 1.0 / 6.0 {
                        (TAU * 3.0 * d).cos() * 0.5 + 0.5
                    } else {
                        0.0
                    };
                    // the tooth of planet p in mesh with the ring (mesh periods since a = 0)
                    let tooth = (zr * a).rem_euclid(teeth.planet as f64);
                    let fault = if p == 1 && (tooth - 5.5).abs() < 0.5 / q as f64 {
                        5.0
                    } else {
                        0.0
                    };
                    v += path * (mesh + fault);
                }
                v
            })
            .collect();
        let t = planetary_tsa(
            &x,
            &angle,
            &teeth,
            &PlanetaryTsaOptions {
                samples_per_tooth: q,
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(t.planets.len(), 3);
        assert_eq!(t.sun.len(), 17 * q);
        let peak = |v: &[f64]| {
            v.iter()
                .enumerate()
                .map(|(i, &x)| (i, x.abs()))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
        };
        let (i1, a1) = peak(&t.planets[1]);
        assert_eq!(i1 / q, 5, "planet 1 peak at position {i1}");
        for p in [0, 2] {
            let (_, a) = peak(&t.planets[p]);
            assert!(a < 0.5 * a1, "planet {p}: {a} vs {a1}");
        }
        // too narrow a window for gcd 1 but only few revolutions: not covered
        assert!(
            planetary_tsa(
                &x[..20_000],
                &angle[..20_000],
                &teeth,
                &PlanetaryTsaOptions {
                    window_teeth: Some(0.5),
                    ..Default::default()
                }
            )
            .is_err()
        );
        assert!(
            planetary_tsa(
                &x,
                &angle,
                &GearTeeth {
                    planets: 0,
                    ..teeth
                },
                &Default::default()
            )
            .is_err()
        );
    }

    #[test]
    fn bad_input_is_an_error() {
        let o = TsaOptions::default();
        assert!(tsa(&[], &[], &o).is_err());
        let a: Vec<f64> = (0..100).map(|i| i as f64 / 200.0).collect(); // half a revolution
        assert!(tsa(&[0.0; 100], &a, &o).is_err());
        assert!(constant_speed_tsa(&[0.0; 100], 0.0, 1.0, &o).is_err());
        assert!(constant_speed_tsa(&[0.0; 100], 100.0, -1.0, &o).is_err());
        let t = constant_speed_tsa(&[1.0; 1000], 100.0, 10.0, &o).unwrap();
        assert_eq!((t.samples_per_rev, t.revolutions), (16, 99));
        assert!(
            constant_speed_tsa(
                &[1.0; 1000],
                100.0,
                10.0,
                &TsaOptions {
                    revolutions: Some(200),
                    ..o
                }
            )
            .is_err()
        );
    }

    /// A sensor angle beyond a turn would lose its fraction of a turn (1e20 deg reads as
    /// 0 deg): refused, naming the range; within a turn, an angle and the same less a
    /// turn give the same average.
    #[test]
    fn a_sensor_angle_beyond_a_turn_is_refused() {
        let teeth = GearTeeth {
            sun: 17,
            planet: 34,
            ring: 88,
            planets: 3,
        };
        let fs = 4000.0;
        let angle: Vec<f64> = (0..(fs * 6.0) as usize).map(|i| i as f64 / fs).collect();
        let x: Vec<f64> = angle.iter().map(|a| (TAU * 88.0 * a).sin()).collect();
        let at = |deg: f64| {
            let opt = PlanetaryTsaOptions {
                samples_per_tooth: 4,
                sensor_rev: deg / 360.0,
                ..PlanetaryTsaOptions::default()
            };
            planetary_tsa(&x, &angle, &teeth, &opt)
        };
        for deg in [1e20, -1e20, 361.0, f64::NAN] {
            let e = at(deg).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e.contains("within one turn"), "{deg}: {e}");
        }
        let (a, b) = (at(30.0).unwrap(), at(30.0 - 360.0).unwrap());
        let most = a.planets[0]
            .iter()
            .zip(&b.planets[0])
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(most < 1e-9, "{most}");
    }
}
