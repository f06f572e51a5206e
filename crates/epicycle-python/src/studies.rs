//! `epicycle.stiffness`, `epicycle.modes`, `epicycle.drive` and `epicycle.analyze`: the
//! studies of `epicycle_report` (what the commands of the same names compute), each
//! returned as a dict: `"summary"` (what `--json` prints), one entry per table (column
//! name -> float64 array) and `"units"` (table -> column -> unit).

use crate::config::{Config, to_python};
use crate::control::interruptible;
use crate::error::study_error;
use crate::run::{config_of, formats_of};
use epicycle_drive::Fault;
use epicycle_report::{
    BaselineSource, BearingOptions, DriveOptions, DriveWrite, FigureFormat, Map, ModesOptions,
    ShaftSpeed, SignalKind, StiffnessOptions, Study, StudyError,
};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// The summary, the tables as arrays and their units.
fn study_dict<'py, S: Study>(py: Python<'py>, s: &S) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("summary", to_python(py, &s.summary_json())?)?;
    let units = PyDict::new(py);
    for t in s.tables() {
        let columns = PyDict::new(py);
        let column_units = PyDict::new(py);
        for c in t.columns {
            column_units.set_item(&c.name, &c.unit)?;
            columns.set_item(&c.name, PyArray1::from_vec(py, c.values))?;
        }
        d.set_item(&t.name, columns)?;
        units.set_item(&t.name, column_units)?;
    }
    d.set_item("units", units)?;
    Ok(d)
}

/// The figure formats of `figures` (True: PNG and SVG, as the command line writes).
fn figure_formats(figures: bool) -> Vec<FigureFormat> {
    if figures {
        vec![FigureFormat::Svg, FigureFormat::Png]
    } else {
        Vec::new()
    }
}

/// Gear geometry and time-varying mesh stiffness by the potential energy method, with its
/// Fourier fit and the mesh phases: what `epicycle stiffness` computes. `harmonics`: terms
/// of the Fourier fit (default: the command's). `out`: also write its CSV and figures
/// there. Returns `{"summary", "stiffness": {column: array}, "units"}`.
#[pyfunction]
#[pyo3(signature = (config = None, *, harmonics = None, out = None, force = false))]
pub fn stiffness<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    harmonics: Option<usize>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_of(config)?;
    let opts = StiffnessOptions { harmonics };
    let mut study = py
        .detach(|| epicycle_report::stiffness(&cfg.config, &opts))
        .map_err(|e| study_error(e, &cfg.source))?;
    if let Some(dir) = out {
        py.detach(|| study.write(&dir, force))
            .map_err(|e| study_error(e, &cfg.source))?;
    }
    study_dict(py, &study)
}

/// Natural frequencies, mode types and shapes of the gearbox, and the Campbell diagram:
/// what `epicycle modes` computes. `speed_rpm`: also the frequencies at this sun speed
/// (gyroscopic terms), each tracked to its mode at rest by shape. `max_speed_rpm`,
/// `harmonics`: the Campbell diagram's speed range and mesh harmonics. `out`: also write
/// its CSV files and figure there. Returns `{"summary", "modes", "campbell", "units"}`.
#[pyfunction]
#[pyo3(signature = (config = None, *, speed_rpm = None, max_speed_rpm = None, harmonics = None, max_freq_hz = None, out = None, force = false))]
#[allow(clippy::too_many_arguments)]
pub fn modes<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    speed_rpm: Option<f64>,
    max_speed_rpm: Option<f64>,
    harmonics: Option<usize>,
    max_freq_hz: Option<f64>,
    out: Option<PathBuf>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config_of(config)?;
    let default = ModesOptions::default();
    let opts = ModesOptions {
        speed_rpm,
        max_speed_rpm: max_speed_rpm.unwrap_or(default.max_speed_rpm),
        harmonics: harmonics.unwrap_or(default.harmonics),
        max_freq_hz,
    };
    let mut study = py
        .detach(|| epicycle_report::modes(&cfg.config, &opts))
        .map_err(|e| study_error(e, &cfg.source))?;
    if let Some(dir) = out {
        py.detach(|| study.write(&dir, force))
            .map_err(|e| study_error(e, &cfg.source))?;
    }
    study_dict(py, &study)
}

