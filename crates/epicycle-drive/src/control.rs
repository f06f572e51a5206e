//! Rotor-flux-oriented control (paper Sect. 3.3, Fig. 9) and the open-loop V/f law.
//!
//! Structure, executed once per controller sample (period `ts`):
//!
//! 1. current model of the rotor flux in the estimated rotor-flux frame (Eq. 27, corrected:
//!    `(L_r/R_r) d psi_r/dt + psi_r = L_m i_sd`), discretised exactly over `ts`;
//! 2. indirect slip (Eq. 26): `w_sl = (R_r L_m / L_r) i_sq / psi_r`; the frame angle
//!    integrates `N_p w_m + w_sl`;
//! 3. speed PI -> `i_sq*`; flux reference `psi* = psi_rated min(1, w_base/|w_m|)` (field
//!    weakening); flux PI plus feed-forward `psi*/L_m` -> `i_sd*`; the current vector is
//!    limited to `I_max`, d axis first (`|i_sd*| <= I_max`, `|i_sq*| <= sqrt(I_max^2 - i_sd*^2)`);
//! 4. d and q current PIs plus decoupling feed-forward
//!    `v_sd_ff = -w_s sigma L_s i_sq`, `v_sq_ff = w_s (sigma L_s i_sd + (L_m/L_r) psi_r)`;
//!    the voltage vector is limited to `V_dc/sqrt3` (d first); every PI uses conditional
//!    integration (no integration while its output is saturated in the error's direction);
//! 5. inverse Park with the angle advanced by `1.5 ts w_s` (the command is applied one
//!    sample later and held for one sample).
//!
//! Gain rule (all overridable): current PIs by internal-model control of the plant
//! `1/(R_sigma + s sigma L_s)`: `kp = w_c sigma L_s`, `ki = w_c R_sigma`,
//! `R_sigma = R_s + R_r (L_m/L_r)^2`; flux PI on `L_m/(1 + s tau_r)`: `kp = w_f tau_r/L_m`,
//! `ki = w_f/L_m` (added to the feed-forward); speed PI on `K_t/(J s)` with
//! `K_t = 1.5 N_p (L_m/L_r) psi_rated`: `kp = w_n J/K_t`, `ki = kp w_n/4` (PI zero a
//! quarter of the crossover, about 65 deg phase margin before delays).

use crate::motor::MotorModel;
use epicycle_params::{Drive, Gains};
use std::f64::consts::PI;

/// A PI controller with output limits and conditional-integration anti-windup.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Pi {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain [per second].
    pub ki: f64,
    /// Integrator state (in output units).
    pub integral: f64,
}

impl Pi {
    /// A PI with zero integrator.
    pub(crate) fn new(kp: f64, ki: f64) -> Self {
        Self {
            kp,
            ki,
            integral: 0.0,
        }
    }

    /// One sample of length `ts` with error `e` and output limits `[lo, hi]`; returns the
    /// limited output. The integrator stops while the output is saturated in the direction
    /// the error pushes, and is kept inside the limits.
    #[inline]
    pub(crate) fn step(&mut self, e: f64, ts: f64, lo: f64, hi: f64) -> f64 {
        let u0 = self.kp * e + self.integral;
        let wind = (u0 >= hi && e > 0.0) || (u0 <= lo && e < 0.0);
        if !wind {
            self.integral += self.ki * ts * e;
        }
        if lo <= hi {
            self.integral = self.integral.clamp(lo, hi);
        }
        (self.kp * e + self.integral).clamp(lo, hi.max(lo))
    }
}

/// The PI gains in SI units (speed: A s/rad, A/rad; flux: A/Wb, A/(Wb s); current: V/A, V/(A s)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainSet {
    /// Speed PI proportional gain [A s/rad].
    pub speed_kp: f64,
    /// Speed PI integral gain [A/rad].
    pub speed_ki: f64,
    /// Flux PI proportional gain [A/Wb].
    pub flux_kp: f64,
    /// Flux PI integral gain [A/(Wb s)].
    pub flux_ki: f64,
    /// Current PI proportional gain [V/A].
    pub current_kp: f64,
    /// Current PI integral gain [V/(A s)].
    pub current_ki: f64,
}

impl GainSet {
    /// The gain rule (module docs) for `motor`, the tuning in `drive`, total inertia `j`
    /// [kg m^2] seen by the speed loop; explicit gains in `drive.gains` override.
    pub fn derive(motor: &MotorModel, drive: &Drive, j: f64) -> Self {
        let wc = 2.0 * PI * drive.tuning.current_bandwidth_hz;
        let wf = 2.0 * PI * drive.tuning.flux_bandwidth_hz;
        let wn = 2.0 * PI * drive.tuning.speed_bandwidth_hz;
        let kt = 1.5 * motor.np * motor.kr * drive.rated_rotor_flux_wb;
        let tau_r = 1.0 / motor.inv_tau_r;
        let speed_kp = wn * j / kt;
        let g: &Gains = &drive.gains;
        Self {
            speed_kp: g.speed_kp.unwrap_or(speed_kp),
            speed_ki: g.speed_ki.unwrap_or(speed_kp * wn / 4.0),
            flux_kp: g.flux_kp.unwrap_or(wf * tau_r / motor.lm),
            flux_ki: g.flux_ki.unwrap_or(wf / motor.lm),
            current_kp: g.current_kp.unwrap_or(wc * motor.sigma_ls),
            current_ki: g.current_ki.unwrap_or(wc * motor.r_sigma()),
        }
    }
}

