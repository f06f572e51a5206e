//! The switched line voltage: its fundamental, and the dead time's loss.

use crate::common::*;

/// Exact Fourier coefficient at `f` of the piecewise-constant pole voltages of a V/f
/// switched inverter with zero current (no motor integration: all legs switch-clamped).
#[test]
fn fundamental_of_switched_line_voltage() {
    let mut cfg = Config::default();
    cfg.drive.vf.ramp_hz_per_s = 1e9;
    let f = 40.0;
    let chain = DriveChain::new(&cfg.motor, &cfg.drive, SupplyKind::Vf, 0.3, vec![]).unwrap();
    let mut chain = chain.with_switching_stage(0.0);
    chain.set_speed_ref(2.0 * PI * f / 2.0);
    let mut x = [0.0; 4];
    let mut t = 0.0;
    chain.on_event(0.0, &mut x, 0.0, 0.0);
    let (t0, t1) = (1.0 / f, 3.0 / f);
    let w = 2.0 * PI * f;
    let (mut re, mut im) = (0.0, 0.0);
    while t < t1 {
        let te = chain.next_event(t).min(t1);
        let inv = chain.inverter().unwrap();
        let vab = inv.term.pole[0] - inv.term.pole[1];
        let (a, b) = (t.max(t0), te.max(t0));
        if b > a {
            re += vab * ((w * b).sin() - (w * a).sin()) / w;
            im += vab * ((w * b).cos() - (w * a).cos()) / w;
        }
        t = te;
        chain.on_event(t, &mut x, 0.0, 0.0);
    }
    let amp = 2.0 * re.hypot(im) / (t1 - t0);
    let v_ll = cfg.drive.vf.boost_v + (cfg.motor.rated_voltage_v - cfg.drive.vf.boost_v) * f / 50.0;
    let reference = v_ll * 2f64.sqrt();
    eprintln!(
        "switched v_ab fundamental {amp:.3} V vs reference {reference:.3} V ({:+.3e})",
        amp / reference - 1.0
    );
    assert!((amp / reference - 1.0).abs() < 0.01);
}

/// Fundamental phasor of v_alpha over [t0, t1] and of i_alpha, integrated exactly.
fn vf_dead_time_run(td_us: f64) -> ((f64, f64), (f64, f64)) {
    let mut cfg = Config::default();
    cfg.drive.vf.ramp_hz_per_s = 1e9;
    let f = 40.0;
    let chain = DriveChain::new(&cfg.motor, &cfg.drive, SupplyKind::Vf, 0.3, vec![]).unwrap();
    let chain = chain.with_switching_stage(td_us * 1e-6);
    let mut h = Harness::with_chain(chain, 0.3, 0.0);
    h.speed_steps = vec![(0.0, 2.0 * PI * f / 2.0)];
    h.fixed_speed = Some(0.95 * 2.0 * PI * f / 2.0);
    struct Probe {
        h: Harness,
        w: f64,
    }
    impl epicycle_solver::Hybrid for Probe {
        fn dim(&self) -> usize {
            10
        }
        fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
            self.h.rhs(t, &x[..6], &mut dx[..6]);
            let inv = self.h.chain.inverter().unwrap();
            let v = inv.float_voltages(&self.h.chain.motor, &x[..4], x[4]);
            let va = (2.0 * v[0] - v[1] - v[2]) / 3.0;
            let (s, c) = (self.w * t).sin_cos();
            dx[6] = va * c;
            dx[7] = -va * s;
            dx[8] = x[0] * c;
            dx[9] = -x[0] * s;
        }
        fn next_event(&self, t: f64) -> f64 {
            self.h.next_event(t)
        }
        fn on_event(&mut self, t: f64, x: &mut [f64]) {
            self.h.on_event(t, &mut x[..6]);
        }
        fn guards(&self, t: f64, x: &[f64], g: &mut [f64]) -> usize {
            self.h.guards(t, &x[..6], g)
        }
        fn on_guard(&mut self, t: f64, x: &mut [f64], i: usize) {
            self.h.on_guard(t, &mut x[..6], i);
        }
    }
    let x6 = h.start(0.0);
    let mut x = [0.0; 10];
    x[..6].copy_from_slice(&x6);
    let mut p = Probe { h, w: 2.0 * PI * f };
    let mut rk = epicycle_solver::Rk4::new(10, 3, 1e-5);
    let t0 = 0.6;
    let t1 = t0 + 10.0 / f;
    let t = rk.advance(&mut p, 0.0, &mut x, t0);
    for v in &mut x[6..] {
        *v = 0.0;
    }
    rk.advance(&mut p, t, &mut x, t1);
    let k = 2.0 / (t1 - t0);
    ((k * x[6], k * x[7]), (k * x[8], k * x[9]))
}

#[test]
fn dead_time_reduces_the_fundamental() {
    let cfg = Config::default();
    let td = 2.0;
    let (v0, _) = vf_dead_time_run(0.0);
    let (v1, i1) = vf_dead_time_run(td);
    let dv = (v1.0 - v0.0, v1.1 - v0.1);
    let im = i1.0.hypot(i1.1);
    let along = (dv.0 * i1.0 + dv.1 * i1.1) / im;
    let across = (dv.1 * i1.0 - dv.0 * i1.1) / im;
    let expect = 4.0 / PI * cfg.drive.dc_link_v * td * 1e-6 * cfg.drive.pwm_frequency_hz;
    eprintln!(
        "dead time {td} us: fundamental change along the current {along:.3} V, across {across:.3} V; (4/pi) Vdc td fsw = {expect:.3} V; |i1| = {im:.2} A"
    );
    assert!(along < 0.0, "the dead time must oppose the current");
    assert!((-along / expect - 1.0).abs() < 0.1);
}
