//! What the studies ([`crate::stiffness`], [`crate::modes`], [`crate::drive`],
//! [`crate::analyze`]) share: their numeric tables as named columns with units, their error
//! type, and the figure formats.
//!
//! A study is a function of the parameters and typed options that returns a result struct:
//! a `summary` (what `epicycle <command> --json` prints), the numeric tables
//! ([`Table`]s of [`Column`]s, so that a caller such as a Python binding can turn any study
//! into arrays without knowing it), and a `write` method that puts its files and figures
//! into a directory. The command line only maps its arguments onto the options, prints the
//! summary and renders the errors.

use epicycle_params::FieldError;
use epicycle_runner::RunnerError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One column of a table: a name, the unit of its values and the values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Column {
    /// Name (the header of the column in the CSV file the study writes, where it writes one).
    pub name: String,
    /// Unit of the values (`""` for a pure number, `"-"` for a count or an index).
    pub unit: String,
    /// The values.
    pub values: Vec<f64>,
}

impl Column {
    /// A column `name` [`unit`] of `values`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>, values: Vec<f64>) -> Self {
        Column {
            name: name.into(),
            unit: unit.into(),
            values,
        }
    }
}

/// A table: columns of equal length.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Table {
    /// Name of the table (`stiffness`, `modes`, `campbell`, `signals`, `spectrum`, ...).
    pub name: String,
    /// The columns, all of the same length.
    pub columns: Vec<Column>,
}

impl Table {
    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |c| c.values.len())
    }
}

/// What every study result offers, so that a caller (a Python binding) can turn any study
/// into a summary and arrays without knowing which it is.
pub trait Study {
    /// The summary: what `epicycle <command> --json` prints.
    type Summary: Serialize;

    /// The summary.
    fn summary(&self) -> &Self::Summary;

    /// The numeric tables, columns named and with units.
    fn tables(&self) -> Vec<Table>;

    /// The summary as a JSON value (`Null` if it cannot be represented, which the summaries
    /// of this crate always can).
    fn summary_json(&self) -> serde_json::Value {
        serde_json::to_value(self.summary()).unwrap_or(serde_json::Value::Null)
    }
}

/// Implement [`Study`] for a result with a `summary` field and an inherent `tables()`.
macro_rules! impl_study {
    ($t:ty, $s:ty) => {
        impl $crate::study::Study for $t {
            type Summary = $s;
            fn summary(&self) -> &$s {
                &self.summary
            }
            fn tables(&self) -> Vec<$crate::study::Table> {
                <$t>::tables(self)
            }
        }
    };
}
pub(crate) use impl_study;

/// The kind of a [`StudyError`]: what the caller should tell its user to change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ErrorKind {
    /// An option of the study (or the input signal) is invalid: change the call.
    Argument,
    /// A parameter of the configuration is invalid: change the parameter file.
    Config,
    /// A file cannot be read.
    Input,
    /// The simulation diverged.
    Diverged,
    /// The caller asked the study to stop.
    Stopped,
    /// A result file cannot be written.
    Output,
    /// The request would need more memory than the limit: ask for less, or raise the
    /// limit.
    Memory,
}

