//! The `sensors` figure: what each kind of sensor of a run reads (see [`sensors`]).

use super::*;

/// A sensor's recorded channel: its channel (name, unit, description) and samples at
/// their rate from their start, the output's or the sensor's acquisition group's.
pub(super) struct SensorTrace<'a> {
    kind: SensorKind,
    channel: &'a Channel,
    x: &'a [f64],
    fs: f64,
    start_s: f64,
}

impl SensorTrace<'_> {
    fn times(&self) -> Vec<f64> {
        (0..self.x.len())
            .map(|i| self.start_s + i as f64 / self.fs)
            .collect()
    }

    /// The samples less their mean (a spectrum's DC bin would set its dB axis).
    fn centred(&self) -> Vec<f64> {
        centred(self.x)
    }

    /// "acc_top (accelerometer at 90 deg, radial, hann window)".
    fn title(&self) -> String {
        format!("{} ({})", self.channel.name, self.channel.description)
    }
}

/// The sensors' channels of a run, those at the output rate first, then the groups';
/// channels of fewer than 4 samples are left out (nothing to draw).
pub(super) fn sensor_traces(rec: &Recording) -> Vec<SensorTrace<'_>> {
    let main = rec
        .channels
        .iter()
        .zip(&rec.data)
        .filter(|(c, _)| c.sensor().is_some())
        .map(|(c, d)| (c, d, rec.sample_rate_hz, rec.start_s));
    let groups = rec.groups.iter().flat_map(|g| {
        g.channels
            .iter()
            .zip(&g.data)
            .map(|(c, d)| (c, d, g.sample_rate_hz, g.start_s))
    });
    main.chain(groups)
        .filter(|(_, d, fs, _)| d.len() >= 4 && fs.is_finite() && *fs > 0.0)
        .filter_map(|(c, d, fs, start_s)| {
            Some(SensorTrace {
                kind: c.sensor_kind()?,
                channel: c,
                x: d,
                fs,
                start_s,
            })
        })
        .collect()
}

/// Fewest samples for a spectrum panel: below, the panel says the record is too short.
pub(super) const MIN_SPECTRUM_SAMPLES: usize = 64;

/// The lines a sensor fixed on the ring hears near the m-th mesh harmonic with equal
/// planets: the multiples q of N of the carrier frequency with |q - m z_r| < `reach`
/// (docs/sensors.md, "The lines a fixed sensor hears"), labelled `87f_c`, without
/// m f_m itself (labelled apart). z_r is f_m / f_c (a fixed ring).
pub(super) fn heard_lines(
    fm: f64,
    fc: f64,
    planets: usize,
    m: i32,
    reach: f64,
) -> Vec<(String, f64)> {
    let z_r = (fm / fc).round();
    if !(z_r.is_finite() && z_r > 0.0 && planets > 0) {
        return Vec::new();
    }
    let n = planets as f64;
    let centre = f64::from(m) * z_r;
    let lo = ((centre - reach) / n).ceil() as i64;
    let hi = ((centre + reach) / n).floor() as i64;
    (lo..=hi)
        .map(|j| j as f64 * n)
        .filter(|q| (q - centre).abs() < reach && *q != centre && *q > 0.0)
        .map(|q| (format!("{q}f_c"), q * fc))
        .collect()
}

/// Owned data of one row of `sensors.png` (the charts borrow from it).
pub(super) enum SensorPanel<'a> {
    Accelerometer {
        trace: &'a SensorTrace<'a>,
        t: Vec<f64>,
        x: Vec<f64>,
        spectrum: Option<Db>,
        envelope: Option<(Db, f64, String)>,
    },
    Encoder {
        trace: &'a SensorTrace<'a>,
        t: Vec<f64>,
        dev: Vec<f64>,
        smooth: Option<(Vec<f64>, f64)>,
        mean: f64,
        spectrum: Option<Db>,
    },
    Spectrum {
        trace: &'a SensorTrace<'a>,
        spectrum: Option<Db>,
    },
}

