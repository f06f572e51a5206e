//! Running a scenario: building the drive train, its initial state, the fixed-step
//! integration with the switching events, divergence checks and the recorder.

use crate::SystemError;
use crate::acquisition::{Acquired, Group};
use crate::analog::{Analog, Stages};
use crate::channels::{Channel, channels, sensor_channels};
use crate::multirate::Multirate;
use crate::record::Decimator;
use crate::scenario::{Initial, Scenario, Scheme};
use crate::sensors::Sensors;
use crate::system::{DriveTrain, GEAR, Load, MOTOR_ANGLE, MOTOR_SPEED, RPM, Snapshot};
use epicycle_drive::DriveChain;
use epicycle_params::{Config, Sensor, SensorKind};
use epicycle_planetary::{
    CARRIER, PlanetaryError, PlanetaryModel, RING, SUN, THETA, operating_point, pos,
};
use epicycle_solver::{Hybrid, Rk4};
use serde::Serialize;

/// Recorded signals of a run, one vector per channel, uniformly sampled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Recording {
    /// The channels, in column order.
    pub channels: Vec<Channel>,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
    /// Time of the first sample [s].
    pub start_s: f64,
    /// Samples, `data[channel][i]`.
    pub data: Vec<Vec<f64>>,
    /// The sensors of acquisition groups, each group at its own rate (empty: none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub groups: Vec<Group>,
    /// Each planet's angle in the fixed frame at the first recorded sample, psi_n +
    /// theta_c, counter-clockwise from X [deg] in [0, 360), planet 1 first: where the
    /// planets stand against a fixed sensor when the record starts.
    pub planet_angles_at_start_deg: Vec<f64>,
    /// What the acquisition did to the sensors with noise or an ADC (empty: none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub acquisition: Vec<Acquired>,
    /// Solver step used [s].
    pub step_s: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// RK4 steps of the mechanics (monolithic: of the whole chain).
    pub steps: u64,
    /// Evaluations of the gearbox right-hand side, the recorder's excluded (monolithic:
    /// of the whole chain).
    pub rhs_evals: u64,
    /// RK4 steps of the electrical states, split at the switching instants (monolithic:
    /// the same as `steps`).
    pub electrical_steps: u64,
    /// Scheduled events handled (PWM edges, controller samples, faults).
    pub events: u64,
    /// Wall time of the model construction (mesh stiffness by the energy method, the
    /// operating point) [s].
    pub setup_wall_s: f64,
    /// Wall time of the integration and recording after it [s].
    pub integration_wall_s: f64,
    /// State events located (diode currents reaching zero).
    pub crossings: u64,
    /// Largest generalised force left in the gearbox at the operating-point start [N or
    /// N m] (`None` for a start from rest): how static the start is.
    pub start_residual: Option<f64>,
}

impl Recording {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A channel by name.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.data[i].as_slice())
    }

    /// The time axis [s].
    pub fn time(&self) -> Vec<f64> {
        (0..self.len())
            .map(|i| self.start_s + i as f64 / self.sample_rate_hz)
            .collect()
    }
}

/// Total inertia seen by the motor shaft, for the speed-loop tuning [kg m^2].
pub fn reflected_inertia(cfg: &Config, gear: &PlanetaryModel) -> f64 {
    // Carrier and planet speeds per unit sun speed.
    let wc = gear.set().carrier_speed(1.0);
    let wp = gear.set().planet_speed(1.0);
    let n = gear.planets() as f64;
    let rc = gear.set().center_distance;
    cfg.motor.rotor_inertia_kg_m2
        + cfg.gear.sun.inertia_kg_m2
        + (cfg.carrier.inertia_kg_m2
            + cfg.load.inertia_kg_m2
            + n * cfg.gear.planet.mass_kg * rc * rc)
            * wc
            * wc
        + n * cfg.gear.planet.inertia_kg_m2 * wp * wp
}

