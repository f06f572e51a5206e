//! Behaviour of the gear crate: geometry, checks, stiffness, fit, phasing.
//!
//! One module per behaviour; the shared helpers in `common`.

mod common;

mod checks;
mod errors;
mod geometry;
mod phasing;
mod stiffness;
