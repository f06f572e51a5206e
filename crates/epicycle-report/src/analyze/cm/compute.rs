//! The condition-monitoring computations: the planetary and shaft TSA, the shaft angle
//! and its angle grid, the kurtogram with its bearing lines, the order spectrum and map,
//! the cepstrum, and the 2-D maps of the kurtogram and the order map.

use super::*;

/// The planetary windowed TSA of `x` with the sun's angle `sun_angle` [rev], and the
/// indicators of each average when asked.
pub(crate) fn planetary_tsa(
    x: &[f64],
    sun_angle: &[f64],
    p: &PlanetaryChoice,
    indicators: bool,
    baseline: Option<(&[f64], &[f64])>,
) -> Result<(PlanetaryTsaOut, an::PlanetaryTsa), StudyError> {
    let t = &p.teeth;
    if t.sun == 0 || t.ring == 0 || t.planet == 0 || t.planets == 0 {
        return Err(StudyError::argument(
            "tsa",
            "planetary",
            format!("needs positive tooth counts and planets, got {t:?}"),
            "give a parameter file with the gear set (--config)",
        ));
    }
    let ratio = t.carrier_speed(1.0);
    let windowed = |x: &[f64], sun_angle: &[f64]| {
        let carrier: Vec<f64> = sun_angle.iter().map(|a| a * ratio).collect();
        an::planetary_tsa(
            x,
            &carrier,
            t,
            &an::PlanetaryTsaOptions {
                samples_per_tooth: p.samples_per_tooth,
                window_teeth: p.window_teeth,
                sensor_rev: p.sensor_rev,
            },
        )
    };
    let w = windowed(x, sun_angle).map_err(|e| match e {
        an::AnalysisError::InvalidParameter { name, reason }
            if name.starts_with("window width") =>
        {
            StudyError::argument(
                "window_teeth",
                p.window_teeth.map_or(
                    format!("{:.2} (Zr / N)", t.ring as f64 / t.planets as f64),
                    |w| w.to_string(),
                ),
                // the planets numbered from 1, as in the report
                (0..t.planets).rev().fold(reason, |r, i| {
                    r.replace(&format!("the planet {i}"), &format!("planet {}", i + 1))
                }),
                "widen the window, or analyse a longer record",
            )
        }
        an::AnalysisError::InvalidParameter {
            name: "samples per tooth",
            reason,
        } => StudyError::argument(
            "samples_per_tooth",
            p.samples_per_tooth,
            reason,
            "give 2 samples per mesh period or more",
        ),
        e => e.into(),
    })?;
    let base = match baseline {
        Some((bx, ba)) if indicators => Some(windowed(bx, ba).map_err(|e| {
            StudyError::argument(
                "baseline",
                "",
                format!("its planetary windowed TSA: {e}"),
                "give a baseline record as long as the signal, of the same channel",
            )
        })?),
        _ => None,
    };
    let baseline = base.as_ref();
    let ind = |a: &[f64], teeth: u32, base: Option<&[f64]>| -> Result<_, StudyError> {
        if !indicators {
            return Ok(None);
        }
        let mut opt = an::IndicatorOptions::new(teeth);
        if let Some(b) = base {
            opt.baseline = Some(an::baseline(&[b], &opt)?);
        }
        Ok(Some(an::gear_indicators(a, &opt)?))
    };
    let mut averages = vec![PlanetaryAverageOut {
        name: "sun".into(),
        teeth: t.sun,
        samples: w.sun.len(),
        rms_average: rms(&w.sun),
        indicators: ind(&w.sun, t.sun, baseline.map(|b| b.sun.as_slice()))?,
    }];
    for (i, a) in w.planets.iter().enumerate() {
        averages.push(PlanetaryAverageOut {
            name: format!("planet {}", i + 1),
            teeth: t.planet,
            samples: a.len(),
            rms_average: rms(a),
            indicators: ind(a, t.planet, baseline.map(|b| b.planets[i].as_slice()))?,
        });
    }
    let out = PlanetaryTsaOut {
        baseline: baseline_label(
            base.as_ref()
                .map(|b| format!("{} carrier revolutions", b.carrier_revolutions)),
        ),
        source: String::new(),
        mean_carrier_rpm: f64::NAN,
        teeth: *t,
        samples_per_tooth: w.samples_per_tooth,
        window_teeth: w.window_teeth,
        sensor_rev: p.sensor_rev,
        carrier_revolutions: w.carrier_revolutions,
        averages,
    };
    Ok((out, w))
}

