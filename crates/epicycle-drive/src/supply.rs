//! What feeds the motor, and the embeddable drive chain.
//!
//! [`DriveChain`] = supply law (grid, V/f or RFOC) + power stage (ideal grid voltages,
//! averaged inverter or switch-level inverter) + motor. It owns the electrical states
//! `x_elec = [i_s_alpha, i_s_beta, psi_r_alpha, psi_r_beta]` (A, Wb; [`DriveChain::N_STATES`])
//! and takes the shaft speed from outside, so that a harness (motor on an inertia) or the
//! coupled gearbox model can embed it.
//!
//! Timing: the controller runs at "ticks" every half PWM period `T/2`, starting at t = 0
//! (the carrier valley, where the centre-aligned pattern applies the zero vector V0 and the
//! currents equal their period average). With one sample per period the law samples at
//! even ticks; with two, at every tick. The command computed at a sample is applied from
//! the next sample on (one-sample computation delay). The switch-level stage turns each
//! half period's duty cycles into one command edge per leg (rising in the first half,
//! falling in the second) that the integrator hits exactly; dead time delays every turn-on.

use crate::control::{Rfoc, VoltsPerHertzCtl};
use crate::error::{DriveError, positive};
use crate::fault::{Fault, FaultSwitch};
use crate::inverter::{Inverter, LegMode};
use crate::motor::{MotorModel, PHASE_AXES, phase_currents};
use crate::svpwm;
use epicycle_params::{Drive, Motor, SupplyKind};
use std::f64::consts::PI;

const TOL: f64 = 1e-12;

/// Everything the recorder of the coupled model wants from the drive at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DriveOutputs {
    /// Phase currents a, b, c [A].
    pub i_abc: [f64; 3],
    /// d current in the controller's (estimated) rotor-flux frame; grid and V/f: in the
    /// true rotor-flux frame [A].
    pub i_sd: f64,
    /// q current, same frame [A].
    pub i_sq: f64,
    /// d current reference [A] (0 without RFOC).
    pub i_sd_ref: f64,
    /// q current reference [A] (0 without RFOC).
    pub i_sq_ref: f64,
    /// Magnitude of the motor's rotor flux [Wb].
    pub psi_r: f64,
    /// Controller's rotor-flux estimate [Wb] (the true one without RFOC).
    pub psi_est: f64,
    /// Electromagnetic torque [N m].
    pub torque: f64,
    /// Line voltage v_ab at the terminals [V] (instantaneous, switched).
    pub v_ab: f64,
    /// Terminal voltage (to the negative rail) of a floating phase [V], NaN if none floats.
    pub v_float: f64,
    /// Pole (terminal) voltages of legs a, b, c to the negative rail [V]; floating legs:
    /// the voltage the motor sets; without the switch-level stage: the averaged (or grid
    /// phase) voltages plus `V_dc/2`.
    pub poles: [f64; 3],
    /// Supply (synchronous) frequency [Hz]: grid frequency, V/f command or the RFOC's w_s / 2 pi.
    pub f_supply: f64,
}

enum Law {
    Grid { amp: f64, w: f64 },
    Vf(VoltsPerHertzCtl),
    Foc(Box<Rfoc>),
}

enum Stage {
    Ideal,
    Averaged { v: [f64; 2] },
    Switching(Box<Inverter>),
}

/// Supply + controller + power stage + motor, embeddable in a larger hybrid system.
pub struct DriveChain {
    /// The motor in SI units.
    pub motor: MotorModel,
    kind: SupplyKind,
    law: Law,
    stage: Stage,
    vdc: f64,
    half: f64,
    two_samples: bool,
    tick: u64,
    next_tick: f64,
    duty_active: [f64; 3],
    duty_pending: [f64; 3],
    speed_ref: f64,
    faults: Vec<Fault>,
    fault_next: usize,
}

