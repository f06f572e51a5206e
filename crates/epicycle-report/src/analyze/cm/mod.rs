//! The condition-monitoring part of the analysis study: fast kurtogram with the envelope
//! spectrum of its best band and the bearing lines, time-synchronous average (residual,
//! difference) and the gear indicators, order spectrum and order map, cepstrum.
//!
//! The algorithms are `epicycle_analysis`'s; this module chooses their inputs from the
//! options (which shaft speed, which gear, which bearing), checks the options with typed
//! errors naming the option, the rule and the fix, and shapes the results into the
//! summary, the tables and the 2-D maps.

use super::PeakOut;
use crate::study::StudyError;
use epicycle_analysis as an;
use epicycle_params::Config;
use serde::Serialize;

mod compute;
pub(crate) use compute::*;
pub use compute::{kurtogram_map, order_map_grid};

/// Where the shaft angle of the TSA and the order analysis comes from. The speed is that
/// of the shaft whose gear is averaged (by default the sun: `--rpm` is the sun speed).
#[derive(Debug, Clone, PartialEq)]
pub enum ShaftSpeed {
    /// A tachometer channel of the same file, with `pulses_per_rev` pulses per revolution.
    TachoChannel {
        /// Channel name.
        channel: String,
        /// Pulses per revolution (at least 1).
        pulses_per_rev: usize,
    },
    /// Tachometer samples at the signal's rate, as many as the signal's.
    Tacho {
        /// The samples (pulses: rising crossings of the level halfway between the
        /// smallest and the largest sample).
        samples: Vec<f64>,
        /// Pulses per revolution (at least 1).
        pulses_per_rev: usize,
    },
    /// A speed channel of the same file, in rpm.
    SpeedChannel {
        /// Channel name.
        channel: String,
    },
    /// Speed samples \[rpm\] at the signal's rate, as many as the signal's.
    Speed {
        /// The speed \[rpm\], positive.
        rpm: Vec<f64>,
    },
    /// A constant speed \[rpm\].
    Constant {
        /// The speed \[rpm\].
        rpm: f64,
    },
}

/// The trending baseline of NA4 and NB4: a healthy (or the first) record of the same
/// channel, averaged like the signal; its residual and envelope variances normalise the
/// signal's (Zakrajsek 1993).
#[derive(Debug, Clone, PartialEq)]
pub enum BaselineSource {
    /// A signal file: the same channel, and the same tachometer or speed channel, are read
    /// from it (at the signal's rate).
    File(std::path::PathBuf),
    /// Samples at the signal's rate.
    Samples {
        /// The baseline record.
        samples: Vec<f64>,
        /// Its shaft speed (`None`: the signal's constant speed; a tachometer or speed
        /// channel of the signal does not apply to another record).
        shaft: Option<ShaftSpeed>,
    },
}

/// A rolling-element bearing whose fault lines are marked in the kurtogram's envelope
/// spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BearingOptions {
    /// Its name in the report (`skf-6205`, `geometry`, `sun bearing`).
    pub name: String,
    /// Its geometry.
    pub geometry: an::BearingGeometry,
}

impl BearingOptions {
    /// The SKF 6205 (the CWRU drive-end bearing).
    pub fn skf_6205() -> Self {
        BearingOptions {
            name: "skf-6205".into(),
            geometry: an::BearingGeometry::SKF_6205,
        }
    }

    /// A geometry from its elements, ball and pitch diameters \[mm\] and contact angle
    /// \[deg\] (checked when the lines are computed).
    pub fn from_mm(elements: u32, ball_mm: f64, pitch_mm: f64, angle_deg: f64) -> Self {
        BearingOptions {
            name: "geometry".into(),
            geometry: an::BearingGeometry {
                elements,
                element_diameter_m: ball_mm * 1e-3,
                pitch_diameter_m: pitch_mm * 1e-3,
                contact_angle_rad: angle_deg.to_radians(),
            },
        }
    }

