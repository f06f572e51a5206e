//! Bodies without teeth, bearings, supports, shafts and load inertia.

use serde::{Deserialize, Serialize};

/// The carrier as a rigid body (paper Table 1).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Carrier {
    /// Mass [kg]. Paper: 2.202 kg.
    pub mass_kg: f64,
    /// Polar moment of inertia, without the planets [kg m^2]. Paper: 1.01e-2 kg m^2.
    pub inertia_kg_m2: f64,
}

/// Whether the sun's rolling bearing is modelled by Hertz contact (Eq. 11).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BearingModel {
    /// Nonlinear Hertz point contact of every rolling element (Eq. 10-11).
    #[default]
    Hertz,
    /// No rolling-element bearing: only the linear springs of `supports.sun` hold the sun.
    None,
}

/// The sun shaft's deep-groove ball bearing (Sect. 2.2). Defaults: an SKF 6205.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SunBearing {
    /// "hertz" (nonlinear rolling-element contact) or "none".
    pub model: BearingModel,
    /// Number of rolling elements N_b [-].
    pub balls: u32,
    /// Ball diameter [mm]; with the pitch diameter it sets the cage speed.
    pub ball_diameter_mm: f64,
    /// Pitch diameter [mm].
    pub pitch_diameter_mm: f64,
    /// Contact angle [deg].
    pub contact_angle_deg: f64,
    /// Hertz load-deflection constant K_c of Eq. (11) [N/m^1.5].
    pub contact_stiffness_n_per_m1_5: f64,
    /// Radial clearance [um]; a ball carries load only once its deflection exceeds it.
    pub clearance_um: f64,
    /// Viscous damping of the bearing, x and y [N s/m].
    pub damping_n_s_per_m: f64,
}

/// Linear springs and dampers of one body: x and y in N/m and the torsional one expressed
/// at the body's base (or, for the carrier, centre-distance) radius, u = r theta, in N/m,
/// as Lin and Parker (1999) print them. The torsional stiffness in N m/rad is k_u r^2.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Support {
    /// Stiffness in x [N/m].
    pub kx_n_per_m: f64,
    /// Stiffness in y [N/m].
    pub ky_n_per_m: f64,
    /// Torsional stiffness in u = r theta [N/m].
    pub ku_n_per_m: f64,
    /// Damping ratio of each spring, c = 2 zeta sqrt(k m) [-].
    pub damping_ratio: f64,
}

/// Supports of every body. The sun, ring and carrier are held by the housing (fixed frame);
/// each planet by its bearing on the carrier pin (carrier frame, torsion free).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Supports {
    /// Acceleration of gravity along -Y of the fixed frame [m/s^2]; 0 neglects the weights.
    pub gravity_m_per_s2: f64,
    /// Linear springs on the sun, in parallel with its rolling bearing.
    pub sun: Support,
    /// Ring to housing.
    pub ring: Support,
    /// Carrier to housing (its torsion is the output shaft, so ku is normally 0).
    pub carrier: Support,
    /// Planet bearing, planet to carrier pin; its ku is ignored.
    pub planet: Support,
}

/// A torsional shaft between two inertias (Eq. 29).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Shaft {
    /// Torsional stiffness [N m/rad].
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping [N m s/rad].
    pub damping_n_m_s_per_rad: f64,
}

/// Shafts of the drive chain.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Shafts {
    /// Motor rotor to sun gear.
    pub motor_sun: Shaft,
    /// Carrier to load.
    pub carrier_load: Shaft,
}

/// The load machine (the test rig's magnetic powder brake).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Load {
    /// Polar moment of inertia of the load rotor [kg m^2].
    pub inertia_kg_m2: f64,
}
