//! The computation of an analysis: the spectrum, peaks, envelope and STFT of the signal,
//! the condition-monitoring results, the memory check before any of it, and the expected
//! lines of the gear set (line tables and their matches).

use super::*;

/// [`analyze_signal`] with the file's speed scalar (name, rpm), if any.
pub(super) fn analyze_inner(
    sig: eio::Signal,
    opts: &AnalyzeOptions,
    file_rpm: Option<(String, f64)>,
) -> Result<Analysis, StudyError> {
    let fs = positive("fs_hz", sig.fs_hz, "Hz")?;
    let x = &sig.samples;
    check_options(opts, fs, x.len())?;
    let stft_opt = if opts.stft {
        let seg = match opts.segment {
            Some(s) => s,
            None => ((fs * 0.25).round().min(1e12) as usize)
                .next_power_of_two()
                .min(prev_pow2(x.len() / 4))
                .max(16),
        };
        Some(an::StftOptions::with_overlap(opts.window, seg, 0.75)?)
    } else {
        None
    };
    let zoom_points = |resolution_hz: f64| {
        opts.band_hz.map(|(lo, hi)| {
            (((hi - lo) / resolution_hz * 4.0).ceil() as usize + 1).clamp(64, 40_001)
        })
    };
    // the peak estimated before anything of the record's length is allocated
    check_memory(&memory::Request {
        n: x.len(),
        inputs: input_samples(opts),
        opts,
        zoom_points: zoom_points(fs / x.len().max(1) as f64),
        stft: stft_opt.map(|o| stft_size(x.len(), &o)),
        grid: (opts.tsa.is_some() || opts.order).then(|| memory::default_grid(x.len())),
    })?;
    let indices = an::time_indices(x)?;
    let full = an::amplitude_spectrum_with(
        x,
        fs,
        &an::SpectrumOptions {
            window: opts.window,
            n_fft: None,
            remove_mean: true,
        },
    )?;
    // the spectrum used for peaks and the figure: the zoom over the band, else the full one
    let spec = match opts.band_hz {
        Some((lo, hi)) => {
            let pts = zoom_points(full.resolution_hz).unwrap_or(64);
            let mean = indices.mean;
            let xc: Vec<f64> = x.iter().map(|v| v - mean).collect();
            an::zoom_spectrum(&xc, fs, opts.window, lo, hi, pts)?
        }
        None => full,
    };
    let peaks = an::find_peaks(
        &spec,
        &an::PeakOptions {
            max_peaks: opts.peaks,
            band_hz: opts.band_hz,
            ..Default::default()
        },
    );
    let kin = match &opts.kinematics {
        None => None,
        Some(k) => Some(kinematics(k, &sig, &spec)?),
    };
    let env = envelope(x, fs, opts)?;
    let stft = match stft_opt {
        Some(opt) => Some((an::stft(x, fs, &opt)?, opt)),
        None => None,
    };
    let summary = AnalyzeReport {
        file: String::new(),
        channel: sig.name.clone(),
        unit: sig.unit.clone(),
        channels: vec![sig.name.clone()],
        fs_hz: fs,
        samples: x.len(),
        duration_s: sig.duration_s(),
        window: opts.window,
        resolution_hz: spec.resolution_hz,
        band_hz: opts.band_hz,
        indices,
        peaks: peaks.iter().map(PeakOut::from).collect(),
        kinematics: kin,
        envelope_peaks: env
            .as_ref()
            .map(|(_, p)| p.iter().map(PeakOut::from).collect()),
        stft: stft.as_ref().map(|(s, o)| StftOut {
            segment_len: o.segment_len,
            hop: o.hop,
            frames: s.n_frames(),
            df_hz: s.df_hz,
        }),
        kurtogram: None,
        tsa: None,
        indicators: None,
        planetary_tsa: None,
        order: None,
        cepstrum: None,
        figures: Vec::new(),
    };
    let mut a = Analysis {
        summary,
        signal: sig,
        spectrum: spec,
        envelope: env.map(|e| e.0),
        stft: stft.map(|s| s.0),
        cm: CmData::default(),
    };
    condition_monitoring(&mut a, opts, file_rpm)?;
    Ok(a)
}