/// Signals of the last controller sample (for recording).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FocSignals {
    /// Measured d current in the estimated rotor-flux frame [A].
    pub i_sd: f64,
    /// Measured q current in the estimated rotor-flux frame [A].
    pub i_sq: f64,
    /// d current reference [A].
    pub i_sd_ref: f64,
    /// q current reference [A].
    pub i_sq_ref: f64,
    /// Estimated rotor flux (current model) [Wb].
    pub psi_est: f64,
    /// Rotor flux reference [Wb].
    pub psi_ref: f64,
    /// Synchronous (stator) electrical angular frequency w_s [rad/s].
    pub w_s: f64,
    /// Voltage command, d and q [V].
    pub v_dq: [f64; 2],
}

/// Rotor-flux-oriented speed controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Rfoc {
    /// Gains in use.
    pub gains: GainSet,
    ts: f64,
    lm: f64,
    kr: f64,
    sigma_ls: f64,
    np: f64,
    flux_decay: f64,
    slip_k: f64,
    i_max: f64,
    v_max: f64,
    psi_rated: f64,
    w_base: f64,
    speed: Pi,
    flux: Pi,
    id: Pi,
    iq: Pi,
    psi: f64,
    theta: f64,
    /// Last sample's signals.
    pub out: FocSignals,
}

impl Rfoc {
    /// A controller for `motor` and `drive`, sampled every `ts` [s], speed loop inertia `j`.
    pub fn new(motor: &MotorModel, drive: &Drive, ts: f64, j: f64) -> Self {
        let gains = GainSet::derive(motor, drive, j);
        Self {
            gains,
            ts,
            lm: motor.lm,
            kr: motor.kr,
            sigma_ls: motor.sigma_ls,
            np: motor.np,
            flux_decay: 1.0 - (-ts * motor.inv_tau_r).exp(),
            slip_k: motor.rr * motor.lm / motor.lr,
            i_max: drive.current_limit_a,
            v_max: drive.dc_link_v / 3f64.sqrt(),
            psi_rated: drive.rated_rotor_flux_wb,
            w_base: drive.base_speed_rpm * PI / 30.0,
            speed: Pi::new(gains.speed_kp, gains.speed_ki),
            flux: Pi::new(gains.flux_kp, gains.flux_ki),
            id: Pi::new(gains.current_kp, gains.current_ki),
            iq: Pi::new(gains.current_kp, gains.current_ki),
            psi: 0.0,
            theta: 0.0,
            out: FocSignals::default(),
        }
    }

    /// Set the flux estimate [Wb] and the frame angle to zero (start magnetised).
    pub fn preset_flux(&mut self, psi: f64) {
        self.psi = psi;
        self.theta = 0.0;
    }

    /// Preset the controller for steady operation at shaft speed `w_m` [rad/s] with torque
    /// current `i_sq` [A]: flux estimate at its reference, frame angle zero, and every
    /// integrator at the value it holds in that steady state (speed PI: i_sq; flux PI: 0;
    /// current PIs: the resistive drops R_s i_sd and R_s i_sq not covered by the
    /// decoupling feed-forward).
    pub fn preset_steady(&mut self, w_m: f64, i_sq: f64, rs: f64) {
        let psi = self.flux_reference(w_m);
        self.psi = psi;
        self.theta = 0.0;
        self.speed.integral = i_sq;
        self.flux.integral = 0.0;
        self.id.integral = rs * psi / self.lm;
        self.iq.integral = rs * i_sq;
    }

    /// Current limit [A] (peak, magnitude of the current vector).
    pub fn current_limit(&self) -> f64 {
        self.i_max
    }

    /// Flux reference [Wb] at shaft speed `w_m` [rad/s]: rated below base speed, falling as 1/speed above.
    pub fn flux_reference(&self, w_m: f64) -> f64 {
        let w = w_m.abs();
        if w > self.w_base {
            self.psi_rated * self.w_base / w
        } else {
            self.psi_rated
        }
    }

