//! # epicycle-planetary
//!
//! The lumped-parameter translational-torsional model of a simple planetary stage (paper
//! Sect. 3.1): carrier, ring, sun and N planets, each with two translations in the frame
//! that rotates with the carrier and one rotation, 3 (N + 3) degrees of freedom.
//!
//! - `state.rs`: the layout of the state vector (one place): [`CARRIER`], [`RING`],
//!   [`SUN`], [`planet`], the coordinates [`X`], [`Y`], [`THETA`] and [`pos`];
//! - `model.rs`: [`PlanetaryModel`], the equations of motion: the right-hand side in three
//!   stages (planet pass with the meshes and planet bearings, supports and sun bearing,
//!   accelerations), mesh errors evaluated at the actual rotation angles, rotating-frame
//!   inertial terms with the carrier's actual speed, gravity, the ports through which the
//!   drive chain applies its torques, energies, and the start states
//!   [`PlanetaryModel::rest`] and [`PlanetaryModel::rigid_rotation`]; it is built from a
//!   configuration whose rules have passed, [`epicycle_params::Checked`];
//! - `mesh.rs`: where the mesh forces are: [`sun_planet_deflection`],
//!   [`ring_planet_deflection`], the contact law [`mesh_force`] (time-varying stiffness,
//!   contact loss, back-flank contact), and their two-lane form used by the right-hand side
//!   (lane 0 sun-planet, lane 1 ring-planet);
//! - `faults.rs`: damaged teeth in the meshes ([`PlanetFaults`]): the pair that holds a
//!   damaged tooth, when it is in contact (the tooth's own kinematic period) and its
//!   stiffness then ([`check_gear_fault`], [`damage_of`], [`damaged_meshes`]);
//! - `bearing.rs`: the sun's nonlinear Hertz bearing ([`HertzBearing`], Eqs. 10-13), with
//!   local defects of the races and balls ([`BearingDefect`], Sawalhi and Randall 2008) and
//!   its kinematic fault frequencies;
//! - `modal.rs`: natural frequencies, mode shapes and types ([`modes`], Lin and Parker
//!   1999), Campbell diagram data ([`campbell`]);
//! - `operating_point.rs`: static deflections under a steady torque and speed
//!   ([`operating_point`], the drive chain's start state).
//!
//! Kinematic speeds and frequencies (carrier speed, mesh frequency, fault frequencies) are
//! those of the gear set, [`epicycle_gear::PlanetarySet`].
//!
//! Behind features, not part of the simulation:
//!
//! - `study`: `driver.rs`, a mechanical test driver (`simulate` a `Run`: the gearbox alone
//!   with a prescribed `Input` speed or torque and a load torque, fixed-step RK4 or its
//!   exponential variant, `Integrator`), and `fast_modes.rs`, the modes too fast for the
//!   step propagated exactly (`FastModes`, the linear part of the exponential integrator);
//!   used by the example `integrator_study` and the tests;
//! - `reference` (and the crate's unit tests): `reference.rs`, the scalar reference model
//!   (`Reference`) the right-hand side is tested against to rounding, with the
//!   comparison's helper `flatten`.
//!
//! The crate's own tests and examples turn both features on (a dev-dependency on the
//! crate itself), so `cargo test` runs them; a build of the simulator does not.
//!
//! The right-hand side [`PlanetaryModel::rhs`] never allocates.

mod bearing;
#[cfg(feature = "study")]
mod driver;
#[cfg(feature = "study")]
mod fast_modes;
mod faults;
mod mesh;
mod modal;
mod model;
mod operating_point;
#[cfg(any(test, feature = "reference"))]
mod reference;
mod state;

pub use bearing::{BearingDefect, BearingDefectKind, BearingForce, DefectProfile, HertzBearing};
pub use faults::{DamagedPair, PlanetFaults, check_gear_fault, damage_of, damaged_meshes};
pub use mesh::{mesh_energy, mesh_force, ring_planet_deflection, sun_planet_deflection};
pub use modal::{
    C64, Campbell, ModalAnalysis, Mode, ModeKind, ModesAtSpeed, campbell, frequencies_at_speed,
    linearised, mac, mass_matrix, modes, modes_at_speed, normal_modes, stiffness_matrix,
    track_modes,
};
pub use model::{Outputs, PlanetGeometry, PlanetaryModel, Ports};
pub use operating_point::{OperatingPoint, operating_point};
pub use state::{CARRIER, RING, SUN, THETA, X, Y, body_name, coordinate_names, planet, pos};

#[cfg(feature = "study")]
pub use driver::{Input, Integrator, Record, Run, relative_rms_error, simulate};
#[cfg(feature = "study")]
pub use fast_modes::{FAST_OMEGA_H, FastModes, ModalWork, Stage, linear_part, phi_functions};
#[cfg(any(test, feature = "reference"))]
pub use reference::{Reference, flatten};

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
