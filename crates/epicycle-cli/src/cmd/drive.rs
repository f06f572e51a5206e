//! `epicycle drive`: the motor and its supply alone, on an inertia with a load torque.

use epicycle_drive::harness::{Harness, Sample};
use epicycle_drive::{SupplyKind, parse_faults};
use miette::{IntoDiagnostic, WrapErr};
use serde::Serialize;
use std::f64::consts::PI;
use std::io::Write;
use std::path::{Path, PathBuf};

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
    /// Output directory for `signals.csv`, `drive.svg` and `drive.png`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_supply(s: &str) -> Result<SupplyKind, String> {
    match s {
        "grid" => Ok(SupplyKind::Grid),
        "vf" => Ok(SupplyKind::Vf),
        "foc-averaged" => Ok(SupplyKind::FocAveraged),
        "foc-switching" => Ok(SupplyKind::FocSwitching),
        _ => Err(format!(
            "unknown supply `{s}`: use grid, vf, foc-averaged or foc-switching"
        )),
    }
}

fn supply_name(s: SupplyKind) -> &'static str {
    match s {
        SupplyKind::Grid => "grid",
        SupplyKind::Vf => "vf",
        SupplyKind::FocAveraged => "foc-averaged",
        SupplyKind::FocSwitching => "foc-switching",
    }
}

/// Steady-state figures over the last part of the run.
#[derive(Debug, Serialize)]
struct Summary {
    supply: &'static str,
    duration_s: f64,
    window_s: [f64; 2],
    speed_rpm: f64,
    speed_ref_rpm: Option<f64>,
    slip: f64,
    torque_n_m: f64,
    torque_ripple_std_n_m: f64,
    load_n_m: f64,
    current_rms_a: [f64; 3],
    rotor_flux_wb: f64,
    supply_frequency_hz: f64,
    faults: Vec<String>,
    /// Why the window is no steady state (empty: it is one).
    not_steady: Vec<String>,
    outputs: Vec<String>,
}

