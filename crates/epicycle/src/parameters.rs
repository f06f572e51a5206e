//! A parameter set as both shells load it: the built-in defaults overlaid with a file or
//! a text (and, for a series or a sweep, named values), checked by the parameter file's
//! rules and by building the gear set and its model from it, so that a geometry that
//! cannot mesh is refused when the parameters are loaded, pointing into their text.

use crate::Error;
use epicycle_params::{Checked, ConfigError, ConfigSource, FieldError};
use std::path::Path;

/// Parameters and the text they came from.
#[derive(Debug, Clone)]
pub struct Parameters {
    /// The parameters (defaults overlaid with the user's file), checked by their rules.
    pub config: Checked,
    /// The user's file, or the built-in defaults: where errors point.
    pub source: ConfigSource,
}

impl Parameters {
    /// The built-in defaults (the paper's system).
    pub fn builtin() -> Self {
        Self {
            config: Checked::default(),
            source: ConfigSource::builtin(),
        }
    }

    /// The defaults overlaid with the file at `path`.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            path: path.display().to_string(),
            source: e,
        })?;
        Self::from_text(&path.display().to_string(), &text, &[])
    }

    /// The defaults overlaid with the file at `path`, or the defaults alone.
    pub fn load(path: Option<&Path>) -> Result<Self, Error> {
        path.map_or_else(|| Ok(Self::builtin()), Self::from_file)
    }

    /// The defaults overlaid with `text` (named `name` in messages) and then the dotted
    /// `values` (`("mesh_error.planet_runout_um", 40.0)`), checked.
    pub fn from_text(name: &str, text: &str, values: &[(&str, f64)]) -> Result<Self, Error> {
        let source = ConfigSource::new(name, text);
        let config = source.parse_checked_with(values)?;
        // The same checks as every run: the gear set's geometry (coaxiality, assembly,
        // interference) and the model built from it.
        epicycle_planetary::PlanetaryModel::from_config(&config)
            .map_err(|e| source.locate(e.field()))?;
        Ok(Self { config, source })
    }

    /// A model crate's complaint about a field, pointed at the field in the text.
    pub fn locate(&self, e: &FieldError) -> ConfigError {
        self.source.locate(e)
    }
}
