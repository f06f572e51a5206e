//! The spectra of a run: the dB spectrum of a channel, its found and absent line marks,
//! the current, envelope and vibration spectrum figures and their zooms.

use super::*;

/// An expected line, and whether the spectrum has it: the strongest bin within
/// `tol_hz` (at least two bins) of `f`, found when it stands 10 dB above the median of
/// its neighbourhood (`±30` bins without the ±4 of the line) and above
/// `median_all + 10 dB`, and no line of `others` is nearer to it (a peak between two
/// expected lines belongs to the nearer one).
pub(crate) fn find_line(
    freqs: &[f64],
    db: &[f64],
    f: f64,
    tol_hz: f64,
    median_all: f64,
    others: &[f64],
) -> Option<(f64, f64)> {
    if !(f.is_finite() && f >= 0.0) || freqs.len() < 2 {
        return None;
    }
    let df = freqs[1] - freqs[0];
    let k = (f / df).round() as isize;
    let r = ((tol_hz / df).ceil() as isize).max(2);
    let n = db.len() as isize;
    let (a, b) = ((k - r).max(0), (k + r).min(n - 1));
    if a > b {
        return None;
    }
    let kp = (a..=b).max_by(|&i, &j| db[i as usize].total_cmp(&db[j as usize]))?;
    let peak = db[kp as usize];
    let mut around: Vec<f64> = ((kp - 30).max(0)..=(kp + 30).min(n - 1))
        .filter(|i| (i - kp).abs() > 4)
        .map(|i| db[i as usize])
        .collect();
    let local = median(&mut around);
    let fp = freqs[kp as usize];
    let nearest = others.iter().all(|o| (o - fp).abs() >= (f - fp).abs());
    (nearest && peak >= local + 10.0 && peak >= median_all + 10.0).then_some((fp, peak))
}

pub(super) fn median(v: &mut Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A spectrum up to `fmax_hz`: frequencies, dB values, the median level.
pub(super) struct Db {
    pub(super) freqs: Vec<f64>,
    pub(super) db: Vec<f64>,
    pub(super) median: f64,
    pub(super) note: String,
}

pub(super) fn db_spectrum(p: &Path, fs: f64, x: &[f64], fmax_hz: f64) -> Result<Db, RunnerError> {
    let spec = an::amplitude_spectrum(x, fs, an::Window::Hann).map_err(draw_err(p))?;
    let n = spec
        .index_of(fmax_hz.min(fs / 2.0))
        .map_or(spec.len(), |i| i + 1);
    let db: Vec<f64> = spec.amplitude_db(1.0)[..n].to_vec();
    let freqs: Vec<f64> = spec.frequencies_hz()[..n].to_vec();
    let median = median(&mut db.clone());
    let df = if freqs.len() > 1 {
        freqs[1] - freqs[0]
    } else {
        f64::NAN
    };
    let note = format!(
        "Hann window over the whole record ({} s, {} samples): resolution {} Hz, noise bandwidth {} Hz",
        sig(x.len() as f64 / fs, 4),
        x.len(),
        sig(df, 3),
        sig(df * an::Window::Hann.enbw_bins(), 3)
    );
    Ok(Db {
        freqs,
        db,
        median,
        note,
    })
}

/// Marks of `lines` (label, frequency): found or absent (absent ones only when
/// `absent_too`); the absent labels. A peak nearer to another line of `lines` or of
/// `others` [Hz] than to its own is not its own.
pub(super) fn marks(
    d: &Db,
    lines: &[(String, f64)],
    others: &[f64],
    tol_hz: f64,
    absent_too: bool,
) -> (Vec<Mark>, Vec<String>) {
    let mut out = Vec::new();
    let mut absent = Vec::new();
    for (label, f) in lines {
        let rest: Vec<f64> = lines
            .iter()
            .map(|l| l.1)
            .filter(|g| g != f)
            .chain(others.iter().copied())
            .collect();
        match find_line(&d.freqs, &d.db, *f, tol_hz, d.median, &rest) {
            Some((_, y)) => out.push(Mark {
                x: *f,
                label: label.clone(),
                kind: MarkKind::Found { y },
            }),
            None => {
                if absent_too {
                    out.push(Mark {
                        x: *f,
                        label: label.clone(),
                        kind: MarkKind::Absent,
                    });
                    absent.push(label.clone());
                }
            }
        }
    }
    (out, absent)
}

/// A dB spectrum up to `fmax` [Hz] with its `marks`, the median level and the
/// spectrum's note (resolution, window).
pub(super) fn spectrum_chart<'a>(d: &'a Db, unit: &str, fmax: f64, marks: Vec<Mark>) -> Chart<'a> {
    let mut c = Chart::new(
        "frequency [Hz]",
        db_label(unit),
        vec![Series::new("", &d.freqs, &d.db, Style::Line(1)).colour(TRACE)],
    );
    c.x_range = Some((0.0, d.freqs[d.freqs.len() - 1]));
    c.y_range = Some(db_range(d, 0.0, fmax));
    c.marks = marks;
    c.levels.push(median_level(d));
    c.notes.push(d.note.clone());
    c
}

