//! A mechanical test driver: the gearbox alone, with a prescribed input speed or torque on
//! the sun and a load torque on the carrier, integrated by fixed-step RK4.
//!
//! A prescribed speed is applied through a stiff torsional spring-damper between the sun
//! and a reference angle that turns at the given speed (an ideal speed source behind a
//! shaft), so that the sun keeps its dynamic degree of freedom. The integration is the
//! project's fixed-step RK4 (`epicycle-solver`), or its exponential variant with the fast
//! modes propagated exactly ([`crate::fast_modes`]).

use crate::fast_modes::{FastModes, ModalWork, Stage};
use crate::model::{Outputs, PlanetaryModel, Ports};
use crate::state::{CARRIER, SUN, THETA};
use epicycle_solver::{Hybrid, Rk4, rk4_stage, rk4_update};

/// The fixed-step integrator of a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Integrator {
    /// The classical RK4.
    #[default]
    Rk4,
    /// RK4 with the modes of omega h >= [`crate::fast_modes::FAST_OMEGA_H`] propagated
    /// exactly (exponential RK4).
    Exponential,
}

/// What drives the sun.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Input {
    /// Sun speed [rad/s], through a shaft of the given stiffness [N m/rad] and damping
    /// [N m s/rad].
    Speed {
        /// Speed of the reference [rad/s].
        speed: f64,
        /// Shaft stiffness [N m/rad].
        stiffness: f64,
        /// Shaft damping [N m s/rad].
        damping: f64,
    },
    /// A constant torque on the sun [N m].
    Torque(f64),
}

/// A run of the driver.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Input.
    pub input: Input,
    /// Torque on the carrier [N m] (a load is negative).
    pub carrier_torque: f64,
    /// Duration [s].
    pub duration: f64,
    /// Step [s].
    pub step: f64,
    /// Record every `every` steps.
    pub every: usize,
    /// The integrator.
    pub integrator: Integrator,
}

/// Recorded signals.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Time [s].
    pub time: Vec<f64>,
    /// Sun speed [rad/s].
    pub sun_speed: Vec<f64>,
    /// Carrier speed [rad/s].
    pub carrier_speed: Vec<f64>,
    /// Ring acceleration along the fixed Y axis [m/s^2].
    pub ring_accel_y: Vec<f64>,
    /// Ring acceleration along the carrier-frame y axis [m/s^2].
    pub ring_accel_carrier_y: Vec<f64>,
    /// Sun-planet mesh force of each planet [N], one vector per planet.
    pub sun_mesh_force: Vec<Vec<f64>>,
    /// Ring-planet mesh force of each planet [N].
    pub ring_mesh_force: Vec<Vec<f64>>,
    /// Total energy (kinetic + potential) [J].
    pub energy: Vec<f64>,
}

fn ports(model: &PlanetaryModel, x: &[f64], t: f64, run: &Run) -> Ports {
    let dof = model.dof();
    let sun_torque = match run.input {
        Input::Torque(tq) => tq,
        Input::Speed {
            speed,
            stiffness,
            damping,
        } => {
            stiffness * (speed * t - x[3 * SUN + THETA])
                + damping * (speed - x[dof + 3 * SUN + THETA])
        }
    };
    Ports {
        sun_torque,
        carrier_torque: run.carrier_torque,
    }
}

/// The gearbox with its input and load as a system for the integrator.
struct Driven<'a> {
    model: &'a PlanetaryModel,
    run: &'a Run,
}

impl Hybrid for Driven<'_> {
    fn dim(&self) -> usize {
        self.model.state_len()
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.model
            .rhs(x, ports(self.model, x, t, self.run), dx, None);
    }

    fn next_event(&self, _t: f64) -> f64 {
        f64::INFINITY
    }

    fn on_event(&mut self, _t: f64, _x: &mut [f64]) {}
}

/// One exponential RK4 step of the driven gearbox; buffers preallocated.
struct ExponentialStep {
    fast: FastModes,
    work: ModalWork,
    k: [Vec<f64>; 4],
    y: Vec<f64>,
}

