//! Numerical artefacts in the recorded signals: folds of content above the solver grid's
//! Nyquist frequency onto the output band, and ringing of the decimation filter below zero
//! on quantities that cannot be negative.
//!
//! A fold is told from a line of the signal by the step: the PWM's tenth carrier
//! harmonic, 100 kHz +- k f_e, lands at 102.4 - 100 = 2.4 kHz -+ k f_e on the default grid
//! (9.766 us) and nowhere in the output band on a grid of a quarter of the step. So the
//! test reads `v_ab` (re its fundamental) and `torque_e` (re its mean) at those positions in
//! `steady-1200` and in the same run and window at the quarter step.

use crate::common::*;

/// Fold positions: 2400 Hz +- k f_e, odd k for the voltage (the carrier's even multiples
/// carry odd sidebands), multiples of 6 for the torque.
fn fold_positions(f_e: f64, ks: impl Iterator<Item = u32>) -> Vec<f64> {
    let mut f: Vec<f64> = ks
        .flat_map(|k| [2400.0 - k as f64 * f_e, 2400.0 + k as f64 * f_e])
        .filter(|f| *f > 0.0)
        .collect();
    f.dedup();
    f
}

/// The quarter-step run of `steady-1200`, the channels the test reads.
fn quarter_step() -> &'static Recording {
    static RUN: std::sync::OnceLock<Recording> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let mut s = built("steady-1200");
        s.solver.step_s /= 4.0;
        s.output.channels = ["v_ab", "torque_e", "f_supply"].map(String::from).to_vec();
        run(&s)
    })
}

/// The strongest value within +-0.5 Hz of `f` [dB re `reference`].
fn level_db(lines: &Lines, f: f64, reference: f64) -> f64 {
    let (_, a) = lines.strongest(f - 0.5, f + 0.5, 0.05, 0.01);
    20.0 * (a / reference).log10()
}

#[test]
fn no_fold_of_the_pwm_lines_is_left_in_the_voltage_and_the_torque() {
    let (full, quarter) = std::thread::scope(|sc| {
        let q = sc.spawn(quarter_step);
        (steady(2), q.join().expect("the quarter-step run"))
    });
    let f_e = mean(ch(full, "f_supply"));
    let fs = full.sample_rate_hz;
    let mut worst = f64::NEG_INFINITY;
    for (name, ks) in [
        ("v_ab", (1..=23).step_by(2).collect::<Vec<u32>>()),
        ("torque_e", (0..=24).step_by(6).collect()),
    ] {
        let (x, y) = (ch(full, name), ch(quarter, name));
        let (lx, ly) = (Lines::hann(x, fs), Lines::hann(y, fs));
        let reference = if name == "v_ab" {
            lx.line(f_e).amplitude
        } else {
            mean(x).abs()
        };
        println!("{name}: reference {reference:.6}");
        for f in fold_positions(f_e, ks.into_iter()) {
            let (a, b) = (level_db(&lx, f, reference), level_db(&ly, f, reference));
            println!("  {f:8.2} Hz: {a:7.1} dB, quarter step {b:7.1} dB");
            assert!(a < -120.0, "{name} at {f:.2} Hz: {a:.1} dB");
            worst = worst.max(a);
        }
    }
    println!("worst fold {worst:.1} dB");
}

/// The stiffness channels cannot be negative: with a missing sun tooth the mesh loses
/// the pair's stiffness over the gap (a step to the other pair's, or to zero), where the
/// linear decimation filter rang to -2.35e7 N/m. Their kernel of positive taps keeps each
/// output between the smallest and the largest value of its window.
#[test]
fn a_missing_tooth_records_no_negative_stiffness() {
    let r = crate::gearbox_faults::faulty(4);
    for c in &r.channels {
        let stiffness = c.name.contains("mesh_stiffness") || c.name.starts_with("bearing_k");
        if !stiffness {
            continue;
        }
        let x = ch(r, &c.name);
        println!("{}: min {:.4e}, max {:.4e}", c.name, min(x), max(x));
        assert!(min(x) >= 0.0, "{}: {:e}", c.name, min(x));
    }
}
