//! `epicycle analyze`: indices, peaks, kinematic line match and figures of a measured
//! (or simulated) signal file.

use epicycle_report::figures::{self, db_label};
use std::path::{Path, PathBuf};

use epicycle_analysis as an;
use epicycle_io as eio;
use epicycle_plot as plot;
use miette::{IntoDiagnostic, WrapErr};
use serde::Serialize;

/// Arguments of `epicycle analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Signal file: .csv/.txt/.tsv, .mat (MAT v5), .uff/.unv (UFF 58/58b) or .npz.
    file: PathBuf,
    /// Channel (column, variable or record name); default: the first.
    #[arg(long)]
    channel: Option<String>,
    /// Sampling rate [Hz]; needed for MAT files and CSV files without a time column.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    fs: Option<f64>,
    /// Speed of the sun (motor) shaft [rpm]: enables the kinematic frequency table.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    rpm: Option<f64>,
    /// Parameter file for the tooth counts, planets and pole pairs (default: built-in).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Supply (stator) frequency [Hz], for the current sidebands.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    supply: Option<f64>,
    /// Slip [-] (with the pole pairs of the parameters, gives the supply frequency).
    #[arg(long, conflicts_with = "supply")]
    slip: Option<f64>,
    /// Analysis band LO:HI [Hz]: zoomed (chirp-z) spectrum and peak search in the band,
    /// and the band-pass of the envelope.
    #[arg(long, value_parser = band)]
    band: Option<(f64, f64)>,
    /// Compute the short-time Fourier transform (spectrogram figure).
    #[arg(long)]
    stft: bool,
    /// STFT frame length [samples]; default: about 0.25 s, a power of two.
    #[arg(long, requires = "stft")]
    segment: Option<usize>,
    /// Compute the envelope spectrum.
    #[arg(long)]
    envelope: bool,
    /// Window: hann, flat-top or rectangular.
    #[arg(long, default_value = "hann")]
    window: an::Window,
    /// Number of strongest peaks to list.
    #[arg(long, default_value_t = 10)]
    peaks: usize,
    /// Matching tolerance of the expected lines [Hz]; default: 3 frequency bins.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    tolerance: Option<f64>,
    /// Folder for the figures (created if needed); no figures without it.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Figure format: png, svg or both.
    #[arg(long, default_value = "png", value_parser = ["png", "svg", "both"])]
    format: String,
    /// Print the results as JSON.
    #[arg(long)]
    json: bool,
}

fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be positive, got {s}"))
    }
}

fn band(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("expected LO:HI in Hz, got `{s}`"))?;
    let lo: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not a number"))?;
    let hi: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not a number"))?;
    if lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo {
        Ok((lo, hi))
    } else {
        Err(format!("need 0 <= LO < HI, got {lo}:{hi}"))
    }
}

/// A peak as reported.
#[derive(Debug, Serialize)]
struct PeakOut {
    freq_hz: f64,
    amplitude: f64,
    amplitude_db: f64,
}

impl From<&an::Peak> for PeakOut {
    fn from(p: &an::Peak) -> Self {
        PeakOut {
            freq_hz: p.freq_hz,
            amplitude: p.amplitude,
            amplitude_db: p.amplitude_db(1.0),
        }
    }
}

#[derive(Debug, Serialize)]
struct Kinematics {
    rpm: f64,
    table: an::FrequencyTable,
    tolerance_hz: f64,
    found: usize,
    expected: usize,
    matches: Vec<an::LineMatch>,
}

#[derive(Debug, Serialize)]
struct StftOut {
    segment_len: usize,
    hop: usize,
    frames: usize,
    df_hz: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    file: String,
    channel: String,
    unit: String,
    channels: Vec<String>,
    fs_hz: f64,
    samples: usize,
    duration_s: f64,
    window: an::Window,
    resolution_hz: f64,
    band_hz: Option<(f64, f64)>,
    indices: an::TimeIndices,
    peaks: Vec<PeakOut>,
    kinematics: Option<Kinematics>,
    envelope_peaks: Option<Vec<PeakOut>>,
    stft: Option<StftOut>,
    figures: Vec<String>,
}