/// Build the drive train of `cfg` for `scenario`.
pub fn build(cfg: &Config, scenario: &Scenario) -> Result<DriveTrain, SystemError> {
    // Every rule once; the models are built from the checked parts.
    let cfg = cfg.clone().checked().map_err(|errors| {
        PlanetaryError::Invalid(
            errors
                .into_iter()
                .next()
                .expect("a failed check names a rule"),
        )
    })?;
    let gear = PlanetaryModel::from_config(&cfg)?;
    let supply = scenario.drive.unwrap_or(cfg.drive.supply);
    let j = reflected_inertia(&cfg, &gear);
    let drive = DriveChain::new(&cfg.motor, &cfg.drive, supply, j, scenario.drive_faults())?;
    Ok(DriveTrain {
        drive,
        gear,
        motor_inertia: cfg.motor.rotor_inertia_kg_m2,
        motor_friction: cfg.motor.viscous_friction_n_m_s,
        motor_shaft: (
            cfg.shafts.motor_sun.stiffness_n_m_per_rad,
            cfg.shafts.motor_sun.damping_n_m_s_per_rad,
        ),
        load_shaft: (
            cfg.shafts.carrier_load.stiffness_n_m_per_rad,
            cfg.shafts.carrier_load.damping_n_m_s_per_rad,
        ),
        load_inertia: cfg.load.inertia_kg_m2,
        load: Load::from_spec(&scenario.load),
        speed_ref: scenario.speed.clone(),
    })
}

/// RK4's stability limit on the imaginary axis: a mode of angular frequency omega grows
/// without bound for omega h above 2 sqrt(2).
const RK4_STABLE_OMEGA_H: f64 = 2.0 * std::f64::consts::SQRT_2;

/// Refuse a step `h` [s] on which RK4 is unstable for the gearbox's fastest mode (of the
/// linearised model, mesh stiffness at its mean). Such a step need not diverge: the
/// growing mode is held by the loss of tooth contact, and the run ends with a vibration
/// several times the converged one (steady-1200 without sensors, 3e-5 s: ring RMS 1.85
/// against 0.267 m/s^2), a plausible-looking wrong answer.
pub fn check_step(train: &DriveTrain, h: f64) -> Result<(), SystemError> {
    let (w2, shapes, mass) = epicycle_planetary::normal_modes(&train.gear);
    let Some((last, &w2_max)) = w2.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)) else {
        return Ok(());
    };
    let omega = w2_max.sqrt();
    if omega * h <= RK4_STABLE_OMEGA_H {
        return Ok(());
    }
    // The coordinate holding most of the mode's kinetic energy names the part.
    let j = (0..shapes.nrows())
        .max_by(|&a, &b| {
            let e = |k: usize| shapes[(k, last)].powi(2) * mass[(k, k)];
            e(a).total_cmp(&e(b))
        })
        .unwrap_or(0);
    let (part, params) = state_parameters(train, GEAR + j);
    let f = omega / std::f64::consts::TAU;
    let longest = RK4_STABLE_OMEGA_H / omega;
    Err(SystemError::Step(epicycle_params::FieldError::new(
        "solver.step_s",
        format!(
            "a step of {h:e} s is too long for the gearbox's fastest mode ({f:.0} Hz, mostly \
             {part}): RK4 is unstable for 2 pi f h above 2 sqrt(2), so above {longest:.3e} s"
        ),
        format!(
            "give solver.step_s at most {longest:.3e} s (the paper's solver uses 1e-5 s), or check the parameters of that part ({}; a very stiff support or a tiny mass makes a fast mode)",
            params.join(", ")
        ),
    )))
}

