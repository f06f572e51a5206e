//! # epicycle-gear
//!
//! Involute spur gears of a planetary stage, from the parameter file to what the dynamic
//! model evaluates at every step:
//!
//! - [`geometry`]: the tooth system, each gear (ISO 21771 / DIN 3960; the internal ring
//!   included), the sun-planet and ring-planet pairs (working pressure angle, centre
//!   distance, path of contact, contact ratio) and the planetary checks (coaxiality,
//!   assembly, neighbouring planets, undercut, interference, pointed tips), and the set's
//!   kinematics with the ring fixed (`PlanetarySet::carrier_speed`, `mesh_frequency`, the
//!   planet-pass and local tooth fault frequencies);
//! - [`profile`] and [`stiffness`]: mesh stiffness along the line of action by the
//!   potential energy method (Hertz, bending, shear, axial compression of both teeth, the
//!   fillet foundation of Sainsot et al. 2004 in [`foundation`]); teeth whose root circle
//!   lies inside the base circle are handled;
//! - [`tooth_fault`]: local tooth faults (root crack, uniform or with the parabolic front
//!   along the face width, past the centreline too; spall; chipped tip corner; missing
//!   tooth), their checks, and through [`stiffness::EnergyMethod::damaged_pair`],
//!   `engagement` and `damaged_mesh_stiffness` the stiffness of a pair with a damaged
//!   tooth (Tian 2004; Wu, Zuo and Parey 2008; Chen and Shao 2011; Chaari et al. 2008);
//! - [`fourier`]: the angle-domain models used in simulation: a Fourier series (Eq. 8)
//!   with its R^2 (Eq. 9), and periodic tables with interpolation, cheap to evaluate;
//! - [`phasing`]: mesh phases between planets (Parker and Lin 2004) and between the sun and
//!   ring meshes of one planet;
//! - [`mesh_error`]: the mesh errors of Eq. (14) as functions of rotation angles;
//! - [`trig`]: table-based sine and cosine for the right-hand sides;
//! - [`memo`]: the process-wide memo of costly values (the mesh stiffness of the last gear
//!   sets), copied out bit for bit.
//!
//! Units are SI inside (m, rad, N/m); the parameter file's mm and degrees are converted
//! once, in [`PlanetarySet::from_params`].

pub mod foundation;
pub mod fourier;
pub mod geometry;
pub mod involute;
pub mod memo;
pub mod mesh_error;
pub mod phasing;
pub mod profile;
pub mod stiffness;
pub mod tooth_fault;
pub mod trig;

pub use fourier::{FourierSeries, MeshStiffnessModel, PeriodicTable};
pub use geometry::{GearGeometry, Kind, MeshPair, PairKind, PlanetarySet, ToothSystem};
pub use mesh_error::MeshErrors;
pub use phasing::{MeshPhases, assembling_angles_deg};
pub use stiffness::{MeshStiffnessCurve, StiffnessOptions};
pub use tooth_fault::{CrackFront, DamagedPair, Engagement, ToothDamage};
pub use trig::FastTrig;

use epicycle_params::FieldError;

/// Why a gear set cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GearError {
    /// A parameter breaks a geometric rule; the field and the fix are named.
    #[error(transparent)]
    Invalid(#[from] FieldError),
}

impl GearError {
    /// The field error inside.
    pub fn field(&self) -> &FieldError {
        match self {
            GearError::Invalid(f) => f,
        }
    }
}
