//! The three-phase squirrel-cage induction motor (paper Sect. 3.2, Table 2).
//!
//! Stationary (alpha-beta) frame, amplitude-invariant Clarke transform, states
//! `[i_s_alpha, i_s_beta, psi_r_alpha, psi_r_beta]` in A and Wb (see `docs/drive.md`):
//!
//! ```text
//! psi_s = L_s i_s + L_m i_r,   psi_r = L_r i_r + L_m i_s,   L_s = L_ls + L_m, L_r = L_lr + L_m
//! d psi_r/dt = -(R_r/L_r) psi_r + (R_r L_m/L_r) i_s + j N_p w_m psi_r
//! sigma L_s d i_s/dt = v_s - R_s i_s - (L_m/L_r) d psi_r/dt,   sigma L_s = L_s - L_m^2/L_r
//! T_e = (3/2) N_p (L_m/L_r) (psi_r_alpha i_s_beta - psi_r_beta i_s_alpha)
//! ```
//!
//! With an isolated neutral the zero-sequence current is zero, so
//! `i_a = i_alpha`, `i_b = -i_alpha/2 + (sqrt3/2) i_beta`, `i_c = -i_alpha/2 - (sqrt3/2) i_beta`.

use crate::error::{DriveError, positive};
use epicycle_params::Motor;

/// sqrt(3)/2.
pub(crate) const S3_2: f64 = 0.866_025_403_784_438_6;

/// Unit vectors of the three phase axes in the alpha-beta plane (a, b, c).
pub(crate) const PHASE_AXES: [[f64; 2]; 3] = [[1.0, 0.0], [-0.5, S3_2], [-0.5, -S3_2]];

/// Motor parameters in SI units, converted once from [`epicycle_params::Motor`].
#[derive(Debug, Clone, PartialEq)]
pub struct MotorModel {
    /// Stator resistance R_s [ohm].
    pub rs: f64,
    /// Rotor resistance referred to the stator R_r [ohm].
    pub rr: f64,
    /// Stator leakage inductance L_ls [H].
    pub lls: f64,
    /// Rotor leakage inductance L_lr [H].
    pub llr: f64,
    /// Mutual inductance L_m [H].
    pub lm: f64,
    /// Stator self inductance L_s = L_ls + L_m [H].
    pub ls: f64,
    /// Rotor self inductance L_r = L_lr + L_m [H].
    pub lr: f64,
    /// Stator transient inductance sigma L_s = L_s - L_m^2 / L_r [H].
    pub sigma_ls: f64,
    /// Rotor coupling factor k_r = L_m / L_r [-].
    pub kr: f64,
    /// Inverse rotor time constant R_r / L_r [1/s].
    pub inv_tau_r: f64,
    /// Pole pairs N_p [-].
    pub np: f64,
    /// Rotor inertia J_M [kg m^2].
    pub inertia: f64,
    /// Viscous friction of the rotor bearings [N m s/rad].
    pub friction: f64,
    /// Rated line-to-line RMS voltage [V].
    pub rated_voltage: f64,
    /// Rated frequency [Hz].
    pub rated_frequency: f64,
}

/// Steady state of the per-phase equivalent circuit at a sinusoidal supply.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// Electromagnetic torque [N m].
    pub torque: f64,
    /// RMS stator phase current [A].
    pub stator_current_rms: f64,
    /// RMS rotor current referred to the stator [A].
    pub rotor_current_rms: f64,
    /// Power factor at the terminals [-].
    pub power_factor: f64,
}