/// The initial state of `train` for `scenario` (and the first discrete update at t = 0),
/// with the residual of the operating-point search when the scenario starts from one.
pub fn initial_state(train: &mut DriveTrain, scenario: &Scenario) -> (Vec<f64>, Option<f64>) {
    let mut x = vec![0.0; train.len()];
    let mut residual = None;
    if scenario.initial == Initial::OperatingPoint {
        let ratio = train.gear.set().ratio();
        let w = scenario.speed.at(0.0) * RPM;
        let wc = w / ratio;
        let t_load = -train.load.torque_at(0.0, wc);
        let t_sun = t_load / ratio;
        let op = operating_point(&train.gear, w, t_sun);
        residual = Some(op.residual);
        let n = train.gear.state_len();
        x[GEAR..GEAR + n].copy_from_slice(&op.state);
        let dof = train.gear.dof();
        let (ks, _) = train.motor_shaft;
        let (kl, _) = train.load_shaft;
        x[MOTOR_ANGLE] = x[GEAR + pos(SUN, THETA)] + t_sun / ks;
        x[MOTOR_SPEED] = w;
        let l = train.load_angle();
        x[l] = x[GEAR + pos(CARRIER, THETA)] - t_load / kl;
        x[l + 1] = x[GEAR + dof + pos(CARRIER, THETA)];
        let te = t_sun + train.motor_friction * w;
        train.drive.preset_operating_point(&mut x[..4], w, te);
    }
    train.on_event(0.0, &mut x);
    (x, residual)
}

/// The sensors `scenario` records of the parameters' `sensors`: all of them when its
/// channel list is empty, else those the list names (in the file's order).
pub fn recorded_sensors(scenario: &Scenario, sensors: &[Sensor]) -> Vec<Sensor> {
    let list = &scenario.output.channels;
    sensors
        .iter()
        .filter(|s| list.is_empty() || list.contains(&s.name))
        .cloned()
        .collect()
}

/// The channels recorded by `scenario` with a gear set of `planets` planets and the
/// recorded sensors `sensors` ([`recorded_sensors`]): the whole table then the sensors
/// when its list is empty, else the list's channels in its order (a name that is neither
/// a channel of the table for these planets nor one of `sensors` is skipped:
/// [`unknown_channels`] names them).
pub fn selected_channels(scenario: &Scenario, planets: usize, sensors: &[Sensor]) -> Vec<Channel> {
    let of_sensors = sensor_channels(sensors);
    if scenario.output.channels.is_empty() {
        let mut all = channels(planets);
        all.extend(of_sensors);
        return all;
    }
    scenario
        .output
        .channels
        .iter()
        .filter_map(|name| {
            Channel::named(name, planets)
                .or_else(|| of_sensors.iter().find(|c| &c.name == name).cloned())
        })
        .collect()
}

/// The names in `scenario`'s channel list that the parameters `config` do not record:
/// not a channel of the table (for any planet count: one past the gear set's is skipped),
/// nor one of its sensors (index in the list, name).
pub fn unknown_channels(scenario: &Scenario, config: &Config) -> Vec<(usize, String)> {
    scenario
        .output
        .channels
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            !crate::channels::is_known_channel(n) && !config.sensors.iter().any(|s| &s.name == *n)
        })
        .map(|(i, n)| (i, n.clone()))
        .collect()
}

/// The first sensor of `cfg` whose name is a model channel's or the time column's: its
/// channel would stand beside one of the same name in every signal file.
pub fn sensor_name_clash(cfg: &Config) -> Option<epicycle_params::FieldError> {
    cfg.sensors.iter().enumerate().find_map(|(i, s)| {
        let clash = s.name == "time_s" || crate::channels::is_known_channel(&s.name);
        clash.then(|| {
            epicycle_params::FieldError::new(
                format!("sensors.{i}.name"),
                format!(
                    "`{}` is the name of a channel of the model (or of the time column): a sensor's channel needs a name of its own",
                    s.name
                ),
                "rename the sensor, e.g. with a prefix of its kind (`acc_`, `cur_`, `enc_`)",
            )
        })
    })
}

/// The error for the unknown channel `name` at `output.channels.{index}`, with the
/// recorder's channel or `cfg`'s sensor of the nearest name.
pub(crate) fn unknown_channel(index: usize, name: String, cfg: &Config) -> SystemError {
    let channels = crate::channels::channels(cfg.planets.count as usize);
    let names = channels
        .iter()
        .map(|c| c.name.as_str())
        .chain(cfg.sensors.iter().map(|s| s.name.as_str()));
    let nearest = crate::channels::closest(&name, names).map(str::to_string);
    SystemError::UnknownChannel {
        index,
        name,
        sensors: sensor_list(cfg),
        nearest,
    }
}

