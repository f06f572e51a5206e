//! The right-hand side, the events and the guards never allocate: a counting global
//! allocator watches the integration of a faulted switching drive.

use crate::common::*;
use epicycle_solver::Rk4;
use epicycle_testkit::alloc::{CountingAlloc, count_allocations};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

#[test]
fn integration_does_not_allocate() {
    let mut cfg = Config::default();
    cfg.drive.dead_time_us = 2.0;
    let faults = parse_faults("a-lower@0.02,b-arm@0.04").unwrap();
    let mut h = Harness::new(&checked(&cfg), SupplyKind::FocSwitching, faults).unwrap();
    h.speed_steps = vec![(0.0, rad(1200.0))];
    h.load_steps = vec![(0.0, 2.0)];
    let mut x = h.start(rad(1200.0));
    let mut rk = Rk4::new(Harness::DIM, 3, 1e-5);
    let (_, n) = count_allocations(|| rk.advance(&mut h, 0.0, &mut x, 0.06));
    eprintln!(
        "allocations during 0.06 s of integration: {n}; {:?}",
        rk.stats
    );
    assert!(rk.stats.crossings > 0 && rk.stats.events > 0);
    assert_eq!(n, 0);
}
