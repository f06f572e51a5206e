//! The drive (`[drive]`): the inverter, the controller and its tuning, the supplies.

use super::{Checker, MAX_ELECTRIC_HZ, MAX_VOLTAGE, WHY_ELECTRIC_HZ, WHY_VOLTAGE, above};
use crate::Config;

/// The PWM carrier [Hz]: up to 100 kHz, a SiC inverter's practical switching frequency
/// (IGBT inverters 2 to 20 kHz); the solver's electrical step follows the carrier.
const MAX_PWM_HZ: f64 = 1e5;

/// The drive: its inverter, its controller and its supplies.
pub(super) fn drive(k: &mut Checker, c: &Config) {
    inverter(k, c);
    controller(k, c);
    supplies(k, c);
}

/// The DC link, the PWM carrier, the dead time and the controller's sampling.
fn inverter(k: &mut Checker, c: &Config) {
    let d = &c.drive;
    k.within(
        "drive.dc_link_v",
        d.dc_link_v,
        MAX_VOLTAGE,
        "V",
        "the DC-link voltage",
        WHY_VOLTAGE,
    );
    k.within(
        "drive.pwm_frequency_hz",
        d.pwm_frequency_hz,
        above(0.0, MAX_PWM_HZ),
        "Hz",
        "the PWM frequency",
        "SiC inverters switch at up to about 100 kHz (IGBT ones at 2 to 20 kHz), and the electrical step follows the carrier",
    );
    // The PWM must be fast against the supply frequency it synthesises (industrial drives
    // switch at 2-20 kHz for 50 Hz machines).
    let min_pwm = 10.0 * c.motor.rated_frequency_hz;
    if d.pwm_frequency_hz > 0.0 && d.pwm_frequency_hz.is_finite() && d.pwm_frequency_hz < min_pwm {
        k.fail(
            "drive.pwm_frequency_hz",
            format!(
                "a PWM frequency of {} Hz is below ten times the rated frequency ({min_pwm} Hz): it cannot synthesise the supply",
                d.pwm_frequency_hz
            ),
            "drives switch at 2 to 20 kHz; the rig's inverter at 10 kHz".into(),
        );
    }
    k.non_negative("drive.dead_time_us", d.dead_time_us, "the dead time");
    if d.pwm_frequency_hz > 0.0 && d.dead_time_us * 1e-6 * d.pwm_frequency_hz >= 0.5 {
        k.fail(
            "drive.dead_time_us",
            format!(
                "a dead time of {} us does not fit in half a PWM period ({} us)",
                d.dead_time_us,
                0.5e6 / d.pwm_frequency_hz
            ),
            "dead times are a few microseconds; 0 disables it".into(),
        );
    }
    if !(d.samples_per_pwm_period == 1 || d.samples_per_pwm_period == 2) {
        k.fail(
            "drive.samples_per_pwm_period",
            format!(
                "the controller samples once or twice per PWM period, got {}",
                d.samples_per_pwm_period
            ),
            "use 1 (period start) or 2 (start and middle)".into(),
        );
    }
}