/// Refuse what a run of `scenario` on `config` could not record: a sensor named as a
/// model channel (`SystemError::Sensor`), a listed channel that is neither a channel nor
/// a sensor (`SystemError::UnknownChannel`, the first of them).
pub fn check_channels(scenario: &Scenario, config: &Config) -> Result<(), SystemError> {
    if let Some(e) = sensor_name_clash(config) {
        return Err(SystemError::Sensor(e));
    }
    if let Some((index, name)) = unknown_channels(scenario, config).into_iter().next() {
        return Err(unknown_channel(index, name, config));
    }
    Ok(())
}

/// The names of `cfg`'s sensors, for messages ("none" without).
pub fn sensor_list(cfg: &Config) -> String {
    if cfg.sensors.is_empty() {
        return "none".into();
    }
    let names: Vec<&str> = cfg.sensors.iter().map(|s| s.name.as_str()).collect();
    names.join(", ")
}

/// Simulate `scenario` with the parameters `cfg`. `progress` is called now and then with
/// the simulated time; returning false stops the run (`SystemError::Interrupted`).
pub fn simulate(
    cfg: &Config,
    scenario: &Scenario,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Recording, SystemError> {
    let t0 = std::time::Instant::now();
    if let Some(e) = sensor_name_clash(cfg) {
        return Err(SystemError::Sensor(e));
    }
    if let Some((index, name)) = unknown_channels(scenario, cfg).into_iter().next() {
        return Err(unknown_channel(index, name, cfg));
    }
    // Only the sensors the scenario records are built and sampled.
    let recorded;
    let cfg = if scenario.output.channels.is_empty() {
        cfg
    } else {
        recorded = Config {
            sensors: recorded_sensors(scenario, &cfg.sensors),
            ..cfg.clone()
        };
        &recorded
    };
    let mut train = build(cfg, scenario)?;
    let (h, per_sample) = scenario.step_plan();
    check_step(&train, h)?;
    let (mut x, start_residual) = initial_state(&mut train, scenario);
    let setup_wall_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let planets = train.gear.planets();
    // The sensors' channels follow the table's, or come where the list puts them (none
    // recorded: nothing computed).
    let chosen = selected_channels(scenario, planets, &cfg.sensors);
    let mut sensors = Sensors::new(cfg, &train.gear, h)?;
    // The acquisition groups' rates, checked before the run rather than after it.
    crate::acquisition::group_factors(cfg, 1.0 / (h * per_sample as f64))?;
    let all_channels = scenario.output.channels.is_empty();
    let mut dec = Decimator::new(per_sample, chosen.len());
    // An encoder's held reading is sampled at the output instants, not filtered.
    // A quantity that cannot be negative is decimated with a kernel of positive taps.
    for (j, c) in chosen.iter().enumerate() {
        if c.sensor()
            .is_some_and(|k| cfg.sensors[k].kind == SensorKind::Encoder)
        {
            dec.set_direct(j);
        }
        if c.decimation() == crate::channels::Decimation::NonNegative {
            dec.set_non_negative(j);
        }
    }
    let half = dec.delay();
    // Start feeding the filter early enough to centre it on the first output.
    let i_from = ((scenario.output.from_s / h).round() as usize).div_ceil(per_sample) * per_sample;
    let lead = half.div_ceil(per_sample) * per_sample;
    let i_start = i_from.saturating_sub(lead);
    let skip = (i_from - i_start) / per_sample;
    let total = (scenario.duration_s / h).round() as usize;
    // The filter of the last outputs reaches `half` samples past the last grid point: the
    // run goes on for them (speed reference, load and faults as at the end), so those
    // outputs are filtered like every other instead of from a repeated last row, and the
    // outputs centred past `total` are dropped. Without this the last 15 samples at
    // 12.8 kHz were off, the last by half of the unfiltered instantaneous value (torque
    // 0.067 N m, 3.7 times its ripple's standard deviation, in steady-1200).
    let end = total + lead;
    let keep = skip + (total - i_from.min(total)) / per_sample + 1;

    let mut stepper = match scenario.solver.scheme {
        Scheme::Monolithic => {
            Stepper::Monolithic(Box::new(Rk4::new(train.dim(), DriveChain::N_GUARDS, h)))
        }
        Scheme::Multirate => Stepper::Multirate(Box::new(Multirate::new(&train, h))),
    };
    // The analog anti-alias filter on the drive's signals, from t = 0, settled on their
    // initial values (none at the full solver rate: those samples are unfiltered).
    let mut analog = (!scenario.output.full_rate).then(|| {
        let mut a = Analog::for_output_rate(scenario.output.sample_rate_hz);
        let te = train.drive.motor.torque(&x[..4]);
        a.settle(&train.drive.analog_inputs(0.0, &x[..4], x[MOTOR_SPEED], te));
        (a, Stages::default())
    });
    let mut snap = Snapshot::default();
    // The carrier's angle at the first recorded sample (grid point i_from), and the
    // planets' angles on the carrier.
    let mut carrier_at_start = 0.0;
    let psi: Vec<f64> = train
        .gear
        .planet_geometry()
        .iter()
        .map(|p| p.angle)
        .collect();
    let mut scratch = vec![0.0; train.gear.state_len()];
    let mut row = Vec::with_capacity(chosen.len());
    // The decimated rows go straight into the channel columns (no second copy of the
    // signals); the first `skip` outputs only centre the filter and are dropped.
    let nch = chosen.len();
    // Room for the samples expected, up to a cap: past it the columns grow with what is
    // recorded, so a run that ends early (or an absurd duration) reserves nothing it does
    // not fill.
    let expected = (total + 1).saturating_sub(i_from) / per_sample + 1;
    let mut data: Vec<Vec<f64>> = (0..nch)
        .map(|_| Vec::with_capacity(expected.min(PREALLOCATED_SAMPLES)))
        .collect();
    let mut emitted = 0usize;
    let mut sink = |r: &[f64]| {
        if emitted >= skip && emitted < keep {
            for (col, v) in data.iter_mut().zip(r) {
                col.push(*v);
            }
        }
        emitted += 1;
    };
    let e0 = train.kinetic_energy(&x).max(1.0);
    // Progress and divergence checks: 200 per run, and at least every 2048 steps (a few
    // milliseconds of wall time) so that a stop request ends a long run at once.
    let report_every = (total / 200).clamp(1, 2048);
    let mut t = 0.0;
    for i in 0..=end {
        let record = i >= i_start;
        let target = (i + 1) as f64 * h;
        // The sample at grid point i, then the step to i + 1 (the multirate step takes the
        // sample from its first stage).
        match &mut stepper {
            _ if i == end => {
                if record {
                    train.snapshot(t, &x, &mut snap, &mut scratch);
                    if let Some((a, _)) = &analog {
                        a.apply(&mut snap.drive);
                    }
                }
            }
            Stepper::Multirate(m) => {
                let reached = m.step(
                    &mut train,
                    t,
                    target - t,
                    &mut x,
                    record.then_some(&mut snap),
                    analog.as_mut().map(|(a, s)| (a, &*s)),
                );
                t = if reached > t { target } else { t };
            }
            Stepper::Monolithic(rk) => {
                if record {
                    train.snapshot(t, &x, &mut snap, &mut scratch);
                    if let Some((a, _)) = &analog {
                        a.apply(&mut snap.drive);
                    }
                }
                t = match &mut analog {
                    None => rk.advance(&mut train, t, &mut x, target),
                    Some((a, stages)) => {
                        let mut sys = Filtered {
                            train: &mut train,
                            stages,
                        };
                        let mut ta = t;
                        rk.advance_observed(&mut sys, t, &mut x, target, |sys, tb, _| {
                            a.advance(tb - ta, sys.stages);
                            ta = tb;
                        })
                    }
                };
            }
        }
        if record {
            if i == i_from {
                carrier_at_start = snap.carrier_angle;
            }
            if !sensors.is_empty() {
                sensors.sample(&mut snap);
            }
            if all_channels {
                crate::channels::read_all(&snap, planets, &mut row);
                row.extend_from_slice(&snap.sensors);
            } else {
                row.clear();
                row.extend(chosen.iter().map(|c| c.read(&snap)));
            }
            dec.push(&row, &mut sink);
        }
        if i == end {
            break;
        }
        if i % report_every == 0 {
            if let Some(k) = x.iter().position(|v| !v.is_finite()) {
                let (what, params) = state_parameters(&train, k);
                return Err(SystemError::Diverged {
                    time: t,
                    reason: format!("the state is no longer finite, first {what}"),
                    suggestion: suggestion(h, &params),
                });
            }
            let e = train.kinetic_energy(&x);
            if e > 1e4 * e0 + 1e6 {
                let k = fastest_growing(&train, &x);
                let (what, params) = state_parameters(&train, k);
                return Err(SystemError::Diverged {
                    time: t,
                    reason: format!(
                        "the kinetic energy grew from {e0:.3e} J to {e:.3e} J, most of all in {what}"
                    ),
                    suggestion: suggestion(h, &params),
                });
            }
            if !progress(t) {
                return Err(SystemError::Interrupted { time: t });
            }
        }
    }
    dec.finish(&mut sink);
    let sample_rate_hz = 1.0 / (h * per_sample as f64);
    let (stats, electrical) = match &stepper {
        Stepper::Monolithic(rk) => (rk.stats, rk.stats),
        Stepper::Multirate(m) => (m.mechanical, m.electrical()),
    };
    let mut rec = Recording {
        channels: chosen,
        sample_rate_hz,
        start_s: i_from as f64 * h,
        data,
        groups: Vec::new(),
        planet_angles_at_start_deg: psi
            .iter()
            .map(|p| (p + carrier_at_start).to_degrees().rem_euclid(360.0))
            .collect(),
        acquisition: Vec::new(),
        step_s: h,
        scheme: scenario.solver.scheme,
        steps: stats.steps,
        rhs_evals: stats.rhs_evals,
        electrical_steps: electrical.steps,
        events: electrical.events,
        crossings: electrical.crossings,
        start_residual,
        setup_wall_s,
        integration_wall_s: t0.elapsed().as_secs_f64(),
    };
    (rec.groups, rec.acquisition) = crate::acquisition::acquire(
        cfg,
        scenario.noise_seed.unwrap_or(scenario.seed),
        crate::acquisition::Record {
            channels: &mut rec.channels,
            data: &mut rec.data,
            sample_rate_hz: rec.sample_rate_hz,
            start_s: rec.start_s,
        },
    )?;
    Ok(rec)
}

/// Samples per channel reserved before a run (about 2.6 s at 12.8 kHz; 1 MiB a channel).
const PREALLOCATED_SAMPLES: usize = 1 << 17;

/// Bytes of the recording `scenario` makes with the parameters `config` (its planets and
/// sensors): samples times channels times 8 (what a run holds in memory at its end, before
/// any file is written).
pub fn recording_bytes(scenario: &Scenario, config: &Config) -> f64 {
    let (h, per_sample) = scenario.step_plan();
    let samples =
        ((scenario.duration_s - scenario.output.from_s) / (h * per_sample as f64)).max(0.0) + 1.0;
    let sensors = recorded_sensors(scenario, &config.sensors);
    let channels = selected_channels(scenario, config.planets.count as usize, &sensors).len();
    samples * channels as f64 * 8.0
}

/// The whole drive train (the monolithic scheme) with the drive's signals taken at every
/// stage for the recorder's analog filter.
struct Filtered<'a> {
    train: &'a mut DriveTrain,
    stages: &'a Stages,
}

