//! Scenarios: what a run does over time (speed reference, load, faults, supply, solver,
//! outputs), as TOML files. The paper's cases are built in under stable names.

use epicycle_drive::Fault;
use epicycle_params::{
    BearingFault, Config, ConfigError, ConfigSource, FieldError, GearFault, SupplyKind, faults_name,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use crate::profile::{LoadModel, LoadSpec, Profile};

/// Where a run starts.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Initial {
    /// Rotor flux established, speeds at the reference, meshes and shafts at their static
    /// deflection under the initial load: a steady case records a steady window at once.
    #[default]
    OperatingPoint,
    /// Everything at rest, unmagnetised.
    Rest,
}

/// Integrator settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// Requested fixed step [s]; the step used is the largest integer divisor of the
    /// output sample period not above it.
    #[serde(default = "default_step")]
    pub step_s: f64,
    /// How the electrical and mechanical states share the step.
    #[serde(default)]
    pub scheme: Scheme,
}

/// Integration scheme of the drive chain.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// The electrical states stop at every switching instant, the mechanics take the
    /// regular step (see `epicycle_system::multirate`): the gearbox is evaluated four
    /// times per step, not four times per switching interval.
    #[default]
    Multirate,
    /// One RK4 over the whole chain, every step ending at every switching instant: the
    /// reference the multirate scheme is checked against.
    Monolithic,
}

fn default_step() -> f64 {
    1e-5
}

impl Default for SolverSpec {
    fn default() -> Self {
        Self {
            step_s: default_step(),
            scheme: Scheme::default(),
        }
    }
}

/// Recorded signals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output sample rate [Hz] after anti-alias filtering (the rig's 12.8 kHz).
    #[serde(default = "default_rate")]
    pub sample_rate_hz: f64,
    /// Record at the full solver rate instead (no filtering, no decimation).
    #[serde(default)]
    pub full_rate: bool,
    /// Channels to record (names as in `epicycle scenarios --channels`); empty: all.
    #[serde(default)]
    pub channels: Vec<String>,
    /// Start of the recorded window [s] (what comes before is simulated, not recorded).
    #[serde(default)]
    pub from_s: f64,
}

fn default_rate() -> f64 {
    12_800.0
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            sample_rate_hz: default_rate(),
            full_rate: false,
            channels: Vec::new(),
            from_s: 0.0,
        }
    }
}

/// Run the same scenario for several constant load levels (the paper's load series, Figs.
/// 33-34), several constant speeds, several sets of inverter faults, several values of
/// numeric parameters, or every combination.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeriesSpec {
    /// Constant load torques of the series [N m]; empty: the scenario's own load.
    #[serde(default)]
    pub load_n_m: Vec<f64>,
    /// Constant motor speed references of the series [rpm]; empty: the scenario's own
    /// speed profile.
    #[serde(default)]
    pub speed_rpm: Vec<f64>,
    /// Sets of inverter faults, each replacing the scenario's `faults` (an empty set: the
    /// healthy inverter); empty: the scenario's own faults.
    #[serde(default)]
    pub faults: Vec<Vec<Fault>>,
    /// Sets of damaged gear teeth, each replacing the parameter file's `[[gear_faults]]`
    /// (an empty set: a healthy gear set), e.g. `gear_faults = [[], [{ kind = "crack",
    /// gear = "sun", length_mm = 1.0 }]]`; empty: the file's own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gear_faults: Vec<Vec<GearFault>>,
    /// Sets of sun-bearing defects, each replacing the parameter file's
    /// `[[bearing_faults]]` (an empty set: a healthy bearing); empty: the file's own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bearing_faults: Vec<Vec<BearingFault>>,
    /// Values of parameters of the parameter file, by dotted path (e.g.
    /// `"mesh_error.planet_runout_um" = [1.0, 10.0, 20.0]`), each replacing the file's value.
    #[serde(default)]
    pub parameters: BTreeMap<String, Vec<f64>>,
    /// Seeds of the series' realisations, each replacing the scenario's `seed`
    /// ([`crate::seed`]: 0 keeps the parameter file's phases of the mesh errors and
    /// runouts, s > 0 draws them); empty: the scenario's own seed (or `repeats`).
    #[serde(default)]
    pub seeds: Vec<u64>,
    /// Realisations per condition: `repeats = N` is `seeds = [1, 2, ..., N]` (N draws of
    /// the phases, none of them the file's own); not together with `seeds`.
    #[serde(default)]
    pub repeats: Option<u64>,
}

impl SeriesSpec {
    /// The seed levels: `seeds`, else 1 to `repeats`, else none.
    pub fn seed_levels(&self) -> Vec<u64> {
        match self.repeats {
            Some(n) if self.seeds.is_empty() => (1..=n).collect(),
            _ => self.seeds.clone(),
        }
    }
}

/// `v` exactly (the shortest decimal that reads back as `v`, at least one decimal), its
/// integer part zero-padded to `digits` so that names sort by level: 600 -> `0600.0`,
/// 600.04 -> `0600.04`, 12 -> `012.0`. Distinct values give distinct names.
fn padded(v: f64, digits: usize) -> String {
    let text = format!("{:?}", v.abs());
    let sign = if v.is_sign_negative() { "-" } else { "" };
    match text.split_once('.') {
        Some((int, frac)) if !text.contains('e') => {
            format!("{sign}{int:0>digits$}.{frac}")
        }
        _ => format!("{sign}{text}"),
    }
}

