//! `epicycle modes`: natural frequencies, mode types and shapes, Campbell diagram data
//! ([`epicycle_report::modes()`]).

use epicycle_report::{ModesOptions, modes};
use std::path::PathBuf;

/// Arguments of `epicycle modes`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML); any subset of `epicycle params`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Sun (motor side) speed [rpm] at which to add the gyroscopic frequencies.
    #[arg(long)]
    speed: Option<f64>,
    /// Highest sun speed of the Campbell diagram [rpm].
    #[arg(long, default_value_t = 2000.0)]
    max_speed: f64,
    /// Mesh-frequency harmonics drawn in the Campbell diagram.
    #[arg(long, default_value_t = 5)]
    harmonics: usize,
    /// Top of the Campbell diagram's frequency axis [Hz] (default: the highest mesh harmonic
    /// at the highest speed).
    #[arg(long)]
    max_freq: Option<f64>,
    /// Directory for the CSV files and figures.
    #[arg(long, default_value = "runs/modes")]
    out: PathBuf,
    /// Replace whatever is at the output folder. Without it only an earlier folder of this
    /// command (one with epicycle-study.json) or an empty folder is replaced
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// The library's option names and the flags that set them.
const FLAGS: &[(&str, &str)] = &[
    ("speed_rpm", "--speed"),
    ("max_speed_rpm", "--max-speed"),
    ("harmonics", "--harmonics"),
    ("max_freq_hz", "--max-freq"),
];

/// Compute and report.
pub fn run(a: Args) -> miette::Result<()> {
    let opts = ModesOptions {
        speed_rpm: a.speed,
        max_speed_rpm: a.max_speed,
        harmonics: a.harmonics,
        max_freq_hz: a.max_freq,
    };
    let loaded = super::load(a.config.as_deref())?;
    let err = |e| super::study_error(e, &loaded, FLAGS);
    let mut study = modes(&loaded.config, &opts).map_err(err)?;
    study.write(&a.out, a.force).map_err(err)?;
    super::emit(a.json, &study.summary, |s| s.text())
}