/// Check the drive fields this crate relies on, naming the field.
fn check_drive(d: &Drive) -> Result<(), DriveError> {
    positive("drive.dc_link_v", d.dc_link_v, "the DC-link voltage")?;
    positive(
        "drive.pwm_frequency_hz",
        d.pwm_frequency_hz,
        "the PWM frequency",
    )?;
    if !(d.dead_time_us.is_finite() && d.dead_time_us >= 0.0) {
        return Err(DriveError::Invalid {
            path: "drive.dead_time_us".into(),
            rule: format!(
                "the dead time must be zero or positive, got {}",
                d.dead_time_us
            ),
            help: "set `drive.dead_time_us` to zero or a few microseconds".into(),
        });
    }
    let half_us = 0.5e6 / d.pwm_frequency_hz;
    if d.dead_time_us >= half_us {
        return Err(DriveError::Invalid {
            path: "drive.dead_time_us".into(),
            rule: format!(
                "the dead time ({} us) must be shorter than half a PWM period ({half_us} us)",
                d.dead_time_us
            ),
            help: "use a dead time of a few microseconds, or a lower PWM frequency".into(),
        });
    }
    if !(d.samples_per_pwm_period == 1 || d.samples_per_pwm_period == 2) {
        return Err(DriveError::Invalid {
            path: "drive.samples_per_pwm_period".into(),
            rule: format!(
                "the controller samples once or twice per PWM period, got {}",
                d.samples_per_pwm_period
            ),
            help: "set `drive.samples_per_pwm_period` to 1 or 2".into(),
        });
    }
    positive(
        "drive.current_limit_a",
        d.current_limit_a,
        "the current limit",
    )?;
    positive(
        "drive.rated_rotor_flux_wb",
        d.rated_rotor_flux_wb,
        "the rated rotor flux",
    )?;
    positive("drive.base_speed_rpm", d.base_speed_rpm, "the base speed")?;
    positive(
        "drive.tuning.current_bandwidth_hz",
        d.tuning.current_bandwidth_hz,
        "a bandwidth",
    )?;
    positive(
        "drive.tuning.speed_bandwidth_hz",
        d.tuning.speed_bandwidth_hz,
        "a bandwidth",
    )?;
    positive(
        "drive.tuning.flux_bandwidth_hz",
        d.tuning.flux_bandwidth_hz,
        "a bandwidth",
    )?;
    positive(
        "drive.grid.line_voltage_v",
        d.grid.line_voltage_v,
        "the grid voltage",
    )?;
    positive(
        "drive.grid.frequency_hz",
        d.grid.frequency_hz,
        "the grid frequency",
    )?;
    positive(
        "drive.vf.ramp_hz_per_s",
        d.vf.ramp_hz_per_s,
        "the frequency ramp",
    )?;
    Ok(())
}

impl DriveChain {
    /// Number of continuous states owned by the chain.
    pub const N_STATES: usize = 4;
    /// Number of guards the chain may write.
    pub const N_GUARDS: usize = 3;

    /// Build the chain. `j_total` [kg m^2] is the inertia the speed loop is tuned for
    /// (motor rotor plus whatever it drives). `faults` need the switch-level inverter.
    pub fn new(
        motor: &Motor,
        drive: &Drive,
        supply: SupplyKind,
        j_total: f64,
        faults: Vec<Fault>,
    ) -> Result<Self, DriveError> {
        let m = MotorModel::new(motor)?;
        check_drive(drive)?;
        positive(
            "load.inertia_kg_m2 (plus motor.rotor_inertia_kg_m2)",
            j_total,
            "the inertia",
        )?;
        if !faults.is_empty() && supply != SupplyKind::FocSwitching {
            return Err(DriveError::Unsupported(
                "inverter faults need the switch-level inverter: use the supply `foc-switching`"
                    .into(),
            ));
        }
        let half = 0.5 / drive.pwm_frequency_hz;
        let two = drive.samples_per_pwm_period == 2;
        let ts = if two { half } else { 2.0 * half };
        let law = match supply {
            SupplyKind::Grid => Law::Grid {
                amp: drive.grid.line_voltage_v * (2.0f64 / 3.0).sqrt(),
                w: 2.0 * PI * drive.grid.frequency_hz,
            },
            SupplyKind::Vf => Law::Vf(VoltsPerHertzCtl::new(&m, drive, ts)),
            SupplyKind::FocAveraged | SupplyKind::FocSwitching => {
                Law::Foc(Box::new(Rfoc::new(&m, drive, ts, j_total)))
            }
        };
        let stage = match supply {
            SupplyKind::Grid => Stage::Ideal,
            SupplyKind::Vf | SupplyKind::FocAveraged => Stage::Averaged { v: [0.0; 2] },
            SupplyKind::FocSwitching => Stage::Switching(Box::new(Inverter::new(
                drive.dc_link_v,
                drive.dead_time_us * 1e-6,
            ))),
        };
        let mut faults = faults;
        faults.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(Self {
            motor: m,
            kind: supply,
            law,
            stage,
            vdc: drive.dc_link_v,
            half,
            two_samples: two,
            tick: 0,
            next_tick: 0.0,
            duty_active: [0.5; 3],
            duty_pending: [0.5; 3],
            speed_ref: 0.0,
            faults,
            fault_next: 0,
        })
    }

