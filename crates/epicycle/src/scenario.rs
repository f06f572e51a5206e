//! Scenarios as both shells take them: a built-in name or a scenario file, and the few
//! fields a shell replaces from its own arguments (the duration, the start of the recorded
//! window, the channels, the seed), checked once after they are set. A refused field's
//! help names the argument of the shell that set it ([`Shell`]).

use crate::Error;
use epicycle_params::FieldError;
use epicycle_system::BUILT_IN;
use epicycle_system::Scenario;
use std::path::Path;

/// The names of the built-in scenarios, in `epicycle scenarios`' order.
pub fn built_in_names() -> Vec<&'static str> {
    BUILT_IN.iter().map(|(n, _)| *n).collect()
}

/// Whether `name` is a built-in scenario's.
pub fn is_built_in(name: &str) -> bool {
    BUILT_IN.iter().any(|(n, _)| *n == name)
}

/// The scenario `name_or_path` names: a built-in one, else the scenario file at that
/// path; neither is [`Error::UnknownScenario`], whose help lists the built-in ones.
pub fn load(name_or_path: &str) -> Result<Scenario, Error> {
    if let Some(s) = Scenario::built_in(name_or_path) {
        return Ok(s?);
    }
    let path = Path::new(name_or_path);
    if !path.is_file() {
        return Err(Error::UnknownScenario {
            name: name_or_path.to_string(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::Read {
        path: name_or_path.to_string(),
        message: e.to_string(),
    })?;
    Ok(Scenario::parse(&text, name_or_path)?)
}

/// The shell whose arguments set a scenario's fields: the help of a refused field names
/// the argument there.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shell {
    /// `epicycle simulate` and the other commands.
    Cli,
    /// The Python package's functions.
    Python,
}

/// A field a shell may set, and the argument that sets it in each shell: one table for
/// the help texts of both.
struct Argument {
    /// The field's dotted path in the scenario (a prefix for a list's entries).
    path: &'static str,
    /// The command line's flag.
    cli: &'static str,
    /// The Python functions' keyword.
    python: &'static str,
}

const ARGUMENTS: [Argument; 4] = [
    Argument {
        path: "duration_s",
        cli: "--duration",
        python: "duration",
    },
    Argument {
        path: "output.from_s",
        cli: "--from",
        python: "record_from",
    },
    Argument {
        path: "output.channels",
        cli: "the scenario file's [output] channels",
        python: "channels",
    },
    Argument {
        path: "seed",
        cli: "the scenario file's seed",
        python: "seed",
    },
];

/// The fields a shell replaces in a scenario; `None` keeps the scenario's own.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// The duration [s].
    pub duration_s: Option<f64>,
    /// The start of the recorded window [s] (`output.from_s`): what comes before is
    /// simulated, not recorded.
    pub from_s: Option<f64>,
    /// The recorded channels (`output.channels`).
    pub channels: Option<Vec<String>>,
    /// The seed of the run's random phases and noise.
    pub seed: Option<u64>,
}

impl Overrides {
    /// Whether any field is replaced.
    pub fn is_empty(&self) -> bool {
        self.duration_s.is_none()
            && self.from_s.is_none()
            && self.channels.is_none()
            && self.seed.is_none()
    }

    /// `scenario` with these fields replaced, checked again when any was (every rule
    /// broken is in the error, each with its fix and the argument of `shell` that set it).
    pub fn apply(&self, scenario: &Scenario, shell: Shell) -> Result<Scenario, Error> {
        let mut s = scenario.clone();
        if self.is_empty() {
            return Ok(s);
        }
        if let Some(d) = self.duration_s {
            s.duration_s = d;
        }
        if let Some(f) = self.from_s {
            s.output.from_s = f;
        }
        if let Some(c) = &self.channels {
            s.output.channels = c.clone();
        }
        if let Some(seed) = self.seed {
            s.seed = seed;
        }
        let mut errors = s.check();
        if errors.is_empty() {
            return Ok(s);
        }
        for e in &mut errors {
            name_argument(e, &s, shell);
        }
        Err(Error::Fields(errors))
    }
}

/// Add to `e`'s help the argument of `shell` that sets its field.
fn name_argument(e: &mut FieldError, s: &Scenario, shell: Shell) {
    let Some(a) = ARGUMENTS.iter().find(|a| e.path.starts_with(a.path)) else {
        return;
    };
    let (place, argument) = match shell {
        Shell::Cli => ("on the command line", a.cli),
        Shell::Python => ("in Python", a.python),
    };
    let from = if a.path == "output.from_s" {
        format!(
            " (the recording starts at {} s, the scenario's own unless given)",
            s.output.from_s
        )
    } else {
        String::new()
    };
    e.help = format!("{}; {place}: `{argument}`{from}", e.help);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_that_is_neither_a_built_in_nor_a_file_lists_the_built_ins() {
        let e = load("steady-1201").unwrap_err();
        assert!(matches!(&e, Error::UnknownScenario { name } if name == "steady-1201"));
        let help = e.help().unwrap();
        assert!(
            help.contains("steady-1200") && help.contains("switch-open"),
            "{help}"
        );
        assert_eq!(load("steady-1200").unwrap().name, "steady-1200");
    }

    #[test]
    fn a_refused_override_names_the_argument_of_the_shell_that_set_it() {
        let s = load("steady-1200").unwrap();
        let late = Overrides {
            duration_s: Some(0.5),
            from_s: Some(0.7),
            ..Overrides::default()
        };
        for (shell, argument) in [(Shell::Cli, "`--from`"), (Shell::Python, "`record_from`")] {
            let Err(Error::Fields(errors)) = late.apply(&s, shell) else {
                panic!("a window past the end was accepted");
            };
            assert_eq!(errors[0].path, "output.from_s");
            assert!(errors[0].help.contains(argument), "{}", errors[0].help);
            assert!(
                errors[0].help.contains("starts at 0.7 s"),
                "{}",
                errors[0].help
            );
        }
        let ok = Overrides {
            duration_s: Some(1.0),
            ..Overrides::default()
        };
        assert_eq!(ok.apply(&s, Shell::Cli).unwrap().duration_s, 1.0);
        assert_eq!(
            Overrides::default().apply(&s, Shell::Cli).unwrap().name,
            s.name
        );
    }
}