/// The shaft angle track [rev] of `n` samples at `fs`, where it came from, and the pulse
/// count of a tacho.
pub(crate) fn shaft_angle(
    shaft: &ShaftSpeed,
    n: usize,
    fs: f64,
) -> Result<(Vec<f64>, String, Option<usize>), StudyError> {
    let same_length = |name: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(StudyError::argument(
                name,
                format!("{len} samples"),
                format!("must have as many samples as the signal ({n})"),
                "give the channel recorded with the signal, at its rate",
            ))
        }
    };
    match shaft {
        ShaftSpeed::TachoChannel { channel, .. } | ShaftSpeed::SpeedChannel { channel } => {
            Err(StudyError::argument(
                "tacho",
                channel,
                "a channel name needs a file",
                "analyse the file (analyze_file), or give the samples",
            ))
        }
        ShaftSpeed::Tacho {
            samples,
            pulses_per_rev,
        } => {
            same_length("tacho", samples.len())?;
            if *pulses_per_rev == 0 {
                return Err(StudyError::argument(
                    "pulses_per_rev",
                    0,
                    "need at least one pulse per revolution",
                    "give the tachometer's pulses per revolution, e.g. 1",
                ));
            }
            let (lo, hi) = samples
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                    (a.min(v), b.max(v))
                });
            let level = 0.5 * (lo + hi);
            let pulses = an::tacho_pulses(samples, fs, level)?;
            if pulses.len() < 2 {
                return Err(StudyError::argument(
                    "tacho",
                    format!("{} pulses", pulses.len()),
                    format!(
                        "needs two rising crossings or more of the level {level:.4e} (halfway between its extremes)"
                    ),
                    "check that the channel is a tachometer of the record, or give a speed channel or --rpm",
                ));
            }
            let a = an::angle_from_pulses(&pulses, *pulses_per_rev, n, fs)?;
            Ok((a, "tacho".into(), Some(pulses.len())))
        }
        ShaftSpeed::Speed { rpm } => {
            same_length("speed", rpm.len())?;
            if let Some(i) = rpm.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(StudyError::argument(
                    "speed",
                    format!("{} rpm at sample {i}", rpm[i]),
                    "the speed must be finite and positive throughout (the shaft turning one way)",
                    "give a speed channel in rpm of a shaft that turns, or a tachometer",
                ));
            }
            let hz: Vec<f64> = rpm.iter().map(|v| v / 60.0).collect();
            Ok((an::angle_from_speed(&hz, fs)?, "speed".into(), None))
        }
        ShaftSpeed::Constant { rpm } => {
            crate::study::positive("rpm", *rpm, "rpm")?;
            Ok((
                an::angle_at_constant_speed(rpm / 60.0, n, fs)?,
                "constant".into(),
                None,
            ))
        }
    }
}

/// Most samples the angle grid of the TSA, the planetary TSA or the order analysis may
/// hold, as a multiple of the record's: the band-limited interpolation's work and memory
/// grow with the grid. A shaft's grid is under twice the record (the power of two at or
/// above its samples per revolution); the planetary TSA's is `q f_mesh / fs` times the
/// record, 8 at the default 16 samples per mesh period with the mesh at Nyquist.
pub(crate) const MAX_GRID_RATIO: usize = 16;

/// Grids of up to this many samples are allowed whatever the record's length (a short
/// record averaged finely).
pub(crate) const MIN_GRID_LIMIT: usize = 1 << 20;

/// Most samples per mesh period of the planetary TSA: 64 times the default, well past
/// the record's own resolution of any mesh below Nyquist.
pub(crate) const MAX_SAMPLES_PER_TOOTH: usize = 1024;

/// Whole revolutions of `spr` samples in an angle track from `a0` to `a1` [rev], counted
/// from the first whole one, as `epicycle_analysis` counts them.
fn whole_revolutions(a0: f64, a1: f64, spr: usize) -> f64 {
    (((a1 - a0.ceil()) * spr as f64 + 1.0).floor() / spr as f64).floor()
}

