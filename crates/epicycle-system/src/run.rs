//! Running a scenario: building the drive train, its initial state, the fixed-step
//! integration with the switching events, divergence checks and the recorder.

use crate::SystemError;
use crate::record::{Channel, Decimator, channels};
use crate::scenario::{Initial, Scenario};
use crate::system::{DriveTrain, GEAR, Load, MOTOR_ANGLE, MOTOR_SPEED, RPM, Snapshot};
use epicycle_drive::DriveChain;
use epicycle_params::Config;
use epicycle_planetary::PlanetaryModel;
use epicycle_planetary::operating_point::operating_point;
use epicycle_planetary::state::{CARRIER, SUN, THETA, pos};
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
    /// Solver step used [s].
    pub step_s: f64,
    /// Integrator statistics.
    pub steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Scheduled events handled (PWM edges, controller samples, faults).
    pub events: u64,
    /// State events located (diode currents reaching zero).
    pub crossings: u64,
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
    let ratio = gear.set.ratio();
    let zs = gear.set.sun.teeth as f64;
    let zp = gear.set.planet.teeth as f64;
    let wc = 1.0 / ratio;
    let wp = wc - zs / zp * (1.0 - wc);
    let n = gear.planets as f64;
    let rc = gear.set.center_distance;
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
    let gear = PlanetaryModel::from_config(cfg)?;
    let supply = scenario.drive.unwrap_or(cfg.drive.supply);
    let j = reflected_inertia(cfg, &gear);
    let drive = DriveChain::from_config(cfg, supply, j, scenario.drive_faults())?;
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

/// The initial state of `train` for `scenario` (and the first discrete update at t = 0).
pub fn initial_state(train: &mut DriveTrain, scenario: &Scenario) -> Vec<f64> {
    let mut x = vec![0.0; train.len()];
    if scenario.initial == Initial::OperatingPoint {
        let ratio = train.gear.set.ratio();
        let w = scenario.speed.at(0.0) * RPM;
        let wc = w / ratio;
        let t_load = -train.load.torque_at(0.0, wc);
        let t_sun = t_load / ratio;
        let op = operating_point(&train.gear, w, t_sun);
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
    x
}

/// Names of the channels recorded by `scenario` (all when its list is empty), with their
/// indices in a full row.
pub fn selected_channels(scenario: &Scenario, planets: usize) -> (Vec<Channel>, Vec<usize>) {
    let all = channels(planets);
    if scenario.output.channels.is_empty() {
        let idx = (0..all.len()).collect();
        return (all, idx);
    }
    let mut chosen = Vec::new();
    let mut idx = Vec::new();
    for name in &scenario.output.channels {
        if let Some(i) = all.iter().position(|c| &c.name == name) {
            chosen.push(all[i].clone());
            idx.push(i);
        }
    }
    (chosen, idx)
}

/// Fill a full recorder row from a snapshot.
fn fill_row(train: &DriveTrain, x: &[f64], s: &Snapshot, t: f64, row: &mut Vec<f64>) {
    let sp = train.speeds(x);
    let d = &s.drive;
    let g = &s.gear;
    row.clear();
    row.extend_from_slice(&[
        train.speed_ref.at(t),
        sp[0] / RPM,
        sp[1] / RPM,
        sp[2] / RPM,
        sp[3] / RPM,
        d.i_abc[0],
        d.i_abc[1],
        d.i_abc[2],
        d.i_sd,
        d.i_sq,
        d.psi_r,
        d.torque,
        d.v_ab,
        d.f_supply,
        s.shaft_motor_sun,
        s.shaft_carrier_load,
        s.load_torque,
        g.ring_acceleration.0,
        g.ring_acceleration.1,
        g.sun_displacement.0,
        g.sun_displacement.1,
        g.bearing.fx,
        g.bearing.fy,
        g.bearing.kx,
        g.bearing.ky,
    ]);
    for n in 0..train.gear.planets {
        row.extend_from_slice(&[
            g.sun_mesh_force[n],
            g.ring_mesh_force[n],
            g.sun_mesh_stiffness[n],
            g.ring_mesh_stiffness[n],
        ]);
    }
}

/// Simulate `scenario` with the parameters `cfg`. `progress` is called now and then with
/// the simulated time; returning false stops the run (`SystemError::Interrupted`).
pub fn simulate(
    cfg: &Config,
    scenario: &Scenario,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Recording, SystemError> {
    let mut train = build(cfg, scenario)?;
    let mut x = initial_state(&mut train, scenario);
    let (h, per_sample) = scenario.step_plan();
    let (chosen, idx) = selected_channels(scenario, train.gear.planets);
    let mut dec = Decimator::new(per_sample, chosen.len());
    let half = dec.delay();
    // Start feeding the filter early enough to centre it on the first output.
    let i_from = ((scenario.output.from_s / h).round() as usize).div_ceil(per_sample) * per_sample;
    let lead = half.div_ceil(per_sample) * per_sample;
    let i_start = i_from.saturating_sub(lead);
    let skip = (i_from - i_start) / per_sample;
    let total = (scenario.duration_s / h).round() as usize;

    let mut rk = Rk4::new(train.dim(), DriveChain::N_GUARDS, h);
    let mut snap = Snapshot::default();
    let mut scratch = vec![0.0; train.gear.state_len()];
    let mut full = Vec::new();
    let mut row = Vec::new();
    let mut out = Vec::new();
    let e0 = train.kinetic_energy(&x).max(1.0);
    let report_every = (total / 200).max(1);
    let mut t = 0.0;
    for i in 0..=total {
        if i >= i_start {
            train.snapshot(t, &x, &mut snap, &mut scratch);
            fill_row(&train, &x, &snap, t, &mut full);
            row.clear();
            row.extend(idx.iter().map(|&k| full[k]));
            dec.push(&row, &mut out);
        }
        if i == total {
            break;
        }
        let target = (i + 1) as f64 * h;
        t = rk.advance(&mut train, t, &mut x, target);
        if i % report_every == 0 {
            if !x.iter().all(|v| v.is_finite()) {
                return Err(SystemError::Diverged {
                    time: t,
                    reason: "the state is no longer finite".into(),
                    suggestion: suggestion(h),
                });
            }
            let e = train.kinetic_energy(&x);
            if e > 1e4 * e0 + 1e6 {
                return Err(SystemError::Diverged {
                    time: t,
                    reason: format!("the kinetic energy grew from {e0:.3e} J to {e:.3e} J"),
                    suggestion: suggestion(h),
                });
            }
            if !progress(t) {
                return Err(SystemError::Interrupted { time: t });
            }
        }
    }
    dec.finish(&mut out);
    let nch = chosen.len();
    let rows = out.len() / nch.max(1);
    let mut data = vec![Vec::with_capacity(rows.saturating_sub(skip)); nch];
    for r in skip.min(rows)..rows {
        for (c, col) in data.iter_mut().enumerate() {
            col.push(out[r * nch + c]);
        }
    }
    let sample_rate_hz = 1.0 / (h * per_sample as f64);
    Ok(Recording {
        channels: chosen,
        sample_rate_hz,
        start_s: i_from as f64 * h,
        data,
        step_s: h,
        steps: rk.stats.steps,
        rhs_evals: rk.stats.rhs_evals,
        events: rk.stats.events,
        crossings: rk.stats.crossings,
    })
}

fn suggestion(h: f64) -> String {
    format!(
        "the solver step {h:e} s may be too long for the stiffest mode: halve `solver.step_s`, or check the parameters (a very stiff support or a tiny mass)"
    )
}