/// The dB axis: 15 dB under the median level to 5 dB over the top.
pub(super) fn db_range(d: &Db, lo_hz: f64, hi_hz: f64) -> (f64, f64) {
    let top = d
        .freqs
        .iter()
        .zip(&d.db)
        .filter(|(f, _)| **f >= lo_hz && **f <= hi_hz)
        .map(|(_, v)| *v)
        .fold(f64::NEG_INFINITY, f64::max);
    let bottom = d.median - 15.0;
    if top.is_finite() && bottom.is_finite() && top > bottom {
        (bottom, top + 5.0)
    } else {
        (-120.0, 0.0)
    }
}

/// The median level of a spectrum, drawn dashed and labelled; what it is goes in a note
/// ([`MEDIAN_NOTE`]).
pub(super) fn median_level(d: &Db) -> plot::Level {
    plot::Level {
        y: d.median,
        label: format!("median {} dB", sig(d.median, 3)),
    }
}

/// What the median level of a simulated spectrum is.
pub(super) const MEDIAN_NOTE: &str = "dashed grey: median level (window leakage and numerical noise of the simulation, not a measured floor); the axis ends 15 dB below it";

/// `k f`, written `f_e`, `2f_e`.
pub(super) fn times_label(k: i32, name: &str) -> String {
    if k == 1 {
        name.to_string()
    } else {
        format!("{k}{name}")
    }
}

/// The motor current's sidebands of the run's fault frequencies, |f_e -+ f_fault| (the
/// fundamentals of `fault_lines`, whose harmonics carry a number in front).
pub(super) fn fault_sidebands(fault_lines: &[(String, f64)], fe: f64) -> Vec<(String, f64)> {
    if !(fe.is_finite() && fe > 0.0) {
        return Vec::new();
    }
    fault_lines
        .iter()
        .filter(|(l, _)| !l.starts_with(|c: char| c.is_ascii_digit()))
        .flat_map(|(l, f)| {
            [
                (format!("|f_e-{l}|"), (fe - f).abs()),
                (format!("f_e+{l}"), fe + f),
            ]
        })
        .collect()
}

/// The band of a current spectrum: to 1.2 (f_e + 2 f_m), else an eighth of `fs`.
pub(super) fn current_fmax(files: &RunFiles, fs: f64) -> f64 {
    let (fm, _, fe) = files.lines;
    if fe.is_finite() && fm.is_finite() {
        (fe + 2.0 * fm) * 1.2
    } else {
        fs / 8.0
    }
}

/// The chart of a current spectrum `d` up to `fmax`: the harmonics of f_e found, the mesh
/// and fault sidebands of f_e found or absent (named in a note).
pub(super) fn current_chart<'a>(d: &'a Db, files: &RunFiles, unit: &str, fmax: f64) -> Chart<'a> {
    let (fm, _, fe) = files.lines;
    let mut harmonics = Vec::new();
    if fe.is_finite() && fe > 0.0 {
        let mut k = 1;
        while f64::from(k) * fe < fmax {
            harmonics.push((times_label(k, "f_e"), f64::from(k) * fe));
            k += 1;
        }
    }
    let sidebands: Vec<(String, f64)> = [
        ("f_e-f_m", fe - fm),
        ("f_e+f_m", fe + fm),
        ("|f_e-2f_m|", (fe - 2.0 * fm).abs()),
        ("f_e+2f_m", fe + 2.0 * fm),
    ]
    .into_iter()
    .map(|(l, f)| (l.to_string(), f.abs()))
    .chain(fault_sidebands(files.fault_lines, fe))
    .collect();
    let tol = 1.0;
    let hf: Vec<f64> = harmonics.iter().map(|h| h.1).collect();
    let sf: Vec<f64> = sidebands.iter().map(|h| h.1).collect();
    let (mut m, _) = marks(d, &harmonics, &sf, tol, false);
    let (ms, absent) = marks(d, &sidebands, &hf, tol, true);
    m.extend(ms);
    let mut c = spectrum_chart(d, unit, fmax, m);
    c.notes.push(MEDIAN_NOTE.into());
    c.notes.push(format!(
        "solid, filled: line found (10 dB over its neighbourhood); dashed, hollow: expected, absent{}",
        if absent.is_empty() {
            String::new()
        } else {
            format!(": {}", absent.join(", "))
        }
    ));
    c
}

