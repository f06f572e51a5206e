//! Physics tests of the drive alone (motor on an inertia, no gearbox).
//!
//! One module per behaviour; the shared helpers in `common`.

mod common;

mod allocation;
mod config;
mod faults;
mod foc;
mod grid;
mod modulation;