/// The samples of the angle grid that the TSA (`tsa`) and the order analysis (`order`)
/// of a record with the shaft angle `angle` [rev] at `fs` resample it onto: the largest
/// of them, checked. The shaft must turn less than half a revolution per sample (its
/// frequency below Nyquist; `option` names where its speed came from), and the grid may
/// hold at most [`MAX_GRID_RATIO`] times the record's samples.
pub(crate) fn angle_grid(
    angle: &[f64],
    fs: f64,
    tsa: Option<&TsaChoice>,
    order: bool,
    option: &str,
) -> Result<usize, StudyError> {
    let n = angle.len();
    if n < 2 {
        return Ok(0);
    }
    let (a0, a1) = (angle[0], angle[n - 1]);
    let span = a1 - a0;
    let per_sample = span / (n - 1) as f64;
    let rpm = per_sample * fs * 60.0;
    if !(per_sample.is_finite() && per_sample < 0.5) {
        return Err(StudyError::argument(
            option,
            format!("{rpm:.6e} rpm (mean)"),
            format!(
                "the shaft turns {per_sample:.4e} revolutions per sample: its frequency {:.6e} Hz is above the Nyquist frequency {} Hz, so no average or order spectrum of it can be taken",
                rpm / 60.0,
                fs / 2.0
            ),
            format!(
                "give the shaft's speed in rpm (below {:.6e} rpm at {fs} Hz), or a record sampled faster",
                30.0 * fs
            ),
        ));
    }
    let limit = n.saturating_mul(MAX_GRID_RATIO).max(MIN_GRID_LIMIT);
    let mut grid = 0usize;
    if let Some(t) = tsa {
        let (len, what) = match &t.planetary {
            Some(p) => {
                let q = p.samples_per_tooth;
                if !(2..=MAX_SAMPLES_PER_TOOTH).contains(&q) {
                    return Err(StudyError::argument(
                        "samples_per_tooth",
                        q,
                        format!("must be 2 ..= {MAX_SAMPLES_PER_TOOTH} samples per mesh period"),
                        "the default 16 resolves the mesh; give 2 to 1024",
                    ));
                }
                let t = &p.teeth;
                let ratio = t.sun as f64 / (t.sun + t.ring).max(1) as f64;
                let sc = (t.ring as usize).max(1).saturating_mul(q);
                let revs = whole_revolutions(a0 * ratio, a1 * ratio, sc);
                let len = revs * sc as f64;
                (
                    len,
                    format!(
                        "{revs:.0} carrier revolutions of Zr {} x {q} samples per mesh period: the mesh at {:.6e} Hz sampled {q} times per period",
                        t.ring,
                        per_sample * ratio * t.ring as f64 * fs
                    ),
                )
            }
            None => {
                // Samples per revolution, a power of two: checked against the grid's
                // limit before the cast (a shaft barely turning asks for more than a
                // usize holds).
                let per_rev = (1.0 / per_sample).ceil().max(2.0);
                let s = match (per_rev <= limit as f64)
                    .then(|| (per_rev as usize).checked_next_power_of_two())
                    .flatten()
                {
                    Some(s) => s,
                    None => {
                        return Err(StudyError::argument(
                            option,
                            format!("{rpm:.6e} rpm (mean)"),
                            format!(
                                "the shaft turns once in {per_rev:.3e} samples: one revolution of the average would hold more than {limit} samples ({MAX_GRID_RATIO} times the record's {n})"
                            ),
                            "check the speed (--rpm, --speed-channel, --tacho) and the sampling rate",
                        ));
                    }
                };
                let revs = whole_revolutions(a0, a1, s);
                (
                    revs * s as f64,
                    format!("{revs:.0} revolutions of {s} samples"),
                )
            }
        };
        if len > limit as f64 {
            let name = if t.planetary.is_some() {
                "samples_per_tooth"
            } else {
                option
            };
            let value = match &t.planetary {
                Some(p) => p.samples_per_tooth.to_string(),
                None => format!("{rpm:.6e} rpm (mean)"),
            };
            return Err(StudyError::argument(
                name,
                value,
                format!(
                    "the average's angle grid would hold {len:.0} samples ({what}), more than {MAX_GRID_RATIO} times the record's {n} (at most {limit})"
                ),
                "give fewer samples per mesh period, check the speed (--rpm, --speed-channel, --tacho), or analyse a shorter record",
            ));
        }
        grid = grid.max(len as usize);
    }
    if order {
        let spr = order_spr(angle);
        let len = whole_revolutions(a0, a1, spr) * spr as f64;
        if len > limit as f64 {
            return Err(StudyError::argument(
                option,
                format!("{rpm:.6e} rpm (mean)"),
                format!(
                    "the order analysis's angle grid would hold {len:.0} samples ({spr} per revolution), more than {MAX_GRID_RATIO} times the record's {n} (at most {limit})"
                ),
                "check the speed (--rpm, --speed-channel, --tacho), or analyse a shorter record",
            ));
        }
        grid = grid.max(len as usize);
    }
    Ok(grid)
}

