//! The pieces of `epicycle.sweep` (a series on a process pool or a Dask cluster): the
//! client's `SeriesWriter` over the library's manifest (`epicycle_runner::series::Manifest`),
//! and `run_point`, the task a worker process runs (`series::commit_point`). The task is
//! described by plain values (the scenario as TOML, the parameter file's name and text and
//! the values set on it, the point's index and the output), so that any process, on any
//! machine that sees the output directory, can run it.

use crate::config::Config;
use crate::control::interruptible;
use crate::error::runner_error as system_error;
use crate::run::{config_of, formats_of};
use crate::scenario::Scenario;
use epicycle_params::ConfigSource;
use epicycle_report::RunDirWriter;
use epicycle_runner::RunnerError;
use epicycle_runner::series::{self, Manifest, ManifestLine, Series};
use epicycle_system::{Scenario as LibScenario, SystemError};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

/// What a worker needs to run one point: (scenario TOML, parameter file name, its text, the
/// values set on it, index, output directory, formats, figures).
type Task = (
    String,
    String,
    String,
    Vec<(String, f64)>,
    usize,
    String,
    Vec<String>,
    bool,
);

/// The series directory of a sweep, held by the process that records the runs: its
/// manifest (one per label, appended and flushed to disk line by line), the runs still to
/// do, the task of each, and the rebuilt `series.json` and `index.csv` at the end.
#[pyclass(module = "epicycle")]
pub struct SeriesWriter {
    series: Series,
    /// Dropped (and its lock released) by `close`.
    manifest: Mutex<Option<Manifest>>,
    out: PathBuf,
    config: Config,
    scenario_toml: String,
    formats: Vec<String>,
    figures: bool,
}

fn internal(e: impl std::fmt::Display) -> PyErr {
    PyRuntimeError::new_err(format!("internal error: {e}"))
}

#[pymethods]
impl SeriesWriter {
    /// Open (or resume) the series directory `out` of `scenario` under the manifest
    /// `label`. A directory holding another definition of the series is refused
    /// (`OutputError` naming the difference) unless `restart`.
    #[new]
    #[pyo3(signature = (scenario, out, config = None, *, label = "sweep", restart = false, force = false, formats = None, figures = true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: &Bound<'_, PyAny>,
        out: PathBuf,
        config: Option<&Bound<'_, PyAny>>,
        label: &str,
        restart: bool,
        force: bool,
        formats: Option<Vec<String>>,
        figures: bool,
    ) -> PyResult<Self> {
        let sc = Scenario::resolve(scenario)?;
        let cfg = config_of(config)?;
        let formats: Vec<String> = formats_of(formats)?
            .iter()
            .map(|f| f.name().to_string())
            .collect();
        let series = Series::new(&sc.scenario, &cfg.source, &cfg.config)
            .map_err(|e| system_error(e, &cfg.source))?;
        if !series.is_series() {
            return Err(PyValueError::new_err(format!(
                "scenario `{}` has no [series]: run it with epicycle.simulate",
                sc.scenario.name
            )));
        }
        let manifest = Manifest::open(&out, &series, label, restart, force)
            .map_err(|e| system_error(e, &cfg.source))?;
        let scenario_toml = toml::to_string(&sc.scenario).map_err(internal)?;
        Ok(Self {
            series,
            manifest: Mutex::new(Some(manifest)),
            out,
            config: cfg,
            scenario_toml,
            formats,
            figures,
        })
    }

    /// The runs' names, in the series' order.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.series.runs().iter().map(|r| r.name.clone()).collect()
    }

    /// The series directory.
    #[getter]
    fn out(&self) -> PathBuf {
        self.out.clone()
    }

    /// Indices of the runs not yet committed (by any label's manifest).
    fn pending(&self) -> PyResult<Vec<usize>> {
        let guard = self.manifest.lock().map_err(internal)?;
        let m = guard
            .as_ref()
            .ok_or_else(|| PyValueError::new_err("the series writer is closed"))?;
        let done = m.done().map_err(|e| system_error(e, &self.config.source))?;
        Ok(self
            .series
            .runs()
            .iter()
            .filter(|r| !done.contains(&r.name))
            .map(|r| r.index)
            .collect())
    }

    /// The task of run `index`, for `run_point` in a worker process.
    fn task(&self, index: usize) -> PyResult<Task> {
        if index >= self.series.len() {
            return Err(system_error(
                RunnerError::NoSuchRun {
                    index,
                    runs: self.series.len(),
                },
                &self.config.source,
            ));
        }
        Ok((
            self.scenario_toml.clone(),
            self.config.source.name().to_string(),
            self.config.source.text().to_string(),
            self.config.values.clone(),
            index,
            self.out.display().to_string(),
            self.formats.clone(),
            self.figures,
        ))
    }

    /// Record a manifest line (the JSON text `run_point` returned).
    fn record(&self, line: &str) -> PyResult<()> {
        let line: ManifestLine = serde_json::from_str(line)
            .map_err(|e| PyValueError::new_err(format!("not a manifest line: {e}")))?;
        let mut guard = self.manifest.lock().map_err(internal)?;
        let m = guard
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("the series writer is closed"))?;
        m.record(&line)
            .map_err(|e| system_error(e, &self.config.source))
    }

    /// Record run `index` as failed with `message` (a task that raised, or whose workers
    /// kept dying).
    fn record_failure(&self, index: usize, message: &str) -> PyResult<()> {
        let line = ManifestLine::failed(&self.series, index, message)
            .map_err(|e| system_error(e, &self.config.source))?;
        let text = serde_json::to_string(&line).map_err(internal)?;
        self.record(&text)
    }

    /// Rebuild `series.json` and `index.csv` from every manifest and return the state:
    /// `{"runs", "ok", "failed": [(name, error)], "missing": [names], "damaged": [(name,
    /// what differs)]}`.
    fn finish<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let state = py
            .detach(|| series::finish(&self.out, &self.series))
            .map_err(|e| system_error(e, &self.config.source))?;
        let d = PyDict::new(py);
        d.set_item("dir", &self.out)?;
        d.set_item("runs", state.runs)?;
        d.set_item("ok", state.ok)?;
        d.set_item("failed", state.failed)?;
        d.set_item("missing", state.missing)?;
        d.set_item("damaged", state.damaged)?;
        Ok(d)
    }

    /// Release the manifest (its lock); the writer takes no more lines.
    fn close(&self) -> PyResult<()> {
        self.manifest.lock().map_err(internal)?.take();
        Ok(())
    }
}