/// Run the drive and report.
pub fn run(a: Args) -> miette::Result<()> {
    let cfg = super::load_config(a.config.as_deref())?;
    let supply = a.supply.unwrap_or(cfg.drive.supply);
    if !(a.duration.is_finite() && a.duration > 0.0) {
        miette::bail!(
            "--duration must be a positive number of seconds, got {}",
            a.duration
        );
    }
    let faults = match &a.fault {
        Some(s) => parse_faults(s)?,
        None => Vec::new(),
    };
    let fault_names = faults.iter().map(|f| f.to_string()).collect();
    let fault_times: Vec<f64> = faults.iter().map(|f| f.time).collect();
    let mut h = Harness::new(&cfg, supply, faults)?;
    let load = a.load.unwrap_or(2.0);
    if !load.is_finite() {
        miette::bail!("--load must be a number of N m");
    }
    h.load_steps = vec![(0.0, load)];
    let rad = |rpm: f64| rpm * PI / 30.0;
    let mut speed_ref = None;
    if supply == SupplyKind::Grid {
        if let Some(n) = a.speed {
            h.fixed_speed = Some(rad(n));
        }
    } else {
        let n = a.speed.unwrap_or(1200.0);
        if !n.is_finite() {
            miette::bail!("--speed must be a number of rpm");
        }
        speed_ref = Some(n);
        h.speed_steps = vec![(0.0, rad(n))];
    }
    // Signals are sampled, not anti-alias filtered: with the switch-level inverter a
    // sample period that is a multiple of the PWM period would hide the current ripple
    // (every sample at the carrier valley), so that supply is recorded at 50 kHz.
    let dt_rec = if supply == SupplyKind::FocSwitching {
        2e-5
    } else {
        1e-4
    };
    let (rec, _stats) = h.run(0.0, a.duration, 1e-5, dt_rec);
    let last = rec
        .last()
        .ok_or_else(|| miette::miette!("nothing was simulated"))?;
    if !(last.w_m.is_finite() && last.out.torque.is_finite()) || last.t < a.duration - 1e-9 {
        miette::bail!(
            "the simulation diverged at t = {:.6} s; check the parameters (gains, step)",
            last.t
        );
    }
    // Last 20 % of the run, at least 0.1 s when available.
    let t1 = last.t;
    let t0 = (t1 - (0.2 * t1).max(0.1)).max(0.0);
    let w: Vec<&Sample> = rec.iter().filter(|s| s.t >= t0).collect();
    let n = w.len() as f64;
    let mean = |f: &dyn Fn(&Sample) -> f64| w.iter().map(|s| f(s)).sum::<f64>() / n;
    let speed = mean(&|s| s.w_m);
    let torque = mean(&|s| s.out.torque);
    let ripple = mean(&|s| (s.out.torque - torque).powi(2)).sqrt();
    let fs = mean(&|s| s.out.f_supply);
    let np = cfg.motor.pole_pairs as f64;
    let w_sync = 2.0 * PI * fs / np;
    let slip = if w_sync.abs() > 1e-9 {
        (w_sync - speed) / w_sync
    } else {
        f64::NAN
    };
    let rms = |k: usize| mean(&|s| s.out.i_abc[k].powi(2)).sqrt();
    // The window is a steady state only if nothing changes in it: say what does.
    let (w_lo, w_hi) = w
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.w_m), hi.max(s.w_m))
        });
    let mut not_steady = Vec::new();
    if fault_times.iter().any(|&t| t <= t1) {
        not_steady.push("an inverter fault is active".to_string());
    }
    if w_lo < 0.0 && w_hi > 0.0 {
        not_steady.push("the rotor reverses".to_string());
    }
    let swing_rpm = (w_hi - w_lo) * 30.0 / PI;
    if swing_rpm > 0.01 * (speed.abs() * 30.0 / PI) + 1.0 {
        not_steady.push(format!("the speed swings by {swing_rpm:.1} rpm"));
    }
    let mut outputs = Vec::new();
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot create {}", dir.display()))?;
        let csv = dir.join("signals.csv");
        write_csv(&csv, &rec)
            .into_diagnostic()
            .wrap_err_with(|| format!("cannot write {}", csv.display()))?;
        outputs.push(csv.display().to_string());
        outputs.extend(drive_figure(dir, &rec, supply_name(supply))?);
    }
    let s = Summary {
        supply: supply_name(supply),
        duration_s: t1,
        window_s: [t0, t1],
        speed_rpm: speed * 30.0 / PI,
        speed_ref_rpm: speed_ref,
        slip,
        torque_n_m: torque,
        torque_ripple_std_n_m: ripple,
        load_n_m: load,
        current_rms_a: [rms(0), rms(1), rms(2)],
        rotor_flux_wb: mean(&|s| s.out.psi_r),
        supply_frequency_hz: fs,
        faults: fault_names,
        not_steady,
        outputs,
    };
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&s).into_diagnostic()?);
    } else {
        let state = if s.not_steady.is_empty() {
            "steady state".to_string()
        } else {
            format!("not a steady state: {}", s.not_steady.join(", "))
        };
        outln!(
            "epicycle drive: supply {}, {:.3} s simulated; means over {:.3}..{:.3} s ({state})",
            s.supply,
            t1,
            t0,
            t1
        );
        if !s.faults.is_empty() {
            outln!("  faults          {}", s.faults.join(", "));
        }
        match s.speed_ref_rpm {
            Some(r) => outln!(
                "  speed           {:.2} rpm (reference {r:.1} rpm)",
                s.speed_rpm
            ),
            None => outln!("  speed           {:.2} rpm", s.speed_rpm),
        }
        outln!("  slip            {:.4}", s.slip);
        outln!(
            "  torque          {:.3} N m (ripple std {:.3} N m, load {:.3} N m)",
            s.torque_n_m,
            s.torque_ripple_std_n_m,
            s.load_n_m
        );
        outln!(
            "  RMS currents    a {:.3} A, b {:.3} A, c {:.3} A",
            s.current_rms_a[0],
            s.current_rms_a[1],
            s.current_rms_a[2]
        );
        outln!("  rotor flux      {:.4} Wb", s.rotor_flux_wb);
        outln!("  supply freq.    {:.3} Hz", s.supply_frequency_hz);
        for o in &s.outputs {
            outln!("  wrote           {o}");
        }
        if s.outputs.is_empty() {
            outln!("  no files written (--out DIR writes the signals and the figure)");
        }
    }
    Ok(())
}

