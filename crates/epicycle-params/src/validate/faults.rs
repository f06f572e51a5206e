//! The gear faults (`[[gear_faults]]`) and the sun-bearing faults (`[[bearing_faults]]`).

use super::{Checker, above};
use crate::{BearingDefectKind, BearingFault, BearingModel, Config, FaultyGear, Flank, GearFault};

/// Every gear fault, then one damage state per tooth.
pub(super) fn gear_faults(k: &mut Checker, c: &Config) {
    for (i, f) in c.gear_faults.iter().enumerate() {
        gear_fault(k, c, f, &format!("gear_faults.{i}"));
    }
    one_damage_per_tooth(k, c);
}

/// Every bearing fault, then one entry per defect.
pub(super) fn bearing_faults(k: &mut Checker, c: &Config) {
    for (i, f) in c.bearing_faults.iter().enumerate() {
        bearing_fault(k, c, f, &format!("bearing_faults.{i}"));
    }
    one_entry_per_defect(k, c);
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
            k.within(
                &field("angle_deg"),
                cr.angle_deg,
                above(0.0, 90.0),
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
    k.within(
        &field("entry_fraction"),
        f.entry_fraction,
        (0.0, 1.0),
        "",
        "the entry ramp's share of the width",
        "",
    );
    k.within(
        &field("exit_fraction"),
        f.exit_fraction,
        (0.0, 1.0),
        "",
        "the exit ramp's share of the width",
        "",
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
