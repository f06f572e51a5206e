//! Two-level three-leg inverter with antiparallel diodes, dead time and open-switch faults.
//!
//! One rule decides every leg (DESIGN.md, "Drive"):
//!
//! 1. a conducting (gated and healthy) switch fixes the pole voltage: upper -> `V_dc`,
//!    lower -> 0, whatever the current sign (the switch or its own antiparallel diode
//!    carries it);
//! 2. otherwise the current sign picks a diode: `i > 0` (out of the leg into the motor)
//!    flows through the lower diode, pole at 0; `i < 0` through the upper diode, pole at
//!    `V_dc`;
//! 3. at zero current with the terminal voltage inside the rails the phase floats and
//!    carries no current; its terminal voltage is reported. A floating terminal voltage
//!    that reaches a rail turns the corresponding diode on.
//!
//! Rules 2 and 3 are state events: the diode current reaching zero and the floating
//! terminal voltage reaching a rail are guards located by the integrator.
//!
//! With phase k floating (isolated neutral) the stator current is constrained to the
//! direction `n_k` normal to the phase axis `e_k`; only the component `n_k . v_s` of the
//! stator voltage, set by the two conducting poles, drives it. The floating phase-to-neutral
//! voltage is the motor's EMF projection `e_k . (L_m/L_r) d psi_r/dt`. With two phases open
//! no current can flow at all.

use crate::motor::{MotorModel, PHASE_AXES, S3_2, clarke};

/// Normals of the phase axes: the current direction allowed when that phase floats.
const NORMALS: [[f64; 2]; 3] = [[0.0, 1.0], [-S3_2, -0.5], [S3_2, -0.5]];

/// How a leg conducts at present.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegMode {
    /// Pole at `V_dc`: upper switch on (`diode == false`) or the upper diode with `i < 0`.
    Upper {
        /// Conduction through the upper diode only (valid while `i < 0`).
        diode: bool,
    },
    /// Pole at 0: lower switch on, or the lower diode with `i > 0`.
    Lower {
        /// Conduction through the lower diode only (valid while `i > 0`).
        diode: bool,
    },
    /// No conduction: zero current, terminal voltage set by the motor.
    Float,
}

/// Which switches of the six have failed open.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SwitchHealth {
    /// `open[k][0]`: upper switch of leg k open; `open[k][1]`: lower switch.
    pub open: [[bool; 2]; 3],
    /// Phase k disconnected from the inverter (open bridge arm, as a breaker in the phase
    /// line): both switches open and, once its current has reached zero, no diode either.
    pub disconnected: [bool; 3],
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Leg {
    /// Commanded state of the leg: true = upper on (after dead time), false = lower on.
    cmd: bool,
    /// Time of the last command change [s].
    t_cmd: f64,
    /// Next command change within the present half period, if any.
    pending: Option<(f64, bool)>,
    mode: LegMode,
}

/// Voltages the motor sees, cached at every mode change (constant between events).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terminal {
    /// Pole voltages of the conducting legs [V] (meaningless for floating legs).
    pub pole: [f64; 3],
    /// Number of floating legs.
    pub n_float: usize,
    /// Index of the floating leg when `n_float == 1`.
    pub float_leg: usize,
    /// With no floating leg: the stator voltage; with one: `n_k . v_s` in `[0]`.
    pub v: [f64; 2],
}

/// The switch-level inverter.
#[derive(Debug, Clone, PartialEq)]
pub struct Inverter {
    /// DC-link voltage [V].
    pub vdc: f64,
    /// Dead time [s].
    pub dead_time: f64,
    /// Failed switches.
    pub health: SwitchHealth,
    legs: [Leg; 3],
    /// Cached terminal state.
    pub term: Terminal,
}

const TOL: f64 = 1e-12;

impl Inverter {
    /// All legs with the lower switch on, zero current.
    pub fn new(vdc: f64, dead_time: f64) -> Self {
        let leg = Leg {
            cmd: false,
            t_cmd: f64::NEG_INFINITY,
            pending: None,
            mode: LegMode::Lower { diode: false },
        };
        Self {
            vdc,
            dead_time,
            health: SwitchHealth::default(),
            legs: [leg; 3],
            term: Terminal {
                pole: [0.0; 3],
                n_float: 0,
                float_leg: 0,
                v: [0.0; 2],
            },
        }
    }

    /// Present mode of leg `k`.
    pub fn mode(&self, k: usize) -> LegMode {
        self.legs[k].mode
    }

    /// Set the command of leg `k` at time `t` (a command change restarts its dead time),
    /// and the command change still due within the half period.
    pub fn command(&mut self, k: usize, t: f64, start: bool, pending: Option<(f64, bool)>) {
        let l = &mut self.legs[k];
        if l.cmd != start {
            l.cmd = start;
            l.t_cmd = t;
        }
        l.pending = pending;
    }

