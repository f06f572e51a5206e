//! The sensors of the parameter file (`epicycle_system::sensors`, `docs/sensors.md`).

use crate::short;
use epicycle_params::{
    Bandwidth, Clock, Config, EncoderShaft, HighPass, PathWindow, Phase, Resonance, Sensor,
    SensorKind, SensorShaft, TorqueShaft,
};
use epicycle_system::SystemError;
use epicycle_system::internals::{
    Accelerometer, Encoder, HighPassFilter, Lowpass, Measurand, Resonator, Transducer, Window,
    high_pass_magnitude, lowpass_magnitude, resonance_magnitude,
};
use epicycle_system::simulate;
use std::f64::consts::PI;

/// An ideal accelerometer at `angle_deg`: flat (no mounted resonance) and DC-coupled
/// (no high-pass), Hann window of b = 180 deg.
fn sensor(name: &str, angle_deg: f64) -> Sensor {
    Sensor {
        angle_deg: Some(angle_deg),
        resonance_hz: Resonance(None),
        high_pass_hz: HighPass(None),
        ..Sensor::new(name, SensorKind::Accelerometer)
    }
}

#[test]
fn the_window_coefficients_are_its_fourier_series() {
    // c_k = 1/(2 pi) int w(d) e^(-i k d) dd by the midpoint rule (the windows are
    // continuous, their kinks at +/- b and 0 cost O(1/M^2)).
    let m = 200_000;
    for w in [
        Window::Hann { half_width: PI },
        Window::Hann {
            half_width: PI / 3.0,
        },
        Window::Hann {
            half_width: PI / 4.0,
        },
        Window::Exponential {
            decay: 0.5,
            floor: 0.05,
        },
        Window::Exponential {
            decay: 2.0,
            floor: 0.0,
        },
    ] {
        for k in 0..12i64 {
            let sum: f64 = (0..m)
                .map(|j| {
                    let d = -PI + 2.0 * PI * (j as f64 + 0.5) / m as f64;
                    w.weight(d) * (k as f64 * d).cos()
                })
                .sum();
            let numeric = sum / m as f64;
            let closed = w.coefficient(k);
            assert!(
                (numeric - closed).abs() < 1e-9,
                "{w:?}, k = {k}: {numeric} vs {closed}"
            );
            assert_eq!(w.coefficient(-k), closed);
        }
    }
    // Feng and Zuo's raised cosine: 1/2, 1/4, and nothing else.
    let h = Window::Hann { half_width: PI };
    assert_eq!((h.coefficient(0), h.coefficient(1)), (0.5, 0.25));
    assert!(h.coefficient(2).abs() < 1e-17 && h.coefficient(5).abs() < 1e-17);
}

/// Synthetic ring-planet mesh forces of a fixed ring, F_n = F(z_r phi_n): the mesh
/// position of planet n is that of the ring tooth it stands at, so the set is
/// sequentially phased when the planets are equally spaced and N does not divide z_r.
/// F(x) = sum_m A_m e^(i m x), A_0 the mean, A_-m = conj(A_m).
fn mesh_force(x: f64, harmonics: &[(f64, f64)], mean: f64) -> f64 {
    mean + harmonics
        .iter()
        .enumerate()
        .map(|(m, (a, ph))| a * ((m + 1) as f64 * x + ph).cos())
        .sum::<f64>()
}

/// The synthetic gear set and sensor of the line test.
struct Synthetic<'a> {
    /// Ring teeth.
    z_r: i64,
    /// Planet angles on the carrier [rad].
    psi: &'a [f64],
    /// Mesh harmonics (amplitude [N], phase [rad]), the first mesh harmonic first.
    harmonics: &'a [(f64, f64)],
    /// Mean mesh force [N].
    mean: f64,
    /// Sensor angle [rad].
    theta_s: f64,
    /// c_e / m_p [1/kg].
    scale: f64,
}

/// The closed-form line of the path term at q f_c:
///
/// ```text
/// y(t) = c_e / m_p sum_q e^(i q w_c t) [sum_n g_n e^(i q psi_n)]
///                           sum_m A_m c_(q - m z_r) e^(-i (q - m z_r) theta_s)
/// ```
///
/// (the product of the window's series and the mesh force's, summed over the
/// planets), whose real line at q > 0 has the amplitude 2 |X_q|.
fn predicted(q: i64, w: &Window, set: &Synthetic, gains: &[f64]) -> f64 {
    let Synthetic {
        z_r,
        psi,
        harmonics,
        mean,
        theta_s,
        scale,
    } = *set;
    let (mut pr, mut pi) = (0.0, 0.0);
    for (p, g) in psi.iter().zip(gains) {
        pr += g * (q as f64 * p).cos();
        pi += g * (q as f64 * p).sin();
    }
    let (mut sr, mut si) = (0.0, 0.0);
    let mut add = |a_re: f64, a_im: f64, m: i64| {
        let k = q - m * z_r;
        let c = w.coefficient(k);
        let (s, co) = (-(k as f64) * theta_s).sin_cos();
        sr += c * (a_re * co - a_im * s);
        si += c * (a_re * s + a_im * co);
    };
    add(mean, 0.0, 0);
    for (i, (a, ph)) in harmonics.iter().enumerate() {
        let m = (i + 1) as i64;
        add(0.5 * a * ph.cos(), 0.5 * a * ph.sin(), m);
        add(0.5 * a * ph.cos(), -0.5 * a * ph.sin(), -m);
    }
    2.0 * scale * (pr * sr - pi * si).hypot(pr * si + pi * sr)
}

/// Amplitude of the line q of one period of `y` (a rectangular DFT: exact for whole
/// periods).
fn line(y: &[f64], q: i64) -> f64 {
    let n = y.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (j, v) in y.iter().enumerate() {
        let (s, c) = (2.0 * PI * q as f64 * j as f64 / n).sin_cos();
        re += v * c;
        im -= v * s;
    }
    2.0 * re.hypot(im) / n
}

