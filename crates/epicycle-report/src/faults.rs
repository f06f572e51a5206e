//! The fault frequencies of a gearbox at a speed: its local tooth faults and its sun
//! bearing's defects (what `epicycle faults` prints and `run.json` records).

use epicycle_gear::PlanetarySet;
use epicycle_planetary::HertzBearing;
use serde::Serialize;

/// One fault frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultFrequency {
    /// What strikes at it.
    pub name: &'static str,
    /// Its formula.
    pub formula: &'static str,
    /// The frequency [Hz].
    pub hz: f64,
}

/// The mesh frequency, the local tooth-fault frequencies of `set` and, with a modelled
/// sun bearing, its FTF, BPFO, BPFI and BSF, for the sun turning at `sun_hz` [Hz].
pub fn fault_frequencies(
    set: &PlanetarySet,
    bearing: Option<&HertzBearing>,
    sun_hz: f64,
) -> Vec<FaultFrequency> {
    let f = |name, formula, hz| FaultFrequency { name, formula, hz };
    let mut v = vec![
        f("mesh", "f_m = z_r f_c", set.mesh_frequency(sun_hz)),
        f("sun tooth", "N f_m / z_s", set.sun_fault_frequency(sun_hz)),
        f(
            "planet tooth, one flank",
            "f_m / z_p",
            set.planet_fault_frequency(sun_hz),
        ),
        f(
            "planet tooth, both flanks",
            "2 f_m / z_p",
            set.planet_fault_frequency_both_flanks(sun_hz),
        ),
        f(
            "ring tooth",
            "N f_m / z_r = N f_c",
            set.ring_fault_frequency(sun_hz),
        ),
    ];
    if let Some(b) = bearing {
        let r = b.fault_frequencies(sun_hz);
        v.extend([
            f("bearing cage (FTF)", "f_s (1 - d cos a / D) / 2", r.ftf_hz),
            f("outer race (BPFO)", "N_b FTF", r.bpfo_hz),
            f("inner race (BPFI)", "N_b (f_s - FTF)", r.bpfi_hz),
            f(
                "ball spin (BSF)",
                "(D / 2d) f_s (1 - (d cos a / D)^2)",
                r.bsf_hz,
            ),
        ]);
    }
    v
}
