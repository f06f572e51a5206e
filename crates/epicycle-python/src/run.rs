//! `epicycle.simulate`, `epicycle.Run` and `epicycle.run_series`: one run in memory, or a
//! series written to disk, through the library's series runner
//! (`epicycle_runner::series`) and run-directory writer (`epicycle_report`).

use crate::config::{Config, to_python};
use crate::control::interruptible;
use crate::error::runner_error as system_error;
use crate::scenario::Scenario;
use epicycle_report::{Assessment, Format, RunDirWriter, assess, solver_record};
use epicycle_runner::series::{self, CommitRun, PlannedRun, Series};
use epicycle_system::Recording;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The parameters a call names: a `Config`, a parameter file or text, or the defaults.
pub(crate) fn config_of(config: Option<&Bound<'_, PyAny>>) -> PyResult<Config> {
    match config {
        None => Ok(Config::builtin()),
        Some(c) if c.is_none() => Ok(Config::builtin()),
        Some(c) => match c.cast::<Config>() {
            Ok(c) => Ok(c.get().clone()),
            Err(_) => {
                let (name, text) = crate::text_or_path(c, "<parameters>")?;
                Config::build(epicycle_params::ConfigSource::new(&name, &text), Vec::new())
            }
        },
    }
}

/// The memory limit of the recordings [bytes], as on the command line
/// ([`epicycle::memory::limit`]: the option of this call, else the same default).
fn memory_limit(max_memory: Option<f64>) -> PyResult<f64> {
    epicycle::memory::limit(max_memory).map_err(crate::error::front_error)
}

/// The formats named by `formats` (default: all three).
pub(crate) fn formats_of(formats: Option<Vec<String>>) -> PyResult<Vec<Format>> {
    match formats {
        None => Ok(Format::ALL.to_vec()),
        Some(list) => list
            .iter()
            .map(|f| {
                Format::parse(f).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "unknown format `{f}`: use \"csv\", \"npz\" and/or \"mat\""
                    ))
                })
            })
            .collect(),
    }
}

/// Simulate one scenario and keep its signals in memory.
///
/// `scenario`: a `Scenario`, a built-in name or a scenario file. `config`: a `Config`, a
/// parameter file or TOML text (default: the built-in parameters). `duration` [s] and
/// `channels` replace the scenario's, `record_from` [s] the start of its recorded window
/// (`output.from_s`; what comes before is simulated, not recorded). `progress`: a callable given the simulated time
/// [s] now and then (the Python layer turns `progress=True` into a tqdm bar).
///
/// The GIL is released while the run goes on; Ctrl-C stops it within a fraction of a
/// second and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, config = None, *, duration = None, channels = None, record_from = None, progress = None, max_memory = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    config: Option<&Bound<'_, PyAny>>,
    duration: Option<f64>,
    channels: Option<Vec<String>>,
    record_from: Option<f64>,
    progress: Option<&Bound<'_, PyAny>>,
    max_memory: Option<f64>,
) -> PyResult<Run> {
    let mut sc = Scenario::resolve(scenario)?;
    if duration.is_some() || channels.is_some() || record_from.is_some() {
        sc = sc.with_fields(duration, channels, record_from, None)?;
    }
    if sc.scenario.series.is_some() {
        return Err(PyValueError::new_err(format!(
            "scenario `{}` is a series of {} runs: run it with epicycle.run_series(scenario, out), \
             which writes a directory per run",
            sc.scenario.name,
            sc.scenario.series_points().len()
        )));
    }
    let cfg = config_of(config)?;
    let series = Series::new(&sc.scenario, &cfg.source, &cfg.config)
        .map_err(|e| system_error(e, &cfg.source))?;
    series
        .check_memory(1, memory_limit(max_memory)?)
        .map_err(|e| system_error(e, &cfg.source))?;
    let result = interruptible(py, progress, |control| {
        series.simulate_point(0, &mut |t| {
            control.advance(t);
            !control.stopped()
        })
    })?;
    let (rec, wall_s) = result.map_err(|e| system_error(e, &cfg.source))?;
    let planned = series.runs()[0].clone();
    Run::new(py, planned, rec, wall_s, cfg, sc)
}

/// A finished run: its signals as numpy arrays, their units, the summary the command line
/// prints, and `save` to write the run directory the command line writes.
#[pyclass(module = "epicycle", frozen)]
pub struct Run {
    planned: PlannedRun,
    /// The recording's metadata; its samples live in `arrays`.
    rec: Recording,
    /// One read-only float64 array per channel, in the recording's channel order.
    arrays: Vec<Py<PyArray1<f64>>>,
    /// Samples per channel.
    samples: usize,
    /// What its signals say (summary, indices, warnings), assessed once before the samples
    /// move into numpy.
    assessment: Assessment,
    wall_s: f64,
    config: Config,
    scenario: Scenario,
}