/// Why a study could not be computed or written. Every study checks its options and returns
/// one of these instead of panicking.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// An option breaks a rule.
    #[error("{name} = {value}: {rule}")]
    Argument {
        /// The option, as the library names it (`speed_rpm`, `band_hz`).
        name: String,
        /// The value given.
        value: String,
        /// The rule it breaks.
        rule: String,
        /// How to fix it.
        help: String,
    },
    /// A parameter of the configuration breaks a rule; `path` names it in the TOML file.
    #[error("invalid value for `{}`: {}", .0.path, .0.rule)]
    Config(FieldError),
    /// The input signal cannot be analysed (empty, too short, not finite, ...).
    #[error("{0}")]
    Signal(#[from] epicycle_analysis::AnalysisError),
    /// A signal file cannot be read.
    #[error(transparent)]
    Read(#[from] epicycle_io::IoError),
    /// The simulation diverged.
    #[error("the simulation diverged at t = {t_s:.6} s; check the parameters (gains, step)")]
    Diverged {
        /// Time of the last finite state [s].
        t_s: f64,
    },
    /// The caller's stop flag was set.
    #[error("stopped at t = {t_s:.6} s, before the end of the run")]
    Stopped {
        /// Simulated time when it stopped [s].
        t_s: f64,
    },
    /// A result file cannot be written.
    #[error(transparent)]
    Output(#[from] RunnerError),
    /// The estimated peak memory of the request is above the limit
    /// (`epicycle_io::max_bytes`).
    #[error(transparent)]
    Memory(#[from] epicycle_io::OverLimit),
}

impl StudyError {
    /// What kind of error this is.
    pub fn kind(&self) -> ErrorKind {
        match self {
            StudyError::Argument { .. } | StudyError::Signal(_) => ErrorKind::Argument,
            StudyError::Config(_) => ErrorKind::Config,
            StudyError::Read(_) => ErrorKind::Input,
            StudyError::Diverged { .. } => ErrorKind::Diverged,
            StudyError::Stopped { .. } => ErrorKind::Stopped,
            StudyError::Output(_) => ErrorKind::Output,
            StudyError::Memory(_) => ErrorKind::Memory,
        }
    }

    /// How to fix it, where the error knows.
    pub fn help(&self) -> Option<String> {
        match self {
            StudyError::Argument { help, .. } => Some(help.clone()),
            StudyError::Config(e) => Some(e.help.clone()),
            StudyError::Output(e) => e.help(),
            _ => None,
        }
    }

    /// An option error.
    pub(crate) fn argument(
        name: &str,
        value: impl std::fmt::Display,
        rule: impl Into<String>,
        help: impl Into<String>,
    ) -> Self {
        StudyError::Argument {
            name: name.into(),
            value: value.to_string(),
            rule: rule.into(),
            help: help.into(),
        }
    }

    /// A file that could not be written.
    pub(crate) fn output(path: &Path, message: impl std::fmt::Display) -> Self {
        StudyError::Output(RunnerError::output(path, message))
    }
}

impl From<epicycle_drive::DriveError> for StudyError {
    /// A drive parameter error is a configuration error; a fault specification or a
    /// combination the drive does not model is an argument error.
    fn from(e: epicycle_drive::DriveError) -> Self {
        use epicycle_drive::DriveError as D;
        match e {
            D::Invalid { path, rule, help } => StudyError::Config(FieldError { path, rule, help }),
            D::FaultSpec { item, reason } => StudyError::argument(
                "faults",
                item,
                reason,
                "write faults as LEG-SWITCH@TIME, comma-separated, e.g. `a-lower@1.0,b-arm@2.5`",
            ),
            D::Unsupported(m) => StudyError::argument(
                "supply",
                "",
                m,
                "choose a supply and fault combination the drive models",
            ),
        }
    }
}

/// A figure format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FigureFormat {
    /// Portable Network Graphics.
    Png,
    /// Scalable Vector Graphics.
    Svg,
}

impl FigureFormat {
    /// The file extension.
    pub fn ext(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }
}

/// The first rule `cfg` breaks, as a configuration error (a `Config` built in code has
/// not been through the checks of a parsed file).
pub(crate) fn check_config(
    cfg: &epicycle_params::Config,
) -> Result<epicycle_params::Checked, StudyError> {
    cfg.clone().checked().map_err(|errors| {
        StudyError::Config(
            errors
                .into_iter()
                .next()
                .expect("a failed check names a rule"),
        )
    })
}

/// Write the folder `dir` of the study `study` (its command's name), complete or absent,
/// under the output policy of every command (`epicycle_runner::output`): it replaces only
/// an absent or empty folder or an earlier folder of the same study unless `force`.
/// `fill` writes the files into the temporary folder it is given and returns their paths;
/// the folder is marked by `epicycle_runner::output::STUDY_MARKER`, which lists them. The
/// paths returned are those in `dir`.
pub(crate) fn write_study_dir(
    dir: &Path,
    study: &'static str,
    force: bool,
    fill: impl FnOnce(&Path) -> Result<Vec<PathBuf>, StudyError>,
) -> Result<Vec<String>, StudyError> {
    use epicycle_runner::output;
    let _lock = output::lock(dir)?;
    output::write_dir(dir, output::OutputKind::Study(study), force, |tmp| {
        let names: Vec<String> = fill(tmp)?
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        let marker = serde_json::json!({ "study": study, "files": names });
        write_text(&tmp.join(output::STUDY_MARKER), &format!("{marker:#}\n"))?;
        Ok(names
            .iter()
            .map(|n| dir.join(n).display().to_string())
            .collect())
    })
}

/// Write `text` to `path`.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(|e| StudyError::output(path, e))
}

/// A finite number, else an argument error.
pub(crate) fn finite(name: &str, v: f64, unit: &str) -> Result<f64, StudyError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StudyError::argument(
            name,
            v,
            format!("must be a finite number of {unit}"),
            format!("give a number of {unit}"),
        ))
    }
}

/// A finite positive number, else an argument error.
pub(crate) fn positive(name: &str, v: f64, unit: &str) -> Result<f64, StudyError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(StudyError::argument(
            name,
            v,
            format!("must be a positive number of {unit}"),
            format!("give a number of {unit} greater than zero"),
        ))
    }
}
