//! Measurement sensors (`[[sensors]]`): what a test rig's transducers would record, each
//! a channel of its own named after it.
//!
//! An accelerometer is fixed on the ring (or the housing it is bolted to) at an angle of
//! the fixed frame, measuring radially or tangentially. It hears each planet's ring-planet
//! mesh force through a transmission path whose gain is a window of the planet's angular
//! distance to it, and the ring body's own acceleration, through its mounted resonance,
//! the low-frequency high-pass of its discharge and AC coupling (`high_pass_hz`, 0.5 Hz
//! by default; `"none"` for a DC-coupled sensor) and its sensitivity. `docs/sensors.md` states the model; the
//! drive-train crate (`epicycle-system`, `sensors.rs`) computes it.
//!
//! An encoder of `lines_per_rev` lines on one shaft, read by a counter of `clock_hz`,
//! gives the shaft's instantaneous angular speed (rpm) by the elapsed-time method.
//!
//! A current sensor on one phase (A), a voltage sensor on the line voltage v_ab (V) and a
//! torque transducer on one of the two shafts (N m) read a signal of the drive train with
//! a gain error, an offset and a first-order low-pass of `bandwidth_hz` (none: ideal).
//!
//! The built-in parameters have two (`defaults.toml`): a radial ring accelerometer at 12
//! o'clock (`acc_top`) and a 1024-line motor encoder (`enc_motor`). A parameter file's own
//! `[[sensors]]` replace them; `sensors = []` records none.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// What a sensor is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorKind {
    /// A piezoelectric accelerometer on the ring or housing (fixed frame).
    #[default]
    Accelerometer,
    /// An incremental shaft encoder read by a counter: the instantaneous angular speed
    /// (IAS) of one shaft by the elapsed-time method, in rpm.
    Encoder,
    /// A phase current transducer (Hall effect, open or closed loop), in A.
    Current,
    /// A voltage transducer on the motor terminals' line voltage, in V.
    Voltage,
    /// A torque transducer on one of the two shafts, in N m.
    Torque,
}

impl SensorKind {
    /// Whether the sensor's output is an analog signal (filtered, with noise and an ADC),
    /// not a count read by a counter (an encoder).
    pub fn is_analog(self) -> bool {
        !matches!(self, SensorKind::Encoder)
    }

    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            SensorKind::Accelerometer => "accelerometer",
            SensorKind::Encoder => "encoder",
            SensorKind::Current => "current",
            SensorKind::Voltage => "voltage",
            SensorKind::Torque => "torque",
        }
    }
}

/// The shaft an encoder is mounted on: one of the four rotors whose angle the state
/// carries.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EncoderShaft {
    /// The motor rotor (theta_M).
    #[default]
    Motor,
    /// The sun gear (theta_s), past the motor-sun shaft.
    Sun,
    /// The carrier (theta_c), the gearbox output.
    Carrier,
    /// The load rotor (theta_L), past the carrier-load shaft.
    Load,
}

impl EncoderShaft {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            EncoderShaft::Motor => "motor",
            EncoderShaft::Sun => "sun",
            EncoderShaft::Carrier => "carrier",
            EncoderShaft::Load => "load",
        }
    }
}

/// The shaft a torque transducer is on: one of the two elastic shafts between rotors.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorqueShaft {
    /// The motor-sun shaft, between the motor rotor and the sun gear.
    #[default]
    MotorSun,
    /// The carrier-load shaft, between the carrier and the load rotor.
    CarrierLoad,
}

impl TorqueShaft {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            TorqueShaft::MotorSun => "motor-sun",
            TorqueShaft::CarrierLoad => "carrier-load",
        }
    }
}

/// The value of a sensor's `shaft` key: a rotor (what an encoder reads) or a shaft between
/// two rotors (what a torque transducer reads). Which of the two a kind takes is checked
/// with the sensor's other fields ([`Config::check`](crate::Config::check)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorShaft {
    /// A rotor: `"motor"`, `"sun"`, `"carrier"` or `"load"`.
    Rotor(EncoderShaft),
    /// A shaft: `"motor-sun"` or `"carrier-load"`.
    Shaft(TorqueShaft),
}

impl SensorShaft {
    /// Every name the key takes, rotors first.
    pub const NAMES: [&'static str; 6] = [
        "motor",
        "sun",
        "carrier",
        "load",
        "motor-sun",
        "carrier-load",
    ];

    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            SensorShaft::Rotor(r) => r.name(),
            SensorShaft::Shaft(s) => s.name(),
        }
    }
}

