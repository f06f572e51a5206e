//! The drive study (`epicycle drive`): the motor and its supply alone, on an inertia with a
//! load torque (`epicycle_drive::harness`), its steady-state summary and a run directory
//! like `epicycle simulate`'s (the same channel names and units where the quantity is the
//! same, the same signal files and a `run.json`), readable by `epicycle analyze`.

use crate::study::{Column, FigureFormat, StudyError, Table, positive};
use epicycle_drive::{Fault, Harness, Sample, SupplyKind};
use epicycle_io::{Signal, SignalSet};
use epicycle_params::Config;
use epicycle_runner::RunnerError;
use epicycle_runner::rundir::{Format, write_signal_dir};
use serde::Serialize;
use std::f64::consts::PI;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Load torque when none is given [N m] (12 N m on the carrier over the ratio 6.18).
pub const DEFAULT_LOAD_N_M: f64 = 2.0;
/// Speed reference of the controlled supplies when none is given [rpm].
pub const DEFAULT_SPEED_RPM: f64 = 1200.0;
/// Integration step [s].
pub(crate) const STEP_S: f64 = 1e-5;

/// Options of the drive study.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveOptions {
    /// What feeds the motor (`None`: `drive.supply` of the parameters).
    pub supply: Option<SupplyKind>,
    /// Speed [rpm]: the reference of vf and foc-*; with the grid supply the rotor is held at
    /// this speed (torque-slip points). `None`: [`DEFAULT_SPEED_RPM`] (grid: free rotor).
    pub speed_rpm: Option<f64>,
    /// Load torque at the motor shaft [N m] (`None`: [`DEFAULT_LOAD_N_M`]).
    pub load_n_m: Option<f64>,
    /// Simulated time [s] (default 2).
    pub duration_s: f64,
    /// Inverter faults (`epicycle_drive::parse_faults` reads `a-lower@1.0,b-arm@2.5`).
    pub faults: Vec<Fault>,
}

impl Default for DriveOptions {
    fn default() -> Self {
        DriveOptions {
            supply: None,
            speed_rpm: None,
            load_n_m: None,
            duration_s: 2.0,
            faults: Vec::new(),
        }
    }
}

/// The name of a supply as the parameter file and the command line write it.
pub(crate) fn supply_name(s: SupplyKind) -> &'static str {
    s.name()
}

/// Steady-state figures over the last part of the run: what `epicycle drive --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriveSummary {
    /// Supply name.
    pub supply: &'static str,
    /// Simulated time [s].
    pub duration_s: f64,
    /// The averaging window [s]: the last 20 % of the run, at least 0.1 s.
    pub window_s: [f64; 2],
    /// Mean rotor speed [rpm].
    pub speed_rpm: f64,
    /// Speed reference [rpm] (`None`: grid supply).
    pub speed_ref_rpm: Option<f64>,
    /// Slip against the mean supply frequency [-].
    pub slip: f64,
    /// Mean electromagnetic torque [N m].
    pub torque_n_m: f64,
    /// Standard deviation of the torque [N m].
    pub torque_ripple_std_n_m: f64,
    /// Load torque [N m].
    pub load_n_m: f64,
    /// RMS phase currents a, b, c [A].
    pub current_rms_a: [f64; 3],
    /// Mean rotor flux [Wb].
    pub rotor_flux_wb: f64,
    /// Mean supply frequency [Hz].
    pub supply_frequency_hz: f64,
    /// The inverter faults (`a-lower@1`).
    pub faults: Vec<String>,
    /// Why the window is no steady state (empty: it is one).
    pub not_steady: Vec<String>,
    /// The files written by [`DriveStudy::write`] (empty before).
    pub outputs: Vec<String>,
}