/// The options' checks that need the sampling rate `fs` [Hz] or the record's length `n`,
/// before anything is computed: the band, the number of peaks, the kinematics' speed,
/// supply and tolerance, the kurtogram's levels.
fn check_options(opts: &AnalyzeOptions, fs: f64, n: usize) -> Result<(), StudyError> {
    if let Some((lo, hi)) = opts.band_hz {
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
            return Err(StudyError::argument(
                "band_hz",
                format!("{lo}:{hi}"),
                "need 0 <= LO < HI, both finite",
                "give the band as LO:HI in Hz, e.g. 100:2000",
            ));
        }
        if hi > fs / 2.0 {
            return Err(StudyError::argument(
                "band_hz",
                format!("{lo}:{hi}"),
                format!(
                    "the upper edge {hi} Hz is above the Nyquist frequency {} Hz",
                    fs / 2.0
                ),
                format!(
                    "keep the band below {} Hz (half the sampling rate)",
                    fs / 2.0
                ),
            ));
        }
    }
    if opts.peaks > MAX_PEAKS {
        return Err(StudyError::argument(
            "peaks",
            opts.peaks,
            format!("at most {MAX_PEAKS} peaks"),
            "list fewer peaks, e.g. 10",
        ));
    }
    if let Some(k) = &opts.kinematics {
        positive("rpm", k.rpm, "rpm")?;
        if let Some(f) = k.supply_hz {
            positive("supply_hz", f, "Hz")?;
        }
        if let Some(t) = k.tolerance_hz {
            positive("tolerance_hz", t, "Hz")?;
        }
    }
    if opts.kurtogram {
        cm::check_levels(opts.kurtogram_levels, n)?;
    }
    Ok(())
}

/// The envelope spectrum of `x` at `fs` and its peaks, when `opts` asks for it.
fn envelope(
    x: &[f64],
    fs: f64,
    opts: &AnalyzeOptions,
) -> Result<Option<(an::Spectrum, Vec<an::Peak>)>, StudyError> {
    Ok(if opts.envelope {
        let s = an::envelope_spectrum(
            x,
            fs,
            &an::EnvelopeOptions {
                band: opts.band_hz,
                window: opts.window,
            },
        )?;
        let p = an::find_peaks(
            &s,
            &an::PeakOptions {
                max_peaks: opts.peaks,
                ..Default::default()
            },
        );
        Some((s, p))
    } else {
        None
    })
}

