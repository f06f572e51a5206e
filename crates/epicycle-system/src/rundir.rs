//! Run directories: the recorded signals as CSV, NumPy `.npz` and MATLAB `.mat`, the
//! metadata `run.json`, and the figures. A directory is written under a temporary name
//! beside its destination and renamed into place only when complete, so a run directory is
//! complete or absent. The signal files depend only on the inputs (no time stamps), so the
//! same inputs give byte-identical files.

use crate::SystemError;
use crate::run::Recording;
use epicycle_analysis as an;
use epicycle_io::{Signal, SignalSet};
use epicycle_plot as plot;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A signal file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Comma-separated values with a header of `name [unit]`.
    Csv,
    /// NumPy `.npz`: one array per channel plus `time_s`.
    Npz,
    /// MATLAB v5 `.mat`: one column vector per channel plus `time_s`.
    Mat,
}

impl Format {
    /// Parse `csv`, `npz` or `mat`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "csv" => Some(Format::Csv),
            "npz" => Some(Format::Npz),
            "mat" => Some(Format::Mat),
            _ => None,
        }
    }
}

/// Steady-state figures of a run, over the last quarter of the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Summary {
    /// Mean motor speed [rpm].
    pub motor_speed_rpm: f64,
    /// Mean speed reference [rpm].
    pub speed_ref_rpm: f64,
    /// Mean carrier speed [rpm].
    pub carrier_speed_rpm: f64,
    /// Mean supply frequency [Hz].
    pub supply_hz: f64,
    /// Slip (f_supply - N_p f_rotor) / f_supply [-].
    pub slip: f64,
    /// Mean electromagnetic torque [N m].
    pub torque_n_m: f64,
    /// RMS phase currents a, b, c [A].
    pub current_rms_a: [f64; 3],
    /// RMS of the ring's fixed-frame Y acceleration about its mean [m/s^2].
    pub vibration_rms_m_s2: f64,
    /// Mesh frequency at the mean sun speed [Hz].
    pub mesh_hz: f64,
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

fn rms_about_mean(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Summary over the last quarter of `rec` (NaN for channels not recorded).
pub fn summarise(rec: &Recording, pole_pairs: f64, teeth: (u32, u32)) -> Summary {
    let n = rec.len();
    let from = n - n / 4;
    let tail = |name: &str| rec.channel(name).map(|c| &c[from..]).unwrap_or(&[]);
    let w = mean(tail("motor_speed_rpm"));
    let sun = mean(tail("sun_speed_rpm"));
    let fe = mean(tail("f_supply"));
    let (zs, zr) = (teeth.0 as f64, teeth.1 as f64);
    Summary {
        motor_speed_rpm: w,
        speed_ref_rpm: mean(tail("speed_ref_rpm")),
        carrier_speed_rpm: mean(tail("carrier_speed_rpm")),
        supply_hz: fe,
        slip: (fe - pole_pairs * w / 60.0) / fe,
        torque_n_m: mean(tail("torque_e")),
        current_rms_a: [rms(tail("i_a")), rms(tail("i_b")), rms(tail("i_c"))],
        vibration_rms_m_s2: rms_about_mean(tail("ring_acc_y")),
        mesh_hz: sun / 60.0 * zs * zr / (zs + zr),
    }
}

/// The recording as a signal set with a leading `time_s` channel.
pub fn signal_set(rec: &Recording) -> SignalSet {
    let fs = rec.sample_rate_hz;
    let mut signals = vec![Signal {
        name: "time_s".into(),
        unit: "s".into(),
        fs_hz: fs,
        samples: rec.time(),
    }];
    for (c, d) in rec.channels.iter().zip(&rec.data) {
        signals.push(Signal {
            name: c.name.clone(),
            unit: c.unit.to_string(),
            fs_hz: fs,
            samples: d.clone(),
        });
    }
    SignalSet {
        fs_hz: fs,
        signals,
        scalars: Vec::new(),
    }
}

fn out_err(path: &Path, e: impl std::fmt::Display) -> SystemError {
    SystemError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// What to put in a run directory besides the signals.
pub struct RunFiles<'a> {
    /// `run.json` contents.
    pub metadata: &'a serde_json::Value,
    /// Signal formats.
    pub formats: &'a [Format],
    /// Steady run: spectra with the expected lines; otherwise spectrograms.
    pub steady: bool,
    /// Mesh frequency, carrier frequency and supply frequency for the spectrum markers [Hz].
    pub lines: (f64, f64, f64),
    /// Whether to draw the figures.
    pub figures: bool,
}

/// Write a complete run directory at `dir` (replacing an older one); returns the files.
pub fn write_run_dir(
    dir: &Path,
    rec: &Recording,
    files: &RunFiles,
) -> Result<Vec<PathBuf>, SystemError> {
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| out_err(parent, e))?;
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "run".into());
    let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
    if tmp.exists() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    std::fs::create_dir(&tmp).map_err(|e| out_err(&tmp, e))?;
    let result = fill(&tmp, rec, files);
    let written = match result {
        Ok(w) => w,
        Err(e) => {
            let _ = std::fs::remove_dir_all(&tmp);
            return Err(e);
        }
    };
    let old = parent.join(format!(".{name}.old-{}", std::process::id()));
    if dir.exists() {
        std::fs::rename(dir, &old).map_err(|e| out_err(dir, e))?;
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(out_err(dir, e));
    }
    if old.exists() {
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(written
        .into_iter()
        .map(|p| dir.join(p.file_name().expect("a file")))
        .collect())
}

