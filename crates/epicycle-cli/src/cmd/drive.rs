//! `epicycle drive`: the motor and its supply alone, on an inertia with a load torque
//! ([`epicycle_report::drive_until`]).

use epicycle_drive::{SupplyKind, parse_faults};
use epicycle_report::{DriveOptions, DriveWrite, FigureFormat, Format, drive_until};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `epicycle drive`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML) laid over the built-in defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// What feeds the motor (default: `drive.supply` of the configuration).
    #[arg(long, value_parser = parse_supply)]
    supply: Option<SupplyKind>,
    /// Speed [rpm]: the reference for vf / foc-*; with `--supply grid` the rotor is held at
    /// this speed (torque-slip points). Default 1200 rpm (grid: free rotor).
    #[arg(long)]
    speed: Option<f64>,
    /// Load torque at the motor shaft [N m] (default 2.0: 12 N m on the carrier / 6.18).
    #[arg(long)]
    load: Option<f64>,
    /// Simulated time [s].
    #[arg(long, default_value_t = 2.0)]
    duration: f64,
    /// Inverter faults, e.g. `a-lower@1.0,b-arm@2.5` (LEG-SWITCH@TIME; SWITCH: upper, lower, arm).
    #[arg(long)]
    fault: Option<String>,
    /// Run directory: signals (as `simulate` writes them), `run.json` and `drive.svg`/`.png`.
    #[arg(long, default_value = "runs/drive")]
    out: PathBuf,
    /// Signal file formats, comma-separated: csv, npz, mat.
    #[arg(long, default_value = "csv,npz,mat")]
    format: String,
    /// Skip the figure.
    #[arg(long)]
    no_figures: bool,
    /// Replace whatever is at the output location. Without it only an earlier run or an
    /// empty directory is replaced.
    #[arg(long)]
    force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_supply(s: &str) -> Result<SupplyKind, String> {
    s.parse()
}

/// The library's option names and the flags that set them.
const FLAGS: &[(&str, &str)] = &[
    ("speed_rpm", "--speed"),
    ("load_n_m", "--load"),
    ("duration_s", "--duration"),
    ("faults", "--fault"),
    ("supply", "--supply"),
];

/// Run the drive and report.
pub fn run(a: Args) -> miette::Result<()> {
    let loaded = super::load(a.config.as_deref())?;
    let err = |e| super::study_error(e, &loaded, FLAGS);
    let formats = a
        .format
        .split(',')
        .map(|f| {
            Format::parse(f).ok_or_else(|| {
                miette::miette!(
                    help = "use csv, npz and mat, comma-separated",
                    "--format: unknown signal format `{}`",
                    f.trim()
                )
            })
        })
        .collect::<miette::Result<Vec<_>>>()?;
    let opts = DriveOptions {
        supply: a.supply,
        speed_rpm: a.speed,
        load_n_m: a.load,
        duration_s: a.duration,
        faults: match &a.fault {
            Some(s) => parse_faults(s)?,
            None => Vec::new(),
        },
    };
    // Ctrl-C ends the run early (nothing is written).
    static STOP: AtomicBool = AtomicBool::new(false);
    let _ = ctrlc::set_handler(|| STOP.store(true, Ordering::SeqCst));
    let mut study = drive_until(&loaded.config, &opts, &STOP).map_err(err)?;
    let w = DriveWrite {
        formats,
        figures: if a.no_figures {
            Vec::new()
        } else {
            vec![FigureFormat::Svg, FigureFormat::Png]
        },
        force: a.force,
        parameter_source: loaded.source.name().to_string(),
    };
    study.write(&a.out, &w).map_err(err)?;
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&study.summary).map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        out!("{}", study.summary.text());
        for o in &study.summary.outputs {
            outln!("  wrote           {o}");
        }
    }
    Ok(())
}
