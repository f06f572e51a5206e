//! Every library error becomes a Python exception here, and only here.
//!
//! The message is the command line's: the diagnostic as miette renders it (without
//! colour), so a bad key shows the file, the line, the rule and the fix in a notebook as on
//! a terminal. `ConfigError` also carries `path` (the dotted key, when the error is about
//! one) and `help` as attributes for programs that react to them.

use epicycle::{RunnerError, SystemError};
use epicycle_params::{ConfigError as LibConfigError, ConfigSource};
use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};
use pyo3::exceptions::{
    PyFileNotFoundError, PyIndexError, PyMemoryError, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;

pyo3::create_exception!(
    epicycle,
    ConfigError,
    PyValueError,
    "A parameter or scenario file (or a value set from Python) that breaks a rule: the \
     message names the key, the rule and the fix; `path` is the dotted key (or None) and \
     `help` the fix."
);
pyo3::create_exception!(
    epicycle,
    SimulationError,
    PyRuntimeError,
    "A run that could not finish: the solution diverged (the message names the part and \
     its parameters, and what to try)."
);
pyo3::create_exception!(
    epicycle,
    OutputError,
    PyOSError,
    "A result that could not be written: the destination holds something epicycle did not \
     write, another process writes there, or the disk refused. Nothing was written."
);
pyo3::create_exception!(
    epicycle,
    ReadError,
    PyOSError,
    "A signal file that cannot be read: its format, its contents or its size (the message \
     names the file and, where it can, the line or the channel)."
);

/// The diagnostic as the command line prints it, without colour.
pub fn render(diagnostic: &dyn Diagnostic) -> String {
    let mut text = String::new();
    let handler =
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(100);
    if handler.render_report(&mut text, diagnostic).is_err() {
        return diagnostic.to_string();
    }
    // The command line's layout without its decorations: no code line (`config::invalid`)
    // above the message, no `×` before it, no blank lines around it.
    let mut body = text.trim_start();
    if let Some(code) = diagnostic.code() {
        body = body
            .strip_prefix(&code.to_string())
            .unwrap_or(body)
            .trim_start();
    }
    body = body.strip_prefix('×').unwrap_or(body).trim_start();
    body.trim_end().to_string()
}

/// A `ConfigError` exception from the library's configuration error.
pub fn config_error(e: &LibConfigError) -> PyErr {
    let help = match e {
        LibConfigError::Invalid { help, .. } | LibConfigError::UnknownKey { help, .. } => {
            Some(help.clone())
        }
        LibConfigError::Syntax { help, .. } => help.clone(),
        LibConfigError::Io { .. } => None,
    };
    let path = e.field_path().map(str::to_string).or_else(|| match e {
        // `teth` in `[gear.sun]` is `gear.sun.teth`.
        LibConfigError::UnknownKey { key, table, .. } => {
            match table.strip_prefix('[').and_then(|t| t.strip_suffix(']')) {
                Some(t) if !key.contains('.') => Some(format!("{t}.{key}")),
                _ => Some(key.clone()),
            }
        }
        _ => None,
    });
    let err = ConfigError::new_err(render(e));
    Python::attach(|py| {
        let value = err.value(py);
        let _ = value.setattr("path", path);
        let _ = value.setattr("help", help);
    });
    err
}

/// A `ConfigError` for values set from Python (no file to point into): every violated
/// rule, one a line, with its fix; `path` and `help` are the first one's.
pub fn field_errors(errors: &[epicycle_params::FieldError]) -> PyErr {
    let message = errors
        .iter()
        .map(|e| format!("`{}`: {}\n  help: {}", e.path, e.rule, e.help))
        .collect::<Vec<_>>()
        .join("\n");
    let err = ConfigError::new_err(message);
    if let Some(first) = errors.first() {
        Python::attach(|py| {
            let value = err.value(py);
            let _ = value.setattr("path", &first.path);
            let _ = value.setattr("help", &first.help);
        });
    }
    err
}

/// A message with its help under it, as the exceptions carry it.
fn with_help(message: impl std::fmt::Display, help: Option<String>) -> String {
    match help {
        Some(h) => format!("{message}\n  help: {h}"),
        None => message.to_string(),
    }
}

/// The exception for a run's or a series' error. `source` locates the model crates' field
/// errors in the parameter text the run was built from; every other error is its message
/// with its own help.
pub fn runner_error(e: RunnerError, source: &ConfigSource) -> PyErr {
    use epicycle::RunnerError as R;
    if let Some(f) = e.field() {
        return config_error(&source.locate(&f));
    }
    let message = with_help(&e, e.help());
    match e {
        R::SeriesParameters { levels, error } => {
            let err = config_error(&error);
            Python::attach(|py| {
                let message = format!(
                    "the series' parameters {levels} do not make a valid parameter set:\n{}",
                    err.value(py)
                );
                let new = ConfigError::new_err(message);
                let value = new.value(py);
                let old = err.value(py);
                for attr in ["path", "help"] {
                    if let Ok(v) = old.getattr(attr) {
                        let _ = value.setattr(attr, v);
                    }
                }
                new
            })
        }
        R::System(SystemError::Drive(d)) => PyValueError::new_err(render(&d)),
        R::System(SystemError::Diverged { .. }) | R::SeriesFailed { .. } => {
            SimulationError::new_err(message)
        }
        R::Output { .. }
        | R::OutputExists { .. }
        | R::OutputBusy { .. }
        | R::SeriesChanged { .. } => OutputError::new_err(message),
        R::DuplicateRun { .. } | R::System(SystemError::UnknownChannel { .. }) => {
            ConfigError::new_err(message)
        }
        R::System(SystemError::Step(ref error)) | R::SeriesFaults { ref error, .. } => {
            let err = ConfigError::new_err(message);
            Python::attach(|py| {
                let value = err.value(py);
                let _ = value.setattr("path", error.path.clone());
                let _ = value.setattr("help", error.help.clone());
            });
            err
        }
        R::NoSuchRun { .. } => PyIndexError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

/// The exception for the front door's error: a configuration error as `ConfigError`
/// pointing into its text, fields set from Python as `ConfigError` naming the argument,
/// a scenario that is neither built in nor a file as `ValueError` listing the built-in
/// ones.
pub fn front_error(e: epicycle::Error) -> PyErr {
    match e {
        epicycle::Error::Config(c) => config_error(&c),
        epicycle::Error::Fields(errors) => field_errors(&errors),
        epicycle::Error::Read { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(with_help(&other, other.help())),
    }
}

/// The exception for a reader's error.
pub fn io_error(e: epicycle_io::IoError) -> PyErr {
    use epicycle_io::IoError;
    match &e {
        IoError::Read { source, .. } if source.kind() == std::io::ErrorKind::NotFound => {
            PyFileNotFoundError::new_err(e.to_string())
        }
        IoError::Write { .. } | IoError::InvalidData { .. } => OutputError::new_err(e.to_string()),
        IoError::NoSuchChannel { .. } => pyo3::exceptions::PyKeyError::new_err(e.to_string()),
        _ => ReadError::new_err(e.to_string()),
    }
}

/// The exception for a study's error: `ValueError` for an option or an unusable signal,
/// `ConfigError` for a parameter (pointed into its file), the reader's for a file,
/// `SimulationError` for a divergence, `OutputError` for a result that cannot be written,
/// `MemoryError` for a request whose estimated peak is above the memory limit.
pub fn study_error(e: epicycle_report::StudyError, source: &ConfigSource) -> PyErr {
    use epicycle_report::StudyError as S;
    match e {
        S::Argument { .. } | S::Signal(_) => {
            let message = match e.help() {
                Some(h) => format!("{e}\n  help: {h}"),
                None => e.to_string(),
            };
            PyValueError::new_err(message)
        }
        S::Config(field) => config_error(&source.locate(&field)),
        S::Read(io) => io_error(io),
        S::Diverged { .. } => SimulationError::new_err(e.to_string()),
        S::Stopped { .. } => PyValueError::new_err(e.to_string()),
        S::Output(e) => runner_error(e, source),
        S::Memory(_) => PyMemoryError::new_err(e.to_string()),
    }
}

/// Register the exception types on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("OutputError", py.get_type::<OutputError>())?;
    m.add("ReadError", py.get_type::<ReadError>())?;
    Ok(())
}