/// The band of an accelerometer's spectrum in `sensors.png`: that of `vibration_spectrum`.
pub(super) fn acc_fmax(files: &RunFiles, fs: f64) -> f64 {
    let fm = files.lines.0;
    if fm.is_finite() && fm > 0.0 {
        3.6 * fm
    } else {
        fs / 8.0
    }
}

/// The band of an encoder's spectrum: to 1.25 times f_m or the highest fault line.
pub(super) fn enc_fmax(files: &RunFiles, fs: f64) -> f64 {
    let f = files
        .fault_lines
        .iter()
        .map(|l| l.1)
        .fold(files.lines.0, f64::max);
    if f.is_finite() && f > 0.0 {
        1.25 * f
    } else {
        fs / 8.0
    }
}

/// The spectrum of `x` up to `fmax`, or none when the record is too short for one (the
/// panel says so) or the analysis refuses it.
pub(super) fn sensor_spectrum(p: &Path, fs: f64, x: &[f64], fmax: f64) -> Option<Db> {
    (x.len() >= MIN_SPECTRUM_SAMPLES)
        .then(|| db_spectrum(p, fs, x, fmax).ok())
        .flatten()
        .filter(|d| d.freqs.len() >= 2)
}

/// A chart that says why a panel is not drawn (the series: the record itself, so that the
/// axes have data).
pub(super) fn no_spectrum_chart<'a>(
    t: &'a [f64],
    x: &'a [f64],
    title: String,
    y_label: &str,
) -> Chart<'a> {
    let mut c = Chart::new(
        "time [s]",
        y_label,
        vec![Series::new("", t, x, Style::Line(1)).colour(TRACE)],
    );
    c.title = title;
    c.notes.push(format!(
        "{} samples: too short for a spectrum (at least {MIN_SPECTRUM_SAMPLES}); the record is shown",
        x.len()
    ));
    c
}

/// `sensors`: what the run's sensors read, one block of rows per kind of sensor present
/// (the first sensor of each kind; the others are named in a note):
///
/// - accelerometer: its spectrum over the band of `vibration_spectrum` with the mesh
///   harmonics, the carrier lines a fixed sensor hears (multiples of N f_c) and the fault
///   lines; zooms around f_m and 2 f_m with the multiples of N f_c found; one carrier
///   revolution of its waveform and, with faults, its envelope spectrum with the fault
///   lines as `envelope_spectrum` marks them;
/// - encoder: the IAS's deviation from its mean over one carrier revolution (with a moving
///   mean over a mesh period, which averages the counter's quantisation) and its spectrum
///   with the shaft's rotation, the mesh and the fault lines;
/// - current and voltage sensors: the spectrum of `current_spectrum`; torque transducer:
///   the spectrum with the mesh and fault lines.
///
/// `Ok(None)` without sensor channels.
pub(super) fn sensors(
    p: &Path,
    rec: &Recording,
    files: &RunFiles,
) -> Result<Option<plot::Layout>, RunnerError> {
    let traces = sensor_traces(rec);
    let mut kinds: Vec<SensorKind> = traces.iter().map(|t| t.kind).collect();
    kinds.sort();
    kinds.dedup();
    if kinds.is_empty() {
        return Ok(None);
    }
    let (fm, fc, fe) = files.lines;
    // The owned data of each row.
    let mut panels = Vec::new();
    for k in &kinds {
        let trace = traces
            .iter()
            .find(|t| t.kind == *k)
            .expect("a kind present");
        let others: Vec<&str> = traces
            .iter()
            .filter(|t| t.kind == *k && !std::ptr::eq(*t, trace))
            .map(|t| t.channel.name.as_str())
            .collect();
        let panel = sensor_panel(p, *k, trace, files);
        panels.push((panel, others));
    }
    // The times of the short panels' records (a spectrum too short to draw shows the
    // record instead), kept here for the charts to borrow.
    let short: Vec<(Vec<f64>, Vec<f64>)> = panels
        .iter()
        .map(|(pn, _)| match pn {
            SensorPanel::Spectrum { trace, .. } => (trace.times(), trace.x.to_vec()),
            _ => (Vec::new(), Vec::new()),
        })
        .collect();
    let mut rows: Vec<Vec<Chart>> = Vec::new();
    for ((panel, others), (st, sx)) in panels.iter().zip(&short) {
        let first = rows.len();
        match panel {
            SensorPanel::Accelerometer {
                trace,
                t,
                x,
                spectrum,
                envelope,
            } => accelerometer_rows(&mut rows, files, trace, t, x, spectrum, envelope),
            SensorPanel::Encoder {
                trace,
                t,
                dev,
                smooth,
                mean,
                spectrum,
            } => rows.push(encoder_row(files, trace, t, dev, smooth, *mean, spectrum)),
            SensorPanel::Spectrum { trace, spectrum } => {
                rows.push(vec![spectrum_sensor_chart(files, trace, spectrum, st, sx)])
            }
        }
        if !others.is_empty() {
            rows[first][0]
                .notes
                .push(format!("also recorded, not drawn: {}", others.join(", ")));
        }
    }
    let fig = plot::Figure {
        height: (300 * rows.len() as u32).max(400),
        ..plot::Figure::new(
            format!(
                "Sensors: f_m = {} Hz, f_c = {} Hz, f_e = {} Hz{}",
                sig(fm, 5),
                sig(fc, 3),
                sig(fe, 4),
                files
                    .fault_lines
                    .first()
                    .map(|(l, f)| format!(", {l} = {} Hz", sig(*f, 4)))
                    .unwrap_or_default()
            ),
            "",
            "",
        )
    };
    plot::chart_grid(p, &fig, &rows)
        .map(Some)
        .map_err(draw_err(p))
}