pub(super) fn current_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    files: &RunFiles,
    title: &str,
    unit: &str,
) -> Result<plot::Layout, RunnerError> {
    let (fm, _, fe) = files.lines;
    let fmax = current_fmax(files, rec.sample_rate_hz);
    let d = db_spectrum(p, rec.sample_rate_hz, x, fmax)?;
    let c = current_chart(&d, files, unit, fmax);
    let fig = plot::Figure {
        height: 660,
        ..plot::Figure::new(
            format!("{title}: f_e = {} Hz, f_m = {} Hz", sig(fe, 4), sig(fm, 4)),
            "",
            "",
        )
    };
    plot::chart_grid(p, &fig, &[vec![c]]).map_err(draw_err(p))
}

/// The envelope spectrum of `x` (sampled at `fs`) in the band the fast kurtogram picks
/// (Antoni 2007), up to 1.25 times the highest of `fault_lines`; that frequency; the band
/// in a short note (for a chart of half the figure's width).
/// `x` less its mean.
pub(super) fn centred(x: &[f64]) -> Vec<f64> {
    let m = mean(x);
    x.iter().map(|v| v - m).collect()
}

pub(super) fn envelope_db(
    p: &Path,
    fs: f64,
    x: &[f64],
    fault_lines: &[(String, f64)],
) -> Result<(Db, f64, String), RunnerError> {
    let centred = centred(x);
    let fmax = fault_lines.iter().map(|l| l.1).fold(0.0, f64::max) * 1.25;
    // Bands at least 2 fmax wide, so that the envelope keeps every marked line: level k
    // has bands of fs / 2^(k+1).
    let widest = (fs / (4.0 * fmax)).log2().floor().max(1.0) as usize;
    let levels = widest.min(an::max_kurtogram_level(centred.len())).max(1);
    let k = an::fast_kurtogram(
        &centred,
        fs,
        &an::KurtogramOptions {
            levels: Some(levels),
        },
    )
    .map_err(draw_err(p))?;
    let spec =
        an::kurtogram_envelope_spectrum(&centred, fs, &k, an::Window::Hann).map_err(draw_err(p))?;
    let n = spec
        .index_of(fmax.min(fs / 2.0))
        .map_or(spec.len(), |i| i + 1);
    let db: Vec<f64> = spec.amplitude_db(1.0)[..n].to_vec();
    let freqs: Vec<f64> = spec.frequencies_hz()[..n].to_vec();
    let d = Db {
        median: median(&mut db.clone()),
        note: format!(
            "band of largest spectral kurtosis (fast kurtogram, bands of at least 2.5 times the highest mark): {} to {} Hz (level {}, kurtosis {})",
            sig(k.best.lo_hz, 4),
            sig(k.best.hi_hz, 4),
            sig(k.best.level, 2),
            sig(k.best.kurtosis, 3)
        ),
        freqs,
        db,
    };
    let short = format!(
        "band of largest spectral kurtosis: {} to {} Hz (kurtosis {})",
        sig(k.best.lo_hz, 4),
        sig(k.best.hi_hz, 4),
        sig(k.best.kurtosis, 3)
    );
    Ok((d, fmax, short))
}

/// The chart of an envelope spectrum `d` up to `fmax` with the `fault_lines` marked,
/// found or absent; the absent ones' labels.
pub(super) fn envelope_chart<'a>(
    d: &'a Db,
    unit: &str,
    fmax: f64,
    fault_lines: &[(String, f64)],
) -> (Chart<'a>, Vec<String>) {
    let (m, absent) = marks(d, fault_lines, &[], 0.6, true);
    let mut c = spectrum_chart(d, unit, fmax, m);
    c.notes.push(format!(
        "marks: the fault frequencies of the run's faults and their harmonics{}",
        if absent.is_empty() {
            String::new()
        } else {
            format!("; dashed, hollow: absent: {}", absent.join(", "))
        }
    ));
    (c, absent)
}

