use crate::common::*;

/// Vibration: the strongest ring line between 50 Hz and 1 kHz lies near f_m; in the
/// fixed frame (the paper's Y signal) exactly at the McFadden-Smith line 87 f_c = f_m -
/// f_c, in the carrier frame at f_m itself.
#[test]
fn ring_vibration_peaks_at_the_mesh_frequency() {
    std::thread::scope(|sc| {
        for k in 0..4 {
            sc.spawn(move || steady(k));
        }
    });
    eprintln!(
        "Table 3 vibration | rpm | f_c | f_m | 87 f_c | fixed: strongest [Hz] (amp m/s^2) | carrier: strongest [Hz] (amp)"
    );
    for (k, rpm) in SPEEDS.iter().enumerate() {
        let r = steady(k);
        let kin = Kin::of(r);
        let fs = r.sample_rate_hz;
        let vib = Lines::hann(ch(r, "ring_acc_y"), fs);
        let (f_fix, a_fix) = vib.strongest(50.0, 1000.0, 0.1, 0.01);
        let (cx, cy) = ring_acc_carrier_frame(r);
        let car = Lines::hann_complex(&cx, &cy, fs);
        let (fp, ap) = car.strongest(50.0, 1000.0, 0.1, 0.01);
        let (fn_, an) = car.strongest(-1000.0, -50.0, 0.1, 0.01);
        let (f_car, a_car) = if ap >= an { (fp, ap) } else { (fn_, an) };
        eprintln!(
            "Table 3 vibration | {:.3} | {:.4} | {:.3} | {:.3} | {:.3} ({:.4}) | {:.3} ({:.4})",
            kin.rpm,
            kin.f_c,
            kin.f_m,
            kin.f_fixed(),
            f_fix,
            a_fix,
            f_car,
            a_car
        );
        assert!(
            (f_fix - kin.f_fixed()).abs() < 0.1,
            "{} rpm: fixed-frame line at {f_fix} Hz, expected {} Hz",
            rpm,
            kin.f_fixed()
        );
        assert!((f_fix - kin.f_m).abs() < 1.5 * kin.f_c);
        assert!(
            (f_car.abs() - kin.f_m).abs() < 0.1,
            "{} rpm: carrier-frame line at {f_car} Hz, f_m = {} Hz",
            rpm,
            kin.f_m
        );
    }
}

/// Current: f_e is the strongest line of i_a, at the recorded supply frequency. The
/// sidebands |f_e +- f_m|, |f_e +- 2 f_m| are not resolved with the paper's equally
/// spaced, sequentially phased planets: the mesh-frequency forces of the three planets
/// cancel in the sun torque (phases 0, 2/3, 1/3 of a mesh cycle), so nothing modulates
/// the motor at f_m. The test checks that cancellation (sun-shaft torque at f_m below
/// 1 % of one planet's mesh force times the sun base radius) and that no sideband rises
/// above -100 dB of the f_e line.
#[test]
fn stator_current_has_fe_and_no_mesh_sidebands_with_sequential_phasing() {
    std::thread::scope(|sc| {
        for k in 0..4 {
            sc.spawn(move || steady(k));
        }
    });
    let r_bs = 0.031950 / 2.0;
    for (k, rpm) in SPEEDS.iter().enumerate() {
        let r = steady(k);
        let kin = Kin::of(r);
        let fs = r.sample_rate_hz;
        let ia = Lines::hann(ch(r, "i_a"), fs);
        let (f_top, a_top) = ia.strongest(5.0, 1000.0, 0.1, 0.01);
        let fe = ia.line(kin.f_e);
        let torque = Lines::hann(ch(r, "shaft_torque_motor_sun"), fs).line(kin.f_m);
        let force = Lines::hann(ch(r, "sun_mesh_force_1"), fs).line(kin.f_m);
        eprintln!(
            "Table 3 current {} rpm | f_supply {:.3} | strongest i_a {:.3} Hz ({:.3} A) | sun mesh force at f_m {:.3e} N | shaft torque at f_m {:.3e} N m",
            rpm, kin.f_e, f_top, a_top, force.amplitude, torque.amplitude
        );
        assert!((f_top - kin.f_e).abs() <= 1.0 && fe.present());
        let ratio = torque.amplitude / (force.amplitude * r_bs);
        eprintln!(
            "Table 3 current {} rpm | shaft torque at f_m / (one planet's mesh force x r_bs) = {ratio:.3e}",
            rpm
        );
        assert!(ratio < 1e-2);
        for (name, f) in kin.current_lines() {
            let l = ia.line(f);
            let rel_db = 20.0 * (l.amplitude / fe.amplitude).log10();
            eprintln!(
                "Table 3 current {} rpm | {name} | expected {:.3} | max within 1 Hz {:.3} ({:.3e} A, {:.1} dB re f_e, {:.1} dB above floor, local max: {})",
                rpm,
                f,
                l.found_hz,
                l.amplitude,
                rel_db,
                l.snr_db(),
                l.is_peak
            );
            assert!(rel_db < -100.0, "{name} at {} rpm: {rel_db} dB", rpm);
        }
    }
}

/// Break the symmetry (planets at 0, 123.43, 240 deg, a set that still assembles): the
/// mesh-frequency torque no longer cancels and the current shows the Table 3 lines
/// f_e +- f_m within 1 Hz of their kinematic values, well above the noise.
#[test]
fn mesh_sidebands_appear_when_the_planet_symmetry_is_broken() {
    std::thread::scope(|sc| {
        for k in 0..4 {
            sc.spawn(move || unequal(k));
        }
    });
    for (k, rpm) in SPEEDS.iter().enumerate() {
        let r = unequal(k);
        let kin = Kin::of(r);
        let fs = r.sample_rate_hz;
        let ia = Lines::hann(ch(r, "i_a"), fs);
        let fe = ia.line(kin.f_e);
        let torque = Lines::hann(ch(r, "shaft_torque_motor_sun"), fs);
        let t1 = torque.line(kin.f_m);
        let t2 = torque.line(2.0 * kin.f_m);
        let vib = Lines::hann(ch(r, "ring_acc_y"), fs);
        let (f_vib, a_vib) = vib.strongest(50.0, 1000.0, 0.1, 0.01);
        eprintln!(
            "Unequal spacing {rpm} rpm | {:.3} rpm | f_e {:.3} Hz ({:.3} A) | f_m {:.3} | shaft torque at f_m {:.3e} N m, at 2 f_m {:.3e} N m | strongest ring_acc_y line {f_vib:.3} Hz ({a_vib:.4} m/s^2)",
            kin.rpm, fe.found_hz, fe.amplitude, kin.f_m, t1.amplitude, t2.amplitude
        );
        assert!(fe.present() && (fe.found_hz - kin.f_e).abs() <= 1.0);
        assert!(t1.amplitude > 1e-2);
        for (j, (name, f)) in kin.current_lines().iter().enumerate() {
            let l = ia.line(*f);
            eprintln!(
                "Unequal spacing {rpm} rpm | {name} | expected {:.3} | found {:.3} ({:.3e} A, {:.1} dB re f_e, {:.1} dB above floor, local max: {}) | present: {}",
                f,
                l.found_hz,
                l.amplitude,
                20.0 * (l.amplitude / fe.amplitude).log10(),
                l.snr_db(),
                l.is_peak,
                l.present()
            );
            // The first-order sidebands are checked; the second-order ones are
            // reported (the 2 f_m torque still largely cancels for this spacing).
            if j < 2 {
                assert!(l.present(), "{rpm} rpm {name}: {l:?}");
                assert!(l.snr_db() > 20.0);
            }
        }
    }
}
