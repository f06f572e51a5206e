//! Figures of runs and analyses (PNG and SVG through `epicycle-plot`).
//!
//! The run figures, each drawn for what a reader of a paper checks in it:
//!
//! - `speed`: the motor speed against the recorded time with its reference; a steady run
//!   whose ripple is small against the speed shows the deviation from the reference
//!   (`speed - 1200 rpm`), so that the ticks are readable.
//! - `current`, `torque`, `vibration`: the whole record above (the zoom window shaded) and
//!   a zoom of a few periods below (around the first event in the record, else the end of
//!   a steady record, else its middle); RMS, peak and kurtosis over the record; the
//!   torque with the load referred to the motor shaft.
//! - `*_spectrum` (steady runs): lines found in the spectrum marked solid with a filled
//!   triangle at the peak, lines expected but absent dashed with a hollow one and named
//!   in a note; the dB axis ends 15 dB under the median level of the spectrum (drawn and
//!   labelled), not at a numerical floor; window and resolution in a note; the vibration
//!   spectrum has zooms around the first two mesh harmonics, with the carrier sidebands.
//! - `*_spectrogram` (other runs): frequency range and dynamic range from the content.
//! - `sensors` (runs with sensor channels): what each kind of sensor reads, with the
//!   lines a sensor fixed on the ring hears and the fault lines marked (the function `sensors`).

use crate::rundir::RunFiles;
use crate::summary::mean;
use epicycle_analysis as an;
use epicycle_params::SensorKind;
use epicycle_plot as plot;
use epicycle_plot::{Chart, Mark, MarkKind, Series, Span, Style};
use epicycle_system::{Channel, Recording, SystemError};
use std::path::{Path, PathBuf};

/// Blue of a measured trace, black of a reference, orange of a load.
const TRACE: (u8, u8, u8) = (20, 70, 160);
const REFERENCE: (u8, u8, u8) = (0, 0, 0);
const LOAD: (u8, u8, u8) = (230, 120, 0);

/// The figures of a run directory (see the module documentation), into `dir`; each file
/// written is pushed to `written`. Returns the layout of every PNG drawn with
/// `epicycle_plot::chart_grid`, by file name, for tests.
pub fn run_figures(
    dir: &Path,
    rec: &Recording,
    files: &RunFiles,
    written: &mut Vec<PathBuf>,
) -> Result<Vec<(String, plot::Layout)>, SystemError> {
    let mut layouts = Vec::new();
    if rec.len() < 4 {
        // Too short for any figure; the summary's warnings say so.
        return Ok(layouts);
    }
    for ext in ["png", "svg"] {
        let mut put = |name: &str, r: Result<Option<plot::Layout>, SystemError>| {
            let p = dir.join(format!("{name}.{ext}"));
            match r {
                Ok(Some(l)) => {
                    if ext == "png" && !l.charts.is_empty() {
                        layouts.push((format!("{name}.png"), l));
                    }
                    written.push(p);
                    Ok(())
                }
                Ok(None) => Ok(()),
                Err(e) => Err(e),
            }
        };
        let path = |name: &str| dir.join(format!("{name}.{ext}"));
        put("speed", speed(&path("speed"), rec))?;
        for w in WAVES {
            put(w.file, wave(&path(w.file), rec, files, &w))?;
        }
        if files.steady && !files.fault_lines.is_empty() {
            if let Some(x) = rec.channel("ring_acc_y") {
                let name = "envelope_spectrum";
                put(
                    name,
                    envelope_spectrum(&path(name), rec, x, files.fault_lines).map(Some),
                )?;
            }
        }
        for (file, ch, title, unit) in [
            ("current", "i_a", "Stator current spectrum, phase a", "A"),
            (
                "vibration",
                "ring_acc_y",
                "Ring vibration spectrum, fixed-frame Y",
                "m/s^2",
            ),
        ] {
            let Some(x) = rec.channel(ch) else { continue };
            if files.steady {
                let name = format!("{file}_spectrum");
                let r = if ch == "i_a" {
                    current_spectrum(&path(&name), rec, x, files, title, unit)
                } else {
                    vibration_spectrum(&path(&name), rec, x, files, title, unit)
                };
                put(&name, r.map(Some))?;
            } else {
                let name = format!("{file}_spectrogram");
                // The heat map has no layout to report: an empty one.
                put(
                    &name,
                    run_spectrogram(&path(&name), rec, x, title, unit)
                        .map(|()| Some(plot::Layout::default())),
                )?;
            }
        }
        put("sensors", sensors(&path("sensors"), rec, files))?;
    }
    Ok(layouts)
}