/// Mean speed of an angle track [rpm].
pub(crate) fn mean_rpm(angle: &[f64], fs: f64) -> f64 {
    match (angle.first(), angle.last()) {
        (Some(a), Some(b)) if angle.len() > 1 => (b - a) / ((angle.len() - 1) as f64 / fs) * 60.0,
        _ => f64::NAN,
    }
}

/// The deepest kurtogram level a record of `n` samples allows, checked against `levels`.
pub(crate) fn check_levels(levels: Option<usize>, n: usize) -> Result<Option<usize>, StudyError> {
    let max = an::max_kurtogram_level(n);
    if max < 1 {
        return Err(StudyError::argument(
            "kurtogram",
            format!("{n} samples"),
            "a kurtogram needs at least 256 samples (level 1: floor(log2 N) - 7 >= 1)",
            "analyse a longer record",
        ));
    }
    match levels {
        Some(l) if l < 1 || l > max => Err(StudyError::argument(
            "kurtogram_levels",
            l,
            format!(
                "must be 1 ..= {max} for {n} samples (floor(log2 N) - 7: the finest band keeps 64 envelope samples)"
            ),
            format!("give {max} levels or fewer, or a longer record"),
        )),
        l => Ok(l),
    }
}

/// The kurtogram, its band's envelope spectrum and, with a bearing and a speed, its lines.
pub(crate) fn kurtogram(
    x: &[f64],
    fs: f64,
    levels: Option<usize>,
    window: an::Window,
    peaks: usize,
    bearing: Option<(&BearingOptions, f64, String)>,
) -> Result<(KurtogramOut, an::Kurtogram, an::Spectrum), StudyError> {
    let k = an::fast_kurtogram(x, fs, &an::KurtogramOptions { levels })?;
    let env = an::kurtogram_envelope_spectrum(x, fs, &k, window)?;
    let env_peaks = an::find_peaks(
        &env,
        &an::PeakOptions {
            max_peaks: peaks,
            ..Default::default()
        },
    );
    let bearing = match bearing {
        None => None,
        Some((b, rpm, source)) => Some(bearing_lines(&env, b, rpm, source)?),
    };
    let out = KurtogramOut {
        levels: levels.unwrap_or_else(|| an::max_kurtogram_level(x.len()).min(8)),
        best: k.best,
        envelope_peaks: env_peaks.iter().map(PeakOut::from).collect(),
        bearing,
    };
    Ok((out, k, env))
}

fn bearing_lines(
    env: &an::Spectrum,
    b: &BearingOptions,
    rpm: f64,
    rpm_source: String,
) -> Result<BearingReport, StudyError> {
    let f = an::bearing_frequencies(&b.geometry, rpm / 60.0).map_err(|e| {
        StudyError::argument(
            "bearing",
            format!("{} ({b})", b.name),
            e.to_string(),
            "give skf-6205 or N,d_mm,D_mm,angle_deg with d < D and |angle| < 90",
        )
    })?;
    let many = an::find_peaks(
        env,
        &an::PeakOptions {
            max_peaks: 2000,
            ..Default::default()
        },
    );
    let lines: Vec<BearingLineOut> = [
        ("FTF", f.ftf_hz),
        ("BPFO", f.bpfo_hz),
        ("BPFI", f.bpfi_hz),
        ("2 BSF", 2.0 * f.bsf_hz),
    ]
    .into_iter()
    .map(|(name, hz)| {
        let tol = (BEARING_TOLERANCE * hz).max(2.0 * env.resolution_hz);
        let best = many
            .iter()
            .filter(|p| (p.freq_hz - hz).abs() <= tol)
            .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude));
        BearingLineOut {
            name: name.into(),
            expected_hz: hz,
            found_hz: best.map(|p| p.freq_hz),
            amplitude: best.map(|p| p.amplitude),
        }
    })
    .collect();
    let strongest = lines
        .iter()
        .filter_map(|l| l.amplitude.map(|a| (a, &l.name)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, n)| n.clone());
    Ok(BearingReport {
        name: b.name.clone(),
        geometry: b.geometry,
        rpm,
        rpm_source,
        frequencies: f,
        tolerance: BEARING_TOLERANCE,
        lines,
        strongest,
    })
}