impl Run {
    fn new(
        py: Python<'_>,
        planned: PlannedRun,
        mut rec: Recording,
        wall_s: f64,
        config: Config,
        scenario: Scenario,
    ) -> PyResult<Self> {
        // The samples move into numpy without a copy; the arrays are read-only so that
        // `save` writes what was simulated.
        let samples = rec.len();
        let assessment = assess(&planned, &rec).map_err(|e| system_error(e, &config.source))?;
        let mut arrays = Vec::with_capacity(rec.data.len());
        for column in std::mem::take(&mut rec.data) {
            let a = PyArray1::from_vec(py, column);
            a.getattr("flags")?.setattr("writeable", false)?;
            arrays.push(a.unbind());
        }
        Ok(Self {
            planned,
            rec,
            arrays,
            samples,
            assessment,
            wall_s,
            config,
            scenario,
        })
    }

    /// The recording with its samples copied back from the arrays.
    fn recording(&self, py: Python<'_>) -> PyResult<Recording> {
        let mut rec = self.rec.clone();
        rec.data = self
            .arrays
            .iter()
            .map(|a| {
                a.bind(py)
                    .to_vec()
                    .map_err(|e| PyValueError::new_err(e.to_string()))
            })
            .collect::<PyResult<_>>()?;
        Ok(rec)
    }
}

#[pymethods]
impl Run {
    /// Sample rate [Hz].
    #[getter]
    fn fs(&self) -> f64 {
        self.rec.sample_rate_hz
    }

    /// The time of each sample [s] (the recorded window starts at `output.from_s`).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.samples;
        let (t0, fs) = (self.rec.start_s, self.rec.sample_rate_hz);
        PyArray1::from_iter(py, (0..n).map(|i| t0 + i as f64 / fs))
    }

    /// The signals: channel name -> read-only float64 array (no copy of the samples).
    #[getter]
    fn signals<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (c, a) in self.rec.channels.iter().zip(&self.arrays) {
            d.set_item(&c.name, a.bind(py))?;
        }
        Ok(d)
    }

    /// One channel's samples.
    fn __getitem__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.rec
            .channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.arrays[i].bind(py).clone())
            .ok_or_else(|| {
                PyKeyError::new_err(format!(
                    "no channel `{name}` in this run (recorded: {})",
                    self.rec
                        .channels
                        .iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })
    }

    fn __contains__(&self, name: &str) -> bool {
        self.rec.channels.iter().any(|c| c.name == name)
    }

    fn __len__(&self) -> usize {
        self.rec.channels.len()
    }

    /// The acquisition groups' signals (`[[acquisition]]`, each at its own rate): group
    /// name -> dict with `fs` [Hz], `time` [s] and `signals` (channel name -> float64
    /// array). Empty when no sensor names a group.
    #[getter]
    fn groups<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for g in &self.rec.groups {
            let signals = PyDict::new(py);
            for (c, col) in g.channels.iter().zip(&g.data) {
                signals.set_item(&c.name, PyArray1::from_slice(py, col))?;
            }
            let e = PyDict::new(py);
            e.set_item("fs", g.sample_rate_hz)?;
            e.set_item("time", PyArray1::from_vec(py, g.time()))?;
            e.set_item("signals", signals)?;
            d.set_item(&g.name, e)?;
        }
        Ok(d)
    }

    /// What the acquisition did to the sensors with noise or an ADC (as in `run.json`'s
    /// `acquisition`): sensor, group, rate, noise standard deviation, the ADC's range,
    /// bits, step and clipped samples.
    #[getter]
    fn acquisition<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.rec.acquisition)
    }

    /// Channel name -> unit (`"A"`, `"rpm"`, `"m/s^2"`).
    #[getter]
    fn units(&self) -> std::collections::BTreeMap<String, &'static str> {
        self.rec
            .channels
            .iter()
            .map(|c| (c.name.clone(), c.unit))
            .collect()
    }

    /// The recorded channels with their units and meanings (a list of dicts).
    #[getter]
    fn channels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.rec.channels)
    }

    /// The summary the command line prints and writes to `run.json` (speeds, torques,
    /// currents, mesh and supply frequencies over the settled window), with the phase-a
    /// current indices and the warnings.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.assessment)
    }

    /// Wall time of the simulation [s].
    #[getter]
    fn wall_time_s(&self) -> f64 {
        self.wall_s
    }

    /// Simulated time over wall time.
    #[getter]
    fn real_time_factor(&self) -> f64 {
        self.planned.scenario.duration_s / self.wall_s.max(1e-9)
    }

    /// The solver's counts: step, scheme, steps, gearbox evaluations, events, set-up and
    /// integration wall times (as in `run.json`'s `solver`).
    #[getter]
    fn solver<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = solver_record(&self.rec);
        if let Some(m) = v.as_object_mut() {
            m.insert("step_s".into(), self.rec.step_s.into());
        }
        to_python(py, &v)
    }

    /// The scenario that ran.
    #[getter]
    fn scenario(&self) -> Scenario {
        self.scenario.clone()
    }

    /// The parameters it ran with.
    #[getter]
    fn config(&self) -> Config {
        self.config.clone()
    }

    /// The signals as a pandas DataFrame indexed by time [s] (pandas is not a dependency
    /// of epicycle: install it to use this).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "Run.to_pandas needs pandas: pip install pandas",
            )
        })?;
        let index = pd.call_method(
            "Index",
            (self.time(py),),
            Some(&[("name", "time_s")].into_py_dict(py)?),
        )?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("index", index)?;
        pd.call_method("DataFrame", (self.signals(py)?,), Some(&kwargs))
    }

    /// Write the run directory `epicycle simulate` writes (signals in `formats`, run.json,
    /// figures unless `figures=False`) at `path`; it replaces only an earlier run or an
    /// empty directory unless `force`. Returns the report (summary and files).
    #[pyo3(signature = (path, *, formats = None, figures = true, force = false))]
    fn save<'py>(
        &self,
        py: Python<'py>,
        path: PathBuf,
        formats: Option<Vec<String>>,
        figures: bool,
        force: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let writer = RunDirWriter {
            formats: formats_of(formats)?,
            figures,
            parameter_source: self.config.source.name().to_string(),
            force,
        };
        let rec = self.recording(py)?;
        let report = py
            .detach(|| writer.commit(&self.planned, &rec, self.wall_s, &path))
            .map_err(|e| system_error(e, &self.config.source))?;
        to_python(py, &report)
    }

    fn __repr__(&self) -> String {
        let n = self.samples;
        format!(
            "Run(scenario={:?}, channels={}, samples={n}, fs={} Hz)",
            self.planned.scenario.name,
            self.rec.channels.len(),
            self.rec.sample_rate_hz
        )
    }
}

