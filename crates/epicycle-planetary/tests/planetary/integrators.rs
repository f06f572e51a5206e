//! The study driver's integrators: the exponential RK4 carries the fast modes exactly, but
//! not the mesh line in the recorded band.

use crate::common::{build, strongest_line};
use epicycle_params::Config;
use epicycle_planetary::{Input, Integrator, Run, relative_rms_error, simulate};

#[test]
fn exponential_integrator_carries_the_fastest_mode_exactly() {
    // The linearised gearbox (mean stiffness, no errors, no damping) vibrating in its
    // fastest mode (18.3 kHz) at a step of omega h = 2.2: the exponential integrator takes
    // the mode exactly, RK4 (near its stability limit 2.83) does not.
    let m = epicycle_planetary::linearised(&build(&Config::default()).unwrap());
    let (w2, shapes, _) = epicycle_planetary::normal_modes(&m);
    let top = w2.len() - 1;
    let omega = w2[top].sqrt();
    assert!(
        (omega / std::f64::consts::TAU - 18.3e3).abs() < 0.1e3,
        "{omega}"
    );
    let mut x0 = vec![0.0; m.state_len()];
    // A small amplitude: the rotating-frame terms are quadratic in it.
    let scale = 1e-12 / shapes.column(top).amax();
    for (i, v) in shapes.column(top).iter().enumerate() {
        x0[i] = v * scale;
    }
    let h = 1.0 / 51_200.0;
    let err = |integrator| {
        let run = Run {
            input: Input::Torque(0.0),
            carrier_torque: 0.0,
            duration: 0.02,
            step: h,
            every: 1,
            integrator,
        };
        let rec = simulate(&m, &x0, &run);
        let f0 = rec.sun_mesh_force[0][0];
        let exact: Vec<f64> = rec.time.iter().map(|t| f0 * (omega * t).cos()).collect();
        relative_rms_error(&rec.sun_mesh_force[0], &exact)
    };
    let (exp, rk4) = (err(Integrator::Exponential), err(Integrator::Rk4));
    // Measured: 3.3e-13 and 1.0.
    assert!(exp < 1e-9, "exponential: {exp:e}");
    assert!(rk4 > 0.1, "RK4: {rk4:e}");
}

#[test]
fn exponential_integrator_is_exact_above_the_band_but_not_in_it() {
    // The paper's gearbox with its mesh errors at 1200 rpm and 12 N m, started at its
    // operating point; ring acceleration over 0.1-1.1 s against RK4 at an eighth of the
    // step. The exponential integrator carries the 10-18 kHz modes exactly, so the whole
    // signal (dominated by them) is far closer to the reference than RK4's; the mesh line
    // in the band (f_m - f_c = 281.5 Hz) is not: its fourth-order error is 2.5 times RK4's.
    // This is why the drive chain keeps RK4 (`docs/performance.md`).
    let m = build(&Config::default()).unwrap();
    let ws = 1200.0 / 60.0 * std::f64::consts::TAU;
    let ratio = m.set().ratio();
    let op = epicycle_planetary::operating_point(&m, ws, 12.0 / ratio);
    let h0 = 1.0 / 102_400.0;
    let fs = 1.0 / (4.0 * h0);
    let run = |step: f64, integrator| {
        let r = Run {
            input: Input::Torque(12.0 / ratio),
            carrier_torque: -12.0,
            duration: 1.1,
            step,
            every: (4.0 * h0 / step).round() as usize,
            integrator,
        };
        let rec = simulate(&m, &op.state, &r);
        let from = rec.time.iter().position(|&t| t >= 0.1).unwrap();
        rec.ring_accel_y[from..].to_vec()
    };
    let reference = run(h0 / 8.0, Integrator::Rk4);
    let line0 = strongest_line(&reference, fs, 280.5, 282.5, 0.05).1;
    let err = |ring: Vec<f64>| {
        (
            relative_rms_error(&ring, &reference),
            strongest_line(&ring, fs, 280.5, 282.5, 0.05).1 / line0 - 1.0,
        )
    };
    let rk4 = err(run(h0, Integrator::Rk4));
    let exp = err(run(h0, Integrator::Exponential));
    let exp_half = err(run(0.5 * h0, Integrator::Exponential));
    // Measured: whole signal 8.4e-2 (RK4) and 2.0e-3 (exponential); the line +0.155 %
    // (RK4), +0.395 % (exponential) and +0.023 % (exponential at half the step).
    assert!(exp.0 < 0.05 * rk4.0, "whole signal: {exp:?} vs RK4 {rk4:?}");
    assert!(
        rk4.1 > 0.0 && exp.1 > 2.0 * rk4.1,
        "line: {exp:?} vs RK4 {rk4:?}"
    );
    assert!(exp_half.1.abs() < exp.1 / 10.0, "converges: {exp_half:?}");
}
