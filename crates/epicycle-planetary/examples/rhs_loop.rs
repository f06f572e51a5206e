//! Evaluate the right-hand side many times (for instruction-count profiling:
//! `valgrind --tool=callgrind target/release/examples/rhs_loop`).

use epicycle_params::Config;
use epicycle_planetary::driver::rigid_rotation;
use epicycle_planetary::{PlanetaryModel, Ports};

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    let m = PlanetaryModel::from_config(&Config::default()).expect("default config");
    let mut x = rigid_rotation(&m, 62.8);
    x[3 * 2 + 1] = -1e-6;
    let mut dx = vec![0.0; m.state_len()];
    let mut acc = 0.0;
    for i in 0..n {
        x[3 * 2 + 2] = 62.8 * i as f64 * 1e-5;
        m.rhs(
            &x,
            Ports {
                sun_torque: 2.0,
                carrier_torque: -12.0,
            },
            &mut dx,
            None,
        );
        acc += dx[30];
    }
    println!("{acc:e}");
}
