//! Single-field and simple cross-field rules. Geometric rules that need the involute
//! (coaxiality, assembly, interference, the rim under the teeth) are checked by the gear
//! crate.
//!
//! The rule for every number of the parameter file: it has a physical range, and a value
//! outside it is refused with the field's path, the range with its unit and the reason for
//! the bound. NaN and infinities are outside every range. Where a size only makes sense
//! against the geometry, the bound is relative to it (a backlash against the module, a
//! bearing clearance against the ball, a bore against the gear's reference circle); where
//! no geometry sets it, an absolute bound far beyond any machine of the model's kind keeps
//! the arithmetic finite and catches a value given in the wrong unit (a metre of backlash,
//! a gigahertz PWM). Angles lie within one turn either way, [-360, 360] deg, or the range
//! the angle has ([0, 90] deg for a crack), so that reducing them to a turn loses nothing.
//! `docs/parameters.md` ("Ranges") lists the bounds that are not obvious and their reasons.

use crate::{
    BearingDefectKind, BearingFault, BearingModel, Config, FaultyGear, FieldError, Flank,
    GearFault, PathWindow, Sensor, SensorKind, SensorShaft,
};

struct Checker {
    errors: Vec<FieldError>,
}

impl Checker {
    fn positive(&mut self, path: &str, v: f64, what: &str) {
        if !(v.is_finite() && v > 0.0) {
            self.errors.push(FieldError::new(
                path,
                format!("{what} must be a positive number, got {v}"),
                format!("set `{path}` to a value greater than zero"),
            ));
        }
    }

    fn non_negative(&mut self, path: &str, v: f64, what: &str) {
        if !(v.is_finite() && v >= 0.0) {
            self.errors.push(FieldError::new(
                path,
                format!("{what} must be zero or positive, got {v}"),
                format!("set `{path}` to zero or a positive value"),
            ));
        }
    }

    fn range(&mut self, path: &str, v: f64, lo: f64, hi: f64, what: &str) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.errors.push(FieldError::new(
                path,
                format!("{what} must lie in [{lo}, {hi}], got {v}"),
                format!("set `{path}` between {lo} and {hi}"),
            ));
        }
    }

    /// `v` in [`lo`, `hi`] `unit`; `why` says where the bounds come from.
    fn within(
        &mut self,
        path: &str,
        v: f64,
        (lo, hi): (f64, f64),
        unit: &str,
        what: &str,
        why: &str,
    ) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.errors.push(FieldError::new(
                path,
                format!("{what} must lie in [{lo}, {hi}] {unit}, got {v}"),
                format!("set `{path}` between {lo} and {hi} {unit}: {why}"),
            ));
        }
    }

    /// `v` in (`lo`, `hi`] `unit`: above `lo` (a positive quantity when `lo` is 0), at most
    /// `hi`; `why` says where the bounds come from.
    fn above(
        &mut self,
        path: &str,
        v: f64,
        (lo, hi): (f64, f64),
        unit: &str,
        what: &str,
        why: &str,
    ) {
        if !(v.is_finite() && v > lo && v <= hi) {
            self.errors.push(FieldError::new(
                path,
                format!("{what} must lie in ({lo}, {hi}] {unit}, got {v}"),
                format!("set `{path}` above {lo} and at most {hi} {unit}: {why}"),
            ));
        }
    }

    /// An angle [deg] within one turn either way: beyond it the reduction to a turn loses
    /// the remainder's digits (at 1e16 deg nothing is left of it).
    fn angle(&mut self, path: &str, v: f64, what: &str) {
        self.within(
            path,
            v,
            (-360.0, 360.0),
            "deg",
            what,
            "an angle within one turn either way (reduce it by whole turns)",
        );
    }

    fn fail(&mut self, path: &str, rule: String, help: String) {
        self.errors.push(FieldError::new(path, rule, help));
    }
}

/// Masses [kg] and moments of inertia [kg m^2] of the bodies: from 1e-9 (a microgram: no
/// lighter body carries a load; the tests' deliberately light planets are 1e-7 kg) up to
/// 100 t and 1e5 kg m^2, beyond the largest gearboxes (a wind turbine's ring gear is a few
/// tonnes).
const MAX_MASS: (f64, f64) = (1e-9, 1e5);
const WHY_MASS: &str = "from a microgram to beyond the bodies of any gearbox (100 t, 1e5 kg m^2)";
/// Linear stiffnesses [N/m]: up to 1e12, a hundred times a steel mesh's (1e8 to 1e10).
const MAX_STIFFNESS: f64 = 1e12;
const WHY_STIFFNESS: &str =
    "a hundred times the stiffest steel contact (meshes are 1e8 to 1e10 N/m)";
