//! Gear condition indicators on a time-synchronous average ([`crate::tsa`](mod@crate::tsa)).
//!
//! With the average `a` (one revolution, `S` samples), its residual `r` and difference
//! `d` ([`crate::tsa::residual`], [`crate::tsa::difference`]), the regular signal `g`
//! ([`crate::tsa::regular`]), the amplitude `A_k` of order `k` (`2 |X_k| / S`), `Z` teeth,
//! and the central moments `m_n(y) = mean((y - mean y)^n)`:
//!
//! | indicator | formula | reference |
//! |---|---|---|
//! | FM0 | `(max a - min a) / sum_h A_{hZ}` | Stewart 1977 |
//! | FM4 | `m4(d) / m2(d)^2` | Stewart 1977 |
//! | M6A | `m6(d) / m2(d)^3` | Martin 1989 |
//! | M8A | `m8(d) / m2(d)^4` | Martin 1989 |
//! | NA4 | `m4(r) / V_r^2`, `V_r` the mean of the residual variances `m2(r_j)` of a baseline record set | Zakrajsek, Townsend, Decker 1993 |
//! | NB4 | `m4(e) / V_e^2`, `e` the envelope of the average band-passed at `Z +- B` orders, `V_e` the mean of the baseline envelopes' variances | Zakrajsek 1994 |
//! | energy ratio | `RMS(d) / RMS(g)` | Swansson 1980 |
//! | sideband level factor | `(A_{Z-1} + A_{Z+1}) / std(a)` | Swansson 1980 |
//! | residual kurtosis | `m4(r) / m2(r)^2` | |
//!
//! Without a baseline, NA4 and NB4 use the record's own variance (they are then the
//! kurtosis of `r` and `e`); with one, they keep rising as damage spreads while FM4
//! (normalised by its own, growing, variance) falls back (Zakrajsek 1993). All moments
//! are population moments; kurtoses are non-excess (3 for Gaussian noise, 1.5 for a
//! tone); M6A and M8A of Gaussian noise are 15 and 105. The summary in Lebold,
//! McClintic, Campbell, Byington, Maynard, "Review of vibration analysis methods for
//! gearbox diagnostics and prognostics", 54th MFPT (2000).

use rustfft::FftPlanner;
use rustfft::num_complex::Complex64;
use serde::Serialize;

use crate::error::{AnalysisError, Result, check_samples, invalid};
use crate::tsa::{GearOrders, difference, regular, residual};

/// The indicators of one average (module docs). Ratios with a zero denominator are `NaN`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GearIndicators {
    /// FM0 \[-\].
    pub fm0: f64,
    /// FM4 \[-\].
    pub fm4: f64,
    /// NA4 \[-\].
    pub na4: f64,
    /// NB4 \[-\].
    pub nb4: f64,
    /// M6A \[-\].
    pub m6a: f64,
    /// M8A \[-\].
    pub m8a: f64,
    /// Energy ratio \[-\].
    pub energy_ratio: f64,
    /// Sideband level factor \[-\].
    pub sideband_level_factor: f64,
    /// Kurtosis of the residual \[-\].
    pub residual_kurtosis: f64,
}

/// The trending baseline of NA4 and NB4: mean variances of a set of baseline records.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Baseline {
    /// Mean of the residual variances `V_r` \[unit^2\].
    pub residual_variance: f64,
    /// Mean of the NB4 envelope variances `V_e` \[unit^2\].
    pub envelope_variance: f64,
    /// Records in the set.
    pub records: usize,
}

/// Options of [`gear_indicators`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IndicatorOptions {
    /// The gear's orders (teeth, harmonics, sidebands).
    pub gear: GearOrders,
    /// Half-width `B` \[orders\] of the NB4 band about the mesh order; `None` = `Z / 2`
    /// (at least 1).
    pub nb4_half_band: Option<usize>,
    /// The trending baseline (`None`: each record normalised by itself).
    pub baseline: Option<Baseline>,
}

impl IndicatorOptions {
    /// The defaults for a gear of `teeth` teeth ([`GearOrders::new`], no baseline).
    pub fn new(teeth: u32) -> Self {
        IndicatorOptions {
            gear: GearOrders::new(teeth),
            nb4_half_band: None,
            baseline: None,
        }
    }
}

/// `(m2, m4, m6, m8)` central moments.
fn moments(y: &[f64]) -> (f64, f64, f64, f64) {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let (mut m2, mut m4, mut m6, mut m8) = (0.0, 0.0, 0.0, 0.0);
    for &v in y {
        let d2 = (v - mean) * (v - mean);
        m2 += d2;
        m4 += d2 * d2;
        m6 += d2 * d2 * d2;
        m8 += d2 * d2 * d2 * d2;
    }
    (m2 / n, m4 / n, m6 / n, m8 / n)
}