/// Inverter faults from a list of `{"time_s": ..., "switch": "a-lower"}` dicts or a string
/// `"a-lower@1.0,b-arm@2.5"` (as `epicycle drive --fault`).
fn faults_of(faults: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Fault>> {
    let Some(f) = faults else {
        return Ok(Vec::new());
    };
    if f.is_none() {
        return Ok(Vec::new());
    }
    if let Ok(spec) = f.extract::<String>() {
        return epicycle_drive::parse_faults(&spec)
            .map_err(|e| PyValueError::new_err(crate::error::render(&e)));
    }
    pythonize::depythonize::<Vec<Fault>>(f).map_err(|e| {
        PyValueError::new_err(format!(
            "faults: {e}; give a list of {{\"time_s\": 1.0, \"switch\": \"a-lower\"}} or a string \"a-lower@1.0,b-arm@2.5\""
        ))
    })
}

/// The motor and its supply alone on an inertia with a load torque: what `epicycle drive`
/// computes. `supply`: "grid", "vf", "foc-averaged" or "foc-switching" (default: the
/// parameters' `drive.supply`); `speed_rpm` the reference (grid: the rotor held at it);
/// `load_n_m` the load at the motor shaft; `duration` [s]; `faults` a list of
/// `{"time_s", "switch"}` or `"a-lower@1.0"`. `out`: also write the run directory the
/// command writes (signals in `formats`, run.json, the figure unless `figures=False`).
/// Returns `{"summary", "signals": {channel: array}, "units"}`; Ctrl-C stops it.
#[pyfunction]
#[pyo3(signature = (config = None, *, supply = None, speed_rpm = None, load_n_m = None, duration = None, faults = None, out = None, formats = None, figures = true, force = false))]
#[allow(clippy::too_many_arguments)]
pub fn drive<'py>(
    py: Python<'py>,
    config: Option<&Bound<'py, PyAny>>,
    supply: Option<&str>,
    speed_rpm: Option<f64>,
    load_n_m: Option<f64>,
    duration: Option<f64>,
    faults: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    formats: Option<Vec<String>>,
    figures: bool,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg: Config = config_of(config)?;
    let supply = supply
        .map(|s| s.parse::<epicycle_params::SupplyKind>())
        .transpose()
        .map_err(PyValueError::new_err)?;
    let default = DriveOptions::default();
    let opts = DriveOptions {
        supply,
        speed_rpm,
        load_n_m,
        duration_s: duration.unwrap_or(default.duration_s),
        faults: faults_of(faults)?,
    };
    let write = DriveWrite {
        formats: formats_of(formats)?,
        figures: figure_formats(figures),
        force,
        parameter_source: cfg.source.name().to_string(),
    };
    let result = interruptible(py, None, |control| {
        let mut study = epicycle_report::drive_until(&cfg.config, &opts, control.stop_flag())?;
        if let Some(dir) = &out {
            study.write(dir, &write)?;
        }
        Ok::<_, StudyError>(study)
    })?;
    let study = result.map_err(|e| study_error(e, &cfg.source))?;
    study_dict(py, &study)
}

