//! The analysis study (`epicycle analyze`): time indices, spectrum and its strongest peaks,
//! the expected lines of the gear set matched to the peaks (one table for the kind of
//! signal: motor current or vibration), envelope spectrum, STFT, and their figures; with
//! the condition-monitoring options also the fast kurtogram (with the bearing lines in its
//! band's envelope spectrum), the time-synchronous average with its residual, difference
//! and gear indicators, the order spectrum and order map, and the cepstrum ([`cm`]).

mod cm;
mod memory;
pub use cm::{
    BEARING_TOLERANCE, BaselineSource, BearingLineOut, BearingOptions, BearingReport, CepstrumOut,
    CepstrumPeak, CmData, IndicatorsOut, KurtogramOut, MIN_QUEFRENCY_S, Map, OrderOut, OrderPeak,
    PlanetaryAverageOut, PlanetaryChoice, PlanetaryTsaOut, ShaftSpeed, TsaChoice, TsaOut,
    kurtogram_map, order_map_grid,
};

use crate::figures::{self, db_label};
use crate::study::{Column, FigureFormat, StudyError, Table, positive, write_study_dir};
use epicycle_analysis as an;
use epicycle_io as eio;
use epicycle_params::Config;
use epicycle_plot as plot;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The default match tolerance of an expected line, in resolution bins (`fs / samples`):
/// the main-lobe half width of the Hann window, within which a peak is the line itself.
pub const TOLERANCE_BINS: f64 = 2.0;
/// Mesh harmonics n of the line tables (n f_m).
pub const MESH_HARMONICS: u32 = 3;
/// Sideband orders k of the line tables (f_e ± k f_r, n f_m ± k f_c, f_e ± k f_fault).
pub const SIDEBAND_ORDERS: u32 = 2;
/// Harmonics of the supply frequency in the current table (k f_e).
pub const SUPPLY_HARMONICS: u32 = 3;
/// Most peaks a caller may ask for.
pub const MAX_PEAKS: usize = 10_000;

/// Which kind of signal the line table is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SignalKind {
    /// A motor current: supply harmonics, its sidebands of the rotor, mesh and fault
    /// frequencies.
    Current,
    /// A vibration (or any mechanical quantity): rotation, mesh harmonics, their carrier
    /// sidebands and the fault frequencies.
    Vibration,
}

impl SignalKind {
    /// The kind of a channel from its unit (`A`: current) or, without one, its name
    /// (`i_...`: current); anything else is taken for a vibration.
    pub fn of(name: &str, unit: &str) -> Self {
        if unit == "A" || (unit.is_empty() && name.starts_with("i_")) {
            SignalKind::Current
        } else {
            SignalKind::Vibration
        }
    }
}

impl std::str::FromStr for SignalKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "current" => Ok(SignalKind::Current),
            "vibration" => Ok(SignalKind::Vibration),
            other => Err(format!(
                "unknown signal kind `{other}`: use current or vibration"
            )),
        }
    }
}

/// The gear set and motor the expected lines come from, and the operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsOptions {
    /// Speed of the sun (motor) shaft [rpm].
    pub rpm: f64,
    /// Supply (stator) frequency [Hz], for the current lines.
    pub supply_hz: Option<f64>,
    /// Slip [-] (with `pole_pairs`, gives the supply frequency when `supply_hz` is `None`).
    pub slip: Option<f64>,
    /// Match tolerance [Hz] (`None`: [`TOLERANCE_BINS`] resolution bins).
    pub tolerance_hz: Option<f64>,
    /// Table for this kind of signal (`None`: from the channel, [`SignalKind::of`]).
    pub signal_kind: Option<SignalKind>,
    /// Tooth counts and planets.
    pub teeth: an::GearTeeth,
    /// Motor pole pairs.
    pub pole_pairs: u32,
    /// Sun bearing geometry (`None`: no bearing lines).
    pub bearing: Option<an::BearingGeometry>,
}

impl KinematicsOptions {
    /// The gear set, motor and sun bearing of `cfg` at `rpm`.
    pub fn from_config(cfg: &Config, rpm: f64) -> Self {
        KinematicsOptions {
            rpm,
            supply_hz: None,
            slip: None,
            tolerance_hz: None,
            signal_kind: None,
            teeth: an::GearTeeth {
                sun: cfg.gear.sun.teeth,
                planet: cfg.gear.planet.teeth,
                ring: cfg.gear.ring.teeth,
                planets: cfg.planets.count,
            },
            pole_pairs: cfg.motor.pole_pairs,
            bearing: BearingOptions::sun_bearing(cfg).map(|b| b.geometry),
        }
    }
}

/// Options of the analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalyzeOptions {
    /// Window of the spectra.
    pub window: an::Window,
    /// Analysis band [Hz]: zoomed (chirp-z) spectrum and peak search in the band, and the
    /// band-pass of the envelope.
    pub band_hz: Option<(f64, f64)>,
    /// Compute the envelope spectrum.
    pub envelope: bool,
    /// Compute the short-time Fourier transform.
    pub stft: bool,
    /// STFT frame length [samples] (`None`: about 0.25 s, a power of two).
    pub segment: Option<usize>,
    /// Number of strongest peaks to list (at most [`MAX_PEAKS`]).
    pub peaks: usize,
    /// The expected lines (`None`: no line table).
    pub kinematics: Option<KinematicsOptions>,
    /// Compute the fast kurtogram and the envelope spectrum of its best band.
    pub kurtogram: bool,
    /// Deepest kurtogram level (`None`: `floor(log2 N) - 7`, at most 8).
    pub kurtogram_levels: Option<usize>,
    /// The bearing whose lines are marked in the kurtogram's envelope spectrum (`None`: the
    /// sun bearing of `kinematics`, if any).
    pub bearing: Option<BearingOptions>,
    /// Where the shaft speed of the TSA, the order analysis and the bearing lines comes
    /// from (`None`: the constant speed of `kinematics`, else a scalar of the file whose
    /// name ends in `RPM`, as CWRU's `X130RPM`).
    pub shaft: Option<ShaftSpeed>,
    /// Compute the time-synchronous average (and, if asked, the gear indicators).
    pub tsa: Option<TsaChoice>,
    /// The trending baseline of the indicators' NA4 and NB4 (`None`: each record
    /// normalised by itself).
    pub baseline: Option<BaselineSource>,
    /// Compute the order spectrum and the order map.
    pub order: bool,
    /// Compute the real and power cepstra.
    pub cepstrum: bool,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            window: an::Window::Hann,
            band_hz: None,
            envelope: false,
            stft: false,
            segment: None,
            peaks: 10,
            kinematics: None,
            kurtogram: false,
            kurtogram_levels: None,
            bearing: None,
            shaft: None,
            tsa: None,
            baseline: None,
            order: false,
            cepstrum: false,
        }
    }
}