impl Hybrid for Filtered<'_> {
    fn dim(&self) -> usize {
        self.train.dim()
    }

    #[inline]
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.train.rhs(t, x, dx);
        let d = &self.train.drive;
        let w = x[MOTOR_SPEED];
        let te = d.motor.torque(&x[..4]);
        self.stages.record(d.analog_inputs(t, &x[..4], w, te));
    }

    fn next_event(&self, t: f64) -> f64 {
        self.train.next_event(t)
    }

    fn on_event(&mut self, t: f64, x: &mut [f64]) {
        self.train.on_event(t, x);
    }

    fn guards(&self, t: f64, x: &[f64], g: &mut [f64]) -> usize {
        self.train.guards(t, x, g)
    }

    fn on_guard(&mut self, t: f64, x: &mut [f64], i: usize) {
        self.train.on_guard(t, x, i);
    }
}

/// The integrator of a run.
enum Stepper {
    Monolithic(Box<Rk4>),
    Multirate(Box<Multirate>),
}

fn suggestion(h: f64, params: &[String]) -> String {
    format!(
        "the solver step {h:e} s may be too long for the stiffest mode: halve `solver.step_s`, or check the parameters of that part ({}; a very stiff support or shaft, or a tiny mass or inertia, makes a fast mode)",
        params.join(", ")
    )
}