impl ExponentialStep {
    fn new(model: &PlanetaryModel, h: f64) -> Self {
        let fast = FastModes::new(model, h);
        let len = model.state_len();
        Self {
            work: fast.work(),
            fast,
            k: std::array::from_fn(|_| vec![0.0; len]),
            y: vec![0.0; len],
        }
    }

    fn step(&mut self, model: &PlanetaryModel, run: &Run, t: f64, x: &mut [f64]) {
        let (h, dof) = (self.fast.step(), model.dof());
        let Self { fast, work, k, y } = self;
        let rhs =
            |t: f64, y: &[f64], dy: &mut [f64]| model.rhs(y, ports(model, y, t, run), dy, None);
        fast.start(work, &x[..dof], &x[dof..]);
        rhs(t, x, &mut k[0]);
        fast.forcing(work, Stage::U, &k[0][dof..]);
        for (i, (stage, c, ts)) in [
            (Stage::A, 0.5 * h, t + 0.5 * h),
            (Stage::B, 0.5 * h, t + 0.5 * h),
            (Stage::C, h, t + h),
        ]
        .into_iter()
        .enumerate()
        {
            rk4_stage(y, x, &k[i], c);
            let (q, v) = y.split_at_mut(dof);
            fast.stage(work, stage, q, v);
            rhs(ts, y, &mut k[i + 1]);
            fast.forcing(work, stage, &k[i + 1][dof..]);
        }
        rk4_update(x, [&k[0], &k[1], &k[2], &k[3]], h);
        let (q, v) = x.split_at_mut(dof);
        fast.update(work, q, v);
    }
}

/// Integrate from `x0` and record.
pub fn simulate(model: &PlanetaryModel, x0: &[f64], run: &Run) -> Record {
    let len = model.state_len();
    let dof = model.dof();
    let n = model.planets();
    let mut x = x0.to_vec();
    let mut k1 = vec![0.0; len];
    let mut out = Outputs::new(n);
    let mut rec = Record {
        sun_mesh_force: vec![Vec::new(); n],
        ring_mesh_force: vec![Vec::new(); n],
        ..Default::default()
    };
    let steps = (run.duration / run.step).round() as usize;
    let h = run.step;
    let mut sys = Driven { model, run };
    let mut rk = Rk4::new(len, 0, h);
    let mut exp =
        (run.integrator == Integrator::Exponential).then(|| ExponentialStep::new(model, h));
    let mut t = 0.0;
    for i in 0..=steps {
        if i % run.every.max(1) == 0 {
            model.rhs(&x, ports(model, &x, t, run), &mut k1, Some(&mut out));
            rec.time.push(t);
            rec.sun_speed.push(x[dof + 3 * SUN + THETA]);
            rec.carrier_speed.push(x[dof + 3 * CARRIER + THETA]);
            rec.ring_accel_y.push(out.ring_acceleration.1);
            rec.ring_accel_carrier_y
                .push(out.ring_acceleration_carrier.1);
            for p in 0..n {
                rec.sun_mesh_force[p].push(out.sun_mesh_force[p]);
                rec.ring_mesh_force[p].push(out.ring_mesh_force[p]);
            }
            rec.energy
                .push(model.kinetic_energy(&x) + model.potential_energy(&x));
        }
        if i == steps {
            break;
        }
        t = match &mut exp {
            Some(e) => {
                e.step(model, run, t, &mut x);
                (i + 1) as f64 * h
            }
            None => rk.advance(&mut sys, t, &mut x, (i + 1) as f64 * h),
        };
    }
    rec
}

/// Relative RMS difference of `a` from `reference` (against the reference's own
/// fluctuation about its mean), over their common length: how the study scores an
/// integrator against the reference run.
pub fn relative_rms_error(a: &[f64], reference: &[f64]) -> f64 {
    let n = a.len().min(reference.len());
    let mean = reference[..n].iter().sum::<f64>() / n as f64;
    let d: f64 = (0..n).map(|i| (a[i] - reference[i]).powi(2)).sum();
    let s: f64 = (0..n).map(|i| (reference[i] - mean).powi(2)).sum();
    (d / s).sqrt()
}
