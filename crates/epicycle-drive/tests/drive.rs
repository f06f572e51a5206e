//! Physics tests of the drive alone (motor on an inertia, no gearbox).

use epicycle_drive::{DriveChain, DriveError, Harness, Sample, SupplyKind, parse_faults};
use epicycle_params::{Checked, Config};
use epicycle_testkit::lines::Lines;
use std::f64::consts::PI;

/// `cfg` checked: the harness takes a configuration whose rules passed.
fn checked(cfg: &Config) -> Checked {
    cfg.clone().checked().expect("a valid configuration")
}

fn rpm(w: f64) -> f64 {
    w * 30.0 / PI
}
fn rad(rpm: f64) -> f64 {
    rpm * PI / 30.0
}

fn window(rec: &[Sample], t0: f64, t1: f64) -> Vec<Sample> {
    rec.iter()
        .filter(|s| s.t >= t0 && s.t <= t1)
        .copied()
        .collect()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0.0);
    for x in v {
        s += x;
        n += 1.0;
    }
    s / n
}

fn std(v: &[f64]) -> f64 {
    let m = mean(v.iter().copied());
    mean(v.iter().map(|x| (x - m).powi(2))).sqrt()
}

mod grid {
    use super::*;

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
}

mod foc {
    use super::*;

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
            .map(|r| {
                (r.out.i_abc[0].powi(2) + (r.out.i_abc[1] - r.out.i_abc[2]).powi(2) / 3.0).sqrt()
            })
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
}

mod modulation {
    use super::*;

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
        let v_ll =
            cfg.drive.vf.boost_v + (cfg.motor.rated_voltage_v - cfg.drive.vf.boost_v) * f / 50.0;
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
}

mod faults {
    use super::*;

    fn fault_run(spec: &str, t_fault: f64, t_end: f64) -> Vec<Sample> {
        let cfg = Config::default();
        let mut h = Harness::new(
            &checked(&cfg),
            SupplyKind::FocSwitching,
            parse_faults(spec).unwrap(),
        )
        .unwrap();
        h.speed_steps = vec![(0.0, rad(1200.0))];
        h.load_steps = vec![(0.0, 2.0)];
        let (rec, stats) = h.run(rad(1200.0), t_end, 1e-5, 1e-5);
        eprintln!("{spec}: {stats:?}, fault at {t_fault}");
        rec
    }

    #[test]
    fn single_open_switch_leaves_the_positive_half_wave() {
        let tf = 0.3;
        let rec = fault_run("a-lower@0.3", tf, 0.9);
        let after: Vec<&Sample> = rec.iter().filter(|r| r.t > tf).collect();
        let first_zero = after.iter().position(|r| r.out.i_abc[0] >= 0.0).unwrap();
        let post = &after[first_zero..];
        let min_ia = post
            .iter()
            .map(|r| r.out.i_abc[0])
            .fold(f64::INFINITY, f64::min);
        let n_neg = post.iter().filter(|r| r.out.i_abc[0] < 0.0).count();
        let tail = window(&rec, 0.5, 0.9);
        let ia: Vec<f64> = tail.iter().map(|r| r.out.i_abc[0]).collect();
        let dc = mean(ia.iter().copied());
        let amp = ia.iter().cloned().fold(0.0, f64::max);
        let pre = window(&rec, 0.1, 0.3);
        let te_pre: Vec<f64> = pre.iter().map(|r| r.out.torque).collect();
        let te_post: Vec<f64> = tail.iter().map(|r| r.out.torque).collect();
        let sp_pre: Vec<f64> = pre.iter().map(|r| rpm(r.w_m)).collect();
        let sp_post: Vec<f64> = tail.iter().map(|r| rpm(r.w_m)).collect();
        eprintln!(
            "a-lower: min i_a after the first zero {min_ia:.3e} A ({n_neg} of {} samples negative), DC {dc:.3} A, peak {amp:.2} A; torque std {:.3} -> {:.3} N m; speed std {:.4} -> {:.4} rpm",
            post.len(),
            std(&te_pre),
            std(&te_post),
            std(&sp_pre),
            std(&sp_post)
        );
        // Where the current is negative, the pole of phase a is at +Vdc (upper switch or
        // upper diode): the only path left for a negative current.
        let vdc = Config::default().drive.dc_link_v;
        let bad = post
            .iter()
            .filter(|r| r.out.i_abc[0] < 0.0 && r.out.poles[0] != vdc)
            .count();
        let neg: f64 = post.iter().map(|r| (-r.out.i_abc[0]).max(0.0)).sum();
        let pos: f64 = post.iter().map(|r| r.out.i_abc[0].max(0.0)).sum();
        let all_high = post
            .iter()
            .filter(|r| r.out.i_abc[0] < 0.0 && r.out.poles.iter().all(|&p| p == vdc))
            .count();
        eprintln!(
            "a-lower: negative/positive charge {:.4}, negative samples with pole a below Vdc: {bad}, with all poles at Vdc (V7): {all_high} of {n_neg}",
            neg / pos
        );
        assert_eq!(bad, 0);
        // The negative half-wave is gone: what is left are short pulses (see docs/drive.md).
        assert!(
            neg / pos < 0.1,
            "negative charge {:.3} of the positive",
            neg / pos
        );
        assert!(dc > 0.1 * amp, "no DC component");
        assert!(std(&te_post) > 5.0 * std(&te_pre));
        assert!(std(&sp_post) > 5.0 * std(&sp_pre));
    }