impl Serialize for SensorShaft {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for SensorShaft {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = String::deserialize(d)?;
        Ok(match v.as_str() {
            "motor" => SensorShaft::Rotor(EncoderShaft::Motor),
            "sun" => SensorShaft::Rotor(EncoderShaft::Sun),
            "carrier" => SensorShaft::Rotor(EncoderShaft::Carrier),
            "load" => SensorShaft::Rotor(EncoderShaft::Load),
            "motor-sun" => SensorShaft::Shaft(TorqueShaft::MotorSun),
            "carrier-load" => SensorShaft::Shaft(TorqueShaft::CarrierLoad),
            _ => return Err(serde::de::Error::unknown_variant(&v, &Self::NAMES)),
        })
    }
}

/// The motor phase a current sensor is on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Phase a.
    #[default]
    A,
    /// Phase b.
    B,
    /// Phase c.
    C,
}

impl Phase {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            Phase::A => "a",
            Phase::B => "b",
            Phase::C => "c",
        }
    }

    /// The phase's index in a, b, c order.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The terminal voltage a voltage sensor reads: the line voltages the recorder carries
/// through its analog front end (only v_ab: the phase-to-neutral voltages and the other
/// line voltages are not signals of the model's recorder).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LineVoltage {
    /// v_ab = v_a - v_b at the motor terminals.
    #[default]
    Ab,
}

impl LineVoltage {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            LineVoltage::Ab => "ab",
        }
    }
}

/// The -3 dB bandwidth of a current, voltage or torque transducer: a frequency in Hz
/// (a first-order low-pass), or `"none"` (the default) for an ideal, flat one.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Bandwidth(pub Option<f64>);

impl Serialize for Bandwidth {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        hz_or_none(self.0, s)
    }
}

impl<'de> Deserialize<'de> for Bandwidth {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Same spellings as a resonance (a number, or "none"); 0 is refused by the checks
        // (a transducer that passes nothing), not read as "none".
        let Resonance(f) = Resonance::deserialize(d)?;
        Ok(Bandwidth(f))
    }
}

/// The counter clock of an encoder: a frequency in Hz, or `"none"` (or 0) for an ideal
/// counter that timestamps every line edge exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock(pub Option<f64>);

impl Default for Clock {
    fn default() -> Self {
        Clock(Some(80e6))
    }
}

impl Serialize for Clock {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        hz_or_none(self.0, s)
    }
}

impl<'de> Deserialize<'de> for Clock {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Same spellings as a resonance; 0 is the ideal counter too.
        let Resonance(f) = Resonance::deserialize(d)?;
        Ok(Clock(f.filter(|&f| f != 0.0)))
    }
}

/// The accelerometer's measuring axis, at its own position on the ring.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SensorDirection {
    /// Along the ring's radius through the sensor, outwards positive.
    #[default]
    Radial,
    /// Along the ring's circumference at the sensor, counter-clockwise positive.
    Tangential,
}

impl SensorDirection {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            SensorDirection::Radial => "radial",
            SensorDirection::Tangential => "tangential",
        }
    }
}

/// The transmission-path window: the gain of the path from a planet's ring-planet mesh to
/// the sensor as a function of the planet's angular distance to it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PathWindow {
    /// Hann type (Feng and Zuo 2012): cos^2(pi d / (2 b)) for |d| < b, zero beyond, b =
    /// `half_width_deg`; b = 180 deg is their raised cosine (1 + cos d) / 2 over the whole
    /// revolution.
    #[default]
    Hann,
    /// Exponential with a floor: f + (1 - f) exp(-|d| / l), l = `decay_deg`, f = `floor`
    /// (the path around the ring that never goes silent).
    Exponential,
}

impl PathWindow {
    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            PathWindow::Hann => "hann",
            PathWindow::Exponential => "exponential",
        }
    }
}

/// A frequency in Hz, or `"none"`: how the frequency fields that may be absent
/// ([`Resonance`], [`Clock`], [`Bandwidth`], [`HighPass`]) are written.
fn hz_or_none<S: Serializer>(f: Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match f {
        Some(f) => s.serialize_f64(f),
        None => s.serialize_str("none"),
    }
}

/// The mounted resonance of the transducer: a frequency in Hz, or `"none"` for an ideal
/// transducer (flat response).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resonance(pub Option<f64>);

impl Default for Resonance {
    fn default() -> Self {
        Resonance(Some(25_000.0))
    }
}

impl Serialize for Resonance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        hz_or_none(self.0, s)
    }
}

