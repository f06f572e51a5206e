//! # epicycle-planetary
//!
//! The lumped-parameter translational-torsional model of a simple planetary stage (paper
//! Sect. 3.1): carrier, ring, sun and N planets, each with two translations in the frame
//! that rotates with the carrier and one rotation, 3 (N + 3) degrees of freedom.
//!
//! - [`state`]: the layout of the state vector (one place);
//! - [`model`]: the equations of motion, mesh forces with time-varying stiffness and mesh
//!   errors evaluated at the actual rotation angles, contact loss and back-flank contact,
//!   rotating-frame inertial terms with the carrier's actual speed, supports, gravity, and
//!   the ports through which the drive chain applies its torques;
//! - [`bearing`]: the sun's nonlinear Hertz bearing (Eqs. 10-13);
//! - [`modal`]: natural frequencies, mode shapes and types (Lin and Parker 1999), Campbell
//!   diagram data;
//! - [`fast_modes`]: the modes too fast for the step, propagated exactly (the linear part
//!   of the exponential integrator);
//! - [`operating_point`]: static deflections under a steady torque and speed;
//! - [`driver`]: a mechanical test driver (prescribed input speed or torque, load torque,
//!   fixed-step RK4 or its exponential variant).
//!
//! The right-hand side [`PlanetaryModel::rhs`] never allocates.

pub mod bearing;
pub mod driver;
pub mod fast_modes;
pub mod modal;
pub mod model;
pub mod operating_point;
pub mod state;

pub use bearing::{BearingForce, HertzBearing};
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