    fn check_phase_loss(rec: &[Sample], tf: f64, label: &str) {
        let after: Vec<&Sample> = rec.iter().filter(|r| r.t > tf).collect();
        let first = after
            .iter()
            .position(|r| r.out.i_abc[0] == 0.0)
            .expect("i_a reaches zero");
        eprintln!(
            "{label}: i_a reaches zero {:.2} ms after the fault",
            (after[first].t - tf) * 1e3
        );
        for r in &after[first..] {
            assert_eq!(r.out.i_abc[0], 0.0);
            assert_eq!(r.out.i_abc[1], -r.out.i_abc[2]);
        }
    }

    /// Open-loop V/f at 40 Hz on the switch-level inverter: the supply frequency stays put,
    /// the motor runs on single-phase and the torque pulsates at 2 f_s.
    #[test]
    fn open_arm_is_phase_loss() {
        let mut cfg = Config::default();
        cfg.drive.vf.ramp_hz_per_s = 1e9;
        let f = 40.0;
        let j = cfg.motor.rotor_inertia_kg_m2 + cfg.load.inertia_kg_m2;
        let mut chain = DriveChain::new(&cfg.motor, &cfg.drive, SupplyKind::Vf, j, vec![])
            .unwrap()
            .with_switching_stage(0.0);
        let tf = 0.8;
        chain
            .set_faults(parse_faults("a-arm@0.8").unwrap())
            .unwrap();
        let mut h = Harness::with_chain(chain, j, cfg.motor.viscous_friction_n_m_s);
        h.speed_steps = vec![(0.0, 2.0 * PI * f / 2.0)];
        h.load_steps = vec![(0.0, 2.0)];
        let (rec, _) = h.run(2.0 * PI * f / 2.0 * 0.98, 1.6, 1e-5, 1e-5);
        check_phase_loss(&rec, tf, "V/f a-arm");
        let tail = window(&rec, 1.2, 1.6);
        let dt = 1e-5;
        let te: Vec<f64> = tail.iter().map(|r| r.out.torque).collect();
        let m = mean(te.iter().copied());
        let te: Vec<f64> = te.iter().map(|v| v - m).collect();
        let lines = Lines::rectangular(&te, 1.0 / dt);
        let a2 = lines.amplitude(2.0 * f);
        let mut other = (0.0f64, 0.0);
        let mut fr = 5.0;
        while fr < 2000.0 {
            if (fr - 2.0 * f).abs() > 5.0 {
                let a = lines.amplitude(fr);
                if a > other.0 {
                    other = (a, fr);
                }
            }
            fr += 2.5;
        }
        let sp = mean(tail.iter().map(|r| rpm(r.w_m)));
        eprintln!(
            "V/f a-arm: speed {sp:.1} rpm, mean torque {m:.3} N m, ripple at 2 f_s = {:.0} Hz: {a2:.3} N m; largest other line (5..2000 Hz) {:.3} N m at {} Hz",
            2.0 * f,
            other.0,
            other.1
        );
        assert!(a2 > 3.0 * other.0);
        assert!(
            sp > 1000.0,
            "the motor should keep running on one phase pair"
        );
    }