/// One row per peak of the text summary: frequency, amplitude and level.
fn write_peaks(o: &mut String, peaks: &[PeakOut]) {
    use std::fmt::Write as _;
    for p in peaks {
        let _ = writeln!(
            o,
            "  {:>12.4} Hz  {:>12.5e}  {:>8.2} dB",
            p.freq_hz, p.amplitude, p.amplitude_db
        );
    }
}

/// A peak as reported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeakOut {
    /// Frequency [Hz].
    pub freq_hz: f64,
    /// Amplitude [signal unit].
    pub amplitude: f64,
    /// Amplitude [dB re 1 signal unit].
    pub amplitude_db: f64,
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

/// Bearing defect frequencies of the sun bearing (inner ring on the sun, outer fixed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BearingLines {
    /// Cage (fundamental train) frequency [Hz].
    pub cage_hz: f64,
    /// Ball pass frequency, outer race [Hz] (also the varying-compliance frequency).
    pub outer_race_hz: f64,
    /// Ball pass frequency, inner race [Hz].
    pub inner_race_hz: f64,
}

/// The expected lines and their match.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Kinematics {
    /// Sun speed [rpm].
    pub rpm: f64,
    /// The characteristic frequencies.
    pub table: an::FrequencyTable,
    /// Sun bearing defect frequencies, when the bearing is modelled.
    pub bearing: Option<BearingLines>,
    /// Which table `matches` is.
    pub signal_kind: SignalKind,
    /// Match tolerance [Hz].
    pub tolerance_hz: f64,
    /// Lines found.
    pub found: usize,
    /// Lines expected (in the analysed band).
    pub expected: usize,
    /// One row per line, each frequency once, lowest first.
    pub matches: Vec<an::LineMatch>,
    /// What the table lacks and why (empty: nothing).
    pub note: String,
}

/// STFT dimensions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StftOut {
    /// Frame length [samples].
    pub segment_len: usize,
    /// Hop [samples].
    pub hop: usize,
    /// Frames.
    pub frames: usize,
    /// Line spacing [Hz].
    pub df_hz: f64,
}

/// What `epicycle analyze --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalyzeReport {
    /// The file analysed (empty for an array).
    pub file: String,
    /// Channel analysed.
    pub channel: String,
    /// Its unit (empty: unknown).
    pub unit: String,
    /// The channels of the file.
    pub channels: Vec<String>,
    /// Sampling rate [Hz].
    pub fs_hz: f64,
    /// Samples.
    pub samples: usize,
    /// Duration [s].
    pub duration_s: f64,
    /// Window.
    pub window: an::Window,
    /// Resolution `fs / samples` [Hz].
    pub resolution_hz: f64,
    /// Analysis band [Hz].
    pub band_hz: Option<(f64, f64)>,
    /// Time-domain indices.
    pub indices: an::TimeIndices,
    /// Strongest peaks.
    pub peaks: Vec<PeakOut>,
    /// Expected lines.
    pub kinematics: Option<Kinematics>,
    /// Strongest envelope-spectrum peaks.
    pub envelope_peaks: Option<Vec<PeakOut>>,
    /// STFT dimensions.
    pub stft: Option<StftOut>,
    /// The fast kurtogram's best band, its envelope spectrum and the bearing lines.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kurtogram: Option<KurtogramOut>,
    /// The time-synchronous average.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tsa: Option<TsaOut>,
    /// The gear indicators of the average.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub indicators: Option<IndicatorsOut>,
    /// The planetary windowed TSA (with its averages' indicators, when asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub planetary_tsa: Option<PlanetaryTsaOut>,
    /// The order spectrum and map.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub order: Option<OrderOut>,
    /// The cepstrum's strongest rahmonics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cepstrum: Option<CepstrumOut>,
    /// Figures written by [`Analysis::write`].
    pub figures: Vec<String>,
}

/// The result of [`analyze`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The summary.
    pub summary: AnalyzeReport,
    /// The signal analysed.
    pub signal: eio::Signal,
    /// The spectrum of peaks and figure (the zoom over the band, else the full one).
    pub spectrum: an::Spectrum,
    /// Envelope spectrum.
    pub envelope: Option<an::Spectrum>,
    /// STFT.
    pub stft: Option<an::Stft>,
    /// Kurtogram, TSA, order and cepstrum results.
    pub cm: CmData,
}