    /// The sun bearing of the parameters (`None` when its model is "none").
    pub fn sun_bearing(cfg: &Config) -> Option<Self> {
        let b = &cfg.sun_bearing;
        (b.model != epicycle_params::BearingModel::None).then(|| BearingOptions {
            name: "sun bearing".into(),
            ..Self::from_mm(
                b.balls,
                b.ball_diameter_mm,
                b.pitch_diameter_mm,
                b.contact_angle_deg,
            )
        })
    }
}

impl std::str::FromStr for BearingOptions {
    type Err = String;
    /// `skf-6205`, or `N,d_mm,D_mm,angle_deg` (elements, ball and pitch diameters in mm,
    /// contact angle in degrees).
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("skf-6205") || s.eq_ignore_ascii_case("6205") {
            return Ok(Self::skf_6205());
        }
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let bad = || {
            format!(
                "unknown bearing `{s}`: give skf-6205 or N,d_mm,D_mm,angle_deg (e.g. 9,7.94,39.04,0)"
            )
        };
        if parts.len() != 4 {
            return Err(bad());
        }
        let n: u32 = parts[0].parse().map_err(|_| bad())?;
        let v: Vec<f64> = parts[1..]
            .iter()
            .map(|p| p.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| bad())?;
        let b = Self::from_mm(n, v[0], v[1], v[2]);
        // A geometry without fault frequencies is refused as it is read, not when its
        // lines are first needed.
        an::bearing_frequencies(&b.geometry, 1.0).map_err(|e| {
            format!("bearing `{s}` ({b}): {e}; give N,d_mm,D_mm,angle_deg with N >= 1, 0 < d < D and |angle| < 90")
        })?;
        Ok(b)
    }
}

impl std::fmt::Display for BearingOptions {
    /// `9 elements, d = 7.94 mm, D = 39.04 mm, contact angle 0 deg`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = &self.geometry;
        write!(
            f,
            "{} elements, d = {} mm, D = {} mm, contact angle {} deg",
            g.elements,
            g.element_diameter_m * 1e3,
            g.pitch_diameter_m * 1e3,
            g.contact_angle_rad.to_degrees()
        )
    }
}

/// The time-synchronous average: which gear, and whether to compute its indicators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TsaChoice {
    /// Teeth of the gear on the averaged shaft (its mesh order): the orders the residual
    /// and difference signals remove.
    pub teeth: u32,
    /// Compute the gear indicators of the average.
    pub indicators: bool,
    /// The planetary windowed TSA instead of the shaft's (`None`: the shaft's).
    pub planetary: Option<PlanetaryChoice>,
}

impl TsaChoice {
    /// The sun of `cfg`, without indicators.
    pub fn from_config(cfg: &Config) -> Self {
        TsaChoice {
            teeth: cfg.gear.sun.teeth,
            indicators: false,
            planetary: None,
        }
    }
}

/// The planetary windowed TSA (`epicycle_analysis::planetary_tsa`): the gear set,
/// the carrier-domain rate and the window. The shaft speed given is the sun's (as
/// `--rpm`); the carrier angle is the sun's times `Zs / (Zs + Zr)` (a fixed ring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanetaryChoice {
    /// Tooth counts and planets.
    pub teeth: an::GearTeeth,
    /// Samples per mesh period `q`.
    pub samples_per_tooth: usize,
    /// Width of the Hann window \[mesh periods\]; `None` = `Zr / N`.
    pub window_teeth: Option<f64>,
    /// Carrier angle \[rev\] (from the first sample) at which planet 1 is under the
    /// sensor.
    pub sensor_rev: f64,
}