/// The owned data of the row of sensor kind `k`, drawn from its first sensor `trace`.
fn sensor_panel<'a>(
    p: &Path,
    k: SensorKind,
    trace: &'a SensorTrace<'a>,
    files: &RunFiles,
) -> SensorPanel<'a> {
    let k = &k;
    let (fm, _, _) = files.lines;
    let mesh_ok = fm.is_finite() && fm > 0.0;
    match k {
        SensorKind::Accelerometer => {
            let x = trace.centred();
            let spectrum = sensor_spectrum(p, trace.fs, &x, acc_fmax(files, trace.fs));
            let envelope = (!files.fault_lines.is_empty() && x.len() >= 1024)
                .then(|| envelope_db(p, trace.fs, &x, files.fault_lines).ok())
                .flatten()
                .filter(|(d, _, _)| d.freqs.len() >= 2);
            SensorPanel::Accelerometer {
                trace,
                t: trace.times(),
                x,
                spectrum,
                envelope,
            }
        }
        SensorKind::Encoder => {
            let dev = trace.centred();
            let mean = mean(trace.x);
            // A moving mean over one mesh period: the counter's quantisation and the
            // mesh ripple averaged out, a tooth fault's dip kept.
            let smooth = mesh_ok
                .then(|| (trace.fs / fm).round() as usize)
                .filter(|w| *w >= 2 && *w * 4 <= dev.len())
                .map(|w| (moving_mean(&dev, w), w as f64 / trace.fs));
            let spectrum = sensor_spectrum(p, trace.fs, &dev, enc_fmax(files, trace.fs));
            SensorPanel::Encoder {
                trace,
                t: trace.times(),
                dev,
                smooth,
                mean,
                spectrum,
            }
        }
        SensorKind::Current | SensorKind::Voltage | SensorKind::Torque => {
            let x = trace.centred();
            let fmax = if *k == SensorKind::Torque {
                acc_fmax(files, trace.fs)
            } else {
                current_fmax(files, trace.fs)
            };
            SensorPanel::Spectrum {
                trace,
                spectrum: sensor_spectrum(p, trace.fs, &x, fmax),
            }
        }
    }
}

