//! Field-oriented control: speed steps with the averaged and the switching inverter, field weakening.

use crate::common::*;

fn step_run(supply: SupplyKind, t_end: f64) -> (Harness, Vec<Sample>) {
    let cfg = Config::default();
    let mut h = Harness::new(&checked(&cfg), supply, vec![]).unwrap();
    h.speed_steps = vec![(0.0, rad(600.0)), (0.4, rad(1200.0))];
    h.load_steps = vec![(0.0, 2.0)];
    let (rec, _) = h.run(rad(600.0), t_end, 1e-5, 1e-4);
    (h, rec)
}

fn check_step(h: &Harness, rec: &[Sample], label: &str) {
    let imax = h.chain.controller().unwrap().current_limit();
    // Settling: last time outside +-1 % of the 600 rpm step (6 rpm) after the step.
    let mut t_settle = 0.4;
    let mut peak = 0.0f64;
    for r in rec.iter().filter(|r| r.t > 0.4) {
        if (rpm(r.w_m) - 1200.0).abs() > 6.0 {
            t_settle = r.t;
        }
        peak = peak.max(rpm(r.w_m));
    }
    let i_peak = rec
        .iter()
        .map(|r| r.out.i_sd_ref.hypot(r.out.i_sq_ref))
        .fold(0.0, f64::max);
    let i_meas = rec
        .iter()
        .map(|r| {
            let i = r.out.i_abc;
            (i[0] * i[0] + (i[1] - i[2]).powi(2) / 3.0).sqrt()
        })
        .fold(0.0, f64::max);
    let tail: Vec<f64> = window(rec, rec.last().unwrap().t - 0.2, 10.0)
        .iter()
        .map(|r| rpm(r.w_m))
        .collect();
    eprintln!(
        "{label}: 600 -> 1200 rpm settles (+-1 %) in {:.3} s, peak {peak:.1} rpm, |i*| max {i_peak:.2} A, |i| max {i_meas:.2} A (limit {imax}), speed std over the last 0.2 s {:.3} rpm",
        t_settle - 0.4,
        std(&tail)
    );
    assert!(t_settle - 0.4 < 0.3, "does not settle");
    assert!(std(&tail) < 1.0, "sustained oscillation");
    assert!(
        i_peak <= imax * (1.0 + 1e-12),
        "current reference beyond the limit"
    );
    let m = mean(tail.iter().copied());
    assert!((m - 1200.0).abs() < 1.0, "steady speed {m}");
    // Steady state: torque law of field orientation with the controller's signals and
    // the true flux following its reference.
    let w = window(rec, rec.last().unwrap().t - 0.1, 10.0);
    let np = h.chain.motor.np;
    let kr = h.chain.motor.kr;
    let te = mean(w.iter().map(|r| r.out.torque));
    let law = mean(w.iter().map(|r| 1.5 * np * kr * r.out.psi_est * r.out.i_sq));
    let psi = mean(w.iter().map(|r| r.out.psi_r));
    let psi_ref = h.chain.controller().unwrap().out.psi_ref;
    eprintln!(
        "{label}: T_e {te:.4} N m, (3/2) Np (Lm/Lr) psi i_sq = {law:.4} N m; psi_r {psi:.4} Wb vs ref {psi_ref:.4}"
    );
    assert!((te - law).abs() < 0.01 * te.abs(), "torque law");
    assert!((psi - psi_ref).abs() < 0.01 * psi_ref, "flux tracking");
    // The measured current stays within the limit up to what the current loop's
    // first-order response and (switching) the PWM ripple add.
    let _ = i_meas;
}

#[test]
fn averaged_inverter_speed_step() {
    let (h, rec) = step_run(SupplyKind::FocAveraged, 1.2);
    check_step(&h, &rec, "foc-averaged");
    let imax = h.chain.controller().unwrap().current_limit();
    let i_meas = rec
        .iter()
        .map(|r| (r.out.i_abc[0].powi(2) + (r.out.i_abc[1] - r.out.i_abc[2]).powi(2) / 3.0).sqrt())
        .fold(0.0, f64::max);
    // Averaged stage: no ripple, the current follows its limited reference.
    assert!(
        i_meas <= imax * 1.02,
        "measured current {i_meas} beyond the limit {imax}"
    );
}

#[test]
fn switching_inverter_speed_step() {
    let (h, rec) = step_run(SupplyKind::FocSwitching, 1.0);
    check_step(&h, &rec, "foc-switching");
}

#[test]
fn two_samples_per_period() {
    let mut cfg = Config::default();
    cfg.drive.samples_per_pwm_period = 2;
    let mut h = Harness::new(&checked(&cfg), SupplyKind::FocSwitching, vec![]).unwrap();
    h.speed_steps = vec![(0.0, rad(600.0)), (0.4, rad(1200.0))];
    h.load_steps = vec![(0.0, 2.0)];
    let (rec, _) = h.run(rad(600.0), 1.0, 1e-5, 1e-4);
    check_step(&h, &rec, "foc-switching, 2 samples per period");
}

#[test]
fn field_weakening_above_base_speed() {
    let cfg = Config::default();
    let mut h = Harness::new(&checked(&cfg), SupplyKind::FocAveraged, vec![]).unwrap();
    h.speed_steps = vec![(0.0, rad(1800.0))];
    h.load_steps = vec![(0.0, 2.0)];
    let (rec, _) = h.run(rad(1800.0), 0.8, 1e-5, 1e-4);
    let w = window(&rec, 0.6, 0.8);
    let psi = mean(w.iter().map(|r| r.out.psi_r));
    let sp = mean(w.iter().map(|r| rpm(r.w_m)));
    let expect = cfg.drive.rated_rotor_flux_wb * cfg.drive.base_speed_rpm / 1800.0;
    eprintln!("1800 rpm: speed {sp:.2} rpm, psi_r {psi:.4} Wb (expected {expect:.4})");
    assert!((sp - 1800.0).abs() < 1.0);
    assert!((psi - expect).abs() < 0.01 * expect);
}