    /// Replace the open-loop V/f's averaged inverter by the switch-level one (for studies
    /// of the modulator and the dead time without the current control). Only for `Vf`.
    pub fn with_switching_stage(mut self, dead_time_s: f64) -> Self {
        if matches!(self.law, Law::Vf(_)) {
            self.stage = Stage::Switching(Box::new(Inverter::new(self.vdc, dead_time_s.max(0.0))));
        }
        self
    }

    /// Replace the faults (sorted by time); they need the switch-level stage.
    pub fn set_faults(&mut self, mut faults: Vec<Fault>) -> Result<(), DriveError> {
        if !faults.is_empty() && !matches!(self.stage, Stage::Switching(_)) {
            return Err(DriveError::Unsupported(
                "inverter faults need the switch-level inverter: use the supply `foc-switching`"
                    .into(),
            ));
        }
        faults.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.faults = faults;
        self.fault_next = 0;
        Ok(())
    }

    /// The supply kind.
    pub fn kind(&self) -> SupplyKind {
        self.kind
    }

    /// Set the shaft speed reference [rad/s] (RFOC and V/f).
    pub fn set_speed_ref(&mut self, w: f64) {
        self.speed_ref = w;
    }

    /// The shaft speed reference [rad/s].
    pub fn speed_ref(&self) -> f64 {
        self.speed_ref
    }

    /// The RFOC controller, if that is the supply.
    pub fn controller(&self) -> Option<&Rfoc> {
        match &self.law {
            Law::Foc(c) => Some(c),
            _ => None,
        }
    }

    /// The switch-level inverter, if that is the stage.
    pub fn inverter(&self) -> Option<&Inverter> {
        match &self.stage {
            Stage::Switching(i) => Some(i),
            _ => None,
        }
    }

    /// The faults, sorted by time.
    pub fn faults(&self) -> &[Fault] {
        &self.faults
    }

    /// Start magnetised (RFOC only): rotor flux at its reference for shaft speed `w_m`
    /// along alpha, the matching magnetising current, and the controller's estimate agreeing.
    /// Other supplies start from zero currents and flux.
    pub fn premagnetize(&mut self, x: &mut [f64], w_m: f64) {
        if let Law::Foc(c) = &mut self.law {
            let psi = c.flux_reference(w_m);
            x[0] = psi / self.motor.lm;
            x[1] = 0.0;
            x[2] = psi;
            x[3] = 0.0;
            c.preset_flux(psi);
        }
    }

