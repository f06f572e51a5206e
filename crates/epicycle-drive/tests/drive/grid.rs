//! The motor on the grid against its equivalent circuit.

use crate::common::*;

#[test]
fn torque_and_current_match_the_equivalent_circuit() {
    let cfg = Config::default();
    let f = cfg.drive.grid.frequency_hz;
    let vph = cfg.drive.grid.line_voltage_v / 3f64.sqrt();
    for s in [0.01, 0.03, 0.06, 0.15, 0.5] {
        let mut h = Harness::new(&checked(&cfg), SupplyKind::Grid, vec![]).unwrap();
        let w_sync = 2.0 * PI * f / cfg.motor.pole_pairs as f64;
        h.fixed_speed = Some((1.0 - s) * w_sync);
        let (rec, _) = h.run(0.0, 1.2, 1e-5, 1e-4);
        let w = window(&rec, 1.0, 1.2);
        let te = mean(w.iter().map(|r| r.out.torque));
        let irms = mean(w.iter().map(|r| r.out.i_abc[0].powi(2))).sqrt();
        let ss = h.chain.motor.steady_state(vph, f, s);
        let et = (te - ss.torque) / ss.torque;
        let ei = (irms - ss.stator_current_rms) / ss.stator_current_rms;
        eprintln!(
            "slip {s}: T {te:.4} vs {:.4} N m ({et:+.2e}), I {irms:.4} vs {:.4} A ({ei:+.2e})",
            ss.torque, ss.stator_current_rms
        );
        assert!(et.abs() < 0.01 && ei.abs() < 0.01);
    }
}
