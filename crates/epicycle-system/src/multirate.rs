//! The multirate integration of the drive chain: the electrical states on a fine grid that
//! stops at every switching instant, the mechanics (motor rotor, shafts, gearbox, load) on
//! the regular solver grid.
//!
//! Why: the inverter's switching instants (about 80 000 per simulated second with the
//! switch-level SVPWM) make the electrical right-hand side discontinuous, so a single RK4
//! over the whole chain must end a step at each of them, and every such step costs four
//! evaluations of the 18-DOF gearbox. The mechanics never see the voltage steps directly:
//! they are driven by the electromagnetic torque, which is a continuous function of the
//! electrical state. Here the gearbox is evaluated four times per regular step only.
//!
//! One step from t to t + h:
//!
//! 1. the mechanics' first RK4 stage at (t, x), with the torque T_e(t) of the electrical
//!    state at t (the recorder's snapshot is taken from this evaluation);
//! 2. the motor speed seen by the electrical states (back-EMF, controller, guards) is a
//!    predictor integrated with them: J_M w' = T_e - T_ms - c w, with T_e from the
//!    electrical states themselves and the motor-sun shaft torque T_ms extrapolated
//!    linearly from the step start (its value and rate from stage 1); the predictor is
//!    dropped at the step end, where the mechanics give the speed. Against a half-step
//!    monolithic reference its motor-speed difference is 3.5 times smaller than that of a
//!    plain linear extrapolation of the speed, and its mean offset 5e-7 rpm instead of
//!    9e-5 rpm (the speed controller samples it);
//! 3. the electrical states (with the predictor) are integrated from t to t + h with RK4,
//!    split at every scheduled event and located state event exactly as in the monolithic
//!    scheme, and with them, as a sixth state, the integral of T_e: its RK4 quadrature over
//!    the sub-steps gives the step average of T_e;
//! 4. the mechanics' four stages take that step average as the drive torque (stage 1's
//!    motor acceleration is formed again with it): a classical RK4 for the mechanics with
//!    the torque held at its mean over the step.
//!
//! Why the step average and not the torque at the grid points and the midpoint: T_e
//! carries the PWM's ripple up to 100 kHz and beyond (the tenth carrier harmonic, 100 kHz,
//! 44 dB below the mean torque at 1200 rpm), above the grid's Nyquist frequency (51.2 kHz
//! at the default step). Point samples fold it: the RK4 weights 1/6, 4/6, 1/6 at t, t + h/2
//! and t + h pass 100 kHz at 0.33 of its amplitude onto 102.4 - 100 = 2.4 kHz, where the
//! mechanics answered it (the motor-sun shaft torque had lines at 2400 Hz and 2400 +- 6 f_e
//! up to -113 dB re its mean, moving with the step, and through the motor speed they came
//! back into T_e). The step average is the torque's impulse over the step, exact to the
//! electrical RK4's order: its response sin(pi f h) / (pi f h) is zero at the grid rate
//! and 0.024 at 100 kHz (-23 dB below the point samples'), 1 - 2.5e-6 at 40 Hz.

//! The scheme differs from the monolithic one at the level of the truncation error: the
//! shaft-torque extrapolation in the speed predictor and the torque held at its step
//! average within a mechanical step. `tests/system.rs`
//! compares the two schemes; the figures are in `docs/scenarios.md` ("Solver").

use crate::analog::{Analog, Stages};
use crate::system::{DriveTrain, MOTOR_ANGLE, MOTOR_SPEED, RPM, Snapshot};
use epicycle_drive::DriveChain;
use epicycle_solver::{Hybrid, Rk4, Stats, rk4_stage, rk4_update};

/// The motor angle over one mechanical step, predicted from its start (the controller
/// takes it; the speed is the electrical part's predictor state).
#[derive(Debug, Clone, Copy, Default)]
struct MotorPrediction {
    t0: f64,
    theta0: f64,
    w0: f64,
    /// Acceleration at t0 [rad/s^2].
    a: f64,
}