impl DriveSummary {
    /// The summary as the text `epicycle drive` prints (without the list of files).
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let s = self;
        let mut o = String::new();
        let state = if s.not_steady.is_empty() {
            "steady state".to_string()
        } else {
            format!("not a steady state: {}", s.not_steady.join(", "))
        };
        let _ = writeln!(
            o,
            "epicycle drive: supply {}, {:.3} s simulated; means over {:.3}..{:.3} s ({state})",
            s.supply, s.duration_s, s.window_s[0], s.window_s[1]
        );
        if !s.faults.is_empty() {
            let _ = writeln!(o, "  faults          {}", s.faults.join(", "));
        }
        let _ = match s.speed_ref_rpm {
            Some(r) => writeln!(
                o,
                "  speed           {:.2} rpm (reference {r:.1} rpm)",
                s.speed_rpm
            ),
            None => writeln!(o, "  speed           {:.2} rpm", s.speed_rpm),
        };
        let _ = writeln!(o, "  slip            {:.4}", s.slip);
        let _ = writeln!(
            o,
            "  torque          {:.3} N m (ripple std {:.3} N m, load {:.3} N m)",
            s.torque_n_m, s.torque_ripple_std_n_m, s.load_n_m
        );
        let _ = writeln!(
            o,
            "  RMS currents    a {:.3} A, b {:.3} A, c {:.3} A",
            s.current_rms_a[0], s.current_rms_a[1], s.current_rms_a[2]
        );
        let _ = writeln!(o, "  rotor flux      {:.4} Wb", s.rotor_flux_wb);
        let _ = writeln!(o, "  supply freq.    {:.3} Hz", s.supply_frequency_hz);
        o
    }
}

/// How a recorded channel of the drive is defined: a channel of the drive train
/// (`epicycle_system::channels`, whose name, unit and meaning it takes), or one of the
/// drive alone.
enum Def {
    /// The channel of `epicycle_system::channels` of this name.
    Train(&'static str),
    /// A channel the drive train does not record: name, unit, meaning.
    Own(&'static str, &'static str, &'static str),
}

/// How a channel's value is read from a sample.
type Read = fn(&Sample) -> f64;

/// The channels of a drive run, in file order, and how each is read from a sample.
const CHANNELS: &[(Def, Read)] = &[
    (Def::Train("speed_ref_rpm"), |s| s.w_ref * 30.0 / PI),
    (Def::Train("motor_speed_rpm"), |s| s.w_m * 30.0 / PI),
    (Def::Train("i_a"), |s| s.out.i_abc[0]),
    (Def::Train("i_b"), |s| s.out.i_abc[1]),
    (Def::Train("i_c"), |s| s.out.i_abc[2]),
    (Def::Train("i_sd"), |s| s.out.i_sd),
    (Def::Train("i_sq"), |s| s.out.i_sq),
    (
        Def::Own(
            "i_sd_ref",
            "A",
            "d current reference (0 without vector control)",
        ),
        |s| s.out.i_sd_ref,
    ),
    (
        Def::Own(
            "i_sq_ref",
            "A",
            "q current reference (0 without vector control)",
        ),
        |s| s.out.i_sq_ref,
    ),
    (Def::Train("psi_r"), |s| s.out.psi_r),
    (
        Def::Own(
            "psi_est",
            "Wb",
            "controller's rotor-flux estimate (the true one without vector control)",
        ),
        |s| s.out.psi_est,
    ),
    (Def::Train("torque_e"), |s| s.out.torque),
    (
        Def::Own(
            "load_torque_motor",
            "N m",
            "load torque on the motor shaft (positive: braking)",
        ),
        |s| s.load,
    ),
    (Def::Train("v_ab"), |s| s.out.v_ab),
    (
        Def::Own(
            "v_pole_a",
            "V",
            "pole voltage of leg a to the negative DC rail",
        ),
        |s| s.out.poles[0],
    ),
    (
        Def::Own(
            "v_pole_b",
            "V",
            "pole voltage of leg b to the negative DC rail",
        ),
        |s| s.out.poles[1],
    ),
    (
        Def::Own(
            "v_pole_c",
            "V",
            "pole voltage of leg c to the negative DC rail",
        ),
        |s| s.out.poles[2],
    ),
    (Def::Train("f_supply"), |s| s.out.f_supply),
];

/// A recorded channel of a drive run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriveChannel {
    /// Name (the column / variable name in the files).
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Meaning.
    pub description: String,
}

/// The channels of a drive run, in file order (after `time_s`).
pub fn drive_channels() -> Vec<DriveChannel> {
    CHANNELS
        .iter()
        .map(|(d, _)| match d {
            Def::Train(n) => {
                let c = epicycle_system::Channel::named(n, 0);
                DriveChannel {
                    name: n.to_string(),
                    unit: c.as_ref().map_or("", |c| c.unit).to_string(),
                    description: c.map_or_else(String::new, |c| c.description),
                }
            }
            Def::Own(n, u, m) => DriveChannel {
                name: n.to_string(),
                unit: u.to_string(),
                description: m.to_string(),
            },
        })
        .collect()
}

/// The result of [`drive`].
#[derive(Debug, Clone)]
pub struct DriveStudy {
    /// The summary.
    pub summary: DriveSummary,
    /// The recorded signals: `time_s`, then [`drive_channels`].
    pub signals: SignalSet,
    /// The channels of `signals` after `time_s`.
    pub channels: Vec<DriveChannel>,
    /// The supply.
    pub supply: SupplyKind,
    /// The faults.
    pub faults: Vec<Fault>,
    /// Solver statistics.
    pub stats: epicycle_solver::Stats,
    /// Wall time of the simulation [s].
    pub wall_time_s: f64,
    parameters: Config,
    options: DriveOptions,
}

/// What [`DriveStudy::write`] writes besides the signals and `run.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct DriveWrite {
    /// Signal file formats.
    pub formats: Vec<Format>,
    /// Figure formats of `drive.<ext>` (empty: no figure).
    pub figures: Vec<FigureFormat>,
    /// Replace whatever is at the destination, not only an earlier epicycle result.
    pub force: bool,
    /// Name of the parameter file (for `run.json`).
    pub parameter_source: String,
}

