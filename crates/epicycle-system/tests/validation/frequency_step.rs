use crate::common::*;

fn stator_current(r: &Recording) -> Vec<f64> {
    ch(r, "i_sd")
        .iter()
        .zip(ch(r, "i_sq"))
        .map(|(d, q)| d.hypot(*q))
        .collect()
}

/// Fig. 26-27: after the reference step at 2 s the drive accelerates (decelerates) at
/// its 45 A current limit, reaches the new speed in about 0.15 s and settles.
#[test]
fn surge_and_drop_run_at_the_current_limit_and_settle() {
    let limit = Config::default().drive.current_limit_a;
    let (surge, drop) = std::thread::scope(|sc| {
        let a = sc.spawn(|| run(&built("frequency-surge")));
        let b = sc.spawn(|| run(&built("frequency-drop")));
        (a.join().unwrap(), b.join().unwrap())
    });
    for (r, from, to) in [(&surge, 600.0f64, 1200.0f64), (&drop, 1200.0, 600.0)] {
        let sp = ch(r, "motor_speed_rpm");
        let t = r.time();
        let dir = (to - from).signum();
        // First time within 1 rpm of the new reference.
        let i_reach = (0..sp.len())
            .find(|&i| t[i] > 2.0 && dir * (sp[i] - to) > -1.0)
            .expect("reaches the new speed");
        let t_reach = t[i_reach] - 2.0;
        let is = stator_current(r);
        // The saturated phase: from 10 ms after the step (the current loops' rise) to
        // 2.1 s, well before the speed arrives.
        let during = window(r, &is, 2.01, 2.1);
        let te = window(r, ch(r, "torque_e"), 2.01, 2.1);
        let at_limit = is.iter().filter(|v| **v > 0.99 * limit).count() as f64 / r.sample_rate_hz;
        let over = window(r, sp, 2.0, 2.6);
        let overshoot = if dir > 0.0 {
            max(over) - to
        } else {
            to - min(over)
        };
        let settled = window(r, sp, 2.5, 4.0);
        let dev = settled.iter().fold(0.0f64, |m, v| m.max((v - to).abs()));
        eprintln!(
            "Step {from} -> {to} rpm | reaches within 1 rpm after {t_reach:.4} s | |i_s| 2.01-2.1 s: min {:.3} max {:.3} A (limit {limit}), above 99 % of it for {at_limit:.4} s | T_e mean 2.01-2.1 s {:.2} N m | overshoot {overshoot:.3} rpm | max |n - ref| 2.5-4 s {dev:.3} rpm",
            min(during),
            max(during),
            mean(te)
        );
        assert!(min(during) > 0.97 * limit && max(during) < 1.02 * limit);
        assert!(t_reach > 0.1 && t_reach < 0.2, "t_reach {t_reach}");
        assert!(dir * mean(te) > 50.0);
        assert!(dev < 1.0);
    }
}
