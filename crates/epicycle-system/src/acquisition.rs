//! The acquisition stage: what a data-acquisition system does to a sensor's channel after
//! the recorder has filtered and sampled it (`docs/sensors.md`, "Acquisition").
//!
//! For each sensor, in this order:
//!
//! 1. **Group rate.** A sensor in an acquisition group (`group`, `[[acquisition]]`) is
//!    decimated from the output rate f_out to the group's rate f_g = f_out / m (m whole)
//!    by the recorder's anti-alias FIR ([`Decimator`]: pass band 0.4 f_g, stop band from
//!    0.6 f_g, 90 dB), centred on every m-th output sample, so the group's samples are
//!    at the same instants as every m-th sample of the run's record. An encoder's held
//!    reading is sampled (every m-th value), not filtered, as at the output rate. Over
//!    half the filter's length at the record's two ends (about 14 m output samples: 2.2 ms
//!    for m = 2 from 12.8 kHz) the filter sees the first and last values repeated.
//! 2. **Noise.** White Gaussian noise of standard deviation sigma (`noise_rms`, or
//!    `noise_density` D: sigma = D sqrt(f / 2) at the channel's rate f, the one-sided
//!    density of white noise band-limited to f / 2).
//! 3. **ADC.** A mid-tread quantiser over -R..R (`adc_range`) with b bits (`adc_bits`):
//!    step q = 2 R / 2^b, code = round(y / q) limited to -2^(b-1) .. 2^(b-1) - 1, the
//!    channel records code q. Samples beyond the codes are clipped and counted
//!    ([`Acquired`], in `run.json`).
//!
//! The noise is drawn from ChaCha8 (`rand_chacha`, portable) seeded with the run's seed,
//! on a stream of its own per sensor (the FNV-1a hash of the sensor's name; stream 0 is
//! the seed's phases, [`crate::seed`]), normal deviates by `rand_distr::StandardNormal`.
//! The same seed and parameter file give the same noise to the bit; another seed gives
//! other noise and leaves the deterministic part, which does not depend on the noise,
//! as it is. A sensor's noise does not change when other sensors are added or removed.

use crate::SystemError;
use crate::channels::Channel;
use crate::record::Decimator;
use epicycle_params::{Config, FieldError, Sensor};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

/// The channels of one acquisition group at its own rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Group {
    /// The group's name (`[[acquisition]]`).
    pub name: String,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
    /// Time of the first sample [s] (the run's record's).
    pub start_s: f64,
    /// The group's sensor channels, in the parameter file's order.
    pub channels: Vec<Channel>,
    /// Samples, `data[channel][i]`.
    pub data: Vec<Vec<f64>>,
}

impl Group {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
    }

    /// True without samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The time axis [s].
    pub fn time(&self) -> Vec<f64> {
        (0..self.len())
            .map(|i| self.start_s + i as f64 / self.sample_rate_hz)
            .collect()
    }

    /// A channel by name.
    pub fn channel(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.data[i].as_slice())
    }
}

/// What the acquisition did to one sensor's channel (`run.json`, `acquisition`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Acquired {
    /// The sensor (its channel's name).
    pub sensor: String,
    /// Its acquisition group, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
    /// The channel's sample rate [Hz].
    pub sample_rate_hz: f64,
    /// The channel's unit.
    pub unit: &'static str,
    /// Standard deviation of the noise added [the channel's unit] (0: none).
    pub noise_rms: f64,
    /// The ADC, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adc: Option<Adc>,
}

/// One channel's ADC and what it clipped.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Adc {
    /// Input range, -range..range [the channel's unit].
    pub range: f64,
    /// Resolution [bits].
    pub bits: u32,
    /// Quantisation step 2 range / 2^bits [the channel's unit].
    pub step: f64,
    /// Samples beyond the range, recorded at the extreme code.
    pub clipped_samples: u64,
    /// Time of the first clipped sample [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_clipped_s: Option<f64>,
}

impl Adc {
    fn new(range: f64, bits: u32) -> Self {
        Self {
            range,
            bits,
            step: 2.0 * range / 2f64.powi(bits as i32),
            clipped_samples: 0,
            first_clipped_s: None,
        }
    }

