//! # epicycle-planetary
//!
//! The lumped-parameter translational-torsional model of a simple planetary stage (paper
//! Sect. 3.1): carrier, ring, sun and N planets, each with two translations in the frame
//! that rotates with the carrier and one rotation, 3 (N + 3) degrees of freedom.
//!
//! - [`state`]: the layout of the state vector (one place);
//! - [`model`]: [`PlanetaryModel`], the equations of motion: the right-hand side in three
//!   stages (planet pass with the meshes and planet bearings, supports and sun bearing,
//!   accelerations), mesh errors evaluated at the actual rotation angles, rotating-frame
//!   inertial terms with the carrier's actual speed, gravity, the ports through which the
//!   drive chain applies its torques, energies, and the start states
//!   [`PlanetaryModel::rest`] and [`PlanetaryModel::rigid_rotation`];
//! - [`mesh`]: where the mesh forces are: [`mesh::sun_planet_deflection`],
//!   [`mesh::ring_planet_deflection`], the contact law [`mesh::mesh_force`] (time-varying
//!   stiffness, contact loss, back-flank contact), and their two-lane form used by the
//!   right-hand side (lane 0 sun-planet, lane 1 ring-planet);
//! - [`faults`]: damaged teeth in the meshes: the pair that holds a damaged tooth, when
//!   it is in contact (the tooth's own kinematic period) and its stiffness then;
//! - [`bearing`]: the sun's nonlinear Hertz bearing (Eqs. 10-13), with local defects of the
//!   races and balls ([`BearingDefect`], Sawalhi and Randall 2008) and its kinematic fault
//!   frequencies;
//! - [`modal`]: natural frequencies, mode shapes and types (Lin and Parker 1999), Campbell
//!   diagram data;
//! - [`operating_point`]: static deflections under a steady torque and speed (the drive
//!   chain's start state).
//!
//! Kinematic speeds and frequencies (carrier speed, mesh frequency, fault frequencies) are
//! those of the gear set, [`epicycle_gear::PlanetarySet`].
//!
//! Behind features, not part of the simulation:
//!
//! - `study`: `driver`, a mechanical test driver (the gearbox alone with a prescribed input
//!   speed or torque and a load torque, fixed-step RK4 or its exponential variant), and
//!   `fast_modes`, the modes too fast for the step propagated exactly (the linear part of
//!   the exponential integrator); used by the example `integrator_study` and the tests;
//! - `reference` (and the crate's unit tests): `reference`, the scalar reference model the
//!   right-hand side is tested against to rounding, with the comparison's helpers.
//!
//! The crate's own tests and examples turn both features on (a dev-dependency on the
//! crate itself), so `cargo test` runs them; a build of the simulator does not.
//!
//! The right-hand side [`PlanetaryModel::rhs`] never allocates.

pub mod bearing;
#[cfg(feature = "study")]
pub mod driver;
#[cfg(feature = "study")]
pub mod fast_modes;
pub mod faults;
pub mod mesh;
pub mod modal;
pub mod model;
pub mod operating_point;
#[cfg(any(test, feature = "reference"))]
pub mod reference;
pub mod state;

pub use bearing::{BearingDefect, BearingDefectKind, BearingForce, DefectProfile, HertzBearing};
pub use model::{Outputs, PlanetaryModel, Ports};

/// Why a planetary model cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanetaryError {
    /// The gear set is invalid.
    #[error(transparent)]
    Gear(#[from] epicycle_gear::GearError),
    /// A parameter is out of its range.
    #[error(transparent)]
    Invalid(epicycle_params::FieldError),
}

impl PlanetaryError {
    /// The field error inside.
    pub fn field(&self) -> &epicycle_params::FieldError {
        match self {
            PlanetaryError::Gear(g) => g.field(),
            PlanetaryError::Invalid(f) => f,
        }
    }
}