/// Run the analysis and print the report.
pub fn run(a: Args) -> miette::Result<()> {
    let set = eio::read_signals(&a.file, a.fs).into_diagnostic()?;
    let sig = set
        .channel(a.channel.as_deref(), &a.file)
        .into_diagnostic()?
        .clone();
    let fs = sig.fs_hz;
    let x = &sig.samples;
    if let Some((_, hi)) = a.band
        && hi > fs / 2.0
    {
        miette::bail!(
            "--band upper edge {hi} Hz is above the Nyquist frequency {} Hz",
            fs / 2.0
        );
    }
    let indices = an::time_indices(x)
        .into_diagnostic()
        .wrap_err("time indices")?;
    let full = an::amplitude_spectrum_with(
        x,
        fs,
        &an::SpectrumOptions {
            window: a.window,
            n_fft: None,
            remove_mean: true,
        },
    )
    .into_diagnostic()
    .wrap_err("spectrum")?;
    // the spectrum used for peaks and the figure: the zoom over --band, else the full one
    let spec = match a.band {
        Some((lo, hi)) => {
            let pts =
                (((hi - lo) / full.resolution_hz * 4.0).ceil() as usize + 1).clamp(64, 40_001);
            let mean = indices.mean;
            let xc: Vec<f64> = x.iter().map(|v| v - mean).collect();
            an::zoom_spectrum(&xc, fs, a.window, lo, hi, pts)
                .into_diagnostic()
                .wrap_err("zoom spectrum")?
        }
        None => full.clone(),
    };
    let peak_opt = an::PeakOptions {
        max_peaks: a.peaks,
        band_hz: a.band,
        ..Default::default()
    };
    let peaks = an::find_peaks(&spec, &peak_opt);

    let kin = match a.rpm {
        None => None,
        Some(rpm) => Some(kinematics(&a, rpm, &spec)?),
    };

    let env = if a.envelope {
        let s = an::envelope_spectrum(
            x,
            fs,
            &an::EnvelopeOptions {
                band: a.band,
                window: a.window,
            },
        )
        .into_diagnostic()
        .wrap_err("envelope spectrum")?;
        let p = an::find_peaks(
            &s,
            &an::PeakOptions {
                max_peaks: a.peaks,
                ..Default::default()
            },
        );
        Some((s, p))
    } else {
        None
    };

    let stft = if a.stft {
        let seg = match a.segment {
            Some(s) => s,
            None => ((fs * 0.25).round() as usize)
                .next_power_of_two()
                .min(prev_pow2(x.len() / 4))
                .max(16),
        };
        let opt = an::StftOptions::with_overlap(a.window, seg, 0.75).into_diagnostic()?;
        Some((
            an::stft::stft(x, fs, &opt)
                .into_diagnostic()
                .wrap_err("STFT")?,
            opt,
        ))
    } else {
        None
    };

    let mut figures = Vec::new();
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)
            .into_diagnostic()
            .wrap_err_with(|| format!("creating {}", dir.display()))?;
        let exts: &[&str] = match a.format.as_str() {
            "svg" => &["svg"],
            "both" => &["png", "svg"],
            _ => &["png"],
        };
        for ext in exts {
            draw_figures(
                dir,
                ext,
                &sig,
                &spec,
                kin.as_ref(),
                env.as_ref().map(|e| &e.0),
                stft.as_ref().map(|s| &s.0),
                &mut figures,
            )?;
        }
    }

    let report = Report {
        file: a.file.display().to_string(),
        channel: sig.name.clone(),
        unit: sig.unit.clone(),
        channels: set.names(),
        fs_hz: fs,
        samples: x.len(),
        duration_s: sig.duration_s(),
        window: a.window,
        resolution_hz: spec.resolution_hz,
        band_hz: a.band,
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
        figures,
    };
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).into_diagnostic()?
        );
    } else {
        print_summary(&report)?;
    }
    Ok(())
}

fn prev_pow2(n: usize) -> usize {
    if n == 0 {
        0
    } else {
        1 << (usize::BITS - 1 - n.leading_zeros())
    }
}

fn kinematics(a: &Args, rpm: f64, spec: &an::Spectrum) -> miette::Result<Kinematics> {
    let cfg = super::load_config(a.config.as_deref())?;
    let teeth = an::GearTeeth {
        sun: cfg.gear.sun.teeth,
        planet: cfg.gear.planet.teeth,
        ring: cfg.gear.ring.teeth,
        planets: cfg.planets.count,
    };
    let sun_hz = rpm / 60.0;
    let supply = match (a.supply, a.slip) {
        (Some(f), _) => Some(f),
        (None, Some(s)) => {
            Some(an::supply_from_slip(sun_hz, cfg.motor.pole_pairs, s).into_diagnostic()?)
        }
        (None, None) => None,
    };
    let table = an::frequency_table(teeth, sun_hz, supply).into_diagnostic()?;
    let lines = an::expected_lines(&table, &an::LineOptions::default());
    let tol = a.tolerance.unwrap_or(3.0 * spec.resolution_hz);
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
    Ok(Kinematics {
        rpm,
        table,
        tolerance_hz: tol,
        found: matches.iter().filter(|m| m.found).count(),
        expected: matches.len(),
        matches,
    })
}

