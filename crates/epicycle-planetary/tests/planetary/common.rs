//! What the behaviours share: the clean test gearbox, a model built from a checked
//! configuration, the driver's run at the paper's operating point, and from `epicycle-testkit` the
//! counting allocator (installed here for the whole binary) and the strongest-line finder.

use epicycle_params::{Config, StiffnessModel};
use epicycle_planetary::{Input, Integrator, PlanetaryError, PlanetaryModel, Run};

/// The model of `c`, refused like every caller refuses it: the parameter file's rules
/// first (the first broken rule), then what needs the gear set.
pub fn build(c: &Config) -> Result<PlanetaryModel, PlanetaryError> {
    let c = c
        .clone()
        .checked()
        .map_err(|e| PlanetaryError::Invalid(e.into_iter().next().expect("a rule")))?;
    PlanetaryModel::from_config(&c)
}

/// The paper's gearbox with constant (mean) mesh stiffness, no errors and no gravity.
pub fn clean_config() -> Config {
    let mut c = Config::default();
    c.mesh.stiffness_model = StiffnessModel::Mean;
    c.supports.gravity_m_per_s2 = 0.0;
    without_mesh_errors(&mut c);
    c
}

/// `c` with every mesh error and runout amplitude zero.
pub fn without_mesh_errors(c: &mut Config) {
    for e in [
        &mut c.mesh_error.sun_planet_mesh_um,
        &mut c.mesh_error.ring_planet_mesh_um,
        &mut c.mesh_error.planet_runout_um,
        &mut c.mesh_error.sun_runout_um,
        &mut c.mesh_error.ring_runout_um,
    ] {
        *e = 0.0;
    }
}

/// The study driver's run of the paper's operating point: the sun held at `speed`
/// [rad/s] by a stiff spring, 12 N m on the carrier, 1.2 s of RK4 at `step` [s], every
/// `every`-th step recorded.
pub fn paper_run(speed: f64, step: f64, every: usize) -> Run {
    Run {
        input: Input::Speed {
            speed,
            stiffness: 2e4,
            damping: 5.0,
        },
        carrier_torque: -12.0,
        duration: 1.2,
        step,
        every,
        integrator: Integrator::Rk4,
    }
}

#[global_allocator]
static GLOBAL: epicycle_testkit::alloc::CountingAlloc = epicycle_testkit::alloc::CountingAlloc;

pub use epicycle_testkit::lines::strongest_line;
