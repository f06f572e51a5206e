//! Supply, inverter and rotor-flux-oriented control (paper Sect. 3.3 and 6).

use serde::{Deserialize, Serialize};

/// What feeds the motor.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupplyKind {
    /// Stiff sinusoidal grid, direct on line.
    Grid,
    /// Open-loop constant volts-per-hertz drive (averaged inverter).
    Vf,
    /// Rotor-flux-oriented control with an averaged inverter (no switching).
    FocAveraged,
    /// Rotor-flux-oriented control with the switch-level inverter and SVPWM.
    #[default]
    FocSwitching,
}

impl SupplyKind {
    /// Every supply with its name in files and on the command line.
    pub const ALL: [(SupplyKind, &'static str); 4] = [
        (SupplyKind::Grid, "grid"),
        (SupplyKind::Vf, "vf"),
        (SupplyKind::FocAveraged, "foc-averaged"),
        (SupplyKind::FocSwitching, "foc-switching"),
    ];

    /// Its name in files and on the command line.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(k, _)| *k == self)
            .map_or("", |(_, n)| n)
    }
}

impl std::str::FromStr for SupplyKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(k, _)| *k)
            .ok_or_else(|| {
                let names: Vec<&str> = Self::ALL.iter().map(|(_, n)| *n).collect();
                format!("unknown supply `{s}`: use {}", names.join(", "))
            })
    }
}

/// Inverter and vector control.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Drive {
    /// "grid", "vf", "foc-averaged" or "foc-switching".
    pub supply: SupplyKind,
    /// DC-link voltage V_dc [V]: a rectified 380 V line gives about 540 V.
    pub dc_link_v: f64,
    /// PWM (carrier) frequency f_sw [Hz].
    pub pwm_frequency_hz: f64,
    /// Dead time between the two switches of a leg [us].
    pub dead_time_us: f64,
    /// Controller samples per PWM period: 1 (at the period start) or 2 (start and middle).
    pub samples_per_pwm_period: u32,
    /// Limit of the stator current vector magnitude, peak phase current [A].
    pub current_limit_a: f64,
    /// Rated rotor flux linkage psi_r [Wb].
    pub rated_rotor_flux_wb: f64,
    /// Speed above which the flux reference falls as 1/speed (field weakening) [rpm].
    pub base_speed_rpm: f64,
    /// Controller tuning from which the PI gains are derived.
    pub tuning: Tuning,
    /// Explicit PI gains; any one given overrides the derived value.
    pub gains: Gains,
    /// The grid supply.
    pub grid: Grid,
    /// The open-loop V/f supply.
    pub vf: VoltsPerHertz,
}

/// Bandwidths from which the PI gains are derived (see the drive crate for the rule).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tuning {
    /// Closed-loop bandwidth of the d and q current loops [Hz].
    pub current_bandwidth_hz: f64,
    /// Closed-loop bandwidth of the speed loop [Hz].
    pub speed_bandwidth_hz: f64,
    /// Closed-loop bandwidth of the rotor-flux loop [Hz].
    pub flux_bandwidth_hz: f64,
}

/// Optional explicit PI gains (SI units: A, V, Wb, rad/s).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gains {
    /// Speed PI proportional gain [A s/rad].
    pub speed_kp: Option<f64>,
    /// Speed PI integral gain [A/rad].
    pub speed_ki: Option<f64>,
    /// Flux PI proportional gain [A/Wb].
    pub flux_kp: Option<f64>,
    /// Flux PI integral gain [A/(Wb s)].
    pub flux_ki: Option<f64>,
    /// Current PI proportional gain, d and q [V/A].
    pub current_kp: Option<f64>,
    /// Current PI integral gain, d and q [V/(A s)].
    pub current_ki: Option<f64>,
}

/// Stiff sinusoidal three-phase grid.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Grid {
    /// Line-to-line RMS voltage [V].
    pub line_voltage_v: f64,
    /// Frequency [Hz].
    pub frequency_hz: f64,
}

/// Open-loop constant V/f drive.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VoltsPerHertz {
    /// Low-frequency voltage boost, line-to-line RMS [V].
    pub boost_v: f64,
    /// Rate limit of the supply frequency [Hz/s].
    pub ramp_hz_per_s: f64,
}