#[allow(clippy::too_many_arguments)]
fn draw_figures(
    dir: &Path,
    ext: &str,
    sig: &eio::Signal,
    spec: &an::Spectrum,
    kin: Option<&Kinematics>,
    env: Option<&an::Spectrum>,
    stft: Option<&an::Stft>,
    figures: &mut Vec<String>,
) -> miette::Result<()> {
    let name = &sig.name;
    let unit = if sig.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", sig.unit)
    };
    let mut push = |p: PathBuf| figures.push(p.display().to_string());

    let p = dir.join(format!("waveform.{ext}"));
    plot::waveform(
        &p,
        &plot::Figure::new(
            format!("Waveform: {name}"),
            "time [s]",
            format!("{name}{unit}"),
        ),
        sig.fs_hz,
        &sig.samples,
    )
    .into_diagnostic()?;
    push(p);

    let markers: Vec<plot::Marker> = kin
        .map(|k| {
            k.matches
                .iter()
                .filter(|m| {
                    !matches!(
                        m.kind,
                        an::LineKind::CurrentSideband | an::LineKind::VibrationSideband
                    )
                })
                .map(|m| plot::Marker {
                    x: m.expected_hz,
                    label: m.name.clone(),
                })
                .collect()
        })
        .unwrap_or_default();
    // with a speed and no band, show the range of the expected lines so they can be read
    let n_show = match kin {
        Some(k) if spec.f0_hz == 0.0 => {
            let f_hi = k.matches.iter().map(|m| m.expected_hz).fold(0.0, f64::max) * 1.15;
            spec.index_of(f_hi).map(|i| i + 1).unwrap_or(spec.len())
        }
        _ => spec.len(),
    };
    let db: Vec<f64> = spec.amplitude_db(1.0)[..n_show].to_vec();
    let freqs: Vec<f64> = spec.frequencies_hz()[..n_show].to_vec();
    let top = db.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let title = match kin {
        Some(k) => format!(
            "Spectrum: {name} ({} window), expected lines at {:.0} rpm",
            spec.window.name(),
            k.rpm
        ),
        None => format!("Spectrum: {name} ({} window)", spec.window.name()),
    };
    let p = dir.join(format!("spectrum.{ext}"));
    plot::spectrum(
        &p,
        &plot::Figure::new(title, "frequency [Hz]", db_label(&sig.unit)),
        &freqs,
        &db,
        &markers,
        Some(top - 120.0),
    )
    .into_diagnostic()?;
    push(p);

    if let Some(e) = env {
        let fmax = kin
            .map(|k| {
                3.0 * k
                    .table
                    .sun_fault_hz
                    .max(k.table.planet_fault_both_hz)
                    .max(k.table.sun_hz)
            })
            .unwrap_or(500.0)
            .max(50.0)
            .min(sig.fs_hz / 2.0);
        let n = e.index_of(fmax).unwrap_or(e.len() - 1) + 1;
        let freqs: Vec<f64> = (0..n).map(|k| e.freq_hz(k)).collect();
        let env_markers: Vec<plot::Marker> = kin
            .map(|k| {
                let t = &k.table;
                [
                    ("f_sun", t.sun_hz),
                    ("f_sun_fault", t.sun_fault_hz),
                    ("f_planet_fault", t.planet_fault_hz),
                    ("2f_planet_fault", t.planet_fault_both_hz),
                    ("f_planet_pass", t.planet_pass_hz),
                ]
                .iter()
                .map(|(l, f)| plot::Marker {
                    x: *f,
                    label: l.to_string(),
                })
                .collect()
            })
            .unwrap_or_default();
        let p = dir.join(format!("envelope.{ext}"));
        plot::envelope_spectrum(
            &p,
            &plot::Figure::new(
                format!("Envelope spectrum: {name}"),
                "frequency [Hz]",
                format!("envelope amplitude{unit}"),
            ),
            &freqs,
            &e.amplitude[..n],
            &env_markers,
            None,
        )
        .into_diagnostic()?;
        push(p);
    }

    if let Some(s) = stft {
        let p = dir.join(format!("spectrogram.{ext}"));
        figures::spectrogram(
            &p,
            &plot::Figure::new(format!("Spectrogram: {name}"), "time [s]", "frequency [Hz]"),
            s,
            &sig.unit,
            None,
        )
        .into_diagnostic()?;
        push(p);
    }
    Ok(())
}

