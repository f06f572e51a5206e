//! The summary of a run: steady-state figures over the last quarter of the recording,
//! cut to a whole number of supply periods where the speed is steady and the supply
//! frequency known (a mean or RMS over a fraction of a period more is biased by that
//! fraction: 20.09 periods gave phase RMS of 8.358 / 8.357 / 8.331 A in `steady-1200`,
//! whole periods 8.3484 A for all three).
//! Each is the mean of its recorded channel, or derived from what was recorded where
//! the kinematics give it (`Summary::derived` says how), or says why it is not there
//! ([`Fact::Missing`]): never NaN.

use epicycle_analysis as an;
use epicycle_gear::PlanetarySet;
use epicycle_system::Profile;
use epicycle_system::Recording;
use serde::Serialize;
use std::collections::BTreeMap;

/// One figure of a summary: a value, or why there is none. Serialised as the number or
/// as the reason's text (`"not recorded"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Fact {
    /// The value (finite).
    Value(f64),
    /// Why there is no value.
    Missing(Missing),
}

/// Why a [`Fact`] has no value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Missing {
    /// Neither its channel nor what it follows from was recorded.
    #[serde(rename = "not recorded")]
    NotRecorded,
    /// Only a steady speed has it, and the reference changes over the window.
    #[serde(rename = "not steady")]
    NotSteady,
}

impl std::fmt::Display for Missing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Missing::NotRecorded => "not recorded",
            Missing::NotSteady => "not steady",
        })
    }
}

impl Default for Fact {
    fn default() -> Self {
        Fact::Missing(Missing::NotRecorded)
    }
}

impl Fact {
    /// `v` if finite, else not recorded.
    pub fn of(v: f64) -> Self {
        if v.is_finite() {
            Fact::Value(v)
        } else {
            Fact::Missing(Missing::NotRecorded)
        }
    }

    /// The value, if any.
    pub fn value(self) -> Option<f64> {
        match self {
            Fact::Value(v) => Some(v),
            Fact::Missing(_) => None,
        }
    }

    /// The value, or NaN (for arithmetic that carries "unknown" on).
    pub fn or_nan(self) -> f64 {
        self.value().unwrap_or(f64::NAN)
    }

    /// The value with `decimals` decimals, or the reason.
    pub fn text(self, decimals: usize) -> String {
        match self {
            Fact::Value(v) => format!("{v:.decimals$}"),
            Fact::Missing(m) => m.to_string(),
        }
    }
}

/// Steady-state figures of a run, over the last quarter of the recording (the whole
/// supply periods that end at its last sample, when the speed is steady and the supply
/// frequency known: `periods`).
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Summary {
    /// Mean motor speed [rpm].
    pub motor_speed_rpm: Fact,
    /// Mean speed reference [rpm].
    pub speed_ref_rpm: Fact,
    /// Mean sun speed [rpm].
    pub sun_speed_rpm: Fact,
    /// Mean carrier speed [rpm].
    pub carrier_speed_rpm: Fact,
    /// Mean supply frequency [Hz].
    pub supply_hz: Fact,
    /// Slip (f_supply - N_p f_rotor) / f_supply [-].
    pub slip: Fact,
    /// Mean electromagnetic torque [N m].
    pub torque_n_m: Fact,
    /// RMS phase currents a, b, c [A].
    pub current_rms_a: [Fact; 3],
    /// RMS of the ring's fixed-frame Y acceleration about its mean [m/s^2].
    pub vibration_rms_m_s2: Fact,
    /// Mesh frequency at the mean sun speed [Hz] (not steady over a ramp).
    pub mesh_hz: Fact,
    /// The speed reference changes over the window (a ramp or a step): the means are
    /// means over it, and slip and mesh frequency, which only a steady speed has, are not
    /// given.
    pub reference_changing: bool,
    /// The whole supply periods the means and RMS values are taken over (`None`: over the
    /// last quarter as it is, the reference changing or the supply frequency unknown).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periods: Option<u64>,
    /// The figures not read from their own channel, by field name, with what they were
    /// derived from (`"carrier_speed_rpm": "motor_speed_rpm through the gear ratio"`).
    pub derived: BTreeMap<&'static str, &'static str>,
}

/// The mean of `x` (NaN without samples).
pub(crate) fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

