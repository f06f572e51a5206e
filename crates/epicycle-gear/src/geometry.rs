//! Involute spur gear geometry (ISO 21771 / DIN 3960) and the planetary set's checks.
//!
//! Conventions. Lengths in metres, angles in radians. The internal ring uses the DIN 3960
//! convention written with a positive tooth count: its profile shift x is positive when
//! the profile is moved towards the gear axis, which thickens the ring tooth at the
//! reference circle, s = m (pi/2 + 2 x tan alpha), puts the tip at r - m (h_a* + x) and
//! the root at r + m (h_f* - x). With it the sum-of-shifts relation of an internal pair
//! is (z_r - z_p)(inv alpha - inv alpha_w) = 2 tan alpha (x_p + x_r).
//!
//! Tip radii are shortened where needed so that every mesh keeps the basic rack's bottom
//! clearance c = (h_f* - h_a*) m (DIN 3960 "Kopfkürzung").

use crate::GearError;
use crate::involute::{inv, inv_inverse};
use epicycle_analysis::GearTeeth;
use epicycle_params::{FieldError, GearSet, Planets};
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// External (teeth outward) or internal (teeth inward, a ring).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Kind {
    /// Teeth on the outside (sun, planet).
    External,
    /// Teeth on the inside (ring).
    Internal,
}

/// The basic rack shared by all gears of the set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToothSystem {
    /// Module m [m].
    pub module: f64,
    /// Reference pressure angle alpha [rad].
    pub pressure_angle: f64,
    /// Addendum coefficient h_a* [-].
    pub addendum: f64,
    /// Dedendum coefficient h_f* [-].
    pub dedendum: f64,
}

impl ToothSystem {
    /// Bottom clearance c = (h_f* - h_a*) m [m].
    pub fn clearance(&self) -> f64 {
        (self.dedendum - self.addendum) * self.module
    }

    /// Base pitch p_b = pi m cos alpha [m], common to every gear of the set.
    pub fn base_pitch(&self) -> f64 {
        PI * self.module * self.pressure_angle.cos()
    }
}

/// One involute spur gear.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GearGeometry {
    /// External or internal.
    pub kind: Kind,
    /// Number of teeth z.
    pub teeth: u32,
    /// Profile shift coefficient x [-].
    pub shift: f64,
    /// Face width b [m].
    pub face_width: f64,
    /// Reference radius r = m z / 2 [m].
    pub reference_radius: f64,
    /// Base radius r_b = r cos alpha [m].
    pub base_radius: f64,
    /// Tip radius r_a [m] (for the ring the inner, smaller radius).
    pub tip_radius: f64,
    /// Root radius r_f [m] (for the ring the outer, larger radius).
    pub root_radius: f64,
    /// Tooth thickness on the reference circle (arc) s [m].
    pub reference_thickness: f64,
    /// Bore radius (external) or rim radius (internal) [m], for the foundation term.
    pub body_radius: f64,
    /// Pressure angle of the basic rack alpha [rad].
    pub pressure_angle: f64,
}

impl GearGeometry {
    fn new(
        kind: Kind,
        teeth: u32,
        shift: f64,
        face_width: f64,
        body_radius: f64,
        ts: &ToothSystem,
    ) -> Self {
        let m = ts.module;
        let r = m * teeth as f64 / 2.0;
        let (tip, root) = match kind {
            Kind::External => (r + m * (ts.addendum + shift), r - m * (ts.dedendum - shift)),
            Kind::Internal => (r - m * (ts.addendum + shift), r + m * (ts.dedendum - shift)),
        };
        Self {
            kind,
            teeth,
            shift,
            face_width,
            reference_radius: r,
            base_radius: r * ts.pressure_angle.cos(),
            tip_radius: tip,
            root_radius: root,
            reference_thickness: m * (FRAC_PI_2 + 2.0 * shift * ts.pressure_angle.tan()),
            body_radius,
            pressure_angle: ts.pressure_angle,
        }
    }

