//! `epicycle.scenarios()` and `epicycle.Scenario`: what to simulate, as the command line
//! reads it (`epicycle_system::Scenario`).

use crate::config::{drop_nulls, to_python};
use crate::error::{config_error, front_error};
use crate::text_or_path;
use epicycle_system::BUILT_IN;
use epicycle_system::Scenario as LibScenario;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The built-in scenarios (the paper's cases): a list of dicts with `name`, `duration_s`
/// and `description`.
#[pyfunction]
pub fn scenarios(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyAny>>> {
    let mut rows = Vec::new();
    for (name, _) in BUILT_IN {
        let s = builtin(name)?;
        let row = PyDict::new(py);
        row.set_item("name", &s.scenario.name)?;
        row.set_item("duration_s", s.scenario.duration_s)?;
        row.set_item("description", &s.scenario.description)?;
        rows.push(row.into_any());
    }
    Ok(rows)
}

/// The recorder's channels (planet-indexed ones for `planets` planets): a list of dicts
/// with `name`, `unit` and `description`, the list `epicycle scenarios --channels` prints.
/// The sensors' channels (`[[sensors]]`, one each) follow: `config`'s, whose planets the
/// list then takes too, or the built-in parameters' (a ring accelerometer and a motor
/// encoder).
#[pyfunction]
#[pyo3(signature = (planets = 3, config = None))]
pub fn channels<'py>(
    py: Python<'py>,
    planets: usize,
    config: Option<&crate::config::Config>,
) -> PyResult<Bound<'py, PyAny>> {
    let planets = config.map_or(planets, |c| c.config.planets.count as usize);
    if planets == 0 || planets > epicycle_system::MAX_PLANETS {
        return Err(PyValueError::new_err(format!(
            "planets = {planets}: the model takes 1 to {} planets",
            epicycle_system::MAX_PLANETS
        )));
    }
    let mut list = epicycle_system::channels(planets);
    let builtin;
    let sensors = match config {
        Some(c) => &c.config.sensors,
        None => {
            builtin = crate::config::Config::builtin();
            &builtin.config.sensors
        }
    };
    list.extend(epicycle_system::sensor_channels(sensors));
    to_python(py, &list)
}

/// Every kind of gear tooth fault and sun-bearing defect with its fields (name, unit,
/// default, meaning): the list `epicycle faults` prints, for `Config.with_faults` and a
/// scenario's `series.gear_faults` / `series.bearing_faults`.
#[pyfunction]
pub fn faults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_python(py, &epicycle_params::FAULT_KINDS)
}

fn builtin(name: &str) -> PyResult<Scenario> {
    match LibScenario::built_in(name) {
        Some(Ok(scenario)) => Ok(Scenario { scenario }),
        Some(Err(e)) => Err(config_error(&e)),
        None => {
            let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
            Err(PyValueError::new_err(format!(
                "no built-in scenario `{name}`: the built-in scenarios are {}",
                names.join(", ")
            )))
        }
    }
}

/// A scenario: the speed and load profiles, faults, solver and recorded channels of a
/// run, and optionally a `[series]` of runs. Immutable: `replace` returns a new one.
#[pyclass(module = "epicycle", frozen)]
#[derive(Debug, Clone)]
pub struct Scenario {
    pub(crate) scenario: LibScenario,
}

impl Scenario {
    fn parse(name: &str, text: &str) -> PyResult<Self> {
        let scenario = LibScenario::parse(text, name).map_err(|e| config_error(&e))?;
        Ok(Self { scenario })
    }

    /// A built-in name, a path or a `Scenario`, as `simulate` and `run_series` take it.
    pub(crate) fn resolve(any: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(s) = any.cast::<Scenario>() {
            return Ok(s.get().clone());
        }
        let is_path = any.extract::<String>().is_ok_and(|s| !s.contains('\n'))
            || any.hasattr("__fspath__").unwrap_or(false);
        if is_path {
            // A built-in name or a scenario file, as on the command line.
            let path: std::path::PathBuf = any.extract()?;
            let scenario =
                epicycle::scenario::load(&path.to_string_lossy()).map_err(front_error)?;
            return Ok(Self { scenario });
        }
        let (name, text) = text_or_path(any, "<scenario>")?;
        Self::parse(&name, &text)
    }