    /// Start in steady operation (RFOC only; other supplies as [`Self::premagnetize`]): rotor
    /// flux at its reference for shaft speed `w_m` along alpha, the stator current that
    /// produces electromagnetic torque `torque` [N m] (T_e = 3/2 N_p (L_m/L_r) psi_r i_sq),
    /// the controller's estimate, integrators and first voltage command agreeing with it,
    /// and the speed reference set to `w_m`.
    pub fn preset_operating_point(&mut self, x: &mut [f64], w_m: f64, torque: f64) {
        self.speed_ref = w_m;
        let rs = self.motor.rs;
        let kt = 1.5 * self.motor.np * self.motor.lm / self.motor.lr;
        let vdc = self.vdc;
        if let Law::Foc(c) = &mut self.law {
            let psi = c.flux_reference(w_m);
            let i_sq = (torque / (kt * psi)).clamp(-c.current_limit(), c.current_limit());
            x[0] = psi / self.motor.lm;
            x[1] = i_sq;
            x[2] = psi;
            x[3] = 0.0;
            c.preset_steady(w_m, i_sq, rs);
            // The first PWM period applies the steady command, not zero volts.
            let mut probe = (**c).clone();
            let v = probe.sample([x[0], x[1]], w_m, w_m);
            self.duty_pending = svpwm::duties(v, vdc);
            self.duty_active = self.duty_pending;
            if let Stage::Averaged { v: va } = &mut self.stage {
                *va = svpwm::average_voltage(self.duty_active, vdc);
            }
        } else {
            self.premagnetize(x, w_m);
        }
    }

    /// Derivative of the electrical states at shaft speed `w_m` [rad/s]; returns the
    /// electromagnetic torque [N m]. Never allocates.
    #[inline]
    pub fn rhs(&self, t: f64, x: &[f64], w_m: f64, dx: &mut [f64]) -> f64 {
        match &self.stage {
            Stage::Ideal => {
                let (amp, w) = match self.law {
                    Law::Grid { amp, w } => (amp, w),
                    _ => (0.0, 0.0),
                };
                let (s, c) = (w * t).sin_cos();
                self.motor.derivative(x, [amp * c, amp * s], w_m, dx);
            }
            Stage::Averaged { v } => self.motor.derivative(x, *v, w_m, dx),
            Stage::Switching(inv) => {
                if inv.term.n_float == 0 {
                    self.motor.derivative(x, inv.term.v, w_m, dx);
                } else {
                    let m = &self.motor;
                    let i = [x[0], x[1]];
                    let dpsi = m.flux_derivative(i, [x[2], x[3]], w_m);
                    let e = [m.kr * dpsi[0], m.kr * dpsi[1]];
                    let mut di = m.current_derivative(inv.stator_voltage(e), i, e);
                    if inv.term.n_float == 1 {
                        let k = inv.term.float_leg;
                        let a = PHASE_AXES[k];
                        let c = a[0] * di[0] + a[1] * di[1];
                        di = [di[0] - c * a[0], di[1] - c * a[1]];
                        if k == 0 {
                            di[0] = 0.0;
                        }
                    } else {
                        di = [0.0, 0.0];
                    }
                    dx[0] = di[0];
                    dx[1] = di[1];
                    dx[2] = dpsi[0];
                    dx[3] = dpsi[1];
                }
            }
        }
        self.motor.torque(x)
    }

    /// Next scheduled event (controller tick, PWM edge, end of dead time, fault) after `t`.
    #[inline]
    pub fn next_event(&self, t: f64) -> f64 {
        let mut n = match self.stage {
            Stage::Ideal => f64::INFINITY,
            // Strictly after t, even by one ulp: an event is never skipped or delayed.
            _ if self.next_tick > t => self.next_tick,
            _ => ((t / self.half).floor() + 1.0) * self.half,
        };
        if let Stage::Switching(inv) = &self.stage {
            n = n.min(inv.next_event(t));
        }
        if let Some(f) = self.faults.get(self.fault_next)
            && f.time > t
        {
            n = n.min(f.time);
        }
        n
    }