    /// A gear of the parameter file (mm converted to m) with profile shift `shift`.
    fn of(kind: Kind, p: &epicycle_params::Gear, shift: f64, ts: &ToothSystem) -> Self {
        Self::new(
            kind,
            p.teeth,
            shift,
            p.face_width_mm * 1e-3,
            p.body_radius_mm * 1e-3,
            ts,
        )
    }

    /// Half of the angular tooth thickness at radius `radius` (on the involute) [rad].
    ///
    /// External teeth narrow outwards: psi = s/(2r) + inv alpha - inv alpha_y.
    /// Internal (ring) teeth widen outwards: psi = s/(2r) - inv alpha + inv alpha_y.
    pub fn half_angle(&self, radius: f64) -> f64 {
        self.half_angle_after(self.half_angle_offset(), radius)
    }

    /// The part of [`Self::half_angle`] that does not depend on the radius,
    /// s/(2r) + inv alpha (external) or s/(2r) - inv alpha (internal) [rad].
    pub fn half_angle_offset(&self) -> f64 {
        let s0 = self.reference_thickness / (2.0 * self.reference_radius);
        match self.kind {
            Kind::External => s0 + inv(self.pressure_angle),
            Kind::Internal => s0 - inv(self.pressure_angle),
        }
    }

    /// [`Self::half_angle`] from its radius-free part `offset` (of
    /// [`Self::half_angle_offset`]), for loops over many radii: the same bits, one tangent
    /// fewer per radius.
    #[inline]
    pub fn half_angle_after(&self, offset: f64, radius: f64) -> f64 {
        let ay = (self.base_radius / radius).clamp(-1.0, 1.0).acos();
        match self.kind {
            Kind::External => offset - inv(ay),
            Kind::Internal => offset + inv(ay),
        }
    }

    /// Half angular tooth thickness at the base circle (external gears) [rad].
    pub fn base_half_angle(&self) -> f64 {
        self.half_angle(self.base_radius)
    }

    /// Chordal... rather arc tooth thickness at the tip circle [m].
    pub fn tip_thickness(&self) -> f64 {
        2.0 * self.tip_radius * self.half_angle(self.tip_radius)
    }

    /// Roll distance (length of the generating line from the base circle) at a radius [m].
    pub fn roll_at(&self, radius: f64) -> f64 {
        (radius * radius - self.base_radius * self.base_radius)
            .max(0.0)
            .sqrt()
    }

    /// Radius at a roll distance [m].
    pub fn radius_at_roll(&self, roll: f64) -> f64 {
        (self.base_radius * self.base_radius + roll * roll).sqrt()
    }

    /// Lowest radius on which the involute flank can carry contact: the base circle, or
    /// the root circle where it lies above the base circle [m].
    pub fn form_radius(&self) -> f64 {
        match self.kind {
            Kind::External => self.base_radius.max(self.root_radius),
            Kind::Internal => self.base_radius,
        }
    }
}

/// External (sun-planet) or internal (ring-planet) pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum PairKind {
    /// Two external gears.
    External,
    /// An external pinion in an internal gear.
    Internal,
}

/// A meshing pair. Gear 1 is the driver in the carrier frame when the sun drives: the sun
/// of the sun-planet pair, the planet of the ring-planet pair; gear 2 is the other.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshPair {
    /// External or internal pair.
    pub kind: PairKind,
    /// Working centre distance a_w [m].
    pub center_distance: f64,
    /// Working (operating) pressure angle alpha_w [rad].
    pub working_pressure_angle: f64,
    /// Base pitch p_b [m].
    pub base_pitch: f64,
    /// Effective face width, the narrower of the two gears [m].
    pub face_width: f64,
    /// Roll distance on gear 1 where contact starts (gear 2's tip, or the ring's tip) [m].
    pub roll_start: f64,
    /// Roll distance on gear 1 where contact ends (gear 1's tip) [m].
    pub roll_end: f64,
}