/// Indices, spectrum, peaks, and optionally the envelope spectrum, the STFT and the table of
/// expected lines of a signal: what `epicycle analyze` computes, on a numpy array.
///
/// `x`: the samples (any 1-D array of numbers); `fs` [Hz]. `rpm`: the sun (motor) shaft
/// speed, for the table of expected lines of the parameters' gearbox, motor and sun bearing
/// (`config`); `kind` "current" or "vibration" chooses the table (default: from `unit`,
/// "A" is a current); `supply_hz` or `slip` place the current lines. `band`: (low, high)
/// [Hz] for a zoomed spectrum and the envelope's band-pass. `window`: "hann",
/// "flat-top" or "rectangular". `out`: also draw the figures there.
///
/// Condition monitoring: `kurtogram` (deepest level `levels`) with the envelope
/// spectrum of its best band and, with `bearing` ("skf-6205" or a dict `elements`,
/// `ball_diameter_mm`, `pitch_diameter_mm`, `contact_angle_deg`; default the sun bearing
/// when `rpm` is given) and a speed, the bearing lines; `tsa` (and `indicators`, which
/// implies it) over the shaft whose angle comes from `tacho` (an array like `x`,
/// `pulses_per_rev`), `speed` (an array like `x`, rpm) or `rpm`, for a gear of
/// `shaft_teeth` teeth (default the parameters' sun); `tsa="planetary"`: the windowed
/// averages of the sun and each planet as they pass a sensor fixed on the ring (the speed
/// is the sun's; `samples_per_tooth`, Hann window of `window_teeth` mesh periods, default
/// Zr / N; planet 1 under the sensor at the carrier angle `sensor_deg` from the first
/// sample), with `indicators` those of each average; `baseline` (a healthy record of the
/// same channel at `fs`, its shaft speed from `baseline_speed` or `baseline_tacho`, else
/// the constant `rpm`): the trending baseline of NA4 and NB4; `order` (order spectrum and
/// map, same speed); `cepstrum`.
/// Returns `{"summary", "spectrum", "envelope" (with envelope=True), "stft" (with
/// stft=True: times_s, frequency_hz, amplitude [frames x bins]), "kurtogram_envelope",
/// "kurtogram" (level, frequency_hz, kurtosis [levels x cells]), "tsa",
/// "planetary_tsa_sun", "planetary_tsa_planets", "order",
/// "order_map" (speed_rpm, order, amplitude [frames x orders]), "cepstrum", "units"}`.
#[pyfunction]
#[pyo3(signature = (x, fs, *, rpm = None, band = None, envelope = false, stft = false, window = "hann", peaks = 10, kind = None, supply_hz = None, slip = None, tolerance_hz = None, name = "signal", unit = "", config = None, out = None, kurtogram = false, levels = None, bearing = None, tsa = None, tacho = None, pulses_per_rev = 1, speed = None, shaft_teeth = None, indicators = false, order = false, cepstrum = false, samples_per_tooth = 16, window_teeth = None, sensor_deg = 0.0, baseline = None, baseline_speed = None, baseline_tacho = None, force = false))]
#[allow(clippy::too_many_arguments)]
pub fn analyze<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    fs: f64,
    rpm: Option<f64>,
    band: Option<(f64, f64)>,
    envelope: bool,
    stft: bool,
    window: &str,
    peaks: usize,
    kind: Option<&str>,
    supply_hz: Option<f64>,
    slip: Option<f64>,
    tolerance_hz: Option<f64>,
    name: &str,
    unit: &str,
    config: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
    kurtogram: bool,
    levels: Option<usize>,
    bearing: Option<&Bound<'py, PyAny>>,
    tsa: Option<&Bound<'py, PyAny>>,
    tacho: Option<&Bound<'py, PyAny>>,
    pulses_per_rev: usize,
    speed: Option<&Bound<'py, PyAny>>,
    shaft_teeth: Option<u32>,
    indicators: bool,
    order: bool,
    cepstrum: bool,
    samples_per_tooth: usize,
    window_teeth: Option<f64>,
    sensor_deg: f64,
    baseline: Option<&Bound<'py, PyAny>>,
    baseline_speed: Option<&Bound<'py, PyAny>>,
    baseline_tacho: Option<&Bound<'py, PyAny>>,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let samples = samples_of(py, "x", x)?;
    let cfg = config_of(config)?;
    // tsa: False/None (none), True or "shaft", "planetary"
    let tsa_kind = match tsa {
        None => None,
        Some(t) if t.is_none() => None,
        Some(t) => match t.extract::<bool>() {
            Ok(true) => Some(epicycle::Tsa::Shaft),
            Ok(false) => None,
            Err(_) => match t.extract::<String>()?.as_str() {
                "shaft" => Some(epicycle::Tsa::Shaft),
                "planetary" => Some(epicycle::Tsa::Planetary),
                other => {
                    return Err(PyValueError::new_err(format!(
                        "tsa: unknown `{other}`: give True, \"shaft\" or \"planetary\""
                    )));
                }
            },
        },
    };
    let shaft = match (tacho, speed) {
        (Some(t), _) if !t.is_none() => Some(ShaftSpeed::Tacho {
            samples: samples_of(py, "tacho", t)?,
            pulses_per_rev,
        }),
        (_, Some(s)) if !s.is_none() => Some(ShaftSpeed::Speed {
            rpm: samples_of(py, "speed", s)?,
        }),
        _ => None,
    };
    fn some<'a, 'b>(v: Option<&'a Bound<'b, PyAny>>) -> Option<&'a Bound<'b, PyAny>> {
        v.filter(|v| !v.is_none())
    }
    let baseline = match some(baseline) {
        None => None,
        Some(b) => Some(BaselineSource::Samples {
            samples: samples_of(py, "baseline", b)?,
            shaft: match (some(baseline_tacho), some(baseline_speed)) {
                (Some(t), _) => Some(ShaftSpeed::Tacho {
                    samples: samples_of(py, "baseline_tacho", t)?,
                    pulses_per_rev,
                }),
                (None, Some(s)) => Some(ShaftSpeed::Speed {
                    rpm: samples_of(py, "baseline_speed", s)?,
                }),
                (None, None) => None,
            },
        }),
    };
    let opts = epicycle::AnalysisRequest {
        window: window.parse().map_err(PyValueError::new_err)?,
        band_hz: band,
        envelope,
        stft,
        peaks,
        rpm,
        supply_hz,
        slip,
        tolerance_hz,
        signal_kind: kind
            .map(|k| k.parse::<SignalKind>())
            .transpose()
            .map_err(PyValueError::new_err)?,
        kurtogram,
        kurtogram_levels: levels,
        bearing: bearing_of(bearing)?,
        shaft,
        tsa: tsa_kind,
        indicators,
        shaft_teeth,
        samples_per_tooth,
        window_teeth,
        sensor_deg: Some(sensor_deg),
        baseline,
        order,
        cepstrum,
        ..epicycle::AnalysisRequest::default()
    }
    .options(&cfg.config);
    let signal = epicycle_io::Signal {
        name: name.to_string(),
        unit: unit.to_string(),
        fs_hz: fs,
        samples,
    };
    let formats = figure_formats(true);
    let mut analysis = py
        .detach(|| {
            let mut a = epicycle_report::analyze_signal(&signal, &opts)?;
            if let Some(dir) = &out {
                a.write(dir, &formats, force)?;
            }
            Ok::<_, StudyError>(a)
        })
        .map_err(|e| study_error(e, &cfg.source))?;
    let d = study_dict(py, &analysis)?;
    if let Some(s) = analysis.stft.take() {
        let frames = s.n_frames();
        let rows: Vec<Vec<f64>> = s
            .amplitude
            .chunks(s.n_bins.max(1))
            .map(<[f64]>::to_vec)
            .collect();
        let t = PyDict::new(py);
        t.set_item("times_s", PyArray1::from_vec(py, s.times_s))?;
        t.set_item(
            "frequency_hz",
            PyArray1::from_iter(py, (0..s.n_bins).map(|k| k as f64 * s.df_hz)),
        )?;
        let amplitude = if frames == 0 {
            PyArray2::<f64>::zeros(py, [0, s.n_bins], false)
        } else {
            PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?
        };
        t.set_item("amplitude", amplitude)?;
        d.set_item("stft", t)?;
    }
    if let Some(k) = &analysis.cm.kurtogram {
        let m = epicycle_report::kurtogram_map(k);
        d.set_item(
            "kurtogram",
            map_dict(py, &m, ["level", "frequency_hz", "kurtosis"])?,
        )?;
    }
    if let Some(o) = &analysis.cm.order_map {
        let m = epicycle_report::order_map_grid(o);
        d.set_item(
            "order_map",
            map_dict(py, &m, ["speed_rpm", "order", "amplitude"])?,
        )?;
    }
    Ok(d)
}

