//! `epicycle params`: the annotated default parameter file.

use std::path::PathBuf;

/// Arguments of `epicycle params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Check this file instead: parse it over the defaults, run every rule the other
    /// commands run on it (the gear geometry included) and print the result.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print the parameters as JSON.
    #[arg(long)]
    json: bool,
}

/// Print the defaults (or a checked user file).
pub fn run(a: Args) -> miette::Result<()> {
    let loaded = super::load(a.config.as_deref())?;
    // The same checks as `stiffness`, `modes` and `simulate`: the gear set's geometry
    // (coaxiality, assembly, interference) and the model built from it.
    epicycle_planetary::PlanetaryModel::from_config(&loaded.config)
        .map_err(|e| miette::Report::new(loaded.locate(e.field())))?;
    let cfg = loaded.config;
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&*cfg).map_err(|e| miette::miette!("{e}"))?
        );
    } else if a.config.is_some() {
        out!("{}", cfg.to_toml());
    } else {
        out!("{}", epicycle_params::DEFAULTS_TOML);
    }
    Ok(())
}
