//! Integration tests of the `epicycle` binary: one module per command or behaviour, the
//! helpers they share in `common`.

mod common;

mod analyze;
mod bench;
mod condition_monitoring;
mod drive;
mod faults;
mod modes;
mod output;
mod readers;
mod series;
mod simulate;
mod stiffness;
