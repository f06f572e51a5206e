//! `epicycle.params()` and `epicycle.Config`: the parameter tree, read and overridden with
//! the command line's rules (`epicycle_params::ConfigSource`).

use crate::error::front_error;
use crate::text_or_path;
use epicycle_params::{Config as LibConfig, ConfigSource};
use pyo3::exceptions::{PyKeyError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

/// The complete default parameter tree as nested dicts; keys carry their units
/// (`face_width_mm`), as in the TOML file that `epicycle params` prints.
#[pyfunction]
pub fn params(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    to_python(py, &LibConfig::default())
}

/// A library value as Python objects, as its JSON reads (`run.json`, `--json`): maps as
/// dicts, sequences as lists, `None` for null.
pub fn to_python<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let internal = |e: &dyn std::fmt::Display| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("internal error: {e}"))
    };
    let json = serde_json::to_value(value).map_err(|e| internal(&e))?;
    pythonize::pythonize(py, &json).map_err(|e| internal(&e))
}

/// Remove every `null` of a map, at any depth.
pub(crate) fn drop_nulls(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|_, x| !x.is_null());
            m.values_mut().for_each(drop_nulls);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(drop_nulls),
        _ => {}
    }
}

/// A parameter set: the built-in defaults (the paper's gearbox and motor), overlaid with a
/// parameter file and with values set by dotted path. Immutable: `with_values` returns a
/// new set. Every rule of the command line is checked when it is made, the gear geometry
/// included.
#[pyclass(module = "epicycle", frozen)]
#[derive(Debug, Clone)]
pub struct Config {
    pub(crate) source: ConfigSource,
    pub(crate) values: Vec<(String, f64)>,
    pub(crate) config: LibConfig,
}

impl Config {
    /// Parse `source` with `values` and run every check.
    pub(crate) fn build(source: ConfigSource, values: Vec<(String, f64)>) -> PyResult<Self> {
        let pairs: Vec<(&str, f64)> = values.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        // The same checks as every command: the rules, the gear set's geometry
        // (coaxiality, assembly, interference) and the model built from it.
        let loaded = epicycle::Parameters::from_text(source.name(), source.text(), &pairs)
            .map_err(front_error)?;
        Ok(Self {
            source: loaded.source,
            values,
            config: loaded.config.into_inner(),
        })
    }

    /// The built-in defaults.
    pub(crate) fn builtin() -> Self {
        Self {
            source: ConfigSource::builtin(),
            values: Vec::new(),
            config: LibConfig::default(),
        }
    }
}

#[pymethods]
impl Config {
    /// The built-in defaults (the paper's system).
    #[new]
    fn new() -> Self {
        Self::builtin()
    }

    /// Parameters from a TOML file (a path: `str` or `os.PathLike`) or TOML text, laid over
    /// the built-in defaults. A `str` is taken as a path when it names an existing file and
    /// has no line break; otherwise as the text.
    #[staticmethod]
    fn from_toml(source: &Bound<'_, PyAny>) -> PyResult<Self> {
        let (name, text) = text_or_path(source, "<parameters>")?;
        Self::build(ConfigSource::new(&name, &text), Vec::new())
    }

    /// A new parameter set with some numeric parameters replaced, by dotted path:
    /// `cfg.with_values({"mesh_error.planet_runout_um": 10.0})`. The paths, rules and
    /// messages are those of a scenario's `[series.parameters]`: a misspelt path names the
    /// nearest key, a value the rules refuse raises `ConfigError`.
    fn with_values(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut all = self.values.clone();
        for (key, value) in values.iter() {
            let key: String = key.extract().map_err(|_| {
                PyTypeError::new_err("parameter paths are strings, e.g. \"gear.sun.teeth\"")
            })?;
            if !(value.is_instance_of::<PyFloat>() || value.is_instance_of::<PyInt>())
                || value.is_instance_of::<pyo3::types::PyBool>()
            {
                return Err(PyTypeError::new_err(format!(
                    "`{key}`: a number is needed, got {}",
                    value.get_type().name()?
                )));
            }
            let v: f64 = value.extract()?;
            all.retain(|(k, _)| *k != key);
            all.push((key, v));
        }
        Self::build(self.source.clone(), all)
    }

    /// A new parameter set with its gear faults and/or sun-bearing defects replaced:
    /// `cfg.with_faults(gear=[{"kind": "crack", "gear": "sun", "length_mm": 1.5}])`, each a
    /// dict with the keys of a `[[gear_faults]]` or `[[bearing_faults]]` entry (`epicycle
    /// faults` lists them); an empty list removes them, `None` keeps them.
    #[pyo3(signature = (*, gear = None, bearing = None))]
    fn with_faults(
        &self,
        gear: Option<&Bound<'_, pyo3::types::PyList>>,
        bearing: Option<&Bound<'_, pyo3::types::PyList>>,
    ) -> PyResult<Self> {
        let mut source = self.source.clone();
        for (key, list) in [("gear_faults", gear), ("bearing_faults", bearing)] {
            let Some(list) = list else { continue };
            let mut tables = Vec::new();
            for (i, entry) in list.iter().enumerate() {
                let mut value: serde_json::Value = pythonize::depythonize(&entry).map_err(|e| {
                    PyTypeError::new_err(format!(
                        "{key}[{i}] cannot be read: {e} (give a dict of str, int, float and bool)"
                    ))
                })?;
                drop_nulls(&mut value);
                let table: toml::Table = serde_json::from_value::<toml::Value>(value)
                    .ok()
                    .and_then(|v| v.as_table().cloned())
                    .ok_or_else(|| {
                        PyTypeError::new_err(format!(
                            "{key}[{i}]: each fault is a dict, e.g. {{\"kind\": \"missing\", \"gear\": \"sun\"}}"
                        ))
                    })?;
                tables.push(table);
            }
            source = source.with_tables(key, tables);
        }
        Self::build(source, self.values.clone())
    }

    /// The whole parameter tree as nested dicts (units in the keys).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.config)
    }

    /// The whole parameter set as TOML (without comments), readable by `from_toml` and by
    /// `epicycle --config`.
    fn to_toml(&self) -> String {
        self.config.to_toml()
    }

    /// One parameter by dotted path, e.g. `cfg["gear.sun.teeth"]`.
    fn __getitem__<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        let mut node = self.to_dict(py)?;
        for part in path.split('.') {
            let next = match part.parse::<usize>() {
                Ok(i) if node.is_instance_of::<pyo3::types::PyList>() => node.get_item(i),
                _ => node.get_item(part),
            };
            node = next.map_err(|_| PyKeyError::new_err(format!("no parameter `{path}`")))?;
        }
        Ok(node)
    }

    /// Name of the file the parameters came from (`<built-in defaults>` for none).
    #[getter]
    fn source(&self) -> &str {
        self.source.name()
    }

    /// The values set with `with_values`, in the order given.
    #[getter]
    fn values(&self) -> Vec<(String, f64)> {
        self.values.clone()
    }

    fn __repr__(&self) -> String {
        if self.values.is_empty() {
            format!("Config(source={:?})", self.source.name())
        } else {
            format!(
                "Config(source={:?}, values={:?})",
                self.source.name(),
                self.values
            )
        }
    }
}
