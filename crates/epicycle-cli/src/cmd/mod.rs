//! One module per subcommand, and what they share: loading the parameters and turning a
//! model crate's field error into a diagnostic that points into the user's file.

/// `println!` for the commands' output: a closed pipe (`epicycle ... | head`) ends the
/// program quietly with status 0, any other failure (a full disk) is an error naming
/// standard output. Used inside functions that return `miette::Result`.
macro_rules! outln {
    () => {
        $crate::cmd::write_stdout(format_args!("\n"))?
    };
    ($($t:tt)*) => {
        $crate::cmd::write_stdout(format_args!("{}\n", format_args!($($t)*)))?
    };
}

/// `print!` for the commands' output, as [`outln!`].
macro_rules! out {
    ($($t:tt)*) => {
        $crate::cmd::write_stdout(format_args!($($t)*))?
    };
}

pub mod analyze;
pub mod bench;
pub mod drive;
pub mod faults;
pub mod modes;
pub mod params;
pub mod scenarios;
pub mod simulate;
pub mod stiffness;

use std::path::Path;

/// Parameters and the text they came from (the library's [`epicycle::Parameters`]).
pub type Loaded = epicycle::Parameters;

/// Load the parameters: the built-in defaults, overlaid with a user file when given, and
/// checked with the gear set built from them.
pub fn load(path: Option<&Path>) -> miette::Result<Loaded> {
    epicycle::Parameters::load(path).map_err(front_error)
}

/// A diagnostic of the front door's error: a configuration error points into its text;
/// every other error is its message and its help.
pub fn front_error(e: epicycle::Error) -> miette::Report {
    match e {
        epicycle::Error::Config(c) => miette::Report::new(c),
        other => with_help(&other, other.help()),
    }
}

/// A diagnostic of a run's or a series' error: a parameter's field error points into the
/// parameter file, a series' parameter set keeps its own diagnostic under the levels.
pub fn runner_error(e: epicycle::RunnerError, loaded: &Loaded) -> miette::Report {
    use epicycle::RunnerError as R;
    if let Some(f) = e.field() {
        return miette::Report::new(loaded.locate(&f));
    }
    match e {
        R::SeriesParameters { levels, error } => miette::Report::new(*error).wrap_err(format!(
            "the series' parameters {levels} do not make a valid parameter set"
        )),
        R::System(epicycle::SystemError::Drive(d)) => miette::Report::new(d),
        other => with_help(&other, other.help()),
    }
}

/// A message with its help under it.
fn with_help(e: &dyn std::fmt::Display, help: Option<String>) -> miette::Report {
    match help {
        Some(h) => miette::miette!(help = h, "{e}"),
        None => miette::miette!("{e}"),
    }
}

/// A study's error as a diagnostic: a configuration error points into the user's file
/// (`loaded`), an option error names the command-line flag (`flags` maps the library's
/// option names onto the flags).
pub fn study_error(
    e: epicycle_report::StudyError,
    loaded: &Loaded,
    flags: &[(&str, &str)],
) -> miette::Report {
    use epicycle_report::StudyError as E;
    match e {
        E::Config(fe) => miette::Report::new(loaded.locate(&fe)),
        E::Argument {
            name,
            value,
            rule,
            help,
        } => {
            let flag = flags
                .iter()
                .find(|(n, _)| *n == name)
                .map_or(name.as_str(), |(_, f)| f);
            if value.is_empty() {
                miette::miette!(help = help, "{flag}: {rule}")
            } else {
                miette::miette!(help = help, "{flag} {value}: {rule}")
            }
        }
        E::Output(r) => runner_error(r, loaded),
        other => with_help(&other, other.help()),
    }
}

/// Write to standard output (see [`outln!`]).
pub fn write_stdout(args: std::fmt::Arguments) -> miette::Result<()> {
    use std::io::Write;
    match std::io::stdout().lock().write_fmt(args) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => Err(miette::miette!("cannot write to standard output: {e}")),
    }
}

/// Print a command's summary: as JSON with `--json`, else as the text `text` renders.
pub fn emit<T: serde::Serialize>(
    json: bool,
    value: &T,
    text: impl FnOnce(&T) -> String,
) -> miette::Result<()> {
    if json {
        outln!(
            "{}",
            serde_json::to_string_pretty(value).map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        out!("{}", text(value));
    }
    Ok(())
}

/// A size in bytes for `--max-memory` (`4G`, `512M`, bytes).
pub fn parse_size(s: &str) -> Result<f64, String> {
    epicycle::memory::parse_size(s)
}

/// The memory limit [bytes] of [`epicycle::memory::limit_for_process`]; the readers keep
/// to it too.
pub fn max_memory(option: Option<f64>) -> miette::Result<f64> {
    epicycle::memory::limit_for_process(option).map_err(front_error)
}
