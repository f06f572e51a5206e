//! Validation of the coupled model against the paper (Sect. 4-6): Table 3, the start-stop,
//! frequency surge and drop, load drop, inverter faults, the load series and the solver
//! convergence. Every test prints the numbers it checks (`--nocapture`); `docs/validation.md`
//! quotes them.
//!
//! Runs shared by several tests are cached (`OnceLock`), so each scenario is simulated once.
//! The signal analysis here is a Hann-windowed DFT evaluated on a fine frequency grid (a zoom
//! spectrum), enough to locate a line to a few hundredths of a hertz in a 2 s record.

use epicycle_params::Config;
use epicycle_system::scenario::Profile;
use epicycle_system::{Recording, Scenario, simulate};
use std::f64::consts::TAU;
use std::sync::OnceLock;

/// Teeth of the paper's set.
const ZS: f64 = 17.0;
const ZR: f64 = 88.0;
const PLANETS: f64 = 3.0;

fn built(name: &str) -> Scenario {
    Scenario::built_in(name)
        .expect("built-in scenario")
        .expect("built-in scenario parses")
}

fn run_with(cfg: &Config, s: &Scenario) -> Recording {
    let t0 = std::time::Instant::now();
    let r = simulate(cfg, s, &mut |_| true).expect("the run completes");
    eprintln!(
        "[run {} {:.2} s simulated, step {:.3e} s: {:.1} s wall]",
        s.name,
        s.duration_s,
        r.step_s,
        t0.elapsed().as_secs_f64()
    );
    r
}

fn run(s: &Scenario) -> Recording {
    run_with(&Config::default(), s)
}

fn ch<'a>(r: &'a Recording, name: &str) -> &'a [f64] {
    r.channel(name)
        .unwrap_or_else(|| panic!("channel {name} recorded"))
}

/// Samples of `x` with recorded time in [t0, t1).
fn window<'a>(r: &Recording, x: &'a [f64], t0: f64, t1: f64) -> &'a [f64] {
    let fs = r.sample_rate_hz;
    let i0 = (((t0 - r.start_s) * fs).round().max(0.0) as usize).min(x.len());
    let i1 = (((t1 - r.start_s) * fs).round().max(0.0) as usize).min(x.len());
    &x[i0..i1]
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn min(x: &[f64]) -> f64 {
    x.iter().fold(f64::INFINITY, |m, v| m.min(*v))
}

fn max(x: &[f64]) -> f64 {
    x.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
}

/// Hann-windowed DFT at frequency f (may be negative) of a real signal, scaled so that a
/// sine of amplitude A shows A at +-f, or of a complex signal (re, im), scaled so that a
/// vector of length A turning at f shows A at f. The mean is removed.
struct Dft {
    w: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
    fs: f64,
    gain: f64,
}

impl Dft {
    fn new(re: &[f64], im: Option<&[f64]>, fs: f64) -> Self {
        let n = re.len();
        let w: Vec<f64> = (0..n)
            .map(|i| 0.5 - 0.5 * (TAU * i as f64 / n as f64).cos())
            .collect();
        let m = mean(re);
        let re: Vec<f64> = re.iter().map(|v| v - m).collect();
        let complex = im.is_some();
        let im = match im {
            Some(y) => {
                let my = mean(y);
                y.iter().map(|v| v - my).collect()
            }
            None => vec![0.0; n],
        };
        // Real: the line is split between +f and -f.
        let gain = w.iter().sum::<f64>() * if complex { 1.0 } else { 0.5 };
        Self {
            w,
            re,
            im,
            fs,
            gain,
        }
    }

    fn amp(&self, f: f64) -> f64 {
        // Rotating phasor by recurrence, renormalised now and then.
        let d = -TAU * f / self.fs;
        let (ds, dc) = d.sin_cos();
        let (mut c, mut s) = (1.0, 0.0);
        let (mut ar, mut ai) = (0.0, 0.0);
        for i in 0..self.w.len() {
            let (xr, xi) = (self.w[i] * self.re[i], self.w[i] * self.im[i]);
            ar += xr * c - xi * s;
            ai += xr * s + xi * c;
            let nc = c * dc - s * ds;
            s = s * dc + c * ds;
            c = nc;
            if i % 1024 == 1023 {
                let g = 1.0 / (c * c + s * s).sqrt();
                c *= g;
                s *= g;
            }
        }
        (ar * ar + ai * ai).sqrt() / self.gain
    }

    /// Strongest point of the spectrum in [lo, hi] on a grid of `df`, refined to 0.01 Hz.
    fn strongest(&self, lo: f64, hi: f64, df: f64) -> (f64, f64) {
        let mut best = (lo, 0.0);
        let mut f = lo;
        while f <= hi {
            let a = self.amp(f);
            if a > best.1 {
                best = (f, a);
            }
            f += df;
        }
        let (mut f, top) = (best.0 - df, best.0 + df);
        while f <= top {
            let a = self.amp(f);
            if a > best.1 {
                best = (f, a);
            }
            f += 0.01;
        }
        best
    }