/// The velocity component with the largest kinetic energy (where a diverging run puts
/// its energy first).
fn fastest_growing(train: &DriveTrain, x: &[f64]) -> usize {
    let gear = &train.gear;
    let dof = gear.dof();
    let mut best = (
        MOTOR_SPEED,
        0.5 * train.motor_inertia * x[MOTOR_SPEED].powi(2),
    );
    for k in 0..dof {
        let (b, c) = (k / 3, k % 3);
        let m = if c == THETA {
            gear.inertia()[b]
        } else {
            gear.mass()[b]
        };
        let e = 0.5 * m * x[GEAR + dof + k].powi(2);
        if e > best.1 {
            best = (GEAR + dof + k, e);
        }
    }
    let l = train.load_angle() + 1;
    if 0.5 * train.load_inertia * x[l].powi(2) > best.1 {
        best.0 = l;
    }
    best.0
}

/// What state component `k` of the drive train is, and the parameters that set its
/// fastest dynamics.
fn state_parameters(train: &DriveTrain, k: usize) -> (String, Vec<String>) {
    let p = |v: &[&str]| v.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>();
    let dof = train.gear.dof();
    if k < MOTOR_ANGLE {
        return (
            "the motor's electrical states".into(),
            p(&[
                "motor.stator_leakage_mh",
                "motor.rotor_leakage_mh",
                "drive.tuning.current_bandwidth_hz",
                "drive.pwm_frequency_hz",
            ]),
        );
    }
    if k < GEAR {
        return (
            "the motor shaft".into(),
            p(&[
                "motor.rotor_inertia_kg_m2",
                "shafts.motor_sun.stiffness_n_m_per_rad",
            ]),
        );
    }
    if k >= train.load_angle() {
        return (
            "the load".into(),
            p(&[
                "load.inertia_kg_m2",
                "shafts.carrier_load.stiffness_n_m_per_rad",
            ]),
        );
    }
    let j = (k - GEAR) % dof;
    let (b, c) = (j / 3, j % 3);
    let (body, table, support) = match b {
        CARRIER => ("the carrier".to_string(), "carrier", "supports.carrier"),
        RING => ("the ring".to_string(), "gear.ring", "supports.ring"),
        SUN => ("the sun".to_string(), "gear.sun", "supports.sun"),
        n => (
            format!("planet {}", n - 2),
            "gear.planet",
            "supports.planet",
        ),
    };
    let coordinate = ["x translation", "y translation", "rotation"][c];
    let mut params = if c == THETA {
        vec![
            format!("{table}.inertia_kg_m2"),
            format!("{support}.ku_n_per_m"),
        ]
    } else {
        vec![
            format!("{table}.mass_kg"),
            format!("{support}.kx_n_per_m"),
            format!("{support}.ky_n_per_m"),
        ]
    };
    if b >= 3 || b == SUN || b == RING {
        params.push("mesh stiffness (gear.youngs_modulus_pa, gear.*.face_width_mm)".into());
    }
    if b == SUN && c != THETA {
        params.push("sun_bearing.contact_stiffness_n_per_m1_5".into());
    }
    (
        format!("{body}'s {coordinate}"),
        params
            .iter()
            .map(|s| {
                if s.contains(' ') {
                    s.clone()
                } else {
                    format!("`{s}`")
                }
            })
            .collect(),
    )
}