    /// Apply the command changes due at `t`.
    pub fn apply_pending(&mut self, t: f64) {
        for l in &mut self.legs {
            if let Some((te, v)) = l.pending
                && te <= t + TOL
            {
                if l.cmd != v {
                    l.cmd = v;
                    l.t_cmd = te;
                }
                l.pending = None;
            }
        }
    }

    /// Next command change or end of a dead time strictly after `t`.
    #[inline]
    pub fn next_event(&self, t: f64) -> f64 {
        let mut n = f64::INFINITY;
        for l in &self.legs {
            if let Some((te, _)) = l.pending
                && te > t
            {
                n = n.min(te);
            }
            let tg = l.t_cmd + self.dead_time;
            if self.dead_time > 0.0 && tg > t {
                n = n.min(tg);
            }
        }
        n
    }

    /// Gate signals of leg `k` at time `t` (upper, lower) after dead time, before faults.
    pub fn gates(&self, k: usize, t: f64) -> (bool, bool) {
        let l = &self.legs[k];
        let settled = t + TOL >= l.t_cmd + self.dead_time;
        (l.cmd && settled, !l.cmd && settled)
    }

    /// Decide every leg's mode at time `t` from gates, faults, the stator current `x[0..2]`
    /// and (for floating legs) the motor; may zero a current component of a phase found
    /// floating. Updates the cached terminal state.
    pub fn resolve(&mut self, t: f64, motor: &MotorModel, x: &mut [f64], w_m: f64) {
        let i = crate::motor::phase_currents(x[0], x[1]);
        for k in 0..3 {
            let (up, lo) = self.gates(k, t);
            let h = self.health.open[k];
            let was_float = self.legs[k].mode == LegMode::Float;
            self.legs[k].mode = if up && !h[0] {
                LegMode::Upper { diode: false }
            } else if lo && !h[1] {
                LegMode::Lower { diode: false }
            } else if was_float {
                LegMode::Float
            } else if i[k] > 0.0 {
                LegMode::Lower { diode: true }
            } else if i[k] < 0.0 {
                LegMode::Upper { diode: true }
            } else {
                LegMode::Float
            };
        }
        self.settle_floats(motor, x, w_m);
    }

    /// Enforce the zero-current constraint of floating legs and turn on the diode of any
    /// floating leg whose terminal voltage lies outside the rails.
    fn settle_floats(&mut self, motor: &MotorModel, x: &mut [f64], w_m: f64) {
        for _ in 0..4 {
            self.update_terminal();
            let nf = self.term.n_float;
            if nf == 1 {
                let e = PHASE_AXES[self.term.float_leg];
                let c = e[0] * x[0] + e[1] * x[1];
                x[0] -= c * e[0];
                x[1] -= c * e[1];
                if self.term.float_leg == 0 {
                    x[0] = 0.0;
                }
            } else if nf >= 2 {
                x[0] = 0.0;
                x[1] = 0.0;
            }
            if nf == 0 {
                return;
            }
            let v = self.float_voltages(motor, x, w_m);
            let mut changed = false;
            for k in 0..3 {
                if self.legs[k].mode == LegMode::Float && !self.health.disconnected[k] {
                    if v[k] > self.vdc {
                        self.legs[k].mode = LegMode::Upper { diode: true };
                        changed = true;
                    } else if v[k] < 0.0 {
                        self.legs[k].mode = LegMode::Lower { diode: true };
                        changed = true;
                    }
                }
            }
            if !changed {
                return;
            }
        }
        self.update_terminal();
    }

    fn update_terminal(&mut self) {
        let mut pole = [0.0; 3];
        let mut nf = 0;
        let mut fl = 0;
        for k in 0..3 {
            match self.legs[k].mode {
                LegMode::Upper { .. } => pole[k] = self.vdc,
                LegMode::Lower { .. } => pole[k] = 0.0,
                LegMode::Float => {
                    nf += 1;
                    fl = k;
                }
            }
        }
        let v = match nf {
            0 => clarke(pole),
            1 => {
                // n_k . v_s with v_s = (2/3) sum_j v_j e_j over the conducting legs.
                let n = NORMALS[fl];
                let mut s = 0.0;
                for j in 0..3 {
                    if j != fl {
                        s += pole[j] * (n[0] * PHASE_AXES[j][0] + n[1] * PHASE_AXES[j][1]);
                    }
                }
                [2.0 / 3.0 * s, 0.0]
            }
            _ => [0.0; 2],
        };
        self.term = Terminal {
            pole,
            n_float: nf,
            float_leg: fl,
            v,
        };
    }

