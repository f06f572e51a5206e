use crate::common::*;

/// Sect. 5.1: the speed follows the ramp 0 -> 1800 -> 1800 -> 0 rpm; i_sq and T_e rise
/// while accelerating, fall at constant speed and reverse while decelerating.
#[test]
fn speed_follows_the_ramp_and_torque_follows_the_acceleration() {
    let r = run(&built("start-stop"));
    let sp = ch(&r, "motor_speed_rpm");
    let rf = ch(&r, "speed_ref_rpm");
    let err: Vec<f64> = sp.iter().zip(rf).map(|(a, b)| a - b).collect();
    let phases = [
        ("accelerate", 0.3, 1.9),
        ("hold", 2.5, 3.9),
        ("decelerate", 4.3, 5.9),
    ];
    let mut iq = [0.0; 3];
    let mut te = [0.0; 3];
    for (j, (name, t0, t1)) in phases.iter().enumerate() {
        let e = window(&r, &err, *t0, *t1);
        iq[j] = mean(window(&r, ch(&r, "i_sq"), *t0, *t1));
        te[j] = mean(window(&r, ch(&r, "torque_e"), *t0, *t1));
        eprintln!(
            "Start-stop {name} {t0}-{t1} s | speed error mean {:.3} rpm, max |.| {:.3} rpm | i_sq {:.3} A | T_e {:.3} N m",
            mean(e),
            max_abs(e),
            iq[j],
            te[j]
        );
        assert!(
            max_abs(e) < 0.01 * 1800.0,
            "{name}: speed error {}",
            max_abs(e)
        );
    }
    let peak = max(window(&r, sp, 1.9, 2.6));
    let end = sp[sp.len() - 1];
    let t_end = r.time()[sp.len() - 1];
    eprintln!(
        "Start-stop | max speed 1.9-2.6 s {peak:.3} rpm | speed at {t_end:.4} s {end:.3} rpm (reference {:.3})",
        rf[rf.len() - 1]
    );
    assert!(iq[0] > iq[1] && te[0] > te[1]);
    assert!(iq[1] > 0.0 && te[1] > 0.0);
    assert!(iq[2] < 0.0 && te[2] < 0.0);
    assert!(end.abs() < 0.01 * 1800.0);
}
