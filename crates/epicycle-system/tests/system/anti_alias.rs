//! The recorder's analog anti-alias filter (`epicycle_system::analog`).

use crate::short;
use epicycle_params::Config;
use epicycle_system::internals::{Analog, INPUTS, Stages, butterworth_magnitude};
use epicycle_system::simulate;
use epicycle_testkit::lines::Lines;
use std::f64::consts::PI;

#[test]
fn the_modal_form_is_the_butterworth_response() {
    let a = Analog::for_output_rate(12_800.0);
    let fc = a.cutoff_hz();
    assert_eq!(fc, 12_800.0);
    for f in [
        0.0,
        40.0,
        2_000.0,
        5_120.0,
        0.5 * fc,
        fc,
        2.0 * fc,
        97_600.0,
        1e6,
    ] {
        let (re, im) = a.response(f);
        let want = butterworth_magnitude(f, fc);
        let got = re.hypot(im);
        // The partial fractions cancel as (fc / f)^4 far above the cut-off.
        assert!((got - want).abs() <= 1e-9 * want, "{f} Hz: {got} vs {want}");
    }
    // -3 dB at the cut-off; the pass band to 0.4 f_out within 0.05 %.
    assert!((butterworth_magnitude(fc, fc) - 0.5f64.sqrt()).abs() < 1e-15);
    assert!(1.0 - butterworth_magnitude(5_120.0, fc) < 5e-4);
}

/// A sine through the stepped filter, on sub-steps of uneven length (as the electrical
/// sub-steps, which end at the switching instants), follows the analytic steady state
/// Im(H(f) e^(i 2 pi f t)), at 40 Hz to 1e-10 of the gain. The filter takes its input as
/// the quadratic through the stage values of each sub-step, which misses a sine by
/// about (2 pi f dt)^3 / 5000: 5.5e-6 at 5 kHz on sub-steps up to 9.8 us, so 20 kHz
/// and the tenth carrier harmonic (100 kHz, 71 dB down) are checked to 1e-5 of their
/// gain on sub-steps 4 and 20 times shorter. (Between switching instants the motor's
/// currents are nearly straight lines: the quadratic is far closer to them.)
#[test]
fn the_stepped_filter_follows_the_analytic_response() {
    let fc = 12_800.0;
    for (f, scale, tol) in [
        (40.0, 1.0, 1e-10),
        (5_000.0, 1.0, 1e-5),
        (20_000.0, 0.25, 1e-5),
        (100_000.0, 0.05, 1e-5),
    ] {
        let mut a = Analog::new(fc);
        let stages = Stages::default();
        let w = 2.0 * PI * f;
        let u = |t: f64| -> [f64; INPUTS] { [(w * t).sin(); INPUTS] };
        let (re, im) = a.response(f);
        let gain = re.hypot(im);
        assert!((gain - butterworth_magnitude(f, fc)).abs() < 1e-12 * gain);
        let (mut t, mut k, mut worst) = (0.0, 0usize, 0.0f64);
        // Settled after 1 ms (the slowest mode decays as exp(-2 pi fc 0.38 t)).
        while t < 3e-3 {
            let dt = scale * [9.765625e-6, 3.1e-6, 6.6e-6, 0.3e-6, 8.0e-6][k % 5];
            for s in [t, t + 0.5 * dt, t + 0.5 * dt, t + dt] {
                stages.record(u(s));
            }
            a.advance(dt, &stages);
            t += dt;
            k += 1;
            if t > 1e-3 {
                let (sn, cs) = (w * t).sin_cos();
                let want = re * sn + im * cs;
                worst = worst.max((a.output(3) - want).abs());
            }
        }
        assert!(worst <= tol * gain, "{f} Hz: error {worst}, gain {gain}");
    }
}

/// The folds of the tenth carrier harmonic, 102.4 kHz - (100 kHz -/+ f_e) = 2400 Hz
/// +/- f_e, in the recorded phase current: -70 dB re f_e on the solver grid without the
/// filter (the full-rate samples), under -120 dB with it; f_e itself the same to
/// 0.1 %.
#[test]
fn pwm_folds_are_removed_and_the_fundamental_kept() {
    let mut s = short("steady-1200", 0.3);
    s.output.from_s = 0.1;
    s.output.channels = vec!["i_a".into()];
    let cfg = Config::default();
    let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
    // The unfiltered samples on the same grid (full rate takes the requested step).
    s.output.full_rate = true;
    s.solver.step_s = rec.step_s;
    let raw = simulate(&cfg, &s, &mut |_| true).unwrap();
    let filtered = Lines::hann(rec.channel("i_a").unwrap(), rec.sample_rate_hz);
    let unfiltered = Lines::hann(raw.channel("i_a").unwrap(), raw.sample_rate_hz);
    let (fe, a_fe) = filtered.strongest(30.0, 50.0, 1.0, 0.01);
    let a_raw = unfiltered.amplitude(fe);
    assert!(
        (a_fe / a_raw - 1.0).abs() < 1e-3,
        "f_e {fe} Hz: {a_fe} A filtered, {a_raw} A unfiltered"
    );
    let fs = raw.sample_rate_hz;
    for fold in [fs - (100_000.0 + fe), fs - (100_000.0 - fe)] {
        let before = 20.0 * (unfiltered.amplitude(fold) / a_raw).log10();
        let after = 20.0 * (filtered.amplitude(fold) / a_fe).log10();
        assert!(before > -80.0, "{fold} Hz without the filter: {before} dB");
        assert!(after < -120.0, "{fold} Hz with the filter: {after} dB");
    }
}
