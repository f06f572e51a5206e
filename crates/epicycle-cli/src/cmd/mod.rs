//! One module per subcommand.

pub mod analyze;
pub mod params;

use std::path::Path;

/// Load the parameters: the built-in defaults, overlaid with a user file when given.
pub fn load_config(path: Option<&Path>) -> miette::Result<epicycle_params::Config> {
    match path {
        None => Ok(epicycle_params::Config::default()),
        Some(p) => Ok(epicycle_params::load_file(p)?),
    }
}
