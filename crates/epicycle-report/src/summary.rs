//! The summary of a run: steady-state figures over the last quarter of the recording.

use epicycle_gear::PlanetarySet;
use epicycle_system::Recording;
use serde::Serialize;

/// Steady-state figures of a run, over the last quarter of the recording.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct Summary {
    /// Mean motor speed [rpm].
    pub motor_speed_rpm: f64,
    /// Mean speed reference [rpm].
    pub speed_ref_rpm: f64,
    /// Mean sun speed [rpm].
    pub sun_speed_rpm: f64,
    /// Mean carrier speed [rpm].
    pub carrier_speed_rpm: f64,
    /// Mean supply frequency [Hz].
    pub supply_hz: f64,
    /// Slip (f_supply - N_p f_rotor) / f_supply [-].
    pub slip: f64,
    /// Mean electromagnetic torque [N m].
    pub torque_n_m: f64,
    /// RMS phase currents a, b, c [A].
    pub current_rms_a: [f64; 3],
    /// RMS of the ring's fixed-frame Y acceleration about its mean [m/s^2].
    pub vibration_rms_m_s2: f64,
    /// Mesh frequency at the mean sun speed [Hz] (NaN over a ramp).
    pub mesh_hz: f64,
    /// The speed reference changes over the window (a ramp or a step): the means are
    /// means over it, and slip and mesh frequency, which only a steady speed has, are not
    /// given (NaN).
    pub reference_changing: bool,
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        f64::NAN
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

fn rms_about_mean(x: &[f64]) -> f64 {
    let m = mean(x);
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len() as f64).sqrt()
}

fn rms(x: &[f64]) -> f64 {
    // No samples: NaN (no value), like `mean`.
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Summary over the last quarter of `rec` (NaN for channels not recorded).
pub fn summarise(rec: &Recording, pole_pairs: f64, set: &PlanetarySet) -> Summary {
    let n = rec.len();
    let from = n - n / 4;
    let tail = |name: &str| rec.channel(name).map(|c| &c[from..]).unwrap_or(&[]);
    let w = mean(tail("motor_speed_rpm"));
    let sun = mean(tail("sun_speed_rpm"));
    let fe = mean(tail("f_supply"));
    let reference = tail("speed_ref_rpm");
    let (lo, hi) = reference
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(*v), hi.max(*v))
        });
    let reference_changing = hi - lo > 1.0 + 0.01 * hi.abs().max(lo.abs());
    let steady = |v: f64| if reference_changing { f64::NAN } else { v };
    Summary {
        motor_speed_rpm: w,
        speed_ref_rpm: mean(tail("speed_ref_rpm")),
        sun_speed_rpm: sun,
        carrier_speed_rpm: mean(tail("carrier_speed_rpm")),
        supply_hz: fe,
        slip: steady((fe - pole_pairs * w / 60.0) / fe),
        torque_n_m: mean(tail("torque_e")),
        current_rms_a: [rms(tail("i_a")), rms(tail("i_b")), rms(tail("i_c"))],
        vibration_rms_m_s2: rms_about_mean(tail("ring_acc_y")),
        mesh_hz: steady(set.mesh_frequency(sun / 60.0)),
        reference_changing,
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
    if let Some(r) = rec.start_residual.filter(|r| r.is_nan() || *r > 1.0) {
        w.push(format!(
            "the start state is not static: the operating-point search left a force of {r:.3e} N (about 1e-6 N in the built-in cases), so the run starts with a transient of that size (large mesh errors, or a load beyond what the gearbox carries)"
        ));
    }
    let (speed, reference) = (s.motor_speed_rpm, s.speed_ref_rpm);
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
    let expected = set.carrier_speed(s.sun_speed_rpm);
    let carrier = s.carrier_speed_rpm;
    if carrier.is_finite()
        && expected.is_finite()
        && (carrier - expected).abs() > 0.01 * expected.abs() + 1.0
    {
        w.push(format!(
            "the carrier turns at {carrier:.2} rpm where the gear ratio gives {expected:.2} rpm: the meshes may not carry the load (gear.*.face_width_mm, gear.youngs_modulus_pa, mesh stiffness)"
        ));
    }
    w
}