    /// Quantise `y` in place (t0 and fs place the samples in time for the report).
    fn convert(&mut self, y: &mut [f64], t0: f64, fs: f64) {
        let top = 2f64.powi(self.bits as i32 - 1);
        let (lo, hi) = (-top, top - 1.0);
        for (i, v) in y.iter_mut().enumerate() {
            let code = (*v / self.step).round();
            if !(lo..=hi).contains(&code) {
                self.clipped_samples += 1;
                self.first_clipped_s.get_or_insert(t0 + i as f64 / fs);
            }
            *v = code.clamp(lo, hi) * self.step;
        }
    }
}

/// The noise stream of a sensor: the FNV-1a hash of its name (never 0, the phases').
fn stream_of(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h.max(1)
}

/// Standard deviation of a sensor's noise at the sample rate `fs` [the channel's unit].
pub fn noise_rms(s: &Sensor, fs: f64) -> f64 {
    match (s.noise_rms, s.noise_density) {
        (Some(v), _) => v,
        (None, Some(d)) => d * (fs / 2.0).sqrt(),
        (None, None) => 0.0,
    }
}

/// Add `sigma` white Gaussian noise to `y` from the sensor's stream of `seed`.
fn add_noise(y: &mut [f64], sigma: f64, seed: u64, name: &str) {
    if sigma == 0.0 {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream_of(name));
    for v in y {
        let n: f64 = StandardNormal.sample(&mut rng);
        *v += sigma * n;
    }
}

/// The decimation factor of every acquisition group from the output rate `fs_out` [Hz]:
/// a whole number, or an error naming the group's rate.
pub fn group_factors(cfg: &Config, fs_out: f64) -> Result<Vec<usize>, SystemError> {
    cfg.acquisition
        .iter()
        .enumerate()
        .map(|(j, g)| {
            let m = fs_out / g.rate_hz;
            let whole = m.round();
            if whole >= 1.0 && (m - whole).abs() <= 1e-9 * m {
                Ok(whole as usize)
            } else {
                let below: Vec<String> = (1..=4)
                    .map(|k| format!("{}", fs_out / k as f64))
                    .collect();
                Err(SystemError::Sensor(FieldError::new(
                    format!("acquisition.{j}.rate_hz"),
                    format!(
                        "a group samples at the run's output rate ({fs_out} Hz) divided by a whole number, got {} Hz",
                        g.rate_hz
                    ),
                    format!(
                        "use {} Hz, ..., or raise the scenario's output.sample_rate_hz to a multiple of {} Hz",
                        below.join(", "),
                        g.rate_hz
                    ),
                )))
            }
        })
        .collect()
}

/// A run's record: its channels and their samples at the output rate.
pub struct Record<'a> {
    /// The channels, in column order.
    pub channels: &'a mut Vec<Channel>,
    /// Samples, `data[channel][i]`.
    pub data: &'a mut Vec<Vec<f64>>,
    /// Sample rate [Hz].
    pub sample_rate_hz: f64,
    /// Time of the first sample [s].
    pub start_s: f64,
}

