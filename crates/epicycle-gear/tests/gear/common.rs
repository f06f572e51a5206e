//! What the tests of the gear crate share: the imports and the small helpers.

pub use epicycle_gear::{MeshPhases, PlanetarySet};
pub use epicycle_gear::{ToothBeam, closed_form_compliance};
pub use epicycle_gear::{mesh_stiffness, sun_planet_method};
pub use epicycle_params::{Config, load_str};

pub fn paper_set() -> (Config, PlanetarySet) {
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).expect("the paper's set is valid");
    (cfg, set)
}

pub fn set_of(text: &str) -> Result<PlanetarySet, epicycle_gear::GearError> {
    let cfg = load_str(text, "t.toml").expect("parameters parse");
    PlanetarySet::from_params(&cfg.gear, &cfg.planets)
}

/// The parameters of the file `text` and their gear set, which must be valid.
pub fn valid_set_of(text: &str) -> (Config, PlanetarySet) {
    let cfg = load_str(text, "t.toml").expect("parameters parse");
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).expect("a valid gear set");
    (cfg, set)
}