/// The average, its residual and difference, and the indicators when asked.
pub(crate) type TsaResult = (an::Tsa, Vec<f64>, Vec<f64>, Option<an::GearIndicators>);

/// The TSA of `x` over the shaft `angle`, its residual and difference for a gear of
/// `choice.teeth` teeth, and the indicators when asked.
pub(crate) fn tsa(
    x: &[f64],
    angle: &[f64],
    choice: &TsaChoice,
    baseline: Option<(&[f64], &[f64])>,
) -> Result<(TsaResult, String), StudyError> {
    let t = an::tsa(x, angle, &an::TsaOptions::default())?;
    let s = t.samples_per_rev;
    if choice.teeth == 0 || choice.teeth as usize > s / 2 {
        return Err(StudyError::argument(
            "shaft_teeth",
            choice.teeth,
            format!(
                "the mesh order must be 1 ..= {} (the Nyquist order of {s} samples per revolution)",
                s / 2
            ),
            "give the teeth of the gear on the averaged shaft, or a record at a higher sampling rate",
        ));
    }
    let gear = an::GearOrders::new(choice.teeth);
    let r = an::residual(&t.average, &gear)?;
    let d = an::difference(&t.average, &gear)?;
    let mut opt = an::IndicatorOptions::new(choice.teeth);
    let mut label = None;
    if let (Some((bx, ba)), true) = (baseline, choice.indicators) {
        // the baseline averaged at the signal's samples per revolution
        let b = an::tsa(
            bx,
            ba,
            &an::TsaOptions {
                samples_per_rev: Some(s),
                revolutions: None,
            },
        )
        .map_err(|e| {
            StudyError::argument(
                "baseline",
                "",
                format!("its TSA: {e}"),
                "give a baseline record of the same channel with a whole revolution or more",
            )
        })?;
        opt.baseline = Some(an::baseline(&[b.average.as_slice()], &opt)?);
        label = Some(format!("{} revolutions", b.revolutions));
    }
    let ind = if choice.indicators {
        Some(an::gear_indicators(&t.average, &opt)?)
    } else {
        None
    };
    Ok(((t, r, d, ind), baseline_label(label)))
}

/// What NA4 and NB4 are normalised by: the baseline record (its averaged length), else
/// the record's own variances.
fn baseline_label(averaged: Option<String>) -> String {
    match averaged {
        Some(a) => format!(
            "baseline record ({a}): NA4 and NB4 are normalised by its residual and envelope variances"
        ),
        None => "none: NA4 and NB4 are normalised by this record's own variances".into(),
    }
}

/// Root mean square (0 for no values).
pub(crate) fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        (v.iter().map(|a| a * a).sum::<f64>() / v.len() as f64).sqrt()
    }
}

/// Samples per revolution of the order analysis: the power of two at or above the mean
/// number of input samples per revolution (no loss of bandwidth), at least 4.
fn order_spr(angle: &[f64]) -> usize {
    let span = angle[angle.len() - 1] - angle[0];
    (((angle.len() - 1) as f64 / span).ceil().clamp(4.0, 1e7) as usize).next_power_of_two()
}