/// Apply the acquisition of `cfg`'s sensors to the record `rec` of a run with seed
/// `seed`: move the grouped sensors' channels out of it into their groups at the groups'
/// rates, add the noise, quantise; returns the groups that have channels and what was
/// done to each sensor.
pub fn acquire(
    cfg: &Config,
    seed: u64,
    rec: Record,
) -> Result<(Vec<Group>, Vec<Acquired>), SystemError> {
    let factors = group_factors(cfg, rec.sample_rate_hz)?;
    // The groups' channels leave the run's record, in the parameter file's order.
    let mut groups: Vec<Group> = cfg
        .acquisition
        .iter()
        .zip(&factors)
        .map(|(g, &m)| Group {
            name: g.name.clone(),
            sample_rate_hz: rec.sample_rate_hz / m as f64,
            start_s: rec.start_s,
            channels: Vec::new(),
            data: Vec::new(),
        })
        .collect();
    let mut kept = (Vec::new(), Vec::new());
    for (c, d) in std::mem::take(rec.channels)
        .into_iter()
        .zip(std::mem::take(rec.data))
    {
        let group = c
            .sensor()
            .and_then(|k| cfg.sensors[k].group.as_ref())
            .and_then(|g| cfg.acquisition.iter().position(|a| &a.name == g));
        match group {
            Some(j) => {
                groups[j].channels.push(c);
                groups[j].data.push(d);
            }
            None => {
                kept.0.push(c);
                kept.1.push(d);
            }
        }
    }
    (*rec.channels, *rec.data) = kept;
    for (g, &m) in groups.iter_mut().zip(&factors) {
        let direct: Vec<bool> = g
            .channels
            .iter()
            .map(|c| c.sensor().is_some_and(|k| !cfg.sensors[k].kind.is_analog()))
            .collect();
        g.data = decimate(&g.data, m, &direct);
    }
    let mut groups: Vec<Group> = groups
        .into_iter()
        .filter(|g| !g.channels.is_empty())
        .collect();

    let mut report = Vec::new();
    let (t0, fs) = (rec.start_s, rec.sample_rate_hz);
    let main = rec.channels.iter().zip(rec.data.iter_mut());
    let grouped = groups.iter_mut().flat_map(|g| {
        let (t0, fs) = (g.start_s, g.sample_rate_hz);
        g.channels
            .iter()
            .zip(g.data.iter_mut())
            .map(move |(c, d)| (c, d, t0, fs))
    });
    for (c, d, t0, fs) in main.map(|(c, d)| (c, d, t0, fs)).chain(grouped) {
        let Some(k) = c.sensor() else { continue };
        let s = &cfg.sensors[k];
        if !s.is_acquired() {
            continue;
        }
        let sigma = noise_rms(s, fs);
        add_noise(d, sigma, seed, &s.name);
        let adc = s.adc_range.map(|r| {
            let mut a = Adc::new(r, s.adc_bits);
            a.convert(d, t0, fs);
            a
        });
        report.push(Acquired {
            sensor: s.name.clone(),
            group: s.group.clone(),
            sample_rate_hz: fs,
            unit: c.unit,
            noise_rms: sigma,
            adc,
        });
    }
    Ok((groups, report))
}

/// The channels `data` decimated by `m` (the recorder's anti-alias FIR, centred on every
/// m-th sample; `direct` channels sampled, not filtered).
fn decimate(data: &[Vec<f64>], m: usize, direct: &[bool]) -> Vec<Vec<f64>> {
    if m <= 1 || data.is_empty() {
        return data.to_vec();
    }
    let n = data[0].len();
    let mut dec = Decimator::new(m, data.len());
    for (c, &d) in direct.iter().enumerate() {
        if d {
            dec.set_direct(c);
        }
    }
    let mut out: Vec<Vec<f64>> = (0..data.len())
        .map(|_| Vec::with_capacity(n.div_ceil(m)))
        .collect();
    let mut sink = |r: &[f64]| {
        for (col, v) in out.iter_mut().zip(r) {
            col.push(*v);
        }
    };
    let mut row = vec![0.0; data.len()];
    for i in 0..n {
        for (v, col) in row.iter_mut().zip(data) {
            *v = col[i];
        }
        dec.push(&row, &mut sink);
    }
    dec.finish(&mut sink);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_adc_quantises_to_its_step_and_counts_the_clipped_samples() {
        let mut a = Adc::new(1.0, 3);
        assert_eq!(a.step, 0.25);
        let mut y = vec![0.0, 0.12, 0.13, -0.37, 0.9, 1.2, -1.2, -0.99];
        a.convert(&mut y, 2.0, 10.0);
        assert_eq!(y, vec![0.0, 0.0, 0.25, -0.25, 0.75, 0.75, -1.0, -1.0]);
        // 0.9 rounds to code 4 (beyond the top code 3), 1.2 to 5; -1.2 to -5; -0.99 to -4.
        assert_eq!(a.clipped_samples, 3);
        assert_eq!(a.first_clipped_s, Some(2.4));
    }

    #[test]
    fn a_sensors_noise_stream_depends_on_its_name_and_the_seed_only() {
        let draw = |seed, name| {
            let mut y = vec![0.0; 64];
            add_noise(&mut y, 1.0, seed, name);
            y
        };
        assert_eq!(draw(3, "acc"), draw(3, "acc"));
        assert_ne!(draw(3, "acc"), draw(4, "acc"));
        assert_ne!(draw(3, "acc"), draw(3, "acc2"));
        assert_ne!(stream_of(""), 0);
    }
}
