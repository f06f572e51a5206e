//! `epicycle params`: the annotated default parameter file.

use std::path::PathBuf;

/// Arguments of `epicycle params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Check this file instead: parse it over the defaults and print the result.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Print the parameters as JSON.
    #[arg(long)]
    json: bool,
}

/// Print the defaults (or a checked user file).
pub fn run(a: Args) -> miette::Result<()> {
    let cfg = super::load_config(a.config.as_deref())?;
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&cfg).map_err(|e| miette::miette!("{e}"))?
        );
    } else if a.config.is_some() {
        out!("{}", cfg.to_toml());
    } else {
        out!("{}", epicycle_params::DEFAULTS_TOML);
    }
    Ok(())
}
