//! The sensors (`[[sensors]]`) and their acquisition fields.

use super::{Checker, MAX_MASS, WHY_MASS, above, is_identifier};
use crate::{Config, PathWindow, Sensor, SensorKind, SensorShaft};

/// Sensor frequencies (mounted resonance, bandwidth) [Hz]: from 1 Hz up to 1 MHz, a shock
/// accelerometer's mounted resonance.
const MAX_SENSOR_HZ: (f64, f64) = (1.0, 1e6);
const WHY_SENSOR_HZ: &str = "from 1 Hz to a shock accelerometer's 1 MHz";
/// A channel's noise, offset and ADC range [its unit]: up to 1e9, beyond any transducer's
/// output in mV, A, V or N m.
const MAX_SIGNAL: f64 = 1e9;
const WHY_SIGNAL: &str = "beyond any transducer's output (1e9 mV, A, V or N m)";
/// The largest ADC resolution [bits].
const MAX_ADC_BITS: u32 = 32;
/// The largest line count of an encoder (an interpolated sine encoder's 2^24).
const MAX_LINES_PER_REV: u32 = 1 << 24;

/// Every sensor, and that no two share a name.
pub(super) fn sensors(k: &mut Checker, c: &Config) {
    for (i, s) in c.sensors.iter().enumerate() {
        sensor(k, c, s, &format!("sensors.{i}"));
        if c.sensors[..i].iter().any(|o| o.name == s.name) {
            k.fail(
                &format!("sensors.{i}.name"),
                format!("two sensors are named `{}`", s.name),
                "give every sensor a name of its own: it names its channel".into(),
            );
        }
    }
}

/// One sensor's fields (the clash of its name with the recorder's other channels is
/// checked where the channel table is, in the drive-train crate).
fn sensor(k: &mut Checker, c: &Config, s: &Sensor, path: &str) {
    if !is_identifier(&s.name) {
        k.fail(
            &format!("{path}.name"),
            format!(
                "a sensor's name is its channel's name: letters, digits and `_`, starting with a letter, got `{}`",
                s.name
            ),
            "e.g. name = \"acc_ring_0\"".into(),
        );
    }
    match s.kind {
        SensorKind::Accelerometer => accelerometer(k, c, s, path),
        SensorKind::Encoder => encoder(k, s, path),
        SensorKind::Current => transducer(k, s, path, "A"),
        SensorKind::Voltage => {
            if let Some(p) = s.phase {
                k.fail(
                    &format!("{path}.phase"),
                    format!(
                        "a voltage sensor reads the line voltage v_ab; the model records no phase-to-neutral voltage, got phase = \"{}\"",
                        p.name()
                    ),
                    "remove `phase` (line = \"ab\" is the default)".into(),
                );
            }
            transducer(k, s, path, "V");
        }
        SensorKind::Torque => {
            if let Some(SensorShaft::Rotor(r)) = s.shaft {
                k.fail(
                    &format!("{path}.shaft"),
                    format!(
                        "a torque transducer is on a shaft between two rotors, got the rotor `{}`",
                        r.name()
                    ),
                    "shaft = \"motor-sun\" (the default) or \"carrier-load\"".into(),
                );
            }
            transducer(k, s, path, "N m");
        }
    }
    acquired(k, c, s, path);
}

/// The fields a current, voltage and torque sensor share: the gain error, the offset (in
/// `unit`) and the bandwidth (its limit by the solver grid's Nyquist frequency is the
/// run's, which knows the step).
fn transducer(k: &mut Checker, s: &Sensor, path: &str, unit: &str) {
    // Above -1: a positive gain; at most 1: a reading twice the true value is a wrong
    // sensor, not a gain error.
    if !(s.gain_error.is_finite() && s.gain_error > -1.0 && s.gain_error <= 1.0) {
        k.fail(
            &format!("{path}.gain_error"),
            format!(
                "the relative gain error must lie in (-1, 1] (a positive gain, at most twice the true value), got {}",
                s.gain_error
            ),
            "e.g. gain_error = 0.01 for a reading 1 % high, 0 for none".into(),
        );
    }
    if !(s.offset.is_finite() && s.offset.abs() <= MAX_SIGNAL) {
        k.fail(
            &format!("{path}.offset"),
            format!(
                "the offset must lie in [-{MAX_SIGNAL}, {MAX_SIGNAL}] {unit}, got {}",
                s.offset
            ),
            format!("give the offset in {unit}, 0 for none: {WHY_SIGNAL}"),
        );
    }
    if let Some(f) = s.bandwidth_hz.0 {
        k.within(
            &format!("{path}.bandwidth_hz"),
            f,
            MAX_SENSOR_HZ,
            "Hz",
            "the transducer's bandwidth",
            WHY_SENSOR_HZ,
        );
    }
}