/// Progress of a series for Python: runs finished so far.
struct Finished<'a> {
    done: AtomicUsize,
    control: &'a crate::control::Control,
}

impl series::Progress for Finished<'_> {
    fn planned(&self, already_done: usize, _runs: usize) {
        self.done.store(already_done, Ordering::SeqCst);
        self.control.advance(already_done as f64);
    }

    fn finished(&self, _run: &PlannedRun, _ok: bool) {
        let n = self.done.fetch_add(1, Ordering::SeqCst) + 1;
        self.control.advance(n as f64);
    }
}

/// Run a scenario's series (or its one run) through the library runner and write it at
/// `out`, as `epicycle simulate` does: a run directory per point committed as it finishes,
/// a manifest, `series.json` and `index.csv`; the same series into the same directory
/// resumes (a single run is complete or absent). `jobs` runs at a time (default: one per core). `progress`: a
/// callable given the number of runs finished. Returns `{"dir", "is_series", "runs"}`,
/// `runs` being the runs this call wrote (each run's levels, summary and files, as
/// `series.json` lists them) with each run's directory under `"dir"`.
#[pyfunction]
#[pyo3(signature = (scenario, out, config = None, *, jobs = None, formats = None, figures = true, force = false, restart = false, shard = None, progress = None, max_memory = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_series<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    out: PathBuf,
    config: Option<&Bound<'py, PyAny>>,
    jobs: Option<usize>,
    formats: Option<Vec<String>>,
    figures: bool,
    force: bool,
    restart: bool,
    shard: Option<&str>,
    progress: Option<&Bound<'py, PyAny>>,
    max_memory: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let sc = Scenario::resolve(scenario)?;
    let cfg = config_of(config)?;
    if jobs == Some(0) {
        return Err(PyValueError::new_err("jobs = 0: give at least 1"));
    }
    let series = Series::new(&sc.scenario, &cfg.source, &cfg.config)
        .map_err(|e| system_error(e, &cfg.source))?;
    let writer = RunDirWriter {
        formats: formats_of(formats)?,
        figures,
        parameter_source: cfg.source.name().to_string(),
        force,
    };
    let jobs = jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let limit = memory_limit(max_memory)?;
    let shard = shard
        .map(series::Shard::parse)
        .transpose()
        .map_err(|e| system_error(e, &cfg.source))?;
    let result = interruptible(py, progress, |control| {
        let options = series::Options {
            jobs,
            force,
            stop: control.stop_flag(),
            max_memory_bytes: limit,
            restart,
            shard,
        };
        let finished = Finished {
            done: AtomicUsize::new(0),
            control,
        };
        series::run(&series, &out, &writer, &options, &finished)
    })?;
    let report = result.map_err(|e| system_error(e, &cfg.source))?;
    let runs = pyo3::types::PyList::empty(py);
    for entry in &report.runs {
        let d = to_python(py, entry)?;
        d.set_item("dir", &entry.dir)?;
        runs.append(d)?;
    }
    let d = PyDict::new(py);
    d.set_item("dir", &report.dir)?;
    d.set_item("is_series", report.is_series)?;
    d.set_item("already_done", report.already_done)?;
    d.set_item("runs", runs)?;
    Ok(d.into_any())
}