    /// One sample: measured stator current `i_ab` (alpha, beta) [A], shaft speed `w_m`
    /// and its reference `w_ref` [rad/s]. Returns the alpha-beta voltage command [V] to be
    /// applied from the next sample on.
    pub fn sample(&mut self, i_ab: [f64; 2], w_m: f64, w_ref: f64) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        let i_sd = c * i_ab[0] + s * i_ab[1];
        let i_sq = -s * i_ab[0] + c * i_ab[1];
        // Current model (Eq. 27 corrected), exact over the sample.
        self.psi += (self.lm * i_sd - self.psi) * self.flux_decay;
        let psi_div = self.psi.max(0.02);
        let w_sl = self.slip_k * i_sq / psi_div;
        let w_s = self.np * w_m + w_sl;
        // Outer loops.
        let psi_ref = self.flux_reference(w_m);
        let ff = psi_ref / self.lm;
        let i_sd_ref = ff
            + self
                .flux
                .step(psi_ref - self.psi, self.ts, -ff, self.i_max - ff);
        let iq_lim = (self.i_max * self.i_max - i_sd_ref * i_sd_ref)
            .max(0.0)
            .sqrt();
        let i_sq_ref = self.speed.step(w_ref - w_m, self.ts, -iq_lim, iq_lim);
        // Current loops with decoupling and the voltage limit (d first).
        let vd_ff = -w_s * self.sigma_ls * i_sq;
        let vq_ff = w_s * (self.sigma_ls * i_sd + self.kr * self.psi);
        let vm = self.v_max;
        let v_d = vd_ff
            + self
                .id
                .step(i_sd_ref - i_sd, self.ts, -vm - vd_ff, vm - vd_ff);
        let vq_lim = (vm * vm - v_d * v_d).max(0.0).sqrt();
        let v_q = vq_ff
            + self
                .iq
                .step(i_sq_ref - i_sq, self.ts, -vq_lim - vq_ff, vq_lim - vq_ff);
        // Inverse Park at the angle of the middle of the application interval.
        let th_app = self.theta + 1.5 * self.ts * w_s;
        let (sa, ca) = th_app.sin_cos();
        let v = [ca * v_d - sa * v_q, sa * v_d + ca * v_q];
        self.theta = (self.theta + w_s * self.ts).rem_euclid(2.0 * PI);
        self.out = FocSignals {
            i_sd,
            i_sq,
            i_sd_ref,
            i_sq_ref,
            psi_est: self.psi,
            psi_ref,
            w_s,
            v_dq: [v_d, v_q],
        };
        v
    }
}

/// Open-loop constant volts-per-hertz law with a frequency ramp and a low-frequency boost.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct VoltsPerHertzCtl {
    ts: f64,
    ramp: f64,
    boost: f64,
    v_rated: f64,
    f_rated: f64,
    np: f64,
    v_max: f64,
    /// Present supply frequency [Hz].
    pub f: f64,
    angle: f64,
}

impl VoltsPerHertzCtl {
    /// V/f for `motor` and `drive`, sampled every `ts` [s].
    pub(crate) fn new(motor: &MotorModel, drive: &Drive, ts: f64) -> Self {
        Self {
            ts,
            ramp: drive.vf.ramp_hz_per_s,
            boost: drive.vf.boost_v,
            v_rated: motor.rated_voltage,
            f_rated: motor.rated_frequency,
            np: motor.np,
            v_max: drive.dc_link_v / 3f64.sqrt(),
            f: 0.0,
            angle: 0.0,
        }
    }

    /// One sample toward the shaft speed reference `w_ref` [rad/s] (synchronous frequency
    /// `N_p w_ref / 2 pi`, no slip compensation). Returns the alpha-beta voltage [V].
    pub(crate) fn sample(&mut self, w_ref: f64) -> [f64; 2] {
        let f_target = self.np * w_ref / (2.0 * PI);
        let df = (f_target - self.f).clamp(-self.ramp * self.ts, self.ramp * self.ts);
        self.f += df;
        let v_ll = self.boost + (self.v_rated - self.boost) * self.f.abs() / self.f_rated;
        let amp = (v_ll * (2.0f64 / 3.0).sqrt()).min(self.v_max);
        let w = 2.0 * PI * self.f;
        let th = self.angle + 1.5 * self.ts * w;
        self.angle = (self.angle + w * self.ts).rem_euclid(2.0 * PI);
        [amp * th.cos(), amp * th.sin()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pi_does_not_wind_up() {
        let mut pi = Pi::new(1.0, 100.0);
        for _ in 0..1000 {
            pi.step(10.0, 1e-3, -1.0, 1.0);
        }
        assert!(pi.integral <= 1.0);
        // As soon as the error reverses, the output leaves the limit.
        let u = pi.step(-0.5, 1e-3, -1.0, 1.0);
        assert!(u < 1.0, "{u}");
    }

    #[test]
    fn gain_rule_and_overrides() {
        let cfg = epicycle_params::Config::default();
        let m = MotorModel::new(&cfg.motor).unwrap();
        let g = GainSet::derive(&m, &cfg.drive, 0.21);
        let wc = 2.0 * PI * cfg.drive.tuning.current_bandwidth_hz;
        assert!((g.current_kp - wc * m.sigma_ls).abs() < 1e-12);
        assert!((g.current_ki / g.current_kp - m.r_sigma() / m.sigma_ls).abs() < 1e-9);
        let mut d = cfg.drive.clone();
        d.gains.speed_kp = Some(3.0);
        assert_eq!(GainSet::derive(&m, &d, 0.21).speed_kp, 3.0);
    }
}
