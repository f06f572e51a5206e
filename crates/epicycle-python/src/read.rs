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