/// The kurtogram, TSA and indicators, order analysis and cepstrum of `a.signal`, as
/// `opts` asks, into `a`.
pub(super) fn condition_monitoring(
    a: &mut Analysis,
    opts: &AnalyzeOptions,
    file_rpm: Option<(String, f64)>,
) -> Result<(), StudyError> {
    let need_angle = opts.tsa.is_some() || opts.order;
    if !(opts.kurtogram || need_angle || opts.cepstrum) {
        return Ok(());
    }
    let x = &a.signal.samples;
    let fs = a.signal.fs_hz;
    // the shaft speed: the one given, else the kinematics' rpm, else the file's scalar
    let kin_rpm = opts.kinematics.as_ref().map(|k| k.rpm);
    let shaft = match &opts.shaft {
        Some(s) => Some(s.clone()),
        None => kin_rpm
            .or(file_rpm.as_ref().map(|f| f.1))
            .map(|rpm| ShaftSpeed::Constant { rpm }),
    };
    let constant_source = || match (&opts.shaft, kin_rpm, &file_rpm) {
        (Some(_), _, _) | (None, Some(_), _) => "rpm".to_string(),
        (None, None, Some((n, _))) => format!("file scalar {n}"),
        _ => String::new(),
    };
    let angle = match (&shaft, need_angle) {
        (Some(s), true) => {
            let (ang, source, pulses) = cm::shaft_angle(s, x.len(), fs)?;
            Some((ang, source, pulses))
        }
        (None, true) => {
            return Err(StudyError::argument(
                if opts.order { "order" } else { "tsa" },
                "",
                "needs the shaft speed",
                "give a tachometer channel (--tacho), a speed channel (--speed-channel) or a constant speed (--rpm)",
            ));
        }
        _ => None,
    };
    // the baseline record and its own shaft angle (the indicators only)
    let base = baseline(opts, &shaft, fs)?;
    let base = base.as_ref().map(|(x, a)| (*x, a.as_slice()));
    // the angle grid of the TSA and the order analysis, checked before it is allocated
    if let Some((ang, source, _)) = &angle {
        check_grid(a, opts, ang, source)?;
    }
    if opts.kurtogram {
        let bearing = opts.bearing.clone().or_else(|| {
            opts.kinematics
                .as_ref()
                .and_then(|k| k.bearing)
                .map(|geometry| BearingOptions {
                    name: "sun bearing".into(),
                    geometry,
                })
        });
        // the bearing's speed: a constant one, or the mean of the measured track
        let speed = match (&shaft, &angle) {
            (Some(ShaftSpeed::Constant { rpm }), _) => Some((*rpm, constant_source())),
            (_, Some((ang, source, _))) => Some((cm::mean_rpm(ang, fs), source.clone())),
            (Some(s), None) => {
                let (ang, source, _) = cm::shaft_angle(s, x.len(), fs)?;
                Some((cm::mean_rpm(&ang, fs), source))
            }
            (None, None) => None,
        };
        let b = match (&bearing, speed) {
            (Some(b), Some((rpm, src))) => Some((b, rpm, src)),
            _ => None,
        };
        let (out, k, env) =
            cm::kurtogram(x, fs, opts.kurtogram_levels, opts.window, opts.peaks, b)?;
        a.summary.kurtogram = Some(out);
        a.cm.kurtogram = Some(k);
        a.cm.kurtogram_envelope = Some(env);
    }
    if let (
        Some(TsaChoice {
            planetary: Some(p),
            indicators,
            ..
        }),
        Some((ang, source, _)),
    ) = (&opts.tsa, &angle)
    {
        let (mut out, w) = cm::planetary_tsa(x, ang, p, *indicators, base)?;
        out.source = match (&opts.shaft, source.as_str()) {
            (None, _) => constant_source(),
            (_, s) => s.to_string(),
        };
        out.mean_carrier_rpm = p.teeth.carrier_speed(cm::mean_rpm(ang, fs));
        a.summary.planetary_tsa = Some(out);
        a.cm.planetary_tsa = Some(w);
    } else if let (Some(choice), Some((ang, source, pulses))) = (&opts.tsa, &angle) {
        let ((t, r, d, ind), baseline) = cm::tsa(x, ang, choice, base)?;
        a.summary.tsa = Some(TsaOut {
            source: match (&opts.shaft, source.as_str()) {
                (None, _) => constant_source(),
                (_, s) => s.to_string(),
            },
            pulses: *pulses,
            mean_rpm: cm::mean_rpm(ang, fs),
            teeth: choice.teeth,
            revolutions: t.revolutions,
            samples_per_rev: t.samples_per_rev,
            rms_average: cm::rms(&t.average),
            rms_residual: cm::rms(&r),
            rms_difference: cm::rms(&d),
        });
        a.summary.indicators = ind.map(|values| IndicatorsOut { values, baseline });
        a.cm.tsa = Some((t, r, d));
    }
    if let (true, Some((ang, _, _))) = (opts.order, &angle) {
        let (out, spec, map) = cm::order(x, fs, ang, opts.window, opts.peaks)?;
        a.summary.order = Some(out);
        a.cm.order = Some(spec);
        a.cm.order_map = Some(map);
    }
    if opts.cepstrum {
        let (out, real, power) = cm::cepstrum(x, fs, opts.peaks)?;
        a.summary.cepstrum = Some(out);
        a.cm.cepstrum = Some((real, power));
    }
    Ok(())
}

/// A baseline record and its shaft angle [rev].
type Baseline<'o> = (&'o [f64], Vec<f64>);

/// The baseline record of the indicators and its own shaft angle [rev] (the indicators
/// only), its shaft speed its own or the signal's constant `shaft` speed.
fn baseline<'o>(
    opts: &'o AnalyzeOptions,
    shaft: &Option<ShaftSpeed>,
    fs: f64,
) -> Result<Option<Baseline<'o>>, StudyError> {
    let indicators = opts.tsa.as_ref().is_some_and(|t| t.indicators);
    Ok(match (&opts.baseline, indicators) {
        (Some(BaselineSource::File(p)), true) => {
            return Err(StudyError::argument(
                "baseline",
                p.display(),
                "a baseline file needs the signal read from a file too",
                "analyse a file (analyze_file), or give the baseline's samples",
            ));
        }
        (Some(BaselineSource::Samples { samples, shaft: bs }), true) => {
            let bshaft = match (bs, &shaft) {
                (Some(b), _) => b.clone(),
                (None, Some(ShaftSpeed::Constant { rpm })) => ShaftSpeed::Constant { rpm: *rpm },
                (None, _) => {
                    return Err(StudyError::argument(
                        "baseline",
                        format!("{} samples", samples.len()),
                        "needs its own shaft speed: the signal's tachometer or speed samples do not apply to another record",
                        "give the baseline's speed or tachometer samples, or a constant speed (rpm)",
                    ));
                }
            };
            let (ang, _, _) = cm::shaft_angle(&bshaft, samples.len(), fs)?;
            Some((samples.as_slice(), ang))
        }
        _ => None,
    })
}

