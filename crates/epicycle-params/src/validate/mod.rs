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
//!
//! One module per table of the file, in the order [`check`] runs them: `gear` (the gear
//! set, the planets, the meshes and their errors), `support` (the carrier, the sun
//! bearing, the supports, shafts and load), `motor`, `drive`, `faults` (the gear and
//! bearing faults), `sensors` and `acquisition`.

mod acquisition;
mod drive;
mod faults;
mod gear;
mod motor;
mod sensors;
mod support;

use crate::{Config, FieldError};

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

    /// `v` within `bounds` (`(lo, hi)`, closed, or [`above`]) in `unit`; `why` says where
    /// the bounds come from. A range with neither a unit nor a reason (`""` and `""`: a
    /// coefficient's usual range) states the bounds alone.
    fn within(
        &mut self,
        path: &str,
        v: f64,
        bounds: impl Into<Bounds>,
        unit: &str,
        what: &str,
        why: &str,
    ) {
        let Bounds { lo, hi, open_below } = bounds.into();
        let above_lo = if open_below { v > lo } else { v >= lo };
        if !(v.is_finite() && above_lo && v <= hi) {
            let (unit, why) = match (unit, why) {
                ("", "") => (String::new(), String::new()),
                (unit, why) => (format!(" {unit}"), format!(" {unit}: {why}")),
            };
            let (range, set) = match open_below {
                true => (
                    format!("({lo}, {hi}]"),
                    format!("above {lo} and at most {hi}"),
                ),
                false => (format!("[{lo}, {hi}]"), format!("between {lo} and {hi}")),
            };
            self.errors.push(FieldError::new(
                path,
                format!("{what} must lie in {range}{unit}, got {v}"),
                format!("set `{path}` {set}{why}"),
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

/// The bounds of a range: [lo, hi], or (lo, hi] when open below.
#[derive(Clone, Copy)]
struct Bounds {
    lo: f64,
    hi: f64,
    open_below: bool,
}

impl From<(f64, f64)> for Bounds {
    fn from((lo, hi): (f64, f64)) -> Self {
        Bounds {
            lo,
            hi,
            open_below: false,
        }
    }
}

/// (`lo`, `hi`]: above `lo` (a positive quantity when `lo` is 0), at most `hi`.
fn above(lo: f64, hi: f64) -> Bounds {
    Bounds {
        lo,
        hi,
        open_below: true,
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

/// Every rule of `c`, table by table; the errors come in this order.
pub(crate) fn check(c: &Config) -> Vec<FieldError> {
    let mut k = Checker { errors: Vec::new() };
    gear::gear(&mut k, c);
    support::carrier(&mut k, c);
    gear::planets(&mut k, c);
    gear::mesh(&mut k, c);
    gear::mesh_error(&mut k, c);
    support::sun_bearing(&mut k, c);
    support::supports(&mut k, c);
    support::shafts(&mut k, c);
    support::load(&mut k, c);
    motor::motor(&mut k, c);
    drive::drive(&mut k, c);
    faults::gear_faults(&mut k, c);
    faults::bearing_faults(&mut k, c);
    sensors::sensors(&mut k, c);
    acquisition::groups(&mut k, c);
    // The frequency ramp is the drive's, listed after the sensors and groups.
    drive::vf_ramp(&mut k, c);
    k.errors
}
