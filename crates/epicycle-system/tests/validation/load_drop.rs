use crate::common::*;

/// Fig. 30: at 150 rpm the 20 N m brake drops to zero at 2 s; the speed overshoots and
/// recovers, torque and current fall to the no-load level.
#[test]
fn speed_overshoots_and_recovers_and_torque_falls_to_no_load() {
    let r = run(&built("load-drop"));
    let sp = ch(&r, "motor_speed_rpm");
    let before = |n: &str| mean(window(&r, ch(&r, n), 1.0, 2.0));
    let after = |n: &str| mean(window(&r, ch(&r, n), 3.5, 4.0));
    let peak = max(window(&r, sp, 2.0, 3.0));
    let t_peak = r.time()[sp
        .iter()
        .enumerate()
        .filter(|(i, _)| r.time()[*i] >= 2.0 && r.time()[*i] < 3.0)
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap()
        .0];
    let ia_before = rms(window(&r, ch(&r, "i_a"), 1.0, 2.0));
    let ia_after = rms(window(&r, ch(&r, "i_a"), 3.5, 4.0));
    let isd_after = after("i_sd");
    eprintln!(
        "Load drop | speed before {:.3} rpm, peak {peak:.3} rpm at {t_peak:.3} s, after {:.3} rpm | T_e {:.3} -> {:.3} N m | i_sq {:.3} -> {:.3} A | i_sd after {:.3} A | RMS i_a {:.3} -> {:.3} A",
        before("motor_speed_rpm"),
        after("motor_speed_rpm"),
        before("torque_e"),
        after("torque_e"),
        before("i_sq"),
        after("i_sq"),
        isd_after,
        ia_before,
        ia_after
    );
    assert!(peak > 150.5);
    assert!((after("motor_speed_rpm") - 150.0).abs() < 0.1);
    assert!(after("torque_e") < 0.1 * before("torque_e"));
    assert!(after("i_sq") < 0.1 * before("i_sq"));
    assert!(ia_after < ia_before);
    // No load: the phase current is the magnetising current alone.
    let no_load = isd_after.hypot(after("i_sq")) / 2f64.sqrt();
    assert!((ia_after - no_load).abs() < 0.03 * no_load);
}