fn ratio(a: f64, b: f64) -> f64 {
    if b > 0.0 { a / b } else { f64::NAN }
}

/// Complex spectrum of the average (bins `0..S`).
fn spectrum(average: &[f64]) -> Vec<Complex64> {
    let mut buf: Vec<Complex64> = average.iter().map(|&v| Complex64::new(v, 0.0)).collect();
    FftPlanner::<f64>::new()
        .plan_fft_forward(buf.len())
        .process(&mut buf);
    buf
}

/// Envelope of the average band-passed at orders `Z - B ..= Z + B` (the analytic
/// signal of those bins).
fn nb4_envelope(spec: &[Complex64], z: usize, half: usize) -> Vec<f64> {
    let s = spec.len();
    let mut buf = vec![Complex64::default(); s];
    for k in z.saturating_sub(half).max(1)..=(z + half).min((s - 1) / 2) {
        buf[k] = 2.0 * spec[k] / s as f64;
    }
    FftPlanner::<f64>::new()
        .plan_fft_inverse(s)
        .process(&mut buf);
    buf.iter().map(|c| c.norm()).collect()
}

fn check(average: &[f64], opt: &IndicatorOptions) -> Result<usize> {
    check_samples(average)?;
    if average.len() < 8 {
        return Err(AnalysisError::TooShort {
            what: "the gear indicators",
            need: 8,
            got: average.len(),
        });
    }
    opt.gear.check(average.len())?;
    if let Some(b) = &opt.baseline
        && !(b.residual_variance > 0.0
            && b.envelope_variance > 0.0
            && b.residual_variance.is_finite()
            && b.envelope_variance.is_finite())
    {
        return Err(invalid(
            "baseline",
            format!("variances must be finite and positive, got {b:?}"),
        ));
    }
    Ok(opt
        .nb4_half_band
        .unwrap_or(opt.gear.teeth as usize / 2)
        .max(1))
}

/// The baseline of NA4 and NB4 from a set of averages of the healthy (or first) records.
pub fn baseline(averages: &[&[f64]], opt: &IndicatorOptions) -> Result<Baseline> {
    if averages.is_empty() {
        return Err(AnalysisError::Empty);
    }
    let (mut vr, mut ve) = (0.0, 0.0);
    for a in averages {
        let half = check(a, opt)?;
        vr += moments(&residual(a, &opt.gear)?).0;
        ve += moments(&nb4_envelope(&spectrum(a), opt.gear.teeth as usize, half)).0;
    }
    let m = averages.len() as f64;
    Ok(Baseline {
        residual_variance: vr / m,
        envelope_variance: ve / m,
        records: averages.len(),
    })
}