impl<'de> Deserialize<'de> for Resonance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Resonance;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a frequency in Hz or \"none\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Resonance, E> {
                Ok(Resonance(Some(v)))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Resonance, E> {
                Ok(Resonance(Some(v as f64)))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Resonance, E> {
                Ok(Resonance(Some(v as f64)))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Resonance, E> {
                if v == "none" {
                    Ok(Resonance(None))
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// The low-frequency corner of the accelerometer's channel: a first-order high-pass's
/// -3 dB frequency in Hz, or `"none"` (or 0) for a DC-coupled sensor (piezoresistive or
/// MEMS, into a DC-coupled input).
///
/// A piezoelectric element's charge leaks through its insulation and the built-in
/// amplifier's bias (the discharge time constant), and an IEPE/ICP supply's coupling
/// capacitor or the acquisition's AC coupling adds another pole; one first-order corner
/// stands for both. Default 0.5 Hz: within the 0.3 to 1 Hz (-3 dB) that general-purpose
/// ICP accelerometers and AC-coupled inputs typically state, not a measured value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HighPass(pub Option<f64>);

impl Default for HighPass {
    fn default() -> Self {
        HighPass(Some(0.5))
    }
}

impl Serialize for HighPass {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        hz_or_none(self.0, s)
    }
}

impl<'de> Deserialize<'de> for HighPass {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Same spellings as a resonance; 0 is DC coupling too.
        let Resonance(f) = Resonance::deserialize(d)?;
        Ok(HighPass(f.filter(|&f| f != 0.0)))
    }
}

fn half_width_deg() -> f64 {
    180.0
}
fn decay_deg() -> f64 {
    30.0
}
fn floor() -> f64 {
    0.05
}
fn damping_ratio() -> f64 {
    0.02
}
fn sensitivity() -> f64 {
    100.0
}
fn lines_per_rev() -> u32 {
    1024
}
fn adc_bits() -> u32 {
    24
}

/// One sensor (`[[sensors]]`). Its channel is named `name` and recorded in mV (an
/// accelerometer), rpm (an encoder), A (a current sensor), V (a voltage sensor) or N m
/// (a torque transducer). The fields of the other kinds are ignored (except `phase` on a
/// voltage sensor and a shaft of the wrong sort, which are refused: they would silently
/// measure something else).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sensor {
    /// The channel's name: letters, digits and `_`, starting with a letter; unique, and
    /// not the name of another channel.
    pub name: String,
    /// What it is (`"accelerometer"`, `"encoder"`, `"current"`, `"voltage"` or
    /// `"torque"`).
    pub kind: SensorKind,
    /// Accelerometer: position on the ring in the fixed frame, counter-clockwise from the
    /// X axis [deg] (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
    /// Measuring axis (`"radial"` or `"tangential"`; axial is not modelled: the model is
    /// planar).
    #[serde(default)]
    pub direction: SensorDirection,
    /// Transmission-path window (`"hann"` or `"exponential"`).
    #[serde(default)]
    pub window: PathWindow,
    /// Half-width b of the Hann window: the angular distance at which a planet is no
    /// longer heard [deg], in (0, 180].
    #[serde(default = "half_width_deg")]
    pub half_width_deg: f64,
    /// Decay angle l of the exponential window: the path gain falls by e every l degrees
    /// [deg].
    #[serde(default = "decay_deg")]
    pub decay_deg: f64,
    /// Floor f of the exponential window: the gain of the farthest paths [-], in [0, 1).
    #[serde(default = "floor")]
    pub floor: f64,
    /// Path gain of each planet, planet 1 first [-] (empty: all 1): mounting, path and
    /// planet-to-planet differences.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub planet_gains: Vec<f64>,
    /// Effective mass the mesh force drives at the sensor [kg] (unset: the ring's mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path_mass_kg: Option<f64>,
    /// Mounted resonance of the transducer [Hz], or `"none"` (flat).
    #[serde(default)]
    pub resonance_hz: Resonance,
    /// Damping ratio of the mounted resonance [-].
    #[serde(default = "damping_ratio")]
    pub damping_ratio: f64,
    /// Sensitivity [mV/g], g = 9.80665 m/s^2.
    #[serde(default = "sensitivity")]
    pub sensitivity_mv_per_g: f64,
    /// Low-frequency -3 dB corner of the first-order high-pass of the sensor's discharge
    /// and AC coupling [Hz], or `"none"` (or 0): DC-coupled. Above 0, below the mounted
    /// resonance and the solver grid's Nyquist frequency.
    #[serde(default)]
    pub high_pass_hz: HighPass,
    /// Encoder: the rotor it reads (`"motor"`, the default, `"sun"`, `"carrier"` or
    /// `"load"`); torque transducer: the shaft it is on (`"motor-sun"`, the default, or
    /// `"carrier-load"`). Unset: the kind's default ([`Sensor::rotor`],
    /// [`Sensor::torque_shaft`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shaft: Option<SensorShaft>,
    /// Encoder: lines (counted edges) per revolution [-], 1 to 2^24.
    #[serde(default = "lines_per_rev")]
    pub lines_per_rev: u32,
    /// Encoder: the counter's clock [Hz] that timestamps the edges, or `"none"` (or 0)
    /// for an ideal counter.
    #[serde(default)]
    pub clock_hz: Clock,
    /// Current sensor: the phase (`"a"`, the default, `"b"` or `"c"`). Refused on a
    /// voltage sensor (the model records no phase-to-neutral voltage).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<Phase>,
    /// Voltage sensor: the line voltage (`"ab"`, the default and only one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub line: Option<LineVoltage>,
    /// Current, voltage and torque sensors: the relative gain error [-], y = (1 +
    /// gain_error) x + offset (0.01: reads 1 % high), above -1.
    #[serde(default)]
    pub gain_error: f64,
    /// Current, voltage and torque sensors: the offset added to the reading, in the
    /// channel's unit [A, V or N m].
    #[serde(default)]
    pub offset: f64,
    /// Current, voltage and torque sensors: the -3 dB bandwidth of a first-order low-pass
    /// [Hz], or `"none"` (ideal); below the solver grid's Nyquist frequency.
    #[serde(default)]
    pub bandwidth_hz: Bandwidth,
    /// Acquisition group (an `[[acquisition]]` name) whose rate the channel is sampled
    /// at, in the group's signal file; unset: the run's output rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    /// White noise added to the channel before the ADC: its standard deviation [the
    /// channel's unit: mV, A, V, N m]; unset: none. Not with `noise_density`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_rms: Option<f64>,
    /// White noise given by its one-sided amplitude spectral density [the channel's unit
    /// per sqrt(Hz)]: standard deviation density * sqrt(rate / 2) at the channel's
    /// sample rate; unset: none. Not with `noise_rms`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_density: Option<f64>,
    /// ADC input range: the channel is quantised to `adc_bits` over -range..+range and
    /// clipped there [the channel's unit]; unset: no ADC (real numbers recorded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adc_range: Option<f64>,
    /// ADC resolution [bits], 2 to 32 (used with `adc_range`).
    #[serde(default = "adc_bits")]
    pub adc_bits: u32,
}

impl Sensor {
    /// A sensor of `kind` named `name` with every other field at its parameter file
    /// default (an accelerometer still needs its `angle_deg`).
    pub fn new(name: &str, kind: SensorKind) -> Self {
        Self {
            name: name.into(),
            kind,
            angle_deg: None,
            direction: SensorDirection::default(),
            window: PathWindow::default(),
            half_width_deg: half_width_deg(),
            decay_deg: decay_deg(),
            floor: floor(),
            planet_gains: Vec::new(),
            path_mass_kg: None,
            resonance_hz: Resonance::default(),
            damping_ratio: damping_ratio(),
            sensitivity_mv_per_g: sensitivity(),
            high_pass_hz: HighPass::default(),
            shaft: None,
            lines_per_rev: lines_per_rev(),
            clock_hz: Clock::default(),
            phase: None,
            line: None,
            gain_error: 0.0,
            offset: 0.0,
            bandwidth_hz: Bandwidth::default(),
            group: None,
            noise_rms: None,
            noise_density: None,
            adc_range: None,
            adc_bits: adc_bits(),
        }
    }

    /// Whether the acquisition stage changes the channel (noise or an ADC).
    pub fn is_acquired(&self) -> bool {
        self.noise_rms.is_some() || self.noise_density.is_some() || self.adc_range.is_some()
    }

    /// An encoder's rotor (its `shaft`, default the motor; a shaft between rotors, which
    /// the checks refuse on an encoder, reads as the motor).
    pub fn rotor(&self) -> EncoderShaft {
        match self.shaft {
            Some(SensorShaft::Rotor(r)) => r,
            _ => EncoderShaft::Motor,
        }
    }

    /// A torque transducer's shaft (its `shaft`, default the motor-sun shaft; a rotor,
    /// which the checks refuse on a torque transducer, reads as the default).
    pub fn torque_shaft(&self) -> TorqueShaft {
        match self.shaft {
            Some(SensorShaft::Shaft(t)) => t,
            _ => TorqueShaft::MotorSun,
        }
    }

    /// A current sensor's phase (default a).
    pub fn current_phase(&self) -> Phase {
        self.phase.unwrap_or_default()
    }

    /// A voltage sensor's line voltage (default ab).
    pub fn line_voltage(&self) -> LineVoltage {
        self.line.unwrap_or_default()
    }
}
