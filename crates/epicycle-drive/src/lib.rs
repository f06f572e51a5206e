//! # epicycle-drive
//!
//! The electrical half of the drive chain, usable on its own: a three-phase squirrel-cage
//! induction motor ([`MotorModel`], `motor.rs`), rotor-flux-oriented control ([`Rfoc`]) and
//! V/f (`control.rs`), space-vector PWM (`svpwm.rs`), a switch-level inverter with
//! antiparallel diodes, dead time and open-switch faults ([`Inverter`], [`Fault`];
//! `inverter.rs`, `fault.rs`), the selectable supplies and the embeddable [`DriveChain`]
//! (`supply.rs`), and a [`Harness`] that puts the motor on an inertia with a load torque
//! (`harness.rs`).
//!
//! Parameters come from [`epicycle_params`] in user units (mH, us, rpm) and are converted to
//! SI once, when a model is built. Everything inside is SI: V, A, Wb, ohm, H, s, rad/s, N m.
//!
//! Embedding: a [`DriveChain`] owns the four electrical states
//! `[i_s_alpha, i_s_beta, psi_r_alpha, psi_r_beta]` and takes the shaft speed as an input;
//! its `rhs` returns the electromagnetic torque. A coupled model concatenates these
//! states with its own and forwards `next_event`, `on_event`, `guards` and `on_guard`
//! (see [`Harness`], which does exactly that for a rigid inertia).
//!
//! ```
//! use epicycle_drive::{Harness, SupplyKind};
//! let cfg = epicycle_params::Checked::default();
//! let mut h = Harness::new(&cfg, SupplyKind::Grid, vec![]).unwrap();
//! h.fixed_speed = Some(1450.0 * std::f64::consts::PI / 30.0);
//! let (rec, _) = h.run(0.0, 0.05, 1e-5, 1e-3);
//! assert!(rec.last().unwrap().out.torque.is_finite());
//! ```
//!
//! See `docs/drive.md` for the equations, the errata against the paper and the defaults.

// Index loops over the three phases and the state vector read like the equations.
#![allow(clippy::needless_range_loop)]

mod control;
mod error;
mod fault;
mod harness;
mod inverter;
mod motor;
mod supply;
mod svpwm;

pub use control::{FocSignals, GainSet, Rfoc};
pub use epicycle_params::SupplyKind;
pub use error::DriveError;
pub use fault::{Fault, FaultSwitch, OpenSwitch, parse_faults};
pub use harness::{Harness, Sample};
pub use inverter::{Inverter, LegMode, SwitchHealth, Terminal};
pub use motor::{MotorModel, SteadyState, phase_currents};
pub use supply::{DriveChain, DriveOutputs};
