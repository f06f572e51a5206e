//! `epicycle simulate`: run a scenario on the coupled drive chain and write a run directory.

use epicycle_analysis as an;
use epicycle_system::rundir::{Format, RunFiles, Summary, summarise, write_run_dir};
use epicycle_system::scenario::{BUILT_IN, SeriesPoint};
use epicycle_system::{Recording, Scenario, SystemError, simulate};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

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
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct RunReport {
    scenario: String,
    run_dir: String,
    /// The series' levels of this run (speed, load, faults, parameter values).
    #[serde(flatten)]
    point: SeriesPoint,
    simulated_s: f64,
    wall_time_s: f64,
    real_time_factor: f64,
    samples: usize,
    sample_rate_hz: f64,
    step_s: f64,
    summary: Summary,
    current_indices: Option<an::TimeIndices>,
    files: Vec<String>,
}

fn resolve(name: &str) -> miette::Result<Scenario> {
    if let Some(s) = Scenario::built_in(name) {
        return Ok(s?);
    }
    let path = Path::new(name);
    if path.exists() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| miette::miette!("cannot read `{name}`: {e}"))?;
        return Ok(Scenario::parse(&text, name)?);
    }
    let names: Vec<&str> = BUILT_IN.iter().map(|(n, _)| *n).collect();
    Err(miette::miette!(
        help = format!(
            "built-in scenarios: {}; or give the path of a scenario file",
            names.join(", ")
        ),
        "`{name}` is neither a built-in scenario nor a file"
    ))
}

fn render(e: SystemError, loaded: &super::Loaded) -> miette::Report {
    match e {
        SystemError::Planetary(p) => loaded.field_error(p.field()),
        SystemError::Diverged {
            time,
            reason,
            suggestion,
        } => {
            miette::miette!(
                help = suggestion,
                "the simulation diverged at t = {time:.6} s: {reason}"
            )
        }
        SystemError::Drive(d) => miette::Report::new(d),
        other => miette::miette!("{other}"),
    }
}