/// The rows of an accelerometer: its spectrum with the mesh, heard and fault lines, the
/// zooms around f_m and 2 f_m, one carrier revolution of its waveform and, with faults,
/// its envelope spectrum.
fn accelerometer_rows<'a>(
    rows: &mut Vec<Vec<Chart<'a>>>,
    files: &RunFiles,
    trace: &SensorTrace,
    t: &'a [f64],
    x: &'a [f64],
    spectrum: &'a Option<Db>,
    envelope: &'a Option<(Db, f64, String)>,
) {
    let (_, fc, _) = files.lines;
    let carrier_ok = fc.is_finite() && fc > 0.0;
    let unit = trace.channel.unit;
    let y_label = format!("acceleration [{unit}]");
    match spectrum {
        Some(d) => accelerometer_spectrum_rows(rows, files, trace, d),
        None => rows.push(vec![no_spectrum_chart(t, x, trace.title(), &y_label)]),
    }
    // One carrier revolution of the waveform (the planets pass the sensor N
    // times), beside the envelope spectrum of a run with faults.
    let (t0, t1) = record_range(t);
    let len = if carrier_ok { 1.0 / fc } else { 0.1 };
    let (z0, z1) = zoom_window(t0, t1, len, files.events_s, files.steady);
    let mut w = Chart::new(
        "time [s]",
        y_label,
        vec![Series::new("", t, x, Style::Line(1)).colour(TRACE)],
    );
    w.title = format!(
        "{}: {} s to {} s{}",
        trace.channel.name,
        sig(z0, 4),
        sig(z1, 4),
        if carrier_ok && (z1 - z0 - len).abs() < 1e-9 {
            format!(" (one carrier revolution, 1/f_c = {} s)", sig(len, 3))
        } else {
            String::new()
        }
    );
    w.x_range = Some((z0, z1));
    if let Ok(i) = an::time_indices(x) {
        w.notes.push(format!(
            "record less its mean: RMS {} {unit}, peak {} {unit}, kurtosis {}",
            sig(i.rms, 4),
            sig(i.peak, 4),
            sig(i.kurtosis, 3),
        ));
    }
    let mut row = vec![w];
    if let Some((d, fmax, band)) = envelope {
        let (mut c, absent) = envelope_chart(d, unit, *fmax, files.fault_lines);
        c.title = format!("{}: envelope spectrum", trace.channel.name);
        // Notes that fit half the figure's width.
        c.notes = vec![
            short_spectrum_note(d, trace.x.len(), trace.fs),
            band.clone(),
        ];
        if !absent.is_empty() {
            c.notes
                .push(format!("dashed, hollow: absent: {}", absent.join(", ")));
        }
        row.push(c);
    }
    rows.push(row);
}