/// McFadden and Smith (1985): a fixed sensor on the ring of a set of identical,
/// equally spaced, sequentially phased planets hears only multiples of N f_c near each
/// mesh harmonic; unequal path gains bring f_m +/- f_c back. The path term of the
/// accelerometer on synthetic mesh forces, one carrier revolution sampled at 2048
/// points, against the closed form above: every line to 1e-9 of the largest.
#[test]
fn a_fixed_sensor_hears_multiples_of_n_fc_unless_the_planets_differ() {
    let (z_r, n_p) = (88i64, 3usize);
    let psi: Vec<f64> = (0..n_p).map(|n| 2.0 * PI * n as f64 / n_p as f64).collect();
    let harmonics = [(100.0, 0.3), (40.0, -1.1)];
    let mean = 500.0;
    let (a_r, m_ring, theta_s) = (20f64.to_radians(), 2.0, 0.7f64);
    let samples = 2048;
    for (half_width_deg, gains) in [
        (180.0, vec![1.0, 1.0, 1.0]),
        (60.0, vec![1.0, 1.0, 1.0]),
        (180.0, vec![1.0, 0.8, 1.15]),
        (60.0, vec![1.0, 0.8, 1.15]),
    ] {
        let mut s = sensor("acc", theta_s.to_degrees());
        s.half_width_deg = half_width_deg;
        s.planet_gains = gains.clone();
        let acc = Accelerometer::new(&s, &psi, a_r, m_ring, 1e-5, "sensors.0").unwrap();
        let w = Window::of(&s);
        let y: Vec<f64> = (0..samples)
            .map(|j| {
                let theta_c = 2.0 * PI * j as f64 / samples as f64;
                let f: Vec<f64> = psi
                    .iter()
                    .map(|p| mesh_force(z_r as f64 * (p + theta_c), &harmonics, mean))
                    .collect();
                acc.path_acceleration(theta_c, &f)
            })
            .collect();
        let scale = a_r.sin() / m_ring;
        let set = Synthetic {
            z_r,
            psi: &psi,
            harmonics: &harmonics,
            mean,
            theta_s,
            scale,
        };
        let lines: Vec<(i64, f64, f64)> = (1..=2 * z_r + 20)
            .map(|q| {
                let p = predicted(q, &w, &set, &gains);
                (q, line(&y, q), p)
            })
            .collect();
        let largest = lines.iter().map(|l| l.1).fold(0.0, f64::max);
        let agreement = lines
            .iter()
            .map(|l| (l.1 - l.2).abs() / largest)
            .fold(0.0, f64::max);
        eprintln!(
            "b = {half_width_deg} deg, gains {gains:?}: lines against the closed form, worst {agreement:.2e} of the largest ({largest:.4e} m/s^2)"
        );
        for &(q, got, want) in &lines {
            assert!(
                (got - want).abs() <= 1e-9 * largest,
                "b = {half_width_deg}, gains {gains:?}, q = {q}: {got} vs {want}"
            );
        }
        let at = |q: i64| lines[(q - 1) as usize].1;
        let equal = gains.iter().all(|g| *g == 1.0);
        if equal {
            // Only multiples of N f_c: nothing at f_m = 88 f_c or f_m + f_c = 89 f_c
            // (f_m - f_c = 87 f_c = 29 N f_c is heard). What is left off them is
            // rounding for the raised cosine (three coefficients), and for b = 60 deg
            // the fold of the window's tail (c_k ~ k^-3) past the 2048 points of the
            // sampled revolution.
            let worst = lines
                .iter()
                .filter(|l| l.0 % n_p as i64 != 0)
                .map(|l| l.1 / largest)
                .fold(0.0, f64::max);
            eprintln!(
                "b = {half_width_deg} deg, equal gains: largest line off the multiples of N f_c {worst:.2e} of the largest"
            );
            let tol = if half_width_deg == 180.0 { 1e-12 } else { 1e-9 };
            assert!(worst <= tol, "b = {half_width_deg}: {worst}");
            if half_width_deg == 180.0 {
                // One line per mesh harmonic, N a_m c_1 c_e / m_p: at 87 f_c =
                // f_m - f_c (z_r = 88 = 1 mod 3) and 177 f_c = 2 f_m + f_c.
                assert!((at(87) - 3.0 * 100.0 * 0.25 * scale).abs() < 1e-9 * largest);
                assert!((at(177) - 3.0 * 40.0 * 0.25 * scale).abs() < 1e-9 * largest);
                assert!(at(90) < 1e-12 * largest && at(84) < 1e-12 * largest);
            }
        } else {
            // f_m +/- f_c appear, with the gains' DFT: |sum g_n e^(i q psi_n)| / N.
            assert!(at(89) > 1e-3 * largest && at(88) > 1e-3 * largest);
            eprintln!(
                "b = {half_width_deg} deg, gains {gains:?}: lines 86..=90 f_c: {:.4e} {:.4e} {:.4e} {:.4e} {:.4e} m/s^2",
                at(86),
                at(87),
                at(88),
                at(89),
                at(90)
            );
        }
    }
}