impl MotorPrediction {
    #[inline]
    fn angle(&self, t: f64) -> f64 {
        let s = t - self.t0;
        self.theta0 + s * (self.w0 + 0.5 * s * self.a)
    }
}

/// The electrical part as a piecewise-smooth system of its own: the four electrical
/// states and, as a fifth, a predictor of the motor speed driven by the electrical torque
/// and the motor-sun shaft torque extrapolated from the step start.
struct Electrical<'a> {
    drive: &'a mut DriveChain,
    speed_ref: &'a crate::profile::Profile,
    motor: MotorPrediction,
    /// Shaft torque at the step start [N m] and its rate [N m/s].
    shaft: (f64, f64),
    /// Motor inertia [kg m^2] and friction [N m s/rad].
    rotor: (f64, f64),
    /// The recorder's analog filter takes the drive's signals at every stage.
    stages: Option<&'a Stages>,
}

impl Hybrid for Electrical<'_> {
    fn dim(&self) -> usize {
        DriveChain::N_STATES + 2
    }

    #[inline(always)]
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let w = x[MECH];
        let te = self.drive.rhs(t, &x[..MECH], w, &mut dx[..MECH]);
        if let Some(s) = self.stages {
            s.record(self.drive.analog_inputs(t, &x[..MECH], w, te));
        }
        let shaft = self.shaft.0 + self.shaft.1 * (t - self.motor.t0);
        dx[MECH] = (te - shaft - self.rotor.1 * w) / self.rotor.0;
        dx[IMPULSE] = te;
    }

    fn next_event(&self, t: f64) -> f64 {
        self.drive.next_event(t)
    }

    fn on_event(&mut self, t: f64, x: &mut [f64]) {
        self.drive.set_speed_ref(self.speed_ref.at(t) * RPM);
        let (w, th) = (x[MECH], self.motor.angle(t));
        self.drive.on_event(t, &mut x[..MECH], w, th);
    }

    fn guards(&self, _t: f64, x: &[f64], g: &mut [f64]) -> usize {
        self.drive.guards(&x[..MECH], x[MECH], g)
    }

    fn on_guard(&mut self, t: f64, x: &mut [f64], i: usize) {
        let w = x[MECH];
        self.drive.on_guard(t, &mut x[..MECH], w, i);
    }
}

/// The multirate stepper; all buffers preallocated, a step never allocates.
#[derive(Debug, Clone)]
pub struct Multirate {
    electrical: Rk4,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    /// The electrical states, the motor-speed predictor and the integral of T_e over the
    /// step.
    xe: [f64; IMPULSE + 1],
    /// Mechanical steps and gearbox evaluations (`steps`, `rhs_evals`).
    pub mechanical: Stats,
}

/// First mechanical state (in the electrical part: the motor-speed predictor).
const MECH: usize = DriveChain::N_STATES;
/// The electrical part's integral of T_e from the step start [N m s].
const IMPULSE: usize = MECH + 1;

impl Multirate {
    /// A stepper for `train` with the regular step `h` [s].
    pub fn new(train: &DriveTrain, h: f64) -> Self {
        let n = train.len();
        let v = || vec![0.0; n];
        Self {
            electrical: Rk4::new(IMPULSE + 1, DriveChain::N_GUARDS, h),
            xe: [0.0; IMPULSE + 1],
            k1: v(),
            k2: v(),
            k3: v(),
            k4: v(),
            tmp: v(),
            mechanical: Stats::default(),
        }
    }

    /// Counters of the electrical sub-integration (steps, events, located crossings).
    pub fn electrical(&self) -> Stats {
        self.electrical.stats
    }