/// The order spectrum (every whole revolution) and the order map (frames of an eighth
/// of the revolutions, 1 to 64, half overlapping).
pub(crate) fn order(
    x: &[f64],
    fs: f64,
    angle: &[f64],
    window: an::Window,
    peaks: usize,
) -> Result<(OrderOut, an::OrderSpectrum, an::OrderMap), StudyError> {
    let spr = order_spr(angle);
    let spec = an::order_spectrum(x, angle, spr, window)?;
    let rpf = (spec.revolutions / 8).clamp(1, 64);
    let map = an::order_map(
        x,
        fs,
        angle,
        &an::OrderMapOptions {
            samples_per_rev: spr,
            revs_per_frame: rpf,
            hop_revs: (rpf / 2).max(1),
            window,
        },
    )?;
    let as_spectrum = an::Spectrum {
        f0_hz: 0.0,
        df_hz: spec.d_order,
        resolution_hz: spec.d_order,
        fs_hz: spr as f64,
        window,
        amplitude: spec.amplitude.clone(),
    };
    let p = an::find_peaks(
        &as_spectrum,
        &an::PeakOptions {
            max_peaks: peaks,
            ..Default::default()
        },
    );
    let out = OrderOut {
        samples_per_rev: spr,
        revolutions: spec.revolutions,
        d_order: spec.d_order,
        peaks: p
            .iter()
            .map(|p| OrderPeak {
                order: p.freq_hz,
                amplitude: p.amplitude,
            })
            .collect(),
        map_frames: map.n_frames(),
        map_revs_per_frame: rpf,
    };
    Ok((out, spec, map))
}

/// The real and power cepstra and the strongest local maxima of the real one above
/// [`MIN_QUEFRENCY_S`] (and 4 samples), up to half the record.
pub(crate) fn cepstrum(
    x: &[f64],
    fs: f64,
    peaks: usize,
) -> Result<(CepstrumOut, an::Cepstrum, an::Cepstrum), StudyError> {
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let xc: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let real = an::real_cepstrum(&xc, fs)?;
    let power = an::power_cepstrum(&xc, fs)?;
    let v = &real.values;
    let lo = ((MIN_QUEFRENCY_S * fs).ceil() as usize).max(4);
    let hi = v.len() / 2;
    let mut p: Vec<CepstrumPeak> = (lo.max(1)..hi.saturating_sub(1))
        .filter(|&i| v[i] > v[i - 1] && v[i] >= v[i + 1] && v[i] > 0.0)
        .map(|i| CepstrumPeak {
            quefrency_s: real.quefrency_s(i),
            frequency_hz: 1.0 / real.quefrency_s(i),
            value: v[i],
        })
        .collect();
    p.sort_by(|a, b| b.value.total_cmp(&a.value));
    p.truncate(peaks);
    let out = CepstrumOut {
        dq_s: real.dq_s,
        min_quefrency_s: lo as f64 / fs,
        peaks: p,
    };
    Ok((out, real, power))
}

/// The kurtogram on a common frequency grid: `3 * 2^L` cells over `[0, fs/2]` (every
/// level's band count divides it), each level's kurtosis repeated over the cells of its
/// bands; rows are the levels (0, 1, 1.585, 2, ...), columns the cell centres [Hz].
pub fn kurtogram_map(k: &an::Kurtogram) -> Map {
    let finest = k.levels.iter().map(|l| l.bands).max().unwrap_or(1);
    // 3 * 2^L is a multiple of every band count 2^k and 3 * 2^(k-1) of the tree
    let cells = if finest % 3 == 0 { finest } else { 3 * finest };
    let nyq = k.fs_hz / 2.0;
    let columns = (0..cells)
        .map(|c| (c as f64 + 0.5) * nyq / cells as f64)
        .collect();
    let mut values = Vec::with_capacity(k.levels.len() * cells);
    for l in &k.levels {
        for c in 0..cells {
            values.push(l.kurtosis[c * l.bands / cells]);
        }
    }
    Map {
        rows: k.levels.iter().map(|l| l.level).collect(),
        columns,
        values,
    }
}

/// The order map as rows of frames (mean speed [rpm]) over columns of orders.
pub fn order_map_grid(m: &an::OrderMap) -> Map {
    Map {
        rows: m.speed_hz.iter().map(|f| f * 60.0).collect(),
        columns: (0..m.n_orders).map(|k| k as f64 * m.d_order).collect(),
        values: m.amplitude.clone(),
    }
}