/// The discrete resonance: gain 1 at DC and 1 / (2 zeta) at f_n exactly (bilinear,
/// prewarped at f_n), within 1.6 % of the analog gain over the recorded band of the
/// defaults (to 5.12 kHz, f_n = 25 kHz, 102.4 kHz grid), and a stepped sine settles
/// to the discrete gain.
#[test]
fn the_transducer_is_the_mounted_resonance() {
    let h = 1.0 / 102_400.0;
    let (f_n, zeta) = (25_000.0, 0.02);
    let r = Resonator::new(f_n, zeta, h);
    assert!((r.magnitude(0.0, h) - 1.0).abs() < 1e-12);
    assert!((r.magnitude(f_n, h) - 1.0 / (2.0 * zeta)).abs() < 1e-9 / zeta);
    let mut worst = 0.0f64;
    for i in 0..=512 {
        let f = 5_120.0 * i as f64 / 512.0;
        let e = r.magnitude(f, h) / resonance_magnitude(f, f_n, zeta) - 1.0;
        worst = worst.max(e.abs());
    }
    eprintln!("bilinear resonance, f_n 25 kHz: largest gain error to 5.12 kHz {worst:.4e}");
    assert!(worst < 0.016, "{worst}");
    // The peak of the discrete response is at f_n (to 10 Hz).
    let peak = (0..5000)
        .map(|i| 20_000.0 + i as f64 * 2.0)
        .max_by(|a, b| r.magnitude(*a, h).total_cmp(&r.magnitude(*b, h)))
        .unwrap();
    assert!((peak - f_n).abs() <= 10.0, "{peak}");
    // A sine at 3 kHz through the stepped filter, settled on its first value.
    let mut s = Resonator::new(3_000.0, 0.05, h);
    let w = 2.0 * PI * 3_000.0;
    s.settle(0.0);
    let y: Vec<f64> = (0..20_000)
        .map(|j| s.step((w * j as f64 * h).sin()))
        .collect();
    let amp = y[10_000..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((amp - s.magnitude(3_000.0, h)).abs() < 2e-3 * amp, "{amp}");
    // Settled on a constant, it stays there.
    let mut c = Resonator::new(25_000.0, 0.02, h);
    c.settle(3.0);
    assert!((0..100).all(|_| (c.step(3.0) - 3.0).abs() < 1e-12));
}

/// The discrete high-pass (bilinear, prewarped at f_c = 0.5 Hz, 102.4 kHz grid): gain
/// 0 at DC, 1 / sqrt(2) at f_c and 1 at the grid's Nyquist frequency; the analog gain
/// f / sqrt(f^2 + f_c^2) to 1e-9 from 0.01 Hz to Nyquist; the stepped filter's gain
/// for sines of 0.1, 0.5, 2, 10 and 1000 Hz; a constant gives 0 from the first sample
/// on; a step decays with tau = 1 / w_c.
#[test]
fn the_high_pass_is_the_discharge_corner() {
    let h = 1.0 / 102_400.0;
    let f_c = 0.5;
    let hp = HighPassFilter::new(f_c, h);
    assert_eq!(hp.magnitude(0.0, h), 0.0);
    assert!((hp.magnitude(f_c, h) - 0.5f64.sqrt()).abs() < 1e-12);
    assert!((hp.magnitude(51_200.0, h) - 1.0).abs() < 1e-12);
    // The formula's gain on a logarithmic grid, 0.01 Hz to the Nyquist frequency.
    let mut worst = 0.0f64;
    for i in 0..=700 {
        let f = 0.01 * 10f64.powf(i as f64 / 100.0);
        let f = f.min(51_200.0);
        let e = hp.magnitude(f, h) / high_pass_magnitude(f, f_c) - 1.0;
        worst = worst.max(e.abs());
    }
    eprintln!(
        "bilinear high-pass, f_c 0.5 Hz: largest gain error, 0.01 Hz to 51.2 kHz {worst:.2e}"
    );
    assert!(worst < 1e-9, "{worst}");
    // Stepped sines: 8 s (25 tau) to settle, then the amplitude over 10 s (a whole
    // number of periods of each, so sine and cosine are orthogonal on the samples).
    let (settle, len) = (8 * 102_400, 10 * 102_400);
    let mut worst_formula = 0.0f64;
    let mut worst_analog = 0.0f64;
    for f in [0.1, 0.5, 2.0, 10.0, 1_000.0] {
        let mut s = HighPassFilter::new(f_c, h);
        let w = 2.0 * PI * f * h;
        s.settle(0.0);
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..settle + len {
            let y = s.step((w * j as f64).sin());
            if j >= settle {
                let (sn, cs) = (w * j as f64).sin_cos();
                re += y * cs;
                im += y * sn;
            }
        }
        let amp = 2.0 * re.hypot(im) / len as f64;
        let (d, a) = (hp.magnitude(f, h), high_pass_magnitude(f, f_c));
        eprintln!("high-pass at {f} Hz: stepped gain {amp:.9}, discrete {d:.9}, analog {a:.9}");
        worst_formula = worst_formula.max((amp / d - 1.0).abs());
        worst_analog = worst_analog.max((amp / a - 1.0).abs());
    }
    eprintln!(
        "high-pass, stepped sines: against the discrete gain {worst_formula:.2e}, against the analog {worst_analog:.2e}"
    );
    assert!(worst_formula < 1e-8, "{worst_formula}");
    assert!(worst_analog < 1e-8, "{worst_analog}");
    // Settled on a constant, exactly 0 from the first sample on.
    let mut c = HighPassFilter::new(f_c, h);
    c.settle(2.87);
    assert!((0..100_000).all(|_| c.step(2.87) == 0.0));
    // A step of 1 after it: y_n = b p^n, e^(-1) at t = tau = 1 / w_c (to 1e-4).
    let tau = 1.0 / (2.0 * PI * f_c);
    let n = (tau / h).round() as usize;
    let mut y = 0.0;
    for _ in 0..=n {
        y = c.step(3.87);
    }
    eprintln!(
        "high-pass step response at tau = {tau:.4} s: {y:.6} (e^-1 = {:.6})",
        (-1.0f64).exp()
    );
    assert!(
        (y / (-(n as f64 * h) / tau).exp() - 1.0).abs() < 1e-4,
        "{y}"
    );
}

/// In a run of steady-1200 the default sensor's high-pass (0.5 Hz) takes the mean mesh
/// force's DC part out of the channel; DC-coupled, the channel keeps it.
///
/// The bound: the filter removes the first sample's instantaneous value u_0, not the
/// DC D, and the difference decays with tau = 1 / w_c = 0.318 s. Over the last 0.5 s
/// of a 1 s run its mean is at most (tau / 0.5) (e^(-0.5 / tau) - e^(-1 / tau)) =
/// 0.105 of |u_0 - D|, which is within the channel's swing about its mean; the lines
/// at multiples of f_c (3.24 Hz), which the high-pass passes (gain 0.988 at f_c),
/// leave in either channel the same mean over a window that is not a whole number of
/// their periods: |mean of the DC-coupled channel there - D|.
#[test]
fn the_high_pass_removes_the_mean_mesh_force() {
    let mut ac = sensor("acc_ac", 90.0);
    ac.high_pass_hz = HighPass::default();
    assert_eq!(ac.high_pass_hz, HighPass(Some(0.5)));
    let cfg = Config {
        sensors: vec![ac, sensor("acc_dc", 90.0)],
        ..Config::default()
    };
    let s = short("steady-1200", 1.0);
    let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
    let (x, y) = (
        rec.channel("acc_ac").unwrap(),
        rec.channel("acc_dc").unwrap(),
    );
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    // D: the DC-coupled channel's mean over the whole second (3.2 carrier periods).
    let d = mean(y);
    let swing = y.iter().fold(0.0f64, |m, v| m.max((v - d).abs()));
    let last = x.len() - (0.5 * rec.sample_rate_hz) as usize;
    let (m_ac, m_dc) = (mean(&x[last..]), mean(&y[last..]));
    let tau = 1.0 / (2.0 * PI * 0.5);
    let decay = tau / 0.5 * ((-0.5 / tau).exp() - (-1.0 / tau).exp());
    let bound = decay * swing + (m_dc - d).abs();
    eprintln!(
        "steady-1200, last 0.5 s of 1 s: mean {m_ac:.4} mV high-passed, {m_dc:.4} mV DC-coupled (whole record {d:.4} mV, swing {swing:.2} mV); bound {bound:.3} mV"
    );
    // The DC-coupled channel keeps the DC (28.7 mV over the 2 s of the scenario).
    assert!((m_dc - 28.7).abs() < 0.5, "{m_dc}");
    assert!(m_ac.abs() < bound, "{m_ac} against {bound}");
    assert!(m_ac.abs() < 0.05 * m_dc, "{m_ac}");
    // What the high-pass leaves: the lines, about as large as in the DC-coupled channel.
    let std = |v: &[f64], m: f64| {
        (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let (s_ac, s_dc) = (std(&x[last..], m_ac), std(&y[last..], m_dc));
    eprintln!("std over the last 0.5 s: {s_ac:.4} mV high-passed, {s_dc:.4} mV DC-coupled");
    assert!((s_ac / s_dc - 1.0).abs() < 0.01, "{s_ac} against {s_dc}");
}

/// The Hann-windowed DFT of the segment [start, start + len) of `x` at `f` [Hz]
/// (sampled at `fs`).
fn dft(x: &[f64], fs: f64, f: f64, start: usize, len: usize) -> (f64, f64) {
    let (mut re, mut im) = (0.0, 0.0);
    for j in 0..len {
        let w = 0.5 - 0.5 * (2.0 * PI * j as f64 / len as f64).cos();
        let (s, c) = (2.0 * PI * f * j as f64 / fs).sin_cos();
        re += w * x[start + j] * c;
        im -= w * x[start + j] * s;
    }
    (re, im)
}

/// H1 = sum conj(X) Y / sum |X|^2 over half-overlapping Hann segments.
fn h1(x: &[f64], y: &[f64], fs: f64, f: f64, len: usize) -> f64 {
    let (mut cr, mut ci, mut pxx) = (0.0, 0.0, 0.0);
    let mut start = 0;
    while start + len <= x.len() {
        let (xr, xi) = dft(x, fs, f, start, len);
        let (yr, yi) = dft(y, fs, f, start, len);
        cr += xr * yr + xi * yi;
        ci += xr * yi - xi * yr;
        pxx += xr * xr + xi * xi;
        start += len / 2;
    }
    cr.hypot(ci) / pxx
}

/// The transducer's resonance where it is configured: a missing sun tooth's impacts
/// excite the ring broadly; two sensors at one place, one flat and one with a mounted
/// resonance at 3 kHz (zeta 0.05), give the transducer's response as the ratio of
/// their spectra. Its peak is at 3 kHz, of height 1 / (2 zeta) = 10, and its shape
/// the discrete resonance's.
#[test]
fn the_mounted_resonance_shows_in_a_broadband_spectrum() {
    let mut cfg: Config = epicycle_params::load_str(
        "[[gear_faults]]\nkind = \"missing\"\ngear = \"sun\"\n",
        "fault.toml",
    )
    .unwrap();
    let mut res = sensor("acc_resonant", 90.0);
    res.resonance_hz = Resonance(Some(3_000.0));
    res.damping_ratio = 0.05;
    cfg.sensors = vec![sensor("acc_flat", 90.0), res];
    let mut s = short("steady-1200", 0.35);
    s.output.from_s = 0.05;
    let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
    let (x, y) = (
        rec.channel("acc_flat").unwrap(),
        rec.channel("acc_resonant").unwrap(),
    );
    let c = rec
        .channels
        .iter()
        .find(|c| c.name == "acc_resonant")
        .unwrap();
    assert_eq!(c.unit, "mV");
    let fs = rec.sample_rate_hz;
    let h = rec.step_s;
    let len = 1024;
    let (peak, height) = (0..=400)
        .map(|i| {
            let f = 1_000.0 + 10.0 * i as f64;
            (f, h1(x, y, fs, f, len))
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let want = Resonator::new(3_000.0, 0.05, h);
    // Where the resonance is: the centre of its half-power band (interpolated on the
    // 10 Hz grid), in the estimate and in the discrete resonator. The peak of |H1|
    // itself is not it: the band is 300 Hz wide and flat to 2 % within 30 Hz of its
    // top, where the estimate from six segments scatters by about as much.
    let band_centre = |g: &dyn Fn(f64) -> f64| {
        let grid: Vec<(f64, f64)> = (0..=400)
            .map(|i| {
                let f = 1_000.0 + 10.0 * i as f64;
                (f, g(f))
            })
            .collect();
        let top = grid.iter().fold(0.0f64, |m, p| m.max(p.1));
        let half = top / 2f64.sqrt();
        let cross = |a: (f64, f64), b: (f64, f64)| a.0 + (b.0 - a.0) * (half - a.1) / (b.1 - a.1);
        let up = grid.windows(2).find(|w| w[0].1 < half && w[1].1 >= half);
        let down = grid
            .windows(2)
            .rev()
            .find(|w| w[0].1 >= half && w[1].1 < half);
        match (up, down) {
            (Some(u), Some(d)) => 0.5 * (cross(u[0], u[1]) + cross(d[0], d[1])),
            _ => f64::NAN,
        }
    };
    let centre = band_centre(&|f| h1(x, y, fs, f, len));
    let centre_want = band_centre(&|f| want.magnitude(f, h));
    eprintln!(
        "mounted resonance: peak of |H1| at {peak} Hz, {height:.3}; half-power centre {centre:.1} Hz against the discrete resonator's {centre_want:.1} Hz (configured 3000 Hz, 1/(2 zeta) = 10)"
    );
    assert!(
        (centre - centre_want).abs() <= 20.0,
        "{centre} {centre_want}"
    );
    assert!((peak - 3_000.0).abs() <= 50.0, "{peak}");
    assert!((height - 10.0).abs() < 0.5, "{height}");
    let mut worst = 0.0f64;
    for f in [500.0, 1_000.0, 2_000.0, 2_500.0, 3_500.0, 4_000.0, 5_000.0] {
        let e = h1(x, y, fs, f, len) / want.magnitude(f, h) - 1.0;
        worst = worst.max(e.abs());
    }
    eprintln!("mounted resonance: |H1| against the discrete resonance, worst {worst:.3e}");
    assert!(worst < 0.05, "{worst}");
}

fn encoder(name: &str, shaft: EncoderShaft, clock: Option<f64>) -> Sensor {
    Sensor {
        kind: SensorKind::Encoder,
        angle_deg: None,
        shaft: Some(SensorShaft::Rotor(shaft)),
        clock_hz: Clock(clock),
        ..sensor(name, 0.0)
    }
}

/// Each line interval's IAS [rad/s] of an encoder fed the angle `angle(t)` every `h`
/// seconds for `n` steps (the step is shorter than a line interval: at most one edge
/// a step), from the second edge on.
fn intervals(mut e: Encoder, h: f64, n: usize, angle: impl Fn(f64) -> f64) -> Vec<f64> {
    e.start(0.0, angle(0.0), 0.0);
    let mut out = Vec::new();
    let mut seen = 0;
    for i in 1..=n {
        let t = i as f64 * h;
        let w = e.advance(t, angle(t));
        assert!(e.edges() <= seen + 1, "two edges in one step");
        if e.edges() > seen && e.edges() >= 2 {
            out.push(w);
        }
        seen = e.edges();
    }
    out
}

fn mean_std(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let v = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
    (m, v.sqrt())
}

/// An ideal counter at constant speed reads the true speed on every interval, to
/// rounding; the edges are interpolated between the grid points.
#[test]
fn an_ideal_encoder_reads_the_true_speed() {
    let w = 1200.0 * PI / 30.0;
    let h = 1.0 / 102_400.0;
    let ias = intervals(Encoder::with(0, 1024, None), h, 102_400, |t| 0.3 + w * t);
    assert_eq!(ias.len(), 20_479);
    let worst = ias.iter().map(|v| (v / w - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("ideal encoder, 1200 rpm, 1024 lines: worst relative error {worst:.2e}");
    assert!(worst < 1e-9, "{worst}");
}

/// A 1 MHz counter at 1200 rpm and 1024 lines: the line interval is T = 48.83 us and
/// the tick q = 1 us. Every interval is within q / T of the speed (2.05 %), the mean
/// IAS within its quantisation; at one constant speed the interval reads
/// floor(T / q) or that plus one tick, std q sqrt(p (1 - p)), p = frac(T / q)
/// (successive edges are not independent), and over a sweep of speeds, where p takes
/// every value, the std of the interval's error is sqrt(2) q / sqrt(12), as for
/// independent uniform quantisation of each edge.
#[test]
fn the_counter_quantises_the_line_interval() {
    let (lines, q) = (1024, 1e-6);
    let w = 1200.0 * PI / 30.0;
    let pitch = 2.0 * PI / lines as f64;
    let period = pitch / w;
    let h = 1.0 / 102_400.0;
    let ias = intervals(Encoder::with(0, lines, Some(1.0 / q)), h, 204_800, |t| {
        0.3 + w * t
    });
    let worst = ias.iter().map(|v| (v / w - 1.0).abs()).fold(0.0, f64::max);
    let bound = q / (period - q);
    let (m, sd) = mean_std(&ias);
    // Interval errors in ticks.
    let dt: Vec<f64> = ias.iter().map(|v| (pitch / v - period) / q).collect();
    let (_, sd_dt) = mean_std(&dt);
    let p = (period / q).fract();
    let want = (p * (1.0 - p)).sqrt();
    eprintln!(
        "1 MHz, 1024 lines, 1200 rpm: T = {:.3} us, worst relative error {worst:.4} (bound q / (T - q) = {bound:.4}), mean error {:.2e}, relative std {:.4}; interval std {sd_dt:.4} q (q sqrt(p (1 - p)) = {want:.4} q, p = {p}; sqrt(2/12) = {:.4})",
        period * 1e6,
        m / w - 1.0,
        sd / w,
        (2.0f64 / 12.0).sqrt()
    );
    assert!(worst <= bound * (1.0 + 1e-9), "{worst}");
    assert!((sd_dt / want - 1.0).abs() < 0.01, "{sd_dt} {want}");
    // The mean of 1 / dt is biased by the interval's variance, var / T^2 = 6e-5.
    assert!(
        (m / w - 1.0).abs() < 2.0 * (sd_dt * q / period).powi(2),
        "{m}"
    );

    // A sweep 1100 to 1300 rpm over 2 s: the interval's error against the exact edges.
    let (w0, a) = (1100.0 * PI / 30.0, 100.0 * PI / 30.0);
    let theta = |t: f64| 0.3 + w0 * t + 0.5 * a * t * t;
    let n = 2 * 102_400;
    let exact = intervals(Encoder::with(0, lines, None), h, n, theta);
    let quant = intervals(Encoder::with(0, lines, Some(1.0 / q)), h, n, theta);
    assert_eq!(exact.len(), quant.len());
    let err: Vec<f64> = exact
        .iter()
        .zip(&quant)
        .map(|(e, k)| (pitch / k - pitch / e) / q)
        .collect();
    let (me, sde) = mean_std(&err);
    let rel: Vec<f64> = exact.iter().zip(&quant).map(|(e, k)| k / e - 1.0).collect();
    let (_, sd_rel) = mean_std(&rel);
    let predicted = (2.0f64).sqrt() / 12.0f64.sqrt();
    eprintln!(
        "sweep 1100-1300 rpm, {} intervals: interval error mean {me:.2e} q, std {sde:.4} q (sqrt(2) / sqrt(12) = {predicted:.4}); relative speed std {sd_rel:.5} (sqrt(2) q / (sqrt(12) T) at 1200 rpm = {:.5})",
        err.len(),
        predicted * q / period
    );
    assert!((sde / predicted - 1.0).abs() < 0.02, "{sde}");
    assert!(me.abs() < 0.01, "{me}");
    assert!(
        (sd_rel / (predicted * q / period) - 1.0).abs() < 0.05,
        "{sd_rel}"
    );
}

/// An angle that is not a number or jumps by more than any rotation (a diverging
/// state) does not hang the counter: it resynchronises and counts on.
#[test]
fn a_diverging_angle_does_not_stop_the_counter() {
    let mut e = Encoder::with(0, 1024, Some(80e6));
    e.start(0.0, 0.0, 10.0);
    let h = 1e-5;
    assert!(e.advance(h, f64::NAN).is_nan());
    assert!(e.advance(2.0 * h, 1e12).is_nan());
    let jump = e.advance(3.0 * h, 1e13);
    assert!((jump / ((1e13 - 1e12) / h) - 1.0).abs() < 1e-9, "{jump}");
    let w = 100.0;
    let mut a = 5.0;
    e.start(4.0 * h, a, w);
    let mut last = 0.0;
    for i in 5..10_000 {
        a += w * h;
        last = e.advance(i as f64 * h, a);
    }
    assert!((last / w - 1.0).abs() < 1e-3, "{last}");
}

/// In a run, an encoder on each shaft: its channel in rpm, sampled (not filtered)
/// from the held reading, with the mean speed of the shaft's channel within the
/// counter's quantisation; the table's channels are untouched.
#[test]
fn encoders_in_a_run_read_the_shaft_speeds() {
    let mut s = short("steady-1200", 0.3);
    s.output.from_s = 0.1;
    let plain = simulate(&crate::bare(), &s, &mut |_| true).unwrap();
    let cfg = Config {
        sensors: vec![
            encoder("enc_motor", EncoderShaft::Motor, Some(80e6)),
            encoder("enc_motor_ideal", EncoderShaft::Motor, None),
            encoder("enc_sun", EncoderShaft::Sun, Some(80e6)),
            encoder("enc_carrier", EncoderShaft::Carrier, Some(80e6)),
            encoder("enc_load", EncoderShaft::Load, Some(80e6)),
        ],
        ..Config::default()
    };
    let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
    assert_eq!(rec.channels[..plain.channels.len()], plain.channels[..]);
    assert_eq!(rec.data[..plain.data.len()], plain.data[..]);
    for (enc, shaft) in [
        ("enc_motor", "motor_speed_rpm"),
        ("enc_motor_ideal", "motor_speed_rpm"),
        ("enc_sun", "sun_speed_rpm"),
        ("enc_carrier", "carrier_speed_rpm"),
        ("enc_load", "load_speed_rpm"),
    ] {
        let c = rec.channels.iter().find(|c| c.name == enc).unwrap();
        assert_eq!(c.unit, "rpm");
        let (x, y) = (rec.channel(enc).unwrap(), rec.channel(shaft).unwrap());
        let (mx, sx) = mean_std(x);
        let (my, sy) = mean_std(y);
        eprintln!(
            "{enc}: mean {mx:.4} rpm, std {sx:.4} rpm; {shaft}: mean {my:.4} rpm, std {sy:.4} rpm"
        );
        // Sampled once a line interval or more: the mean of the held interval speeds
        // against the mean of the speed, within 0.1 % (the shaft's ripple within an
        // interval and the sampling of the held value).
        assert!((mx / my - 1.0).abs() < 1e-3, "{enc}: {mx} against {my}");
    }
}

/// A sensor costs nothing where it is not configured: without one the channels are
/// the table's; with one, the table's channels are the same to the bit and the
/// sensor's channel is appended.
#[test]
fn sensors_not_configured_cost_nothing() {
    let s = short("steady-600", 0.03);
    let plain = simulate(&crate::bare(), &s, &mut |_| true).unwrap();
    let cfg = Config {
        sensors: vec![sensor("acc_ring", 45.0)],
        ..Config::default()
    };
    let with = simulate(&cfg, &s, &mut |_| true).unwrap();
    assert_eq!(with.channels.len(), plain.channels.len() + 1);
    assert_eq!(with.channels[..plain.channels.len()], plain.channels[..]);
    assert_eq!(with.data[..plain.data.len()], plain.data[..]);
    assert_eq!(with.channels.last().unwrap().name, "acc_ring");
    assert!(
        with.channel("acc_ring")
            .unwrap()
            .iter()
            .all(|v| v.is_finite())
    );
    assert!(plain.channels.iter().all(|c| c.unit != "mV"));
    // A chosen list records what it names, sensors among them, in its order; a
    // sensor it leaves out is not recorded.
    let mut chosen = short("steady-600", 0.03);
    chosen.output.channels = vec!["acc_ring".into(), "ring_acc_y".into()];
    let r = simulate(&cfg, &chosen, &mut |_| true).unwrap();
    let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["acc_ring", "ring_acc_y"]);
    assert_eq!(r.channel("acc_ring"), with.channel("acc_ring"));
    assert_eq!(r.channel("ring_acc_y"), with.channel("ring_acc_y"));
    chosen.output.channels = vec!["ring_acc_y".into()];
    let r = simulate(&cfg, &chosen, &mut |_| true).unwrap();
    let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["ring_acc_y"]);
    // A name that is neither the table's nor a sensor's: refused before the run, and
    // by the check a series makes when it plans it.
    chosen.output.channels = vec!["ring_acc_y".into(), "acc_rign".into()];
    assert!(chosen.check().is_empty(), "a sensor's name may be listed");
    for e in [
        simulate(&cfg, &chosen, &mut |_| true).unwrap_err(),
        epicycle_system::check_channels(&chosen, &cfg).unwrap_err(),
    ] {
        match e {
            SystemError::UnknownChannel {
                index,
                name,
                sensors,
                nearest,
            } => assert_eq!(
                (index, name.as_str(), sensors.as_str(), nearest.as_deref()),
                (1, "acc_rign", "acc_ring", Some("acc_ring"))
            ),
            other => panic!("{other:?}"),
        }
    }
}

#[global_allocator]
static A: epicycle_testkit::alloc::CountingAlloc = epicycle_testkit::alloc::CountingAlloc;

/// The recorder samples the sensors at every grid point: after the first sample, which
/// sizes the snapshot's outputs, that allocates nothing.
#[test]
fn sampling_the_sensors_does_not_allocate() {
    use epicycle_planetary::{Outputs, PlanetaryModel};
    use epicycle_system::internals::Sensors;
    use epicycle_system::internals::Snapshot;
    let mut far = sensor("acc_far", 200.0);
    far.window = PathWindow::Exponential;
    far.planet_gains = vec![1.0, 0.9, 1.1];
    far.resonance_hz = Resonance(Some(25_000.0));
    far.high_pass_hz = HighPass(Some(0.5));
    let cfg = Config {
        sensors: vec![
            sensor("acc", 10.0),
            far,
            encoder("enc", EncoderShaft::Motor, Some(80e6)),
            transducer("i_sense", SensorKind::Current, 0.01, 0.02, Some(20e3)),
            transducer("t_sense", SensorKind::Torque, 0.0, 0.0, None),
        ],
        ..Config::default()
    };
    let gear = PlanetaryModel::from_config(&cfg.clone().checked().unwrap()).unwrap();
    let mut sensors = Sensors::new(&cfg, &gear, 1.0 / 102_400.0).unwrap();
    let mut snap = Snapshot {
        gear: Outputs::new(3),
        ..Default::default()
    };
    snap.gear.ring_mesh_force = vec![400.0, 410.0, 390.0];
    sensors.sample(&mut snap);
    let (sum, n) = epicycle_testkit::alloc::count_allocations(|| {
        let mut sum = 0.0;
        for i in 0..10_000 {
            snap.carrier_angle = 1e-3 * i as f64;
            snap.gear.ring_acceleration = (0.1, (1e-2 * i as f64).sin());
            snap.time = i as f64 / 102_400.0;
            snap.angles[0] = 125.0 * snap.time;
            snap.drive.i_abc[0] = (300.0 * snap.time).sin();
            snap.shaft_motor_sun = 50.0 + snap.time;
            sensors.sample(&mut snap);
            sum += snap.sensors.iter().sum::<f64>();
        }
        sum
    });
    assert!(sum.is_finite() && sum != 0.0);
    assert_eq!(n, 0, "allocations while sampling the sensors");
}

/// Rules that need the channel table or the solver step are the run's.
#[test]
fn a_sensor_may_not_take_a_channel_name_or_resonate_above_the_grid() {
    let s = short("steady-600", 0.01);
    let cfg = Config {
        sensors: vec![sensor("acc", 0.0), sensor("ring_acc_y", 0.0)],
        ..Config::default()
    };
    match simulate(&cfg, &s, &mut |_| true) {
        Err(SystemError::Sensor(e)) => assert_eq!(e.path, "sensors.1.name"),
        other => panic!("expected a sensor error, got {other:?}"),
    }
    // The run refuses `sensors`, naming `path`, for a frequency above the grid's
    // Nyquist frequency.
    let refused_above_nyquist = |sensors: Vec<Sensor>, path: &str| {
        let cfg = Config {
            sensors,
            ..Config::default()
        };
        match simulate(&cfg, &s, &mut |_| true) {
            Err(SystemError::Sensor(e)) => {
                assert_eq!(e.path, path);
                assert!(e.rule.contains("Nyquist"), "{}", e.rule);
            }
            other => panic!("{path}: expected a sensor error, got {other:?}"),
        }
    };
    let mut fast = sensor("acc", 0.0);
    fast.resonance_hz = Resonance(Some(60_000.0));
    refused_above_nyquist(vec![fast], "sensors.0.resonance_hz");
    // A DC-coupled transducer without resonance: the high-pass corner alone.
    let mut fast = sensor("acc", 0.0);
    fast.high_pass_hz = HighPass(Some(60_000.0));
    refused_above_nyquist(vec![fast], "sensors.0.high_pass_hz");
    // A bandwidth at or above the grid's Nyquist frequency (51.2 kHz at the default
    // step): refused by the run, naming the field.
    for (kind, f) in [
        (SensorKind::Current, 51_200.0),
        (SensorKind::Voltage, 80_000.0),
    ] {
        refused_above_nyquist(
            vec![
                transducer("ok", SensorKind::Torque, 0.0, 0.0, Some(10e3)),
                transducer("fast", kind, 0.0, 0.0, Some(f)),
            ],
            "sensors.1.bandwidth_hz",
        );
    }
    // One that is not positive: refused by the parameter checks the run makes, and
    // by the transducer itself where it is built without them.
    for f in [-10.0, 0.0, f64::NAN] {
        let cfg = Config {
            sensors: vec![
                transducer("ok", SensorKind::Torque, 0.0, 0.0, Some(10e3)),
                transducer("bad", SensorKind::Torque, 0.0, 0.0, Some(f)),
            ],
            ..Config::default()
        };
        let e = simulate(&cfg, &s, &mut |_| true).unwrap_err();
        assert!(e.to_string().contains("sensors.1.bandwidth_hz"), "{f}: {e}");
        let e = Transducer::new(&cfg.sensors[1], 1.0 / 102_400.0, "sensors.1").unwrap_err();
        assert_eq!(e.path, "sensors.1.bandwidth_hz", "{f}");
    }
    let mut bad = transducer("bad", SensorKind::Current, -1.0, 0.0, None);
    let e = Transducer::new(&bad, 1.0 / 102_400.0, "sensors.0").unwrap_err();
    assert_eq!(e.path, "sensors.0.gain_error");
    bad.gain_error = 0.0;
    bad.offset = f64::INFINITY;
    let e = Transducer::new(&bad, 1.0 / 102_400.0, "sensors.0").unwrap_err();
    assert_eq!(e.path, "sensors.0.offset");
}

/// A current, voltage or torque sensor of `kind` with the gain error `g`, the offset
/// `o` and the bandwidth `f_c` [Hz] (none: ideal), on its kind's default phase, line
/// voltage or shaft.
fn transducer(name: &str, kind: SensorKind, g: f64, o: f64, f_c: Option<f64>) -> Sensor {
    Sensor {
        kind,
        angle_deg: None,
        gain_error: g,
        offset: o,
        bandwidth_hz: Bandwidth(f_c),
        ..sensor(name, 0.0)
    }
}

/// Amplitude and phase [rad] of the sine at `f` [Hz] in `y` (sampled every `h`,
/// starting at t = 0 of the input sin(2 pi f t)), by projection on sin and cos over a
/// whole number of periods.
fn sine_fit(y: &[f64], f: f64, h: f64, from: usize) -> (f64, f64) {
    let (mut ss, mut sc) = (0.0, 0.0);
    for (j, v) in y.iter().enumerate().skip(from) {
        let (sn, cs) = (2.0 * PI * f * j as f64 * h).sin_cos();
        ss += v * sn;
        sc += v * cs;
    }
    let n = (y.len() - from) as f64;
    (2.0 * ss.hypot(sc) / n, sc.atan2(ss))
}

/// The bandwidth's first-order low-pass on the grid: unit gain at DC, 1 / sqrt 2 and
/// -45 deg at f_c, the measured gain of sines through the stepped filter equal to its
/// frequency response, which is the analog |H| = 1 / sqrt(1 + (f / f_c)^2) at the
/// prewarped frequency f_c tan(pi f h) / tan(pi f_c h).
#[test]
fn the_bandwidth_is_a_first_order_lowpass() {
    let h = 1.0 / 102_400.0;
    for f_c in [2_000.0, 20_000.0] {
        let l = Lowpass::new(f_c, h);
        assert!((l.magnitude(0.0, h) - 1.0).abs() < 1e-14);
        assert!((l.magnitude(f_c, h) - 0.5f64.sqrt()).abs() < 1e-12);
        let mut worst = 0.0f64;
        for f in [
            100.0, 400.0, 1_000.0, 2_000.0, 5_000.0, 10_000.0, 20_000.0, 40_000.0,
        ] {
            let mut s = Lowpass::new(f_c, h);
            s.settle(0.0);
            // 0.1 s to settle (the time constant is 80 us at 2 kHz), then 1 s: a
            // whole number of periods of every integer frequency.
            let y: Vec<f64> = (0..112_640)
                .map(|j| s.step((2.0 * PI * f * j as f64 * h).sin()))
                .collect();
            let (amp, phase) = sine_fit(&y, f, h, 10_240);
            let discrete = l.magnitude(f, h);
            let warped = f_c * (PI * f * h).tan() / (PI * f_c * h).tan();
            let analog = lowpass_magnitude(f, f_c);
            eprintln!(
                "low-pass f_c {f_c} Hz at {f} Hz: measured {amp:.6}, discrete {discrete:.6}, analog {analog:.6} ({:+.3} %), phase {:.3} deg",
                100.0 * (amp / analog - 1.0),
                phase.to_degrees()
            );
            assert!(
                (amp / discrete - 1.0).abs() < 1e-9,
                "{f}: {amp} against {discrete}"
            );
            assert!((discrete / lowpass_magnitude(warped, f_c) - 1.0).abs() < 1e-12);
            // The analog phase -atan(f / f_c) at the prewarped frequency.
            let expected = -(warped / f_c).atan();
            assert!(
                (phase - expected).abs() < 1e-9,
                "{f}: {phase} against {expected}"
            );
            if f <= 5_120.0 {
                worst = worst.max((amp / analog - 1.0).abs());
            }
            if f == f_c {
                assert!((amp - 0.5f64.sqrt()).abs() < 1e-9, "{amp}");
                assert!((phase + PI / 4.0).abs() < 1e-9, "{phase}");
            }
        }
        eprintln!(
            "low-pass f_c {f_c} Hz: largest gain error against the analog one to 5.12 kHz {worst:.3e}"
        );
        assert!(worst < 0.01, "{worst}");
    }
    // Settled on a constant, it stays there.
    let mut c = Lowpass::new(20_000.0, h);
    c.settle(3.0);
    assert!((0..100).all(|_| (c.step(3.0) - 3.0).abs() < 1e-14));
}

/// Gain error and offset: y = (1 + g) x + o of the sample, to the bit, without and
/// after the low-pass; an ideal transducer returns its input as it is.
#[test]
fn the_gain_error_and_offset_are_applied_exactly() {
    use epicycle_system::internals::Snapshot;
    let mut snap = Snapshot::default();
    let (g, o) = (0.013, -0.25);
    let h = 1.0 / 102_400.0;
    let mut exact = Transducer::with(Measurand::PhaseCurrent(1), 0.0, 0.0, None);
    let mut off = Transducer::with(Measurand::PhaseCurrent(1), g, o, None);
    let mut filtered = Transducer::with(
        Measurand::ShaftCarrierLoad,
        g,
        o,
        Some(Lowpass::new(3e3, h)),
    );
    let mut reference = Lowpass::new(3e3, h);
    for j in 0..1000 {
        let x = 12.0 * (0.37 * j as f64).sin() - 1.0;
        snap.drive.i_abc = [f64::NAN, x, f64::NAN];
        snap.shaft_carrier_load = 3.0 * x;
        assert_eq!(exact.sample(&snap, j == 0).to_bits(), x.to_bits());
        assert_eq!(
            off.sample(&snap, j == 0).to_bits(),
            ((1.0 + g) * x + o).to_bits()
        );
        if j == 0 {
            reference.settle(3.0 * x);
        }
        let l = reference.step(3.0 * x);
        assert_eq!(
            filtered.sample(&snap, j == 0).to_bits(),
            ((1.0 + g) * l + o).to_bits()
        );
    }
    snap.drive.i_abc[1] = -0.0;
    assert_eq!(exact.sample(&snap, false).to_bits(), (-0.0f64).to_bits());
}

/// In a run: ideal current, voltage and torque sensors record the table's channels
/// to the bit; with a gain error and an offset, the affine map of them (through the
/// decimation filter, to rounding); with a bandwidth, the channel within the
/// low-pass's attenuation of the signal; the table's channels untouched.
#[test]
fn current_voltage_and_torque_sensors_in_a_run_read_their_signals() {
    let s = short("steady-1200", 0.05);
    let plain = simulate(&crate::bare(), &s, &mut |_| true).unwrap();
    let on = |mut t: Sensor, phase: Option<Phase>, shaft: Option<TorqueShaft>| {
        t.phase = phase;
        t.shaft = shaft.map(SensorShaft::Shaft);
        t
    };
    let cur = SensorKind::Current;
    let cfg = Config {
        sensors: vec![
            on(
                transducer("cs_a", cur, 0.0, 0.0, None),
                Some(Phase::A),
                None,
            ),
            on(
                transducer("cs_b", cur, 0.0, 0.0, None),
                Some(Phase::B),
                None,
            ),
            on(
                transducer("cs_c", cur, 0.0, 0.0, None),
                Some(Phase::C),
                None,
            ),
            transducer("vs_ab", SensorKind::Voltage, 0.0, 0.0, None),
            transducer("ts_in", SensorKind::Torque, 0.0, 0.0, None),
            on(
                transducer("ts_out", SensorKind::Torque, 0.0, 0.0, None),
                None,
                Some(TorqueShaft::CarrierLoad),
            ),
            transducer("cs_err", cur, 0.01, 0.05, None),
            on(
                transducer("ts_err", SensorKind::Torque, -0.02, 0.3, None),
                None,
                Some(TorqueShaft::CarrierLoad),
            ),
            transducer("cs_bw", cur, 0.0, 0.0, Some(20e3)),
            transducer("ts_bw", SensorKind::Torque, 0.0, 0.0, Some(2e3)),
        ],
        ..Config::default()
    };
    let rec = simulate(&cfg, &s, &mut |_| true).unwrap();
    assert_eq!(rec.channels.len(), plain.channels.len() + cfg.sensors.len());
    assert_eq!(rec.channels[..plain.channels.len()], plain.channels[..]);
    assert_eq!(rec.data[..plain.data.len()], plain.data[..]);
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    for (sensor, signal, unit) in [
        ("cs_a", "i_a", "A"),
        ("cs_b", "i_b", "A"),
        ("cs_c", "i_c", "A"),
        ("vs_ab", "v_ab", "V"),
        ("ts_in", "shaft_torque_motor_sun", "N m"),
        ("ts_out", "shaft_torque_carrier_load", "N m"),
    ] {
        let c = rec.channels.iter().find(|c| c.name == sensor).unwrap();
        assert_eq!(c.unit, unit);
        assert!(c.description.ends_with(", ideal"), "{}", c.description);
        let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
        assert!(x.len() > 600, "{}", x.len());
        assert_eq!(bits(x), bits(y), "{sensor} against {signal}");
    }
    for (sensor, signal, g, o) in [
        ("cs_err", "i_a", 0.01, 0.05),
        ("ts_err", "shaft_torque_carrier_load", -0.02, 0.3),
    ] {
        let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = x
            .iter()
            .zip(y)
            .map(|(x, y)| (x - ((1.0 + g) * y + o)).abs())
            .fold(0.0f64, f64::max);
        eprintln!(
            "{sensor}: largest deviation from (1 + g) {signal} + o {worst:.2e} (signal up to {scale:.3})"
        );
        assert!(worst < 1e-12 * scale.max(1.0), "{sensor}: {worst}");
    }
    let d = &rec
        .channels
        .iter()
        .find(|c| c.name == "cs_err")
        .unwrap()
        .description;
    assert_eq!(
        d,
        "current sensor on phase a, gain error 1 %, offset 0.05 A"
    );
    let d = &rec
        .channels
        .iter()
        .find(|c| c.name == "cs_bw")
        .unwrap()
        .description;
    assert_eq!(d, "current sensor on phase a, bandwidth 20 kHz");
    // With a bandwidth: the channel follows the signal within what the low-pass takes
    // from it (its content is at the supply frequency and the mesh's, well below f_c).
    for (sensor, signal) in [("cs_bw", "i_a"), ("ts_bw", "shaft_torque_motor_sun")] {
        let (x, y) = (rec.channel(sensor).unwrap(), rec.channel(signal).unwrap());
        let rms = |v: &mut dyn Iterator<Item = f64>| {
            let (s, n) = v.fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
            (s / n as f64).sqrt()
        };
        let diff = rms(&mut x.iter().zip(y).map(|(x, y)| x - y));
        let size = rms(&mut y.iter().copied());
        eprintln!("{sensor}: rms of the difference to {signal} {diff:.3e} of rms {size:.3}");
        assert!(
            diff > 0.0 && diff < 0.02 * size,
            "{sensor}: {diff} against {size}"
        );
    }
}