fn print_summary(r: &Report) -> miette::Result<()> {
    outln!(
        "{}: channel `{}`{} of {}",
        r.file,
        r.channel,
        if r.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", r.unit)
        },
        r.channels.join(", ")
    );
    outln!(
        "  {} samples at {} Hz ({:.3} s), resolution {:.4} Hz, {} window",
        r.samples,
        r.fs_hz,
        r.duration_s,
        r.resolution_hz,
        r.window.name()
    );
    let i = &r.indices;
    outln!("indices:");
    outln!(
        "  mean {:.6e}  RMS {:.6e}  peak {:.6e}  peak-to-peak {:.6e}",
        i.mean,
        i.rms,
        i.peak,
        i.peak_to_peak
    );
    outln!(
        "  crest {:.4}  impulse {:.4}  margin {:.4}  shape {:.4}  skewness {:.4}  kurtosis {:.4}",
        i.crest_factor,
        i.impulse_factor,
        i.margin_factor,
        i.shape_factor,
        i.skewness,
        i.kurtosis
    );
    match r.band_hz {
        Some((lo, hi)) => outln!("strongest peaks in {lo}..{hi} Hz:"),
        None => outln!("strongest peaks:"),
    }
    for p in &r.peaks {
        outln!(
            "  {:>12.4} Hz  {:>12.5e}  {:>8.2} dB",
            p.freq_hz,
            p.amplitude,
            p.amplitude_db
        );
    }
    if let Some(k) = &r.kinematics {
        let t = &k.table;
        outln!(
            "kinematics at {} rpm (Zs {}, Zp {}, Zr {}, N {}):",
            k.rpm,
            t.teeth.sun,
            t.teeth.planet,
            t.teeth.ring,
            t.teeth.planets
        );
        outln!(
            "  f_sun {:.4} Hz  f_carrier {:.4} Hz  f_planet rel {:.4} / abs {:.4} Hz  fm {:.4} Hz  planet pass {:.4} Hz",
            t.sun_hz,
            t.carrier_hz,
            t.planet_relative_hz,
            t.planet_absolute_hz,
            t.mesh_hz,
            t.planet_pass_hz
        );
        outln!(
            "  faults: sun {:.4} Hz  planet {:.4} Hz (both flanks {:.4})  ring {:.4} Hz{}",
            t.sun_fault_hz,
            t.planet_fault_hz,
            t.planet_fault_both_hz,
            t.ring_fault_hz,
            t.supply_hz
                .map(|f| format!("  supply {f:.4} Hz"))
                .unwrap_or_default()
        );
        outln!(
            "  {} of {} expected lines found within ±{:.4} Hz:",
            k.found,
            k.expected,
            k.tolerance_hz
        );
        outln!(
            "  {:<22} {:>12} {:>12} {:>9}  found",
            "line",
            "expected Hz",
            "found Hz",
            "dB"
        );
        for m in &k.matches {
            outln!(
                "  {:<22} {:>12.4} {:>12} {:>9}  {}",
                m.name,
                m.expected_hz,
                m.found_hz
                    .map(|f| format!("{f:.4}"))
                    .unwrap_or_else(|| "-".into()),
                m.amplitude_db
                    .map(|d| format!("{d:.2}"))
                    .unwrap_or_else(|| "-".into()),
                if m.found { "yes" } else { "no" }
            );
        }
    }
    if let Some(e) = &r.envelope_peaks {
        outln!("envelope spectrum peaks:");
        for p in e {
            outln!(
                "  {:>12.4} Hz  {:>12.5e}  {:>8.2} dB",
                p.freq_hz,
                p.amplitude,
                p.amplitude_db
            );
        }
    }
    if let Some(s) = &r.stft {
        outln!(
            "STFT: {} frames of {} samples, hop {}, {:.4} Hz lines",
            s.frames,
            s.segment_len,
            s.hop,
            s.df_hz
        );
    }
    for f in &r.figures {
        outln!("wrote {f}");
    }
    Ok(())
}