    /// The stator voltage the motor sees and the EMF, for the state `x`.
    #[inline(always)]
    pub fn stator_voltage(&self, e: [f64; 2]) -> [f64; 2] {
        match self.term.n_float {
            0 => self.term.v,
            1 => {
                let k = self.term.float_leg;
                let n = NORMALS[k];
                let a = PHASE_AXES[k];
                let vn = self.term.v[0];
                let ve = a[0] * e[0] + a[1] * e[1];
                [vn * n[0] + ve * a[0], vn * n[1] + ve * a[1]]
            }
            _ => e,
        }
    }

    /// Pole voltages of all legs [V] (floating legs: the terminal voltage the motor sets),
    /// for the state `x` at shaft speed `w_m`.
    pub fn float_voltages(&self, motor: &MotorModel, x: &[f64], w_m: f64) -> [f64; 3] {
        let mut v = self.term.pole;
        if self.term.n_float == 0 {
            return v;
        }
        let dpsi = motor.flux_derivative([x[0], x[1]], [x[2], x[3]], w_m);
        let e = [motor.kr * dpsi[0], motor.kr * dpsi[1]];
        let vs = self.stator_voltage(e);
        let phase = |k: usize| PHASE_AXES[k][0] * vs[0] + PHASE_AXES[k][1] * vs[1];
        // Neutral potential from the conducting legs (all give the same value).
        let mut vn0 = 0.0;
        let mut nc = 0;
        for k in 0..3 {
            if self.legs[k].mode != LegMode::Float {
                vn0 += v[k] - phase(k);
                nc += 1;
            }
        }
        let vn0 = if nc > 0 {
            vn0 / nc as f64
        } else {
            // All open: centre the floating terminals between the rails.
            let p = [phase(0), phase(1), phase(2)];
            let mx = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
            let mn = p.iter().cloned().fold(f64::INFINITY, f64::min);
            0.5 * (self.vdc - mx - mn)
        };
        for k in 0..3 {
            if self.legs[k].mode == LegMode::Float {
                v[k] = vn0 + phase(k);
            }
        }
        v
    }

    /// Whether any leg conducts through a diode only or floats (only then can a state event occur).
    #[inline]
    pub fn has_state_events(&self) -> bool {
        self.legs.iter().any(|l| {
            !matches!(
                l.mode,
                LegMode::Upper { diode: false } | LegMode::Lower { diode: false }
            )
        })
    }

    /// Guards of the three legs: diode legs `+i` (lower) or `-i` (upper); floating legs
    /// the distance of the terminal voltage to the nearer rail; switch-clamped legs 1.
    pub fn guards(&self, motor: &MotorModel, x: &[f64], w_m: f64, g: &mut [f64]) {
        let i = crate::motor::phase_currents(x[0], x[1]);
        let v = if self.term.n_float > 0 {
            self.float_voltages(motor, x, w_m)
        } else {
            self.term.pole
        };
        for k in 0..3 {
            g[k] = match self.legs[k].mode {
                LegMode::Upper { diode: true } => -i[k],
                LegMode::Lower { diode: true } => i[k],
                LegMode::Float if self.health.disconnected[k] => 1.0,
                LegMode::Float => v[k].min(self.vdc - v[k]),
                _ => 1.0,
            };
        }
    }

    /// The mode change of leg `k` at its located guard crossing.
    pub fn on_guard(&mut self, t: f64, k: usize, motor: &MotorModel, x: &mut [f64], w_m: f64) {
        match self.legs[k].mode {
            LegMode::Upper { diode: true } | LegMode::Lower { diode: true } => {
                // The diode current reached zero: the phase floats (settle_floats zeroes it
                // exactly and turns the other diode on if the voltage is outside the rails).
                self.legs[k].mode = LegMode::Float;
                self.settle_floats(motor, x, w_m);
            }
            LegMode::Float => {
                let v = self.float_voltages(motor, x, w_m);
                if self.term.n_float == 3 {
                    // Every leg open: current starts between the highest and the lowest terminal.
                    let (mut hi, mut lo) = (k, k);
                    for j in 0..3 {
                        if self.health.disconnected[j] {
                            continue;
                        }
                        if v[j] > v[hi] {
                            hi = j;
                        }
                        if v[j] < v[lo] {
                            lo = j;
                        }
                    }
                    self.legs[hi].mode = LegMode::Upper { diode: true };
                    self.legs[lo].mode = LegMode::Lower { diode: true };
                } else if v[k] >= 0.5 * self.vdc {
                    self.legs[k].mode = LegMode::Upper { diode: true };
                } else {
                    self.legs[k].mode = LegMode::Lower { diode: true };
                }
                self.settle_floats(motor, x, w_m);
            }
            _ => {
                let _ = t;
            }
        }
    }
}