/// The current limit, the rated flux and base speed, the loops' bandwidths and gains.
fn controller(k: &mut Checker, c: &Config) {
    let d = &c.drive;
    k.within(
        "drive.current_limit_a",
        d.current_limit_a,
        (0.01, 1e5),
        "A",
        "the current limit",
        "from 10 mA to 100 kA, beyond the largest drives",
    );
    k.within(
        "drive.rated_rotor_flux_wb",
        d.rated_rotor_flux_wb,
        (1e-3, 100.0),
        "Wb",
        "the rated rotor flux",
        "about the rated phase voltage over the rated angular frequency: 1 Wb for this motor, tens for medium-voltage ones, above 1 mWb",
    );
    k.within(
        "drive.base_speed_rpm",
        d.base_speed_rpm,
        (1.0, 1e5),
        "rpm",
        "the base speed",
        "from 1 rpm to 100 000 rpm, beyond high-speed spindles",
    );
    k.within(
        "drive.tuning.current_bandwidth_hz",
        d.tuning.current_bandwidth_hz,
        (1.0, MAX_PWM_HZ),
        "Hz",
        "the current loop's bandwidth",
        "from 1 Hz to the fastest carrier; its limit by the controller's sampling follows",
    );
    // The current controller samples samples_per_pwm_period times per PWM period: its
    // loop cannot be faster than a fifth of the Nyquist frequency of that rate.
    let nyquist = 0.5 * d.pwm_frequency_hz * d.samples_per_pwm_period as f64;
    if d.tuning.current_bandwidth_hz > 0.2 * nyquist && nyquist > 0.0 {
        k.fail(
            "drive.tuning.current_bandwidth_hz",
            format!(
                "a current-loop bandwidth of {} Hz is above a fifth of the controller's Nyquist frequency ({nyquist} Hz at {} Hz PWM, {} sample(s) per period): the loop would be unstable",
                d.tuning.current_bandwidth_hz, d.pwm_frequency_hz, d.samples_per_pwm_period
            ),
            format!(
                "at most {} Hz here; or raise drive.pwm_frequency_hz",
                0.2 * nyquist
            ),
        );
    }
    // Cascaded loops: the speed and flux loops are slower than the current loop they
    // command.
    let inner = if d.tuning.current_bandwidth_hz.is_finite() && d.tuning.current_bandwidth_hz > 0.0
    {
        d.tuning.current_bandwidth_hz
    } else {
        MAX_PWM_HZ
    };
    for (path, v) in [
        (
            "drive.tuning.speed_bandwidth_hz",
            d.tuning.speed_bandwidth_hz,
        ),
        ("drive.tuning.flux_bandwidth_hz", d.tuning.flux_bandwidth_hz),
    ] {
        k.within(
            path,
            v,
            (0.01, inner),
            "Hz",
            "an outer loop's bandwidth",
            "from 0.01 Hz to the current loop's bandwidth (`drive.tuning.current_bandwidth_hz`), which it commands",
        );
    }
    for (name, v) in [
        ("speed_kp", d.gains.speed_kp),
        ("speed_ki", d.gains.speed_ki),
        ("flux_kp", d.gains.flux_kp),
        ("flux_ki", d.gains.flux_ki),
        ("current_kp", d.gains.current_kp),
        ("current_ki", d.gains.current_ki),
    ] {
        if let Some(v) = v {
            k.within(
                &format!("drive.gains.{name}"),
                v,
                (0.0, 1e9),
                "(its unit)",
                "a controller gain",
                "the derived gains of this drive are 1 to 1e4; 1e9 is beyond any loop's",
            );
        }
    }
}

/// The grid and the V/f supply's voltage boost.
fn supplies(k: &mut Checker, c: &Config) {
    let d = &c.drive;
    let mo = &c.motor;
    k.within(
        "drive.grid.line_voltage_v",
        d.grid.line_voltage_v,
        MAX_VOLTAGE,
        "V",
        "the grid voltage",
        WHY_VOLTAGE,
    );
    k.within(
        "drive.grid.frequency_hz",
        d.grid.frequency_hz,
        MAX_ELECTRIC_HZ,
        "Hz",
        "the grid frequency",
        WHY_ELECTRIC_HZ,
    );
    // The boost lifts the low-frequency voltage; it cannot exceed the rated voltage.
    let rated = if mo.rated_voltage_v.is_finite() && mo.rated_voltage_v > 0.0 {
        mo.rated_voltage_v
    } else {
        MAX_VOLTAGE.1
    };
    k.within(
        "drive.vf.boost_v",
        d.vf.boost_v,
        (0.0, rated),
        "V",
        "the voltage boost",
        "at most the rated voltage (`motor.rated_voltage_v`); a few per cent of it is usual",
    );
}

/// The V/f supply's frequency ramp.
pub(super) fn vf_ramp(k: &mut Checker, c: &Config) {
    let d = &c.drive;
    k.within(
        "drive.vf.ramp_hz_per_s",
        d.vf.ramp_hz_per_s,
        (0.01, 1e9),
        "Hz/s",
        "the frequency ramp",
        "from 0.01 Hz/s to a step (1e9 Hz/s: 50 Hz in 50 ns)",
    );
}