/// The rows of an accelerometer's spectrum `d`: the spectrum to 3.6 f_m with the mesh
/// harmonics, the heard lines nearest each and the fault lines; below it the zooms around
/// f_m and 2 f_m with the multiples of N f_c found.
fn accelerometer_spectrum_rows<'a>(
    rows: &mut Vec<Vec<Chart<'a>>>,
    files: &RunFiles,
    trace: &SensorTrace,
    d: &'a Db,
) {
    let (fm, fc, _) = files.lines;
    let mesh_ok = fm.is_finite() && fm > 0.0;
    let carrier_ok = fc.is_finite() && fc > 0.0;
    let unit = trace.channel.unit;
    let fmax = acc_fmax(files, trace.fs);
    // The mesh harmonics (a fixed sensor need not hear them: absent
    // ones are said), the heard line nearest each, the fault lines.
    let mut lines: Vec<(String, f64)> = Vec::new();
    let mut heard: Vec<(String, f64)> = Vec::new();
    if mesh_ok {
        for m in 1..=3 {
            lines.push((times_label(m, "f_m"), f64::from(m) * fm));
            if carrier_ok {
                heard.extend(heard_lines(
                    fm,
                    fc,
                    files.planets,
                    m,
                    0.5 * files.planets as f64,
                ));
            }
        }
    }
    lines.extend(files.fault_lines.iter().cloned());
    let hf: Vec<f64> = heard.iter().map(|h| h.1).collect();
    let lf: Vec<f64> = lines.iter().map(|h| h.1).collect();
    let (mut m, absent) = marks(d, &lines, &hf, 0.6, true);
    m.extend(marks(d, &heard, &lf, 0.6, false).0);
    let mut top = spectrum_chart(d, unit, fmax, m);
    top.title = format!("{}: spectrum, 0 to 3.6 f_m", trace.title());
    top.notes.push(MEDIAN_NOTE.into());
    top.notes.push(format!(
                    "marks: mesh harmonics{}, the multiple of N f_c nearest each where found (N = {} planets: the lines a fixed sensor hears)",
                    if files.fault_lines.is_empty() {
                        ""
                    } else {
                        ", fault lines"
                    },
                    files.planets,
                ));
    if !absent.is_empty() {
        top.notes.push(format!(
            "dashed, hollow: expected, absent: {}",
            absent.join(", ")
        ));
    }
    let mut zooms = Vec::new();
    if mesh_ok && carrier_ok {
        for h in [1, 2] {
            let centre = f64::from(h) * fm;
            let (lo, hi) = (centre - 6.5 * fc, centre + 6.5 * fc);
            if hi > d.freqs[d.freqs.len() - 1] {
                continue;
            }
            top.spans.push(Span {
                from: lo,
                to: hi,
                label: String::new(),
            });
            let own = vec![(times_label(h, "f_m"), centre)];
            let heard = heard_lines(fm, fc, files.planets, h, 6.5);
            let hf: Vec<f64> = heard.iter().map(|l| l.1).collect();
            let (mut m, _) = marks(d, &heard, &[centre], 0.3 * fc, false);
            m.extend(marks(d, &own, &hf, 0.3 * fc, true).0);
            zooms.push(zoom_chart(
                d,
                unit,
                (lo, hi),
                format!(
                    "zoom around {}: multiples of N f_c found",
                    times_label(h, "f_m")
                ),
                m,
            ));
        }
    }
    rows.push(vec![top]);
    if !zooms.is_empty() {
        rows.push(zooms);
    }
}

/// The row of an encoder: the IAS less its mean over a few fault periods (or one carrier
/// revolution), beside its spectrum with the shaft, mesh and fault lines.
fn encoder_row<'a>(
    files: &RunFiles,
    trace: &SensorTrace,
    t: &'a [f64],
    dev: &'a [f64],
    smooth: &'a Option<(Vec<f64>, f64)>,
    mean: f64,
    spectrum: &'a Option<Db>,
) -> Vec<Chart<'a>> {
    let mean = &mean;
    let (fm, fc, _) = files.lines;
    let mesh_ok = fm.is_finite() && fm > 0.0;
    let carrier_ok = fc.is_finite() && fc > 0.0;
    let unit = trace.channel.unit;
    let (t0, t1) = record_range(t);
    // A few fault periods of the first fault (its fundamental), else one
    // carrier revolution.
    let fault = files
        .fault_lines
        .first()
        .filter(|l| l.1.is_finite() && l.1 > 0.0);
    let (len, what) = match fault {
        Some((l, f)) => (4.0 / f, format!("4 periods of {l}")),
        None if carrier_ok => (1.0 / fc, "one carrier revolution".to_string()),
        None => (0.1, String::new()),
    };
    let (z0, z1) = zoom_window(t0, t1, len, files.events_s, files.steady);
    // The counter's readings jump by its tick, far more than a tooth fault's
    // dip: the moving mean over a mesh period is drawn (the readings' spread is
    // in the note), else the readings.
    let (y, drawn) = match smooth {
        Some((sm, w)) => (
            &sm[..],
            format!("moving mean over 1/f_m = {} ms", sig(w * 1e3, 3)),
        ),
        None => (dev, "the readings".to_string()),
    };
    let mut c = Chart::new(
        "time [s]",
        "IAS - mean [rpm]",
        vec![Series::new("", t, y, Style::Line(1)).colour(TRACE)],
    );
    c.title = format!(
        "{}: IAS less its mean, {}",
        trace.channel.name,
        if (z1 - z0 - len).abs() < 1e-9 {
            what
        } else {
            format!("{} s to {} s", sig(z0, 4), sig(z1, 4))
        }
    );
    c.x_range = Some((z0, z1));
    c.notes.push(trace.channel.description.clone());
    if let Ok(i) = an::time_indices(dev) {
        c.notes.push(format!(
            "mean {} rpm, readings' std {} rpm; drawn: {drawn}",
            sig(*mean, 8),
            sig(i.rms, 3),
        ));
    }
    let mut row = vec![c];
    match spectrum {
        Some(d) => {
            let fmax = enc_fmax(files, trace.fs);
            let mut lines = vec![("f_shaft".to_string(), mean.abs() / 60.0)];
            if mesh_ok {
                lines.push(("f_m".into(), fm));
            }
            lines.extend(files.fault_lines.iter().cloned());
            let (m, absent) = marks(d, &lines, &[], 0.6, true);
            let mut sc = spectrum_chart(d, unit, fmax, m);
            sc.title = format!("{}: IAS spectrum", trace.channel.name);
            sc.notes = vec![short_spectrum_note(d, dev.len(), trace.fs)];
            if !absent.is_empty() {
                sc.notes
                    .push(format!("dashed, hollow: absent: {}", absent.join(", ")));
            }
            row.push(sc);
        }
        None => {
            c_note_short(&mut row[0], dev.len());
        }
    }
    row
}