/// Analyse channel `channel` (`None`: the first) of the signal file `path`; `fs_hz` is
/// needed for files without a time base (MAT, CSV without a time column).
pub fn analyze_file(
    path: &Path,
    channel: Option<&str>,
    fs_hz: Option<f64>,
    opts: &AnalyzeOptions,
) -> Result<Analysis, StudyError> {
    let mut set = eio::read_signals_for(path, fs_hz, channel)?;
    let sig_name = set.channel(channel, path)?.name.clone();
    // a channel of the file named as the shaft speed: its samples
    let mut opts = opts.clone();
    let named = |option: &str, name: &str| -> Result<Vec<f64>, StudyError> {
        match set.get(name) {
            Some(s) => Ok(s.samples.clone()),
            None => Err(StudyError::argument(
                option,
                name,
                format!("no channel `{name}` in {}", path.display()),
                format!("give one of: {}", set.names().join(", ")),
            )),
        }
    };
    let original = opts.shaft.clone();
    opts.shaft = match opts.shaft.take() {
        Some(ShaftSpeed::TachoChannel {
            channel,
            pulses_per_rev,
        }) => Some(ShaftSpeed::Tacho {
            samples: named("tacho", &channel)?,
            pulses_per_rev,
        }),
        Some(ShaftSpeed::SpeedChannel { channel }) => Some(ShaftSpeed::Speed {
            rpm: named("speed_channel", &channel)?,
        }),
        other => other,
    };
    // a baseline file: the same channel and the same shaft-speed channel
    if let Some(BaselineSource::File(bp)) = &opts.baseline {
        let unreadable = |e: String| {
            StudyError::argument(
                "baseline",
                bp.display(),
                e,
                "give a signal file of a healthy run with the signal's channel",
            )
        };
        let bset = eio::read_signals_for(bp, fs_hz, Some(&sig_name))
            .map_err(|e| unreadable(e.to_string()))?;
        let bsig = bset
            .channel(Some(&sig_name), bp)
            .map_err(|e| unreadable(e.to_string()))?;
        if (bsig.fs_hz - set.fs_hz).abs() > 1e-9 * set.fs_hz {
            return Err(StudyError::argument(
                "baseline",
                bp.display(),
                format!(
                    "sampled at {} Hz, the signal at {} Hz",
                    bsig.fs_hz, set.fs_hz
                ),
                "give a baseline record of the same channel at the signal's rate",
            ));
        }
        let bnamed = |option: &str, name: &str| -> Result<Vec<f64>, StudyError> {
            match bset.get(name) {
                Some(s) => Ok(s.samples.clone()),
                None => Err(StudyError::argument(
                    option,
                    name,
                    format!("no channel `{name}` in the baseline {}", bp.display()),
                    "give a baseline file with the same channels as the signal's",
                )),
            }
        };
        let shaft = match &original {
            Some(ShaftSpeed::TachoChannel {
                channel,
                pulses_per_rev,
            }) => Some(ShaftSpeed::Tacho {
                samples: bnamed("tacho", channel)?,
                pulses_per_rev: *pulses_per_rev,
            }),
            Some(ShaftSpeed::SpeedChannel { channel }) => Some(ShaftSpeed::Speed {
                rpm: bnamed("speed_channel", channel)?,
            }),
            _ => None,
        };
        opts.baseline = Some(BaselineSource::Samples {
            samples: bsig.samples.clone(),
            shaft,
        });
    }
    // a scalar such as CWRU's `X130RPM`: the speed when no other is given
    let file_rpm = set
        .scalars
        .iter()
        .find(|(n, v)| n.to_ascii_uppercase().ends_with("RPM") && v.is_finite() && *v > 0.0)
        .cloned();
    // the signal moved out of the set, not copied: the analysis holds the record once
    let channels = set.names();
    let index = set
        .signals
        .iter()
        .position(|s| s.name == sig_name)
        .unwrap_or_default();
    let sig = set.signals.swap_remove(index);
    drop(set);
    let mut a = analyze_inner(sig, &opts, file_rpm)?;
    a.summary.file = path.display().to_string();
    a.summary.channels = channels;
    Ok(a)
}

/// Analyse the samples `x` taken at `fs_hz` (a channel `signal` without unit).
pub fn analyze(x: &[f64], fs_hz: f64, opts: &AnalyzeOptions) -> Result<Analysis, StudyError> {
    let sig = eio::Signal {
        name: "signal".into(),
        unit: String::new(),
        fs_hz,
        samples: x.to_vec(),
    };
    analyze_inner(sig, opts, None)
}

/// Analyse `sig` (its name and unit label the figures and choose the line table).
pub fn analyze_signal(sig: &eio::Signal, opts: &AnalyzeOptions) -> Result<Analysis, StudyError> {
    analyze_inner(sig.clone(), opts, None)
}

/// [`analyze_signal`] with the file's speed scalar (name, rpm), if any.
fn analyze_inner(
    sig: eio::Signal,
    opts: &AnalyzeOptions,
    file_rpm: Option<(String, f64)>,
) -> Result<Analysis, StudyError> {
    let fs = positive("fs_hz", sig.fs_hz, "Hz")?;
    let x = &sig.samples;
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
        cm::check_levels(opts.kurtogram_levels, x.len())?;
    }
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
    let env = if opts.envelope {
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
    };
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

