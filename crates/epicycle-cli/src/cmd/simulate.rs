//! `epicycle simulate`: run a scenario on the coupled drive chain and write a run directory.

use epicycle_report::{Fact, Format, RunDirWriter, RunReport};
use epicycle_runner::series::{self, PlannedRun, RunEntry, Series};
use epicycle_system::SeriesPoint;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Arguments of `epicycle simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A built-in scenario (see `epicycle scenarios`) or a scenario TOML file.
    scenario: String,
    /// Parameter file (TOML); any subset of `epicycle params`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run directory (default: runs/<scenario name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Signal file formats, comma-separated: csv, npz, mat.
    #[arg(long, default_value = "csv,npz,mat")]
    format: String,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// Override the scenario's duration [s].
    #[arg(long)]
    duration: Option<f64>,
    /// Override the start of the recorded window [s] (`output.from_s`).
    #[arg(long, value_name = "S")]
    from: Option<f64>,
    /// Runs of a series simulated at the same time (default: one per core). Each run
    /// uses one core; the signals do not depend on this.
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Replace whatever is at the output location. Without it only an earlier run or
    /// series directory (one with run.json or series.json) or an empty directory is
    /// replaced
    #[arg(long)]
    force: bool,
    /// The most the recordings held at once may take, e.g. `4G`, `512M` or bytes
    /// (default: `EPICYCLE_MAX_MEMORY`, else half of this machine's memory). A run or
    /// series above it is refused before it starts
    #[arg(long, value_name = "SIZE", value_parser = super::parse_size)]
    max_memory: Option<f64>,
    /// Run only the K-th of N shares of a series' points (K from 1), e.g. `--shard 3/8`
    /// in the third task of an 8-task job array; shards may write into the same directory
    /// at the same time
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// Start the series over: remove what its directory holds instead of resuming it
    /// (needed when the scenario, the parameter file or epicycle changed)
    #[arg(long)]
    restart: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

/// One written run, as `--json` prints it.
#[derive(Serialize)]
struct Written<'a> {
    run_dir: String,
    /// The series' levels of this run (speed, load, faults, parameter values).
    #[serde(flatten)]
    point: &'a SeriesPoint,
    #[serde(flatten)]
    report: &'a RunReport,
    /// The files, with their directory.
    files: Vec<String>,
}

/// Run and write.
pub fn run(a: Args) -> miette::Result<()> {
    let front = super::front_error;
    let overrides = epicycle::Overrides {
        duration_s: a.duration,
        from_s: a.from,
        ..Default::default()
    };
    let scenario = overrides.apply(
        &epicycle::scenario::load(&a.scenario).map_err(front)?,
        epicycle::Shell::Cli,
    );
    let scenario = scenario.map_err(front)?;
    let mut formats = Vec::new();
    for f in a.format.split(',').filter(|s| !s.trim().is_empty()) {
        formats.push(Format::parse(f).ok_or_else(|| {
            miette::miette!(
                help = "use csv, npz and/or mat, comma-separated",
                "unknown format `{f}`"
            )
        })?);
    }
    if formats.is_empty() {
        return Err(miette::miette!(
            help = "give csv, npz and/or mat, comma-separated",
            "--format `{}`: no signal format, so no signal file would be written",
            a.format
        ));
    }
    let loaded = super::load(a.config.as_deref())?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Ctrl-C or SIGTERM (SIGHUP) lets the run clean up: a single run leaves nothing, a
        // series its finished runs. A second one ends the process at once, and the next
        // run into the same place removes what is left.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }

    let shard = a
        .shard
        .as_deref()
        .map(series::Shard::parse)
        .transpose()
        .map_err(|e| miette::miette!("{e}"))?;
    let series = Series::new(&scenario, &loaded.source, &loaded.config)
        .map_err(|e| super::runner_error(e, &loaded))?;
    if shard.is_some() && !series.is_series() {
        return Err(miette::miette!(
            help = "--shard splits the points of a scenario with [series]",
            "`{}` is a single run: it cannot be sharded",
            scenario.name
        ));
    }
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let writer = RunDirWriter {
        formats,
        figures: !a.no_figures,
        parameter_source: loaded.source.name().to_string(),
        force: a.force,
    };
    let bars = Bars::new(&series);
    let options = series::Options {
        jobs,
        force: a.force,
        stop: &stop,
        max_memory_bytes: super::max_memory(a.max_memory)?,
        restart: a.restart,
        shard,
    };
    let result = series::run(&series, &out, &writer, &options, &bars);
    bars.clear();
    let report = result.map_err(|e| super::runner_error(e, &loaded))?;
    let written: Vec<Written> = report
        .runs
        .iter()
        .map(|r| Written {
            run_dir: r.dir.display().to_string(),
            point: &r.point,
            report: &r.report,
            files: r
                .report
                .files
                .iter()
                .map(|f| r.dir.join(f).display().to_string())
                .collect(),
        })
        .collect();
    if a.json {
        let v = if !report.is_series {
            serde_json::to_value(&written[0])
        } else {
            serde_json::to_value(&written)
        };
        outln!(
            "{}",
            serde_json::to_string_pretty(&v.map_err(|e| miette::miette!("{e}"))?)
                .map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        if report.already_done > 0 {
            outln!(
                "{} run(s) of the series were already done in {}: not run again",
                report.already_done,
                report.dir.display()
            );
        }
        print_text(&report.runs)?;
        if report.is_series {
            outln!(
                "series written to {} (index: {})",
                report.dir.display(),
                report.dir.join(series::INDEX_FILE).display()
            );
        }
    }
    Ok(())
}

/// Progress bars on a terminal: one per run under way, and for a series one of the runs
/// written above them.
struct Bars {
    multi: indicatif::MultiProgress,
    overall: Option<indicatif::ProgressBar>,
    runs: Mutex<Vec<Option<indicatif::ProgressBar>>>,
    terminal: bool,
}

impl Bars {
    fn new(series: &Series) -> Self {
        let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
        let multi = indicatif::MultiProgress::new();
        let overall = (terminal && series.len() > 1).then(|| {
            let b = multi.add(indicatif::ProgressBar::new(series.len() as u64));
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "series [{bar:40}] {pos}/{len} runs written{msg}, {elapsed} elapsed, eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        Self {
            multi,
            overall,
            runs: Mutex::new(vec![None; series.len()]),
            terminal,
        }
    }

    fn clear(&self) {
        if let Some(b) = &self.overall {
            b.finish_and_clear();
        }
    }
}

impl series::Progress for Bars {
    fn planned(&self, already_done: usize, runs: usize) {
        if let Some(b) = &self.overall {
            b.set_length(runs as u64);
            b.set_position(already_done as u64);
            b.reset_eta();
            if already_done > 0 {
                b.set_message(format!(" ({already_done} done before)"));
            }
        }
    }

    fn started(&self, run: &PlannedRun) {
        if !self.terminal {
            return;
        }
        let b = self.multi.add(indicatif::ProgressBar::new(
            (run.scenario.duration_s * 1000.0) as u64,
        ));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(run.title.clone());
        if let Ok(mut runs) = self.runs.lock() {
            runs[run.index] = Some(b);
        }
    }

    fn advanced(&self, run: &PlannedRun, t: f64) {
        if let Ok(runs) = self.runs.lock()
            && let Some(b) = &runs[run.index]
        {
            b.set_position((t * 1000.0) as u64);
        }
    }

    fn finished(&self, run: &PlannedRun, _ok: bool) {
        if let Ok(mut runs) = self.runs.lock()
            && let Some(b) = runs[run.index].take()
        {
            b.finish_and_clear();
        }
        if let Some(b) = &self.overall {
            b.inc(1);
        }
    }
}

/// The text summary of every run, and for a series the table of current indices.
fn print_text(runs: &[RunEntry<RunReport>]) -> miette::Result<()> {
    for e in runs {
        let (r, s) = (&e.report, &e.report.summary);
        outln!("{}", e.title);
        outln!(
            "  simulated {:.3} s in {:.2} s ({:.2} x real time), step {:.4e} s, {} samples at {} Hz",
            r.simulated_s,
            r.wall_time_s,
            r.real_time_factor,
            r.step_s,
            r.samples,
            r.sample_rate_hz
        );
        // A value the run does not know says why ("not recorded", "not steady"); a
        // derived one is marked with `*`, and a line says what it came from.
        let v = |f: Fact, name: &str, decimals: usize, unit: &str| {
            let star = if s.derived.contains_key(name) {
                "*"
            } else {
                ""
            };
            match f.value() {
                Some(_) => format!("{}{star}{unit}", f.text(decimals)),
                None => f.text(decimals),
            }
        };
        outln!(
            "  last quarter{}: motor {} (reference {}), carrier {}",
            if s.reference_changing {
                " (the reference changes: means over a ramp; no slip or mesh frequency)"
            } else {
                ""
            },
            v(s.motor_speed_rpm, "motor_speed_rpm", 2, " rpm"),
            v(s.speed_ref_rpm, "speed_ref_rpm", 2, " rpm"),
            v(s.carrier_speed_rpm, "carrier_speed_rpm", 3, " rpm")
        );
        outln!(
            "  supply {}, slip {}, torque {}, RMS currents {} / {} / {}",
            v(s.supply_hz, "supply_hz", 3, " Hz"),
            v(s.slip, "slip", 4, ""),
            v(s.torque_n_m, "torque_n_m", 3, " N m"),
            v(s.current_rms_a[0], "", 3, " A"),
            v(s.current_rms_a[1], "", 3, " A"),
            v(s.current_rms_a[2], "", 3, " A")
        );
        outln!(
            "  mesh frequency {}, ring vibration RMS {}",
            v(s.mesh_hz, "mesh_hz", 2, " Hz"),
            v(s.vibration_rms_m_s2, "vibration_rms_m_s2", 4, " m/s^2")
        );
        for (name, how) in &s.derived {
            outln!("  * {name} derived from {how}");
        }
        for w in &r.warnings {
            outln!("  warning: {w}");
        }
        outln!("  written to {} ({} files)", e.dir.display(), r.files.len());
    }
    if runs.len() > 1 {
        // The paper's Figs. 33-34 plot these indices against the load.
        let loads = runs.iter().all(|e| e.point.load_n_m.is_some());
        outln!(
            "\nPhase a current indices of the series{}:",
            if loads {
                " (against load: the paper's Figs. 33-34)"
            } else {
                ""
            }
        );
        outln!(
            "  {:>11} {:>10} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8}  run",
            "speed [rpm]",
            "load [N m]",
            "RMS [A]",
            "peak [A]",
            "p-p [A]",
            "crest",
            "impulse",
            "margin"
        );
        let level = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
        for e in runs {
            if let Some(i) = &e.report.current_indices {
                outln!(
                    "  {:>11} {:>10} {:>9.3} {:>9.3} {:>9.3} {:>8.4} {:>8.4} {:>8.4}  {}",
                    level(e.point.speed_rpm),
                    level(e.point.load_n_m),
                    i.rms,
                    i.peak,
                    i.peak_to_peak,
                    i.crest_factor,
                    i.impulse_factor,
                    i.margin_factor,
                    e.run
                );
            }
        }
    }
    Ok(())
}
