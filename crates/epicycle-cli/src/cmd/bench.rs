//! `epicycle bench`: how much faster than real time the models run on this machine.
//!
//! Each model runs a steady 1200 rpm case several times on one core; the real-time factor
//! is simulated seconds per wall second (model construction included), reported as the
//! median. The peak resident memory is read after a 10 s run of the full model, before
//! anything else runs.

use epicycle_params::SupplyKind;
use epicycle_system::{Scenario, is_known_channel, simulate};
use serde::Serialize;
use std::time::Instant;

/// Arguments of `epicycle bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Runs per model (the median is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Simulated seconds per run.
    #[arg(long, default_value_t = 1.0)]
    duration: f64,
    /// Skip the 10 s memory run.
    #[arg(long)]
    no_memory: bool,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    model: &'static str,
    real_time_factor_median: f64,
    real_time_factor_runs: Vec<f64>,
    wall_s_per_simulated_s: f64,
}

#[derive(Serialize)]
struct Report {
    duration_s: f64,
    step_s: f64,
    rows: Vec<Row>,
    peak_memory_10s_mib: Option<f64>,
    memory_note: &'static str,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Peak resident set size of this process [MiB] (Linux: VmHWM), if known.
fn peak_rss_mib() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

fn coupled(supply: SupplyKind, duration: f64) -> miette::Result<f64> {
    let mut s = Scenario::built_in("steady-1200", is_known_channel).expect("built in")?;
    s.duration_s = duration;
    s.output.from_s = 0.0;
    s.drive = Some(supply);
    let cfg = epicycle_params::Config::default();
    let t0 = Instant::now();
    simulate(&cfg, &s, &mut |_| true).map_err(|e| miette::miette!("{e}"))?;
    Ok(duration / t0.elapsed().as_secs_f64())
}

fn drive_alone(duration: f64) -> miette::Result<f64> {
    let cfg = epicycle_params::Config::default();
    let t0 = Instant::now();
    let mut h = epicycle_drive::harness::Harness::new(&cfg, SupplyKind::FocSwitching, vec![])
        .map_err(|e| miette::miette!("{e}"))?;
    let w = 1200.0 * std::f64::consts::PI / 30.0;
    h.speed_steps = vec![(0.0, w)];
    let _ = h.run(w, duration, 1e-5, 1.0 / 12_800.0);
    Ok(duration / t0.elapsed().as_secs_f64())
}

/// Measure and report.
pub fn run(a: Args) -> miette::Result<()> {
    if a.runs == 0 || !(a.duration.is_finite() && a.duration > 0.0) {
        return Err(miette::miette!(
            help = "e.g. --runs 3 --duration 1",
            "--runs must be at least 1 and --duration positive"
        ));
    }
    let peak = if a.no_memory {
        None
    } else {
        coupled(SupplyKind::FocSwitching, 10.0)?;
        peak_rss_mib()
    };
    let mut rows = Vec::new();
    type Model = fn(f64) -> miette::Result<f64>;
    let models: [(&'static str, Model); 3] = [
        ("full (switch-level inverter, RFOC, 18-DOF gearbox)", |d| {
            coupled(SupplyKind::FocSwitching, d)
        }),
        ("averaged inverter (RFOC, 18-DOF gearbox)", |d| {
            coupled(SupplyKind::FocAveraged, d)
        }),
        (
            "drive alone (switch-level inverter, RFOC, inertia)",
            drive_alone,
        ),
    ];
    for (name, f) in models {
        let runs: Vec<f64> = (0..a.runs)
            .map(|_| f(a.duration))
            .collect::<miette::Result<_>>()?;
        let m = median(runs.clone());
        rows.push(Row {
            model: name,
            real_time_factor_median: m,
            real_time_factor_runs: runs,
            wall_s_per_simulated_s: 1.0 / m,
        });
    }
    let report = Report {
        duration_s: a.duration,
        step_s: 1.0 / 12_800.0 / 8.0,
        rows,
        peak_memory_10s_mib: peak,
        memory_note: "peak resident set size of the process after a 10 s run of the full model (12.8 kHz, all channels)",
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| miette::miette!("{e}"))?
        );
    } else {
        println!(
            "Real-time factor (simulated s per wall s, one core, median of {} runs of {} s, model construction included):",
            a.runs, a.duration
        );
        for r in &report.rows {
            println!(
                "  {:<55} {:>8.2} x   ({:.3} s wall per simulated s)",
                r.model, r.real_time_factor_median, r.wall_s_per_simulated_s
            );
        }
        if let Some(p) = report.peak_memory_10s_mib {
            println!("Peak memory of a 10 s full-model run: {p:.1} MiB");
        }
    }
    Ok(())
}
