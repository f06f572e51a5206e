//! Figures of runs and analyses (PNG and SVG through `epicycle-plot`).

use crate::rundir::RunFiles;
use epicycle_analysis as an;
use epicycle_plot as plot;
use epicycle_system::{Recording, SystemError};
use std::path::{Path, PathBuf};

/// The figures of a run directory: waveforms of speed, current, torque and vibration;
/// spectra with the expected lines for a steady run, spectrograms otherwise.
pub fn run_figures(
    dir: &Path,
    rec: &Recording,
    files: &RunFiles,
    written: &mut Vec<PathBuf>,
) -> Result<(), SystemError> {
    let fs = rec.sample_rate_hz;
    let t0 = rec.start_s;
    let series = [
        ("speed", "motor_speed_rpm", "Motor speed", "speed [rpm]"),
        ("current", "i_a", "Stator current, phase a", "current [A]"),
        (
            "torque",
            "torque_e",
            "Electromagnetic torque",
            "torque [N m]",
        ),
        (
            "vibration",
            "ring_acc_y",
            "Ring acceleration, fixed-frame Y",
            "acceleration [m/s^2]",
        ),
    ];
    for ext in ["png", "svg"] {
        for (file, ch, title, ylab) in series {
            let Some(x) = rec.channel(ch) else { continue };
            let p = dir.join(format!("{file}.{ext}"));
            let fig = plot::Figure::new(
                format!("{title} (from t = {t0:.3} s)"),
                "time since start of recording [s]",
                ylab,
            );
            plot::waveform(&p, &fig, fs, x).map_err(|e| SystemError::output(&p, e))?;
            written.push(p);
        }
        let (fm, fc, fe) = files.lines;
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
                let spec = an::amplitude_spectrum(x, fs, an::Window::Hann)
                    .map_err(|e| SystemError::output(dir, e))?;
                let markers: Vec<(String, f64)> = if ch == "i_a" {
                    vec![
                        ("f_e".into(), fe),
                        ("|f_e-f_m|".into(), (fe - fm).abs()),
                        ("f_e+f_m".into(), fe + fm),
                        ("|f_e-2f_m|".into(), (fe - 2.0 * fm).abs()),
                        ("f_e+2f_m".into(), fe + 2.0 * fm),
                    ]
                } else {
                    vec![
                        ("f_m".into(), fm),
                        ("2f_m".into(), 2.0 * fm),
                        ("3f_m".into(), 3.0 * fm),
                        ("f_m-f_c".into(), fm - fc),
                    ]
                };
                let fmax = markers.iter().map(|m| m.1).fold(0.0, f64::max) * 1.2;
                let n = spec
                    .index_of(fmax.min(fs / 2.0))
                    .map_or(spec.len(), |i| i + 1);
                let db: Vec<f64> = spec.amplitude_db(1.0)[..n].to_vec();
                let freqs: Vec<f64> = spec.frequencies_hz()[..n].to_vec();
                let top = db.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                let markers: Vec<plot::Marker> = markers
                    .into_iter()
                    .map(|(label, x)| plot::Marker { x, label })
                    .collect();
                let p = dir.join(format!("{file}_spectrum.{ext}"));
                let fig = plot::Figure::new(
                    format!("{title}, expected lines labelled"),
                    "frequency [Hz]",
                    db_label(unit),
                );
                plot::spectrum(&p, &fig, &freqs, &db, &markers, Some(top - 120.0))
                    .map_err(|e| SystemError::output(&p, e))?;
                written.push(p);
            } else {
                let seg = 2048.min(x.len().next_power_of_two() / 2).max(64);
                let opt = an::StftOptions::with_overlap(an::Window::Hann, seg, 0.875)
                    .map_err(|e| SystemError::output(dir, e))?;
                let s = an::stft::stft(x, fs, &opt).map_err(|e| SystemError::output(dir, e))?;
                let p = dir.join(format!("{file}_spectrogram.{ext}"));
                let fig = plot::Figure::new(
                    format!("{title}: spectrogram"),
                    "time since start of recording [s]",
                    "frequency [Hz]",
                );
                let max_freq = if ch == "i_a" { 1000.0 } else { 2000.0 };
                spectrogram(&p, &fig, &s, unit, Some(max_freq))
                    .map_err(|e| SystemError::output(&p, e))?;
                written.push(p);
            }
        }
    }
    Ok(())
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
