//! Cost of what the dynamic model evaluates per mesh and per right-hand side.

use epicycle_gear::{MeshErrors, MeshStiffnessModel, PlanetarySet};
use epicycle_params::Config;

fn main() {
    divan::main();
}

fn model() -> (MeshStiffnessModel, MeshErrors) {
    let cfg = Config::default();
    let set = PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap();
    let stiff = epicycle_gear::sun_planet_model(&set, &cfg.mesh);
    let errors = MeshErrors::new(
        &cfg.mesh_error,
        &set.planet_angles,
        set.sun_planet.working_pressure_angle,
        set.ring_planet.working_pressure_angle,
    );
    (stiff, errors)
}

/// Stiffness from the table plus the full Eq. (14) error, for the six meshes of one
/// right-hand side of the paper's gearbox (three planets, sun and ring mesh each), each
/// mesh computing its own sines of planet, central-gear and mesh-phase angles (the model
/// shares the first two). Divide the time by six for one mesh.
#[divan::bench(counters = [divan::counter::ItemsCount::new(6usize)])]
fn stiffness_plus_error_six_meshes(b: divan::Bencher) {
    let (k, e) = model();
    let trig = epicycle_gear::FastTrig::new();
    let mut theta = 0.1f64;
    b.bench_local(|| {
        theta += 1e-3;
        let th = divan::black_box(theta);
        let mut acc = 0.0;
        for n in 0..3 {
            for ring in [false, true] {
                let tp = th * (1.0 + 0.1 * n as f64);
                let tau = tp * 5.41 + if ring { 0.223 } else { 0.0 };
                let kk = k.eval(tau);
                let (sp, cp) = trig.sin_cos(tp);
                let (ss, cs) = trig.sin_cos(th * 0.3);
                let (sm, cm) = trig.sin_cos_cycles(tau);
                let err =
                    e.sun_mesh.at(sm, cm) + e.planet_sun[n].at(sp, cp) + e.sun_runout[n].at(ss, cs);
                acc += kk * (1e-6 - err);
            }
        }
        divan::black_box(acc)
    });
}

/// std's sin_cos, for comparison with the table-based pair.
#[divan::bench]
fn std_sin_cos(b: divan::Bencher) {
    let mut a = 0.1f64;
    b.bench_local(|| {
        a += 0.37;
        divan::black_box(divan::black_box(a).sin_cos())
    });
}

/// The table-based pair.
#[divan::bench]
fn fast_sin_cos(b: divan::Bencher) {
    let t = epicycle_gear::FastTrig::new();
    let mut a = 0.1f64;
    b.bench_local(|| {
        a += 0.37;
        divan::black_box(t.sin_cos(divan::black_box(a)))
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
