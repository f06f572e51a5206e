//! The channel table: every quantity a run can record, with its name, unit, meaning and
//! how its value is read from a [`Snapshot`] of the drive train.
//!
//! This table is the one place where channels are defined. The recorder's rows, the
//! column order of the signal files, their headers and units, `run.json`'s channel list,
//! `epicycle scenarios --channels` and the check of a scenario's `output.channels` all come
//! from it, so a channel added here appears everywhere at once and cannot shift another's
//! column.
//!
//! Channels of the whole train come first, in table order; then, for planet 1, 2, ... N,
//! the per-planet channels in table order, named `<name>_<n>` (`sun_mesh_force_2`).
//!
//! The sensors of the parameter file (`[[sensors]]`, [`crate::sensors`]) are channels too,
//! named after them and appended after the table's ([`sensor_channels`]): they depend on
//! the parameter file, the table does not.

use crate::system::{RPM, Snapshot};
use epicycle_params::{Sensor, SensorKind};
use serde::Serialize;

/// How a channel's value is read from a snapshot.
#[derive(Clone, Copy)]
pub enum Read {
    /// A quantity of the train as a whole.
    Train(fn(&Snapshot) -> f64),
    /// A quantity of planet `n` (0-based index into the per-planet outputs).
    Planet(fn(&Snapshot, usize) -> f64),
}

/// How the recorder decimates a channel to the output rate ([`crate::record`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decimation {
    /// The linear-phase anti-alias FIR: flat pass band, 90 dB stop band; it rings at a
    /// step (about 9 % of the step either side).
    Linear,
    /// A quantity that cannot be negative (a stiffness, zero while out of contact): a
    /// kernel of non-negative taps, whose output lies between the smallest and the
    /// largest input of its window, so it neither rings below zero nor above the peak;
    /// its pass band droops and its stop band is shallow ([`crate::record::non_negative_taps`]).
    NonNegative,
}

/// One row of the channel table.
pub struct ChannelDef {
    /// Name; for a per-planet channel the stem, `_<n>` is appended (1-based).
    pub name: &'static str,
    /// Unit of the recorded value.
    pub unit: &'static str,
    /// Meaning; `{n}` stands for the planet number in a per-planet channel.
    pub description: &'static str,
    /// How the value is read.
    pub read: Read,
    /// How the recorder decimates it.
    pub decimation: Decimation,
}

impl ChannelDef {
    /// Whether the channel exists once per planet.
    pub fn per_planet(&self) -> bool {
        matches!(self.read, Read::Planet(_))
    }
}

const fn train(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    read: fn(&Snapshot) -> f64,
    decimation: Decimation,
) -> ChannelDef {
    ChannelDef {
        name,
        unit,
        description,
        read: Read::Train(read),
        decimation,
    }
}

const fn planet(
    name: &'static str,
    unit: &'static str,
    description: &'static str,
    read: fn(&Snapshot, usize) -> f64,
    decimation: Decimation,
) -> ChannelDef {
    ChannelDef {
        name,
        unit,
        description,
        read: Read::Planet(read),
        decimation,
    }
}

/// The decimation of a row: `non_negative` when it is marked so, else linear.
macro_rules! decimation {
    () => {
        Decimation::Linear
    };
    (non_negative) => {
        Decimation::NonNegative
    };
}

/// The table and the recorder's direct reading of a whole row, both from one list: the
/// rows of `train { name, unit, description, |snapshot| value; ... }` and
/// `planet { name, unit, description, |snapshot, planet| value; ... }`, a row marked
/// `[non_negative]` before its name decimated as [`Decimation::NonNegative`].
macro_rules! channel_table {
    (
        train { $( $([$tk:ident])? $tn:ident, $tu:literal, $td:literal, |$ts:ident| $te:expr; )* }
        planet { $( $([$pk:ident])? $pn:ident, $pu:literal, $pd:literal, |$ps:ident, $pi:ident| $pe:expr; )* }
    ) => {
        /// Every channel, in the order of a recorded row (train channels, then per planet).
        pub static TABLE: &[ChannelDef] = &[
            $( train(stringify!($tn), $tu, $td, |$ts| $te, decimation!($($tk)?)), )*
            $( planet(stringify!($pn), $pu, $pd, |$ps, $pi| $pe, decimation!($($pk)?)), )*
        ];

        /// All channels of a run with `planets` planets into `row`, in row order: the same
        /// values as [`Channel::read`] of each, read without a call per channel (the
        /// recorder takes a row at every solver step).
        #[inline]
        pub(crate) fn read_all(s: &Snapshot, planets: usize, row: &mut Vec<f64>) {
            row.clear();
            row.extend_from_slice(&[ $( { let $ts = s; $te }, )* ]);
            for n in 0..planets {
                row.extend_from_slice(&[ $( { let ($ps, $pi) = (s, n); $pe }, )* ]);
            }
        }
    };
}

