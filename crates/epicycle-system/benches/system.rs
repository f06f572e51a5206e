//! The coupled chain's pieces: one multirate step of the full model (switch-level
//! inverter, RFOC, 18-DOF gearbox), the same step with the recorder's snapshot, and the
//! recorder's anti-alias decimator.

use epicycle_params::Config;
use epicycle_system::Scenario;
use epicycle_system::internals::Decimator;
use epicycle_system::internals::Multirate;
use epicycle_system::internals::Snapshot;
use epicycle_system::internals::{Analog, Stages};
use epicycle_system::internals::{build, initial_state};

fn main() {
    divan::main();
}

fn steady() -> Scenario {
    Scenario::built_in("steady-1200")
        .expect("built in")
        .expect("valid")
}

/// One regular step (9.77 us) of the multirate scheme, without and with the snapshot and
/// the recorder's analog filter.
#[divan::bench(args = [false, true])]
fn multirate_step(b: divan::Bencher, record: bool) {
    let s = steady();
    let mut train = build(&Config::default(), &s).expect("builds");
    let (mut x, _) = initial_state(&mut train, &s);
    let (h, _) = s.step_plan();
    let mut m = Multirate::new(&train, h);
    let mut snap = Snapshot::default();
    let mut analog = Analog::for_output_rate(s.output.sample_rate_hz);
    let stages = Stages::default();
    let mut t = 0.0;
    b.bench_local(|| {
        let a = record.then_some((&mut analog, &stages));
        t = m.step(&mut train, t, h, &mut x, record.then_some(&mut snap), a);
        divan::black_box(&x);
    });
}

/// Eight input rows of the decimator (37 channels, factor 8): one output row.
#[divan::bench(sample_count = 1000)]
fn decimator_one_output_37_channels(b: divan::Bencher) {
    let mut d = Decimator::new(8, 37);
    let row: Vec<f64> = (0..37).map(|i| i as f64).collect();
    let mut sum = 0.0;
    b.bench_local(|| {
        for _ in 0..8 {
            d.push(divan::black_box(&row), |o: &[f64]| sum += o[0]);
        }
    });
    divan::black_box(sum);
}