impl MeshPair {
    /// Length of the path of contact g_alpha [m].
    pub fn path_length(&self) -> f64 {
        self.roll_end - self.roll_start
    }

    /// Transverse contact ratio epsilon_alpha = g_alpha / p_b.
    pub fn contact_ratio(&self) -> f64 {
        self.path_length() / self.base_pitch
    }

    /// Distance between the two base-circle tangency points, a_w sin alpha_w [m].
    pub fn tangent_length(&self) -> f64 {
        self.center_distance * self.working_pressure_angle.sin()
    }

    /// Roll distance on gear 2 for a roll distance on gear 1 [m].
    pub fn roll2(&self, roll1: f64) -> f64 {
        match self.kind {
            PairKind::External => self.tangent_length() - roll1,
            PairKind::Internal => roll1 + self.tangent_length(),
        }
    }

    fn new(
        kind: PairKind,
        g1: &GearGeometry,
        g2: &GearGeometry,
        a: f64,
        alpha_w: f64,
        pb: f64,
    ) -> Self {
        let tl = a * alpha_w.sin();
        let roll_start = match kind {
            PairKind::External => tl - g2.roll_at(g2.tip_radius),
            PairKind::Internal => g2.roll_at(g2.tip_radius) - tl,
        };
        Self {
            kind,
            center_distance: a,
            working_pressure_angle: alpha_w,
            base_pitch: pb,
            face_width: g1.face_width.min(g2.face_width),
            roll_start,
            roll_end: g1.roll_at(g1.tip_radius),
        }
    }
}

/// The gear set of a simple planetary stage (sun, N identical planets, ring) after all
/// geometric checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanetarySet {
    /// The basic rack.
    pub tooth_system: ToothSystem,
    /// Sun gear.
    pub sun: GearGeometry,
    /// One planet.
    pub planet: GearGeometry,
    /// Ring gear.
    pub ring: GearGeometry,
    /// Sun (gear 1) - planet (gear 2) pair.
    pub sun_planet: MeshPair,
    /// Planet (gear 1) - ring (gear 2) pair.
    pub ring_planet: MeshPair,
    /// Working centre distance of both pairs = carrier radius [m].
    pub center_distance: f64,
    /// Planet positions psi_n in the carrier frame [rad], counter-clockwise.
    pub planet_angles: Vec<f64>,
    /// Young's modulus [Pa].
    pub youngs_modulus: f64,
    /// Poisson's ratio [-].
    pub poisson_ratio: f64,
    /// Normal backlash of each mesh [m].
    pub backlash: f64,
}

/// Sum of the profile shifts of a pair that gives the working pressure angle `alpha_w`.
fn shift_sum(kind: PairKind, z1: f64, z2: f64, alpha: f64, alpha_w: f64) -> f64 {
    match kind {
        PairKind::External => (inv(alpha_w) - inv(alpha)) * (z1 + z2) / (2.0 * alpha.tan()),
        PairKind::Internal => (z2 - z1) * (inv(alpha) - inv(alpha_w)) / (2.0 * alpha.tan()),
    }
}

/// Working pressure angle and centre distance from a pair's shifts; None if impossible.
fn working_from_shifts(
    kind: PairKind,
    z1: f64,
    z2: f64,
    x_sum: f64,
    ts: &ToothSystem,
) -> Option<(f64, f64)> {
    let alpha = ts.pressure_angle;
    let (inv_w, a0) = match kind {
        PairKind::External => (
            inv(alpha) + 2.0 * alpha.tan() * x_sum / (z1 + z2),
            ts.module * (z1 + z2) / 2.0,
        ),
        PairKind::Internal => (
            inv(alpha) - 2.0 * alpha.tan() * x_sum / (z2 - z1),
            ts.module * (z2 - z1) / 2.0,
        ),
    };
    let aw = inv_inverse(inv_w)?;
    Some((aw, a0 * alpha.cos() / aw.cos()))
}

