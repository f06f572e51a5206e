//! Evaluate the right-hand side many times (for instruction-count profiling:
//! `valgrind --tool=callgrind target/release/examples/rhs_loop 20000`).
//!
//! `rhs_loop N` turns only the sun between calls (the default, for instruction counts);
//! `rhs_loop N moving` advances every angle as in a simulation at 600 rpm with a 10 us
//! step, so that the stiffness tables are read where a run reads them, and prints the
//! wall time per call.

use epicycle_params::Checked;
use epicycle_planetary::{PlanetaryModel, Ports};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let moving = args.next().as_deref() == Some("moving");
    let m = PlanetaryModel::from_config(&Checked::default()).expect("default config");
    let ws = 62.8;
    let mut x = m.rigid_rotation(ws);
    x[3 * 2 + 1] = -1e-6;
    let speeds: Vec<f64> = x[m.dof()..].to_vec();
    let mut dx = vec![0.0; m.state_len()];
    let mut acc = 0.0;
    let start = std::time::Instant::now();
    for i in 0..n {
        let t = i as f64 * 1e-5;
        if moving {
            // Every body at its rigid-rotation angle (planets a little behind, so loaded).
            for b in 0..m.planets() + 3 {
                x[3 * b + 2] = speeds[3 * b + 2] * t - if b >= 3 { 1e-6 } else { 0.0 };
            }
        } else {
            x[3 * 2 + 2] = ws * t;
        }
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
    let per_call = start.elapsed().as_secs_f64() / n.max(1) as f64;
    if moving {
        println!("{:.1} ns per call", per_call * 1e9);
    }
    println!("{acc:e}");
}