    /// Apply the discrete updates due at `t`: faults, controller sample, PWM pattern, leg
    /// modes. Call it once at the start time too (the first controller tick is due at
    /// t = 0 and [`DriveChain::next_event`] only reports events strictly after `t`). `w_m` [rad/s] and `theta_m` [rad] are the shaft speed and angle.
    pub fn on_event(&mut self, t: f64, x: &mut [f64], w_m: f64, _theta_m: f64) {
        while let Some(f) = self.faults.get(self.fault_next) {
            if f.time > t + TOL {
                break;
            }
            if let Stage::Switching(inv) = &mut self.stage {
                let h = &mut inv.health.open[f.leg];
                match f.switch {
                    FaultSwitch::Upper => h[0] = true,
                    FaultSwitch::Lower => h[1] = true,
                    FaultSwitch::Arm => {
                        *h = [true, true];
                        inv.health.disconnected[f.leg] = true;
                    }
                }
            }
            self.fault_next += 1;
        }
        if !matches!(self.stage, Stage::Ideal) && t + TOL >= self.next_tick {
            self.do_tick(self.next_tick, x, w_m);
            self.tick += 1;
            self.next_tick = self.tick as f64 * self.half;
        }
        if let Stage::Switching(inv) = &mut self.stage {
            inv.apply_pending(t);
            inv.resolve(t, &self.motor, x, w_m);
        }
    }

    fn do_tick(&mut self, t: f64, x: &mut [f64], w_m: f64) {
        let first_half = self.tick % 2 == 0;
        let sampling = self.two_samples || first_half;
        if sampling {
            self.duty_active = self.duty_pending;
        }
        match &mut self.stage {
            Stage::Ideal => {}
            Stage::Averaged { v } => *v = svpwm::average_voltage(self.duty_active, self.vdc),
            Stage::Switching(inv) => {
                const EPS: f64 = 1e-9;
                for k in 0..3 {
                    let d = self.duty_active[k];
                    if first_half {
                        // Lower on first, upper from (1 - d) T/2.
                        if d >= 1.0 - EPS {
                            inv.command(k, t, true, None);
                        } else if d <= EPS {
                            inv.command(k, t, false, None);
                        } else {
                            inv.command(k, t, false, Some((t + (1.0 - d) * self.half, true)));
                        }
                    } else if d >= 1.0 - EPS {
                        inv.command(k, t, true, None);
                    } else if d <= EPS {
                        inv.command(k, t, false, None);
                    } else {
                        inv.command(k, t, true, Some((t + d * self.half, false)));
                    }
                }
            }
        }
        if sampling {
            let v = match &mut self.law {
                Law::Grid { .. } => [0.0; 2],
                Law::Vf(c) => c.sample(self.speed_ref),
                Law::Foc(c) => c.sample([x[0], x[1]], w_m, self.speed_ref),
            };
            self.duty_pending = svpwm::duties(v, self.vdc);
        }
    }

    /// Guard values (see [`Inverter::guards`]); returns how many were written: 3 with the
    /// switch-level stage while a leg conducts through a diode only or floats, else 0 (no
    /// state event is possible until the next scheduled event).
    #[inline]
    pub fn guards(&self, x: &[f64], w_m: f64, g: &mut [f64]) -> usize {
        match &self.stage {
            Stage::Switching(inv) if inv.has_state_events() => {
                inv.guards(&self.motor, x, w_m, g);
                3
            }
            _ => 0,
        }
    }

    /// Apply the mode change of guard `i` at its crossing.
    pub fn on_guard(&mut self, t: f64, x: &mut [f64], w_m: f64, i: usize) {
        if let Stage::Switching(inv) = &mut self.stage {
            inv.on_guard(t, i, &self.motor, x, w_m);
        }
    }