channel_table! {
    train {
        speed_ref_rpm, "rpm", "motor speed reference", |s| s.speed_ref_rpm;
        motor_speed_rpm, "rpm", "motor rotor speed", |s| s.speeds[0] / RPM;
        sun_speed_rpm, "rpm", "sun gear speed", |s| s.speeds[1] / RPM;
        carrier_speed_rpm, "rpm", "carrier (output) speed", |s| s.speeds[2] / RPM;
        load_speed_rpm, "rpm", "load rotor speed", |s| s.speeds[3] / RPM;
        i_a, "A", "stator phase a current", |s| s.drive.i_abc[0];
        i_b, "A", "stator phase b current", |s| s.drive.i_abc[1];
        i_c, "A", "stator phase c current", |s| s.drive.i_abc[2];
        i_sd, "A", "stator current, d axis of the rotor-flux frame", |s| s.drive.i_sd;
        i_sq, "A", "stator current, q axis of the rotor-flux frame", |s| s.drive.i_sq;
        psi_r, "Wb", "rotor flux magnitude", |s| s.drive.psi_r;
        torque_e, "N m", "electromagnetic torque", |s| s.drive.torque;
        v_ab, "V", "line voltage a-b at the motor terminals", |s| s.drive.v_ab;
        f_supply, "Hz", "supply (stator) frequency", |s| s.drive.f_supply;
        shaft_torque_motor_sun, "N m", "torque in the motor-sun shaft", |s| s.shaft_motor_sun;
        shaft_torque_carrier_load, "N m", "torque in the carrier-load shaft", |s| s.shaft_carrier_load;
        load_torque, "N m", "load torque on the load rotor (negative: braking)", |s| s.load_torque;
        ring_acc_x, "m/s^2", "ring acceleration, fixed-frame X", |s| s.gear.ring_acceleration.0;
        ring_acc_y, "m/s^2", "ring acceleration, fixed-frame Y (the paper's vibration signal)", |s| s.gear.ring_acceleration.1;
        sun_x, "m", "sun centre displacement, fixed-frame X", |s| s.gear.sun_displacement.0;
        sun_y, "m", "sun centre displacement, fixed-frame Y", |s| s.gear.sun_displacement.1;
        bearing_fx, "N", "sun bearing force on the sun, fixed-frame X", |s| s.gear.bearing.fx;
        bearing_fy, "N", "sun bearing force on the sun, fixed-frame Y", |s| s.gear.bearing.fy;
        [non_negative] bearing_kx, "N/m", "sun bearing equivalent stiffness in X (Eq. 13)", |s| s.gear.bearing.kx;
        [non_negative] bearing_ky, "N/m", "sun bearing equivalent stiffness in Y (Eq. 13)", |s| s.gear.bearing.ky;
    }
    planet {
        sun_mesh_force, "N", "sun-planet {n} mesh force", |s, n| s.gear.sun_mesh_force[n];
        ring_mesh_force, "N", "ring-planet {n} mesh force", |s, n| s.gear.ring_mesh_force[n];
        [non_negative] sun_mesh_stiffness, "N/m", "sun-planet {n} mesh stiffness", |s, n| s.gear.sun_mesh_stiffness[n];
        [non_negative] ring_mesh_stiffness, "N/m", "ring-planet {n} mesh stiffness", |s, n| s.gear.ring_mesh_stiffness[n];
    }
}

/// Planet numbers a per-planet channel name may carry (the largest planet count a
/// parameter file accepts).
pub const MAX_PLANETS: usize = 16;

/// One recorded quantity of a run: a row of the table, for one planet if per planet.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channel {
    /// Name (also the column / variable name in the files).
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// Meaning.
    pub description: String,
    /// Row of [`TABLE`].
    #[serde(skip)]
    def: usize,
    /// Planet index (0-based) of a per-planet channel.
    #[serde(skip)]
    planet: usize,
    /// Index of a sensor channel among the parameter file's sensors (then `def` is
    /// unused).
    #[serde(skip)]
    sensor: Option<usize>,
    /// What that sensor is.
    #[serde(skip)]
    sensor_kind: Option<SensorKind>,
}

impl Channel {
    fn new(def: usize, planet: usize) -> Self {
        let d = &TABLE[def];
        let (name, description) = if d.per_planet() {
            let n = (planet + 1).to_string();
            (format!("{}_{n}", d.name), d.description.replace("{n}", &n))
        } else {
            (d.name.to_string(), d.description.to_string())
        };
        Self {
            name,
            unit: d.unit,
            description,
            def,
            planet,
            sensor: None,
            sensor_kind: None,
        }
    }

