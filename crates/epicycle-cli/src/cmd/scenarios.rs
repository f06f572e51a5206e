//! `epicycle scenarios`: the built-in scenarios, one line each (and the channel names).

use epicycle_system::BUILT_IN;
use epicycle_system::Scenario;
use epicycle_system::{channels, sensor_channels};
use serde::Serialize;

/// Arguments of `epicycle scenarios`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print the TOML text of this built-in scenario (a starting point for your own); with
    /// --json, the scenario as JSON with every default filled in.
    #[arg(long, value_name = "NAME")]
    show: Option<String>,
    /// List the recorder's channels instead.
    #[arg(long)]
    channels: bool,
    /// With --channels: the parameter file whose planets and sensors (`[[sensors]]`) the
    /// list follows (default: the built-in system, 3 planets, its ring accelerometer and motor encoder).
    #[arg(long, requires = "channels")]
    config: Option<std::path::PathBuf>,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    name: String,
    duration_s: f64,
    description: String,
}

/// List, show or describe.
pub fn run(a: Args) -> miette::Result<()> {
    if let Some(name) = &a.show {
        let Some((_, text)) = BUILT_IN.iter().find(|(n, _)| n == name) else {
            let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
            return Err(miette::miette!(
                help = format!("built-in scenarios: {}", names.join(", ")),
                "no built-in scenario `{name}`"
            ));
        };
        if a.json {
            let s = Scenario::built_in(name).expect("listed")?;
            outln!(
                "{}",
                serde_json::to_string_pretty(&s).map_err(|e| miette::miette!("{e}"))?
            );
        } else {
            out!("{text}");
        }
        return Ok(());
    }
    if a.channels {
        let loaded = super::load(a.config.as_deref())?;
        let planets = loaded.config.planets.count as usize;
        let mut list = channels(planets);
        list.extend(sensor_channels(&loaded.config.sensors));
        if a.json {
            outln!(
                "{}",
                serde_json::to_string_pretty(&list).map_err(|e| miette::miette!("{e}"))?
            );
        } else {
            outln!(
                "Recorder channels (planet-indexed ones shown for {planets} planets{}):",
                if loaded.config.sensors.is_empty() {
                    ""
                } else {
                    ", the parameter file's sensors last"
                }
            );
            for c in list {
                outln!("  {:<28} {:<6} {}", c.name, c.unit, c.description);
            }
        }
        return Ok(());
    }
    let mut rows = Vec::new();
    for (name, _) in BUILT_IN {
        let s: Scenario = Scenario::built_in(name).expect("listed")?;
        rows.push(Row {
            name: s.name,
            duration_s: s.duration_s,
            description: s.description,
        });
    }
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&rows).map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        outln!("Built-in scenarios (run one with `epicycle simulate NAME`):");
        for r in rows {
            outln!(
                "  {:<16} {:>5.1} s  {}",
                r.name,
                r.duration_s,
                r.description
            );
        }
    }
    Ok(())
}