impl MotorModel {
    /// Convert the user-unit parameters (mH) to SI and check them.
    pub fn new(m: &Motor) -> Result<Self, DriveError> {
        positive(
            "motor.stator_resistance_ohm",
            m.stator_resistance_ohm,
            "the stator resistance",
        )?;
        positive(
            "motor.rotor_resistance_ohm",
            m.rotor_resistance_ohm,
            "the rotor resistance",
        )?;
        positive(
            "motor.stator_leakage_mh",
            m.stator_leakage_mh,
            "the stator leakage inductance",
        )?;
        positive(
            "motor.rotor_leakage_mh",
            m.rotor_leakage_mh,
            "the rotor leakage inductance",
        )?;
        positive(
            "motor.mutual_inductance_mh",
            m.mutual_inductance_mh,
            "the mutual inductance",
        )?;
        positive(
            "motor.rotor_inertia_kg_m2",
            m.rotor_inertia_kg_m2,
            "the rotor inertia",
        )?;
        positive(
            "motor.rated_voltage_v",
            m.rated_voltage_v,
            "the rated voltage",
        )?;
        positive(
            "motor.rated_frequency_hz",
            m.rated_frequency_hz,
            "the rated frequency",
        )?;
        if m.pole_pairs == 0 {
            return Err(DriveError::Invalid {
                path: "motor.pole_pairs".into(),
                rule: "the number of pole pairs must be at least 1, got 0".into(),
                help: "a four-pole motor has 2 pole pairs".into(),
            });
        }
        if !(m.viscous_friction_n_m_s.is_finite() && m.viscous_friction_n_m_s >= 0.0) {
            return Err(DriveError::Invalid {
                path: "motor.viscous_friction_n_m_s".into(),
                rule: format!(
                    "the friction must be zero or positive, got {}",
                    m.viscous_friction_n_m_s
                ),
                help: "set it to zero or a positive value".into(),
            });
        }
        let lls = m.stator_leakage_mh * 1e-3;
        let llr = m.rotor_leakage_mh * 1e-3;
        let lm = m.mutual_inductance_mh * 1e-3;
        let ls = lls + lm;
        let lr = llr + lm;
        Ok(Self {
            rs: m.stator_resistance_ohm,
            rr: m.rotor_resistance_ohm,
            lls,
            llr,
            lm,
            ls,
            lr,
            sigma_ls: ls - lm * lm / lr,
            kr: lm / lr,
            inv_tau_r: m.rotor_resistance_ohm / lr,
            np: m.pole_pairs as f64,
            inertia: m.rotor_inertia_kg_m2,
            friction: m.viscous_friction_n_m_s,
            rated_voltage: m.rated_voltage_v,
            rated_frequency: m.rated_frequency_hz,
        })
    }

    /// Transient resistance seen by the stator current at constant rotor flux,
    /// R_s + R_r (L_m/L_r)^2 [ohm].
    pub fn r_sigma(&self) -> f64 {
        self.rs + self.rr * self.kr * self.kr
    }

    /// Rotor-flux derivative [Wb/s] from stator current `i`, rotor flux `psi`, shaft speed `w_m` [rad/s].
    #[inline(always)]
    pub fn flux_derivative(&self, i: [f64; 2], psi: [f64; 2], w_m: f64) -> [f64; 2] {
        let we = self.np * w_m;
        let a = self.inv_tau_r;
        let alm = a * self.lm;
        [
            -a * psi[0] - we * psi[1] + alm * i[0],
            -a * psi[1] + we * psi[0] + alm * i[1],
        ]
    }

    /// Stator-current derivative [A/s] from the stator voltage `v` and the rotor EMF
    /// `e = (L_m/L_r) d psi_r/dt`.
    #[inline(always)]
    pub fn current_derivative(&self, v: [f64; 2], i: [f64; 2], e: [f64; 2]) -> [f64; 2] {
        let k = 1.0 / self.sigma_ls;
        [
            (v[0] - self.rs * i[0] - e[0]) * k,
            (v[1] - self.rs * i[1] - e[1]) * k,
        ]
    }

