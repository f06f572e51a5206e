//! One right-hand-side evaluation of the 18-DOF model of the paper's gearbox: time-varying
//! stiffness (Fourier model), mesh errors and the nonlinear sun bearing.

use epicycle_params::{Checked, Config};
use epicycle_planetary::{PlanetaryModel, Ports};

fn main() {
    divan::main();
}

fn bench_rhs(b: divan::Bencher, cfg: &Config) {
    bench_model(
        b,
        PlanetaryModel::from_config(&cfg.clone().checked().unwrap()).unwrap(),
    );
}

fn bench_model(b: divan::Bencher, m: PlanetaryModel) {
    let mut x = m.rigid_rotation(62.8);
    // Some deflection so that meshes and bearing balls are loaded.
    x[3 * 2 + 1] = -1e-6;
    for n in 0..3 {
        x[3 * (3 + n) + 2] -= 1e-6;
    }
    let mut dx = vec![0.0; m.state_len()];
    let mut t = 0.0;
    b.bench_local(|| {
        t += 1e-5;
        x[3 * 2 + 2] = 62.8 * t;
        m.rhs(
            divan::black_box(&x),
            Ports {
                sun_torque: 2.0,
                carrier_torque: -12.0,
            },
            &mut dx,
            None,
        );
        divan::black_box(&dx);
    });
}

#[divan::bench]
fn rhs_18_dof(b: divan::Bencher) {
    bench_rhs(b, &Config::default());
}

/// The same without the Hertz bearing (the sun on linear springs): the bearing's share.
#[divan::bench]
fn rhs_18_dof_without_hertz_bearing(b: divan::Bencher) {
    let mut cfg = Config::default();
    cfg.sun_bearing.model = epicycle_params::BearingModel::None;
    cfg.supports.sun.kx_n_per_m = 1e8;
    cfg.supports.sun.ky_n_per_m = 1e8;
    bench_rhs(b, &cfg);
}

fn bench_defects(b: divan::Bencher, defects: Vec<epicycle_planetary::BearingDefect>) {
    let m = PlanetaryModel::from_config(&Checked::default())
        .unwrap()
        .with_sun_bearing_defects(defects, "bearing_faults")
        .unwrap();
    bench_model(b, m);
}

/// With an outer-race defect on the sun bearing: the defect's share.
#[divan::bench]
fn rhs_18_dof_with_outer_race_defect(b: divan::Bencher) {
    use epicycle_planetary::BearingDefect;
    bench_defects(b, vec![BearingDefect::outer_race(-1.5, 1e-3, 2e-5)]);
}

/// With one defect of each kind on the sun bearing (outer race, inner race, ball).
#[divan::bench]
fn rhs_18_dof_with_bearing_defects(b: divan::Bencher) {
    use epicycle_planetary::BearingDefect;
    bench_defects(
        b,
        vec![
            BearingDefect::outer_race(-1.5, 1e-3, 2e-5),
            BearingDefect::inner_race(0.3, 1e-3, 2e-5),
            BearingDefect::rolling_element(4, 1.0, 1e-3, 2e-5),
        ],
    );
}
