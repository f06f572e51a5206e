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
    /// Mesh frequency at the mean sun speed [Hz].
    pub mesh_hz: f64,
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
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// Summary over the last quarter of `rec` (NaN for channels not recorded).
pub fn summarise(rec: &Recording, pole_pairs: f64, set: &PlanetarySet) -> Summary {
    let n = rec.len();
    let from = n - n / 4;
    let tail = |name: &str| rec.channel(name).map(|c| &c[from..]).unwrap_or(&[]);
    let w = mean(tail("motor_speed_rpm"));
    let sun = mean(tail("sun_speed_rpm"));
    let fe = mean(tail("f_supply"));
    Summary {
        motor_speed_rpm: w,
        speed_ref_rpm: mean(tail("speed_ref_rpm")),
        sun_speed_rpm: sun,
        carrier_speed_rpm: mean(tail("carrier_speed_rpm")),
        supply_hz: fe,
        slip: (fe - pole_pairs * w / 60.0) / fe,
        torque_n_m: mean(tail("torque_e")),
        current_rms_a: [rms(tail("i_a")), rms(tail("i_b")), rms(tail("i_c"))],
        vibration_rms_m_s2: rms_about_mean(tail("ring_acc_y")),
        mesh_hz: set.mesh_frequency(sun / 60.0),
    }
}