impl Default for DriveWrite {
    fn default() -> Self {
        DriveWrite {
            formats: vec![Format::Csv, Format::Npz, Format::Mat],
            figures: vec![FigureFormat::Svg, FigureFormat::Png],
            force: false,
            parameter_source: "built-in defaults".into(),
        }
    }
}

/// Run the drive of `cfg` with `opts` to the end.
pub fn drive(cfg: &Config, opts: &DriveOptions) -> Result<DriveStudy, StudyError> {
    drive_until(cfg, opts, &AtomicBool::new(false))
}

/// [`drive`] that ends with [`StudyError::Stopped`] once `stop` is set (checked at every
/// recorded sample, every 0.1 ms of simulated time or less).
pub fn drive_until(
    cfg: &Config,
    opts: &DriveOptions,
    stop: &AtomicBool,
) -> Result<DriveStudy, StudyError> {
    let supply = opts.supply.unwrap_or(cfg.drive.supply);
    let duration = positive("duration_s", opts.duration_s, "seconds")?;
    let load = opts.load_n_m.unwrap_or(DEFAULT_LOAD_N_M);
    crate::study::finite("load_n_m", load, "N m")?;
    if let Some(n) = opts.speed_rpm {
        crate::study::finite("speed_rpm", n, "rpm")?;
    }
    if let Some(f) = opts
        .faults
        .iter()
        .find(|f| !(f.time.is_finite() && f.time >= 0.0))
    {
        return Err(StudyError::argument(
            "faults",
            f,
            "a fault time must be a finite number of seconds, at least 0",
            "give the fault time in seconds from the start, e.g. a-lower@1.0",
        ));
    }
    // A fault after the end would never happen: a healthy run labelled faulty.
    if let Some(f) = opts.faults.iter().find(|f| f.time >= duration) {
        return Err(StudyError::argument(
            "faults",
            f,
            format!(
                "the fault comes at {} s, at or after the end of the {duration} s run",
                f.time
            ),
            "give a fault time within the run, or a longer duration",
        ));
    }
    // Signals are sampled, not anti-alias filtered: with the switch-level inverter a
    // sample period that is a multiple of the PWM period would hide the current ripple
    // (every sample at the carrier valley), so that supply is recorded at 50 kHz.
    let dt_rec = if supply == SupplyKind::FocSwitching {
        2e-5
    } else {
        1e-4
    };
    let samples = (duration / dt_rec).round() + 1.0;
    let bytes = samples * (std::mem::size_of::<Sample>() + 16 * (CHANNELS.len() + 1)) as f64;
    let limit = epicycle_io::max_bytes() as f64;
    if bytes > limit {
        return Err(StudyError::argument(
            "duration_s",
            duration,
            format!(
                "the run would record {samples:.0} samples ({:.1} GB), above the memory limit of {:.1} GB",
                bytes / 1e9,
                limit / 1e9
            ),
            "shorten the run, or raise the limit (EPICYCLE_MAX_MEMORY)",
        ));
    }
    let checked = crate::study::check_config(cfg)?;
    let mut h = Harness::new(&checked, supply, opts.faults.clone())?;
    h.load_steps = vec![(0.0, load)];
    let rad = |rpm: f64| rpm * PI / 30.0;
    let mut speed_ref = None;
    if supply == SupplyKind::Grid {
        if let Some(n) = opts.speed_rpm {
            h.fixed_speed = Some(rad(n));
        }
    } else {
        let n = opts.speed_rpm.unwrap_or(DEFAULT_SPEED_RPM);
        speed_ref = Some(n);
        h.speed_steps = vec![(0.0, rad(n))];
    }
    let wall = std::time::Instant::now();
    let (rec, stats) = h.run_until(0.0, duration, STEP_S, dt_rec, stop);
    let wall_time_s = wall.elapsed().as_secs_f64();
    let last = rec.last().ok_or(StudyError::Diverged { t_s: 0.0 })?;
    if last.t < duration - 1e-9 && stop.load(std::sync::atomic::Ordering::Relaxed) {
        return Err(StudyError::Stopped { t_s: last.t });
    }
    if !(last.w_m.is_finite() && last.out.torque.is_finite()) || last.t < duration - 1e-9 {
        return Err(StudyError::Diverged { t_s: last.t });
    }
    let summary = summarise(&rec, cfg, supply, speed_ref, load, &opts.faults);
    let fs = 1.0 / dt_rec;
    let mut signals = vec![Signal {
        name: "time_s".into(),
        unit: "s".into(),
        fs_hz: fs,
        samples: rec.iter().map(|s| s.t).collect(),
    }];
    let channels = drive_channels();
    for ((_, read), c) in CHANNELS.iter().zip(&channels) {
        signals.push(Signal {
            name: c.name.clone(),
            unit: c.unit.clone(),
            fs_hz: fs,
            samples: rec.iter().map(read).collect(),
        });
    }
    Ok(DriveStudy {
        summary,
        signals: SignalSet {
            fs_hz: fs,
            signals,
            scalars: Vec::new(),
        },
        channels,
        supply,
        faults: opts.faults.clone(),
        stats,
        wall_time_s,
        parameters: cfg.clone(),
        options: opts.clone(),
    })
}