    /// The recorded signals that vary continuously in time, at (`t`, `x`, `w_m`), for the
    /// recorder's analog anti-alias filter, which takes them at every stage of the
    /// electrical integration: `[i_alpha, i_beta, i_sd, i_sq, psi_r, torque, v_ab,
    /// f_supply]`, the values of [`DriveChain::outputs`] (the phase currents as their
    /// alpha-beta pair, of which they are linear) without what the recorder does not
    /// take. `torque` is the motor's torque at `x` (what [`DriveChain::rhs`] returned).
    #[inline(always)]
    pub fn analog_inputs(&self, t: f64, x: &[f64], w_m: f64, torque: f64) -> [f64; 8] {
        let psi_r = (x[2] * x[2] + x[3] * x[3]).sqrt();
        let rotated = || {
            let (c, s) = if psi_r > 1e-12 {
                (x[2] / psi_r, x[3] / psi_r)
            } else {
                (1.0, 0.0)
            };
            (c * x[0] + s * x[1], -s * x[0] + c * x[1])
        };
        let ((i_sd, i_sq), f_supply) = match &self.law {
            Law::Grid { w, .. } => (rotated(), w / (2.0 * PI)),
            Law::Vf(cv) => (rotated(), cv.f),
            Law::Foc(fc) => ((fc.out.i_sd, fc.out.i_sq), fc.out.w_s / (2.0 * PI)),
        };
        let line = |v: [f64; 2]| 1.5 * v[0] - crate::motor::S3_2 * v[1];
        let v_ab = match &self.stage {
            Stage::Ideal => match self.law {
                Law::Grid { amp, w } => {
                    let (sn, cs) = (w * t).sin_cos();
                    line([amp * cs, amp * sn])
                }
                _ => 0.0,
            },
            Stage::Averaged { v } => line(*v),
            Stage::Switching(inv) => {
                if inv.term.n_float == 0 {
                    inv.term.pole[0] - inv.term.pole[1]
                } else {
                    let v = inv.float_voltages(&self.motor, x, w_m);
                    v[0] - v[1]
                }
            }
        };
        [x[0], x[1], i_sd, i_sq, psi_r, torque, v_ab, f_supply]
    }

    /// The recorded signals at (`t`, `x`, `w_m`).
    pub fn outputs(&self, t: f64, x: &[f64], w_m: f64) -> DriveOutputs {
        let m = &self.motor;
        let i_abc = phase_currents(x[0], x[1]);
        let psi_r = x[2].hypot(x[3]);
        let torque = m.torque(x);
        let (c, s) = if psi_r > 1e-12 {
            (x[2] / psi_r, x[3] / psi_r)
        } else {
            (1.0, 0.0)
        };
        let mut o = DriveOutputs {
            i_abc,
            i_sd: c * x[0] + s * x[1],
            i_sq: -s * x[0] + c * x[1],
            psi_r,
            psi_est: psi_r,
            torque,
            v_float: f64::NAN,
            ..Default::default()
        };
        let line = |v: [f64; 2]| {
            // v_ab from the alpha-beta phase voltages: v_a - v_b.
            let va = v[0];
            let vb = -0.5 * v[0] + crate::motor::S3_2 * v[1];
            va - vb
        };
        match &self.law {
            Law::Grid { amp, w } => {
                o.f_supply = w / (2.0 * PI);
                let (sn, cs) = (w * t).sin_cos();
                let v = [amp * cs, amp * sn];
                o.v_ab = line(v);
                for k in 0..3 {
                    o.poles[k] = 0.5 * self.vdc + PHASE_AXES[k][0] * v[0] + PHASE_AXES[k][1] * v[1];
                }
            }
            Law::Vf(cv) => o.f_supply = cv.f,
            Law::Foc(fc) => {
                let f = &fc.out;
                o.i_sd = f.i_sd;
                o.i_sq = f.i_sq;
                o.i_sd_ref = f.i_sd_ref;
                o.i_sq_ref = f.i_sq_ref;
                o.psi_est = f.psi_est;
                o.f_supply = f.w_s / (2.0 * PI);
            }
        }
        match &self.stage {
            Stage::Ideal => {}
            Stage::Averaged { v } => {
                o.v_ab = line(*v);
                for k in 0..3 {
                    o.poles[k] = 0.5 * self.vdc + PHASE_AXES[k][0] * v[0] + PHASE_AXES[k][1] * v[1];
                }
            }
            Stage::Switching(inv) => {
                let v = inv.float_voltages(m, x, w_m);
                o.v_ab = v[0] - v[1];
                o.poles = v;
                for k in 0..3 {
                    if inv.mode(k) == LegMode::Float {
                        o.v_float = v[k];
                        break;
                    }
                }
            }
        }
        o
    }
}