/// The window a figure is averaged over: the samples of a tail, or the span of `span`
/// sample intervals that ends at its last sample (a whole number of periods), integrated
/// by the trapezoidal rule with its first, partial interval interpolated linearly.
#[derive(Debug, Clone, Copy)]
enum Window {
    Samples,
    Span(f64),
}

impl Window {
    /// The mean of `f(x)` over the window (NaN without samples).
    fn mean(self, x: &[f64], f: impl Fn(f64) -> f64) -> f64 {
        let n = x.len();
        match self {
            Window::Span(span) if n >= 2 && span > 0.0 && span <= (n - 1) as f64 => {
                // The window starts at the fractional index s of the record.
                let s = (n - 1) as f64 - span;
                let j0 = s.ceil() as usize;
                let g = |j: usize| f(x[j]);
                let mut sum = 0.5 * (g(j0) + g(n - 1));
                for j in j0 + 1..n - 1 {
                    sum += g(j);
                }
                if j0 == n - 1 {
                    sum = 0.0;
                }
                let a = j0 as f64 - s;
                if a > 0.0 {
                    // g at s, interpolated between the samples j0 - 1 and j0.
                    let gs = g(j0) + (g(j0 - 1) - g(j0)) * a;
                    sum += 0.5 * a * (gs + g(j0));
                }
                sum / span
            }
            _ if n == 0 => f64::NAN,
            _ => x.iter().map(|v| f(*v)).sum::<f64>() / n as f64,
        }
    }
}

fn rms_about_mean(x: &[f64], w: Window) -> f64 {
    let m = w.mean(x, |v| v);
    w.mean(x, |v| (v - m) * (v - m)).sqrt()
}

fn rms(x: &[f64], w: Window) -> f64 {
    // No samples: NaN (no value), like `mean`.
    w.mean(x, |v| v * v).sqrt()
}

/// The frequency of the strongest line of `x` between `lo` and `hi` [Hz] (interpolated
/// on a Hann spectrum), NaN when there is none.
fn strongest_line(x: &[f64], fs: f64, lo: f64, hi: f64) -> f64 {
    let Ok(s) = an::amplitude_spectrum(x, fs, an::Window::Hann) else {
        return f64::NAN;
    };
    let k = (1..s.len())
        .filter(|&k| (lo..=hi).contains(&s.freq_hz(k)))
        .max_by(|&a, &b| s.amplitude[a].total_cmp(&s.amplitude[b]));
    k.map_or(f64::NAN, |k| {
        an::interpolate_peak(&s, k, an::Interpolation::WindowKernel).freq_hz
    })
}