/// Run and write.
pub fn run(a: Args) -> miette::Result<()> {
    let mut scenario = resolve(&a.scenario)?;
    if let Some(d) = a.duration {
        scenario.duration_s = d;
    }
    if let Some(f) = a.from {
        scenario.output.from_s = f;
    }
    if a.duration.is_some() || a.from.is_some() {
        if let Some(e) = scenario.check().into_iter().next() {
            let help = if e.path == "output.from_s" {
                format!("{}; on the command line: --from S", e.help)
            } else {
                e.help.clone()
            };
            return Err(miette::miette!(help = help, "`{}`: {}", e.path, e.rule));
        }
    }
    let mut formats = Vec::new();
    for f in a.format.split(',').filter(|s| !s.trim().is_empty()) {
        formats.push(Format::parse(f).ok_or_else(|| {
            miette::miette!(
                help = "use csv, npz and/or mat, comma-separated",
                "unknown format `{f}`"
            )
        })?);
    }
    let loaded = super::load(a.config.as_deref())?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(&scenario.name));

    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C ends the process at once; the first lets the run clean up.
        let _ = ctrlc::set_handler(move || {
            if stop.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }

    let points = scenario.series_points();
    let mut reports = Vec::new();
    let series_tmp = if points.len() > 1 {
        Some(series_dir(&out)?)
    } else {
        None
    };
    let scenarios: Vec<Scenario> = points.iter().map(|p| scenario.at_point(p)).collect();
    // The parameters of each run: the file's, or the file's with the series' values (all
    // checked before the first run starts).
    let configs: Vec<Option<super::Loaded>> = points
        .iter()
        .map(|p| {
            if p.parameters.is_empty() {
                return Ok(None);
            }
            let values: Vec<(&str, f64)> =
                p.parameters.iter().map(|(k, v)| (k.as_str(), *v)).collect();
            let config = loaded.source.parse_with(&values).map_err(|e| {
                miette::Report::new(e).wrap_err(format!(
                    "the series' parameters {} do not make a valid parameter set",
                    p.label().trim_start_matches("at ")
                ))
            })?;
            Ok(Some(super::Loaded {
                config,
                source: loaded.source.clone(),
            }))
        })
        .collect::<miette::Result<_>>()?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, scenarios.len().max(1));
    let bars = indicatif::MultiProgress::new();
    // A series shows its runs done above the bars of the runs under way.
    let overall =
        (points.len() > 1 && std::io::IsTerminal::is_terminal(&std::io::stderr())).then(|| {
            let b = bars.add(indicatif::ProgressBar::new(points.len() as u64));
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "series [{bar:40}] {pos}/{len} runs written, {elapsed} elapsed, eta {eta}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
    let dirs: Vec<PathBuf> = points
        .iter()
        .map(|p| match &series_tmp {
            Some(tmp) => tmp.join(p.dir_name()),
            None => out.clone(),
        })
        .collect();
    // The runs of a series are independent: `jobs` threads take them in turn, and each
    // writes its run directory as soon as it has finished, so that no more than `jobs`
    // recordings are held at a time however long the series. The reports keep the series'
    // order.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let mut results: Vec<Option<miette::Result<RunReport>>> =
        (0..scenarios.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::SeqCst);
                        let Some(sc) = scenarios.get(i) else { break };
                        let label = run_title(&sc.name, &points[i]);
                        let loaded = configs[i].as_ref().unwrap_or(&loaded);
                        let report = run_one(loaded, sc, &stop, &label, &bars).and_then(|rec| {
                            write(
                                loaded,
                                sc,
                                &rec,
                                &dirs[i],
                                &formats,
                                !a.no_figures,
                                &points[i],
                            )
                        });
                        if report.is_err() {
                            // The series is discarded: no new run starts, the running
                            // ones finish.
                            failed.store(true, Ordering::SeqCst);
                        }
                        if let Some(b) = &overall {
                            b.inc(1);
                        }
                        done.push((i, report));
                        if failed.load(Ordering::SeqCst) || stop.load(Ordering::SeqCst) {
                            break;
                        }
                    }
                    done
                })
            })
            .collect();
        for w in workers {
            // A worker that panicked has left its runs out; they are reported below.
            for (i, r) in w.join().unwrap_or_default() {
                results[i] = Some(r);
            }
        }
    });
    if let Some(b) = overall {
        b.finish_and_clear();
    }
    let discard = |tmp: &Option<PathBuf>| {
        if let Some(t) = tmp {
            let _ = std::fs::remove_dir_all(t);
        }
    };
    // The first error in the series' order (an interrupted run's included).
    if let Some(i) = results.iter().position(|r| matches!(r, Some(Err(_)))) {
        discard(&series_tmp);
        if let Some(Err(e)) = results.swap_remove(i) {
            return Err(e);
        }
    }
    if stop.load(Ordering::SeqCst) {
        discard(&series_tmp);
        return Err(miette::miette!("interrupted: no run directory was written"));
    }
    for r in results {
        match r {
            Some(Ok(report)) => reports.push(report),
            _ => {
                discard(&series_tmp);
                return Err(miette::miette!("a run of the series did not finish"));
            }
        }
    }
    if let Some(tmp) = series_tmp {
        let table: Vec<_> = reports
            .iter()
            .map(|r| {
                serde_json::json!({
                    "run": r.point.dir_name(),
                    "speed_rpm": r.point.speed_rpm,
                    "load_n_m": r.point.load_n_m,
                    "faults": r.point.faults,
                    "parameters": r.point.parameters,
                    "current_indices": r.current_indices,
                    "summary": r.summary,
                })
            })
            .collect();
        let p = tmp.join("series.json");
        std::fs::write(
            &p,
            serde_json::to_string_pretty(&table).map_err(|e| miette::miette!("{e}"))? + "\n",
        )
        .map_err(|e| miette::miette!("cannot write `{}`: {e}", p.display()))?;
        if out.exists() {
            std::fs::remove_dir_all(&out)
                .map_err(|e| miette::miette!("cannot replace `{}`: {e}", out.display()))?;
        }
        std::fs::rename(&tmp, &out)
            .map_err(|e| miette::miette!("cannot write `{}`: {e}", out.display()))?;
        for r in &mut reports {
            r.run_dir = r
                .run_dir
                .replace(&tmp.display().to_string(), &out.display().to_string());
            for f in &mut r.files {
                *f = f.replace(&tmp.display().to_string(), &out.display().to_string());
            }
        }
    }
    if a.json {
        let v = if reports.len() == 1 {
            serde_json::to_value(&reports[0])
        } else {
            serde_json::to_value(&reports)
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&v.map_err(|e| miette::miette!("{e}"))?)
                .map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        print_text(&reports);
    }
    Ok(())
}

fn series_dir(out: &Path) -> miette::Result<PathBuf> {
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)
        .map_err(|e| miette::miette!("cannot create `{}`: {e}", parent.display()))?;
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "series".into());
    let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp)
        .map_err(|e| miette::miette!("cannot create `{}`: {e}", tmp.display()))?;
    Ok(tmp)
}

fn run_one(
    loaded: &super::Loaded,
    sc: &Scenario,
    stop: &AtomicBool,
    label: &str,
    bars: &indicatif::MultiProgress,
) -> miette::Result<(Recording, f64)> {
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = bars.add(indicatif::ProgressBar::new((sc.duration_s * 1000.0) as u64));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} ms simulated, {elapsed} elapsed, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b.set_message(label.to_string());
        Some(b)
    } else {
        None
    };
    let t0 = Instant::now();
    let mut progress = |t: f64| {
        if let Some(b) = &bar {
            b.set_position((t * 1000.0) as u64);
        }
        !stop.load(Ordering::SeqCst)
    };
    let rec = simulate(&loaded.config, sc, &mut progress);
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let wall = t0.elapsed().as_secs_f64();
    match rec {
        Ok(r) => Ok((r, wall)),
        Err(SystemError::Interrupted { time }) => Err(miette::miette!(
            "interrupted at t = {time:.3} s: no run directory was written"
        )),
        Err(e) => Err(render(e, loaded)),
    }
}

