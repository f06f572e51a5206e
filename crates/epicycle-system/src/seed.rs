//! Seeds: which realisation of the random quantities a run takes.
//!
//! A seed selects the initial phases of the mesh errors and runouts of Eq. (14), and
//! nothing else (amplitudes, geometry, the drive and the solver are the parameter file's):
//!
//! - seed 0 (the default) keeps the parameter file's phases, so every built-in scenario
//!   and every run made before seeds existed is unchanged, bit for bit;
//! - seed s > 0 draws them, uniform in [0, 360) deg, from ChaCha8 seeded with s
//!   (`rand_chacha::ChaCha8Rng::seed_from_u64`, portable across machines), in this order:
//!   `mesh_error.sun_planet_mesh_phase_deg` (zeta_s), `ring_planet_mesh_phase_deg`
//!   (zeta_r), `sun_runout_phase_deg` (eta_s), `ring_runout_phase_deg` (eta_r), then
//!   `planet_runout_phase_deg` (eta_n), one per planet (`planets.count` of them).
//!
//! Each phase is `360 (x >> 11) 2^-53` deg for the generator's next 64-bit word x. The
//! drawn phases replace the file's in the run's parameters, so `run.json` lists the
//! phases the run used, and the same scenario, parameter file and seed make the same run.

use epicycle_params::Config;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};

/// The parameters of a run with seed `seed`: `config` itself for seed 0, else `config`
/// with the phases of its mesh errors and runouts drawn from the seed (see the module).
pub fn seeded(config: &Config, seed: u64) -> Config {
    let mut c = config.clone();
    if seed == 0 {
        return c;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut phase = || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64) * 360.0;
    let e = &mut c.mesh_error;
    e.sun_planet_mesh_phase_deg = phase();
    e.ring_planet_mesh_phase_deg = phase();
    e.sun_runout_phase_deg = phase();
    e.ring_runout_phase_deg = phase();
    e.planet_runout_phase_deg = (0..c.planets.count).map(|_| phase()).collect();
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seed_zero_keeps_the_file_and_others_draw_reproducible_phases() {
        let base = epicycle_params::ConfigSource::builtin().parse().unwrap();
        assert_eq!(seeded(&base, 0), base);
        let a = seeded(&base, 1);
        let e = &a.mesh_error;
        assert_eq!(
            a,
            seeded(&base, 1),
            "a seed gives the same phases every time"
        );
        assert_ne!(a.mesh_error, seeded(&base, 2).mesh_error);
        assert_eq!(e.planet_runout_phase_deg.len(), base.planets.count as usize);
        let all = [
            e.sun_planet_mesh_phase_deg,
            e.ring_planet_mesh_phase_deg,
            e.sun_runout_phase_deg,
            e.ring_runout_phase_deg,
        ];
        for p in all.iter().chain(&e.planet_runout_phase_deg) {
            assert!((0.0..360.0).contains(p), "{p}");
        }
        // Only the phases move: amplitudes and everything else are the file's.
        let mut back = a.clone();
        back.mesh_error = base.mesh_error.clone();
        assert_eq!(back, base);
        assert_eq!(e.planet_runout_um, base.mesh_error.planet_runout_um);
        // The drawn phases pass the parameter rules (one phase per planet).
        assert!(a.check().is_empty());
    }
}
