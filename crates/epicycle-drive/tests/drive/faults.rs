//! Open switches and open arms of the inverter.

use crate::common::*;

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