fn summarise(
    rec: &[Sample],
    cfg: &Config,
    supply: SupplyKind,
    speed_ref: Option<f64>,
    load: f64,
    faults: &[Fault],
) -> DriveSummary {
    // Last 20 % of the run, at least 0.1 s when available.
    let t1 = rec.last().map_or(0.0, |s| s.t);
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
    if faults.iter().any(|f| f.time <= t1) {
        not_steady.push("an inverter fault is active".to_string());
    }
    if w_lo < 0.0 && w_hi > 0.0 {
        not_steady.push("the rotor reverses".to_string());
    }
    let swing_rpm = (w_hi - w_lo) * 30.0 / PI;
    if swing_rpm > 0.01 * (speed.abs() * 30.0 / PI) + 1.0 {
        not_steady.push(format!("the speed swings by {swing_rpm:.1} rpm"));
    }
    DriveSummary {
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
        faults: faults.iter().map(|f| f.to_string()).collect(),
        not_steady,
        outputs: Vec::new(),
    }
}

impl DriveStudy {
    /// The signals as one table `signals` (`time_s` first).
    pub fn tables(&self) -> Vec<Table> {
        vec![Table {
            name: "signals".into(),
            columns: self
                .signals
                .signals
                .iter()
                .map(|s| Column::new(s.name.clone(), s.unit.clone(), s.samples.clone()))
                .collect(),
        }]
    }