/// All the indicators of one average (module docs).
pub fn gear_indicators(average: &[f64], opt: &IndicatorOptions) -> Result<GearIndicators> {
    let half = check(average, opt)?;
    let s = average.len();
    let z = opt.gear.teeth as usize;
    let spec = spectrum(average);
    let amp = |k: usize| {
        if k == 0 || k > s / 2 {
            0.0
        } else {
            2.0 * spec[k].norm() / s as f64
        }
    };
    let r = residual(average, &opt.gear)?;
    let d = difference(average, &opt.gear)?;
    let g = regular(average, &opt.gear)?;
    let e = nb4_envelope(&spec, z, half);
    let (max, min) = average
        .iter()
        .fold((f64::NEG_INFINITY, f64::INFINITY), |(hi, lo), &v| {
            (hi.max(v), lo.min(v))
        });
    let mesh_sum: f64 = (1..=opt.gear.harmonics(s)).map(|h| amp(h * z)).sum();
    let (d2, d4, d6, d8) = moments(&d);
    let (r2, r4, _, _) = moments(&r);
    let (e2, e4, _, _) = moments(&e);
    let (a2, _, _, _) = moments(average);
    let (vr, ve) = opt
        .baseline
        .map_or((r2, e2), |b| (b.residual_variance, b.envelope_variance));
    let rms = |y: &[f64]| (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
    Ok(GearIndicators {
        fm0: ratio(max - min, mesh_sum),
        fm4: ratio(d4, d2 * d2),
        na4: ratio(r4, vr * vr),
        nb4: ratio(e4, ve * ve),
        m6a: ratio(d6, d2 * d2 * d2),
        m8a: ratio(d8, d2 * d2 * d2 * d2),
        energy_ratio: ratio(rms(&d), rms(&g)),
        sideband_level_factor: ratio(amp(z - 1) + amp(z + 1), a2.sqrt()),
        residual_kurtosis: ratio(r4, r2 * r2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use epicycle_testkit::rng::gaussian_noise;
    use std::f64::consts::TAU;

    const S: usize = 4096;
    const Z: u32 = 32;
    const SIGMA: f64 = 0.05;
    const MESH: [f64; 3] = [1.0, 0.5, 0.25];

    /// Mesh harmonics 1, 0.5, 0.25 (cosines, in phase) plus white noise `SIGMA`.
    fn healthy(seed: u64) -> Vec<f64> {
        gaussian_noise(S, SIGMA, seed)
            .into_iter()
            .enumerate()
            .map(|(j, e)| {
                let th = TAU * j as f64 / S as f64;
                MESH.iter()
                    .enumerate()
                    .map(|(h, a)| a * ((h + 1) as f64 * Z as f64 * th).cos())
                    .sum::<f64>()
                    + e
            })
            .collect()
    }

    /// What is left of a pulse of height `b` on samples `i0 .. i0 + w` after removing
    /// the orders in `removed` (positive orders, besides the mean): for each of its
    /// samples `b (delta - (1/S)(1 + 2 sum cos))`, summed directly (no FFT).
    fn projected_pulse(b: f64, i0: usize, w: usize, removed: &[usize]) -> Vec<f64> {
        (0..S)
            .map(|i| {
                (i0..i0 + w)
                    .map(|m| {
                        let u = TAU * (i as f64 - m as f64) / S as f64;
                        let c: f64 = removed.iter().map(|&k| (k as f64 * u).cos()).sum();
                        b * (f64::from(u8::from(i == m)) - (1.0 + 2.0 * c) / S as f64)
                    })
                    .sum()
            })
            .collect()
    }

    /// Expected `m4 / V^2` of `g + n` (`g` deterministic, `n` Gaussian of variance
    /// `sp2` per sample), with `V` the given variance (own: `None`):
    /// `E sum (g+n)^4 = sum g^4 + 6 sp2 sum g^2 + 3 S sp2^2`, `E sum (g+n)^2 = sum g^2 + S sp2`.
    fn expected_kurtosis(g: &[f64], sp2: f64, v: Option<f64>) -> f64 {
        let s = S as f64;
        let g2: f64 = g.iter().map(|v| v * v).sum();
        let g4: f64 = g.iter().map(|v| v.powi(4)).sum();
        let m4 = (g4 + 6.0 * sp2 * g2 + 3.0 * s * sp2 * sp2) / s;
        let m2 = v.unwrap_or((g2 + s * sp2) / s);
        m4 / (m2 * m2)
    }

    /// Healthy: FM4, NA4, residual kurtosis near 3, M6A near 15, M8A near 105 (Gaussian
    /// noise); energy ratio = the noise RMS left over the mesh RMS; FM0 = PP / sum A.
    /// Faulty (a pulse of 2 over 16 samples, an eighth of one tooth): FM4 and NA4 at their expected values,
    /// derived above from the impulse left after the order removal. Tolerances: the
    /// sample kurtosis of Gaussian noise of `S` samples has a standard deviation
    /// `sqrt(24 / S)` = 0.077; 0.35 is 4.5 of them. M6A and M8A: 20 % and 35 %; the
    /// faulty values within 10 % of the expectation. That is a ratio of expectations;
    /// what scatters most is the noise on the pulse itself, `sum (b + n_i)^4` over its
    /// `w` samples: relative standard deviation `4 sigma / (b sqrt w)` = 2.5 % (with a
    /// one-sample impulse of 1 it was 20 %, and the first seed gave FM4 19 % low).
    #[test]
    fn indicators_of_a_healthy_and_a_damaged_gear() {
        let opt = IndicatorOptions::new(Z);
        let h = healthy(1);
        let ih = gear_indicators(&h, &opt).unwrap();
        eprintln!("healthy {ih:?}");
        for v in [ih.fm4, ih.na4, ih.residual_kurtosis] {
            assert!((v - 3.0).abs() < 0.35, "{ih:?}");
        }
        // the NB4 envelope is band-limited to 2B + 1 = 33 orders: about 33 independent
        // values per revolution, a standard deviation of sqrt(24 / 33) = 0.85
        assert!(
            (ih.nb4 - 3.0).abs() < 4.0 * (24.0f64 / 33.0).sqrt(),
            "{ih:?}"
        );
        assert!((ih.m6a - 15.0).abs() < 3.0, "{ih:?}");
        assert!((ih.m8a - 105.0).abs() < 37.0, "{ih:?}");
        // removed by the difference: mean, order 1, mesh orders 32..2048 step 32 and their
        // +-1 sidebands (the Nyquist order 2048 has no upper one): R' = 1 + 2 * 190 + 1
        let mut removed_d = vec![1usize];
        let mut removed_r = vec![1usize];
        for h in 1..=64 {
            let k = h * Z as usize;
            removed_r.push(k);
            removed_d.extend([k - 1, k]);
            if k + 1 < S / 2 {
                removed_d.push(k + 1);
            }
        }
        // the Nyquist order 2048 enters once, not twice: count it as half
        let kept =
            |removed: &[usize]| (S as f64 - 1.0 - 2.0 * removed.len() as f64 + 1.0) / S as f64;
        let sp2_d = SIGMA * SIGMA * kept(&removed_d);
        let mesh_rms = (MESH.iter().map(|a| a * a).sum::<f64>() / 2.0).sqrt();
        let er = sp2_d.sqrt() / mesh_rms;
        assert!(
            (ih.energy_ratio / er - 1.0).abs() < 0.05,
            "{} vs {er}",
            ih.energy_ratio
        );
        let clean: Vec<f64> = {
            (0..S)
                .map(|j| {
                    let th = TAU * j as f64 / S as f64;
                    MESH.iter()
                        .enumerate()
                        .map(|(h, a)| a * ((h + 1) as f64 * Z as f64 * th).cos())
                        .sum()
                })
                .collect()
        };
        let pp = clean.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - clean.iter().cloned().fold(f64::INFINITY, f64::min);
        let ic = gear_indicators(&clean, &opt).unwrap();
        assert!(
            (ic.fm0 - pp / 1.75).abs() < 1e-9,
            "{} vs {}",
            ic.fm0,
            pp / 1.75
        );

        // the baseline: five healthy records
        let base: Vec<Vec<f64>> = (10..15).map(healthy).collect();
        let refs: Vec<&[f64]> = base.iter().map(|v| v.as_slice()).collect();
        let b = baseline(&refs, &opt).unwrap();
        let sp2_r = SIGMA * SIGMA * kept(&removed_r);
        assert!(
            (b.residual_variance / sp2_r - 1.0).abs() < 0.05,
            "{b:?} vs {sp2_r}"
        );

        // one damaged tooth: a pulse of 2 on samples 1000 .. 1016
        let mut f = healthy(2);
        f[1000..1016].iter_mut().for_each(|v| *v += 2.0);
        let with_b = IndicatorOptions {
            baseline: Some(b),
            ..opt
        };
        let fi = gear_indicators(&f, &with_b).unwrap();
        let fm4 = expected_kurtosis(&projected_pulse(2.0, 1000, 16, &removed_d), sp2_d, None);
        let na4 = expected_kurtosis(
            &projected_pulse(2.0, 1000, 16, &removed_r),
            sp2_r,
            Some(sp2_r),
        );
        eprintln!("damaged {fi:?}; expected FM4 {fm4:.2}, NA4 {na4:.2}");
        assert!((fi.fm4 / fm4 - 1.0).abs() < 0.1, "FM4 {} vs {fm4}", fi.fm4);
        assert!((fi.na4 / na4 - 1.0).abs() < 0.1, "NA4 {} vs {na4}", fi.na4);
        assert!(
            fi.nb4 > 2.0 * ih.nb4,
            "NB4 {} vs healthy {}",
            fi.nb4,
            ih.nb4
        );
        assert!(fi.m6a > 10.0 * ih.m6a && fi.m8a > 10.0 * ih.m8a, "{fi:?}");

        // sidebands 0.1 at Z +- 1: SLF = 0.2 / std
        let mut sb = clean.clone();
        for (j, v) in sb.iter_mut().enumerate() {
            let th = TAU * j as f64 / S as f64;
            *v += 0.1 * ((Z - 1) as f64 * th).cos() + 0.1 * ((Z + 1) as f64 * th).cos();
        }
        let slf = 0.2 / (mesh_rms * mesh_rms + 0.01).sqrt();
        let got = gear_indicators(&sb, &opt).unwrap().sideband_level_factor;
        assert!((got - slf).abs() < 1e-9, "{got} vs {slf}");
    }

    #[test]
    fn bad_input_is_an_error() {
        let opt = IndicatorOptions::new(Z);
        assert!(gear_indicators(&[], &opt).is_err());
        assert!(gear_indicators(&[1.0; 4], &opt).is_err());
        assert!(gear_indicators(&[1.0; 32], &opt).is_err()); // 32 teeth > Nyquist order 16
        let mut h = healthy(3);
        h[7] = f64::INFINITY;
        assert!(gear_indicators(&h, &opt).is_err());
        let bad = Baseline {
            residual_variance: 0.0,
            envelope_variance: 1.0,
            records: 1,
        };
        assert!(
            gear_indicators(
                &healthy(3),
                &IndicatorOptions {
                    baseline: Some(bad),
                    ..opt
                }
            )
            .is_err()
        );
        assert!(baseline(&[], &opt).is_err());
        // a constant record: the ratios are NaN, not a panic
        let c = gear_indicators(&vec![1.0; S], &opt).unwrap();
        assert!(c.fm4.is_nan() && c.fm0.is_nan());
    }
}
