//! Cost of what the dynamic model evaluates per mesh and per right-hand side.

use epicycle_gear::{MeshErrors, MeshStiffnessModel, PlanetarySet, mesh_error::Harmonic};
use epicycle_params::Config;

fn main() {
    divan::main();
}

fn model() -> (MeshStiffnessModel, MeshErrors) {
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
    let stiff = epicycle_gear::stiffness::sun_planet_model(&set, &cfg.mesh);
    let errors = MeshErrors::new(
        &cfg.mesh_error,
        &set.planet_angles,
        set.sun_planet.working_pressure_angle,
        set.ring_planet.working_pressure_angle,
    );
    (stiff, errors)
}

/// One mesh: stiffness from the table plus the full Eq. (14) error, with the sines of the
/// planet and sun angles computed here (the model shares them between meshes).
#[divan::bench]
fn stiffness_plus_error_per_mesh(b: divan::Bencher) {
    let (k, e) = model();
    let mut theta = 0.1f64;
    b.bench_local(|| {
        theta += 1e-3;
        let tau = divan::black_box(theta * 5.41);
        let kk = k.eval(tau);
        let (sp, cp) = theta.sin_cos();
        let (ss, cs) = (theta * 0.3).sin_cos();
        let (sm, cm) = (std::f64::consts::TAU * tau).sin_cos();
        let err = e.sun_mesh.at(sm, cm) + e.planet_sun[0].at(sp, cp) + e.sun_runout[0].at(ss, cs);
        divan::black_box(kk * (1e-6 - err))
    });
}

/// The table lookup alone.
#[divan::bench]
fn stiffness_table_lookup(b: divan::Bencher) {
    let (k, _) = model();
    let mut tau = 0.0f64;
    b.bench_local(|| {
        tau += 0.0137;
        divan::black_box(k.eval(divan::black_box(tau)))
    });
}

/// The 100-harmonic series evaluated exactly (what the table replaces).
#[divan::bench]
fn fourier_series_exact(b: divan::Bencher) {
    let (k, _) = model();
    let mut tau = 0.0f64;
    b.bench_local(|| {
        tau += 0.0137;
        divan::black_box(k.series.eval(divan::black_box(tau)))
    });
}

#[allow(dead_code)]
fn _unused(_: Harmonic) {}
