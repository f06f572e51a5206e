//! Gear set, planets, mesh and mesh-error parameters (paper Table 1, Sect. 2.1 and 2.3).

use serde::{Deserialize, Serialize};

/// The planetary gear set: common tooth-system data and the three gears.
///
/// Lengths at this edge are in millimetres, angles in degrees; the gear crate converts
/// them to SI once, when it builds the geometry.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GearSet {
    /// Normal module m [mm]. Paper: 2 mm.
    pub module_mm: f64,
    /// Reference (generating rack) pressure angle alpha [deg]. Paper: 20 deg.
    pub pressure_angle_deg: f64,
    /// Addendum coefficient h_a* of the basic rack [-]. ISO 53 profile A: 1.0.
    pub addendum_coef: f64,
    /// Dedendum coefficient h_f* of the basic rack [-]. ISO 53 profile A: 1.25.
    pub dedendum_coef: f64,
    /// Working centre distance a_w of both pairs [mm]. When given, the profile shifts that
    /// are not given are solved from it (involute function); when absent, every shift must
    /// be given and the two pairs must then come out coaxial.
    pub working_center_distance_mm: Option<f64>,
    /// Young's modulus E of the gear steel [Pa]. Paper: 2.06e11 Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu [-]. Paper: 0.30.
    pub poisson_ratio: f64,
    /// Normal backlash of each mesh, measured along the line of action [um]. Inside it a
    /// mesh carries no force; beyond it the back flanks come into contact.
    pub backlash_um: f64,
    /// The sun gear (external).
    pub sun: Gear,
    /// One planet gear (all planets are identical).
    pub planet: Gear,
    /// The ring gear (internal).
    pub ring: Gear,
}

/// One gear of the set.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gear {
    /// Number of teeth z [-].
    pub teeth: u32,
    /// Face width b [mm]. A mesh uses the narrower of its two gears.
    pub face_width_mm: f64,
    /// Profile shift coefficient x [-] (DIN 3960 / ISO 21771 sign convention; for the
    /// internal ring a positive x moves the profile towards the gear axis and thickens the
    /// ring tooth). Absent: solved from the working centre distance.
    pub profile_shift: Option<f64>,
    /// Mass of the body [kg].
    pub mass_kg: f64,
    /// Polar moment of inertia about the gear axis [kg m^2].
    pub inertia_kg_m2: f64,
    /// Bore radius of an external gear, or outer rim radius of the internal ring [mm];
    /// used by the fillet-foundation compliance (Sainsot et al. 2004).
    pub body_radius_mm: f64,
}

/// Number and placement of the planets.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Planets {
    /// Number of planets N [-]; 3 to 8.
    pub count: u32,
    /// Angular positions psi_n of the planets in the carrier frame [deg], counter-clockwise
    /// from the x axis. Absent: equally spaced, psi_n = 360 (n - 1) / N.
    pub angles_deg: Option<Vec<f64>>,
}

/// How the time-varying mesh stiffness enters the dynamics.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessModel {
    /// Fourier series of the energy-method curve with `harmonics` terms (paper Eq. 8).
    #[default]
    Fourier,
    /// The energy-method curve itself, as a periodic table with interpolation.
    Table,
    /// The mean of the energy-method curve, constant in time.
    Mean,
}

/// Gear mesh stiffness and damping.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Mesh {
    /// Angle-domain stiffness model: "fourier", "table" or "mean".
    pub stiffness_model: StiffnessModel,
    /// Number of Fourier harmonics l of the fitted stiffness (paper: 100).
    pub harmonics: usize,
    /// Number of energy-method evaluations per mesh cycle [-].
    pub samples_per_cycle: usize,
    /// Include the foundation compliance of the internal (ring-planet) pair too. The paper
    /// leaves it out (Hertz, bending, shear and axial only).
    pub internal_foundation: bool,
    /// Mesh damping ratio xi_g of Eq. (15) [-]; the paper quotes 0.03-0.17.
    pub damping_ratio: f64,
    /// Constant sun-planet mesh stiffness [N/m]; when given it replaces the energy method.
    pub sun_planet_stiffness_n_per_m: Option<f64>,
    /// Constant ring-planet mesh stiffness [N/m]; when given it replaces the energy method.
    pub ring_planet_stiffness_n_per_m: Option<f64>,
}

/// Mesh errors of Eq. (14): a mesh-frequency error per pair and once-per-revolution
/// (runout) errors of planet, sun and ring. Amplitudes along the line of action.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshError {
    /// Mesh-frequency error amplitude of the sun-planet pairs E_spn [um].
    pub sun_planet_mesh_um: f64,
    /// Its initial phase zeta_s [deg].
    pub sun_planet_mesh_phase_deg: f64,
    /// Mesh-frequency error amplitude of the ring-planet pairs E_rpn [um].
    pub ring_planet_mesh_um: f64,
    /// Its initial phase zeta_r [deg].
    pub ring_planet_mesh_phase_deg: f64,
    /// Runout (accumulated pitch) error of each planet E_pn [um].
    pub planet_runout_um: f64,
    /// Initial phase eta_n of the planet runout, per planet or one for all [deg].
    pub planet_runout_phase_deg: Vec<f64>,
    /// Runout error of the sun E_s [um].
    pub sun_runout_um: f64,
    /// Initial phase eta_s of the sun runout [deg].
    pub sun_runout_phase_deg: f64,
    /// Runout error of the ring E_r [um].
    pub ring_runout_um: f64,
    /// Initial phase eta_r of the ring runout [deg].
    pub ring_runout_phase_deg: f64,
}
