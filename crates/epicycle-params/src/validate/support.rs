//! The carrier (`[carrier]`), the sun bearing (`[sun_bearing]`), the supports
//! (`[supports]`), the shafts (`[shafts]`) and the load (`[load]`).

use super::{Checker, MAX_MASS, MAX_STIFFNESS, WHY_MASS, WHY_STIFFNESS};
use crate::Config;

/// The carrier's mass and moment of inertia.
pub(super) fn carrier(k: &mut Checker, c: &Config) {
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
}

/// The sun bearing's geometry, contact, clearance and damping.
pub(super) fn sun_bearing(k: &mut Checker, c: &Config) {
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
    k.within(
        "sun_bearing.contact_angle_deg",
        b.contact_angle_deg,
        (0.0, 60.0),
        "",
        "the contact angle",
        "",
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
}

/// Gravity and the bodies' support stiffnesses and damping.
pub(super) fn supports(k: &mut Checker, c: &Config) {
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
}

/// The two shafts' stiffness and damping.
pub(super) fn shafts(k: &mut Checker, c: &Config) {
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
}

/// The load's inertia.
pub(super) fn load(k: &mut Checker, c: &Config) {
    k.within(
        "load.inertia_kg_m2",
        c.load.inertia_kg_m2,
        MAX_MASS,
        "kg m^2",
        "the load inertia",
        WHY_MASS,
    );
}
