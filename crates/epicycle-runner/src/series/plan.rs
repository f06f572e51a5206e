//! A series planned: its points expanded into checked runs ([`Series`], [`PlannedRun`]),
//! and what defines it ([`Definition`]).

use super::*;

/// One run of a series: its levels, and the scenario and parameters they make.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Position in the series (0-based, in the series' order).
    pub index: usize,
    /// The levels of this run.
    pub point: SeriesPoint,
    /// The scenario with the levels in place (no series of its own).
    pub scenario: Scenario,
    /// The parameters: the file's, with the point's parameter values in place and the
    /// phases its seed draws ([`epicycle_system::seeded`]).
    pub config: Config,
    /// The run's directory name within its series (`load-012.0Nm`).
    pub name: String,
    /// "load-series at 12 N m", for progress bars and summaries.
    pub title: String,
}

/// A scenario's runs, expanded and checked.
#[derive(Debug, Clone)]
pub struct Series {
    pub(super) runs: Vec<PlannedRun>,
    /// Whether the scenario has a `[series]` (its runs get a series directory).
    pub(super) is_series: bool,
    /// What defines the series (for resuming).
    pub(super) definition: Definition,
}

impl Series {
    /// Expand `scenario`'s series over the parameters of `source` (already parsed as
    /// `config`). Every point's parameter set is built and checked here (with the phases
    /// of its seed, [`epicycle_system::seeded`]), and run names must be unique, so a series that cannot
    /// run fails before its first run.
    pub fn new(
        scenario: &Scenario,
        source: &ConfigSource,
        config: &Config,
    ) -> Result<Self, RunnerError> {
        epicycle_system::check_channels(scenario, config)?;
        let points = scenario.series_points();
        let mut runs: Vec<PlannedRun> = Vec::with_capacity(points.len());
        // The fault sets (with the parameter values they meet) already built once: a
        // gearbox is built per distinct combination, not per point.
        let mut fitted: BTreeSet<String> = BTreeSet::new();
        for (index, point) in points.into_iter().enumerate() {
            let mut config = if point.parameters.is_empty() {
                config.clone()
            } else {
                let values: Vec<(&str, f64)> = point
                    .parameters
                    .iter()
                    .map(|(k, v)| (k.as_str(), *v))
                    .collect();
                source
                    .parse_with(&values)
                    .map_err(|error| RunnerError::SeriesParameters {
                        levels: point.label().trim_start_matches("at ").to_string(),
                        error: Box::new(error),
                    })?
            };
            if point.gear_faults.is_some() || point.bearing_faults.is_some() {
                if let Some(g) = &point.gear_faults {
                    config.gear_faults = g.clone();
                }
                if let Some(b) = &point.bearing_faults {
                    config.bearing_faults = b.clone();
                }
                // Checked once: a rule of the fault set is named where the set stands in
                // the scenario, any other in the parameter file.
                let checked = config.clone().checked().map_err(|errors| {
                    let (of_faults, others): (Vec<_>, Vec<_>) = errors.into_iter().partition(|f| {
                        f.path.starts_with("gear_faults") || f.path.starts_with("bearing_faults")
                    });
                    match of_faults.first() {
                        Some(f) => fault_error(scenario, &point, f),
                        // `checked` fails with at least one rule: here all are others.
                        None => RunnerError::SeriesParameters {
                            levels: point.label().trim_start_matches("at ").to_string(),
                            error: Box::new(source.locate_all_of(others)),
                        },
                    }
                })?;
                let key = format!(
                    "{:?}\n{:?}\n{:?}",
                    point.gear_faults, point.bearing_faults, point.parameters
                );
                if fitted.insert(key)
                    && let Err(e) = epicycle_planetary::PlanetaryModel::from_config(&checked)
                {
                    return Err(fault_error(scenario, &point, e.field()));
                }
            }
            let name = point.dir_name();
            if let Some(first) = runs.iter().find(|r| r.name == name) {
                return Err(RunnerError::DuplicateRun {
                    name,
                    first: first.point.label(),
                    second: point.label(),
                });
            }
            let title = format!("{} {}", scenario.name, point.label())
                .trim_end()
                .to_string();
            let at = scenario.at_point(&point);
            let config = epicycle_system::seeded(&config, at.seed);
            runs.push(PlannedRun {
                index,
                scenario: at,
                point,
                config,
                name,
                title,
            });
        }
        Ok(Self {
            definition: Definition::new(scenario, config, runs.len())?,
            runs,
            is_series: scenario.series.is_some(),
        })
    }

