//! Three-phase squirrel-cage induction motor (paper Table 2, Sect. 3.2).

use serde::{Deserialize, Serialize};

/// Equivalent-circuit data of the induction motor. Inductances at this edge in mH.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Motor {
    /// Rated mechanical power [kW]. Paper: 1.5 kW.
    pub rated_power_kw: f64,
    /// Rated line-to-line RMS voltage [V]. Paper: 380 V.
    pub rated_voltage_v: f64,
    /// Rated supply frequency [Hz].
    pub rated_frequency_hz: f64,
    /// Number of pole pairs N_p [-]. Paper: 2.
    pub pole_pairs: u32,
    /// Stator resistance R_s [ohm]. Paper: 0.42.
    pub stator_resistance_ohm: f64,
    /// Rotor resistance referred to the stator R_r [ohm]. Paper: 0.84.
    pub rotor_resistance_ohm: f64,
    /// Stator leakage inductance L_ls [mH]. Paper: 2 mH.
    pub stator_leakage_mh: f64,
    /// Rotor leakage inductance L_lr [mH]. Paper: 2 mH.
    pub rotor_leakage_mh: f64,
    /// Mutual (magnetising) inductance L_m [mH]. Paper: 68 mH.
    pub mutual_inductance_mh: f64,
    /// Rotor polar moment of inertia J_M [kg m^2]. Paper: 0.21.
    pub rotor_inertia_kg_m2: f64,
    /// Viscous friction of the rotor bearings [N m s/rad].
    pub viscous_friction_n_m_s: f64,
}