/// One run of a series: the levels that replace the scenario's speed, load and faults and
/// the parameter file's values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SeriesPoint {
    /// Constant motor speed reference [rpm], if the series sets it.
    pub speed_rpm: Option<f64>,
    /// Constant load torque [N m], if the series sets it.
    pub load_n_m: Option<f64>,
    /// The inverter faults, if the series sets them (empty: healthy).
    pub faults: Option<Vec<Fault>>,
    /// The damaged gear teeth, if the series sets them (empty: healthy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear_faults: Option<Vec<GearFault>>,
    /// The sun-bearing defects, if the series sets them (empty: healthy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearing_faults: Option<Vec<BearingFault>>,
    /// Parameter values by dotted path (empty: the parameter file's own).
    pub parameters: BTreeMap<String, f64>,
    /// The seed ([`crate::seed`]), if the series sets it (`seeds` or `repeats`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

impl SeriesPoint {
    /// The faults in a name: `healthy`, or `a-lower-at-0.500s` (several joined by `+`).
    pub fn faults_name(faults: &[Fault]) -> String {
        if faults.is_empty() {
            return "healthy".into();
        }
        let names: Vec<String> = faults
            .iter()
            .map(|f| format!("{}-at-{:.3}s", f.open_switch(), f.time))
            .collect();
        names.join("+")
    }

    /// The levels one by one, as a file name's parts (`speed-1200.0rpm`, zero-padded so
    /// that names sort by level) or as words (`1200 rpm`).
    fn parts(&self, for_name: bool) -> Vec<String> {
        let speed = self.speed_rpm.map(|v| match for_name {
            true => format!("speed-{}rpm", padded(v, 4)),
            false => format!("{v} rpm"),
        });
        let load = self.load_n_m.map(|v| match for_name {
            true => format!("load-{}Nm", padded(v, 3)),
            false => format!("{v} N m"),
        });
        let faults = self.faults.as_deref().map(Self::faults_name);
        // Gear and bearing levels: the faults' own names, `gears-healthy` and
        // `bearing-healthy` for the healthy sets (`healthy` alone is the inverter's).
        let gear_faults = self.gear_faults.as_deref().map(|f| match f.is_empty() {
            true => "gears-healthy".to_string(),
            false => faults_name(f),
        });
        let bearing_faults = self.bearing_faults.as_deref().map(|f| match f.is_empty() {
            true => "bearing-healthy".to_string(),
            false => faults_name(f),
        });
        let separator = if for_name { "-" } else { " = " };
        // Zero-padded to three digits, so that up to 999 realisations sort by seed.
        let seed = self.seed.map(|s| match for_name {
            true => format!("seed-{s:03}"),
            false => format!("seed {s}"),
        });
        [speed, load, faults, gear_faults, bearing_faults]
            .into_iter()
            .flatten()
            .chain(
                self.parameters
                    .iter()
                    .map(|(k, v)| format!("{k}{separator}{v}")),
            )
            .chain(seed)
            .collect()
    }

    /// The run's name within its series: its levels joined by `-`, e.g. `load-012.0Nm`,
    /// `speed-1200.0rpm-load-012.0Nm` or `speed-1200.0rpm-a-lower-at-0.500s`.
    pub fn dir_name(&self) -> String {
        let parts = self.parts(true);
        if parts.is_empty() {
            "run".into()
        } else {
            parts.join("-")
        }
    }

    /// "at 1200 rpm, 12 N m, a-lower-at-0.500s", for progress bars and summaries ("" for no
    /// levels).
    pub fn label(&self) -> String {
        let parts = self.parts(false);
        if parts.is_empty() {
            String::new()
        } else {
            format!("at {}", parts.join(", "))
        }
    }
}

/// A scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Stable name (file stem for built-ins).
    pub name: String,
    /// One line for `epicycle scenarios`.
    #[serde(default)]
    pub description: String,
    /// Simulated time [s].
    pub duration_s: f64,
    /// Initial condition.
    #[serde(default)]
    pub initial: Initial,
    /// Random seed, recorded in run.json ([`crate::seed`]): 0 keeps the parameter file's
    /// phases of the mesh errors and runouts, s > 0 draws them from the seed.
    #[serde(default)]
    pub seed: u64,
    /// Seed of the sensors' noise (`docs/sensors.md`, "Acquisition"); unset: `seed`.
    /// Setting it apart draws other noise over the same deterministic run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_seed: Option<u64>,
    /// Supply; absent: `drive.supply` of the parameters.
    #[serde(default)]
    pub drive: Option<SupplyKind>,
    /// Motor speed reference [rpm].
    pub speed: Profile,
    /// Load.
    #[serde(default)]
    pub load: LoadSpec,
    /// Inverter faults: `[[faults]]` tables of `time_s` and `switch` (`LEG-SWITCH`).
    #[serde(default)]
    pub faults: Vec<Fault>,
    /// Integrator.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSpec,
    /// Optional load series.
    #[serde(default)]
    pub series: Option<SeriesSpec>,
}

