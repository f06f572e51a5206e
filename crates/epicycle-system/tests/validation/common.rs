//! What the validation tests share: the runs (each simulated once, cached), channel
//! windows and statistics, the kinematics of a steady record, and the spectral lines.
//!
//! The signal analysis is a Hann-windowed single-frequency DFT evaluated on a fine
//! frequency grid ([`epicycle_testkit::lines`]), enough to locate a line to a few
//! hundredths of a hertz in a 2 s record.

pub(crate) use epicycle_params::Config;
pub(crate) use epicycle_system::{Recording, Scenario, simulate};
pub(crate) use epicycle_testkit::lines::Lines;
pub(crate) use std::f64::consts::TAU;
use std::sync::OnceLock;

/// Teeth of the paper's set.
pub(crate) const ZS: f64 = 17.0;
pub(crate) const ZR: f64 = 88.0;
pub(crate) const PLANETS: f64 = 3.0;

pub(crate) fn built(name: &str) -> Scenario {
    Scenario::built_in(name)
        .expect("built-in scenario")
        .expect("built-in scenario parses")
}

pub(crate) fn run_with(cfg: &Config, s: &Scenario) -> Recording {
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

pub(crate) fn run(s: &Scenario) -> Recording {
    run_with(&Config::default(), s)
}

pub(crate) fn ch<'a>(r: &'a Recording, name: &str) -> &'a [f64] {
    r.channel(name)
        .unwrap_or_else(|| panic!("channel {name} recorded"))
}

/// Samples of `x` with recorded time in [t0, t1).
pub(crate) fn window<'a>(r: &Recording, x: &'a [f64], t0: f64, t1: f64) -> &'a [f64] {
    let fs = r.sample_rate_hz;
    let i0 = (((t0 - r.start_s) * fs).round().max(0.0) as usize).min(x.len());
    let i1 = (((t1 - r.start_s) * fs).round().max(0.0) as usize).min(x.len());
    &x[i0..i1]
}

pub(crate) fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

pub(crate) fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

pub(crate) fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0, |m, v| m.max(v.abs()))
}

pub(crate) fn min(x: &[f64]) -> f64 {
    x.iter().fold(f64::INFINITY, |m, v| m.min(*v))
}

pub(crate) fn max(x: &[f64]) -> f64 {
    x.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
}

/// A line near `f0` in the spectrum of a record: see [`LineNear::line`].
pub(crate) trait LineNear {
    /// A line near `f0`: the strongest point within +-1 Hz (a 0.05 Hz grid refined to
    /// 0.01 Hz), whether it is a local maximum of the spectrum (not the edge of the search
    /// band), and the noise floor: the median of the spectrum over f0 +- 12 Hz leaving out
    /// f0 +- 2 Hz.
    fn line(&self, f0: f64) -> Line;
}

impl LineNear for Lines {
    fn line(&self, f0: f64) -> Line {
        let (f, a) = self.strongest(f0 - 1.0, f0 + 1.0, 0.05, 0.01);
        let is_peak = self.amplitude(f - 0.1) < a && self.amplitude(f + 0.1) < a;
        let mut floor: Vec<f64> = (0..=240)
            .map(|k| f0 - 12.0 + 0.1 * k as f64)
            .filter(|g| (g - f0).abs() > 2.0)
            .map(|g| self.amplitude(g))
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
pub(crate) struct Line {
    pub(crate) expected_hz: f64,
    pub(crate) found_hz: f64,
    pub(crate) amplitude: f64,
    pub(crate) is_peak: bool,
    pub(crate) floor: f64,
}

impl Line {
    pub(crate) fn snr_db(&self) -> f64 {
        20.0 * (self.amplitude / self.floor).log10()
    }
    /// A resolved spectral line: a local maximum within 1 Hz of the expectation and at
    /// least 10 dB above the local noise floor.
    pub(crate) fn present(&self) -> bool {
        self.is_peak && (self.found_hz - self.expected_hz).abs() <= 1.0 && self.snr_db() >= 10.0
    }
}

/// Kinematics of a steady record: mean motor speed, sun, carrier and mesh frequencies,
/// supply frequency (mean of `f_supply`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kin {
    pub(crate) rpm: f64,
    pub(crate) f_c: f64,
    pub(crate) f_m: f64,
    pub(crate) f_e: f64,
}

impl Kin {
    pub(crate) fn of(r: &Recording) -> Self {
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
    pub(crate) fn f_fixed(&self) -> f64 {
        (self.f_m / (PLANETS * self.f_c)).round() * PLANETS * self.f_c
    }
    /// The current lines of Table 3: name and frequency.
    pub(crate) fn current_lines(&self) -> [(&'static str, f64); 4] {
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
pub(crate) fn carrier_angle(r: &Recording) -> Vec<f64> {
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
pub(crate) fn ring_acc_carrier_frame(r: &Recording) -> (Vec<f64>, Vec<f64>) {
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

pub(crate) const SPEEDS: [f64; 4] = [600.0, 900.0, 1200.0, 1500.0];

/// The steady runs of Table 3 (built-in `steady-*`: 2.5 s, the last 2 s recorded).
pub(crate) fn steady(k: usize) -> &'static Recording {
    static RUNS: [OnceLock<Recording>; 4] = [const { OnceLock::new() }; 4];
    RUNS[k].get_or_init(|| run(&built(&format!("steady-{}", SPEEDS[k] as u32))))
}

/// Planet angles off the equal spacing (0, 36 and 70 assembly steps of 360/105 deg, i.e.
/// 0, 123.43 and 240 deg): a set that still assembles but whose meshes no longer cancel at
/// the mesh frequency.
pub(crate) fn unequal_spacing() -> Config {
    let mut cfg = Config::default();
    let step = 360.0 / (ZS + ZR);
    cfg.planets.angles_deg = Some(vec![0.0, 36.0 * step, 70.0 * step]);
    cfg
}

/// The steady runs with [`unequal_spacing`].
pub(crate) fn unequal(k: usize) -> &'static Recording {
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
pub(crate) fn table3_amplitudes(r: &Recording) -> [f64; 7] {
    let k = Kin::of(r);
    let fs = r.sample_rate_hz;
    let vib = Lines::hann(ch(r, "ring_acc_y"), fs);
    let (cx, cy) = ring_acc_carrier_frame(r);
    let car = Lines::hann_complex(&cx, &cy, fs);
    let ia = Lines::hann(ch(r, "i_a"), fs);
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