/// Working pressure angle of a pair at centre distance `a`; None if `a` is unreachable.
fn working_angle(a0: f64, alpha: f64, a: f64) -> Option<f64> {
    let c = a0 * alpha.cos() / a;
    (c > 0.0 && c < 1.0).then(|| c.acos())
}

fn err(path: &str, rule: String, help: String) -> GearError {
    GearError::Invalid(FieldError::new(path, rule, help))
}

impl PlanetarySet {
    /// Build the set from the parameters, solving the missing profile shifts and refusing
    /// a set that is not coaxial, does not assemble, has colliding planets, undercut or
    /// interfering teeth, pointed tips or a contact ratio below one.
    pub fn from_params(g: &GearSet, planets: &Planets) -> Result<Self, GearError> {
        let ts = ToothSystem {
            module: g.module_mm * 1e-3,
            pressure_angle: g.pressure_angle_deg.to_radians(),
            addendum: g.addendum_coef,
            dedendum: g.dedendum_coef,
        };
        let alpha = ts.pressure_angle;
        let (zs, zp, zr) = (
            g.sun.teeth as f64,
            g.planet.teeth as f64,
            g.ring.teeth as f64,
        );
        let m = ts.module;
        let a0_sp = m * (zs + zp) / 2.0;
        let a0_rp = m * (zr - zp) / 2.0;

        let (xs, xp, xr, aw) = match g.working_center_distance_mm {
            Some(a_mm) => {
                let a = a_mm * 1e-3;
                let aw_sp = working_angle(a0_sp, alpha, a).ok_or_else(|| {
                    err(
                        "gear.working_center_distance_mm",
                        format!(
                            "a centre distance of {a_mm} mm is too small for the sun-planet pair (standard {:.3} mm)",
                            a0_sp * 1e3
                        ),
                        "choose a centre distance close to m (z_s + z_p) / 2".into(),
                    )
                })?;
                let aw_rp = working_angle(a0_rp, alpha, a).ok_or_else(|| {
                    err(
                        "gear.working_center_distance_mm",
                        format!(
                            "a centre distance of {a_mm} mm is too small for the ring-planet pair (standard {:.3} mm)",
                            a0_rp * 1e3
                        ),
                        "choose a centre distance close to m (z_r - z_p) / 2".into(),
                    )
                })?;
                let sum_sp = shift_sum(PairKind::External, zs, zp, alpha, aw_sp);
                let sum_rp = shift_sum(PairKind::Internal, zp, zr, alpha, aw_rp);
                let xp = match (
                    g.planet.profile_shift,
                    g.sun.profile_shift,
                    g.ring.profile_shift,
                ) {
                    (Some(xp), _, _) => xp,
                    (None, Some(xs), _) => sum_sp - xs,
                    (None, None, Some(xr)) => sum_rp - xr,
                    (None, None, None) => {
                        return Err(err(
                            "gear.planet.profile_shift",
                            "with only a centre distance the three profile shifts are not determined".into(),
                            "give the planet's profile shift (the paper's set uses 0.5)".into(),
                        ));
                    }
                };
                let xs = sum_sp - xp;
                let xr = sum_rp - xp;
                for (path, given, solved) in [
                    ("gear.sun.profile_shift", g.sun.profile_shift, xs),
                    ("gear.ring.profile_shift", g.ring.profile_shift, xr),
                ] {
                    if let Some(x) = given {
                        if (x - solved).abs() > 1e-4 {
                            return Err(err(
                                path,
                                format!(
                                    "the set is not coaxial: with a centre distance of {a_mm} mm and a planet shift of {xp} this shift must be {solved:.5}, got {x}"
                                ),
                                format!(
                                    "remove `{path}` to have it solved, or set it to {solved:.5}"
                                ),
                            ));
                        }
                    }
                }
                (xs, xp, xr, a)
            }
            None => {
                let (Some(xs), Some(xp), Some(xr)) = (
                    g.sun.profile_shift,
                    g.planet.profile_shift,
                    g.ring.profile_shift,
                ) else {
                    return Err(err(
                        "gear.working_center_distance_mm",
                        "without a working centre distance every profile shift must be given".into(),
                        "give `gear.working_center_distance_mm` (the paper's set: 53 mm) or all three shifts".into(),
                    ));
                };
                let (_, a_sp) = working_from_shifts(PairKind::External, zs, zp, xs + xp, &ts)
                    .ok_or_else(|| {
                        err(
                            "gear.sun.profile_shift",
                            "the sun-planet shifts give no working pressure angle".into(),
                            "reduce the shifts".into(),
                        )
                    })?;
                let (_, a_rp) = working_from_shifts(PairKind::Internal, zp, zr, xp + xr, &ts)
                    .ok_or_else(|| {
                        err(
                            "gear.ring.profile_shift",
                            "the ring-planet shifts give no working pressure angle".into(),
                            "reduce the shifts".into(),
                        )
                    })?;
                if (a_sp - a_rp).abs() > 1e-7 {
                    let aw_rp = working_angle(a0_rp, alpha, a_sp);
                    let fix = aw_rp
                        .map(|w| {
                            format!(
                                "with these sun and planet shifts the ring shift must be {:.5}",
                                shift_sum(PairKind::Internal, zp, zr, alpha, w) - xp
                            )
                        })
                        .unwrap_or_else(|| "change the shifts".into());
                    return Err(err(
                        "gear.ring.profile_shift",
                        format!(
                            "the set is not coaxial: the sun-planet centre distance is {:.4} mm but the ring-planet one is {:.4} mm",
                            a_sp * 1e3,
                            a_rp * 1e3
                        ),
                        format!(
                            "{fix}, or give `gear.working_center_distance_mm` and let the shifts be solved"
                        ),
                    ));
                }
                (xs, xp, xr, a_sp)
            }
        };

        let mut sun = GearGeometry::of(Kind::External, &g.sun, xs, &ts);
        let mut planet = GearGeometry::of(Kind::External, &g.planet, xp, &ts);
        let mut ring = GearGeometry::of(Kind::Internal, &g.ring, xr, &ts);

        // Tip shortening: keep the bottom clearance in both meshes.
        let c = ts.clearance();
        sun.tip_radius = sun.tip_radius.min(aw - planet.root_radius - c);
        planet.tip_radius = planet
            .tip_radius
            .min(aw - sun.root_radius - c)
            .min(ring.root_radius - aw - c);
        ring.tip_radius = ring.tip_radius.max(aw + planet.root_radius + c);

        let aw_sp = working_angle(a0_sp, alpha, aw).expect("checked above");
        let aw_rp = working_angle(a0_rp, alpha, aw).expect("checked above");
        let pb = ts.base_pitch();
        let sun_planet = MeshPair::new(PairKind::External, &sun, &planet, aw, aw_sp, pb);
        let ring_planet = MeshPair::new(PairKind::Internal, &planet, &ring, aw, aw_rp, pb);

        let n = planets.count as usize;
        let planet_angles: Vec<f64> = match &planets.angles_deg {
            Some(a) => a.iter().map(|d| d.to_radians()).collect(),
            None => (0..n).map(|i| TAU * i as f64 / n as f64).collect(),
        };

        let set = Self {
            tooth_system: ts,
            sun,
            planet,
            ring,
            sun_planet,
            ring_planet,
            center_distance: aw,
            planet_angles,
            youngs_modulus: g.youngs_modulus_pa,
            poisson_ratio: g.poisson_ratio,
            backlash: g.backlash_um * 1e-6,
        };
        set.check_teeth()?;
        set.check_rims()?;
        set.check_meshes()?;
        set.check_assembly(planets)?;
        set.check_neighbours(planets)?;
        Ok(set)
    }