/// The largest decimation ratio of the recorder: solver steps per output sample.
pub const MAX_STEPS_PER_SAMPLE: usize = 1024;

/// A parameter file's complaint about one series value, in a line.
fn parameter_error(e: &ConfigError, v: f64) -> String {
    match e {
        ConfigError::Invalid { rule, .. } => format!("{v}: {rule}"),
        ConfigError::UnknownKey { key, nearest, .. } => match nearest {
            Some(n) => format!("no parameter `{key}` (did you mean `{n}`?)"),
            None => format!("no parameter `{key}`"),
        },
        other => format!("{v}: {other}"),
    }
}

/// The parameter rules' complaints about `config`'s fault list `list`, renamed to the
/// series' fault set `at` (`gear_faults.0.length_mm` -> `series.gear_faults.2.0.length_mm`).
/// The rules that depend on the gearbox (which tooth, planet or ball exists) are left to
/// the series, which checks each set against the parameter file's gearbox
/// (`series::Series::new`): the defaults' gearbox is not the user's.
fn faults_checked(config: &Config, list: &str, at: &str) -> Vec<FieldError> {
    config
        .check()
        .into_iter()
        .filter_map(|f| {
            let rest = f.path.strip_prefix(list)?;
            let of_the_gearbox = [".tooth", ".planet", ".ball"]
                .iter()
                .any(|field| rest.ends_with(field));
            (!of_the_gearbox).then(|| FieldError::new(format!("{at}{rest}"), f.rule, f.help))
        })
        .collect()
}

/// The built-in scenarios: (name, TOML text).
pub const BUILT_IN: &[(&str, &str)] = &[
    (
        "steady-600",
        include_str!("../../../scenarios/steady-600.toml"),
    ),
    (
        "steady-900",
        include_str!("../../../scenarios/steady-900.toml"),
    ),
    (
        "steady-1200",
        include_str!("../../../scenarios/steady-1200.toml"),
    ),
    (
        "steady-1500",
        include_str!("../../../scenarios/steady-1500.toml"),
    ),
    (
        "start-stop",
        include_str!("../../../scenarios/start-stop.toml"),
    ),
    (
        "frequency-surge",
        include_str!("../../../scenarios/frequency-surge.toml"),
    ),
    (
        "frequency-drop",
        include_str!("../../../scenarios/frequency-drop.toml"),
    ),
    (
        "load-drop",
        include_str!("../../../scenarios/load-drop.toml"),
    ),
    (
        "switch-open",
        include_str!("../../../scenarios/switch-open.toml"),
    ),
    ("arm-open", include_str!("../../../scenarios/arm-open.toml")),
    (
        "load-series",
        include_str!("../../../scenarios/load-series.toml"),
    ),
];

