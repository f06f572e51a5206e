//! # epicycle-gear
//!
//! Involute spur gears of a planetary stage, from the parameter file to what the dynamic
//! model evaluates at every step. Everything is at the crate root; the modules (named in
//! the first column) are private.
//!
//! | module | content |
//! |---|---|
//! | `geometry` | the tooth system, each gear (ISO 21771 / DIN 3960; the internal ring included), the sun-planet and ring-planet pairs (working pressure angle, centre distance, path of contact, contact ratio) and the planetary checks (coaxiality, assembly, neighbouring planets, undercut, interference, pointed tips): [`ToothSystem`], [`GearGeometry`], [`MeshPair`], [`PlanetarySet`]; the set's kinematics with the ring fixed ([`PlanetarySet::carrier_speed`], [`PlanetarySet::mesh_frequency`], the planet-pass and local tooth fault frequencies) are `epicycle_analysis::GearTeeth`'s, for the set's [`PlanetarySet::gear_teeth`] |
//! | `involute` | the involute function [`inv`] (and its inverse, used by the geometry) |
//! | `profile`, `stiffness`, `foundation` | mesh stiffness along the line of action by the potential energy method (Hertz, bending, shear, axial compression of both teeth, the fillet foundation of Sainsot et al. 2004); teeth whose root circle lies inside the base circle are handled: [`ToothBeam`], [`EnergyMethod`], [`sun_planet_method`], [`ring_planet_method`], [`mesh_stiffness`] (with a memo of the last gear sets, [`clear_stiffness_memo`]), [`MeshStiffnessCurve`], [`StiffnessOptions`] |
//! | `tooth_fault` | local tooth faults (root crack, uniform or with the parabolic front along the face width, past the centreline too; spall; chipped tip corner; missing tooth), their checks, and through [`EnergyMethod::damaged_pair`], `engagement` and `damaged_mesh_stiffness` the stiffness of a pair with a damaged tooth (Tian 2004; Wu, Zuo and Parey 2008; Chen and Shao 2011; Chaari et al. 2008): [`ToothDamage`], [`CrackFront`], [`DamagedPair`], [`Engagement`] |
//! | `fourier` | the angle-domain models used in simulation: a Fourier series (Eq. 8) with its R^2 (Eq. 9), and periodic tables with interpolation, cheap to evaluate: [`FourierSeries`], [`PeriodicTable`], [`Interpolation`], [`MeshStiffnessModel`] |
//! | `phasing` | mesh phases between planets (Parker and Lin 2004) and between the sun and ring meshes of one planet ([`MeshPhases`]); when a given tooth is in which mesh ([`tooth_engagements`]); the planet angles that assemble ([`assembling_angles_deg`]) |
//! | `mesh_error` | the mesh errors of Eq. (14) as functions of rotation angles: [`MeshErrors`], [`Harmonic`] |
//! | `trig` | table-based sine and cosine for the right-hand sides ([`FastTrig`]), two-lane arithmetic ([`F64x2`]) and a libm-free [`floor`] |
//! | `memo` | the process-wide memo of costly values ([`Memo`]; the mesh stiffness of the last gear sets), copied out bit for bit |
//!
//! Units are SI inside (m, rad, N/m); the parameter file's mm and degrees are converted
//! once, in [`PlanetarySet::from_params`].

mod foundation;
mod fourier;
mod geometry;
mod involute;
mod memo;
mod mesh_error;
mod phasing;
mod profile;
mod stiffness;
mod tooth_fault;
mod trig;

pub use fourier::{FourierSeries, Interpolation, MeshStiffnessModel, PeriodicTable};
pub use geometry::{GearGeometry, Kind, MeshPair, PairKind, PlanetarySet, ToothSystem};
pub use involute::inv;
pub use memo::Memo;
pub use mesh_error::{Harmonic, MeshErrors};
pub use phasing::{
    MeshPhases, MeshSide, ToothEngagement, ToothOf, assembling_angles_deg, sun_phase0,
    tooth_engagements,
};
pub use profile::{ToothBeam, ToothCompliance, closed_form_compliance};
pub use stiffness::{
    EnergyMethod, MeshStiffnessCurve, PairCompliance, PairStiffness, StiffnessOptions,
    clear_stiffness_memo, compute_mesh_stiffness, mesh_stiffness, ring_planet_method,
    sun_planet_method, sun_planet_model,
};
pub use tooth_fault::{CrackFront, DamagedPair, Engagement, ToothDamage};
pub use trig::{F64x2, FastTrig, Mask2, floor};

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
