//! Scenario texts several crates' tests read.

/// A series over gear- and bearing-fault sets (healthy, a 1 mm sun crack, planet 2's
/// tooth 3 missing; healthy, a 1 mm x 0.05 mm outer-race defect) at one load: six runs.
pub const FAULT_SETS: &str = r#"
name = "gf"
duration_s = 0.2
speed = { points = [[0.0, 1200.0]] }
[series]
load_n_m = [12.0]
gear_faults = [[], [{ kind = "crack", gear = "sun", length_mm = 1.0 }], [{ kind = "missing", gear = "planet", planet = 2, tooth = 3 }]]
bearing_faults = [[], [{ kind = "outer-race", width_mm = 1.0, depth_mm = 0.05 }]]
"#;
