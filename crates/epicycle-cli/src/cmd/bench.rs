//! `epicycle bench`: how much faster than real time the models run on this machine.
//!
//! Each model runs a steady 1200 rpm case several times on one core; the real-time factor
//! is simulated seconds per wall second (model construction included), reported as the
//! median. The peak resident memory is read after a 10 s run of the full model, before
//! anything else runs.

use epicycle_params::SupplyKind;
use epicycle_system::{Scenario, simulate};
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
    /// Also measure the full and averaged models for these planet counts (comma list),
    /// e.g. `--planets 3,4,5,6`.
    #[arg(long, value_delimiter = ',')]
    planets: Vec<usize>,
    /// Also measure them for these requested solver steps [s] (comma list), e.g.
    /// `--steps 1e-5,5e-6,2e-5`.
    #[arg(long, value_delimiter = ',')]
    steps: Vec<f64>,
    /// Skip the memory runs (5 s and 10 s of the full model).
    #[arg(long)]
    no_memory: bool,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Row {
    model: String,
    /// Tooth counts sun / planet / ring.
    gear_set: &'static str,
    planets: usize,
    step_s: f64,
    /// Simulated s per wall s of the integration and recording (median).
    real_time_factor_median: f64,
    real_time_factor_runs: Vec<f64>,
    /// The same with the model construction counted in.
    real_time_factor_with_setup: f64,
    wall_s_per_simulated_s: f64,
    /// Model construction with the mesh stiffness computed (median) [s].
    setup_wall_s: f64,
    /// Model construction when the stiffness of the same gear set was computed before in the
    /// process (a load series, a sweep) [s].
    setup_repeat_wall_s: f64,
}

#[derive(Serialize)]
struct Memory {
    peak_5s_mib: f64,
    peak_10s_mib: f64,
    growth_mib_per_s: f64,
    signals_mib_per_s: f64,
}