    /// Undercut of the rack-generated external gears and pointed tips.
    fn check_teeth(&self) -> Result<(), GearError> {
        let ts = &self.tooth_system;
        let sin2 = ts.pressure_angle.sin().powi(2);
        for (name, g) in [("sun", &self.sun), ("planet", &self.planet)] {
            let x_min = ts.addendum - g.teeth as f64 * sin2 / 2.0;
            if g.shift < x_min - 1e-9 {
                return Err(err(
                    &format!("gear.{name}.profile_shift"),
                    format!(
                        "the {name} ({} teeth, x = {:.4}) is undercut by the generating rack: x must be at least {x_min:.4}",
                        g.teeth, g.shift
                    ),
                    format!(
                        "raise the {name}'s profile shift to {x_min:.3} or more (for a solved shift: change the centre distance or the planet shift)"
                    ),
                ));
            }
        }
        for (name, g) in [
            ("sun", &self.sun),
            ("planet", &self.planet),
            ("ring", &self.ring),
        ] {
            let sa = g.tip_thickness();
            if sa < 0.2 * ts.module {
                return Err(err(
                    &format!("gear.{name}.profile_shift"),
                    format!(
                        "the {name}'s teeth are pointed: the tip thickness is {:.3} mm, below 0.2 m = {:.3} mm",
                        sa * 1e3,
                        0.2 * ts.module * 1e3
                    ),
                    format!("reduce the {name}'s profile shift (or the centre distance)"),
                ));
            }
        }
        if self.ring.tip_radius <= self.ring.base_radius {
            return Err(err(
                "gear.ring.profile_shift",
                format!(
                    "the ring's tip circle ({:.3} mm) lies inside its base circle ({:.3} mm): its tips have no involute",
                    self.ring.tip_radius * 1e3,
                    self.ring.base_radius * 1e3
                ),
                "reduce the ring's profile shift or use more ring teeth".into(),
            ));
        }
        Ok(())
    }