fn write_csv(path: &Path, rec: &[Sample]) -> std::io::Result<()> {
    let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(
        f,
        "t_s,speed_rpm,speed_ref_rpm,torque_n_m,load_n_m,i_a_a,i_b_a,i_c_a,i_sd_a,i_sq_a,i_sd_ref_a,i_sq_ref_a,psi_r_wb,psi_est_wb,v_ab_v,v_float_v,f_supply_hz"
    )?;
    for s in rec {
        let o = &s.out;
        writeln!(
            f,
            "{:.7},{:.5},{:.5},{:.6},{:.4},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.3},{},{:.5}",
            s.t,
            s.w_m * 30.0 / PI,
            s.w_ref * 30.0 / PI,
            o.torque,
            s.load,
            o.i_abc[0],
            o.i_abc[1],
            o.i_abc[2],
            o.i_sd,
            o.i_sq,
            o.i_sd_ref,
            o.i_sq_ref,
            o.psi_r,
            o.psi_est,
            o.v_ab,
            if o.v_float.is_nan() {
                String::new()
            } else {
                format!("{:.3}", o.v_float)
            },
            o.f_supply
        )?;
    }
    f.flush()
}

/// `drive.svg` and `drive.png` in `dir`: speed, phase currents and torque against time,
/// three panels sharing the time axis. Returns the files written.
fn drive_figure(dir: &Path, rec: &[Sample], supply: &str) -> miette::Result<Vec<String>> {
    use epicycle_plot::{Figure, Panel, Series, Style};
    let col = |f: &dyn Fn(&Sample) -> f64| rec.iter().map(f).collect::<Vec<f64>>();
    let rpm = 30.0 / PI;
    let t = col(&|s| s.t);
    let w_ref = col(&|s| s.w_ref * rpm);
    let w = col(&|s| s.w_m * rpm);
    let i: Vec<Vec<f64>> = (0..3).map(|k| col(&|s| s.out.i_abc[k])).collect();
    let torque = col(&|s| s.out.torque);
    let load = col(&|s| s.load);
    let grey = (150, 150, 150);
    let panels = [
        Panel::new(
            "speed [rpm]",
            vec![
                Series::new("reference", &t, &w_ref, Style::Line(2)).colour(grey),
                Series::new("speed", &t, &w, Style::Line(1)).colour((31, 119, 180)),
            ],
        ),
        Panel::new(
            "phase current [A]",
            vec![
                Series::new("i_a", &t, &i[0], Style::Line(1)).colour((214, 39, 40)),
                Series::new("i_b", &t, &i[1], Style::Line(1)).colour((44, 160, 44)),
                Series::new("i_c", &t, &i[2], Style::Line(1)).colour((31, 119, 180)),
            ],
        ),
        Panel::new(
            "torque [N m]",
            vec![
                Series::new("load", &t, &load, Style::Line(2)).colour((255, 127, 14)),
                Series::new("motor T_e", &t, &torque, Style::Line(1)).colour((0, 0, 0)),
            ],
        ),
    ];
    let fig = Figure {
        height: 900,
        ..Figure::new(
            format!("Induction motor drive, supply {supply}: speed, phase currents, torque"),
            "time [s]",
            "",
        )
    };
    let mut files = Vec::new();
    for ext in ["svg", "png"] {
        let path = dir.join(format!("drive.{ext}"));
        epicycle_plot::panels(&path, &fig, &panels).map_err(|e| miette::miette!("{e}"))?;
        files.push(path.display().to_string());
    }
    Ok(files)
}