/// Summary over the last quarter of `rec`. What was not recorded is derived where the
/// recording gives it (and said so in `derived`): the sun speed from the motor speed
/// (their shaft's mean twist does not change in a steady state) and back, the carrier
/// speed from the sun speed through the gear ratio and back, the mesh frequency from the
/// sun speed, the supply frequency from the strongest line of the phase current within
/// 30 % of N_p times the rotor frequency. The rest is [`Missing::NotRecorded`].
/// `pole_pairs`: the motor's N_p; `speed_reference`: the run's speed reference profile
/// [rpm] against time [s], read at the recorded instants when `speed_ref_rpm` is not
/// recorded.
pub fn summarise(
    rec: &Recording,
    pole_pairs: f64,
    set: &PlanetarySet,
    speed_reference: Option<&Profile>,
) -> Summary {
    let n = rec.len();
    let from = n - n / 4;
    let tail = |name: &str| rec.channel(name).map(|c| &c[from..]).unwrap_or(&[]);
    let mut derived = BTreeMap::new();
    let from_profile: Vec<f64>;
    let reference = match (rec.channel("speed_ref_rpm"), speed_reference) {
        (None, Some(p)) => {
            from_profile = rec.time()[from..].iter().map(|t| p.at(*t)).collect();
            if !from_profile.is_empty() {
                derived.insert("speed_ref_rpm", "the scenario's speed profile");
            }
            &from_profile[..]
        }
        _ => tail("speed_ref_rpm"),
    };
    let (lo, hi) = reference
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let reference_changing = hi - lo > 1.0 + 0.01 * hi.abs().max(lo.abs());
    // The speeds from their channels, or derived (said so in `derived`), with the
    // channels' means over the window `avg` takes.
    let speeds = |avg: &dyn Fn(&str) -> f64, derived: &mut BTreeMap<&'static str, &'static str>| {
        let mut w = avg("motor_speed_rpm");
        let mut sun = avg("sun_speed_rpm");
        let mut carrier = avg("carrier_speed_rpm");
        let load = avg("load_speed_rpm");
        if !carrier.is_finite() && load.is_finite() && !reference_changing {
            carrier = load;
            derived.insert(
                "carrier_speed_rpm",
                "load_speed_rpm (their shaft's mean twist does not change)",
            );
        }
        if !sun.is_finite() {
            if w.is_finite() && !reference_changing {
                sun = w;
                derived.insert(
                    "sun_speed_rpm",
                    "motor_speed_rpm (their shaft's mean twist does not change)",
                );
            } else if carrier.is_finite() {
                sun = set.sun_speed(carrier);
                derived.insert("sun_speed_rpm", "the carrier speed through the gear ratio");
            }
        }
        if !w.is_finite() && sun.is_finite() && !reference_changing {
            w = sun;
            derived.insert(
                "motor_speed_rpm",
                "the sun speed (their shaft's mean twist does not change)",
            );
        }
        if !carrier.is_finite() && sun.is_finite() {
            carrier = set.carrier_speed(sun);
            derived.insert("carrier_speed_rpm", "the sun speed through the gear ratio");
        }
        (w, sun, carrier)
    };
    let (w, sun, carrier) = speeds(&|name| mean(tail(name)), &mut derived);
    let mut fe = mean(tail("f_supply"));
    if !fe.is_finite() && w.is_finite() && !reference_changing {
        let f_rot = pole_pairs * w.abs() / 60.0;
        let ia = tail("i_a");
        if ia.len() >= 16 && f_rot > 0.0 {
            fe = strongest_line(ia, rec.sample_rate_hz, 0.7 * f_rot, 1.3 * f_rot + 1.0);
            if fe.is_finite() {
                derived.insert(
                    "supply_hz",
                    "the strongest line of i_a within 30 % of N_p times the rotor frequency",
                );
            }
        }
    }
    // Whole supply periods within the last quarter, ending at its last sample.
    let span = (n - from).saturating_sub(1) as f64;
    let periods = (!reference_changing && fe.is_finite() && fe > 0.0)
        .then(|| (span / rec.sample_rate_hz * fe).floor())
        .filter(|k| *k >= 1.0);
    let window = periods.map_or(Window::Samples, |k| {
        Window::Span(k / fe * rec.sample_rate_hz)
    });
    let avg = |name: &str| window.mean(tail(name), |v| v);
    let (w, sun, carrier) = match periods {
        Some(_) => speeds(&avg, &mut derived),
        None => (w, sun, carrier),
    };
    let steady = |v: f64| {
        if reference_changing {
            Fact::Missing(Missing::NotSteady)
        } else {
            Fact::of(v)
        }
    };
    let speed_ref = mean(reference);
    Summary {
        motor_speed_rpm: Fact::of(w),
        speed_ref_rpm: Fact::of(speed_ref),
        sun_speed_rpm: Fact::of(sun),
        carrier_speed_rpm: Fact::of(carrier),
        supply_hz: Fact::of(fe),
        slip: steady((fe - pole_pairs * w / 60.0) / fe),
        torque_n_m: Fact::of(avg("torque_e")),
        current_rms_a: ["i_a", "i_b", "i_c"].map(|c| Fact::of(rms(tail(c), window))),
        vibration_rms_m_s2: Fact::of(rms_about_mean(tail("ring_acc_y"), window)),
        mesh_hz: steady(set.mesh_frequency(sun / 60.0)),
        reference_changing,
        periods: periods.map(|k| k as u64),
        derived,
    }
}