fn fill(tmp: &Path, rec: &Recording, files: &RunFiles) -> Result<Vec<PathBuf>, SystemError> {
    let set = signal_set(rec);
    let mut written = Vec::new();
    for f in files.formats {
        let p = tmp.join(match f {
            Format::Csv => "signals.csv",
            Format::Npz => "signals.npz",
            Format::Mat => "signals.mat",
        });
        match f {
            Format::Csv => epicycle_io::csv::write_csv(&p, &set),
            Format::Npz => epicycle_io::npz::write_npz_signals(&p, &set),
            Format::Mat => epicycle_io::mat::write_mat_signals(&p, &set),
        }
        .map_err(|e| out_err(&p, e))?;
        written.push(p);
    }
    let p = tmp.join("run.json");
    let text = serde_json::to_string_pretty(files.metadata).map_err(|e| out_err(&p, e))?;
    std::fs::write(&p, text + "\n").map_err(|e| out_err(&p, e))?;
    written.push(p);
    if files.figures {
        figures(tmp, rec, files, &mut written)?;
    }
    Ok(written)
}

fn figures(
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
            plot::waveform(&p, &fig, fs, x).map_err(|e| out_err(&p, e))?;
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
                let spec =
                    an::amplitude_spectrum(x, fs, an::Window::Hann).map_err(|e| out_err(dir, e))?;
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
                    format!("amplitude [dB re 1 {unit}]"),
                );
                plot::spectrum(&p, &fig, &freqs, &db, &markers, Some(top - 120.0))
                    .map_err(|e| out_err(&p, e))?;
                written.push(p);
            } else {
                let seg = 2048.min(x.len().next_power_of_two() / 2).max(64);
                let opt = an::StftOptions::with_overlap(an::Window::Hann, seg, 0.875)
                    .map_err(|e| out_err(dir, e))?;
                let s = an::stft::stft(x, fs, &opt).map_err(|e| out_err(dir, e))?;
                let vals: Vec<f64> = s.amplitude.iter().map(|&v| an::to_db(v, 1.0)).collect();
                let h = plot::Heatmap {
                    times_s: &s.times_s,
                    df_hz: s.df_hz,
                    n_bins: s.n_bins,
                    values_db: &vals,
                    max_freq_hz: Some(if ch == "i_a" { 1000.0 } else { 2000.0 }),
                    range_db: 80.0,
                };
                let p = dir.join(format!("{file}_spectrogram.{ext}"));
                let fig = plot::Figure::new(
                    format!("{title}: spectrogram"),
                    "time since start of recording [s]",
                    "frequency [Hz]",
                );
                plot::spectrogram(&p, &fig, &h, &format!("amplitude [dB re 1 {unit}]"))
                    .map_err(|e| out_err(&p, e))?;
                written.push(p);
            }
        }
    }
    Ok(())
}