    /// The channel called `name` in a run with `planets` planets, if there is one.
    pub fn named(name: &str, planets: usize) -> Option<Self> {
        let (def, planet) = lookup(name)?;
        (planet < planets.max(1) || !TABLE[def].per_planet()).then(|| Self::new(def, planet))
    }

    /// The index among the parameter file's sensors of a sensor's channel (`None`: a
    /// channel of the table).
    pub fn sensor(&self) -> Option<usize> {
        self.sensor
    }

    /// What the sensor of a sensor's channel is (`None`: a channel of the table).
    pub fn sensor_kind(&self) -> Option<SensorKind> {
        self.sensor_kind
    }

    /// How the recorder decimates it (a sensor's channel: linearly).
    pub fn decimation(&self) -> Decimation {
        match self.sensor {
            Some(_) => Decimation::Linear,
            None => TABLE[self.def].decimation,
        }
    }

    /// The value of this channel in `s`.
    #[inline]
    pub fn read(&self, s: &Snapshot) -> f64 {
        if let Some(k) = self.sensor {
            return s.sensors.get(k).copied().unwrap_or(f64::NAN);
        }
        match TABLE[self.def].read {
            Read::Train(f) => f(s),
            Read::Planet(f) => f(s, self.planet),
        }
    }
}

/// (row of the table, planet index) of a channel name, for any planet count up to
/// [`MAX_PLANETS`].
fn lookup(name: &str) -> Option<(usize, usize)> {
    TABLE.iter().enumerate().find_map(|(i, d)| {
        if !d.per_planet() {
            return (d.name == name).then_some((i, 0));
        }
        let n: usize = name.strip_prefix(d.name)?.strip_prefix('_')?.parse().ok()?;
        (1..=MAX_PLANETS).contains(&n).then(|| (i, n - 1))
    })
}

/// Every channel of a run with N planets, in the order of a recorded row.
pub fn channels(planets: usize) -> Vec<Channel> {
    let train = (0..TABLE.len()).filter(|&i| !TABLE[i].per_planet());
    let mut c: Vec<Channel> = train.map(|i| Channel::new(i, 0)).collect();
    for n in 0..planets {
        c.extend(
            (0..TABLE.len())
                .filter(|&i| TABLE[i].per_planet())
                .map(|i| Channel::new(i, n)),
        );
    }
    c
}

/// The channels of the parameter file's sensors, in its order (after the table's when a
/// scenario records everything), each in its kind's unit.
pub fn sensor_channels(sensors: &[Sensor]) -> Vec<Channel> {
    sensors
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let unit = match s.kind {
                SensorKind::Accelerometer => "mV",
                SensorKind::Encoder => "rpm",
                SensorKind::Current => "A",
                SensorKind::Voltage => "V",
                SensorKind::Torque => "N m",
            };
            let description = match s.kind {
                SensorKind::Accelerometer => format!(
                    "accelerometer at {} deg, {}, {} window",
                    s.angle_deg.unwrap_or(0.0),
                    s.direction.name(),
                    s.window.name()
                ),
                SensorKind::Encoder => format!(
                    "encoder on the {} shaft, {} lines, instantaneous speed of the last line interval",
                    s.rotor().name(),
                    s.lines_per_rev
                ),
                SensorKind::Current => format!(
                    "current sensor on phase {}, {}",
                    s.current_phase().name(),
                    transducer_description(s, unit)
                ),
                SensorKind::Voltage => format!(
                    "voltage sensor on the line voltage v_{}, {}",
                    s.line_voltage().name(),
                    transducer_description(s, unit)
                ),
                SensorKind::Torque => format!(
                    "torque transducer on the {} shaft, {}",
                    s.torque_shaft().name(),
                    transducer_description(s, unit)
                ),
            };
            Channel {
                name: s.name.clone(),
                unit,
                description,
                def: 0,
                planet: 0,
                sensor: Some(k),
                sensor_kind: Some(s.kind),
            }
        })
        .collect()
}

/// A current, voltage or torque sensor's errors and bandwidth in words ("ideal" without
/// any), its offset in `unit`: "gain error 1 %, offset 0.01 A, bandwidth 20 kHz".
fn transducer_description(s: &Sensor, unit: &str) -> String {
    let mut parts = Vec::new();
    if s.gain_error != 0.0 {
        parts.push(format!(
            "gain error {} %",
            short_number(100.0 * s.gain_error)
        ));
    }
    if s.offset != 0.0 {
        parts.push(format!("offset {} {unit}", short_number(s.offset)));
    }
    match s.bandwidth_hz.0 {
        Some(f) if f >= 1000.0 => parts.push(format!("bandwidth {} kHz", short_number(f / 1000.0))),
        Some(f) => parts.push(format!("bandwidth {} Hz", short_number(f))),
        None => {}
    }
    if parts.is_empty() {
        "ideal".into()
    } else {
        parts.join(", ")
    }
}

