//! The recorder: named channels sampled on the solver grid, anti-alias filtered and
//! decimated to the output rate as a data-acquisition system would (or kept at the full
//! solver rate).
//!
//! The anti-alias filter is a linear-phase FIR low-pass designed with a Kaiser window
//! (written here: the design is a few lines and no well-kept crate offers it): pass band to
//! 0.4 f_out, stop band from 0.6 f_out with 90 dB attenuation, so nothing that folds into
//! the pass band survives (the 0.4-0.5 f_out band is not protected, as in a real DAQ's
//! "alias-free bandwidth"). It is applied centred on each output instant (zero phase), with
//! the first and last input values repeated at the ends of the run.

use serde::Serialize;

/// One recorded quantity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Channel {
    /// Name (also the column / variable name in the files).
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// Meaning.
    pub description: String,
}

fn ch(name: impl Into<String>, unit: &'static str, description: impl Into<String>) -> Channel {
    Channel {
        name: name.into(),
        unit,
        description: description.into(),
    }
}

/// Every channel of a run with N planets, in the order of a recorded row.
pub fn channels(planets: usize) -> Vec<Channel> {
    let mut c = vec![
        ch("speed_ref_rpm", "rpm", "motor speed reference"),
        ch("motor_speed_rpm", "rpm", "motor rotor speed"),
        ch("sun_speed_rpm", "rpm", "sun gear speed"),
        ch("carrier_speed_rpm", "rpm", "carrier (output) speed"),
        ch("load_speed_rpm", "rpm", "load rotor speed"),
        ch("i_a", "A", "stator phase a current"),
        ch("i_b", "A", "stator phase b current"),
        ch("i_c", "A", "stator phase c current"),
        ch(
            "i_sd",
            "A",
            "stator current, d axis of the rotor-flux frame",
        ),
        ch(
            "i_sq",
            "A",
            "stator current, q axis of the rotor-flux frame",
        ),
        ch("psi_r", "Wb", "rotor flux magnitude"),
        ch("torque_e", "N m", "electromagnetic torque"),
        ch("v_ab", "V", "line voltage a-b at the motor terminals"),
        ch("f_supply", "Hz", "supply (stator) frequency"),
        ch(
            "shaft_torque_motor_sun",
            "N m",
            "torque in the motor-sun shaft",
        ),
        ch(
            "shaft_torque_carrier_load",
            "N m",
            "torque in the carrier-load shaft",
        ),
        ch(
            "load_torque",
            "N m",
            "load torque on the load rotor (negative: braking)",
        ),
        ch("ring_acc_x", "m/s^2", "ring acceleration, fixed-frame X"),
        ch(
            "ring_acc_y",
            "m/s^2",
            "ring acceleration, fixed-frame Y (the paper's vibration signal)",
        ),
        ch("sun_x", "m", "sun centre displacement, fixed-frame X"),
        ch("sun_y", "m", "sun centre displacement, fixed-frame Y"),
        ch(
            "bearing_fx",
            "N",
            "sun bearing force on the sun, fixed-frame X",
        ),
        ch(
            "bearing_fy",
            "N",
            "sun bearing force on the sun, fixed-frame Y",
        ),
        ch(
            "bearing_kx",
            "N/m",
            "sun bearing equivalent stiffness in X (Eq. 13)",
        ),
        ch(
            "bearing_ky",
            "N/m",
            "sun bearing equivalent stiffness in Y (Eq. 13)",
        ),
    ];
    for n in 1..=planets {
        c.push(ch(
            format!("sun_mesh_force_{n}"),
            "N",
            format!("sun-planet {n} mesh force"),
        ));
        c.push(ch(
            format!("ring_mesh_force_{n}"),
            "N",
            format!("ring-planet {n} mesh force"),
        ));
        c.push(ch(
            format!("sun_mesh_stiffness_{n}"),
            "N/m",
            format!("sun-planet {n} mesh stiffness"),
        ));
        c.push(ch(
            format!("ring_mesh_stiffness_{n}"),
            "N/m",
            format!("ring-planet {n} mesh stiffness"),
        ));
    }
    c
}