/// The angle grid of the TSA and the order analysis of `a` on the shaft angle `ang` from
/// `source`, checked (with the memory estimate) before it is allocated.
fn check_grid(
    a: &Analysis,
    opts: &AnalyzeOptions,
    ang: &[f64],
    source: &str,
) -> Result<(), StudyError> {
    let option = match source {
        "tacho" => "tacho",
        "speed" => "speed",
        _ => "rpm",
    };
    let grid = cm::angle_grid(ang, a.signal.fs_hz, opts.tsa.as_ref(), opts.order, option)?;
    check_memory(&memory::Request {
        n: a.signal.samples.len(),
        inputs: input_samples(opts),
        opts,
        zoom_points: a.summary.band_hz.map(|_| a.spectrum.len()),
        stft: a.stft.as_ref().map(|s| (s.n_frames(), s.n_bins)),
        grid: Some(grid),
    })?;
    Ok(())
}

/// Samples the analysis holds besides the record: a shaft speed or tachometer record,
/// a baseline record and its own.
pub(super) fn input_samples(opts: &AnalyzeOptions) -> usize {
    let shaft = |s: &Option<ShaftSpeed>| match s {
        Some(ShaftSpeed::Tacho { samples, .. }) => samples.len(),
        Some(ShaftSpeed::Speed { rpm }) => rpm.len(),
        _ => 0,
    };
    let baseline = match &opts.baseline {
        Some(BaselineSource::Samples { samples, shaft: s }) => samples.len() + shaft(s),
        _ => 0,
    };
    shaft(&opts.shaft) + baseline
}

/// Frames and lines per frame of the STFT of `n` samples (none when the record is
/// shorter than a frame, which the STFT refuses).
pub(super) fn stft_size(n: usize, o: &an::StftOptions) -> (usize, usize) {
    if o.hop == 0 || n < o.segment_len {
        return (0, 0);
    }
    ((n - o.segment_len) / o.hop + 1, o.segment_len / 2 + 1)
}

/// The estimated peak of `r` within the memory limit, or the error naming both.
pub(super) fn check_memory(r: &memory::Request) -> Result<(), StudyError> {
    let (bytes, stage) = memory::peak_bytes(r);
    eio::check_peak(
        &format!("the analysis of {} samples (at {stage})", r.n),
        bytes,
    )?;
    Ok(())
}

pub(super) fn prev_pow2(n: usize) -> usize {
    if n == 0 {
        0
    } else {
        1 << (usize::BITS - 1 - n.leading_zeros())
    }
}

/// `k sym` (`sym` for k = 1).
pub(super) fn term(k: u32, sym: &str) -> String {
    if k == 1 {
        sym.to_string()
    } else {
        format!("{k} {sym}")
    }
}