/// The chart of a current, voltage or torque sensor: its spectrum (the record when too
/// short for one).
fn spectrum_sensor_chart<'a>(
    files: &RunFiles,
    trace: &SensorTrace,
    spectrum: &'a Option<Db>,
    st: &'a [f64],
    sx: &'a [f64],
) -> Chart<'a> {
    let (fm, _, _) = files.lines;
    let mesh_ok = fm.is_finite() && fm > 0.0;
    let unit = trace.channel.unit;
    let c = match spectrum {
        Some(d) if trace.kind == SensorKind::Torque => {
            let fmax = acc_fmax(files, trace.fs);
            // The mesh harmonics in the band (the shaft carries the mesh
            // ripple) and the fault lines.
            let mut lines: Vec<(String, f64)> = Vec::new();
            if mesh_ok {
                lines.extend((1..=3).map(|m| (times_label(m, "f_m"), f64::from(m) * fm)));
            }
            lines.extend(files.fault_lines.iter().cloned());
            let (m, absent) = marks(d, &lines, &[], 0.6, true);
            let mut c = spectrum_chart(d, unit, fmax, m);
            c.notes.push(MEDIAN_NOTE.into());
            if !absent.is_empty() {
                c.notes.push(format!(
                    "dashed, hollow: expected, absent: {}",
                    absent.join(", ")
                ));
            }
            c
        }
        Some(d) => current_chart(d, files, unit, current_fmax(files, trace.fs)),
        None => no_spectrum_chart(
            st,
            sx,
            String::new(),
            &format!("{} [{unit}]", trace.channel.name),
        ),
    };
    let mut c = c;
    c.title = format!("{}: spectrum", trace.title());
    c
}

/// The window and resolution of a spectrum `d` of `n` samples at `fs` in a note that
/// fits half the figure's width.
pub(super) fn short_spectrum_note(d: &Db, n: usize, fs: f64) -> String {
    format!(
        "Hann window over {} s: resolution {} Hz",
        sig(n as f64 / fs, 4),
        sig(d.freqs[1] - d.freqs[0], 3)
    )
}

/// Say on a chart that its record of `n` samples is too short for a spectrum.
pub(super) fn c_note_short(c: &mut Chart, n: usize) {
    c.notes.push(format!(
        "{n} samples: too short for a spectrum (at least {MIN_SPECTRUM_SAMPLES})"
    ));
}

/// The centred moving mean of `x` over `w` samples (shorter windows at the two ends).
pub(super) fn moving_mean(x: &[f64], w: usize) -> Vec<f64> {
    let n = x.len();
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    for v in x {
        prefix.push(prefix[prefix.len() - 1] + v);
    }
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(w / 2);
            let b = (i + w - w / 2).min(n);
            (prefix[b] - prefix[a]) / (b - a) as f64
        })
        .collect()
}