    /// A copy with some fields replaced, checked; a refused value raises `ConfigError`
    /// naming the field (it was set from Python, so the message does not point into the
    /// scenario's text).
    pub(crate) fn with_fields(
        &self,
        duration: Option<f64>,
        channels: Option<Vec<String>>,
        record_from: Option<f64>,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        let overrides = epicycle::Overrides {
            duration_s: duration,
            from_s: record_from,
            channels,
            seed,
        };
        let scenario = overrides
            .apply(&self.scenario, epicycle::Shell::Python)
            .map_err(front_error)?;
        Ok(Self { scenario })
    }
}

#[pymethods]
impl Scenario {
    /// A built-in name, a scenario file (a path) or TOML text: what `simulate` and
    /// `run_series` take.
    #[staticmethod]
    fn load(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        Self::resolve(source)
    }

    /// A built-in scenario by name (`epicycle.scenarios()` lists them).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        builtin(name)
    }

    /// A scenario from a TOML file (a path: `str` or `os.PathLike`) or TOML text, the
    /// format `epicycle scenarios --show NAME` prints. A `str` is taken as a path when it
    /// names an existing file and has no line break; otherwise as the text.
    #[staticmethod]
    fn from_toml(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (name, text) = text_or_path(source, "<scenario>")?;
        Self::parse(&name, &text)
    }

    /// A scenario from a dict with the keys of the TOML file, e.g.
    /// `{"name": "ramp", "duration_s": 1.0, "speed": {"points": [[0, 0], [0.5, 1200]]}}`.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut value: serde_json::Value = pythonize::depythonize(d.as_any()).map_err(|e| {
            PyValueError::new_err(format!(
                "the scenario dict cannot be read: {e} (use str, int, float, bool, None, lists and dicts)"
            ))
        })?;
        // None stands for an absent key (as `to_dict` writes an unset option); TOML has no
        // null.
        drop_nulls(&mut value);
        let text = toml::to_string(&value).map_err(|e| {
            PyValueError::new_err(format!("the scenario dict cannot be written as TOML: {e}"))
        })?;
        Self::parse("<scenario dict>", &text)
    }

    /// A copy with some fields replaced: `duration` [s], `channels` (names as in
    /// `epicycle.channels()`), `record_from` [s] (start of the recorded window), `seed` and
    /// `noise_seed` (the sensors' noise drawn apart from the run's phases).
    #[pyo3(signature = (*, duration = None, channels = None, record_from = None, seed = None, noise_seed = None))]
    fn replace(
        &self,
        duration: Option<f64>,
        channels: Option<Vec<String>>,
        record_from: Option<f64>,
        seed: Option<u64>,
        noise_seed: Option<u64>,
    ) -> PyResult<Self> {
        let mut s = self.with_fields(duration, channels, record_from, seed)?;
        if noise_seed.is_some() {
            s.scenario.noise_seed = noise_seed;
        }
        Ok(s)
    }

    /// The scenario's name (its run directory's name).
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// One line saying what it is.
    #[getter]
    fn description(&self) -> &str {
        &self.scenario.description
    }

    /// Simulated time [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.scenario.duration_s
    }

    /// The recorded channels (empty: all).
    #[getter]
    fn channels(&self) -> Vec<String> {
        self.scenario.output.channels.clone()
    }

    /// Whether the scenario has a `[series]` of runs (run it with `run_series`).
    #[getter]
    fn is_series(&self) -> bool {
        self.scenario.series.is_some()
    }

    /// The names of its runs: one per combination of the series' levels (the run
    /// directories `run_series` writes), or the scenario's own name.
    #[getter]
    fn runs(&self) -> Vec<String> {
        if self.scenario.series.is_none() {
            return vec![self.scenario.name.clone()];
        }
        self.scenario
            .series_points()
            .iter()
            .map(|p| p.dir_name())
            .collect()
    }

    /// The scenario as a dict with the keys of the TOML file.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.scenario)
    }

    /// The scenario as TOML, readable by `from_toml` and by `epicycle simulate FILE`.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.scenario)
            .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(format!("internal error: {e}")))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, duration={} s{})",
            self.scenario.name,
            self.scenario.duration_s,
            if self.is_series() {
                format!(", runs={}", self.scenario.series_points().len())
            } else {
                String::new()
            }
        )
    }
}