/// The kurtogram, TSA and indicators, order analysis and cepstrum of `a.signal`, as
/// `opts` asks, into `a`.
fn condition_monitoring(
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
    let indicators = opts.tsa.as_ref().is_some_and(|t| t.indicators);
    let base = match (&opts.baseline, indicators) {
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
    };
    let base = base.as_ref().map(|(x, a)| (*x, a.as_slice()));
    // the angle grid of the TSA and the order analysis, checked before it is allocated
    if let Some((ang, source, _)) = &angle {
        let option = match source.as_str() {
            "tacho" => "tacho",
            "speed" => "speed",
            _ => "rpm",
        };
        let grid = cm::angle_grid(ang, fs, opts.tsa.as_ref(), opts.order, option)?;
        check_memory(&memory::Request {
            n: x.len(),
            inputs: input_samples(opts),
            opts,
            zoom_points: a.summary.band_hz.map(|_| a.spectrum.len()),
            stft: a.stft.as_ref().map(|s| (s.n_frames(), s.n_bins)),
            grid: Some(grid),
        })?;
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

/// Samples the analysis holds besides the record: a shaft speed or tachometer record,
/// a baseline record and its own.
fn input_samples(opts: &AnalyzeOptions) -> usize {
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
fn stft_size(n: usize, o: &an::StftOptions) -> (usize, usize) {
    if o.hop == 0 || n < o.segment_len {
        return (0, 0);
    }
    ((n - o.segment_len) / o.hop + 1, o.segment_len / 2 + 1)
}

/// The estimated peak of `r` within the memory limit, or the error naming both.
fn check_memory(r: &memory::Request) -> Result<(), StudyError> {
    let (bytes, stage) = memory::peak_bytes(r);
    eio::limits::check_peak(
        &format!("the analysis of {} samples (at {stage})", r.n),
        bytes,
    )?;
    Ok(())
}

fn prev_pow2(n: usize) -> usize {
    if n == 0 {
        0
    } else {
        1 << (usize::BITS - 1 - n.leading_zeros())
    }
}

/// `k sym` (`sym` for k = 1).
fn term(k: u32, sym: &str) -> String {
    if k == 1 {
        sym.to_string()
    } else {
        format!("{k} {sym}")
    }
}

/// The expected lines of a signal of `kind` at the operating point `t`: each frequency
/// once (lines that coincide share a row, their names joined by ` = `), lowest first.
/// Differences are written the way round that is positive (`f_m - f_e` when `f_m > f_e`).
pub fn line_table(t: &an::FrequencyTable, kind: SignalKind) -> Vec<an::ExpectedLine> {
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

fn kinematics(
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

/// The label of a dB axis: re 1 of the signal's unit, or saying the unit is unknown.
fn db_axis(unit: &str) -> String {
    if unit.is_empty() {
        "amplitude [dB re 1 signal unit; the file names none]".into()
    } else {
        db_label(unit)
    }
}

impl Analysis {
    /// The tables: `spectrum` (frequency, amplitude) and, when computed, `envelope`,
    /// `kurtogram_envelope` (frequency, amplitude), `tsa` (angle [rev], average, residual,
    /// difference over one revolution), `order` (order, amplitude) and `cepstrum`
    /// (quefrency [s], real and power cepstra over the first half of the record).
    pub fn tables(&self) -> Vec<Table> {
        let unit = &self.signal.unit;
        let spec = |name: &str, s: &an::Spectrum| Table {
            name: name.into(),
            columns: vec![
                Column::new("frequency_hz", "Hz", s.frequencies_hz()),
                Column::new("amplitude", unit.clone(), s.amplitude.clone()),
            ],
        };
        let mut t = vec![spec("spectrum", &self.spectrum)];
        if let Some(e) = &self.envelope {
            t.push(spec("envelope", e));
        }
        if let Some(e) = &self.cm.kurtogram_envelope {
            t.push(spec("kurtogram_envelope", e));
        }
        if let Some((a, r, d)) = &self.cm.tsa {
            let s = a.samples_per_rev as f64;
            t.push(Table {
                name: "tsa".into(),
                columns: vec![
                    Column::new(
                        "angle_rev",
                        "rev",
                        (0..a.average.len()).map(|j| j as f64 / s).collect(),
                    ),
                    Column::new("average", unit.clone(), a.average.clone()),
                    Column::new("residual", unit.clone(), r.clone()),
                    Column::new("difference", unit.clone(), d.clone()),
                ],
            });
        }
        if let Some(w) = &self.cm.planetary_tsa {
            let q = w.samples_per_tooth as f64;
            let pos = |n: usize| (0..n).map(|j| j as f64 / q).collect::<Vec<f64>>();
            t.push(Table {
                name: "planetary_tsa_sun".into(),
                columns: vec![
                    Column::new("tooth", "tooth", pos(w.sun.len())),
                    Column::new("sun", unit.clone(), w.sun.clone()),
                ],
            });
            let n = w.planets.first().map_or(0, Vec::len);
            let mut columns = vec![Column::new("tooth", "tooth", pos(n))];
            for (i, p) in w.planets.iter().enumerate() {
                columns.push(Column::new(
                    format!("planet_{}", i + 1),
                    unit.clone(),
                    p.clone(),
                ));
            }
            t.push(Table {
                name: "planetary_tsa_planets".into(),
                columns,
            });
        }
        if let Some(o) = &self.cm.order {
            t.push(Table {
                name: "order".into(),
                columns: vec![
                    Column::new(
                        "order",
                        "-",
                        (0..o.amplitude.len()).map(|k| o.order(k)).collect(),
                    ),
                    Column::new("amplitude", unit.clone(), o.amplitude.clone()),
                ],
            });
        }
        if let Some((real, power)) = &self.cm.cepstrum {
            let n = real.values.len() / 2 + 1;
            t.push(Table {
                name: "cepstrum".into(),
                columns: vec![
                    Column::new(
                        "quefrency_s",
                        "s",
                        (0..n).map(|k| real.quefrency_s(k)).collect(),
                    ),
                    Column::new("real", "", real.values[..n].to_vec()),
                    Column::new("power", "", power.values[..n].to_vec()),
                ],
            });
        }
        t
    }

    /// Draw the figures into the folder `dir` in each of `formats`: waveform, spectrum
    /// (expected lines marked), envelope spectrum (fault and bearing lines marked) and
    /// spectrogram when computed; complete or absent, replacing only an earlier `analyze`
    /// folder or an empty one unless `force`. The files are recorded in the summary and
    /// returned.
    pub fn write(
        &mut self,
        dir: &Path,
        formats: &[FigureFormat],
        force: bool,
    ) -> Result<Vec<String>, StudyError> {
        if formats.is_empty() {
            return Err(StudyError::argument(
                "formats",
                "[]",
                "no figure format: nothing would be written",
                "give png, svg or both",
            ));
        }
        let files = write_study_dir(dir, "analyze", force, |tmp| {
            let mut files = Vec::new();
            for f in formats {
                self.draw(tmp, f.ext(), &mut files)?;
            }
            Ok(files.into_iter().map(PathBuf::from).collect())
        })?;
        self.summary.figures = files.clone();
        Ok(files)
    }

    fn draw(&self, dir: &Path, ext: &str, figures: &mut Vec<String>) -> Result<(), StudyError> {
        let sig = &self.signal;
        let spec = &self.spectrum;
        let kin = self.summary.kinematics.as_ref();
        let name = &sig.name;
        let unit = if sig.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", sig.unit)
        };
        let out = |p: &PathBuf, e: plot::PlotError| StudyError::output(p, e);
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
        .map_err(|e| out(&p, e))?;
        push(p);

        let markers: Vec<plot::Marker> = kin
            .map(|k| {
                k.matches
                    .iter()
                    .filter(|m| match k.signal_kind {
                        // the supply harmonics and its mesh sidebands
                        SignalKind::Current => {
                            m.kind == an::LineKind::Supply
                                || (m.name.contains("f_m") && !m.name.contains(",fault"))
                        }
                        // all but the carrier sidebands
                        SignalKind::Vibration => m.kind != an::LineKind::VibrationSideband,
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
            Some(k) if spec.f0_hz == 0.0 && !k.matches.is_empty() => {
                let f_hi = k.matches.iter().map(|m| m.expected_hz).fold(0.0, f64::max) * 1.15;
                spec.index_of(f_hi).map(|i| i + 1).unwrap_or(spec.len())
            }
            _ => spec.len(),
        };
        let db: Vec<f64> = spec.amplitude_db(1.0)[..n_show].to_vec();
        let freqs: Vec<f64> = spec.frequencies_hz()[..n_show].to_vec();
        // the floor under the finite top (an overflowed line is drawn at the top)
        let top = db
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(f64::NEG_INFINITY, f64::max);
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
            &plot::Figure::new(title, "frequency [Hz]", db_axis(&sig.unit)),
            &freqs,
            &db,
            &markers,
            Some(top - 120.0),
        )
        .map_err(|e| out(&p, e))?;
        push(p);

        if let Some(e) = &self.envelope {
            let mut env_markers: Vec<(String, f64)> = Vec::new();
            if let Some(k) = kin {
                let t = &k.table;
                env_markers.extend([
                    ("f_sun".to_string(), t.sun_hz),
                    ("f_sun,fault".into(), t.sun_fault_hz),
                    ("f_planet,fault".into(), t.planet_fault_hz),
                    ("2 f_planet,fault".into(), t.planet_fault_both_hz),
                    ("f_planet_pass".into(), t.planet_pass_hz),
                ]);
                if let Some(b) = &k.bearing {
                    env_markers.extend([
                        ("bearing cage".to_string(), b.cage_hz),
                        ("bearing outer race".into(), b.outer_race_hz),
                        ("bearing inner race".into(), b.inner_race_hz),
                    ]);
                }
            }
            let fmax = kin
                .map(|k| {
                    let b = k.bearing.map_or(0.0, |b| 1.2 * b.inner_race_hz);
                    (3.0 * k
                        .table
                        .sun_fault_hz
                        .max(k.table.planet_fault_both_hz)
                        .max(k.table.sun_hz))
                    .max(b)
                })
                .unwrap_or(500.0)
                .max(50.0)
                .min(sig.fs_hz / 2.0);
            let n = e.index_of(fmax).unwrap_or(e.len().saturating_sub(1)) + 1;
            let n = n.min(e.len());
            let freqs: Vec<f64> = (0..n).map(|k| e.freq_hz(k)).collect();
            let env_markers: Vec<plot::Marker> = env_markers
                .into_iter()
                .filter(|m| m.1 > 0.0 && m.1 <= fmax)
                .map(|(label, x)| plot::Marker { x, label })
                .collect();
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
            .map_err(|e| out(&p, e))?;
            push(p);
        }

        if let Some(s) = &self.stft {
            let p = dir.join(format!("spectrogram.{ext}"));
            figures::spectrogram(
                &p,
                &plot::Figure::new(format!("Spectrogram: {name}"), "time [s]", "frequency [Hz]"),
                s,
                &sig.unit,
                None,
            )
            .map_err(|e| out(&p, e))?;
            push(p);
        }
        self.draw_cm(dir, ext, &mut push)
    }

    /// The figures of the condition-monitoring results: kurtogram map and its band's
    /// envelope spectrum (bearing lines marked), TSA with residual and difference, order
    /// spectrum and order map, cepstrum.
    fn draw_cm(
        &self,
        dir: &Path,
        ext: &str,
        push: &mut dyn FnMut(PathBuf),
    ) -> Result<(), StudyError> {
        let sig = &self.signal;
        let name = &sig.name;
        let unit = if sig.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", sig.unit)
        };
        let out = |p: &PathBuf, e: plot::PlotError| StudyError::output(p, e);
        if let (Some(k), Some(env), Some(ko)) = (
            &self.cm.kurtogram,
            &self.cm.kurtogram_envelope,
            &self.summary.kurtogram,
        ) {
            let m = kurtogram_map(k);
            // the heat map draws its "frames" across and its "bins" up: frequency cells
            // across, level rows up, finest level at the top
            let rows = m.rows.len();
            let mut vals = Vec::with_capacity(m.values.len());
            for c in 0..m.columns.len() {
                for r in 0..rows {
                    vals.push(m.values[r * m.columns.len() + c]);
                }
            }
            let finite = || vals.iter().copied().filter(|v| v.is_finite());
            let vmax = finite().fold(f64::NEG_INFINITY, f64::max);
            let vmin = finite().fold(f64::INFINITY, f64::min);
            let h = plot::Heatmap {
                times_s: &m.columns,
                df_hz: 1.0,
                n_bins: rows,
                values_db: &vals,
                max_freq_hz: None,
                range_db: (vmax - vmin).max(1e-9),
            };
            let b = &ko.best;
            let p = dir.join(format!("kurtogram.{ext}"));
            let levels: Vec<String> = m.rows.iter().map(|l| format!("{l:.1}")).collect();
            plot::spectrogram(
                &p,
                &plot::Figure::new(
                    format!(
                        "Fast kurtogram: {name}; best band {:.0} Hz wide at {:.0} Hz (level {:.1}), kurtosis {:.2}",
                        b.bandwidth_hz, b.centre_hz, b.level, b.kurtosis
                    ),
                    "frequency [Hz]",
                    format!("level row ({} ...)", levels[..levels.len().min(5)].join(", ")),
                ),
                &h,
                "kurtosis of the complex envelope [-]",
            )
            .map_err(|e| out(&p, e))?;
            push(p);

            let fmax = ko
                .bearing
                .as_ref()
                .map(|br| 3.3 * br.frequencies.bpfi_hz.max(2.0 * br.frequencies.bsf_hz))
                .unwrap_or(500.0)
                .min(sig.fs_hz / 2.0);
            let n = (env.index_of(fmax).unwrap_or(env.len().saturating_sub(1)) + 1).min(env.len());
            let freqs: Vec<f64> = (0..n).map(|k| env.freq_hz(k)).collect();
            let markers: Vec<plot::Marker> = ko
                .bearing
                .iter()
                .flat_map(|br| {
                    br.lines.iter().flat_map(|l| {
                        (1..=3).map(move |h| plot::Marker {
                            x: h as f64 * l.expected_hz,
                            label: if h == 1 {
                                l.name.clone()
                            } else {
                                format!("{h}x {}", l.name)
                            },
                        })
                    })
                })
                .filter(|m| m.x <= fmax)
                .collect();
            let p = dir.join(format!("kurtogram_envelope.{ext}"));
            plot::envelope_spectrum(
                &p,
                &plot::Figure::new(
                    format!(
                        "Envelope spectrum of {name} in {:.0}..{:.0} Hz (kurtogram band){}",
                        b.lo_hz,
                        b.hi_hz,
                        ko.bearing
                            .as_ref()
                            .map(|br| format!(", {} lines at {:.0} rpm", br.name, br.rpm))
                            .unwrap_or_default()
                    ),
                    "frequency [Hz]",
                    format!("envelope amplitude{unit}"),
                ),
                &freqs,
                &env.amplitude[..n],
                &markers,
                None,
            )
            .map_err(|e| out(&p, e))?;
            push(p);
        }
        if let (Some((a, r, d)), Some(t)) = (&self.cm.tsa, &self.summary.tsa) {
            let s = a.samples_per_rev as f64;
            let ang: Vec<f64> = (0..a.average.len()).map(|j| j as f64 / s).collect();
            fn panel<'a>(
                title: &str,
                y_label: &str,
                x: &'a [f64],
                y: &'a [f64],
                c: (u8, u8, u8),
            ) -> plot::Panel<'a> {
                plot::Panel {
                    title: title.to_string(),
                    ..plot::Panel::new(
                        y_label,
                        vec![plot::Series::new("", x, y, plot::Style::Line(1)).colour(c)],
                    )
                }
            }
            let yl = format!("{name}{unit}");
            let p = dir.join(format!("tsa.{ext}"));
            plot::panels(
                &p,
                &plot::Figure {
                    height: 900,
                    ..plot::Figure::new(
                        format!(
                            "Time-synchronous average of {name}: {} revolutions at {:.1} rpm, Z = {}",
                            t.revolutions, t.mean_rpm, t.teeth
                        ),
                        "shaft angle [rev]",
                        "",
                    )
                },
                &[
                    panel("average", &yl, &ang, &a.average, (20, 70, 160)),
                    panel(
                        "residual (shaft and mesh orders removed)",
                        &yl,
                        &ang,
                        r,
                        (214, 39, 40),
                    ),
                    panel(
                        "difference (their first sidebands removed as well)",
                        &yl,
                        &ang,
                        d,
                        (44, 160, 44),
                    ),
                ],
            )
            .map_err(|e| out(&p, e))?;
            push(p);
        }
        if let (Some(w), Some(po)) = (&self.cm.planetary_tsa, &self.summary.planetary_tsa) {
            let q = w.samples_per_tooth as f64;
            let pos = |n: usize| (0..n).map(|j| j as f64 / q).collect::<Vec<f64>>();
            let yl = format!("{name}{unit}");
            let mut xs = vec![pos(w.sun.len())];
            xs.extend(w.planets.iter().map(|p| pos(p.len())));
            let ys: Vec<&[f64]> = std::iter::once(w.sun.as_slice())
                .chain(w.planets.iter().map(Vec::as_slice))
                .collect();
            let colours = [(214, 39, 40), (20, 70, 160), (44, 160, 44), (148, 103, 189)];
            // one chart per gear, each on its own axis: one revolution of that gear
            let rows: Vec<Vec<plot::Chart>> = po
                .averages
                .iter()
                .zip(xs.iter().zip(&ys))
                .enumerate()
                .map(|(i, (a, (x, y)))| {
                    vec![plot::Chart {
                        title: format!("{} (Z = {}), one revolution", a.name, a.teeth),
                        ..plot::Chart::new(
                            "tooth position (in the order the teeth mesh)",
                            yl.as_str(),
                            vec![
                                plot::Series::new("", x, y, plot::Style::Line(1))
                                    .colour(colours[i % colours.len()]),
                            ],
                        )
                    }]
                })
                .collect();
            let p = dir.join(format!("planetary_tsa.{ext}"));
            plot::chart_grid(
                &p,
                &plot::Figure {
                    height: 260 * rows.len() as u32 + 120,
                    ..plot::Figure::new(
                        format!(
                            "Planetary windowed TSA of {name}: {} carrier revolutions at {:.1} rpm, Hann window {:.1} mesh periods",
                            po.carrier_revolutions, po.mean_carrier_rpm, po.window_teeth
                        ),
                        "",
                        "",
                    )
                },
                &rows,
            )
            .map_err(|e| out(&p, e))?;
            push(p);
        }
        if let (Some(o), Some(map), Some(oo)) =
            (&self.cm.order, &self.cm.order_map, &self.summary.order)
        {
            // orders up to 1.5 times the strongest peak's (at least 10), below Nyquist
            let omax = (1.5 * oo.peaks.iter().map(|p| p.order).fold(10.0, f64::max))
                .min(o.samples_per_rev as f64 / 2.0);
            let n = ((omax / o.d_order).floor() as usize + 1).min(o.amplitude.len());
            let orders: Vec<f64> = (0..n).map(|k| o.order(k)).collect();
            let db: Vec<f64> = o.amplitude[..n]
                .iter()
                .map(|&v| an::to_db(v, 1.0))
                .collect();
            // the floor under the finite top (an overflowed line is drawn at the top)
            let top = db
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            let p = dir.join(format!("order.{ext}"));
            plot::spectrum(
                &p,
                &plot::Figure::new(
                    format!(
                        "Order spectrum: {name} ({} revolutions, {} samples per revolution)",
                        o.revolutions, o.samples_per_rev
                    ),
                    "order [cycles per revolution]",
                    db_axis(&sig.unit),
                ),
                &orders,
                &db,
                &[],
                Some(top - 120.0),
            )
            .map_err(|e| out(&p, e))?;
            push(p);
            let grid = order_map_grid(map);
            // across: the frames' speeds when they rise (a run-up), else the frame number
            let rising = grid.rows.windows(2).all(|w| w[1] > w[0]) && grid.rows.len() > 1;
            let across: Vec<f64> = if rising {
                grid.rows.clone()
            } else {
                (0..grid.rows.len()).map(|i| i as f64).collect()
            };
            let vals: Vec<f64> = grid.values.iter().map(|&v| an::to_db(v, 1.0)).collect();
            let h = plot::Heatmap {
                times_s: &across,
                df_hz: map.d_order,
                n_bins: map.n_orders,
                values_db: &vals,
                max_freq_hz: Some(omax),
                range_db: 80.0,
            };
            let p = dir.join(format!("order_map.{ext}"));
            plot::spectrogram(
                &p,
                &plot::Figure::new(
                    format!(
                        "Order map: {name} ({} frames of {} revolutions)",
                        oo.map_frames, oo.map_revs_per_frame
                    ),
                    if rising {
                        "shaft speed [rpm]".to_string()
                    } else {
                        format!(
                            "frame (steady speed, mean {:.1} rpm)",
                            grid.rows.iter().sum::<f64>() / grid.rows.len().max(1) as f64
                        )
                    },
                    "order [cycles per revolution]",
                ),
                &h,
                &db_axis(&sig.unit),
            )
            .map_err(|e| out(&p, e))?;
            push(p);
        }
        if let (Some((real, _)), Some(co)) = (&self.cm.cepstrum, &self.summary.cepstrum) {
            let lo = (co.min_quefrency_s / real.dq_s).round() as usize;
            let hi = real.values.len() / 2;
            if hi > lo + 1 {
                let q: Vec<f64> = (lo..hi).map(|k| real.quefrency_s(k)).collect();
                let markers: Vec<plot::Marker> = co
                    .peaks
                    .iter()
                    .take(3)
                    .map(|p| plot::Marker {
                        x: p.quefrency_s,
                        label: format!("{:.4} s ({:.2} Hz)", p.quefrency_s, p.frequency_hz),
                    })
                    .collect();
                let p = dir.join(format!("cepstrum.{ext}"));
                plot::spectrum(
                    &p,
                    &plot::Figure::new(
                        format!("Real cepstrum: {name}"),
                        "quefrency [s]",
                        "real cepstrum [-]",
                    ),
                    &q,
                    &real.values[lo..hi],
                    &markers,
                    None,
                )
                .map_err(|e| out(&p, e))?;
                push(p);
            }
        }
        Ok(())
    }
}

impl AnalyzeReport {
    /// The report as the text `epicycle analyze` prints.
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let r = self;
        let mut o = String::new();
        let _ = writeln!(
            o,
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
        let _ = writeln!(
            o,
            "  {} samples at {} Hz ({:.3} s), resolution {:.4} Hz, {} window",
            r.samples,
            r.fs_hz,
            r.duration_s,
            r.resolution_hz,
            r.window.name()
        );
        let i = &r.indices;
        let _ = writeln!(o, "indices:");
        let _ = writeln!(
            o,
            "  mean {:.6e}  RMS {:.6e}  peak {:.6e}  peak-to-peak {:.6e}",
            i.mean, i.rms, i.peak, i.peak_to_peak
        );
        let _ = writeln!(
            o,
            "  crest {:.4}  impulse {:.4}  margin {:.4}  shape {:.4}  skewness {:.4}  kurtosis {:.4}",
            i.crest_factor,
            i.impulse_factor,
            i.margin_factor,
            i.shape_factor,
            i.skewness,
            i.kurtosis
        );
        let _ = match r.band_hz {
            Some((lo, hi)) => writeln!(o, "strongest peaks in {lo}..{hi} Hz:"),
            None => writeln!(o, "strongest peaks:"),
        };
        write_peaks(&mut o, &r.peaks);
        if let Some(k) = &r.kinematics {
            let t = &k.table;
            let _ = writeln!(
                o,
                "kinematics at {} rpm (Zs {}, Zp {}, Zr {}, N {}):",
                k.rpm, t.teeth.sun, t.teeth.planet, t.teeth.ring, t.teeth.planets
            );
            let _ = writeln!(
                o,
                "  f_sun {:.4} Hz  f_carrier {:.4} Hz  f_planet rel {:.4} / abs {:.4} Hz  fm {:.4} Hz  planet pass {:.4} Hz",
                t.sun_hz,
                t.carrier_hz,
                t.planet_relative_hz,
                t.planet_absolute_hz,
                t.mesh_hz,
                t.planet_pass_hz
            );
            let _ = writeln!(
                o,
                "  faults: sun {:.4} Hz  planet {:.4} Hz (both flanks {:.4})  ring {:.4} Hz{}",
                t.sun_fault_hz,
                t.planet_fault_hz,
                t.planet_fault_both_hz,
                t.ring_fault_hz,
                t.supply_hz
                    .map(|f| format!("  supply {f:.4} Hz"))
                    .unwrap_or_default()
            );
            if let Some(b) = &k.bearing {
                let _ = writeln!(
                    o,
                    "  sun bearing: cage {:.4} Hz  outer race {:.4} Hz  inner race {:.4} Hz",
                    b.cage_hz, b.outer_race_hz, b.inner_race_hz
                );
            }
            let kind = match k.signal_kind {
                SignalKind::Current => "current",
                SignalKind::Vibration => "vibration",
            };
            let _ = writeln!(
                o,
                "  {kind} lines: {} of {} expected found within ±{:.4} Hz:",
                k.found, k.expected, k.tolerance_hz
            );
            if !k.note.is_empty() {
                let _ = writeln!(o, "  ({})", k.note);
            }
            let w = k
                .matches
                .iter()
                .map(|m| m.name.chars().count())
                .max()
                .unwrap_or(4)
                .max(22);
            let _ = writeln!(
                o,
                "  {:<w$} {:>12} {:>12} {:>9}  found",
                "line", "expected Hz", "found Hz", "dB"
            );
            for m in &k.matches {
                let _ = writeln!(
                    o,
                    "  {:<w$} {:>12.4} {:>12} {:>9}  {}",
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
            let _ = writeln!(o, "envelope spectrum peaks:");
            write_peaks(&mut o, e);
        }
        if let Some(s) = &r.stft {
            let _ = writeln!(
                o,
                "STFT: {} frames of {} samples, hop {}, {:.4} Hz lines",
                s.frames, s.segment_len, s.hop, s.df_hz
            );
        }
        r.cm_text(&mut o);
        for f in &r.figures {
            let _ = writeln!(o, "wrote {f}");
        }
        o
    }
}

impl AnalyzeReport {
    /// The text of the kurtogram, TSA, indicators, order and cepstrum sections.
    fn cm_text(&self, o: &mut String) {
        use std::fmt::Write as _;
        if let Some(k) = &self.kurtogram {
            let b = &k.best;
            let _ = writeln!(
                o,
                "kurtogram ({} levels): best band {:.2}..{:.2} Hz (centre {:.2} Hz, width {:.2} Hz, level {:.1}), kurtosis {:.4}",
                k.levels, b.lo_hz, b.hi_hz, b.centre_hz, b.bandwidth_hz, b.level, b.kurtosis
            );
            let _ = writeln!(o, "  envelope spectrum peaks in that band:");
            write_peaks(o, &k.envelope_peaks);
            if let Some(br) = &k.bearing {
                let _ = writeln!(
                    o,
                    "  {} bearing lines at {:.2} rpm ({}), within ±{:.0} %:",
                    br.name,
                    br.rpm,
                    br.rpm_source,
                    100.0 * br.tolerance
                );
                for l in &br.lines {
                    let _ = writeln!(
                        o,
                        "    {:<6} expected {:>10.4} Hz  found {:>10}  amplitude {}",
                        l.name,
                        l.expected_hz,
                        l.found_hz
                            .map(|f| format!("{f:.4} Hz"))
                            .unwrap_or_else(|| "-".into()),
                        l.amplitude
                            .map(|a| format!("{a:.5e}"))
                            .unwrap_or_else(|| "-".into())
                    );
                }
                let _ = writeln!(
                    o,
                    "  strongest bearing line: {}",
                    br.strongest.as_deref().unwrap_or("none found")
                );
            }
        }
        if let Some(t) = &self.tsa {
            let _ = writeln!(
                o,
                "TSA ({}{}): {} revolutions at {:.2} rpm, {} samples per revolution, Z = {}",
                t.source,
                t.pulses
                    .map(|p| format!(", {p} pulses"))
                    .unwrap_or_default(),
                t.revolutions,
                t.mean_rpm,
                t.samples_per_rev,
                t.teeth
            );
            let _ = writeln!(
                o,
                "  RMS: average {:.6e}  residual {:.6e}  difference {:.6e}",
                t.rms_average, t.rms_residual, t.rms_difference
            );
        }
        if let Some(i) = &self.indicators {
            let v = &i.values;
            let _ = writeln!(o, "gear indicators ({}):", i.baseline);
            for (n, x) in [
                ("FM0", v.fm0),
                ("FM4", v.fm4),
                ("NA4", v.na4),
                ("NB4", v.nb4),
                ("M6A", v.m6a),
                ("M8A", v.m8a),
                ("energy ratio", v.energy_ratio),
                ("sideband level factor", v.sideband_level_factor),
                ("residual kurtosis", v.residual_kurtosis),
            ] {
                let _ = writeln!(o, "  {n:<22} {x:>12.4}");
            }
        }
        if let Some(p) = &self.planetary_tsa {
            let _ = writeln!(
                o,
                "planetary windowed TSA ({}): {} carrier revolutions at {:.2} rpm, {} samples per mesh period, Hann window of {:.2} mesh periods, sensor at carrier angle {:.4} rev; indicators' baseline: {}",
                p.source,
                p.carrier_revolutions,
                p.mean_carrier_rpm,
                p.samples_per_tooth,
                p.window_teeth,
                p.sensor_rev,
                p.baseline
            );
            for a in &p.averages {
                let _ = write!(
                    o,
                    "  {:<10} Z = {:<4} RMS {:.6e}",
                    a.name, a.teeth, a.rms_average
                );
                if let Some(v) = &a.indicators {
                    let _ = write!(
                        o,
                        "  FM0 {:.3}  FM4 {:.3}  NA4 {:.3}  NB4 {:.3}  M6A {:.3}",
                        v.fm0, v.fm4, v.na4, v.nb4, v.m6a
                    );
                }
                let _ = writeln!(o);
            }
        }
        if let Some(r) = &self.order {
            let _ = writeln!(
                o,
                "order spectrum: {} revolutions, {} samples per revolution, order step {:.4}; map {} frames of {} revolutions",
                r.revolutions, r.samples_per_rev, r.d_order, r.map_frames, r.map_revs_per_frame
            );
            for p in &r.peaks {
                let _ = writeln!(o, "  order {:>10.4}  {:>12.5e}", p.order, p.amplitude);
            }
        }
        if let Some(c) = &self.cepstrum {
            let _ = writeln!(
                o,
                "real cepstrum peaks (quefrency >= {:.4} s):",
                c.min_quefrency_s
            );
            for p in &c.peaks {
                let _ = writeln!(
                    o,
                    "  {:>10.6} s  ({:>10.4} Hz)  {:>10.5}",
                    p.quefrency_s, p.frequency_hz, p.value
                );
            }
        }
    }
}

crate::study::impl_study!(Analysis, AnalyzeReport);