/// What makes a finished run's results doubtful, in words for the summary and `run.json`:
/// a recording too short for a summary, values that are not finite, the motor far from
/// its speed reference, phase currents far above the drive's limit, the carrier off the
/// gear ratio. `current_limit_a`: the drive's current limit [A].
pub fn warnings(
    rec: &Recording,
    s: &Summary,
    set: &PlanetarySet,
    current_limit_a: f64,
) -> Vec<String> {
    let mut w = Vec::new();
    if rec.len() < 4 {
        w.push(format!(
            "the recording holds {} sample(s): too few for a summary; record a longer window (duration_s, output.from_s)",
            rec.len()
        ));
    }
    for (c, d) in rec.channels.iter().zip(&rec.data) {
        if let Some(i) = d.iter().position(|v| !v.is_finite()) {
            w.push(format!(
                "channel `{}` is not finite from sample {i} on",
                c.name
            ));
        }
    }
    for a in &rec.acquisition {
        if let Some(adc) = a.adc.as_ref().filter(|adc| adc.clipped_samples > 0) {
            let n = match &a.group {
                Some(g) => rec
                    .groups
                    .iter()
                    .find(|x| &x.name == g)
                    .map_or(0, |x| x.len()),
                None => rec.len(),
            };
            w.push(format!(
                "sensor `{}`: {} of {n} samples ({:.3} %) clipped by its ADC's range of +-{} {}, the first at {:.6} s; raise `adc_range`",
                a.sensor,
                adc.clipped_samples,
                100.0 * adc.clipped_samples as f64 / n.max(1) as f64,
                adc.range,
                a.unit,
                adc.first_clipped_s.unwrap_or(f64::NAN),
            ));
        }
    }
    if let Some(r) = rec.start_residual.filter(|r| r.is_nan() || *r > 1.0) {
        w.push(format!(
            "the start state is not static: the operating-point search left a force of {r:.3e} N (about 1e-6 N in the built-in cases), so the run starts with a transient of that size (large mesh errors, or a load beyond what the gearbox carries)"
        ));
    }
    let (speed, reference) = (s.motor_speed_rpm.or_nan(), s.speed_ref_rpm.or_nan());
    if speed.is_finite()
        && reference.is_finite()
        && (speed - reference).abs() > 0.1 * reference.abs() + 30.0
    {
        w.push(format!(
            "over the last quarter the motor runs at {speed:.1} rpm against a reference of {reference:.1} rpm: the drive does not hold the speed (an inverter fault, or a load beyond the drive: load torque, drive.current_limit_a)"
        ));
    }
    let peak = ["i_a", "i_b", "i_c"]
        .iter()
        .filter_map(|c| rec.channel(c))
        .flat_map(|x| x.iter())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if peak > 1.5 * current_limit_a {
        w.push(format!(
            "the phase current reaches {peak:.1} A, above 1.5 times the current limit of {current_limit_a} A (drive.current_limit_a): the current control does not hold it (an inverter fault, or a load beyond the drive)"
        ));
    }
    let expected = set.carrier_speed(s.sun_speed_rpm.or_nan());
    let carrier = s.carrier_speed_rpm.or_nan();
    // A derived carrier speed is the gear ratio's own: only a recorded one can be off it.
    if !s.derived.contains_key("carrier_speed_rpm")
        && !s.derived.contains_key("sun_speed_rpm")
        && carrier.is_finite()
        && expected.is_finite()
        && (carrier - expected).abs() > 0.01 * expected.abs() + 1.0
    {
        w.push(format!(
            "the carrier turns at {carrier:.2} rpm where the gear ratio gives {expected:.2} rpm: the meshes may not carry the load (gear.*.face_width_mm, gear.youngs_modulus_pa, mesh stiffness)"
        ));
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Over whole periods the mean square of a sine is half its square amplitude whatever
    /// the phase and however many samples a period holds (318.57 here, as 40.18 Hz at
    /// 12.8 kHz); over the samples of a window holding a fraction of a period more it is
    /// not.
    #[test]
    fn whole_periods_give_the_rms_of_a_sine_at_every_phase() {
        let (fs, f) = (12_800.0, 40.179);
        let k = 20.0;
        let span = k / f * fs;
        for phase in [0.0, 0.7, 2.1, 4.0] {
            let x: Vec<f64> = (0..6401)
                .map(|i| (std::f64::consts::TAU * f * i as f64 / fs + phase).sin())
                .collect();
            let whole = rms(&x, Window::Span(span));
            assert!(
                (whole - 0.5f64.sqrt()).abs() < 2e-6,
                "phase {phase}: {whole}"
            );
            let mean = Window::Span(span).mean(&x, |v| v);
            assert!(mean.abs() < 1e-5, "phase {phase}: {mean}");
        }
        // The plain window over 20.09 periods is off by up to 3e-3 of the RMS.
        let off = (0..4)
            .map(|p| {
                let x: Vec<f64> = (0..6401)
                    .map(|i| (std::f64::consts::TAU * f * i as f64 / fs + p as f64).sin())
                    .collect();
                (rms(&x, Window::Samples) - 0.5f64.sqrt()).abs()
            })
            .fold(0.0, f64::max);
        assert!(off > 1e-3, "{off}");
    }
}