    /// The contents of `run.json`.
    pub fn metadata(&self, parameter_source: &str) -> serde_json::Value {
        let o = &self.options;
        serde_json::json!({
            "epicycle_version": env!("CARGO_PKG_VERSION"),
            "study": "drive",
            "supply": self.supply,
            "options": {
                "speed_rpm": o.speed_rpm,
                "load_n_m": self.summary.load_n_m,
                "duration_s": o.duration_s,
                "faults": self.summary.faults,
            },
            "parameters": self.parameters,
            "parameter_source": parameter_source,
            "step_s": STEP_S,
            "sample_rate_hz": self.signals.fs_hz,
            "start_s": 0.0,
            "samples": self.signals.signals.first().map_or(0, |s| s.samples.len()),
            "simulated_s": self.summary.duration_s,
            "wall_time_s": self.wall_time_s,
            "solver": {
                "scheme": "rk4",
                "steps": self.stats.steps,
                "rhs_evaluations": self.stats.rhs_evals,
                "events": self.stats.events,
                "state_events": self.stats.crossings,
            },
            "channels": self.channels,
            "summary": self.summary,
        })
    }

    /// Write the run directory `dir`: `signals.<format>`, `run.json` and the figure
    /// `drive.<ext>`, complete or absent (it replaces only an earlier epicycle result or an
    /// empty directory unless `w.force`); the files are recorded in the summary and
    /// returned.
    pub fn write(&mut self, dir: &Path, w: &DriveWrite) -> Result<Vec<String>, StudyError> {
        let meta = self.metadata(&w.parameter_source);
        let written = write_signal_dir(
            dir,
            &self.signals,
            &meta,
            &w.formats,
            w.force,
            |tmp, written| {
                for f in &w.figures {
                    let p = tmp.join(format!("drive.{}", f.ext()));
                    self.figure(&p)?;
                    written.push(p);
                }
                Ok(())
            },
        )?;
        let files: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
        self.summary.outputs = files.clone();
        Ok(files)
    }

    fn column(&self, name: &str) -> &[f64] {
        self.signals.get(name).map_or(&[], |s| &s.samples)
    }

