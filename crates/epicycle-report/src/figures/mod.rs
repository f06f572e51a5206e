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

use crate::summary::mean;
use epicycle_analysis as an;
use epicycle_params::SensorKind;
use epicycle_plot as plot;
use epicycle_plot::{Chart, Mark, MarkKind, Series, Span, Style};
use epicycle_runner::{Format, RunnerError};
use epicycle_system::{Channel, Recording};
use std::path::{Path, PathBuf};

mod run;
mod sensors;
mod spectra;
mod spectrogram;
use run::*;
use sensors::*;
use spectra::*;
use spectrogram::run_spectrogram;

/// What to put in a run directory besides the signals.
pub struct RunFiles<'a> {
    /// `run.json` contents.
    pub metadata: &'a serde_json::Value,
    /// Signal formats.
    pub formats: &'a [Format],
    /// Steady run: spectra with the expected lines; otherwise spectrograms.
    pub steady: bool,
    /// Mesh frequency, carrier frequency and supply frequency for the spectrum markers and
    /// the length of the waveform zooms [Hz] (NaN where the run does not know one).
    pub lines: (f64, f64, f64),
    /// The fault frequencies of the run's gear and bearing faults and their harmonics
    /// (label, [Hz]), marked on the envelope spectrum; empty for a healthy gearbox (no
    /// envelope figure).
    pub fault_lines: &'a [(String, f64)],
    /// Times of the run's events [s]: inverter faults and steps of the speed reference or
    /// the load (the waveform zooms look at the first one in the record).
    pub events_s: &'a [f64],
    /// Number of planets N (`sensors.png` marks the multiples of N f_c, the carrier lines a
    /// sensor fixed on the ring hears); 0: unknown (none marked).
    pub planets: usize,
    /// Gear ratio, sun speed over carrier speed [-] (the load torque referred to the motor
    /// shaft in `torque.png`).
    pub gear_ratio: f64,
    /// Whether to draw the figures.
    pub figures: bool,
    /// Replace whatever is at the destination, not only an earlier epicycle result (see
    /// `epicycle_runner::output`).
    pub force: bool,
}
pub(crate) use spectrogram::{db_label, spectrogram};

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
) -> Result<Vec<(String, plot::Layout)>, RunnerError> {
    let mut layouts = Vec::new();
    if rec.len() < 4 {
        // Too short for any figure; the summary's warnings say so.
        return Ok(layouts);
    }
    for ext in ["png", "svg"] {
        let mut put = |name: &str, r: Result<Option<plot::Layout>, RunnerError>| {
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

fn draw_err<E: std::fmt::Display>(p: &Path) -> impl Fn(E) -> RunnerError + '_ {
    move |e| RunnerError::output(p, e)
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