/// Voltages [V]: from 1 V up to 20 kV, beyond medium-voltage drives (6.6 to 13.8 kV).
const MAX_VOLTAGE: (f64, f64) = (1.0, 2e4);
const WHY_VOLTAGE: &str = "from 1 V to beyond medium-voltage machines and drives (up to 13.8 kV)";
/// Electrical frequencies of the machine and its supply [Hz]: from 0.1 Hz up to 2 kHz,
/// high-speed spindle motors' range.
const MAX_ELECTRIC_HZ: (f64, f64) = (0.1, 2000.0);
const WHY_ELECTRIC_HZ: &str = "from 0.1 Hz to the 2 kHz high-speed motors are fed at";
/// The PWM carrier [Hz]: up to 100 kHz, a SiC inverter's practical switching frequency
/// (IGBT inverters 2 to 20 kHz); the solver's electrical step follows the carrier.
pub const MAX_PWM_HZ: f64 = 1e5;
/// Sensor frequencies (mounted resonance, bandwidth) [Hz]: from 1 Hz up to 1 MHz, a shock
/// accelerometer's mounted resonance.
const MAX_SENSOR_HZ: (f64, f64) = (1.0, 1e6);
const WHY_SENSOR_HZ: &str = "from 1 Hz to a shock accelerometer's 1 MHz";
/// A channel's noise, offset and ADC range [its unit]: up to 1e9, beyond any transducer's
/// output in mV, A, V or N m.
const MAX_SIGNAL: f64 = 1e9;
const WHY_SIGNAL: &str = "beyond any transducer's output (1e9 mV, A, V or N m)";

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