/// Whether `name` is a channel of some run (planet-indexed names for any planet count).
pub fn is_known_channel(name: &str) -> bool {
    if channels(0).iter().any(|c| c.name == name) {
        return true;
    }
    [
        "sun_mesh_force_",
        "ring_mesh_force_",
        "sun_mesh_stiffness_",
        "ring_mesh_stiffness_",
    ]
    .iter()
    .any(|p| {
        name.strip_prefix(p)
            .is_some_and(|n| n.parse::<usize>().is_ok_and(|n| (1..=16).contains(&n)))
    })
}

/// Modified Bessel function I0 (series), for the Kaiser window.
fn bessel_i0(x: f64) -> f64 {
    let (mut sum, mut term) = (1.0, 1.0);
    let q = x * x / 4.0;
    for k in 1..200 {
        term *= q / (k * k) as f64;
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    sum
}

/// Kaiser-window low-pass for decimation by `factor`: pass band 0.4 f_out, stop band
/// 0.6 f_out, attenuation `atten_db`. Unit gain at DC; odd length, symmetric.
pub fn anti_alias_taps(factor: usize, atten_db: f64) -> Vec<f64> {
    let d = factor as f64;
    let (fp, fstop) = (0.4 / d, 0.6 / d); // cycles per input sample
    let fc = 0.5 * (fp + fstop);
    let dw = std::f64::consts::TAU * (fstop - fp);
    let beta = if atten_db > 50.0 {
        0.1102 * (atten_db - 8.7)
    } else {
        0.5842 * (atten_db - 21.0).max(0.0).powf(0.4) + 0.07886 * (atten_db - 21.0).max(0.0)
    };
    let mut n = ((atten_db - 8.0) / (2.285 * dw)).ceil() as usize + 1;
    if n % 2 == 0 {
        n += 1;
    }
    let m = (n - 1) as f64 / 2.0;
    let i0b = bessel_i0(beta);
    let mut h: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 - m;
            let sinc = if x == 0.0 {
                2.0 * fc
            } else {
                (std::f64::consts::TAU * fc * x).sin() / (std::f64::consts::PI * x)
            };
            let r = x / m;
            sinc * bessel_i0(beta * (1.0 - r * r).max(0.0).sqrt()) / i0b
        })
        .collect();
    let sum: f64 = h.iter().sum();
    h.iter_mut().for_each(|v| *v /= sum);
    h
}

/// Zero-phase FIR decimator over rows of `channels` values.
#[derive(Debug, Clone)]
pub struct Decimator {
    taps: Vec<f64>,
    factor: usize,
    channels: usize,
    /// Ring buffer of the last `taps.len()` rows, row-major.
    ring: Vec<f64>,
    /// Number of rows pushed.
    pushed: usize,
    /// First row, for padding before the start.
    first: Vec<f64>,
    /// Next output index.
    next_out: usize,
}

impl Decimator {
    /// A decimator by `factor` (1: pass-through) for rows of `channels` values.
    pub fn new(factor: usize, channels: usize) -> Self {
        let taps = if factor <= 1 {
            vec![1.0]
        } else {
            anti_alias_taps(factor, 90.0)
        };
        let len = taps.len();
        Self {
            taps,
            factor: factor.max(1),
            channels,
            ring: vec![0.0; len * channels],
            pushed: 0,
            first: Vec::new(),
            next_out: 0,
        }
    }

    /// Half length of the filter: the delay in input samples of a causal application.
    pub fn delay(&self) -> usize {
        self.half()
    }

    /// Half length of the filter (the delay in input samples).
    fn half(&self) -> usize {
        (self.taps.len() - 1) / 2
    }

    /// Row i of the input (clamped to what exists: padding at both ends).
    fn row(&self, i: isize, last: usize) -> &[f64] {
        if i < 0 {
            return &self.first;
        }
        let i = (i as usize).min(last);
        let len = self.taps.len();
        let slot = i % len;
        &self.ring[slot * self.channels..(slot + 1) * self.channels]
    }

