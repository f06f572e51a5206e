//! `epicycle faults`: every kind of gear and bearing fault with its fields, and the fault
//! frequencies of the configured gearbox at a speed.

use epicycle_gear::PlanetarySet;
use epicycle_params::FAULT_KINDS;
use epicycle_planetary::HertzBearing;
use epicycle_report::{FaultFrequency, fault_frequencies};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `epicycle faults`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Parameter file (TOML) whose gear set and sun bearing give the fault frequencies.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Motor (sun) speed for the fault frequencies [rpm].
    #[arg(long, default_value_t = 1200.0)]
    rpm: f64,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Listing {
    kinds: &'static [epicycle_params::FaultKind],
    rpm: f64,
    frequencies: Vec<FaultFrequency>,
}

/// List the kinds and the frequencies.
pub fn run(a: Args) -> miette::Result<()> {
    if !(a.rpm.is_finite() && a.rpm > 0.0) {
        return Err(miette::miette!(
            help = "e.g. --rpm 1200",
            "--rpm {}: give a positive motor speed",
            a.rpm
        ));
    }
    let loaded = super::load(a.config.as_deref())?;
    let cfg = &loaded.config;
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets)
        .map_err(|e| miette::Report::new(loaded.locate(e.field())))?;
    let bearing = HertzBearing::from_params(&cfg.sun_bearing);
    let listing = Listing {
        kinds: &FAULT_KINDS,
        rpm: a.rpm,
        frequencies: fault_frequencies(&set, bearing.as_ref(), a.rpm / 60.0),
    };
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&listing).map_err(|e| miette::miette!("{e}"))?
        );
        return Ok(());
    }
    for k in listing.kinds {
        outln!("[[{}]] kind = \"{}\": {}", k.list, k.kind, k.summary);
        for f in k.fields {
            outln!(
                "  {:<27} {:<5} {:<14} {}",
                f.name,
                f.unit,
                f.default,
                f.meaning
            );
        }
        outln!();
    }
    outln!(
        "Fault frequencies at {} rpm (z_s/z_p/z_r = {}/{}/{}, {} planets):",
        a.rpm,
        set.sun.teeth,
        set.planet.teeth,
        set.ring.teeth,
        set.planet_count()
    );
    for f in &listing.frequencies {
        outln!("  {:<27} {:>10.3} Hz   {}", f.name, f.hz, f.formula);
    }
    outln!("Sidebands: k f_m +- j f_fault in the vibration, |f_e +- k f_fault| in the current.");
    Ok(())
}