/// Whether `name` may name a channel or a group: letters, digits and `_`, starting with a
/// letter.
fn is_identifier(name: &str) -> bool {
    name.chars()
        .next()
        .is_some_and(|ch| ch.is_ascii_alphabetic())
        && name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// The largest ADC resolution [bits].
pub const MAX_ADC_BITS: u32 = 32;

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
        k.above(
            &format!("{path}.adc_range"),
            v,
            (0.0, MAX_SIGNAL),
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

/// The acquisition groups: names and rates (that a rate divides the output rate is the
/// run's check, which knows the scenario).
fn acquisition_groups(k: &mut Checker, c: &Config) {
    for (j, g) in c.acquisition.iter().enumerate() {
        let path = format!("acquisition.{j}");
        if !is_identifier(&g.name) {
            k.fail(
                &format!("{path}.name"),
                format!(
                    "a group's name names its signal files: letters, digits and `_`, starting with a letter, got `{}`",
                    g.name
                ),
                "e.g. name = \"vibration\"".into(),
            );
        }
        if c.acquisition[..j].iter().any(|o| o.name == g.name) {
            k.fail(
                &format!("{path}.name"),
                format!("two acquisition groups are named `{}`", g.name),
                "give every group a name of its own".into(),
            );
        }
        k.within(
            &format!("{path}.rate_hz"),
            g.rate_hz,
            (1.0, 1e8),
            "Hz",
            "a group's sample rate",
            "from 1 Hz to the 100 MHz of fast digitisers",
        );
    }
}

/// The largest line count of an encoder (an interpolated sine encoder's 2^24).
pub const MAX_LINES_PER_REV: u32 = 1 << 24;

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
            k.above(
                &at,
                f,
                (0.0, MAX_SENSOR_HZ.1),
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

/// A damaged tooth's location and sizes (the limits set by the tooth's geometry, such as a
/// crack through the tooth or a spall off the flank, are the gear crate's).
fn gear_fault(k: &mut Checker, c: &Config, f: &GearFault, path: &str) {
    let at = f.location();
    let g = &c.gear;
    let (name, teeth) = match at.gear {
        FaultyGear::Sun => ("the sun", g.sun.teeth),
        FaultyGear::Planet => ("a planet", g.planet.teeth),
        FaultyGear::Ring => ("the ring", g.ring.teeth),
    };
    if at.tooth >= teeth {
        k.fail(
            &format!("{path}.tooth"),
            format!(
                "{name} has {teeth} teeth (0 to {}), got tooth {}",
                teeth.saturating_sub(1),
                at.tooth
            ),
            format!(
                "set `{path}.tooth` between 0 and {}",
                teeth.saturating_sub(1)
            ),
        );
    }
    if at.gear == FaultyGear::Planet && !(1..=c.planets.count).contains(&at.planet) {
        k.fail(
            &format!("{path}.planet"),
            format!(
                "there are {} planets (1 to {}), got planet {}",
                c.planets.count, c.planets.count, at.planet
            ),
            format!("set `{path}.planet` between 1 and {}", c.planets.count),
        );
    }
    let field = |name: &str| format!("{path}.{name}");
    match f {
        GearFault::Crack(cr) => {
            k.non_negative(&field("length_mm"), cr.length_mm, "the crack length");
            // The gear crate states the same limits in radians, for callers in SI; the
            // file's user sees them here, in the file's unit.
            k.above(
                &field("angle_deg"),
                cr.angle_deg,
                (0.0, 90.0),
                "deg",
                "the crack angle to the tooth centreline",
                "a crack runs into the tooth, from along the centreline (near 0) to across it (90); the papers use 45",
            );
            if let Some(a) = cr.angle_past_centreline_deg {
                k.within(
                    &field("angle_past_centreline_deg"),
                    a,
                    (0.0, 90.0),
                    "deg",
                    "the second segment's angle to the centreline",
                    "0 runs along the centreline, 90 across it",
                );
            }
            if let Some(w) = cr.front_width_mm {
                k.non_negative(&field("front_width_mm"), w, "the crack front's width");
            }
        }
        GearFault::Spall(sp) => {
            k.positive(
                &field("start_radius_mm"),
                sp.start_radius_mm,
                "the spall's start radius",
            );
            k.non_negative(&field("length_mm"), sp.length_mm, "the spall length");
            k.non_negative(&field("width_mm"), sp.width_mm, "the spall width");
            // Pits are tenths of a millimetre deep; a module deep is a broken tooth.
            k.within(
                &field("depth_mm"),
                sp.depth_mm,
                (0.0, g.module_mm),
                "mm",
                "the spall depth",
                "at most the module: a pit deeper than that is a broken tooth (`kind = \"missing\"`)",
            );
            if sp.gear != FaultyGear::Planet && sp.flank == Flank::Ring {
                k.fail(
                    &field("flank"),
                    format!("{name}'s teeth are loaded on one flank only, the one `flank = \"sun\"` names"),
                    format!("leave `{path}.flank` out (or set it to \"sun\"); \"ring\" is for planet teeth"),
                );
            }
        }
        GearFault::Chip(ch) => {
            k.non_negative(&field("height_mm"), ch.height_mm, "the chip height");
            if let Some(w) = ch.width_mm {
                k.non_negative(&field("width_mm"), w, "the chipped width");
            }
        }
        GearFault::Missing(_) => {}
    }
}

/// Whether two gear faults damage the same tooth surface: the same tooth (same gear, same
/// planet for planet teeth), except a spall on a planet tooth's sun flank and one on its
/// ring flank, which act on different meshes.
fn same_damage_state(a: &GearFault, b: &GearFault) -> bool {
    if a.location() != b.location() {
        return false;
    }
    !matches!(
        (a, b),
        (GearFault::Spall(x), GearFault::Spall(y))
            if x.gear == FaultyGear::Planet && x.flank != y.flank
    )
}

/// One damage state per tooth: the stiffness changes of two entries on one tooth would add
/// (a missing tooth listed twice removes it twice; a crack and a missing tooth sum), which
/// no damage does.
fn one_damage_per_tooth(k: &mut Checker, c: &Config) {
    for (i, f) in c.gear_faults.iter().enumerate() {
        if let Some(j) = c.gear_faults[..i]
            .iter()
            .position(|o| same_damage_state(o, f))
        {
            let first = &c.gear_faults[j];
            k.fail(
                &format!("gear_faults.{i}.tooth"),
                format!(
                    "the tooth {} already has a fault, the {} of `gear_faults.{j}`: a tooth has one damage state",
                    f.location(),
                    first.kind()
                ),
                format!(
                    "give one entry per tooth: describe the damage of {} in `gear_faults.{j}` alone (on a planet tooth, a spall on the sun flank and one on the ring flank may be two entries)",
                    f.location()
                ),
            );
        }
    }
}

/// A bearing defect's centre and half-width as angles [deg] about the axis it turns on:
/// on its race at the race's contact radius, or on its ball about the ball's centre (the
/// bearing model's geometry). None when a size is not a finite number (refused
/// elsewhere).
fn defect_extent(c: &Config, f: &BearingFault) -> Option<(f64, f64)> {
    let b = &c.sun_bearing;
    let contact = 0.5 * b.ball_diameter_mm * b.contact_angle_deg.to_radians().cos();
    let radius = match f.kind {
        BearingDefectKind::OuterRace => 0.5 * b.pitch_diameter_mm + contact,
        BearingDefectKind::InnerRace => 0.5 * b.pitch_diameter_mm - contact,
        BearingDefectKind::RollingElement => 0.5 * b.ball_diameter_mm,
    };
    let half = (0.5 * f.width_mm / radius).to_degrees();
    (half.is_finite() && f.angle_deg.is_finite() && radius > 0.0).then_some((f.angle_deg, half))
}

/// One entry per defect: two defects of one kind (on one ball, for rolling elements) whose
/// angular extents overlap are one pit. The bearing model lowers a ball over several
/// defects by the deepest one only, so the second entry would be partly ignored.
fn one_entry_per_defect(k: &mut Checker, c: &Config) {
    let same_surface = |a: &BearingFault, b: &BearingFault| {
        a.kind == b.kind && (a.kind != BearingDefectKind::RollingElement || a.ball == b.ball)
    };
    for (i, f) in c.bearing_faults.iter().enumerate() {
        let Some((centre, half)) = defect_extent(c, f) else {
            continue;
        };
        let overlapping = c.bearing_faults[..i].iter().position(|o| {
            same_surface(o, f)
                && defect_extent(c, o).is_some_and(|(oc, oh)| {
                    // The angular distance of the centres, within half a turn.
                    let d = ((centre - oc + 180.0).rem_euclid(360.0) - 180.0).abs();
                    d == 0.0 || d < half + oh
                })
        });
        if let Some(j) = overlapping {
            k.fail(
                &format!("bearing_faults.{i}.angle_deg"),
                format!(
                    "the defect overlaps `bearing_faults.{j}` on the same {}: two entries describe one pit",
                    match f.kind {
                        BearingDefectKind::RollingElement => format!("ball ({})", f.ball),
                        kind => kind.name().replace('-', " "),
                    }
                ),
                format!(
                    "give one entry per defect: widen `bearing_faults.{j}` to cover both, or move this one clear of it"
                ),
            );
        }
    }
}

/// A sun-bearing defect's sizes and its rolling element.
fn bearing_fault(k: &mut Checker, c: &Config, f: &BearingFault, path: &str) {
    let field = |name: &str| format!("{path}.{name}");
    if c.sun_bearing.model == BearingModel::None {
        k.fail(
            &field("kind"),
            "a bearing defect needs the rolling-element bearing, but `sun_bearing.model` is \"none\"".into(),
            "set `sun_bearing.model = \"hertz\"` or remove the `[[bearing_faults]]` entry".into(),
        );
    }
    k.angle(&field("angle_deg"), f.angle_deg, "the defect angle");
    k.non_negative(&field("width_mm"), f.width_mm, "the defect width");
    k.range(
        &field("entry_fraction"),
        f.entry_fraction,
        0.0,
        1.0,
        "the entry ramp's share of the width",
    );
    k.range(
        &field("exit_fraction"),
        f.exit_fraction,
        0.0,
        1.0,
        "the exit ramp's share of the width",
    );
    if f.entry_fraction + f.exit_fraction > 1.0 {
        k.fail(
            &field("exit_fraction"),
            format!(
                "the ramps take {} + {} of the width, more than all of it",
                f.entry_fraction, f.exit_fraction
            ),
            format!("make `{path}.entry_fraction` + `{path}.exit_fraction` at most 1"),
        );
    }
    k.within(
        &field("depth_mm"),
        f.depth_mm,
        (0.0, c.sun_bearing.ball_diameter_mm),
        "mm",
        "the defect depth",
        "at most the ball diameter (a ball sinks at most its sagitta over the width into a pit; deeper is a hole through the race)",
    );
    let balls = c.sun_bearing.balls;
    if f.kind == BearingDefectKind::RollingElement && !(1..=balls).contains(&f.ball) {
        k.fail(
            &field("ball"),
            format!(
                "the bearing has {balls} rolling elements (1 to {balls}), got ball {}",
                f.ball
            ),
            format!("set `{path}.ball` between 1 and {balls}"),
        );
    }
    if f.width_mm.is_finite() && f.width_mm >= c.sun_bearing.ball_diameter_mm && f.width_mm > 0.0 {
        k.fail(
            &field("width_mm"),
            format!(
                "a local defect must be narrower than the rolling element ({} mm), got {} mm",
                c.sun_bearing.ball_diameter_mm, f.width_mm
            ),
            format!("set `{path}.width_mm` below the ball diameter (distributed wear is not a local defect)"),
        );
    }
}

pub(crate) fn check(c: &Config) -> Vec<FieldError> {
    let mut k = Checker { errors: Vec::new() };
    let g = &c.gear;
    k.within(
        "gear.module_mm",
        g.module_mm,
        (0.1, 100.0),
        "mm",
        "the module",
        "from fine-pitch gears (0.1 mm) to the largest industrial ones (ISO 54 goes to 50 mm)",
    );
    k.range(
        "gear.pressure_angle_deg",
        g.pressure_angle_deg,
        10.0,
        35.0,
        "the pressure angle",
    );
    k.range(
        "gear.addendum_coef",
        g.addendum_coef,
        0.5,
        1.5,
        "the addendum coefficient",
    );
    k.range(
        "gear.dedendum_coef",
        g.dedendum_coef,
        0.6,
        2.0,
        "the dedendum coefficient",
    );
    if g.dedendum_coef <= g.addendum_coef {
        k.fail(
            "gear.dedendum_coef",
            format!(
                "the dedendum coefficient ({}) must exceed the addendum coefficient ({}) to leave a tip clearance",
                g.dedendum_coef, g.addendum_coef
            ),
            "use the ISO 53 basic rack: addendum 1.0, dedendum 1.25".into(),
        );
    }
    if let Some(a) = g.working_center_distance_mm {
        k.within(
            "gear.working_center_distance_mm",
            a,
            (1.0, 1e4),
            "mm",
            "the working centre distance",
            "from 1 mm to 10 m; whether the pairs reach it is the gear set's check",
        );
    }
    // Gear materials: polymers about 1-4 GPa, steels about 210 GPa, carbides 600 GPa.
    if !(g.youngs_modulus_pa.is_finite() && (1e8..=2e12).contains(&g.youngs_modulus_pa)) {
        k.fail(
            "gear.youngs_modulus_pa",
            format!(
                "Young's modulus of a gear material lies between 1e8 Pa (polymers) and 2e12 Pa, got {} Pa",
                g.youngs_modulus_pa
            ),
            "give it in pascals: steel is 2.06e11, a polymer about 3e9".into(),
        );
    }
    k.range(
        "gear.poisson_ratio",
        g.poisson_ratio,
        0.0,
        0.499,
        "Poisson's ratio",
    );
    // A quarter of the module (500 um for the 2 mm module): beyond the largest backlash
    // any gear standard recommends (about 0.1 m for coarse gears); more is a tooth
    // thinned away, not play.
    if g.module_mm.is_finite() && g.module_mm > 0.0 {
        let max = 250.0 * g.module_mm;
        k.within(
            "gear.backlash_um",
            g.backlash_um,
            (0.0, max),
            "um",
            "the backlash",
            &format!("at most a quarter of the module ({} mm)", g.module_mm),
        );
    } else {
        k.non_negative("gear.backlash_um", g.backlash_um, "the backlash");
    }
    for (name, gear, min_teeth) in [
        ("sun", &g.sun, 6),
        ("planet", &g.planet, 6),
        ("ring", &g.ring, 20),
    ] {
        let p = |f: &str| format!("gear.{name}.{f}");
        if gear.teeth < min_teeth || gear.teeth > 1000 {
            k.fail(
                &p("teeth"),
                format!(
                    "the {name} must have between {min_teeth} and 1000 teeth, got {}",
                    gear.teeth
                ),
                format!(
                    "set `{}` to a tooth count of at least {min_teeth}",
                    p("teeth")
                ),
            );
        }
        k.positive(&p("face_width_mm"), gear.face_width_mm, "the face width");
        if g.module_mm > 0.0 && gear.face_width_mm > 50.0 * g.module_mm {
            k.fail(
                &p("face_width_mm"),
                format!(
                    "a face width of {} mm is above 50 modules ({} mm): the planar model assumes the load spread evenly across it",
                    gear.face_width_mm,
                    50.0 * g.module_mm
                ),
                format!(
                    "give the face width in mm; 5 to 15 modules ({} to {} mm) is usual",
                    5.0 * g.module_mm,
                    15.0 * g.module_mm
                ),
            );
        }
        // Below a tenth of the module a tooth is a sliver that carries no load (face
        // widths are 5-15 modules in practice).
        if gear.face_width_mm > 0.0 && g.module_mm > 0.0 && gear.face_width_mm < 0.1 * g.module_mm {
            k.fail(
                &p("face_width_mm"),
                format!(
                    "a face width of {} mm is below a tenth of the module ({} mm): the tooth cannot carry load",
                    gear.face_width_mm, g.module_mm
                ),
                format!(
                    "give the face width in mm; 5 to 15 modules ({} to {} mm) is usual",
                    5.0 * g.module_mm,
                    15.0 * g.module_mm
                ),
            );
        }
        k.within(
            &p("mass_kg"),
            gear.mass_kg,
            MAX_MASS,
            "kg",
            "the mass",
            WHY_MASS,
        );
        k.within(
            &p("inertia_kg_m2"),
            gear.inertia_kg_m2,
            MAX_MASS,
            "kg m^2",
            "the moment of inertia",
            WHY_MASS,
        );
        // The bore of an external gear lies inside its reference circle, the rim of the
        // ring outside it (and within ten reference radii) when its foundation term reads
        // it. The rim left under the teeth,
        // at least a module against the root circle of the solved shifts, is the gear
        // set's check (`epicycle-gear`).
        let reference = 0.5 * g.module_mm * gear.teeth as f64;
        if reference > 0.0 && reference.is_finite() {
            if name == "ring" && !c.mesh.internal_foundation {
                // Read only by the ring's foundation term, which is off: any size.
                k.within(
                    &p("body_radius_mm"),
                    gear.body_radius_mm,
                    (1.0, 1e4),
                    "mm",
                    "the ring's outer rim radius",
                    "from 1 mm to 10 m (it is read only with `mesh.internal_foundation = true`)",
                );
            } else if name == "ring" {
                k.above(
                    &p("body_radius_mm"),
                    gear.body_radius_mm,
                    (reference, 10.0 * reference),
                    "mm",
                    "the ring's outer rim radius",
                    &format!(
                        "outside the ring's reference circle (radius {reference} mm, m z / 2) and within ten times it"
                    ),
                );
            } else {
                k.within(
                    &p("body_radius_mm"),
                    gear.body_radius_mm,
                    (0.1 * g.module_mm, reference),
                    "mm",
                    &format!("the {name}'s bore radius"),
                    &format!(
                        "from a tenth of the module to the {name}'s reference circle (radius {reference} mm, m z / 2), which leaves a rim under the teeth"
                    ),
                );
            }
        }
        if let Some(x) = gear.profile_shift {
            k.range(
                &p("profile_shift"),
                x,
                -1.5,
                2.5,
                "the profile shift coefficient",
            );
        }
    }
    if g.ring.teeth <= g.sun.teeth + g.planet.teeth {
        k.fail(
            "gear.ring.teeth",
            format!(
                "a planetary set needs more ring teeth than sun plus planet teeth ({} + {}), got {}",
                g.sun.teeth, g.planet.teeth, g.ring.teeth
            ),
            "for a coaxial set choose z_ring close to z_sun + 2 z_planet".into(),
        );
    }

    k.within(
        "carrier.mass_kg",
        c.carrier.mass_kg,
        MAX_MASS,
        "kg",
        "the carrier mass",
        WHY_MASS,
    );
    k.within(
        "carrier.inertia_kg_m2",
        c.carrier.inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the carrier moment of inertia",
        WHY_MASS,
    );

    let n = c.planets.count;
    if !(1..=16).contains(&n) {
        k.fail(
            "planets.count",
            format!("the number of planets must be between 1 and 16, got {n}"),
            "set `planets.count` to 3 for the paper's gearbox".into(),
        );
    }
    if let Some(angles) = &c.planets.angles_deg {
        if angles.len() != n as usize {
            k.fail(
                "planets.angles_deg",
                format!("{} angles are given for {n} planets", angles.len()),
                "give one angle per planet, or remove `planets.angles_deg` for equal spacing"
                    .into(),
            );
        }
        for (i, a) in angles.iter().enumerate() {
            if !(a.is_finite() && (0.0..360.0).contains(a)) {
                k.fail(
                    &format!("planets.angles_deg.{i}"),
                    format!("planet angles must lie in [0, 360) deg, got {a}"),
                    "give the angle counter-clockwise from the carrier x axis, in degrees".into(),
                );
            }
        }
        let mut sorted = angles.clone();
        sorted.sort_by(f64::total_cmp);
        if sorted.windows(2).any(|w| (w[1] - w[0]).abs() < 1e-9) {
            k.fail(
                "planets.angles_deg",
                "two planets are given the same angle".into(),
                "every planet needs its own position on the carrier".into(),
            );
        }
    }

    let m = &c.mesh;
    if m.samples_per_cycle < 64 || m.samples_per_cycle > 100_000 {
        k.fail(
            "mesh.samples_per_cycle",
            format!(
                "between 64 and 100000 samples per mesh cycle are needed, got {}",
                m.samples_per_cycle
            ),
            "720 resolves the single/double-pair transitions well".into(),
        );
    }
    if m.harmonics == 0 || 2 * m.harmonics >= m.samples_per_cycle {
        k.fail(
            "mesh.harmonics",
            format!(
                "the number of harmonics must be at least 1 and below half the samples per cycle ({}), got {}",
                m.samples_per_cycle, m.harmonics
            ),
            "the paper uses 100 harmonics".into(),
        );
    }
    k.range(
        "mesh.damping_ratio",
        m.damping_ratio,
        0.0,
        1.0,
        "the mesh damping ratio",
    );
    for (path, v) in [
        (
            "mesh.sun_planet_stiffness_n_per_m",
            m.sun_planet_stiffness_n_per_m,
        ),
        (
            "mesh.ring_planet_stiffness_n_per_m",
            m.ring_planet_stiffness_n_per_m,
        ),
    ] {
        if let Some(v) = v {
            k.within(
                path,
                v,
                (1e3, MAX_STIFFNESS),
                "N/m",
                "a constant mesh stiffness",
                "from 1e3 N/m (a rubber band) to a hundred times the stiffest steel mesh (1e8 to 1e10 N/m)",
            );
        }
    }

    let e = &c.mesh_error;
    for (path, v) in [
        ("mesh_error.sun_planet_mesh_um", e.sun_planet_mesh_um),
        ("mesh_error.ring_planet_mesh_um", e.ring_planet_mesh_um),
        ("mesh_error.planet_runout_um", e.planet_runout_um),
        ("mesh_error.sun_runout_um", e.sun_runout_um),
        ("mesh_error.ring_runout_um", e.ring_runout_um),
    ] {
        // A tenth of the module (200 um for the 2 mm module): beyond the runout and
        // profile tolerances of ISO 1328's coarsest grade for such gears.
        if g.module_mm.is_finite() && g.module_mm > 0.0 {
            k.within(
                path,
                v,
                (0.0, 100.0 * g.module_mm),
                "um",
                "an error amplitude",
                &format!(
                    "at most a tenth of the module ({} mm), beyond ISO 1328's coarsest tolerances",
                    g.module_mm
                ),
            );
        } else {
            k.non_negative(path, v, "an error amplitude");
        }
    }
    for (path, v) in [
        (
            "mesh_error.sun_planet_mesh_phase_deg",
            e.sun_planet_mesh_phase_deg,
        ),
        (
            "mesh_error.ring_planet_mesh_phase_deg",
            e.ring_planet_mesh_phase_deg,
        ),
        ("mesh_error.sun_runout_phase_deg", e.sun_runout_phase_deg),
        ("mesh_error.ring_runout_phase_deg", e.ring_runout_phase_deg),
    ] {
        k.angle(path, v, "a phase");
    }
    for (j, v) in e.planet_runout_phase_deg.iter().enumerate() {
        k.angle(
            &format!("mesh_error.planet_runout_phase_deg.{j}"),
            *v,
            "a phase",
        );
    }
    let np = e.planet_runout_phase_deg.len();
    if np != 1 && np != n as usize {
        k.fail(
            "mesh_error.planet_runout_phase_deg",
            format!("{np} phases are given for {n} planets"),
            "give one phase for all planets, or one per planet".into(),
        );
    }

    let b = &c.sun_bearing;
    if b.balls < 3 || b.balls > 64 {
        k.fail(
            "sun_bearing.balls",
            format!(
                "a rolling bearing needs 3 to 64 rolling elements, got {}",
                b.balls
            ),
            "an SKF 6205 has 9 balls".into(),
        );
    }
    k.positive(
        "sun_bearing.ball_diameter_mm",
        b.ball_diameter_mm,
        "the ball diameter",
    );
    k.within(
        "sun_bearing.pitch_diameter_mm",
        b.pitch_diameter_mm,
        (1.0, 2000.0),
        "mm",
        "the pitch diameter",
        "from a miniature bearing's 1 mm to 2 m, beyond the bearings of any gearbox's sun shaft",
    );
    if b.ball_diameter_mm >= b.pitch_diameter_mm {
        k.fail(
            "sun_bearing.ball_diameter_mm",
            format!(
                "the ball diameter ({} mm) must be smaller than the pitch diameter ({} mm)",
                b.ball_diameter_mm, b.pitch_diameter_mm
            ),
            "check the bearing's catalogue data".into(),
        );
    } else if b.ball_diameter_mm < 0.02 * b.pitch_diameter_mm {
        k.fail(
            "sun_bearing.ball_diameter_mm",
            format!(
                "a ball of {} mm is below a fiftieth of the pitch diameter ({} mm): no rolling bearing is made so (d / D_p is 0.1 to 0.3)",
                b.ball_diameter_mm, b.pitch_diameter_mm
            ),
            "check the bearing's catalogue data".into(),
        );
    } else if (3..=64).contains(&b.balls)
        && b.balls as f64 * b.ball_diameter_mm >= std::f64::consts::PI * b.pitch_diameter_mm
    {
        k.fail(
            "sun_bearing.ball_diameter_mm",
            format!(
                "{} balls of {} mm do not fit on the pitch circle of {} mm diameter",
                b.balls, b.ball_diameter_mm, b.pitch_diameter_mm
            ),
            "the balls' diameters together must be shorter than the pitch circle: check the bearing's catalogue data".into(),
        );
    }
    k.range(
        "sun_bearing.contact_angle_deg",
        b.contact_angle_deg,
        0.0,
        60.0,
        "the contact angle",
    );
    k.within(
        "sun_bearing.contact_stiffness_n_per_m1_5",
        b.contact_stiffness_n_per_m1_5,
        (1e6, 1e12),
        "N/m^1.5",
        "the Hertz constant",
        "within four decades below and two above a steel ball bearing's of this size (about 1e10)",
    );
    // A hundredth of the ball diameter (79 um for the 6205's 7.94 mm balls): beyond the
    // largest radial internal clearance group of ISO 5753-1 (C5) for such bearings.
    if b.ball_diameter_mm.is_finite() && b.ball_diameter_mm > 0.0 {
        k.within(
            "sun_bearing.clearance_um",
            b.clearance_um,
            (0.0, 10.0 * b.ball_diameter_mm),
            "um",
            "the radial clearance",
            &format!(
                "at most a hundredth of the ball diameter ({} mm), beyond ISO 5753's C5 clearances",
                b.ball_diameter_mm
            ),
        );
    } else {
        k.non_negative(
            "sun_bearing.clearance_um",
            b.clearance_um,
            "the radial clearance",
        );
    }
    k.within(
        "sun_bearing.damping_n_s_per_m",
        b.damping_n_s_per_m,
        (0.0, 1e6),
        "N s/m",
        "the bearing damping",
        "a hundred times the critical damping of a sun on its bearing (about 1e4 N s/m)",
    );

    let s = &c.supports;
    k.within(
        "supports.gravity_m_per_s2",
        s.gravity_m_per_s2,
        (0.0, 100.0),
        "m/s^2",
        "gravity",
        "0 neglects the weights, 9.81 is the Earth's; up to 10 g for a rig on a vehicle or a shaker",
    );
    for (name, sup) in [
        ("sun", &s.sun),
        ("ring", &s.ring),
        ("carrier", &s.carrier),
        ("planet", &s.planet),
    ] {
        for (field, v) in [
            ("kx_n_per_m", sup.kx_n_per_m),
            ("ky_n_per_m", sup.ky_n_per_m),
            ("ku_n_per_m", sup.ku_n_per_m),
        ] {
            k.within(
                &format!("supports.{name}.{field}"),
                v,
                (0.0, MAX_STIFFNESS),
                "N/m",
                "a support stiffness",
                WHY_STIFFNESS,
            );
        }
        k.within(
            &format!("supports.{name}.damping_ratio"),
            sup.damping_ratio,
            (0.0, 1.0),
            "",
            "a damping ratio",
            "0 undamped, 1 critically damped",
        );
    }
    for (name, sh) in [
        ("motor_sun", &c.shafts.motor_sun),
        ("carrier_load", &c.shafts.carrier_load),
    ] {
        k.within(
            &format!("shafts.{name}.stiffness_n_m_per_rad"),
            sh.stiffness_n_m_per_rad,
            (1.0, 1e9),
            "N m/rad",
            "a shaft stiffness",
            "from a soft coupling's 1 N m/rad to a hundred times a 100 mm steel shaft's 1e7 N m/rad",
        );
        k.within(
            &format!("shafts.{name}.damping_n_m_s_per_rad"),
            sh.damping_n_m_s_per_rad,
            (0.0, 1e6),
            "N m s/rad",
            "a shaft damping",
            "far beyond any coupling's (the defaults are 2 and 10)",
        );
    }
    k.within(
        "load.inertia_kg_m2",
        c.load.inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the load inertia",
        WHY_MASS,
    );

    let mo = &c.motor;
    k.within(
        "motor.rated_power_kw",
        mo.rated_power_kw,
        (0.01, 1e5),
        "kW",
        "the rated power",
        "from 10 W to 100 MW, beyond the largest induction machines",
    );
    k.within(
        "motor.rated_voltage_v",
        mo.rated_voltage_v,
        MAX_VOLTAGE,
        "V",
        "the rated voltage",
        WHY_VOLTAGE,
    );
    k.within(
        "motor.rated_frequency_hz",
        mo.rated_frequency_hz,
        MAX_ELECTRIC_HZ,
        "Hz",
        "the rated frequency",
        WHY_ELECTRIC_HZ,
    );
    if mo.pole_pairs == 0 || mo.pole_pairs > 32 {
        k.fail(
            "motor.pole_pairs",
            format!(
                "the number of pole pairs must be between 1 and 32, got {}",
                mo.pole_pairs
            ),
            "a four-pole motor has 2 pole pairs".into(),
        );
    }
    for (path, v, what) in [
        (
            "motor.stator_resistance_ohm",
            mo.stator_resistance_ohm,
            "the stator resistance",
        ),
        (
            "motor.rotor_resistance_ohm",
            mo.rotor_resistance_ohm,
            "the rotor resistance",
        ),
    ] {
        k.within(
            path,
            v,
            (1e-4, 1000.0),
            "ohm",
            what,
            "from the 0.1 mohm of MW machines to beyond the tens of ohms of fractional-kW motors",
        );
    }
    for (path, v, what) in [
        (
            "motor.stator_leakage_mh",
            mo.stator_leakage_mh,
            "the stator leakage inductance",
        ),
        (
            "motor.rotor_leakage_mh",
            mo.rotor_leakage_mh,
            "the rotor leakage inductance",
        ),
        (
            "motor.mutual_inductance_mh",
            mo.mutual_inductance_mh,
            "the mutual inductance",
        ),
    ] {
        k.within(
            path,
            v,
            (1e-3, 1e4),
            "mH",
            what,
            "from 1 uH to 10 H, beyond the magnetising inductance of small motors (a few H)",
        );
    }
    k.within(
        "motor.rotor_inertia_kg_m2",
        mo.rotor_inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the rotor inertia",
        WHY_MASS,
    );
    k.within(
        "motor.viscous_friction_n_m_s",
        mo.viscous_friction_n_m_s,
        (0.0, 100.0),
        "N m s/rad",
        "the friction coefficient",
        "bearing friction is a small fraction of the rated torque (the default is 0.005)",
    );

    let d = &c.drive;
    k.within(
        "drive.dc_link_v",
        d.dc_link_v,
        MAX_VOLTAGE,
        "V",
        "the DC-link voltage",
        WHY_VOLTAGE,
    );
    k.above(
        "drive.pwm_frequency_hz",
        d.pwm_frequency_hz,
        (0.0, MAX_PWM_HZ),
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
    for (i, f) in c.gear_faults.iter().enumerate() {
        gear_fault(&mut k, c, f, &format!("gear_faults.{i}"));
    }
    one_damage_per_tooth(&mut k, c);
    for (i, f) in c.bearing_faults.iter().enumerate() {
        bearing_fault(&mut k, c, f, &format!("bearing_faults.{i}"));
    }
    one_entry_per_defect(&mut k, c);
    for (i, s) in c.sensors.iter().enumerate() {
        sensor(&mut k, c, s, &format!("sensors.{i}"));
        if c.sensors[..i].iter().any(|o| o.name == s.name) {
            k.fail(
                &format!("sensors.{i}.name"),
                format!("two sensors are named `{}`", s.name),
                "give every sensor a name of its own: it names its channel".into(),
            );
        }
    }
    acquisition_groups(&mut k, c);
    k.within(
        "drive.vf.ramp_hz_per_s",
        d.vf.ramp_hz_per_s,
        (0.01, 1e9),
        "Hz/s",
        "the frequency ramp",
        "from 0.01 Hz/s to a step (1e9 Hz/s: 50 Hz in 50 ns)",
    );
    k.errors
}