impl Scenario {
    /// The runs of this scenario: one without levels, or one per combination of its
    /// series' speeds, loads, fault sets and parameter values (in that order, speeds
    /// outermost).
    pub fn series_points(&self) -> Vec<SeriesPoint> {
        let Some(s) = &self.series else {
            return vec![SeriesPoint {
                speed_rpm: None,
                load_n_m: None,
                faults: None,
                gear_faults: None,
                bearing_faults: None,
                parameters: BTreeMap::new(),
                seed: None,
            }];
        };
        fn levels<T: Clone>(v: &[T]) -> Vec<Option<T>> {
            if v.is_empty() {
                vec![None]
            } else {
                v.iter().cloned().map(Some).collect()
            }
        }
        let (speeds, loads, faults, seeds) = (
            levels(&s.speed_rpm),
            levels(&s.load_n_m),
            levels(&s.faults),
            levels(&s.seed_levels()),
        );
        let (gear_faults, bearing_faults) = (levels(&s.gear_faults), levels(&s.bearing_faults));
        // Every combination of the parameter values, the first key outermost.
        let mut parameters = vec![BTreeMap::new()];
        for (key, values) in &s.parameters {
            parameters = parameters
                .iter()
                .flat_map(|p| {
                    values.iter().map(move |v| {
                        let mut p = p.clone();
                        p.insert(key.clone(), *v);
                        p
                    })
                })
                .collect();
        }
        let mut points = Vec::new();
        for &speed_rpm in &speeds {
            for &load_n_m in &loads {
                for f in &faults {
                    for g in &gear_faults {
                        for b in &bearing_faults {
                            for p in &parameters {
                                for &seed in &seeds {
                                    points.push(SeriesPoint {
                                        speed_rpm,
                                        load_n_m,
                                        faults: f.clone(),
                                        gear_faults: g.clone(),
                                        bearing_faults: b.clone(),
                                        parameters: p.clone(),
                                        seed,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
        points
    }

    /// This scenario with the levels of `point` in place of its speed profile, load and
    /// faults, and without the series (the parameter values apply to the parameter file:
    /// `ConfigSource::parse_with`).
    pub fn at_point(&self, point: &SeriesPoint) -> Scenario {
        let mut sc = self.clone();
        sc.series = None;
        if let Some(v) = point.speed_rpm {
            sc.speed = Profile::constant(v);
        }
        if let Some(v) = point.load_n_m {
            sc.load.torque = Profile::constant(v);
        }
        if let Some(f) = &point.faults {
            sc.faults = f.clone();
        }
        if let Some(s) = point.seed {
            sc.seed = s;
        }
        sc
    }

    /// Parse and check a scenario text (`name` for messages).
    pub fn parse(text: &str, name: &str) -> Result<Self, ConfigError> {
        let source = ConfigSource::new(name, text);
        let s: Scenario = source.deserialize()?;
        match source.locate_all(s.check()) {
            Some(e) => Err(e),
            None => Ok(s),
        }
    }

    /// A built-in scenario by name.
    pub fn built_in(name: &str) -> Option<Result<Self, ConfigError>> {
        BUILT_IN
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(n, text)| Self::parse(text, &format!("<built-in {n}>")))
    }

    /// The checks of one list of inverter faults, named from `path` (`faults`,
    /// `series.faults.K`).
    fn check_faults(&self, faults: &[Fault], path: &str, e: &mut Vec<FieldError>) {
        for (i, f) in faults.iter().enumerate() {
            if !(f.time.is_finite() && f.time >= 0.0 && f.time <= self.duration_s) {
                e.push(FieldError::new(
                    format!("{path}.{i}.time_s"),
                    format!(
                        "the fault time {} s lies outside the run (0 to {} s)",
                        f.time, self.duration_s
                    ),
                    "give a time within the duration",
                ));
            }
        }
    }

    /// Every rule on the scenario's fields.
    pub fn check(&self) -> Vec<FieldError> {
        let mut e = Vec::new();
        // The name becomes a directory under runs/: one plain path segment.
        let plain = |c: char| c.is_ascii_alphanumeric() || "._-+".contains(c);
        if self.name.is_empty()
            || self.name.len() > 100
            || self.name.starts_with('.')
            || !self.name.chars().all(plain)
        {
            e.push(FieldError::new(
                "name",
                format!(
                    "the name {:?} is not a plain directory name (it names the run directory under runs/)",
                    self.name
                ),
                "use letters, digits, `-`, `_`, `.` and `+`, not starting with `.`, at most 100 characters, e.g. name = \"my-run\"",
            ));
        }
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            e.push(FieldError::new(
                "duration_s",
                format!("the duration must be positive, got {}", self.duration_s),
                "give the simulated time in seconds",
            ));
        }
        self.speed.check("speed", "speed", &mut e);
        self.load.torque.check("load.torque", "load torque", &mut e);
        if self.load.model == LoadModel::Brake && self.load.torque.points.iter().any(|p| p[1] < 0.0)
        {
            e.push(FieldError::new(
                "load.torque.points",
                "a brake's torque is a magnitude and cannot be negative",
                "give the braking torque as a positive number; it always opposes the rotation",
            ));
        }
        if !(self.load.brake_speed_rpm.is_finite() && self.load.brake_speed_rpm > 0.0) {
            e.push(FieldError::new(
                "load.brake_speed_rpm",
                format!("must be positive, got {}", self.load.brake_speed_rpm),
                "a few rpm makes the brake torque pass smoothly through zero speed",
            ));
        }
        self.check_faults(&self.faults, "faults", &mut e);
        let series_faults = self.series.as_ref().map_or(&[][..], |s| &s.faults[..]);
        for (k, set) in series_faults.iter().enumerate() {
            self.check_faults(set, &format!("series.faults.{k}"), &mut e);
        }
        let any_fault = !self.faults.is_empty() || series_faults.iter().any(|f| !f.is_empty());
        if any_fault && self.drive.is_some_and(|d| d != SupplyKind::FocSwitching) {
            e.push(FieldError::new(
                "drive",
                "inverter faults need the switch-level inverter",
                "set drive = \"foc-switching\" or remove the faults",
            ));
        }
        let h = self.solver.step_s;
        if !(h.is_finite() && h > 0.0 && h <= 1e-3) {
            e.push(FieldError::new(
                "solver.step_s",
                format!("the step must lie in (0, 1e-3] s, got {h}"),
                "the paper's solver uses 1e-5 s",
            ));
        }
        let fs = self.output.sample_rate_hz;
        if !(fs.is_finite() && fs > 0.0) {
            e.push(FieldError::new(
                "output.sample_rate_hz",
                format!("the sample rate must be positive, got {fs}"),
                "the test rig records at 12800 Hz",
            ));
        } else if h.is_finite() && h > 0.0 && !self.output.full_rate && 1.0 / fs < h {
            e.push(FieldError::new(
                "output.sample_rate_hz",
                format!("{fs} Hz is faster than the solver step of {h} s"),
                "lower the sample rate, shorten the step, or set output.full_rate = true",
            ));
        } else if h.is_finite() && h > 0.0 && !self.output.full_rate {
            // The anti-alias filter's length grows with the decimation ratio (about 29
            // taps per unit of ratio at 90 dB): past this bound it would take tens of MB
            // per channel and minutes per second of output.
            let per_sample = (1.0 / fs / h * (1.0 - 1e-12)).ceil();
            if per_sample > MAX_STEPS_PER_SAMPLE as f64 {
                e.push(FieldError::new(
                    "output.sample_rate_hz",
                    format!(
                        "{fs} Hz is {per_sample:.0} solver steps of {h} s per sample: the anti-alias filter takes at most {MAX_STEPS_PER_SAMPLE}"
                    ),
                    format!(
                        "record at {:.0} Hz or more (decimate further afterwards), or lengthen solver.step_s",
                        (1.0 / (h * MAX_STEPS_PER_SAMPLE as f64)).ceil()
                    ),
                ));
            }
        }
        if !(self.output.from_s.is_finite()
            && self.output.from_s >= 0.0
            && self.output.from_s < self.duration_s)
        {
            e.push(FieldError::new(
                "output.from_s",
                format!(
                    "the recording must start within the run (0 to {} s), got {}",
                    self.duration_s, self.output.from_s
                ),
                "set output.from_s below duration_s",
            ));
        }
        // Each channel once: a file has one column per name.
        for (i, c) in self.output.channels.iter().enumerate() {
            if let Some(first) = self.output.channels[..i].iter().position(|d| d == c) {
                e.push(FieldError::new(
                    format!("output.channels.{i}"),
                    format!("`{c}` is listed twice (first as output.channels.{first})"),
                    "list each channel once",
                ));
            }
        }
        // A name that is not the table's may be a sensor's of the parameter file, which
        // the run checks (`run::unknown_channels`); here only what no sensor may be called.
        for (i, c) in self.output.channels.iter().enumerate() {
            let sensor_like = c.chars().next().is_some_and(|ch| ch.is_ascii_alphabetic())
                && c.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_');
            if !crate::channels::is_known_channel(c) && !sensor_like {
                e.push(FieldError::new(
                    format!("output.channels.{i}"),
                    format!("unknown channel `{c}`"),
                    "`epicycle scenarios --channels` lists the channel names (the sensors' too, with --config)",
                ));
            }
        }
        if let Some(s) = &self.series {
            if s.load_n_m.is_empty()
                && s.speed_rpm.is_empty()
                && s.faults.is_empty()
                && s.gear_faults.is_empty()
                && s.bearing_faults.is_empty()
                && s.parameters.is_empty()
                && s.seeds.is_empty()
                && s.repeats.is_none()
            {
                e.push(FieldError::new(
                    "series",
                    "a series needs load levels, speed levels, fault sets, parameter values, seeds or a combination",
                    "e.g. load_n_m = [6.0, 12.0, 18.0], speed_rpm = [600.0, 1200.0], faults = [[], [{ time_s = 0.5, switch = \"a-lower\" }]], repeats = 3",
                ));
            }
            if s.repeats.is_some() && !s.seeds.is_empty() {
                e.push(FieldError::new(
                    "series.repeats",
                    "give seeds or repeats, not both",
                    "repeats = N is seeds = [1, 2, ..., N]",
                ));
            }
            if s.repeats.is_some_and(|n| !(1..=100_000).contains(&n)) {
                e.push(FieldError::new(
                    "series.repeats",
                    "give 1 to 100000 realisations per condition",
                    "e.g. repeats = 5",
                ));
            }
            // Each fault set must be one the default gearbox accepts (the user's parameter
            // file is checked again with it when the series runs).
            for (k, set) in s.gear_faults.iter().enumerate() {
                let c = Config {
                    gear_faults: set.clone(),
                    ..Config::default()
                };
                e.extend(faults_checked(
                    &c,
                    "gear_faults",
                    &format!("series.gear_faults.{k}"),
                ));
            }
            for (k, set) in s.bearing_faults.iter().enumerate() {
                let c = Config {
                    bearing_faults: set.clone(),
                    ..Config::default()
                };
                e.extend(faults_checked(
                    &c,
                    "bearing_faults",
                    &format!("series.bearing_faults.{k}"),
                ));
            }
            // Each parameter value must be one the defaults accept (the user's file is
            // checked again with the values when the series runs).
            let defaults = ConfigSource::builtin();
            for (key, values) in &s.parameters {
                let bad = if values.is_empty() {
                    Some("give one or more values".to_string())
                } else {
                    values.iter().find_map(|&v| {
                        defaults
                            .parse_with(&[(key.as_str(), v)])
                            .err()
                            .map(|err| parameter_error(&err, v))
                    })
                };
                if let Some(rule) = bad {
                    e.push(FieldError::new(
                        "series.parameters",
                        format!("`{key}`: {rule}"),
                        "keys are dotted paths of `epicycle params`, e.g. \"mesh_error.planet_runout_um\" = [1.0, 10.0]",
                    ));
                }
            }
            if s.load_n_m.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                e.push(FieldError::new(
                    "series.load_n_m",
                    "give non-negative load torques",
                    "e.g. load_n_m = [5.0, 10.0, 15.0, 20.0]",
                ));
            }
            if s.speed_rpm
                .iter()
                .any(|v| !(v.is_finite() && v.abs() <= 1e5))
            {
                e.push(FieldError::new(
                    "series.speed_rpm",
                    "give finite motor speed references of at most 100 000 rpm",
                    "e.g. speed_rpm = [600.0, 900.0, 1200.0]",
                ));
            }
        }
        e
    }

    /// The inverter faults, sorted by time, as the drive takes them.
    pub fn drive_faults(&self) -> Vec<Fault> {
        let mut f = self.faults.clone();
        f.sort_by(|a, b| a.time.total_cmp(&b.time));
        f
    }

    /// Solver step and number of steps per output sample: the largest step not above the
    /// requested one that divides the output period (full rate: the requested step, 1).
    pub fn step_plan(&self) -> (f64, usize) {
        if self.output.full_rate {
            return (self.solver.step_s, 1);
        }
        let period = 1.0 / self.output.sample_rate_hz;
        let n = (period / self.solver.step_s * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as usize;
        (period / n as f64, n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_steps_and_ramps() {
        let p = Profile {
            points: vec![[0.0, 600.0], [2.0, 600.0], [2.0, 1200.0]],
        };
        assert_eq!(p.at(1.0), 600.0);
        assert_eq!(p.at(2.0), 1200.0);
        assert_eq!(p.at(5.0), 1200.0);
        let r = Profile {
            points: vec![[0.0, 0.0], [2.0, 1800.0], [4.0, 1800.0], [6.0, 0.0]],
        };
        assert_eq!(r.at(1.0), 900.0);
        assert_eq!(r.at(5.0), 900.0);
        assert_eq!(p.steps().collect::<Vec<_>>(), vec![2.0]);
    }

    #[test]
    fn every_built_in_parses() {
        for (name, _) in BUILT_IN {
            let s = Scenario::built_in(name).unwrap().unwrap();
            assert_eq!(&s.name, name);
        }
    }

    #[test]
    fn bad_scenarios_name_the_field() {
        let e = Scenario::parse(
            "name = \"x\"\nduration_s = -1.0\n[speed]\npoints = [[0.0, 600.0]]\n",
            "x.toml",
        )
        .unwrap_err();
        assert_eq!(e.field_path(), Some("duration_s"));
        let e = Scenario::parse(
            "name = \"x\"\nduration_s = 1.0\n[speed]\npoints = [[1.0, 600.0], [0.5, 700.0]]\n",
            "x.toml",
        )
        .unwrap_err();
        assert_eq!(e.field_path(), Some("speed.points.1"));
        let e = Scenario::parse(
            "name = \"x\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[[faults]]\ntime_s = 0.5\nswitch = \"d-lower\"\n",
            "x.toml",
        )
        .unwrap_err();
        // A switch that is no switch fails as the fault is read, at its value.
        assert!(
            matches!(&e, ConfigError::Syntax { message, location: Some((7, 10)), .. }
                if message.contains("`d-lower` is not a switch: the leg must be a, b or c")),
            "{e:?}"
        );
        for bad in ["", "/abs/path", "../../x", ".hidden", "a/b", "tab\\there"] {
            let e = Scenario::parse(
                &format!("name = {bad:?}\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n"),
                "x.toml",
            )
            .unwrap_err();
            assert_eq!(e.field_path(), Some("name"), "{bad:?}: {e:?}");
        }
        let e = Scenario::parse("name = \"x\"\nduraton_s = 1.0\n", "x.toml").unwrap_err();
        assert!(
            matches!(e, ConfigError::UnknownKey { ref nearest, .. } if nearest.as_deref() == Some("duration_s")),
            "{e:?}"
        );
    }

    #[test]
    fn a_series_runs_every_speed_with_every_load() {
        let text = "name = \"grid\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0], [0.5, 900.0]]\n[series]\nspeed_rpm = [600.0, 1200.0]\nload_n_m = [6.0, 12.0, 18.0]\n";
        let s = Scenario::parse(text, "grid.toml").unwrap();
        let pts = s.series_points();
        assert_eq!(pts.len(), 6);
        assert_eq!(pts[0].dir_name(), "speed-0600.0rpm-load-006.0Nm");
        assert_eq!(pts[5].dir_name(), "speed-1200.0rpm-load-018.0Nm");
        // Names carry the exact levels: close values get different names.
        let close = |v: f64| SeriesPoint {
            speed_rpm: Some(v),
            load_n_m: Some(v / 50.0),
            faults: None,
            gear_faults: None,
            bearing_faults: None,
            parameters: BTreeMap::new(),
            seed: None,
        };
        assert_eq!(close(600.04).dir_name(), "speed-0600.04rpm-load-012.0008Nm");
        assert_eq!(close(-600.0).dir_name(), "speed--0600.0rpm-load--012.0Nm");
        assert_ne!(close(600.0).dir_name(), close(600.0 + 1e-9).dir_name());
        assert_eq!(pts[4].label(), "at 1200 rpm, 12 N m");
        let run = s.at_point(&pts[4]);
        assert_eq!(run.speed, Profile::constant(1200.0));
        assert_eq!(run.load.torque, Profile::constant(12.0));
        assert!(run.series.is_none());
        // Loads alone keep the scenario's speed profile and the old directory names.
        let loads = Scenario::built_in("load-series").unwrap().unwrap();
        let pts = loads.series_points();
        assert_eq!(pts.len(), 5);
        assert_eq!(pts[1].dir_name(), "load-012.0Nm");
        assert_eq!(loads.at_point(&pts[1]).speed, loads.speed);
        // No series: one run, the scenario itself.
        let one = Scenario::built_in("steady-600").unwrap().unwrap();
        let pts = one.series_points();
        assert_eq!(pts.len(), 1);
        assert_eq!(one.at_point(&pts[0]), one);
        // Fault sets, innermost: the healthy inverter and an open switch at each load.
        let text = "name = \"f\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[[faults]]\ntime_s = 0.2\nswitch = \"c-upper\"\n[series]\nload_n_m = [6.0, 12.0]\nfaults = [[], [{ time_s = 0.5, switch = \"a-lower\" }, { time_s = 0.7, switch = \"b-arm\" }]]\n";
        let s = Scenario::parse(text, "f.toml").unwrap();
        let pts = s.series_points();
        assert_eq!(pts.len(), 4);
        assert_eq!(pts[0].dir_name(), "load-006.0Nm-healthy");
        assert_eq!(
            pts[1].dir_name(),
            "load-006.0Nm-a-lower-at-0.500s+b-arm-at-0.700s"
        );
        assert_eq!(pts[2].label(), "at 12 N m, healthy");
        // The set replaces the scenario's own faults, the healthy set removes them.
        assert!(s.at_point(&pts[0]).faults.is_empty());
        assert_eq!(s.at_point(&pts[1]).faults.len(), 2);
        assert_eq!(s.at_point(&pts[1]).drive_faults().len(), 2);
        // Parameter values: every combination, the first key (in sorted order) outermost.
        let text = "name = \"p\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nload_n_m = [6.0]\n[series.parameters]\n\"sun_bearing.clearance_um\" = [0.0, 10.0]\n\"mesh_error.planet_runout_um\" = [1.0, 20.0, 40.0]\n";
        let s = Scenario::parse(text, "p.toml").unwrap();
        let pts = s.series_points();
        assert_eq!(pts.len(), 6);
        assert_eq!(
            pts[1].dir_name(),
            "load-006.0Nm-mesh_error.planet_runout_um-1-sun_bearing.clearance_um-10"
        );
        assert_eq!(pts[4].parameters["mesh_error.planet_runout_um"], 40.0);
        assert_eq!(
            pts[5].label(),
            "at 6 N m, mesh_error.planet_runout_um = 40, sun_bearing.clearance_um = 10"
        );
        // An empty series, a bad speed, a late fault in a set, faults with
        // the averaged inverter, and parameters that are no parameter, are not numbers or
        // are refused name their fields.
        let fault = |t: f64, sw: &str| format!("{{ time_s = {t}, switch = \"{sw}\" }}");
        for (top, series, field) in [
            ("", "[series]\n".to_string(), "series"),
            (
                "",
                "[series]\nspeed_rpm = [1e9]\n".to_string(),
                "series.speed_rpm",
            ),
            (
                "",
                format!("[series]\nfaults = [[{}]]\n", fault(5.0, "a-lower")),
                "series.faults.0.0.time_s",
            ),
            (
                "drive = \"foc-averaged\"\n",
                format!("[series]\nfaults = [[{}]]\n", fault(0.5, "a-lower")),
                "drive",
            ),
            (
                "",
                "[series.parameters]\n\"mesh_error.planet_runot_um\" = [1.0]\n".to_string(),
                "series.parameters",
            ),
            (
                "",
                "[series.parameters]\n\"drive.supply\" = [1.0]\n".to_string(),
                "series.parameters",
            ),
            (
                "",
                "[series.parameters]\n\"sun_bearing.clearance_um\" = [5.0, -1.0]\n".to_string(),
                "series.parameters",
            ),
            (
                "",
                "[series.parameters]\n\"gear.sun.teeth\" = []\n".to_string(),
                "series.parameters",
            ),
        ] {
            let t = format!(
                "name = \"x\"\nduration_s = 1.0\n{top}[speed]\npoints = [[0.0, 600.0]]\n{series}"
            );
            let e = Scenario::parse(&t, "x.toml").unwrap_err();
            assert_eq!(e.field_path(), Some(field), "{e:?}");
        }
        // A bad switch in a set is reported where it is written.
        let t = format!(
            "name = \"x\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nfaults = [[], [{}]]\n",
            fault(0.5, "d-lower")
        );
        let e = Scenario::parse(&t, "x.toml").unwrap_err();
        assert!(
            matches!(&e, ConfigError::Syntax { message, location: Some((6, _)), .. }
                if message.contains("`d-lower` is not a switch")),
            "{e:?}"
        );
    }

    #[test]
    fn seeds_and_repeats_are_the_innermost_level() {
        let head = "name = \"s\"\nduration_s = 1.0\nseed = 9\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nload_n_m = [6.0, 12.0]\n";
        let s = Scenario::parse(&format!("{head}seeds = [0, 7]\n"), "s.toml").unwrap();
        let pts = s.series_points();
        assert_eq!(pts.len(), 4);
        assert_eq!(pts[1].dir_name(), "load-006.0Nm-seed-007");
        assert_eq!(pts[2].label(), "at 12 N m, seed 0");
        assert_eq!(s.at_point(&pts[1]).seed, 7);
        assert_eq!(s.at_point(&pts[2]).seed, 0);
        let r = Scenario::parse(&format!("{head}repeats = 3\n"), "s.toml").unwrap();
        let seeds: Vec<Option<u64>> = r.series_points().iter().map(|p| p.seed).collect();
        assert_eq!(seeds, [1, 2, 3, 1, 2, 3].map(Some));
        // Without a seed level every run keeps the scenario's seed.
        let n = Scenario::parse(head, "s.toml").unwrap();
        assert!(n.series_points().iter().all(|p| p.seed.is_none()));
        assert_eq!(n.at_point(&n.series_points()[0]).seed, 9);
        // Seeds alone make a series; seeds with repeats, or no repeat, are refused.
        let alone = "name = \"s\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[series]\nrepeats = 2\n";
        assert_eq!(
            Scenario::parse(alone, "s.toml")
                .unwrap()
                .series_points()
                .len(),
            2
        );
        for bad in ["seeds = [1]\nrepeats = 2\n", "repeats = 0\n"] {
            let e = Scenario::parse(&format!("{head}{bad}"), "s.toml").unwrap_err();
            assert_eq!(e.field_path(), Some("series.repeats"), "{bad}: {e:?}");
        }
    }

    #[test]
    fn absurd_decimation_ratios_are_refused() {
        for (rate, step) in [("1.0", "1e-5"), ("0.001", "1e-5"), ("12800.0", "1e-12")] {
            let t = format!(
                "name = \"x\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[solver]\nstep_s = {step}\n[output]\nsample_rate_hz = {rate}\n"
            );
            let e = Scenario::parse(&t, "x.toml").unwrap_err();
            assert_eq!(
                e.field_path(),
                Some("output.sample_rate_hz"),
                "{rate} {step}: {e:?}"
            );
        }
        // The built-ins and the slowest rate allowed at the default step run.
        let t = "name = \"x\"\nduration_s = 1.0\n[speed]\npoints = [[0.0, 600.0]]\n[output]\nsample_rate_hz = 100.0\n";
        assert!(Scenario::parse(t, "x.toml").is_ok());
    }

    #[test]
    fn step_divides_the_output_period() {
        let s = Scenario::built_in("steady-1200").unwrap().unwrap();
        let (h, n) = s.step_plan();
        assert_eq!(n, 8);
        assert!((h * n as f64 - 1.0 / 12_800.0).abs() < 1e-18);
        assert!(h <= 1e-5);
    }

    #[test]
    fn a_profile_point_is_two_numbers() {
        let text = "name = \"p\"\nduration_s = 0.05\n[speed]\npoints = [[0.0, 600.0], [0.01, 700.0, 5.0]]\n";
        let e = Scenario::parse(text, "p.toml").unwrap_err().to_string();
        assert!(e.contains("point 1 has 3 numbers, not 2"), "{e}");
        let e = Scenario::parse(&text.replace(", 700.0, 5.0]", "]"), "p.toml").unwrap_err();
        assert!(e.to_string().contains("point 1 has 1 number, not 2"), "{e}");
        assert!(Scenario::parse(&text.replace(", 5.0]", "]"), "p.toml").is_ok());
    }

    /// A channel listed twice, or a sensor named like a channel of the model, is refused
    /// before the run, where it stands (they failed after the simulation, writing the
    /// files: a duplicate npz member, two `time_s` columns).
    #[test]
    fn a_channel_twice_or_a_sensor_named_as_a_channel_is_refused_before_the_run() {
        let text = "name = \"c\"\nduration_s = 0.05\n[speed]\npoints = [[0.0, 600.0]]\n[output]\nchannels = [\"i_a\", \"i_b\", \"i_a\"]\n";
        let e = Scenario::parse(text, "c.toml").unwrap_err();
        assert_eq!(e.field_path(), Some("output.channels.2"), "{e:?}");
        let s = Scenario::parse(&text.replace(", \"i_a\"]", "]"), "c.toml").unwrap();
        for name in ["time_s", "i_a", "motor_speed_rpm"] {
            let params =
                format!("[[sensors]]\nname = \"{name}\"\nkind = \"current\"\nphase = \"a\"\n");
            let source = ConfigSource::new("p.toml", &params);
            let config = source.parse().unwrap();
            let e = crate::check_channels(&s, &config).unwrap_err();
            assert!(
                matches!(&e, crate::SystemError::Sensor(f) if f.path == "sensors.0.name"),
                "{name}: {e:?}"
            );
            let e = crate::run::simulate(&config, &s, &mut |_| true).unwrap_err();
            assert!(matches!(e, crate::SystemError::Sensor(_)), "{name}: {e:?}");
        }
    }

    #[test]
    fn gear_and_bearing_fault_sets_are_series_levels_with_names() {
        let text = epicycle_testkit::scenarios::FAULT_SETS;
        let s = Scenario::parse(text, "gf.toml").unwrap();
        let names: Vec<String> = s.series_points().iter().map(|p| p.dir_name()).collect();
        assert_eq!(
            names,
            [
                "load-012.0Nm-gears-healthy-bearing-healthy",
                "load-012.0Nm-gears-healthy-outer-race-1.0x0.05mm",
                "load-012.0Nm-sun-t0-crack-1.0mm-bearing-healthy",
                "load-012.0Nm-sun-t0-crack-1.0mm-outer-race-1.0x0.05mm",
                "load-012.0Nm-planet2-t3-missing-bearing-healthy",
                "load-012.0Nm-planet2-t3-missing-outer-race-1.0x0.05mm",
            ]
        );
        // A rule of the fault alone is named where it stands.
        let bad = text.replace("length_mm = 1.0", "length_mm = -1.0");
        let e = Scenario::parse(&bad, "gf.toml").unwrap_err();
        assert_eq!(
            e.field_path(),
            Some("series.gear_faults.1.0.length_mm"),
            "{e:?}"
        );
    }
}
