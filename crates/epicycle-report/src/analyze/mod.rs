//! The analysis study (`epicycle analyze`): time indices, spectrum and its strongest peaks,
//! the expected lines of the gear set matched to the peaks (one table for the kind of
//! signal: motor current or vibration), envelope spectrum, STFT, and their figures; with
//! the condition-monitoring options also the fast kurtogram (with the bearing lines in its
//! band's envelope spectrum), the time-synchronous average with its residual, difference
//! and gear indicators, the order spectrum and order map, and the cepstrum ([`cm`]).

mod cm;
mod compute;
mod draw;
mod memory;
mod text;
pub use cm::{
    BaselineSource, BearingOptions, CepstrumOut, CmData, IndicatorsOut, KurtogramOut, Map,
    OrderOut, PlanetaryChoice, PlanetaryTsaOut, ShaftSpeed, TsaChoice, TsaOut, kurtogram_map,
    order_map_grid,
};
use compute::*;

use crate::study::{Column, FigureFormat, StudyError, Table, positive, write_study_dir};
use epicycle_analysis as an;
use epicycle_io as eio;
use epicycle_params::Config;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The default match tolerance of an expected line, in resolution bins (`fs / samples`):
/// the main-lobe half width of the Hann window, within which a peak is the line itself.
pub const TOLERANCE_BINS: f64 = 2.0;
/// Mesh harmonics n of the line tables (n f_m).
pub(crate) const MESH_HARMONICS: u32 = 3;
/// Sideband orders k of the line tables (f_e ± k f_r, n f_m ± k f_c, f_e ± k f_fault).
pub(crate) const SIDEBAND_ORDERS: u32 = 2;
/// Harmonics of the supply frequency in the current table (k f_e).
pub(crate) const SUPPLY_HARMONICS: u32 = 3;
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
}

crate::study::impl_study!(Analysis, AnalyzeReport);