/// Run one point of a sweep in this process and commit its run directory: the task of
/// `SeriesWriter.task`. Returns the manifest line (JSON text) for the writer to record: the
/// run's entry, or its failure when the simulation failed. An error writing the directory
/// raises (`OutputError`), so that the scheduler may try the task again elsewhere.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn run_point(
    py: Python<'_>,
    scenario_toml: &str,
    config_name: &str,
    config_text: &str,
    values: Vec<(String, f64)>,
    index: usize,
    out: PathBuf,
    formats: Vec<String>,
    figures: bool,
) -> PyResult<String> {
    let source = ConfigSource::new(config_name, config_text);
    let cfg = Config::build(source, values)?;
    let scenario = LibScenario::parse(scenario_toml, "<sweep scenario>")
        .map_err(|e| crate::error::config_error(&e))?;
    let series = Series::new(&scenario, &cfg.source, &cfg.config)
        .map_err(|e| system_error(e, &cfg.source))?;
    // Recorded already (a task recomputed after its worker died holding the result):
    // the recorded line, the directory left as it was recorded.
    if let Some(line) =
        series::recorded(&series, index, &out).map_err(|e| system_error(e, &cfg.source))?
    {
        return serde_json::to_string(&line).map_err(internal);
    }
    let writer = RunDirWriter {
        formats: formats_of(Some(formats))?,
        figures,
        parameter_source: cfg.source.name().to_string(),
        force: false,
    };
    let result = interruptible(py, None, |control| {
        series::commit_point(&series, index, &out, &writer, &mut |_| !control.stopped())
    })?;
    let line = match result {
        Ok(entry) => ManifestLine::ok(&series, &entry),
        Err(
            e @ RunnerError::System(
                SystemError::Diverged { .. }
                | SystemError::Planetary(_)
                | SystemError::Sensor(_)
                | SystemError::Step(_)
                | SystemError::Drive(_),
            ),
        ) => ManifestLine::failed(&series, index, &e.to_string()),
        Err(e) => return Err(system_error(e, &cfg.source)),
    }
    .map_err(|e| system_error(e, &cfg.source))?;
    serde_json::to_string(&line).map_err(internal)
}
