use crate::common::*;

/// Fig. 39: the lower switch of phase a opens at 1 s.
#[test]
fn one_open_switch_gives_a_half_wave_current() {
    let r = run(&built("switch-open"));
    let w = |n: &str, t0, t1| window(&r, ch(&r, n), t0, t1);
    let (ia0, ia1) = (w("i_a", 0.5, 1.0), w("i_a", 1.5, 3.0));
    let (ib0, ib1) = (w("i_b", 0.5, 1.0), w("i_b", 1.5, 3.0));
    let (ic0, ic1) = (w("i_c", 0.5, 1.0), w("i_c", 1.5, 3.0));
    let (sp0, sp1) = (
        w("motor_speed_rpm", 0.5, 1.0),
        w("motor_speed_rpm", 1.5, 3.0),
    );
    let te0 = w("torque_e", 0.5, 1.0);
    let te_jump = w("torque_e", 1.0, 1.1);
    let dev0 = te0.iter().fold(0.0f64, |m, v| m.max((v - mean(te0)).abs()));
    let dev1 = te_jump
        .iter()
        .fold(0.0f64, |m, v| m.max((v - mean(te0)).abs()));
    eprintln!(
        "Switch open | i_a min/max before {:.3}/{:.3} A, after {:.3}/{:.3} A | peak |i_b| {:.3} -> {:.3} A, |i_c| {:.3} -> {:.3} A | speed before {:.3}+-{:.3}, after mean {:.3} min {:.3} max {:.3} rpm | T_e max deviation before {:.3}, in 1.0-1.1 s {:.3} N m",
        min(ia0),
        max(ia0),
        min(ia1),
        max(ia1),
        max_abs(ib0),
        max_abs(ib1),
        max_abs(ic0),
        max_abs(ic1),
        mean(sp0),
        max_abs(&sp0.iter().map(|v| v - 1200.0).collect::<Vec<_>>()),
        mean(sp1),
        min(sp1),
        max(sp1),
        dev0,
        dev1
    );
    // Half-wave: the charge of the negative half of i_a against the positive one.
    let half = |x: &[f64]| {
        let neg: f64 = x.iter().filter(|v| **v < 0.0).map(|v| -v).sum();
        let pos: f64 = x.iter().filter(|v| **v > 0.0).sum();
        neg / pos
    };
    let (h0, h1) = (half(ia0), half(ia1));
    let late = w("motor_speed_rpm", 2.25, 3.0);
    eprintln!(
        "Switch open | negative/positive charge of i_a before {h0:.4}, after {h1:.4} | mean speed 1.5-2.25 s {:.3}, 2.25-3 s {:.3} rpm",
        mean(w("motor_speed_rpm", 1.5, 2.25)),
        mean(late)
    );
    assert!(h0 > 0.95 && h0 < 1.05);
    assert!(h1 < 0.05);
    // The small negative part is in the solver's own samples too, not a ringing of
    // the anti-alias filter: rerun the first 0.3 s after the fault at full rate.
    let mut s = built("switch-open");
    s.duration_s = 1.3;
    s.output.from_s = 1.1;
    s.output.full_rate = true;
    s.output.channels = vec!["i_a".into()];
    let full = run(&s);
    let ia_full = ch(&full, "i_a");
    eprintln!(
        "Switch open | full rate (unfiltered) i_a 1.1-1.3 s: min {:.3} max {:.3} A, negative/positive charge {:.4}",
        min(ia_full),
        max(ia_full),
        half(ia_full)
    );
    assert!(half(ia_full) < 0.05);
    assert!(max(ia1) > 2.0 * max(ia0));
    assert!(max_abs(ib1) > 1.2 * max_abs(ib0) && max_abs(ic1) > 1.2 * max_abs(ic0));
    // The speed oscillates about (a little below) its reference.
    assert!((mean(sp1) - 1200.0).abs() < 0.01 * 1200.0);
    assert!(max(sp1) > 1200.0 && min(sp1) < 1200.0);
    assert!(max(sp1) - min(sp1) > 10.0 * (max(sp0) - min(sp0)));
    assert!(dev1 > 5.0 * dev0);
}

/// Fig. 41: the whole phase a leg opens at 2 s.
#[test]
fn open_arm_loses_phase_a_and_the_speed_falls() {
    let r = run(&built("arm-open"));
    let w = |n: &str, t0, t1| window(&r, ch(&r, n), t0, t1);
    let ia = w("i_a", 2.05, 4.0);
    let sum: Vec<f64> = w("i_b", 2.05, 4.0)
        .iter()
        .zip(w("i_c", 2.05, 4.0))
        .map(|(b, c)| b + c)
        .collect();
    let sp = ch(&r, "motor_speed_rpm");
    let t = r.time();
    let t_below = (0..sp.len())
        .find(|&i| t[i] > 2.0 && sp[i] < 1100.0)
        .map(|i| t[i]);
    let vib0 = rms(w("ring_acc_y", 1.5, 2.0));
    let vib_windows = [(2.0, 2.5), (2.5, 3.0), (3.0, 3.5), (3.5, 4.0)];
    let vib: Vec<f64> = vib_windows
        .iter()
        .map(|(a, b)| rms(w("ring_acc_y", *a, *b)))
        .collect();
    let te_jump = max_abs(w("torque_e", 2.0, 2.1));
    eprintln!(
        "Arm open | mean T_e 2.0-2.2 s {:.3} N m, 2.2-2.4 s {:.3} N m | mean i_sq 2.0-2.2 s {:.3} A | mean psi_r 2.0-2.2 s {:.4} Wb (before {:.4})",
        mean(w("torque_e", 2.0, 2.2)),
        mean(w("torque_e", 2.2, 2.4)),
        mean(w("i_sq", 2.0, 2.2)),
        mean(w("psi_r", 2.0, 2.2)),
        mean(w("psi_r", 1.5, 2.0))
    );
    eprintln!(
        "Arm open | max |i_a| after 2.05 s {:.3e} A | max |i_b + i_c| {:.3e} A | peak |i_b| before {:.3} after {:.3} A | speed at 2.5/3/4 s {:.2}/{:.2}/{:.2} rpm, below 1100 rpm from {:?} s | T_e mean before {:.3}, max |T_e| 2.0-2.1 s {:.3} N m | RMS ring_acc_y 1.5-2.0 s {:.4}, then per 0.5 s {:?}",
        max_abs(ia),
        max_abs(&sum),
        max_abs(w("i_b", 1.5, 2.0)),
        max_abs(w("i_b", 2.05, 4.0)),
        w("motor_speed_rpm", 2.49, 2.5)[0],
        w("motor_speed_rpm", 2.99, 3.0)[0],
        sp[sp.len() - 1],
        t_below,
        mean(w("torque_e", 1.5, 2.0)),
        te_jump,
        vib0,
        vib
    );
    assert!(max_abs(ia) < 1e-6);
    assert!(max_abs(&sum) < 1e-6);
    assert!(max_abs(w("i_b", 2.05, 4.0)) > 1.2 * max_abs(w("i_b", 1.5, 2.0)));
    assert!(t_below.is_some());
    assert!(sp[sp.len() - 1] < 1100.0);
    assert!(vib[0] > 1.5 * vib0, "vibration right after the fault");
}