    /// A line near `f0`: the strongest point within +-1 Hz, whether it is a local maximum
    /// of the spectrum (not the edge of the search band), and the noise floor: the median
    /// of the spectrum over f0 +- 12 Hz leaving out f0 +- 2 Hz.
    fn line(&self, f0: f64) -> Line {
        let (f, a) = self.strongest(f0 - 1.0, f0 + 1.0, 0.05);
        let is_peak = self.amp(f - 0.1) < a && self.amp(f + 0.1) < a;
        let mut floor: Vec<f64> = (0..=240)
            .map(|k| f0 - 12.0 + 0.1 * k as f64)
            .filter(|g| (g - f0).abs() > 2.0)
            .map(|g| self.amp(g))
            .collect();
        floor.sort_by(|a, b| a.total_cmp(b));
        Line {
            expected_hz: f0,
            found_hz: f,
            amplitude: a,
            is_peak,
            floor: floor[floor.len() / 2],
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Line {
    expected_hz: f64,
    found_hz: f64,
    amplitude: f64,
    is_peak: bool,
    floor: f64,
}

impl Line {
    fn snr_db(&self) -> f64 {
        20.0 * (self.amplitude / self.floor).log10()
    }
    /// A resolved spectral line: a local maximum within 1 Hz of the expectation and at
    /// least 10 dB above the local noise floor.
    fn present(&self) -> bool {
        self.is_peak && (self.found_hz - self.expected_hz).abs() <= 1.0 && self.snr_db() >= 10.0
    }
}

/// Kinematics of a steady record: mean motor speed, sun, carrier and mesh frequencies,
/// supply frequency (mean of `f_supply`).
#[derive(Debug, Clone, Copy)]
struct Kin {
    rpm: f64,
    f_c: f64,
    f_m: f64,
    f_e: f64,
}

impl Kin {
    fn of(r: &Recording) -> Self {
        let rpm = mean(ch(r, "motor_speed_rpm"));
        let f_sun = rpm / 60.0;
        Kin {
            rpm,
            f_c: f_sun * ZS / (ZS + ZR),
            f_m: f_sun * ZS * ZR / (ZS + ZR),
            f_e: mean(ch(r, "f_supply")),
        }
    }
    /// The multiple of N f_c nearest to f_m = z_r f_c: where a fixed sensor sees the
    /// mesh-frequency energy of sequentially phased planets (McFadden and Smith 1985).
    fn f_fixed(&self) -> f64 {
        (self.f_m / (PLANETS * self.f_c)).round() * PLANETS * self.f_c
    }
    /// The current lines of Table 3: name and frequency.
    fn current_lines(&self) -> [(&'static str, f64); 4] {
        [
            ("|fe-fm|", (self.f_e - self.f_m).abs()),
            ("fe+fm", self.f_e + self.f_m),
            ("|fe-2fm|", (self.f_e - 2.0 * self.f_m).abs()),
            ("fe+2fm", self.f_e + 2.0 * self.f_m),
        ]
    }
}

/// The carrier angle [rad] at each sample, integrated from the recorded carrier speed
/// (trapezoidal rule, zero at the first sample: a constant offset only turns the frame).
fn carrier_angle(r: &Recording) -> Vec<f64> {
    let w: Vec<f64> = ch(r, "carrier_speed_rpm")
        .iter()
        .map(|v| v * TAU / 60.0)
        .collect();
    let dt = 1.0 / r.sample_rate_hz;
    let mut th = vec![0.0; w.len()];
    for i in 1..w.len() {
        th[i] = th[i - 1] + 0.5 * (w[i] + w[i - 1]) * dt;
    }
    th
}

/// The ring acceleration turned into the carrier frame, as a complex signal x + i y.
fn ring_acc_carrier_frame(r: &Recording) -> (Vec<f64>, Vec<f64>) {
    let (ax, ay) = (ch(r, "ring_acc_x"), ch(r, "ring_acc_y"));
    let th = carrier_angle(r);
    let mut x = Vec::with_capacity(ax.len());
    let mut y = Vec::with_capacity(ax.len());
    for i in 0..ax.len() {
        let (s, c) = th[i].sin_cos();
        x.push(c * ax[i] + s * ay[i]);
        y.push(-s * ax[i] + c * ay[i]);
    }
    (x, y)
}

const SPEEDS: [f64; 4] = [600.0, 900.0, 1200.0, 1500.0];

/// The steady runs of Table 3 (built-in `steady-*`: 2.5 s, the last 2 s recorded).
fn steady(k: usize) -> &'static Recording {
    static RUNS: [OnceLock<Recording>; 4] = [const { OnceLock::new() }; 4];
    RUNS[k].get_or_init(|| run(&built(&format!("steady-{}", SPEEDS[k] as u32))))
}

/// Planet angles off the equal spacing (0, 36 and 70 assembly steps of 360/105 deg, i.e.
/// 0, 123.43 and 240 deg): a set that still assembles but whose meshes no longer cancel at
/// the mesh frequency.
fn unequal_spacing() -> Config {
    let mut cfg = Config::default();
    let step = 360.0 / (ZS + ZR);
    cfg.planets.angles_deg = Some(vec![0.0, 36.0 * step, 70.0 * step]);
    cfg
}

/// The steady runs with [`unequal_spacing`].
fn unequal(k: usize) -> &'static Recording {
    static RUNS: [OnceLock<Recording>; 4] = [const { OnceLock::new() }; 4];
    RUNS[k].get_or_init(|| {
        run_with(
            &unequal_spacing(),
            &built(&format!("steady-{}", SPEEDS[k] as u32)),
        )
    })
}

/// Table 3 amplitudes of one steady record: (fixed-frame vibration line, carrier-frame
/// vibration line at f_m, f_e line of i_a, the four sidebands).
fn table3_amplitudes(r: &Recording) -> [f64; 7] {
    let k = Kin::of(r);
    let fs = r.sample_rate_hz;
    let vib = Dft::new(ch(r, "ring_acc_y"), None, fs);
    let (cx, cy) = ring_acc_carrier_frame(r);
    let car = Dft::new(&cx, Some(&cy), fs);
    let ia = Dft::new(ch(r, "i_a"), None, fs);
    let mut out = [0.0; 7];
    out[0] = vib.line(k.f_fixed()).amplitude;
    // The carrier-frame mesh line is a rotating vector: at +f_m or -f_m.
    out[1] = car.line(k.f_m).amplitude.max(car.line(-k.f_m).amplitude);
    out[2] = ia.line(k.f_e).amplitude;
    for (j, (_, f)) in k.current_lines().iter().enumerate() {
        out[3 + j] = ia.line(*f).amplitude;
    }
    out
}

mod table3 {
    use super::*;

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
            let vib = Dft::new(ch(r, "ring_acc_y"), None, fs);
            let (f_fix, a_fix) = vib.strongest(50.0, 1000.0, 0.1);
            let (cx, cy) = ring_acc_carrier_frame(r);
            let car = Dft::new(&cx, Some(&cy), fs);
            let (fp, ap) = car.strongest(50.0, 1000.0, 0.1);
            let (fn_, an) = car.strongest(-1000.0, -50.0, 0.1);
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
            let ia = Dft::new(ch(r, "i_a"), None, fs);
            let (f_top, a_top) = ia.strongest(5.0, 1000.0, 0.1);
            let fe = ia.line(kin.f_e);
            let torque = Dft::new(ch(r, "shaft_torque_motor_sun"), None, fs).line(kin.f_m);
            let force = Dft::new(ch(r, "sun_mesh_force_1"), None, fs).line(kin.f_m);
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
            let ia = Dft::new(ch(r, "i_a"), None, fs);
            let fe = ia.line(kin.f_e);
            let torque = Dft::new(ch(r, "shaft_torque_motor_sun"), None, fs);
            let t1 = torque.line(kin.f_m);
            let t2 = torque.line(2.0 * kin.f_m);
            let vib = Dft::new(ch(r, "ring_acc_y"), None, fs);
            let (f_vib, a_vib) = vib.strongest(50.0, 1000.0, 0.1);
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
}

mod start_stop {
    use super::*;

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
}

mod frequency_step {
    use super::*;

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
            let at_limit =
                is.iter().filter(|v| **v > 0.99 * limit).count() as f64 / r.sample_rate_hz;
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
}

mod load_drop {
    use super::*;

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
}

mod faults {
    use super::*;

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
}

mod load_series {
    use super::*;
    use time_indices::indices;

    /// Figs. 33-34 scaled to this rig: at 600 rpm, current indices against the load.
    #[test]
    fn current_indices_against_load() {
        let base = built("load-series");
        let levels = base.series.as_ref().expect("a series").load_n_m.clone();
        let runs: Vec<Recording> = std::thread::scope(|sc| {
            let hs: Vec<_> = levels
                .iter()
                .map(|&l| {
                    let mut s = base.clone();
                    s.load.torque = Profile::constant(l);
                    sc.spawn(move || run(&s))
                })
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut rows = Vec::new();
        for (l, r) in levels.iter().zip(&runs) {
            // A whole number of supply periods: a fractional one biases the RMS by more
            // than the load changes it.
            let ia = ch(r, "i_a");
            let periods = (ia.len() as f64 * Kin::of(r).f_e / r.sample_rate_hz).floor();
            let n = (periods * r.sample_rate_hz / Kin::of(r).f_e).round() as usize;
            let ix = indices(&ia[..n]);
            eprintln!(
                "Load series {l:5.1} N m | i_sd {:.3} A i_sq {:.3} A | RMS {:.4} A | peak {:.4} A | crest {:.5} | impulse {:.5} | margin {:.5} | kurtosis {:.4}",
                mean(ch(r, "i_sd")),
                mean(ch(r, "i_sq")),
                ix[0],
                ix[1],
                ix[2],
                ix[3],
                ix[4],
                ix[5]
            );
            rows.push(ix);
        }
        let sine = indices(
            &(0..12800)
                .map(|i| (TAU * i as f64 / 640.0).sin())
                .collect::<Vec<_>>(),
        );
        eprintln!(
            "Load series pure sine | crest {:.5} | impulse {:.5} | margin {:.5} | kurtosis {:.4}",
            sine[2], sine[3], sine[4], sine[5]
        );
        for w in rows.windows(2) {
            assert!(w[1][0] > w[0][0] && w[1][1] > w[0][1], "RMS and peak rise");
        }
        // The shape indices stay those of a sine: the current is the large magnetising
        // current plus a small torque current, filtered of its PWM ripple; the falls of
        // Figs. 33-34 are not reproduced (docs/validation.md).
        for row in &rows {
            for j in 2..5 {
                assert!((row[j] / sine[j] - 1.0).abs() < 0.01, "index {j}: {row:?}");
            }
        }
    }
}

/// Time-domain indices (RMS, peak, crest, impulse, margin, kurtosis) of the analysis crate.
mod time_indices {
    pub fn indices(x: &[f64]) -> [f64; 6] {
        let t = epicycle_analysis::time_indices(x).expect("enough finite samples");
        [
            t.rms,
            t.peak,
            t.crest_factor,
            t.impulse_factor,
            t.margin_factor,
            t.kurtosis,
        ]
    }
}

mod convergence {
    use super::*;

    /// Halving the solver step (5e-6 s instead of 1e-5 s, same 12.8 kHz output) changes the
    /// amplitudes of the resolved Table 3 lines by less than 1 %: at 1200 rpm (vibration
    /// and f_e) and at 600 rpm with unequal planet spacing (also f_e +- f_m).
    #[test]
    fn halving_the_step_changes_the_table3_lines_by_less_than_one_percent() {
        let mut s = built("steady-1200");
        s.solver.step_s = 5e-6;
        let fine = run(&s);
        let coarse = steady(2);
        assert!(fine.step_s < 0.6 * coarse.step_s);
        let a = table3_amplitudes(coarse);
        let b = table3_amplitudes(&fine);
        let names = [
            "vibration 87 f_c (fixed)",
            "vibration f_m (carrier)",
            "i_a f_e",
            "i_a |fe-fm|",
            "i_a fe+fm",
            "i_a |fe-2fm|",
            "i_a fe+2fm",
        ];
        for j in 0..7 {
            let rel = (b[j] - a[j]) / a[j];
            if j >= 3 {
                // Sidebands at the noise floor: reported, not checked (below).
                eprintln!(
                    "Convergence 1200 rpm | {} | {:.6e} -> {:.6e} ({:+.2} %, noise)",
                    names[j],
                    a[j],
                    b[j],
                    100.0 * rel
                );
                continue;
            }
            eprintln!(
                "Convergence 1200 rpm | {} | h {:.4e} s: {:.6e} | h {:.4e} s: {:.6e} | change {:+.4} %",
                names[j],
                coarse.step_s,
                a[j],
                fine.step_s,
                b[j],
                100.0 * rel
            );
            assert!(rel.abs() < 0.01, "{}: {rel}", names[j]);
        }
        // The sidebands themselves, where they exist: unequal planet spacing, 600 rpm.
        let mut s = built("steady-600");
        s.solver.step_s = 5e-6;
        let fine = run_with(&unequal_spacing(), &s);
        let coarse = unequal(0);
        let a = table3_amplitudes(coarse);
        let b = table3_amplitudes(&fine);
        for j in 0..7 {
            let rel = (b[j] - a[j]) / a[j];
            eprintln!(
                "Convergence unequal spacing 600 rpm | {} | h {:.4e} s: {:.6e} | h {:.4e} s: {:.6e} | change {:+.4} %",
                names[j],
                coarse.step_s,
                a[j],
                fine.step_s,
                b[j],
                100.0 * rel
            );
            if j < 5 {
                assert!(rel.abs() < 0.01, "{}: {rel}", names[j]);
            }
        }
    }
}