    /// Full derivative of `[i_a, i_b, psi_a, psi_b]` with all three phases connected.
    #[inline(always)]
    pub fn derivative(&self, x: &[f64], v: [f64; 2], w_m: f64, dx: &mut [f64]) {
        let i = [x[0], x[1]];
        let dpsi = self.flux_derivative(i, [x[2], x[3]], w_m);
        let e = [self.kr * dpsi[0], self.kr * dpsi[1]];
        let di = self.current_derivative(v, i, e);
        dx[0] = di[0];
        dx[1] = di[1];
        dx[2] = dpsi[0];
        dx[3] = dpsi[1];
    }

    /// Electromagnetic torque [N m] of state `x`.
    #[inline(always)]
    pub fn torque(&self, x: &[f64]) -> f64 {
        1.5 * self.np * self.kr * (x[2] * x[1] - x[3] * x[0])
    }

    /// Steady state of the T equivalent circuit at phase voltage `v_phase_rms` [V],
    /// supply frequency `f` [Hz] and slip `s` (non-zero).
    pub fn steady_state(&self, v_phase_rms: f64, f: f64, s: f64) -> SteadyState {
        let w = 2.0 * std::f64::consts::PI * f;
        // Complex arithmetic by hand: (re, im).
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let div = |a: (f64, f64), b: (f64, f64)| {
            let d = b.0 * b.0 + b.1 * b.1;
            ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
        };
        let zm = (0.0, w * self.lm);
        let zr = (self.rr / s, w * self.llr);
        let zpar = div(mul(zm, zr), (zm.0 + zr.0, zm.1 + zr.1));
        let z = (self.rs + zpar.0, w * self.lls + zpar.1);
        let is = div((v_phase_rms, 0.0), z);
        let ir = div(mul(is, zm), (zm.0 + zr.0, zm.1 + zr.1));
        let is_abs = is.0.hypot(is.1);
        let ir2 = ir.0 * ir.0 + ir.1 * ir.1;
        let ws = w / self.np;
        SteadyState {
            torque: 3.0 * ir2 * self.rr / s / ws,
            stator_current_rms: is_abs,
            rotor_current_rms: ir2.sqrt(),
            power_factor: is.0 / is_abs,
        }
    }
}

/// Phase currents (a, b, c) from the alpha-beta stator current, isolated neutral.
#[inline(always)]
pub fn phase_currents(i_alpha: f64, i_beta: f64) -> [f64; 3] {
    [
        i_alpha,
        -0.5 * i_alpha + S3_2 * i_beta,
        -0.5 * i_alpha - S3_2 * i_beta,
    ]
}

/// Alpha-beta components of three pole (or phase) voltages; the zero sequence drops out.
#[inline(always)]
pub(crate) fn clarke(v: [f64; 3]) -> [f64; 2] {
    [
        (2.0 * v[0] - v[1] - v[2]) / 3.0,
        (v[1] - v[2]) / 3f64.sqrt(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> MotorModel {
        MotorModel::new(&epicycle_params::Config::default().motor).unwrap()
    }

    #[test]
    fn table2_in_si() {
        let m = paper();
        assert!((m.ls - 0.070).abs() < 1e-12 && (m.lr - 0.070).abs() < 1e-12);
        assert!((m.sigma_ls - (0.070 - 0.068f64.powi(2) / 0.070)).abs() < 1e-12);
        assert_eq!(m.np, 2.0);
    }

    #[test]
    fn zero_pole_pairs_is_refused_with_the_field() {
        let mut p = epicycle_params::Config::default().motor;
        p.pole_pairs = 0;
        match MotorModel::new(&p) {
            Err(DriveError::Invalid { path, .. }) => assert_eq!(path, "motor.pole_pairs"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn clarke_inverts_phase_currents() {
        let i = phase_currents(3.0, -1.5);
        assert!((i.iter().sum::<f64>()).abs() < 1e-12);
        let ab = clarke(i);
        assert!((ab[0] - 3.0).abs() < 1e-12 && (ab[1] + 1.5).abs() < 1e-12);
    }
}