    /// What defines the series: a series directory is resumed only under the same one.
    pub fn definition(&self) -> &Definition {
        &self.definition
    }

    /// The runs, in the series' order.
    pub fn runs(&self) -> &[PlannedRun] {
        &self.runs
    }

    /// Number of runs.
    pub fn len(&self) -> usize {
        self.runs.len()
    }

    /// True without runs (never for a checked scenario).
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Whether the scenario has a `[series]`: its runs are written into one series
    /// directory (a scenario without one is a single run).
    pub fn is_series(&self) -> bool {
        self.is_series
    }

    /// Refuse to start when `jobs` runs at a time could hold more recorded samples than
    /// `limit_bytes` (`RunnerError::TooLarge`): the largest run's samples times channels
    /// times 8, `jobs` times.
    pub fn check_memory(&self, jobs: usize, limit_bytes: f64) -> Result<(), RunnerError> {
        let largest = self
            .runs
            .iter()
            .map(|r| recording_bytes(&r.scenario, &r.config))
            .fold(0.0, f64::max);
        if largest * jobs as f64 > limit_bytes {
            return Err(RunnerError::TooLarge {
                bytes: largest * jobs as f64,
                limit: limit_bytes,
                jobs,
            });
        }
        Ok(())
    }

    /// Simulate run `index` alone. `progress` is called now and then with the simulated
    /// time; returning false stops the run. Returns the recording and the wall time [s].
    pub fn simulate_point(
        &self,
        index: usize,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<(Recording, f64), RunnerError> {
        let run = self.runs.get(index).ok_or(RunnerError::NoSuchRun {
            index,
            runs: self.runs.len(),
        })?;
        let t0 = Instant::now();
        let rec = simulate(&run.config, &run.scenario, progress)?;
        Ok((rec, t0.elapsed().as_secs_f64()))
    }
}

/// The rule `f` broken by a point's fault sets or by the gearbox built with them, as an
/// error at the set's place in the scenario file (`gear_faults.0.tooth` of the point's
/// parameters -> `series.gear_faults.2.0.tooth`). The point's gearbox is built as its run
/// will build it, so that a set the parameter file's gearbox cannot take (a tooth it does
/// not have, a crack through its tooth, missing teeth that leave no load path) is refused
/// before the first run.
pub(super) fn fault_error(scenario: &Scenario, point: &SeriesPoint, f: &FieldError) -> RunnerError {
    let series = scenario.series.as_ref();
    let place = |list: &str, rest: &str, at: Option<usize>| match at {
        Some(k) => format!("series.{list}.{k}{rest}"),
        None => format!("{list}{rest}"),
    };
    let path = if let Some(rest) = f.path.strip_prefix("gear_faults") {
        let at = series.and_then(|s| {
            s.gear_faults
                .iter()
                .position(|g| Some(g) == point.gear_faults.as_ref())
        });
        place("gear_faults", rest, at)
    } else if let Some(rest) = f.path.strip_prefix("bearing_faults") {
        let at = series.and_then(|s| {
            s.bearing_faults
                .iter()
                .position(|b| Some(b) == point.bearing_faults.as_ref())
        });
        place("bearing_faults", rest, at)
    } else {
        f.path.clone()
    };
    RunnerError::SeriesFaults {
        levels: point.label().trim_start_matches("at ").to_string(),
        error: FieldError::new(path, f.rule.clone(), f.help.clone()),
    }
}

/// What defines a series: the code version, the scenario (with its `[series]`) and the
/// parameter set (the file merged over the defaults). Runs made under one definition are
/// only resumed under the same one. Stored in [`DEFINITION_FILE`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// Format of this file (1).
    pub epicycle_series: u32,
    /// SHA-256 (hex) of `epicycle <version>\n`, the scenario's JSON, `\n` and the
    /// parameters' JSON: the same on every machine for the same inputs.
    pub sha256: String,
    /// The epicycle version (`CARGO_PKG_VERSION`).
    pub epicycle_version: String,
    /// SHA-256 (hex) of the scenario's JSON.
    pub scenario_sha256: String,
    /// SHA-256 (hex) of the parameter set's JSON.
    pub parameters_sha256: String,
    /// Runs in the series.
    pub runs: usize,
    /// The scenario (for the record, and to say what changed).
    pub scenario: serde_json::Value,
    /// The parameter set.
    pub parameters: serde_json::Value,
}