/// The expected lines of a signal of `kind` at the operating point `t`: each frequency
/// once (lines that coincide share a row, their names joined by ` = `), lowest first.
/// Differences are written the way round that is positive (`f_m - f_e` when `f_m > f_e`).
pub(crate) fn line_table(t: &an::FrequencyTable, kind: SignalKind) -> Vec<an::ExpectedLine> {
    use an::LineKind as K;
    let mut v: Vec<an::ExpectedLine> = Vec::new();
    let mut push = |name: String, f: f64, kind: K| {
        if f.is_finite() && f > 1e-9 {
            v.push(an::ExpectedLine {
                name,
                freq_hz: f,
                kind,
            });
        }
    };
    // a sum and the positive difference of a carrier `a` and an offset `b`
    let pair =
        |a: (String, f64), b: (String, f64), kind: K, push: &mut dyn FnMut(String, f64, K)| {
            push(format!("{} + {}", a.0, b.0), a.1 + b.1, kind);
            if a.1 >= b.1 {
                push(format!("{} - {}", a.0, b.0), a.1 - b.1, kind);
            } else {
                push(format!("{} - {}", b.0, a.0), b.1 - a.1, kind);
            }
        };
    let faults = [
        ("f_sun,fault", t.sun_fault_hz),
        ("f_planet,fault", t.planet_fault_hz),
        ("f_ring,fault", t.ring_fault_hz),
    ];
    match kind {
        SignalKind::Current => {
            if let Some(fe) = t.supply_hz {
                for k in 1..=SUPPLY_HARMONICS {
                    push(term(k, "f_e"), k as f64 * fe, K::Supply);
                }
                let e = ("f_e".to_string(), fe);
                for k in 1..=SIDEBAND_ORDERS {
                    let r = (term(k, "f_sun"), k as f64 * t.sun_hz);
                    pair(e.clone(), r, K::CurrentSideband, &mut push);
                }
                for n in 1..=MESH_HARMONICS {
                    let m = (term(n, "f_m"), n as f64 * t.mesh_hz);
                    pair(e.clone(), m, K::CurrentSideband, &mut push);
                }
                for (name, f) in faults {
                    for k in 1..=SIDEBAND_ORDERS {
                        pair(
                            e.clone(),
                            (term(k, name), k as f64 * f),
                            K::CurrentSideband,
                            &mut push,
                        );
                    }
                }
            }
        }
        SignalKind::Vibration => {
            push("f_sun".into(), t.sun_hz, K::Rotation);
            push("f_carrier".into(), t.carrier_hz, K::Rotation);
            push(
                "f_planet,rel".into(),
                t.planet_relative_hz.abs(),
                K::Rotation,
            );
            push("f_planet_pass".into(), t.planet_pass_hz, K::Rotation);
            for n in 1..=MESH_HARMONICS {
                let m = (term(n, "f_m"), n as f64 * t.mesh_hz);
                push(m.0.clone(), m.1, K::Mesh);
                for k in 1..=SIDEBAND_ORDERS {
                    let c = (term(k, "f_c"), k as f64 * t.carrier_hz);
                    pair(m.clone(), c, K::VibrationSideband, &mut push);
                }
            }
            for (name, f) in faults {
                push(name.into(), f, K::Fault);
            }
            push("2 f_planet,fault".into(), t.planet_fault_both_hz, K::Fault);
            // A local tooth fault modulates the mesh once per its own period: n f_m +- f_fault.
            for n in 1..=MESH_HARMONICS {
                let m = (term(n, "f_m"), n as f64 * t.mesh_hz);
                for (name, f) in faults {
                    pair(
                        m.clone(),
                        (name.to_string(), f),
                        K::VibrationSideband,
                        &mut push,
                    );
                }
            }
        }
    }
    v.sort_by(|a, b| a.freq_hz.total_cmp(&b.freq_hz));
    let mut out: Vec<an::ExpectedLine> = Vec::with_capacity(v.len());
    for l in v {
        match out.last_mut() {
            Some(p) if (l.freq_hz - p.freq_hz).abs() <= 1e-9 * l.freq_hz.max(1.0) => {
                if !p.name.split(" = ").any(|n| n == l.name) {
                    p.name = format!("{} = {}", p.name, l.name);
                }
            }
            _ => out.push(l),
        }
    }
    out
}

pub(super) fn kinematics(
    k: &KinematicsOptions,
    sig: &eio::Signal,
    spec: &an::Spectrum,
) -> Result<Kinematics, StudyError> {
    let sun_hz = k.rpm / 60.0;
    let supply = match (k.supply_hz, k.slip) {
        (Some(f), _) => Some(f),
        (None, Some(s)) => Some(an::supply_from_slip(sun_hz, k.pole_pairs, s)?),
        (None, None) => None,
    };
    let table = an::frequency_table(k.teeth, sun_hz, supply)?;
    let kind = k
        .signal_kind
        .unwrap_or_else(|| SignalKind::of(&sig.name, &sig.unit));
    let lines = line_table(&table, kind);
    let tol = k
        .tolerance_hz
        .unwrap_or(TOLERANCE_BINS * spec.resolution_hz);
    let f_hi = lines.iter().map(|l| l.freq_hz).fold(0.0, f64::max) + tol;
    let many = an::find_peaks(
        spec,
        &an::PeakOptions {
            max_peaks: 2000,
            band_hz: Some((spec.f0_hz + 0.5 * spec.df_hz, f_hi)),
            ..Default::default()
        },
    );
    let lo = spec.f0_hz;
    let hi = spec.freq_hz(spec.len().saturating_sub(1));
    let lines: Vec<an::ExpectedLine> = lines
        .into_iter()
        .filter(|l| l.freq_hz >= lo && l.freq_hz <= hi)
        .collect();
    let matches = an::match_lines(&lines, &many, tol, 1.0);
    let note = if kind == SignalKind::Current && supply.is_none() {
        "a current's lines are sidebands of the supply frequency: give it (supply or slip)"
            .to_string()
    } else {
        String::new()
    };
    Ok(Kinematics {
        rpm: k.rpm,
        table,
        bearing: k
            .bearing
            .map(|g| an::bearing_frequencies(&g, sun_hz))
            .transpose()?
            .map(|f| BearingLines {
                cage_hz: f.ftf_hz,
                outer_race_hz: f.bpfo_hz,
                inner_race_hz: f.bpfi_hz,
            }),
        signal_kind: kind,
        tolerance_hz: tol,
        found: matches.iter().filter(|m| m.found).count(),
        expected: matches.len(),
        matches,
        note,
    })
}