/// A sensor's acquisition: its group, noise and ADC.
fn acquired(k: &mut Checker, c: &Config, s: &Sensor, path: &str) {
    if let Some(g) = &s.group
        && !c.acquisition.iter().any(|a| &a.name == g)
    {
        let known: Vec<&str> = c.acquisition.iter().map(|a| a.name.as_str()).collect();
        k.fail(
            &format!("{path}.group"),
            format!("there is no acquisition group `{g}`"),
            match known.is_empty() {
                true => format!("define it: [[acquisition]] name = \"{g}\", rate_hz = ..."),
                false => format!("the groups are {}", known.join(", ")),
            },
        );
    }
    if s.kind == SensorKind::Encoder {
        // A counter's reading is digital: no analog noise, no ADC.
        for (field, set) in [
            ("noise_rms", s.noise_rms.is_some()),
            ("noise_density", s.noise_density.is_some()),
            ("adc_range", s.adc_range.is_some()),
        ] {
            if set {
                k.fail(
                    &format!("{path}.{field}"),
                    "an encoder's reading is a count of clock ticks: it has no analog noise and no ADC".into(),
                    "its quantisation is the counter's clock (`clock_hz`); remove the field".into(),
                );
            }
        }
        return;
    }
    if let Some(v) = s.noise_rms {
        k.within(
            &format!("{path}.noise_rms"),
            v,
            (0.0, MAX_SIGNAL),
            "(the channel's unit)",
            "the noise's standard deviation",
            WHY_SIGNAL,
        );
    }
    if let Some(v) = s.noise_density {
        k.within(
            &format!("{path}.noise_density"),
            v,
            (0.0, MAX_SIGNAL),
            "(the channel's unit per sqrt(Hz))",
            "the noise's spectral density",
            WHY_SIGNAL,
        );
        if s.noise_rms.is_some() {
            k.fail(
                &format!("{path}.noise_density"),
                "the noise is given twice, by `noise_rms` and by `noise_density`".into(),
                "keep one: noise_rms = std, or noise_density = std / sqrt(rate / 2)".into(),
            );
        }
    }
    if let Some(v) = s.adc_range {
        k.within(
            &format!("{path}.adc_range"),
            v,
            above(0.0, MAX_SIGNAL),
            "(the channel's unit)",
            "the ADC's range",
            WHY_SIGNAL,
        );
        if !(2..=MAX_ADC_BITS).contains(&s.adc_bits) {
            k.fail(
                &format!("{path}.adc_bits"),
                format!("an ADC has 2 to {MAX_ADC_BITS} bits, got {}", s.adc_bits),
                "e.g. adc_bits = 24 (a vibration module) or 16".into(),
            );
        }
    }
}

/// An encoder's fields.
fn encoder(k: &mut Checker, s: &Sensor, path: &str) {
    if !(1..=MAX_LINES_PER_REV).contains(&s.lines_per_rev) {
        k.fail(
            &format!("{path}.lines_per_rev"),
            format!(
                "an encoder has 1 to {MAX_LINES_PER_REV} lines per revolution, got {}",
                s.lines_per_rev
            ),
            "e.g. lines_per_rev = 1024".into(),
        );
    }
    if let Some(f) = s.clock_hz.0 {
        k.within(
            &format!("{path}.clock_hz"),
            f,
            (1e3, 1e10),
            "Hz",
            "the counter's clock",
            "a counter below 1 kHz cannot time a line edge; counter clocks run at up to a few GHz (0 or \"none\": an ideal counter)",
        );
    }
    if let Some(SensorShaft::Shaft(t)) = s.shaft {
        k.fail(
            &format!("{path}.shaft"),
            format!(
                "an encoder reads a rotor's angle, got the shaft `{}` (where a torque transducer is)",
                t.name()
            ),
            "shaft = \"motor\" (the default), \"sun\", \"carrier\" or \"load\"".into(),
        );
    }
}