impl PlanetaryChoice {
    /// The gear set of `cfg`, 16 samples per mesh period, the default window, the sensor
    /// at the record's carrier angle 0.
    pub fn from_config(cfg: &Config) -> Self {
        PlanetaryChoice {
            teeth: an::GearTeeth {
                sun: cfg.gear.sun.teeth,
                planet: cfg.gear.planet.teeth,
                ring: cfg.gear.ring.teeth,
                planets: cfg.planets.count,
            },
            samples_per_tooth: 16,
            window_teeth: None,
            sensor_rev: 0.0,
        }
    }
}

/// One average of the planetary windowed TSA.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetaryAverageOut {
    /// `sun` or `planet 1`, `planet 2`, ...
    pub name: String,
    /// Teeth of its gear (its mesh order in one revolution of the average).
    pub teeth: u32,
    /// Positions (samples) of one revolution of the gear.
    pub samples: usize,
    /// RMS of the average [signal unit].
    pub rms_average: f64,
    /// The gear indicators of this average (with `indicators`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub indicators: Option<an::GearIndicators>,
}

/// The planetary windowed TSA.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetaryTsaOut {
    /// Where the sun's angle comes from (`tacho`, `speed`, `rpm`, ...).
    pub source: String,
    /// Mean carrier speed over the record [rpm].
    pub mean_carrier_rpm: f64,
    /// The gear set.
    pub teeth: an::GearTeeth,
    /// Samples per mesh period.
    pub samples_per_tooth: usize,
    /// Width of the Hann window [mesh periods].
    pub window_teeth: f64,
    /// Carrier angle at which planet 1 passes the sensor [rev].
    pub sensor_rev: f64,
    /// Carrier revolutions averaged.
    pub carrier_revolutions: usize,
    /// What NA4 and NB4 are normalised by.
    pub baseline: String,
    /// The sun's average, then each planet's.
    pub averages: Vec<PlanetaryAverageOut>,
}

/// The kurtogram's best band and its envelope spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KurtogramOut {
    /// Deepest level computed.
    pub levels: usize,
    /// The band of largest kurtosis (level, index, edges, centre, width [Hz], kurtosis).
    pub best: an::KurtogramBand,
    /// Strongest peaks of the envelope spectrum in that band.
    pub envelope_peaks: Vec<PeakOut>,
    /// The bearing lines in that envelope spectrum, when a bearing and a speed are known.
    pub bearing: Option<BearingReport>,
}

/// One bearing line in the envelope spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BearingLineOut {
    /// `FTF`, `BPFO`, `BPFI` or `2 BSF` (a ball defect strikes both races).
    pub name: String,
    /// Expected frequency [Hz].
    pub expected_hz: f64,
    /// The strongest envelope peak within the tolerance, [Hz] (`None`: no peak).
    pub found_hz: Option<f64>,
    /// Its amplitude [signal unit].
    pub amplitude: Option<f64>,
}

/// The bearing lines marked in the kurtogram's envelope spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BearingReport {
    /// The bearing's name.
    pub name: String,
    /// Its geometry.
    pub geometry: an::BearingGeometry,
    /// Shaft speed [rpm].
    pub rpm: f64,
    /// Where the speed comes from (`rpm`, `tacho`, `speed`, or the file's scalar).
    pub rpm_source: String,
    /// The fault frequencies at that speed.
    pub frequencies: an::BearingFrequencies,
    /// Relative tolerance of the match [-]: the elements slip, the measured lines lie
    /// 1-2 % off (at least two resolution bins are allowed).
    pub tolerance: f64,
    /// FTF, BPFO, BPFI, 2 BSF.
    pub lines: Vec<BearingLineOut>,
    /// The name of the line with the strongest peak (`None`: none found).
    pub strongest: Option<String>,
}

/// The relative tolerance of a bearing line (the slip of the elements).
pub(crate) const BEARING_TOLERANCE: f64 = 0.02;