/// `v` rounded to 12 significant digits, as Rust prints it (100 * 0.07 reads 7, not
/// 7.000000000000001).
fn short_number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let p = 10f64.powi(12 - v.abs().log10().ceil() as i32);
    let r = (v * p).round() / p;
    format!("{}", if r.is_finite() { r } else { v })
}

/// The name of `candidates` nearest to the unknown `name` (at most two letters inserted,
/// removed, changed or swapped, and fewer than a third of its letters), for a "did you
/// mean" in a message.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = 2.min(name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (edit_distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Optimal string alignment distance: insertions, deletions, substitutions and swaps of
/// neighbours, each costing one.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
}

/// Whether `name` is a channel of some run (planet-indexed names for any planet count up
/// to [`MAX_PLANETS`]).
pub fn is_known_channel(name: &str) -> bool {
    lookup(name).is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_mistyped_name_finds_the_nearest_channel() {
        let names = ["i_a", "i_b", "motor_speed_rpm", "acc_ring", "torque_e"];
        assert_eq!(closest("motor_sped_rpm", names), Some("motor_speed_rpm"));
        assert_eq!(closest("acc_rign", names), Some("acc_ring"));
        assert_eq!(closest("torqeu_e", names), Some("torque_e"));
        assert_eq!(closest("i_x", names), Some("i_a"));
        assert_eq!(closest("vibration", names), None);
    }

    #[test]
    fn channel_names() {
        assert!(is_known_channel("ring_acc_y"));
        assert!(is_known_channel("sun_mesh_force_3"));
        assert!(is_known_channel("ring_mesh_stiffness_16"));
        assert!(!is_known_channel("sun_mesh_force_0"));
        assert!(!is_known_channel("sun_mesh_force_17"));
        assert!(!is_known_channel("sun_mesh_force"));
        assert!(!is_known_channel("ring_acc"));
        assert_eq!(channels(3).len(), 25 + 12);
        // Names are unique and every listed name is found again.
        let all = channels(MAX_PLANETS);
        for (i, c) in all.iter().enumerate() {
            assert_eq!(Channel::named(&c.name, MAX_PLANETS).as_ref(), Some(c));
            assert!(all[..i].iter().all(|o| o.name != c.name), "{}", c.name);
        }
        assert_eq!(channels(3)[26].name, "ring_mesh_force_1");
        assert_eq!(channels(3)[26].description, "ring-planet 1 mesh force");
        assert!(Channel::named("sun_mesh_force_4", 3).is_none());
    }

    #[test]
    fn the_direct_row_reads_what_each_channel_reads() {
        // Distinct values everywhere the table reads.
        let mut s = Snapshot {
            gear: epicycle_planetary::Outputs::new(4),
            speed_ref_rpm: 1.0,
            speeds: [2.0, 3.0, 4.0, 5.0],
            ..Default::default()
        };
        s.drive.i_abc = [6.0, 7.0, 8.0];
        (s.drive.i_sd, s.drive.i_sq, s.drive.psi_r) = (9.0, 10.0, 11.0);
        (s.drive.torque, s.drive.v_ab, s.drive.f_supply) = (12.0, 13.0, 14.0);
        (s.shaft_motor_sun, s.shaft_carrier_load, s.load_torque) = (15.0, 16.0, 17.0);
        s.gear.ring_acceleration = (18.0, 19.0);
        s.gear.sun_displacement = (20.0, 21.0);
        (s.gear.bearing.fx, s.gear.bearing.fy) = (22.0, 23.0);
        (s.gear.bearing.kx, s.gear.bearing.ky) = (24.0, 25.0);
        for n in 0..4 {
            let b = 26.0 + 4.0 * n as f64;
            s.gear.sun_mesh_force[n] = b;
            s.gear.ring_mesh_force[n] = b + 1.0;
            s.gear.sun_mesh_stiffness[n] = b + 2.0;
            s.gear.ring_mesh_stiffness[n] = b + 3.0;
        }
        let mut row = Vec::new();
        read_all(&s, 4, &mut row);
        let each: Vec<f64> = channels(4).iter().map(|c| c.read(&s)).collect();
        assert_eq!(row, each);
        let mut sorted = row.clone();
        sorted.sort_by(f64::total_cmp);
        sorted.dedup();
        assert_eq!(sorted.len(), row.len(), "two channels read the same value");
    }
}