fn write(
    loaded: &super::Loaded,
    sc: &Scenario,
    (rec, wall): &(Recording, f64),
    dir: &Path,
    formats: &[Format],
    figures: bool,
    point: &SeriesPoint,
) -> miette::Result<RunReport> {
    let cfg = &loaded.config;
    let summary = summarise(
        rec,
        cfg.motor.pole_pairs as f64,
        (cfg.gear.sun.teeth, cfg.gear.ring.teeth),
    );
    let steady = sc.faults.is_empty()
        && sc.speed.points.windows(2).all(|w| w[0][1] == w[1][1])
        && sc.load.torque.points.windows(2).all(|w| w[0][1] == w[1][1]);
    let zs = cfg.gear.sun.teeth as f64;
    let zr = cfg.gear.ring.teeth as f64;
    let fc = summary.mesh_hz / zr;
    let _ = zs;
    let current_indices = rec.channel("i_a").and_then(|x| an::time_indices(x).ok());
    let rtf = sc.duration_s / wall.max(1e-9);
    let meta = serde_json::json!({
        "epicycle_version": env!("CARGO_PKG_VERSION"),
        "scenario": sc,
        "parameters": cfg,
        "parameter_source": loaded.source.name(),
        "seed": sc.seed,
        "supply": sc.drive.unwrap_or(cfg.drive.supply),
        "step_s": rec.step_s,
        "sample_rate_hz": rec.sample_rate_hz,
        "start_s": rec.start_s,
        "samples": rec.len(),
        "simulated_s": sc.duration_s,
        "wall_time_s": wall,
        "real_time_factor": rtf,
        "solver": {
            "scheme": rec.scheme,
            "mechanical_steps": rec.steps,
            "gearbox_evaluations": rec.rhs_evals,
            "electrical_steps": rec.electrical_steps,
            "events": rec.events,
            "state_events": rec.crossings,
            "start_residual": rec.start_residual,
            "setup_wall_s": rec.setup_wall_s,
            "integration_wall_s": rec.integration_wall_s,
        },
        "channels": rec.channels,
        "summary": summary,
        "current_indices": current_indices,
    });
    let files = RunFiles {
        metadata: &meta,
        formats,
        steady,
        lines: (summary.mesh_hz, fc, summary.supply_hz),
        figures,
    };
    let written = write_run_dir(dir, rec, &files).map_err(|e| render(e, loaded))?;
    Ok(RunReport {
        scenario: sc.name.clone(),
        run_dir: dir.display().to_string(),
        point: point.clone(),
        simulated_s: sc.duration_s,
        wall_time_s: *wall,
        real_time_factor: rtf,
        samples: rec.len(),
        sample_rate_hz: rec.sample_rate_hz,
        step_s: rec.step_s,
        summary,
        current_indices,
        files: written.iter().map(|p| p.display().to_string()).collect(),
    })
}

/// "steady-600", or "load-series at 12 N m" for a run of a series.
fn run_title(scenario: &str, point: &SeriesPoint) -> String {
    format!("{scenario} {}", point.label())
        .trim_end()
        .to_string()
}

fn print_text(reports: &[RunReport]) {
    for r in reports {
        let s = &r.summary;
        println!("{}", run_title(&r.scenario, &r.point));
        println!(
            "  simulated {:.3} s in {:.2} s ({:.2} x real time), step {:.4e} s, {} samples at {} Hz",
            r.simulated_s, r.wall_time_s, r.real_time_factor, r.step_s, r.samples, r.sample_rate_hz
        );
        println!(
            "  last quarter: motor {:.2} rpm (reference {:.2}), carrier {:.3} rpm",
            s.motor_speed_rpm, s.speed_ref_rpm, s.carrier_speed_rpm
        );
        println!(
            "  supply {:.3} Hz, slip {:.4}, torque {:.3} N m, RMS currents {:.3} / {:.3} / {:.3} A",
            s.supply_hz,
            s.slip,
            s.torque_n_m,
            s.current_rms_a[0],
            s.current_rms_a[1],
            s.current_rms_a[2]
        );
        println!(
            "  mesh frequency {:.2} Hz, ring vibration RMS {:.4} m/s^2",
            s.mesh_hz, s.vibration_rms_m_s2
        );
        println!("  written to {} ({} files)", r.run_dir, r.files.len());
    }
    if reports.len() > 1 {
        println!("\nPhase a current indices of the series (against load: Figs. 33-34):");
        println!(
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
        for r in reports {
            if let Some(i) = &r.current_indices {
                println!(
                    "  {:>11} {:>10} {:>9.3} {:>9.3} {:>9.3} {:>8.4} {:>8.4} {:>8.4}  {}",
                    level(r.point.speed_rpm),
                    level(r.point.load_n_m),
                    i.rms,
                    i.peak,
                    i.peak_to_peak,
                    i.crest_factor,
                    i.impulse_factor,
                    i.margin_factor,
                    r.point.dir_name()
                );
            }
        }
    }
}