/// The time-synchronous average.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TsaOut {
    /// Where the shaft angle comes from (`tacho CHANNEL`, `speed CHANNEL`, `constant`).
    pub source: String,
    /// Tachometer pulses found (tacho only).
    pub pulses: Option<usize>,
    /// Mean shaft speed over the record [rpm].
    pub mean_rpm: f64,
    /// Teeth of the averaged gear.
    pub teeth: u32,
    /// Revolutions averaged.
    pub revolutions: usize,
    /// Samples per revolution.
    pub samples_per_rev: usize,
    /// RMS of the average [signal unit].
    pub rms_average: f64,
    /// RMS of the residual [signal unit].
    pub rms_residual: f64,
    /// RMS of the difference signal [signal unit].
    pub rms_difference: f64,
}

/// The gear indicators of the average.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IndicatorsOut {
    /// FM0, FM4, NA4, NB4, M6A, M8A, energy ratio, sideband level factor, residual
    /// kurtosis [-].
    #[serde(flatten)]
    pub values: an::GearIndicators,
    /// What NA4 and NB4 are normalised by.
    pub baseline: String,
}

/// The order spectrum and order map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderOut {
    /// Samples per revolution (Nyquist order: half of it).
    pub samples_per_rev: usize,
    /// Revolutions of the order spectrum.
    pub revolutions: usize,
    /// Order spacing of the spectrum.
    pub d_order: f64,
    /// Strongest orders (`freq_hz` is the order, amplitude in the signal unit).
    pub peaks: Vec<OrderPeak>,
    /// Frames of the order map.
    pub map_frames: usize,
    /// Revolutions per frame of the map.
    pub map_revs_per_frame: usize,
}

/// A peak of the order spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OrderPeak {
    /// Order [-] (cycles per revolution).
    pub order: f64,
    /// Amplitude [signal unit].
    pub amplitude: f64,
}

/// The cepstrum's strongest rahmonics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CepstrumOut {
    /// Quefrency spacing [s].
    pub dq_s: f64,
    /// Shortest quefrency searched for peaks [s] (below it lies the spectral envelope).
    pub min_quefrency_s: f64,
    /// Strongest local maxima of the real cepstrum, strongest first.
    pub peaks: Vec<CepstrumPeak>,
}

/// A peak of the real cepstrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CepstrumPeak {
    /// Quefrency [s].
    pub quefrency_s: f64,
    /// The spacing of the harmonic family it stands for, `1 / quefrency` [Hz].
    pub frequency_hz: f64,
    /// Real-cepstrum value [-].
    pub value: f64,
}

/// The shortest quefrency of the rahmonic search [s]: families spaced above 1 kHz are
/// not looked for, the low quefrencies being the spectral envelope (resonances).
pub(crate) const MIN_QUEFRENCY_S: f64 = 1e-3;

/// The condition-monitoring results kept for the tables and figures.
#[derive(Debug, Clone, Default)]
pub struct CmData {
    /// The fast kurtogram.
    pub kurtogram: Option<an::Kurtogram>,
    /// Envelope spectrum in its best band.
    pub kurtogram_envelope: Option<an::Spectrum>,
    /// TSA: the average, residual, difference (one revolution each).
    pub tsa: Option<(an::Tsa, Vec<f64>, Vec<f64>)>,
    /// The planetary windowed TSA.
    pub planetary_tsa: Option<an::PlanetaryTsa>,
    /// Order spectrum.
    pub order: Option<an::OrderSpectrum>,
    /// Order map.
    pub order_map: Option<an::OrderMap>,
    /// Real and power cepstra.
    pub cepstrum: Option<(an::Cepstrum, an::Cepstrum)>,
}

/// A 2-D map: `values[row * columns.len() + column]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Map {
    /// The row coordinates (kurtogram: level; order map: frame speed [rpm]).
    pub rows: Vec<f64>,
    /// The column coordinates (kurtogram: band centre [Hz]; order map: order).
    pub columns: Vec<f64>,
    /// Values, row-major (kurtogram: kurtosis [-]; order map: amplitude).
    pub values: Vec<f64>,
}