#[derive(Serialize)]
struct Report {
    duration_s: f64,
    rows: Vec<Row>,
    memory: Option<Memory>,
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

/// The parameters of a benchmark with N planets and the label of their gear set: the
/// paper's set (its planets, 34 teeth on a 53 mm centre distance, leave room for four),
/// or a 36/18/72 set for more.
fn bench_config(planets: usize) -> (epicycle_params::Config, &'static str) {
    let mut cfg = epicycle_params::Config::default();
    let label = if planets > 4 {
        cfg.gear.sun.teeth = 36;
        cfg.gear.planet.teeth = 18;
        cfg.gear.ring.teeth = 72;
        cfg.gear.planet.profile_shift = Some(0.3);
        cfg.gear.working_center_distance_mm = Some(54.0);
        // The 18-tooth planet's reference radius is 13.5 mm: its bore inside that, with a
        // rim under the teeth (the paper's 20 mm bore is for its 34-tooth planet).
        cfg.gear.planet.body_radius_mm = 8.0;
        "36/18/72"
    } else {
        "17/34/88"
    };
    cfg.planets.count = planets as u32;
    cfg.planets.angles_deg =
        epicycle_gear::assembling_angles_deg(cfg.gear.sun.teeth, cfg.gear.ring.teeth, planets);
    (cfg, label)
}

/// Most solver steps one `bench` may take, over all its runs (the memory runs' 1.5
/// million included): about ten minutes of the full model at its default step.
pub const MAX_BENCH_STEPS: f64 = 2e8;

/// Longest simulated run [s]: its recording of every channel is held in memory.
pub const MAX_DURATION_S: f64 = 100.0;

/// Most runs per model.
pub const MAX_RUNS: usize = 100;

/// The benchmark's scenario: steady 1200 rpm for `duration` s at the solver step `step`,
/// every channel recorded from the start.
fn scenario(supply: SupplyKind, step: f64, duration: f64) -> miette::Result<Scenario> {
    let mut s = Scenario::built_in("steady-1200").expect("built in")?;
    s.duration_s = duration;
    s.output.from_s = 0.0;
    s.drive = Some(supply);
    s.solver.step_s = step;
    Ok(s)
}

/// One timed run: (integration wall time, setup wall time, step used, channel count).
fn coupled(
    cfg: &epicycle_params::Config,
    supply: SupplyKind,
    step: f64,
    duration: f64,
) -> miette::Result<(f64, f64, f64, usize)> {
    let s = scenario(supply, step, duration)?;
    let r = simulate(cfg, &s, &mut |_| true).map_err(|e| miette::miette!("{e}"))?;
    Ok((
        r.integration_wall_s,
        r.setup_wall_s,
        r.step_s,
        r.channels.len(),
    ))
}

fn drive_alone(duration: f64) -> miette::Result<f64> {
    let cfg = epicycle_params::Checked::default();
    let t0 = Instant::now();
    let mut h = epicycle_drive::Harness::new(&cfg, SupplyKind::FocSwitching, vec![])
        .map_err(|e| miette::miette!("{e}"))?;
    let w = 1200.0 * std::f64::consts::PI / 30.0;
    h.speed_steps = vec![(0.0, w)];
    let _ = h.run(w, duration, 1e-5, 1.0 / 12_800.0);
    Ok(duration / t0.elapsed().as_secs_f64())
}

const FULL: &str = "full (switch-level inverter, RFOC, gearbox)";
const AVERAGED: &str = "averaged inverter (RFOC, gearbox)";
const CRACKED: &str = "full, a cracked sun tooth (1.5 mm root crack)";

/// The full model's parameters with a cracked sun tooth: what a damaged tooth costs.
fn cracked(mut cfg: epicycle_params::Config) -> epicycle_params::Config {
    cfg.gear_faults = vec![epicycle_params::GearFault::Crack(epicycle_params::Crack {
        gear: epicycle_params::FaultyGear::Sun,
        planet: 1,
        tooth: 0,
        length_mm: 1.5,
        angle_deg: 45.0,
        angle_past_centreline_deg: None,
        front: epicycle_params::CrackFront::Uniform,
        front_width_mm: None,
    })];
    cfg
}

/// Measure and report.
pub fn run(a: Args) -> miette::Result<()> {
    if a.runs == 0 || a.runs > MAX_RUNS {
        return Err(miette::miette!(
            help = "e.g. --runs 3",
            "--runs {}: give 1 to {MAX_RUNS} runs per model",
            a.runs
        ));
    }
    if !(a.duration.is_finite() && a.duration > 0.0 && a.duration <= MAX_DURATION_S) {
        return Err(miette::miette!(
            help = "e.g. --duration 1",
            "--duration {}: give a positive duration of at most {MAX_DURATION_S} s (each run's recording is held in memory)",
            a.duration
        ));
    }
    if let Some(n) = a.planets.iter().find(|n| !(3..=8).contains(*n)) {
        return Err(miette::miette!(
            help = "e.g. --planets 3,4,5,6",
            "--planets {n}: the model takes 3 to 8 planets"
        ));
    }
    if let Some(h) = a
        .steps
        .iter()
        .find(|h| !(h.is_finite() && **h > 0.0 && **h <= 1e-4))
    {
        return Err(miette::miette!(
            help = "e.g. --steps 1e-5,5e-6,2e-5",
            "--steps {h}: a step must be positive and at most 1e-4 s"
        ));
    }
    // Each step as a scenario would take it: the anti-alias filter of the 12.8 kHz
    // recording bounds the steps per sample, so the step from below.
    for &h in &a.steps {
        let s = scenario(SupplyKind::FocSwitching, h, a.duration)?;
        if let Some(e) = s.check().into_iter().next() {
            return Err(miette::miette!(
                help = "e.g. --steps 1e-5,5e-6,2e-5",
                "--steps {h}: {} (a scenario's {})",
                e.rule,
                e.path
            ));
        }
    }
    let mut cases: Vec<(&str, SupplyKind, usize, f64)> = vec![
        (FULL, SupplyKind::FocSwitching, 3, 1e-5),
        (CRACKED, SupplyKind::FocSwitching, 3, 1e-5),
        (AVERAGED, SupplyKind::FocAveraged, 3, 1e-5),
    ];
    let planets = if a.planets.is_empty() {
        vec![3]
    } else {
        a.planets.clone()
    };
    let steps = if a.steps.is_empty() {
        vec![1e-5]
    } else {
        a.steps.clone()
    };
    for &n in &planets {
        for &h in &steps {
            if (n, h) != (3, 1e-5) {
                cases.push((FULL, SupplyKind::FocSwitching, n, h));
                cases.push((AVERAGED, SupplyKind::FocAveraged, n, h));
            }
        }
    }
    // The work asked for, bounded before any run starts: the timed runs, their repeats,
    // the drive alone (at its own step) and the memory runs.
    let steps_taken: f64 = cases
        .iter()
        .map(|c| (a.runs as f64 * a.duration + 0.01) / c.3)
        .sum::<f64>()
        + a.runs as f64 * a.duration * 12_800.0 * 8.0
        + if a.no_memory { 0.0 } else { 15.0 / 1e-5 };
    if steps_taken > MAX_BENCH_STEPS {
        return Err(miette::miette!(
            help = "fewer --runs, a shorter --duration, fewer --planets or longer --steps",
            "--runs {} x --duration {} s over {} cases would take {steps_taken:.3e} solver steps, above the bench's budget of {MAX_BENCH_STEPS:.0e}",
            a.runs,
            a.duration,
            cases.len()
        ));
    }
    // The largest recording in memory at once, against the memory limit.
    let limit = epicycle_io::max_bytes() as f64;
    for &(_, supply, n, h) in &cases {
        let (cfg, _) = bench_config(n);
        let bytes = epicycle_system::recording_bytes(&scenario(supply, h, a.duration)?, &cfg);
        if bytes > limit {
            return Err(miette::miette!(
                help = "a shorter --duration, or raise the limit (EPICYCLE_MAX_MEMORY)",
                "--duration {} s: a run's recording would take {:.1} MB, above the memory limit of {:.1} MB",
                a.duration,
                bytes / 1e6,
                limit / 1e6
            ));
        }
    }
    let memory = if a.no_memory {
        None
    } else {
        let (cfg, _) = bench_config(3);
        let (_, _, _, channels) = coupled(&cfg, SupplyKind::FocSwitching, 1e-5, 5.0)?;
        let p5 = peak_rss_mib();
        coupled(&cfg, SupplyKind::FocSwitching, 1e-5, 10.0)?;
        let p10 = peak_rss_mib();
        p5.zip(p10).map(|(p5, p10)| Memory {
            peak_5s_mib: p5,
            peak_10s_mib: p10,
            growth_mib_per_s: (p10 - p5) / 5.0,
            signals_mib_per_s: channels as f64 * 12_800.0 * 8.0 / (1024.0 * 1024.0),
        })
    };
    let mut rows = Vec::new();
    for (name, supply, n, h) in cases {
        let (cfg, gear_set) = bench_config(n);
        let cfg = if name == CRACKED { cracked(cfg) } else { cfg };
        let mut runs = Vec::new();
        let (mut setup, mut step) = (Vec::new(), 0.0);
        for _ in 0..a.runs {
            // Every timed run builds its model from scratch, stiffness curves included.
            epicycle_gear::clear_stiffness_memo();
            let (wall, s, used, _) = coupled(&cfg, supply, h, a.duration)?;
            runs.push(a.duration / wall);
            setup.push(s);
            step = used;
        }
        let m = median(runs.clone());
        let setup = median(setup);
        // A short run right after: the same gear set, its stiffness taken from the memo.
        let (_, setup_repeat, _, _) = coupled(&cfg, supply, h, 0.01)?;
        rows.push(Row {
            model: name.to_string(),
            gear_set,
            planets: n,
            step_s: step,
            real_time_factor_median: m,
            real_time_factor_runs: runs,
            real_time_factor_with_setup: a.duration / (a.duration / m + setup),
            wall_s_per_simulated_s: 1.0 / m,
            setup_wall_s: setup,
            setup_repeat_wall_s: setup_repeat,
        });
    }
    let runs: Vec<f64> = (0..a.runs)
        .map(|_| drive_alone(a.duration))
        .collect::<miette::Result<_>>()?;
    let m = median(runs.clone());
    rows.push(Row {
        model: "drive alone (switch-level inverter, RFOC, inertia)".into(),
        gear_set: "-",
        planets: 0,
        step_s: 1.0 / 12_800.0 / 8.0,
        real_time_factor_median: m,
        real_time_factor_runs: runs,
        real_time_factor_with_setup: m,
        wall_s_per_simulated_s: 1.0 / m,
        setup_wall_s: 0.0,
        setup_repeat_wall_s: 0.0,
    });
    let report = Report {
        duration_s: a.duration,
        rows,
        memory,
        memory_note: "peak resident set size after a 5 s and a 10 s run of the full model (12.8 kHz, all channels); the growth per simulated second against the bytes of the recorded signals",
    };
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| miette::miette!("{e}"))?
        );
        return Ok(());
    }
    let runs = if a.runs == 1 {
        "one run".to_string()
    } else {
        format!("median of {} runs", a.runs)
    };
    outln!(
        "Real-time factor (simulated s per wall s, one core, {runs} of {} s; model construction apart: setup computes the mesh stiffness, repeat finds it computed for the same gears earlier in the process):",
        a.duration
    );
    outln!(
        "  {:<44} {:>8} {:>2} {:>10}  {:>9}  {:>10}  {:>7}  {:>8}",
        "model",
        "set",
        "N",
        "step [s]",
        "RTF",
        "wall/sim s",
        "setup s",
        "repeat s"
    );
    for r in &report.rows {
        outln!(
            "  {:<44} {:>8} {:>2} {:>10.4e}  {:>8.2}x  {:>10.4}  {:>7.3}  {:>8.3}",
            r.model,
            r.gear_set,
            if r.planets == 0 {
                "-".to_string()
            } else {
                r.planets.to_string()
            },
            r.step_s,
            r.real_time_factor_median,
            r.wall_s_per_simulated_s,
            r.setup_wall_s,
            r.setup_repeat_wall_s
        );
    }
    if report
        .rows
        .iter()
        .any(|r| r.gear_set != "17/34/88" && r.gear_set != "-")
    {
        outln!(
            "  (5 and 6 planets do not assemble with the paper's 17/34/88 teeth: those rows use a 36/18/72 set with planet profile shift 0.3 at 54 mm)"
        );
    }
    if let Some(m) = &report.memory {
        outln!(
            "Peak memory: {:.1} MiB after 5 s, {:.1} MiB after 10 s of the full model: {:.2} MiB per simulated s (the recorded signals: {:.2} MiB/s)",
            m.peak_5s_mib,
            m.peak_10s_mib,
            m.growth_mib_per_s,
            m.signals_mib_per_s
        );
    }
    Ok(())
}
