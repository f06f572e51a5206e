//! Validation of the coupled model against the paper (Sect. 4-6): Table 3, the start-stop,
//! frequency surge and drop, load drop, inverter faults, the load series and the solver
//! convergence. Every test prints the numbers it checks (`--nocapture`); `docs/validation.md`
//! quotes them.
//!
//! One test binary, one module per behaviour:
//!
//! | module | what |
//! |---|---|
//! | [`artefacts`] | folds of the PWM lines on the solver grid, no negative stiffness from the decimation |
//! | [`common`] | the runs (cached: `OnceLock`, so each scenario is simulated once), channel windows and statistics, kinematics, spectral lines |
//! | [`table3`] | Table 3: ring vibration and stator-current lines at four speeds, equal and unequal planet spacing |
//! | [`start_stop`] | Sect. 5.1: the start-stop ramp |
//! | [`frequency_step`] | Figs. 26-27: frequency surge and drop at the current limit |
//! | [`load_drop`] | Fig. 30: the brake drops to zero |
//! | [`faults`] | Figs. 39 and 41: an open switch, an open arm |
//! | [`load_series`] | Figs. 33-34: current indices against the load |
//! | [`convergence`] | halving the solver step |
//! | [`gearbox_faults`] | gear tooth faults and sun-bearing defects: their lines in the ring envelope and the current |
//! | [`cm_on_faults`] | FM4 and NA4 of the sun-synchronous and windowed planetary averages on sun cracks |
//!
//! The signal analysis is a Hann-windowed single-frequency DFT evaluated on a fine
//! frequency grid (`epicycle_testkit::lines`), enough to locate a line to a few hundredths
//! of a hertz in a 2 s record.

mod artefacts;
mod cm_on_faults;
mod common;
mod convergence;
mod faults;
mod frequency_step;
mod gearbox_faults;
mod load_drop;
mod load_series;
mod start_stop;
mod table3;