fn draw_err<E: std::fmt::Display>(p: &Path) -> impl Fn(E) -> SystemError + '_ {
    move |e| SystemError::output(p, e)
}

/// The recorded times [s] (time since the start of the run).
fn times(rec: &Recording) -> Vec<f64> {
    rec.time()
}

/// The x range of a record: its first to its last sample.
fn record_range(t: &[f64]) -> (f64, f64) {
    (t[0], t[t.len() - 1])
}

/// A number with `sig` significant digits (at least 0 decimals), for notes.
fn sig(v: f64, sig: i32) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let d = (sig - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.d$}")
}

/// The motor speed with its reference (the deviation from a constant reference when the
/// speed stays within 1 % of it).
fn speed(p: &Path, rec: &Recording) -> Result<Option<plot::Layout>, SystemError> {
    let Some(w) = rec.channel("motor_speed_rpm") else {
        return Ok(None);
    };
    let t = times(rec);
    let reference = rec.channel("speed_ref_rpm");
    let constant_ref = reference.and_then(|r| {
        let (lo, hi) = r
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        (hi == lo).then_some(lo)
    });
    let (wlo, whi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let offset = constant_ref.filter(|r| r.abs() > 0.0 && (whi - wlo) < 0.01 * r.abs());
    let shifted: Vec<f64>;
    let ref_shifted: Vec<f64>;
    let (y, y_label, rs) = match offset {
        Some(o) => {
            // The offset as labelled (the profile's 1199.9999999999995 is 1200).
            let o = (o * 1e6).round() / 1e6;
            shifted = w.iter().map(|v| v - o).collect();
            ref_shifted = rs_of(reference, o);
            (
                &shifted[..],
                format!("speed - {o} rpm [rpm]"),
                Some(&ref_shifted[..]),
            )
        }
        None => (w, "speed [rpm]".to_string(), reference),
    };
    // The reference first, so that the speed is drawn over it.
    let mut series = Vec::new();
    if let Some(r) = rs {
        series.push(Series::new("speed_ref_rpm", &t, r, Style::Line(2)).colour(REFERENCE));
    }
    series.push(Series::new("motor_speed_rpm", &t, y, Style::Line(1)).colour(TRACE));
    let mut c = Chart::new("time [s]", y_label, series);
    c.x_range = Some(record_range(&t));
    let idx = an::time_indices(w).ok();
    if let Some(i) = idx {
        let ripple = whi - wlo;
        c.notes.push(format!(
            "mean {} rpm, ripple {} rpm peak to peak over the record",
            sig(i.mean, 8),
            sig(ripple, 3)
        ));
    }
    let fig = plot::Figure::new("Motor speed", "", "");
    plot::chart_grid(p, &fig, &[vec![c]])
        .map(Some)
        .map_err(draw_err(p))
}

/// The reference less the offset `o` (zeros without a reference channel).
fn rs_of(reference: Option<&[f64]>, o: f64) -> Vec<f64> {
    reference.map_or_else(Vec::new, |r| r.iter().map(|v| v - o).collect())
}

/// A waveform figure: channel, title, unit, how long its zoom is.
struct Wave {
    file: &'static str,
    channel: &'static str,
    title: &'static str,
    y_label: &'static str,
    unit: &'static str,
    /// The zoom shows this many periods of the supply (false) or mesh (true) frequency.
    periods: f64,
    mesh: bool,
}

const WAVES: [Wave; 3] = [
    Wave {
        file: "current",
        channel: "i_a",
        title: "Stator current, phase a",
        y_label: "current [A]",
        unit: "A",
        periods: 4.0,
        mesh: false,
    },
    Wave {
        file: "torque",
        channel: "torque_e",
        title: "Electromagnetic torque",
        y_label: "torque [N m]",
        unit: "N m",
        periods: 4.0,
        mesh: false,
    },
    Wave {
        file: "vibration",
        channel: "ring_acc_y",
        title: "Ring acceleration, fixed-frame Y",
        y_label: "acceleration [m/s^2]",
        unit: "m/s^2",
        periods: 10.0,
        mesh: true,
    },
];

/// The zoom window of a record `t0..t1` [s]: `len` long, centred on the first event
/// inside the record (with room on both sides), else at the end of a steady record, else
/// in its middle.
pub fn zoom_window(t0: f64, t1: f64, len: f64, events_s: &[f64], steady: bool) -> (f64, f64) {
    let len = len.min(0.5 * (t1 - t0));
    if let Some(e) = events_s
        .iter()
        .copied()
        .find(|e| *e - 0.5 * len >= t0 && *e + 0.5 * len <= t1)
    {
        return (e - 0.5 * len, e + 0.5 * len);
    }
    if steady {
        (t1 - len, t1)
    } else {
        let m = 0.5 * (t0 + t1);
        (m - 0.5 * len, m + 0.5 * len)
    }
}

fn wave(
    p: &Path,
    rec: &Recording,
    files: &RunFiles,
    w: &Wave,
) -> Result<Option<plot::Layout>, SystemError> {
    let Some(x) = rec.channel(w.channel) else {
        return Ok(None);
    };
    let t = times(rec);
    let (t0, t1) = record_range(&t);
    let (fm, _, fe) = files.lines;
    let f = if w.mesh { fm } else { fe };
    let len = if f.is_finite() && f > 1.0 {
        w.periods / f
    } else if w.mesh {
        0.05
    } else {
        0.1
    };
    let (z0, z1) = zoom_window(t0, t1, len, files.events_s, files.steady);
    // The load torque on the load rotor, referred to the motor shaft through the gear
    // ratio, with the sign of the motor torque that holds it.
    let load: Option<Vec<f64>> = (w.channel == "torque_e")
        .then(|| rec.channel("load_torque"))
        .flatten()
        .filter(|_| files.gear_ratio.is_finite() && files.gear_ratio != 0.0)
        .map(|l| l.iter().map(|v| -v / files.gear_ratio).collect());
    // A constant load drawn beside the torque ripple would flatten it: a note says it.
    let load_constant = load.as_ref().is_some_and(|l| l.iter().all(|v| *v == l[0]));
    let load_note = load.as_ref().filter(|_| load_constant).map(|l| {
        format!(
            "load torque on the motor shaft (load / gear ratio {}): {} N m constant; the difference from the mean torque is what friction and damping take",
            sig(files.gear_ratio, 4),
            sig(l[0], 4)
        )
    });
    let load = load.filter(|_| !load_constant);
    let make = |zoom: bool| {
        let mut s = vec![Series::new(w.channel, &t, x, Style::Line(1)).colour(TRACE)];
        if let Some(l) = &load {
            s.push(
                Series::new(
                    format!(
                        "load torque / {} (on the motor shaft)",
                        sig(files.gear_ratio, 4)
                    ),
                    &t,
                    l,
                    Style::Line(2),
                )
                .colour(LOAD),
            );
        }
        let mut c = Chart::new("time [s]", w.y_label, s);
        c.x_range = Some(if zoom { (z0, z1) } else { (t0, t1) });
        c
    };
    let mut overview = make(false);
    overview.title = "whole record".into();
    overview.spans.push(Span {
        from: z0,
        to: z1,
        label: "zoom below".into(),
    });
    if let Ok(i) = an::time_indices(x) {
        overview.notes.push(format!(
            "over the record: mean {u0} {unit}, RMS {} {unit}, peak {} {unit}, crest factor {}, kurtosis {}",
            sig(i.rms, 4),
            sig(i.peak, 4),
            sig(i.crest_factor, 3),
            sig(i.kurtosis, 3),
            u0 = sig(i.mean, 4),
            unit = w.unit,
        ));
    }
    overview.notes.extend(load_note);
    let mut zoom = make(true);
    zoom.title = format!(
        "zoom: {:.4} s to {:.4} s{}",
        z0,
        z1,
        if f.is_finite() && f > 1.0 {
            format!(
                " ({} periods of {} = {} Hz)",
                w.periods,
                if w.mesh { "f_m" } else { "f_e" },
                sig(f, 4)
            )
        } else {
            String::new()
        }
    );
    let fig = plot::Figure {
        height: 800,
        ..plot::Figure::new(w.title, "", "")
    };
    plot::chart_grid(p, &fig, &[vec![overview], vec![zoom]])
        .map(Some)
        .map_err(draw_err(p))
}

/// An expected line, and whether the spectrum has it: the strongest bin within
/// `tol_hz` (at least two bins) of `f`, found when it stands 10 dB above the median of
/// its neighbourhood (`±30` bins without the ±4 of the line) and above
/// `median_all + 10 dB`, and no line of `others` is nearer to it (a peak between two
/// expected lines belongs to the nearer one).
pub fn find_line(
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

fn median(v: &mut Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A spectrum up to `fmax_hz`: frequencies, dB values, the median level.
struct Db {
    freqs: Vec<f64>,
    db: Vec<f64>,
    median: f64,
    note: String,
}

fn db_spectrum(p: &Path, fs: f64, x: &[f64], fmax_hz: f64) -> Result<Db, SystemError> {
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
fn marks(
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
fn spectrum_chart<'a>(d: &'a Db, unit: &str, fmax: f64, marks: Vec<Mark>) -> Chart<'a> {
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
fn db_range(d: &Db, lo_hz: f64, hi_hz: f64) -> (f64, f64) {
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
fn median_level(d: &Db) -> plot::Level {
    plot::Level {
        y: d.median,
        label: format!("median {} dB", sig(d.median, 3)),
    }
}

/// What the median level of a simulated spectrum is.
const MEDIAN_NOTE: &str = "dashed grey: median level (window leakage and numerical noise of the simulation, not a measured floor); the axis ends 15 dB below it";

/// `k f`, written `f_e`, `2f_e`.
fn times_label(k: i32, name: &str) -> String {
    if k == 1 {
        name.to_string()
    } else {
        format!("{k}{name}")
    }
}

/// The motor current's sidebands of the run's fault frequencies, |f_e -+ f_fault| (the
/// fundamentals of `fault_lines`, whose harmonics carry a number in front).
fn fault_sidebands(fault_lines: &[(String, f64)], fe: f64) -> Vec<(String, f64)> {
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
fn current_fmax(files: &RunFiles, fs: f64) -> f64 {
    let (fm, _, fe) = files.lines;
    if fe.is_finite() && fm.is_finite() {
        (fe + 2.0 * fm) * 1.2
    } else {
        fs / 8.0
    }
}

/// The chart of a current spectrum `d` up to `fmax`: the harmonics of f_e found, the mesh
/// and fault sidebands of f_e found or absent (named in a note).
fn current_chart<'a>(d: &'a Db, files: &RunFiles, unit: &str, fmax: f64) -> Chart<'a> {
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

fn current_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    files: &RunFiles,
    title: &str,
    unit: &str,
) -> Result<plot::Layout, SystemError> {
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
fn centred(x: &[f64]) -> Vec<f64> {
    let m = mean(x);
    x.iter().map(|v| v - m).collect()
}

fn envelope_db(
    p: &Path,
    fs: f64,
    x: &[f64],
    fault_lines: &[(String, f64)],
) -> Result<(Db, f64, String), SystemError> {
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
fn envelope_chart<'a>(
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
fn envelope_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    fault_lines: &[(String, f64)],
) -> Result<plot::Layout, SystemError> {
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

fn vibration_spectrum(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    files: &RunFiles,
    title: &str,
    unit: &str,
) -> Result<plot::Layout, SystemError> {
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
fn zoom_chart<'a>(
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

/// The frequency and dynamic range a spectrogram's content needs: up to 1.2 times the
/// highest frequency where some frame comes within 60 dB of the maximum (rounded up to
/// 1, 2 or 5 times a power of ten), and from the maximum down to the median of what is
/// shown less 10 dB (40 to 100 dB).
pub fn spectrogram_limits(s: &an::Stft) -> (f64, f64) {
    let db: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
    let nb = s.n_bins;
    let vmax = db
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let mut kmax = 1;
    for frame in db.chunks(nb.max(1)) {
        if let Some(k) = frame.iter().rposition(|v| *v >= vmax - 60.0) {
            kmax = kmax.max(k);
        }
    }
    let f = 1.2 * kmax as f64 * s.df_hz;
    let p10 = 10f64.powf(f.log10().floor());
    let fmax = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * p10)
        .find(|v| *v >= f)
        .unwrap_or(f)
        .max(4.0 * s.df_hz);
    let kshow = ((fmax / s.df_hz).floor() as usize + 1).min(nb);
    let mut shown: Vec<f64> = db
        .chunks(nb.max(1))
        .flat_map(|frame| frame[..kshow.min(frame.len())].iter().copied())
        .collect();
    let floor = median(&mut shown) - 10.0;
    let range = (vmax - floor).clamp(40.0, 100.0);
    (fmax, if range.is_finite() { range } else { 80.0 })
}

fn run_spectrogram(
    p: &Path,
    rec: &Recording,
    x: &[f64],
    title: &str,
    unit: &str,
) -> Result<(), SystemError> {
    let fs = rec.sample_rate_hz;
    let seg = 2048.min(x.len().next_power_of_two() / 2).max(64);
    let opt = an::StftOptions::with_overlap(an::Window::Hann, seg, 0.875).map_err(draw_err(p))?;
    let mut s = an::stft(x, fs, &opt).map_err(draw_err(p))?;
    // Frame times from the start of the run, as in the other figures.
    for t in &mut s.times_s {
        *t += rec.start_s;
    }
    let (fmax, range) = spectrogram_limits(&s);
    let fig = plot::Figure::new(
        format!(
            "{title}: spectrogram (Hann, {} ms frames, resolution {} Hz, top {} dB)",
            sig(seg as f64 / fs * 1e3, 3),
            sig(s.df_hz, 3),
            range.round()
        ),
        "time [s]",
        "frequency [Hz]",
    );
    let vals: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
    let h = plot::Heatmap {
        times_s: &s.times_s,
        df_hz: s.df_hz,
        n_bins: s.n_bins,
        values_db: &vals,
        max_freq_hz: Some(fmax),
        range_db: range,
    };
    plot::spectrogram(p, &fig, &h, &db_label(unit)).map_err(draw_err(p))
}

/// The label of an amplitude axis in decibels re 1 `unit` (`amplitude [dB re 1 A]`).
pub fn db_label(unit: &str) -> String {
    if unit.is_empty() {
        "amplitude [dB re 1]".into()
    } else {
        format!("amplitude [dB re 1 {unit}]")
    }
}

/// A spectrogram figure of `s` at `path`: amplitude in dB re 1 `unit` over 80 dB, up to
/// `max_freq_hz` (all of it: `None`).
pub fn spectrogram(
    path: &Path,
    fig: &plot::Figure,
    s: &an::Stft,
    unit: &str,
    max_freq_hz: Option<f64>,
) -> Result<(), plot::PlotError> {
    let vals: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
    let h = plot::Heatmap {
        times_s: &s.times_s,
        df_hz: s.df_hz,
        n_bins: s.n_bins,
        values_db: &vals,
        max_freq_hz,
        range_db: 80.0,
    };
    plot::spectrogram(path, fig, &h, &db_label(unit))
}

/// A sensor's recorded channel: its channel (name, unit, description) and samples at
/// their rate from their start, the output's or the sensor's acquisition group's.
struct SensorTrace<'a> {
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
fn sensor_traces(rec: &Recording) -> Vec<SensorTrace<'_>> {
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
const MIN_SPECTRUM_SAMPLES: usize = 64;

/// The lines a sensor fixed on the ring hears near the m-th mesh harmonic with equal
/// planets: the multiples q of N of the carrier frequency with |q - m z_r| < `reach`
/// (docs/sensors.md, "The lines a fixed sensor hears"), labelled `87f_c`, without
/// m f_m itself (labelled apart). z_r is f_m / f_c (a fixed ring).
fn heard_lines(fm: f64, fc: f64, planets: usize, m: i32, reach: f64) -> Vec<(String, f64)> {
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
enum SensorPanel<'a> {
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
fn acc_fmax(files: &RunFiles, fs: f64) -> f64 {
    let fm = files.lines.0;
    if fm.is_finite() && fm > 0.0 {
        3.6 * fm
    } else {
        fs / 8.0
    }
}

/// The band of an encoder's spectrum: to 1.25 times f_m or the highest fault line.
fn enc_fmax(files: &RunFiles, fs: f64) -> f64 {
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
fn sensor_spectrum(p: &Path, fs: f64, x: &[f64], fmax: f64) -> Option<Db> {
    (x.len() >= MIN_SPECTRUM_SAMPLES)
        .then(|| db_spectrum(p, fs, x, fmax).ok())
        .flatten()
        .filter(|d| d.freqs.len() >= 2)
}

/// A chart that says why a panel is not drawn (the series: the record itself, so that the
/// axes have data).
fn no_spectrum_chart<'a>(t: &'a [f64], x: &'a [f64], title: String, y_label: &str) -> Chart<'a> {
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
fn sensors(
    p: &Path,
    rec: &Recording,
    files: &RunFiles,
) -> Result<Option<plot::Layout>, SystemError> {
    let traces = sensor_traces(rec);
    let mut kinds: Vec<SensorKind> = traces.iter().map(|t| t.kind).collect();
    kinds.sort();
    kinds.dedup();
    if kinds.is_empty() {
        return Ok(None);
    }
    let (fm, fc, fe) = files.lines;
    let mesh_ok = fm.is_finite() && fm > 0.0;
    let carrier_ok = fc.is_finite() && fc > 0.0;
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
        let panel = match k {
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
        };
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
            } => {
                let unit = trace.channel.unit;
                let y_label = format!("acceleration [{unit}]");
                match spectrum {
                    Some(d) => {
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
            SensorPanel::Encoder {
                trace,
                t,
                dev,
                smooth,
                mean,
                spectrum,
            } => {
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
                    None => (&dev[..], "the readings".to_string()),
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
                rows.push(row);
            }
            SensorPanel::Spectrum { trace, spectrum } => {
                let unit = trace.channel.unit;
                let c = match spectrum {
                    Some(d) if trace.kind == SensorKind::Torque => {
                        let fmax = acc_fmax(files, trace.fs);
                        // The mesh harmonics in the band (the shaft carries the mesh
                        // ripple) and the fault lines.
                        let mut lines: Vec<(String, f64)> = Vec::new();
                        if mesh_ok {
                            lines.extend(
                                (1..=3).map(|m| (times_label(m, "f_m"), f64::from(m) * fm)),
                            );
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
                rows.push(vec![c]);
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

/// The window and resolution of a spectrum `d` of `n` samples at `fs` in a note that
/// fits half the figure's width.
fn short_spectrum_note(d: &Db, n: usize, fs: f64) -> String {
    format!(
        "Hann window over {} s: resolution {} Hz",
        sig(n as f64 / fs, 4),
        sig(d.freqs[1] - d.freqs[0], 3)
    )
}

/// Say on a chart that its record of `n` samples is too short for a spectrum.
fn c_note_short(c: &mut Chart, n: usize) {
    c.notes.push(format!(
        "{n} samples: too short for a spectrum (at least {MIN_SPECTRUM_SAMPLES})"
    ));
}

/// The centred moving mean of `x` over `w` samples (shorter windows at the two ends).
fn moving_mean(x: &[f64], w: usize) -> Vec<f64> {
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