    fn emit(&mut self, last: usize, out: &mut Vec<f64>) {
        let j = self.next_out;
        let centre = (j * self.factor) as isize;
        let h = self.half() as isize;
        let start = out.len();
        out.resize(start + self.channels, 0.0);
        for (k, w) in self.taps.iter().enumerate() {
            let r = self.row(centre - h + k as isize, last);
            for (o, v) in out[start..].iter_mut().zip(r) {
                *o += w * v;
            }
        }
        self.next_out += 1;
    }

    /// Push one input row; append any finished output rows to `out` (row-major).
    pub fn push(&mut self, row: &[f64], out: &mut Vec<f64>) {
        debug_assert_eq!(row.len(), self.channels);
        if self.pushed == 0 {
            self.first = row.to_vec();
        }
        let len = self.taps.len();
        let slot = self.pushed % len;
        self.ring[slot * self.channels..(slot + 1) * self.channels].copy_from_slice(row);
        self.pushed += 1;
        // Output j needs inputs up to j * factor + half.
        while self.next_out * self.factor + self.half() < self.pushed {
            self.emit(self.pushed - 1, out);
        }
    }

    /// Flush the outputs whose windows reach past the last input (padding with it).
    pub fn finish(&mut self, out: &mut Vec<f64>) {
        if self.pushed == 0 {
            return;
        }
        let last = self.pushed - 1;
        while self.next_out * self.factor <= last {
            // The ring still holds the last `len` rows; rows beyond `last` repeat it.
            self.emit(last, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn response(h: &[f64], f: f64) -> f64 {
        let (mut re, mut im) = (0.0, 0.0);
        for (n, v) in h.iter().enumerate() {
            let ph = std::f64::consts::TAU * f * n as f64;
            re += v * ph.cos();
            im += v * ph.sin();
        }
        (re * re + im * im).sqrt()
    }

    #[test]
    fn filter_meets_its_specification() {
        let d = 8;
        let h = anti_alias_taps(d, 90.0);
        let df = 1.0 / d as f64;
        // Pass band flat to 0.01 dB, stop band below -85 dB.
        for i in 0..=40 {
            let f = 0.4 * df * i as f64 / 40.0;
            let g = 20.0 * response(&h, f).log10();
            assert!(g.abs() < 0.01, "pass band {f}: {g} dB");
        }
        for i in 0..=400 {
            let f = 0.6 * df + (0.5 - 0.6 * df) * i as f64 / 400.0;
            let g = 20.0 * response(&h, f).log10();
            assert!(g < -85.0, "stop band {f}: {g} dB");
        }
    }

    #[test]
    fn decimated_tone_keeps_amplitude_and_alias_is_removed() {
        let (fs, d) = (102_400.0, 8);
        let n = 102_400;
        let mut dec = Decimator::new(d, 2);
        let mut out = Vec::new();
        for i in 0..n {
            let t = i as f64 / fs;
            // 1 kHz tone (kept) and a 10 kHz "PWM" tone (would alias to 2.8 kHz).
            let a = (std::f64::consts::TAU * 1000.0 * t).sin();
            let b = (std::f64::consts::TAU * 10_000.0 * t).sin();
            dec.push(&[a, b], &mut out);
        }
        dec.finish(&mut out);
        assert_eq!(out.len() / 2, n / d);
        // Compare with the ideal samples away from the ends.
        let fo = fs / d as f64;
        for j in 200..(n / d - 200) {
            let t = j as f64 / fo;
            let ideal = (std::f64::consts::TAU * 1000.0 * t).sin();
            assert!((out[2 * j] - ideal).abs() < 1e-3, "sample {j}");
            assert!(
                out[2 * j + 1].abs() < 1e-4,
                "alias at {j}: {}",
                out[2 * j + 1]
            );
        }
    }

    #[test]
    fn channel_names() {
        assert!(is_known_channel("ring_acc_y"));
        assert!(is_known_channel("sun_mesh_force_3"));
        assert!(!is_known_channel("sun_mesh_force_0"));
        assert!(!is_known_channel("ring_acc"));
        assert_eq!(channels(3).len(), 25 + 12);
    }
}