/// An accelerometer's fields.
fn accelerometer(k: &mut Checker, c: &Config, s: &Sensor, path: &str) {
    match s.angle_deg {
        None => k.fail(
            &format!("{path}.angle_deg"),
            "an accelerometer needs its position on the ring".into(),
            "give angle_deg, counter-clockwise from the X axis".into(),
        ),
        Some(a) => k.angle(&format!("{path}.angle_deg"), a, "the sensor's angle"),
    }
    match s.window {
        PathWindow::Hann => {
            let b = s.half_width_deg;
            if !(b.is_finite() && (0.1..=180.0).contains(&b)) {
                k.fail(
                    &format!("{path}.half_width_deg"),
                    format!("the Hann window's half-width must lie in [0.1, 180] deg, got {b}"),
                    format!("set `{path}.half_width_deg` from 0.1 (narrower hears a planet for no time) to 180 (the whole ring)"),
                );
            }
        }
        PathWindow::Exponential => {
            k.within(
                &format!("{path}.decay_deg"),
                s.decay_deg,
                (0.1, 360.0),
                "deg",
                "the exponential window's decay angle",
                "a planet is at most 180 deg away: a decay below 0.1 deg silences it, one beyond a turn is a flat window",
            );
            if !(s.floor.is_finite() && (0.0..1.0).contains(&s.floor)) {
                k.fail(
                    &format!("{path}.floor"),
                    format!(
                        "the exponential window's floor must lie in [0, 1), got {}",
                        s.floor
                    ),
                    format!("set `{path}.floor` between 0 and 1 (0: no floor)"),
                );
            }
        }
    }
    if !s.planet_gains.is_empty() && s.planet_gains.len() != c.planets.count as usize {
        k.fail(
            &format!("{path}.planet_gains"),
            format!(
                "one gain per planet: there are {} planets, got {} gains",
                c.planets.count,
                s.planet_gains.len()
            ),
            format!(
                "give {} gains, planet 1 first, or none (all 1)",
                c.planets.count
            ),
        );
    }
    for (j, g) in s.planet_gains.iter().enumerate() {
        k.within(
            &format!("{path}.planet_gains.{j}"),
            *g,
            (0.0, 10.0),
            "",
            "a path gain",
            "1 is the nominal path; a path ten times louder than nominal is a different sensor",
        );
    }
    if let Some(m) = s.path_mass_kg {
        k.within(
            &format!("{path}.path_mass_kg"),
            m,
            MAX_MASS,
            "kg",
            "the path's effective mass",
            WHY_MASS,
        );
    }
    if let Some(f) = s.resonance_hz.0 {
        k.within(
            &format!("{path}.resonance_hz"),
            f,
            MAX_SENSOR_HZ,
            "Hz",
            "the mounted resonance",
            WHY_SENSOR_HZ,
        );
    }
    k.within(
        &format!("{path}.damping_ratio"),
        s.damping_ratio,
        (1e-4, 1.0),
        "",
        "the mounted resonance's damping ratio",
        "a mounted resonance is lightly damped (0.01 to 0.05); 1 is critical, below 1e-4 no mount",
    );
    k.within(
        &format!("{path}.sensitivity_mv_per_g"),
        s.sensitivity_mv_per_g,
        (1e-3, 1e5),
        "mV/g",
        "the sensitivity",
        "from 1 uV/g to beyond the 10 V/g of seismic accelerometers",
    );
    // The corner above 0 and below the resonance: the passband lies between the two (the
    // grid's Nyquist frequency, which needs the step, is the run's check).
    if let Some(f) = s.high_pass_hz.0 {
        let at = format!("{path}.high_pass_hz");
        let resonance = s.resonance_hz.0.filter(|r| r.is_finite() && *r > 0.0);
        if !(f.is_finite() && f > 0.0 && f <= MAX_SENSOR_HZ.1) {
            k.within(
                &at,
                f,
                above(0.0, MAX_SENSOR_HZ.1),
                "Hz",
                "the high-pass corner",
                "above 0 (0 or \"none\": DC-coupled) and at most 1 MHz",
            );
        } else if let Some(r) = resonance.filter(|&r| f >= r) {
            k.fail(
                &at,
                format!(
                    "the high-pass corner, {f} Hz, must lie below the mounted resonance ({r} Hz)"
                ),
                format!(
                    "a piezoelectric sensor's corner is typically 0.3 to 1 Hz: set `{at}` below `{path}.resonance_hz`, or to \"none\" (DC-coupled)"
                ),
            );
        }
    }
}