/// A 1-D float64 array of `v` (any sequence of numbers), named `what` in the errors.
fn samples_of<'py>(py: Python<'py>, what: &str, v: &Bound<'py, PyAny>) -> PyResult<Vec<f64>> {
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("ascontiguousarray", (v, "float64"))
        .map_err(|e| PyValueError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let array = array
        .cast::<PyArray1<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{what}: give a one-dimensional array")))?;
    if array.ndim() != 1 {
        return Err(PyValueError::new_err(format!(
            "{what}: give a one-dimensional array"
        )));
    }
    Ok(array.readonly().as_slice()?.to_vec())
}

/// `"skf-6205"` (or `"N,d_mm,D_mm,angle_deg"`), or a dict with `elements`,
/// `ball_diameter_mm`, `pitch_diameter_mm` and `contact_angle_deg` (default 0).
fn bearing_of(b: Option<&Bound<'_, PyAny>>) -> PyResult<Option<BearingOptions>> {
    let Some(b) = b.filter(|b| !b.is_none()) else {
        return Ok(None);
    };
    if let Ok(s) = b.extract::<String>() {
        return s.parse().map(Some).map_err(PyValueError::new_err);
    }
    let d = b.cast::<PyDict>().map_err(|_| {
        PyValueError::new_err(
            "bearing: give \"skf-6205\" or a dict {\"elements\": 9, \"ball_diameter_mm\": 7.94, \"pitch_diameter_mm\": 39.04, \"contact_angle_deg\": 0}",
        )
    })?;
    let get = |k: &str| -> PyResult<Option<f64>> {
        d.get_item(k)?.map(|v| v.extract::<f64>()).transpose()
    };
    let need = |k: &str| -> PyResult<f64> {
        get(k)?.ok_or_else(|| PyValueError::new_err(format!("bearing: the dict needs `{k}`")))
    };
    let elements = d
        .get_item("elements")?
        .ok_or_else(|| PyValueError::new_err("bearing: the dict needs `elements`"))?
        .extract::<u32>()?;
    Ok(Some(BearingOptions::from_mm(
        elements,
        need("ball_diameter_mm")?,
        need("pitch_diameter_mm")?,
        get("contact_angle_deg")?.unwrap_or(0.0),
    )))
}

/// A 2-D map as `{rows_name: 1-D, columns_name: 1-D, values_name: 2-D [rows x columns]}`.
fn map_dict<'py>(py: Python<'py>, m: &Map, names: [&str; 3]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let cols = m.columns.len();
    d.set_item(names[0], PyArray1::from_slice(py, &m.rows))?;
    d.set_item(names[1], PyArray1::from_slice(py, &m.columns))?;
    let values = if m.rows.is_empty() || cols == 0 {
        PyArray2::<f64>::zeros(py, [m.rows.len(), cols], false)
    } else {
        let rows: Vec<Vec<f64>> = m.values.chunks(cols).map(<[f64]>::to_vec).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))?
    };
    d.set_item(names[2], values)?;
    Ok(d)
}
