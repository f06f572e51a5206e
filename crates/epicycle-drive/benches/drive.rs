//! Cost of the drive alone: RFOC + SVPWM + switch-level inverter + motor on an inertia,
//! fixed-step RK4 at 1e-5 s with the switching instants as events.
//!
//! `cargo bench -p epicycle-drive`. Simulated seconds per wall second = 0.1 / (time of
//! `simulate_0_1_s`).

use divan::{Bencher, black_box};
use epicycle_drive::{Harness, SupplyKind};
use epicycle_solver::{Hybrid, Rk4};
use std::f64::consts::PI;

const DIM: usize = Harness::DIM;

fn main() {
    divan::main();
}

fn harness(supply: SupplyKind) -> Harness {
    let cfg = epicycle_params::Checked::default();
    let mut h = Harness::new(&cfg, supply, vec![]).unwrap();
    h.speed_steps = vec![(0.0, 1200.0 * PI / 30.0)];
    h.load_steps = vec![(0.0, 2.0)];
    h
}

/// The drive after 0.05 s at 1200 rpm (past the start transient).
fn settled(mut h: Harness) -> (Harness, [f64; DIM]) {
    let mut x = h.start(1200.0 * PI / 30.0);
    let mut rk = Rk4::new(DIM, 3, 1e-5);
    rk.advance(&mut h, 0.0, &mut x, 0.05);
    (h, x)
}

/// 0.1 s of simulated time at 1200 rpm, 2 N m (10 kHz PWM, h = 1e-5 s).
#[divan::bench(args = [SupplyKind::FocSwitching, SupplyKind::FocAveraged], sample_count = 10)]
fn simulate_0_1_s(b: Bencher, supply: SupplyKind) {
    b.bench_local(|| {
        let mut h = harness(supply);
        let mut x = h.start(1200.0 * PI / 30.0);
        let mut rk = Rk4::new(DIM, 3, 1e-5);
        rk.advance(&mut h, 0.0, &mut x, 0.1);
        black_box(x)
    });
}

/// One right-hand-side evaluation (switch-level stage, all legs switch-clamped).
#[divan::bench]
fn rhs(b: Bencher) {
    let (h, x) = settled(harness(SupplyKind::FocSwitching));
    let mut dx = [0.0; DIM];
    b.bench_local(|| {
        h.rhs(black_box(0.05), black_box(&x), &mut dx);
        black_box(dx)
    });
}

/// One right-hand-side evaluation with phase a floating (open arm).
#[divan::bench]
fn rhs_floating_phase(b: Bencher) {
    let cfg = epicycle_params::Checked::default();
    let mut h = Harness::new(
        &cfg,
        SupplyKind::FocSwitching,
        epicycle_drive::parse_faults("a-arm@0.01").unwrap(),
    )
    .unwrap();
    h.speed_steps = vec![(0.0, 1200.0 * PI / 30.0)];
    let (h, x) = settled(h);
    let mut dx = [0.0; DIM];
    b.bench_local(|| {
        h.rhs(black_box(0.05), black_box(&x), &mut dx);
        black_box(dx)
    });
}

/// One scheduled event of the switch-level drive: find the next (PWM edge, end of dead
/// time or controller sample) and apply it (leg modes, the controller's sample and duty
/// cycles when due). The state is held fixed, so this is the event handling alone.
#[divan::bench]
fn next_event_and_apply(b: Bencher) {
    let (mut h, x0) = settled(harness(SupplyKind::FocSwitching));
    let mut x = x0;
    let mut t = 0.05;
    b.bench_local(|| {
        let te = h.next_event(t);
        x = x0;
        h.on_event(te, &mut x);
        t = te;
        black_box(&x);
    });
}
