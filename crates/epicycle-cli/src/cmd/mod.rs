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

use epicycle_params::{Checked, ConfigSource, FieldError};
use std::path::Path;

/// Parameters and the text they came from.
pub struct Loaded {
    /// The parameters (defaults overlaid with the user's file), checked.
    pub config: Checked,
    /// The user's file, or the built-in defaults.
    pub source: ConfigSource,
}

impl Loaded {
    /// A model crate's complaint about a field, pointed at the field in the file.
    pub fn field_error(&self, e: &FieldError) -> miette::Report {
        miette::Report::new(self.source.locate(e))
    }
}

/// Load the parameters: the built-in defaults, overlaid with a user file when given.
pub fn load(path: Option<&Path>) -> miette::Result<Loaded> {
    match path {
        None => Ok(Loaded {
            config: Checked::default(),
            source: ConfigSource::builtin(),
        }),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).map_err(|e| epicycle_params::ConfigError::Io {
                    path: p.display().to_string(),
                    source: e,
                })?;
            let source = ConfigSource::new(&p.display().to_string(), &text);
            let config = source.parse_checked()?;
            Ok(Loaded { config, source })
        }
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
        E::Config(fe) => loaded.field_error(&fe),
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
        other => match other.help() {
            Some(h) => miette::miette!(help = h.to_string(), "{other}"),
            None => miette::miette!("{other}"),
        },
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
    epicycle_io::limits::parse_size(s).map(|b| b as f64)
}

/// The memory limit [bytes]: the option, else `EPICYCLE_MAX_MEMORY`, else half of the
/// machine's memory (no limit where that is unknown); the readers keep to it too.
pub fn max_memory(option: Option<f64>) -> miette::Result<f64> {
    let bytes = match option {
        Some(v) => v,
        None => epicycle_io::limits::default_max_bytes().map_err(|e| {
            miette::miette!(
                help = "set EPICYCLE_MAX_MEMORY to e.g. 8G, or unset it",
                "{e}"
            )
        })? as f64,
    };
    epicycle_io::limits::set_max_bytes(bytes.min(u64::MAX as f64) as u64);
    Ok(bytes)
}