/// `envelope_spectrum`: the envelope spectrum of the ring vibration in the band the fast
/// kurtogram picks, with the fault lines of the run's faults marked: where a damaged
/// tooth or a bearing defect shows.
pub(super) fn envelope_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    fault_lines: &[(String, f64)],
) -> Result<plot::Layout, RunnerError> {
    let (d, fmax, _) = envelope_db(p, rec.sample_rate_hz, x, fault_lines)?;
    let (c, _) = envelope_chart(&d, "m/s^2", fmax, fault_lines);
    let fig = plot::Figure {
        height: 660,
        ..plot::Figure::new(
            "Envelope spectrum of the ring vibration, fixed-frame Y",
            "",
            "",
        )
    };
    plot::chart_grid(p, &fig, &[vec![c]]).map_err(draw_err(p))
}

pub(super) fn vibration_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    files: &RunFiles,
    title: &str,
    unit: &str,
) -> Result<plot::Layout, RunnerError> {
    let (fm, fc, _) = files.lines;
    let ok = fm.is_finite() && fm > 0.0;
    let fmax = if ok {
        3.6 * fm
    } else {
        rec.sample_rate_hz / 8.0
    };
    let d = db_spectrum(p, rec.sample_rate_hz, &centred(x), fmax)?;
    let lines: Vec<(String, f64)> = if ok {
        vec![
            ("f_m-f_c".into(), fm - fc),
            ("f_m".into(), fm),
            ("2f_m".into(), 2.0 * fm),
            ("3f_m".into(), 3.0 * fm),
        ]
    } else {
        Vec::new()
    };
    let tol = 0.6;
    let (m, absent) = marks(&d, &lines, &[], tol, true);
    let mut top = spectrum_chart(&d, unit, fmax, m);
    top.title = "0 to 3.6 f_m".into();
    top.notes.push(MEDIAN_NOTE.into());
    if !absent.is_empty() {
        top.notes.push(format!(
            "dashed, hollow: expected, absent: {}",
            absent.join(", ")
        ));
    }
    let mut rows = vec![vec![top]];
    if ok && fc.is_finite() && fc > 0.0 {
        let mut zooms = Vec::new();
        for h in [1, 2] {
            let centre = f64::from(h) * fm;
            let (lo, hi) = (centre - 6.5 * fc, centre + 6.5 * fc);
            rows[0][0].spans.push(Span {
                from: lo,
                to: hi,
                label: String::new(),
            });
            let lines: Vec<(String, f64)> = (-6..=6)
                .map(|k: i32| {
                    let l = match k {
                        0 => times_label(h, "f_m"),
                        1 => "+f_c".into(),
                        -1 => "-f_c".into(),
                        k if k > 0 => format!("+{k}f_c"),
                        k => format!("{k}f_c"),
                    };
                    (l, centre + f64::from(k) * fc)
                })
                .collect();
            let (m, _) = marks(&d, &lines, &[], 0.3 * fc, false);
            zooms.push(zoom_chart(
                &d,
                unit,
                (lo, hi),
                format!(
                    "zoom around {}: found sidebands k f_c",
                    times_label(h, "f_m")
                ),
                m,
            ));
        }
        rows.push(zooms);
    }
    let fig = plot::Figure {
        height: 900,
        ..plot::Figure::new(
            format!("{title}: f_m = {} Hz, f_c = {} Hz", sig(fm, 5), sig(fc, 3)),
            "",
            "",
        )
    };
    plot::chart_grid(p, &fig, &rows).map_err(draw_err(p))
}

/// A zoom of the spectrum `d` on `lo..hi` [Hz] with its `marks`: the dB axis from the
/// levels inside the zoom.
pub(super) fn zoom_chart<'a>(
    d: &'a Db,
    unit: &str,
    (lo, hi): (f64, f64),
    title: String,
    marks: Vec<Mark>,
) -> Chart<'a> {
    let mut z = Chart::new(
        "frequency [Hz]",
        db_label(unit),
        vec![Series::new("", &d.freqs, &d.db, Style::Line(1)).colour(TRACE)],
    );
    z.title = title;
    z.x_range = Some((lo, hi.min(d.freqs[d.freqs.len() - 1])));
    z.y_range = Some(db_range(d, lo, hi));
    z.marks = marks;
    z
}
