//! `epicycle stiffness`: geometry and mesh stiffness of the gear set
//! ([`epicycle_report::stiffness()`]).

use epicycle_report::{StiffnessOptions, stiffness};
use std::path::PathBuf;

/// Arguments of `epicycle stiffness`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML); any subset of `epicycle params`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Number of Fourier harmonics (overrides `mesh.harmonics`).
    #[arg(long)]
    harmonics: Option<usize>,
    /// Directory for the CSV of stiffness against mesh angle and the figures.
    #[arg(long, default_value = "runs/stiffness")]
    out: PathBuf,
    /// Replace whatever is at the output folder. Without it only an earlier folder of this
    /// command (one with epicycle-study.json) or an empty folder is replaced
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// Compute and report.
pub fn run(a: Args) -> miette::Result<()> {
    let loaded = super::load(a.config.as_deref())?;
    let err = |e| super::study_error(e, &loaded, &[("harmonics", "--harmonics")]);
    let opts = StiffnessOptions {
        harmonics: a.harmonics,
    };
    let mut study = stiffness(&loaded.config, &opts).map_err(err)?;
    study.write(&a.out, a.force).map_err(err)?;
    super::emit(a.json, &study.summary, |s| s.text())
}