pub(super) fn sha256_hex(parts: &[&[u8]]) -> String {
    let mut h = Sha256::new();
    for p in parts {
        h.update(p);
    }
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

impl Definition {
    /// The definition of `scenario`'s series over `config`, of `runs` runs.
    pub fn new(scenario: &Scenario, config: &Config, runs: usize) -> Result<Self, RunnerError> {
        let json = |what: &str, r: Result<String, serde_json::Error>| {
            r.map_err(|e| RunnerError::output(Path::new(DEFINITION_FILE), format!("{what}: {e}")))
        };
        let sc = json("the scenario", serde_json::to_string(scenario))?;
        let cfg = json("the parameters", serde_json::to_string(config))?;
        let version = env!("CARGO_PKG_VERSION");
        let value = |text: &str| serde_json::from_str(text).unwrap_or(serde_json::Value::Null);
        Ok(Self {
            epicycle_series: 1,
            sha256: sha256_hex(&[
                format!("epicycle {version}\n").as_bytes(),
                sc.as_bytes(),
                b"\n",
                cfg.as_bytes(),
            ]),
            epicycle_version: version.to_string(),
            scenario_sha256: sha256_hex(&[sc.as_bytes()]),
            parameters_sha256: sha256_hex(&[cfg.as_bytes()]),
            runs,
            scenario: value(&sc),
            parameters: value(&cfg),
        })
    }

    /// What differs between the definition `old` on disk and this one, in words.
    pub fn differences(&self, old: &Definition) -> String {
        let mut what = Vec::new();
        if old.epicycle_version != self.epicycle_version {
            what.push(format!(
                "epicycle {} wrote it, this is epicycle {}",
                old.epicycle_version, self.epicycle_version
            ));
        }
        if old.scenario_sha256 != self.scenario_sha256 {
            what.push(match first_difference("", &old.scenario, &self.scenario) {
                Some(p) => format!("the scenario differs at `{p}`"),
                None => "the scenario differs".into(),
            });
        }
        if old.parameters_sha256 != self.parameters_sha256 {
            what.push(
                match first_difference("", &old.parameters, &self.parameters) {
                    Some(p) => format!("the parameters differ at `{p}`"),
                    None => "the parameters differ".into(),
                },
            );
        }
        if what.is_empty() {
            what.push("its definition differs".into());
        }
        format!("a series of another definition ({})", what.join("; "))
    }
}

/// The dotted path of the first place where `a` and `b` differ.
pub(super) fn first_difference(
    path: &str,
    a: &serde_json::Value,
    b: &serde_json::Value,
) -> Option<String> {
    use serde_json::Value;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let keys: BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(&join(k), u, v),
                _ => Some(join(k)),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(&join(&i.to_string()), u, v)),
        _ if a == b => None,
        _ => Some(if path.is_empty() {
            "(all)".into()
        } else {
            path.into()
        }),
    }
}
