//! `epicycle.read`: a signal file (CSV, MAT v5, UFF58, NPZ, TDMS) as numpy arrays, through the
//! readers of `epicycle_io` that `epicycle analyze` uses.

use crate::error::io_error;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Read a signal file: `.csv`/`.txt`/`.tsv`/`.dat`, `.mat` (v5), `.uff`/`.unv` (type 58)
/// `.npz` or `.tdms`. `fs` [Hz] gives or overrides the sampling rate where the file has none
/// (CSV without a time column, MAT and NPZ without `fs_hz`, TDMS channels without
/// `wf_increment`). `channel` keeps only that channel (`group/channel` for TDMS, whose
/// channels are read at that channel's rate).
///
/// Returns `{"fs": Hz, "signals": {name: float64 array}, "units": {name: unit},
/// "scalars": {name: value}}` (scalars: single numbers stored beside the signals, e.g. a
/// CWRU file's `X130RPM`).
#[pyfunction]
#[pyo3(signature = (path, channel = None, *, fs = None))]
pub fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
    channel: Option<&str>,
    fs: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(f) = fs
        && !(f.is_finite() && f > 0.0)
    {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "fs = {f}: the sampling rate must be a positive number of Hz"
        )));
    }
    let mut set = py
        .detach(|| epicycle_io::read_signals_for(&path, fs, channel))
        .map_err(io_error)?;
    if let Some(name) = channel {
        let Some(i) = set.signals.iter().position(|s| s.name == name) else {
            return Err(io_error(epicycle_io::IoError::NoSuchChannel {
                path: path.clone(),
                name: name.to_string(),
                available: set.names(),
            }));
        };
        let keep = set.signals.swap_remove(i);
        set.signals = vec![keep];
    }
    let signals = PyDict::new(py);
    let units = PyDict::new(py);
    for s in set.signals {
        units.set_item(&s.name, &s.unit)?;
        signals.set_item(&s.name, PyArray1::from_vec(py, s.samples))?;
    }
    let scalars = PyDict::new(py);
    for (name, v) in &set.scalars {
        scalars.set_item(name, v)?;
    }
    let d = PyDict::new(py);
    d.set_item("fs", set.fs_hz)?;
    d.set_item("signals", signals)?;
    d.set_item("units", units)?;
    d.set_item("scalars", scalars)?;
    Ok(d)
}

/// A TDMS property value in Python: int, float, str, bool; a timestamp as seconds since
/// 1970-01-01 UTC (a float).
fn tdms_value<'py>(py: Python<'py>, v: &epicycle_io::TdmsValue) -> PyResult<Bound<'py, PyAny>> {
    use epicycle_io::TdmsValue as V;
    Ok(match v {
        V::I8(x) => x.into_pyobject(py)?.into_any(),
        V::I16(x) => x.into_pyobject(py)?.into_any(),
        V::I32(x) => x.into_pyobject(py)?.into_any(),
        V::I64(x) => x.into_pyobject(py)?.into_any(),
        V::U8(x) => x.into_pyobject(py)?.into_any(),
        V::U16(x) => x.into_pyobject(py)?.into_any(),
        V::U32(x) => x.into_pyobject(py)?.into_any(),
        V::U64(x) => x.into_pyobject(py)?.into_any(),
        V::F32(x) => (*x as f64).into_pyobject(py)?.into_any(),
        V::F64(x) => x.into_pyobject(py)?.into_any(),
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Bool(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        V::Time(t) => t.unix_seconds().into_pyobject(py)?.into_any(),
    })
}

fn tdms_properties<'py>(
    py: Python<'py>,
    props: &epicycle_io::TdmsProperties,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in props {
        d.set_item(name, tdms_value(py, v)?)?;
    }
    Ok(d)
}

/// Everything of an NI TDMS file, string properties included (what `read` leaves out):
/// `{"properties": {...}, "groups": {group: {...}}, "channels": {"group/channel":
/// {"properties": {...}, "data": float64 array}}}`, in file order. Property values are
/// int, float, str or bool; timestamps seconds since 1970-01-01 UTC.
#[pyfunction]
pub fn read_tdms<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let file = py
        .detach(|| epicycle_io::read_tdms(&path))
        .map_err(io_error)?;
    let groups = PyDict::new(py);
    for g in &file.groups {
        groups.set_item(&g.name, tdms_properties(py, &g.properties)?)?;
    }
    let channels = PyDict::new(py);
    for c in file.channels {
        let entry = PyDict::new(py);
        entry.set_item("properties", tdms_properties(py, &c.properties)?)?;
        let name = c.full_name();
        entry.set_item("data", PyArray1::from_vec(py, c.data))?;
        channels.set_item(name, entry)?;
    }
    let d = PyDict::new(py);
    d.set_item("properties", tdms_properties(py, &file.properties)?)?;
    d.set_item("groups", groups)?;
    d.set_item("channels", channels)?;
    Ok(d)
}