    /// The rim under the teeth of the sun and the planets: their bores at least a module
    /// inside the root circle. ISO 6336-3's rim thickness factor covers rims down to half
    /// the tooth height (1.125 m for the basic rack); a thinner rim, or a bore beyond the
    /// root circle, leaves no body for the fillet foundation the stiffness stands on.
    fn check_rims(&self) -> Result<(), GearError> {
        let m = self.tooth_system.module;
        for (name, g) in [("sun", &self.sun), ("planet", &self.planet)] {
            let max = g.root_radius - m;
            if g.body_radius > max {
                return Err(err(
                    &format!("gear.{name}.body_radius_mm"),
                    format!(
                        "the {name}'s bore radius ({:.3} mm) leaves a rim of {:.3} mm under its root circle ({:.3} mm): less than a module ({:.3} mm)",
                        g.body_radius * 1e3,
                        (g.root_radius - g.body_radius) * 1e3,
                        g.root_radius * 1e3,
                        m * 1e3
                    ),
                    format!(
                        "give a bore radius of at most {:.3} mm (root radius less one module)",
                        max * 1e3
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Tip interference (contact below the form circle) and contact ratio of each pair.
    fn check_meshes(&self) -> Result<(), GearError> {
        for (name, pair, g1, g2) in [
            ("sun-planet", &self.sun_planet, &self.sun, &self.planet),
            ("ring-planet", &self.ring_planet, &self.planet, &self.ring),
        ] {
            let form1 = g1.roll_at(g1.form_radius());
            if pair.roll_start < form1 - 1e-12 {
                return Err(err(
                    "gear.working_center_distance_mm",
                    format!(
                        "tip interference in the {name} pair: the mate's tip reaches {:.3} mm of roll below the involute of the driving gear",
                        (form1 - pair.roll_start) * 1e3
                    ),
                    "increase the profile shift of the smaller gear, or shorten the mate's tip"
                        .into(),
                ));
            }
            if pair.kind == PairKind::External {
                let form2 = g2.roll_at(g2.form_radius());
                let roll2_end = pair.roll2(pair.roll_end);
                if roll2_end < form2 - 1e-12 {
                    return Err(err(
                        "gear.working_center_distance_mm",
                        format!(
                            "tip interference in the {name} pair: the driver's tip reaches below the involute of the driven gear"
                        ),
                        "increase the profile shift of the driven gear".into(),
                    ));
                }
            }
            let eps = pair.contact_ratio();
            if eps < 1.0 {
                return Err(err(
                    "gear.working_center_distance_mm",
                    format!(
                        "the {name} contact ratio is {eps:.3}: below 1 the mesh does not transmit continuously"
                    ),
                    "reduce the profile shifts (larger tips, smaller working pressure angle)"
                        .into(),
                ));
            }
        }
        Ok(())
    }

    /// Equal spacing needs (z_s + z_r) / N integer; given angles need z_s psi + z_r psi = 2 pi k.
    fn check_assembly(&self, planets: &Planets) -> Result<(), GearError> {
        let zsum = self.sun.teeth + self.ring.teeth;
        let n = planets.count;
        match &planets.angles_deg {
            None => {
                if zsum % n != 0 {
                    let divisors: Vec<String> = (2..=16)
                        .filter(|d| zsum % d == 0)
                        .map(|d| d.to_string())
                        .collect();
                    return Err(err(
                        "planets.count",
                        format!(
                            "{n} equally spaced planets do not assemble: (z_s + z_r) / N = {zsum} / {n} is not an integer"
                        ),
                        format!(
                            "use a planet count that divides {zsum} ({}), or give `planets.angles_deg` as multiples of 360/{zsum} deg",
                            if divisors.is_empty() {
                                "none up to 16".to_string()
                            } else {
                                divisors.join(", ")
                            }
                        ),
                    ));
                }
            }
            Some(angles) => {
                let step = 360.0 / zsum as f64;
                for (i, a) in angles.iter().enumerate() {
                    let rel = a - angles[0];
                    let k = rel / step;
                    if (k - k.round()).abs() > 1e-6 {
                        let nearest = angles[0] + k.round() * step;
                        return Err(err(
                            &format!("planets.angles_deg.{i}"),
                            format!(
                                "a planet at {a} deg does not assemble: its angle from the first planet must be a multiple of 360/(z_s + z_r) = {step:.4} deg"
                            ),
                            format!("the nearest angle that assembles is {nearest:.4} deg"),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Neighbouring planets must not touch: centre spacing above the tip diameter.
    fn check_neighbours(&self, planets: &Planets) -> Result<(), GearError> {
        let mut angles = self.planet_angles.clone();
        angles.sort_by(f64::total_cmp);
        let n = angles.len();
        if n < 2 {
            return Ok(());
        }
        let tip_d = 2.0 * self.planet.tip_radius;
        for i in 0..n {
            let gap = if i + 1 < n {
                angles[i + 1] - angles[i]
            } else {
                angles[0] + TAU - angles[i]
            };
            let spacing = 2.0 * self.center_distance * (gap / 2.0).sin();
            if spacing <= tip_d {
                let path = if planets.angles_deg.is_some() {
                    "planets.angles_deg"
                } else {
                    "planets.count"
                };
                return Err(err(
                    path,
                    format!(
                        "neighbouring planets overlap: their centres are {:.3} mm apart but their tip diameter is {:.3} mm",
                        spacing * 1e3,
                        tip_d * 1e3
                    ),
                    "use fewer planets or spread them further apart".into(),
                ));
            }
        }
        Ok(())
    }

    /// Number of planets N.
    pub fn planet_count(&self) -> usize {
        self.planet_angles.len()
    }

    /// The tooth counts and number of planets, the set as the kinematics see it.
    pub fn gear_teeth(&self) -> GearTeeth {
        GearTeeth {
            sun: self.sun.teeth,
            planet: self.planet.teeth,
            ring: self.ring.teeth,
            planets: self.planet_count() as u32,
        }
    }

    // Kinematics with the ring fixed (Willis), written once in `epicycle_analysis::GearTeeth`.
    // Speeds are in any one unit (rad/s, Hz, rpm): each helper returns the unit it is
    // given. Frequencies are rotation frequencies in Hz; signs follow the sun's sense of
    // rotation.

    /// Rigid-body speed ratio sun / carrier with the ring fixed, 1 + z_r / z_s.
    pub fn ratio(&self) -> f64 {
        self.gear_teeth().ratio()
    }

    /// Carrier speed w_c = w_s z_s / (z_s + z_r) for the sun speed `sun_speed` (same unit).
    pub fn carrier_speed(&self, sun_speed: f64) -> f64 {
        self.gear_teeth().carrier_speed(sun_speed)
    }

    /// Sun speed w_s = w_c (z_s + z_r) / z_s for the carrier speed `carrier_speed` (same
    /// unit).
    pub fn sun_speed(&self, carrier_speed: f64) -> f64 {
        self.gear_teeth().sun_speed(carrier_speed)
    }

    /// Planet speed relative to the carrier, -(z_s / z_p)(w_s - w_c) = -w_c z_r / z_p, for
    /// the sun speed `sun_speed` (same unit; opposite in sense to the sun).
    pub fn planet_speed_relative(&self, sun_speed: f64) -> f64 {
        self.gear_teeth().planet_speed_relative(sun_speed)
    }

    /// Absolute planet speed w_c + [`Self::planet_speed_relative`] for the sun speed
    /// `sun_speed` (same unit).
    pub fn planet_speed(&self, sun_speed: f64) -> f64 {
        self.gear_teeth().planet_speed(sun_speed)
    }

    /// Mesh frequency f_m = f_s z_s z_r / (z_s + z_r) = z_r f_c [Hz] (teeth meeting per
    /// second, the same at both meshes) for the sun rotation frequency `sun_hz` [Hz]
    /// (rpm / 60, or rad/s over 2 pi).
    pub fn mesh_frequency(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().mesh_frequency(sun_hz)
    }

    /// Planet-pass frequency N f_c [Hz] for the sun rotation frequency `sun_hz` [Hz].
    pub fn planet_pass_frequency(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().planet_pass_frequency(sun_hz)
    }

    /// Local sun-tooth fault frequency N f_m / z_s [Hz] (a sun tooth meets the N
    /// planets) for the sun rotation frequency `sun_hz` [Hz].
    pub fn sun_fault_frequency(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().sun_fault_frequency(sun_hz)
    }

    /// Local planet-tooth fault frequency, one flank, f_m / z_p [Hz] (the tooth meets the
    /// sun, or the ring), for the sun rotation frequency `sun_hz` [Hz].
    pub fn planet_fault_frequency(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().planet_fault_frequency(sun_hz)
    }

    /// Local planet-tooth fault frequency, both flanks, 2 f_m / z_p [Hz] (the tooth meets
    /// sun and ring), for the sun rotation frequency `sun_hz` [Hz].
    pub fn planet_fault_frequency_both_flanks(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().planet_fault_frequency_both_flanks(sun_hz)
    }

    /// Local ring-tooth fault frequency N f_m / z_r = N f_c [Hz] (a ring tooth is passed
    /// by the N planets) for the sun rotation frequency `sun_hz` [Hz].
    pub fn ring_fault_frequency(&self, sun_hz: f64) -> f64 {
        self.gear_teeth().ring_fault_frequency(sun_hz)
    }
}