    /// `drive.<ext>` at `path`: speed, phase currents and torque against time, three
    /// panels sharing the time axis, and a fourth with the torque axis zoomed on the
    /// averaging window (a start at the current limit does not flatten the running torque);
    /// the fault times are marked in each.
    fn figure(&self, path: &Path) -> Result<(), RunnerError> {
        use epicycle_plot::{Figure, Panel, Series, Style};
        let t = self.column("time_s");
        let w_ref = self.column("speed_ref_rpm");
        let w = self.column("motor_speed_rpm");
        let i = [self.column("i_a"), self.column("i_b"), self.column("i_c")];
        let torque = self.column("torque_e");
        let load = self.column("load_torque_motor");
        let grey = (150, 150, 150);
        let t_end = t.last().copied().unwrap_or(0.0);
        // a second torque panel zoomed on the range in the averaging window, so a start
        // at 100 N m does not flatten the running torque
        let [w0, w1] = self.summary.window_s;
        let in_window: Vec<f64> = t
            .iter()
            .zip(torque.iter().zip(load))
            .filter(|(t, _)| **t >= w0 && **t <= w1)
            .flat_map(|(_, (a, b))| [*a, *b])
            .collect();
        let zoom = range(in_window.iter().copied()).map(|(lo, hi)| {
            let pad = 0.25 * (hi - lo).max(0.02 * hi.abs().max(lo.abs())).max(0.05);
            (lo - pad, hi + pad)
        });
        // a vertical line per fault, labelled at its top
        let marks: Vec<(String, [f64; 2])> = self
            .faults
            .iter()
            .filter(|f| f.time <= t_end)
            // drawn bottom to top, a hair to the left at the top: not a monotonic line
            // (which would be decimated to a point), labelled at the top
            .map(|f| {
                let dx = 1e-9 * t_end.max(1e-3);
                (format!("fault {}", f.open_switch()), [f.time, f.time - dx])
            })
            .collect();
        let fault_lines = |lo: f64, hi: f64, ys: &mut Vec<[f64; 2]>| {
            ys.clear();
            ys.extend(marks.iter().map(|_| [lo, hi]));
        };
        let mut ys = [Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        let r_speed = range(w.iter().chain(w_ref).copied()).unwrap_or((0.0, 1.0));
        let r_current = range(i.iter().flat_map(|c| c.iter().copied())).unwrap_or((0.0, 1.0));
        let r_torque = range(torque.iter().chain(load).copied()).unwrap_or((0.0, 1.0));
        let r_zoom = zoom.unwrap_or(r_torque);
        for (k, r) in [r_speed, r_current, r_torque, r_zoom]
            .into_iter()
            .enumerate()
        {
            // top last: the label is written at the line's last point
            fault_lines(r.0, r.1, &mut ys[k]);
        }
        let mut panels = vec![
            Panel::new(
                "speed [rpm]",
                with_faults(
                    &marks,
                    &ys,
                    vec![
                        Series::new("reference", t, w_ref, Style::Line(2)).colour(grey),
                        Series::new("speed", t, w, Style::Line(1)).colour((31, 119, 180)),
                    ],
                    0,
                ),
            ),
            Panel::new(
                "phase current [A]",
                with_faults(
                    &marks,
                    &ys,
                    vec![
                        Series::new("i_a", t, i[0], Style::Line(1)).colour((214, 39, 40)),
                        Series::new("i_b", t, i[1], Style::Line(1)).colour((44, 160, 44)),
                        Series::new("i_c", t, i[2], Style::Line(1)).colour((31, 119, 180)),
                    ],
                    1,
                ),
            ),
            Panel::new(
                "torque [N m]",
                with_faults(
                    &marks,
                    &ys,
                    vec![
                        Series::new("load", t, load, Style::Line(2)).colour((255, 127, 14)),
                        Series::new("motor T_e", t, torque, Style::Line(1)).colour((0, 0, 0)),
                    ],
                    2,
                ),
            ),
        ];
        if zoom.is_some() {
            let mut p = Panel::new(
                "torque, zoomed [N m]",
                with_faults(
                    &marks,
                    &ys,
                    vec![
                        Series::new("load", t, load, Style::Line(2)).colour((255, 127, 14)),
                        Series::new("motor T_e", t, torque, Style::Line(1)).colour((0, 0, 0)),
                    ],
                    3,
                ),
            );
            p.title = format!(
                "torque axis zoomed on its range over {w0:.2}..{w1:.2} s (the means of the summary)"
            );
            p.y_range = zoom;
            panels.push(p);
        }
        let fig = Figure {
            height: 1100,
            ..Figure::new(
                format!(
                    "Induction motor drive, supply {}: speed, phase currents, torque",
                    supply_name(self.supply)
                ),
                "time [s]",
                "",
            )
        };
        epicycle_plot::panels(path, &fig, &panels).map_err(|e| RunnerError::output(path, e))
    }
}

/// `v` and a vertical line per fault mark (`marks`: label and times, `ys`: bottom and top
/// of each), labelled at its top.
fn with_faults<'a>(
    marks: &'a [(String, [f64; 2])],
    ys: &'a [Vec<[f64; 2]>; 4],
    mut v: Vec<epicycle_plot::Series<'a>>,
    k: usize,
) -> Vec<epicycle_plot::Series<'a>> {
    use epicycle_plot::{Series, Style};
    for (m, y) in marks.iter().zip(&ys[k]) {
        v.push(
            Series::new(m.0.clone(), &m.1, y, Style::Line(2))
                .colour((148, 103, 189))
                .label_at_end(),
        );
    }
    v
}

/// The range of the finite values (`None`: none, or all equal).
fn range(v: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    (lo < hi).then_some((lo, hi))
}

crate::study::impl_study!(DriveStudy, DriveSummary);