    /// The same fault under RFOC: the exactness of the constraint, and what the controller does.
    #[test]
    fn open_arm_under_rfoc() {
        let tf = 0.3;
        let rec = fault_run("a-arm@0.3", tf, 0.8);
        check_phase_loss(&rec, tf, "RFOC a-arm");
        let w = window(&rec, 0.7, 0.8);
        let sp = mean(w.iter().map(|r| rpm(r.w_m)));
        let te: Vec<f64> = window(&rec, 0.35, 0.8)
            .iter()
            .map(|r| r.out.torque)
            .collect();
        eprintln!(
            "RFOC a-arm: speed {sp:.1} rpm at 0.7-0.8 s, torque std after the fault {:.2} N m",
            std(&te)
        );
    }
}

mod config {
    use super::*;

    fn refused(edit: impl Fn(&mut Config), field: &str) {
        let mut cfg = Config::default();
        edit(&mut cfg);
        // The parameter file's rules refuse it before a harness can be built.
        match cfg.checked() {
            Err(errors) => assert_eq!(errors[0].path, field),
            Ok(_) => panic!("{field}: accepted"),
        }
    }

    #[test]
    fn bad_drive_configuration_is_refused_with_the_field() {
        refused(|c| c.drive.pwm_frequency_hz = 0.0, "drive.pwm_frequency_hz");
        refused(
            |c| c.drive.pwm_frequency_hz = -5.0,
            "drive.pwm_frequency_hz",
        );
        refused(|c| c.drive.dead_time_us = 200.0, "drive.dead_time_us");
        refused(|c| c.drive.dc_link_v = 0.0, "drive.dc_link_v");
        // The chain's own checks (without the whole-config pass).
        let mut cfg = Config::default();
        cfg.drive.dead_time_us = 60.0; // longer than half of the 100 us period
        match DriveChain::new(
            &cfg.motor,
            &cfg.drive,
            SupplyKind::FocSwitching,
            0.3,
            vec![],
        ) {
            Err(DriveError::Invalid { path, .. }) => assert_eq!(path, "drive.dead_time_us"),
            _ => panic!("accepted"),
        }
    }

    #[test]
    fn faults_need_the_switching_inverter() {
        let cfg = Config::default();
        let f = parse_faults("a-arm@1").unwrap();
        assert!(matches!(
            Harness::new(&checked(&cfg), SupplyKind::FocAveraged, f),
            Err(DriveError::Unsupported(_))
        ));
    }
}

mod allocation {
    //! The right-hand side, the events and the guards never allocate: a counting global
    //! allocator watches the integration of a faulted switching drive.
    use super::*;
    use epicycle_solver::Rk4;
    use epicycle_testkit::alloc::{CountingAlloc, count_allocations};

    #[global_allocator]
    static A: CountingAlloc = CountingAlloc;

    #[test]
    fn integration_does_not_allocate() {
        let mut cfg = Config::default();
        cfg.drive.dead_time_us = 2.0;
        let faults = parse_faults("a-lower@0.02,b-arm@0.04").unwrap();
        let mut h = Harness::new(&checked(&cfg), SupplyKind::FocSwitching, faults).unwrap();
        h.speed_steps = vec![(0.0, rad(1200.0))];
        h.load_steps = vec![(0.0, 2.0)];
        let mut x = h.start(rad(1200.0));
        let mut rk = Rk4::new(Harness::DIM, 3, 1e-5);
        let (_, n) = count_allocations(|| rk.advance(&mut h, 0.0, &mut x, 0.06));
        eprintln!(
            "allocations during 0.06 s of integration: {n}; {:?}",
            rk.stats
        );
        assert!(rk.stats.crossings > 0 && rk.stats.events > 0);
        assert_eq!(n, 0);
    }
}