    /// Advance `x` from `t` by `dt`; when `snap` is given it receives the recorded
    /// quantities at (t, x), from the step's first stage. `analog`, when given, is the
    /// recorder's analog filter: the snapshot's drive signals are its outputs at t, and it
    /// is advanced with the electrical states. Returns the time reached: `t + dt`, or `t`
    /// if the step produced a non-finite state.
    pub fn step(
        &mut self,
        train: &mut DriveTrain,
        t: f64,
        dt: f64,
        x: &mut [f64],
        snap: Option<&mut Snapshot>,
        analog: Option<(&mut Analog, &Stages)>,
    ) -> f64 {
        let n = x.len();
        // Stage 1 of the mechanics, at the step start.
        let te0 = train.drive.motor.torque(&x[..MECH]);
        match snap {
            Some(s) => {
                train.mech_rhs(t, x, te0, &mut self.k1, Some(train.gear_outputs(s)));
                train.snapshot_without_gear(t, x, s);
                if let Some((f, _)) = &analog {
                    f.apply(&mut s.drive);
                }
            }
            None => train.mech_rhs(t, x, te0, &mut self.k1, None),
        }
        let a = self.k1[MOTOR_SPEED];
        // The shaft torque's rate is the shaft law applied to the state's derivative.
        let shaft = (train.shaft_torques(x).0, train.shaft_torques(&self.k1).0);
        let rotor = (train.motor_inertia, train.motor_friction);

        // The electrical states across the step, from one scheduled event to the next.
        let (t_mid, t_end) = (t + 0.5 * dt, t + dt);
        let (mut filter, stages) = match analog {
            Some((f, s)) => (Some(f), Some(s)),
            None => (None, None),
        };
        let te_mean = {
            let DriveTrain {
                drive, speed_ref, ..
            } = &mut *train;
            let mut e = Electrical {
                drive,
                speed_ref,
                motor: MotorPrediction {
                    t0: t,
                    theta0: x[MOTOR_ANGLE],
                    w0: x[MOTOR_SPEED],
                    a,
                },
                shaft,
                rotor,
                stages,
            };
            self.xe[..MECH].copy_from_slice(&x[..MECH]);
            self.xe[MECH] = x[MOTOR_SPEED];
            self.xe[IMPULSE] = 0.0;
            let xe = &mut self.xe;
            let mut ta = t;
            let reached = self
                .electrical
                .advance_observed(&mut e, t, xe, t_end, |e, tb, _| {
                    if let (Some(f), Some(s)) = (filter.as_deref_mut(), e.stages) {
                        f.advance(tb - ta, s);
                    }
                    ta = tb;
                });
            if !xe.iter().all(|v| v.is_finite()) || reached < t {
                return t;
            }
            x[..MECH].copy_from_slice(&xe[..MECH]);
            xe[IMPULSE] / dt
        };

        // The four stages of the mechanics with the step-averaged torque: stage 1's motor
        // acceleration again, stages 2-4.
        let train = &*train;
        self.k1[MOTOR_SPEED] = train.motor_acceleration(x, te_mean);
        let m = MECH..n;
        let stage = |tmp: &mut [f64], k: &[f64], c: f64| {
            rk4_stage(&mut tmp[m.clone()], &x[m.clone()], &k[m.clone()], c);
        };
        stage(&mut self.tmp, &self.k1, 0.5 * dt);
        train.mech_rhs(t_mid, &self.tmp, te_mean, &mut self.k2, None);
        stage(&mut self.tmp, &self.k2, 0.5 * dt);
        train.mech_rhs(t_mid, &self.tmp, te_mean, &mut self.k3, None);
        stage(&mut self.tmp, &self.k3, dt);
        train.mech_rhs(t_end, &self.tmp, te_mean, &mut self.k4, None);
        let ks = [&self.k1, &self.k2, &self.k3, &self.k4].map(|k| &k[m.clone()]);
        rk4_update(&mut x[m], ks, dt);
        self.mechanical.steps += 1;
        self.mechanical.rhs_evals += 4;
        if !x.iter().all(|v| v.is_finite()) {
            return t;
        }
        t_end
    }
}
