//! Local tooth faults and what they do to the stiffness of the pair they are in: a root
//! crack, a spall (pit) on the flank, a chipped tip corner and a missing tooth.
//!
//! Each [`ToothDamage`] is a damage on one tooth. The healthy pair's
//! [`EnergyMethod`] (in [`crate::stiffness`]) gets here the methods that evaluate a pair
//! with a damaged tooth on either gear ([`EnergyMethod::damaged_pair`]),
//! one damaged pair over its whole engagement ([`EnergyMethod::engagement`]) and the mesh
//! stiffness with one damaged pair among healthy ones
//! ([`EnergyMethod::damaged_mesh_stiffness`]). The equations are in `docs/model.md`,
//! section "Tooth faults"; in short:
//!
//! - **Crack** (Tian 2004; Wu, Zuo and Parey 2008; Chen and Shao 2011): a straight crack
//!   from the root of the tension side, at the angle nu to the centreline, of length q. Its
//!   tip lies h_q = h_r - q sin nu from the centreline (h_r the root half thickness); past
//!   the centreline (q > q_c = h_r / sin nu) it goes on in the direction nu_2 and
//!   h_q = -(q - q_c) sin nu_2 (the two-segment path of Mohammed, Rantatalo and Aidanpää
//!   2013). Bending and shear use the sections reduced to the part between the uncracked
//!   flank and the line through the crack tip parallel to the centreline
//!   ([`crate::profile::cracked_section`]). Along the face width the crack is uniform, or
//!   its length follows the parabola q(z) = q_0 sqrt(1 - z / L_c) of Chen and Shao over the
//!   width L_c from the deepest edge; the cracked width is cut into [`CRACK_SLICES`]
//!   slices whose beams add in parallel, beside the uncracked width.
//! - **Spall** (Chaari, Baccar, Abbes and Haddar 2008): while the contact is on the pit,
//!   the pair carries load only over L - w (Hertz, bending, shear and axial of both
//!   teeth); a pit over the whole face width leaves no contact unless the teeth approach
//!   by its depth, reported as a profile deviation.
//! - **Chip**: a plane cuts the tip corner; at face position z in [0, w] the tip is lowered
//!   by H (1 - z / w). Contact at a radius exists only on the part of the width that the
//!   tooth still reaches: the loaded width shrinks near the tip.
//! - **Missing**: no stiffness while that tooth is in mesh.
//!
//! *Which flank is cracked.* A load on a flank bends the tooth away from it: the root
//! fillet of the loaded flank is in tension, and a fatigue crack starts there. In this
//! beam model the reduced section does not depend on the side (it is symmetric about the
//! centreline), so the crack is taken at the root of the loaded flank of the mesh it is
//! given to. A planet tooth is loaded on one flank by the sun and on the other by the
//! ring: a crack passed to both meshes is modelled on the tension side of each (the
//! conservative reading: a real crack on one fillet weakens the mesh that opens it more
//! than the one that closes it); pass it to one mesh only for a crack that only one mesh
//! opens.
//!
//! A damage of zero size (crack length 0 or a parabolic front of zero width; a spall of
//! zero width, length or depth; a chip of zero height or width) is no damage: the pair
//! goes through the healthy formula and its stiffness is the healthy one bit for bit.

use crate::geometry::{GearGeometry, Kind};
use crate::profile::{ToothBeam, ToothCompliance};
use crate::stiffness::{EnergyMethod, PairCompliance};
use epicycle_params::FieldError;
use serde::Serialize;

/// Slices a parabolic crack front is cut into along the face width (midpoint rule in z).
pub const CRACK_SLICES: usize = 40;

/// How a root crack's length varies along the face width.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum CrackFront {
    /// The same length over the whole face width (a through crack, Tian; Wu et al.).
    Uniform,
    /// The parabolic front of Chen and Shao (2011): from the deepest face edge (z = 0)
    /// the length falls as q(z) = q_0 sqrt(1 - z / L_c) to zero at z = L_c; the rest of
    /// the face width is uncracked.
    Parabolic {
        /// L_c, the face width the crack runs along from the deepest edge [m], 0 ..= L.
        width: f64,
    },
}

/// A damage on one tooth. SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum ToothDamage {
    /// A root crack from the root fillet of the tension side (the loaded flank's root).
    Crack {
        /// Crack length q_0 at the deepest face edge [m], >= 0.
        length: f64,
        /// Angle nu between the crack and the tooth centreline [rad], in (0, pi/2].
        angle: f64,
        /// Angle nu_2 between the crack's second segment, once it has passed the
        /// centreline, and the centreline [rad], in [0, pi/2].
        angle_past_centreline: f64,
        /// Length profile along the face width.
        along_width: CrackFront,
    },
    /// A rectangular pit on the loaded flank.
    Spall {
        /// Radius of the pit's edge nearest the root [m], on the active flank.
        start_radius: f64,
        /// Extent along the profile (involute arc length) from `start_radius` towards
        /// the tip [m], >= 0.
        length: f64,
        /// Extent along the face width [m], 0 ..= L.
        width: f64,
        /// Depth below the flank [m], >= 0.
        depth: f64,
    },
    /// A chipped tip corner: a plane through the tooth removing the corner at one face
    /// edge.
    Chip {
        /// Loss of tooth height at the chipped face edge, along the radius [m], below the
        /// whole depth |r_a - r_f|.
        height: f64,
        /// Extent of the chip along the face width from that edge [m], 0 ..= L.
        width: f64,
    },
    /// The tooth is broken off: no contact over its engagement.
    Missing,
}

/// What a damaged tooth does to a contact at one radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum ContactEffect {
    /// No effect at this radius (a zero-size damage, or a pit the contact is not on).
    Intact,
    /// No contact at all.
    Missing,
    /// Contact is lost on this part of the face width [m].
    WidthLoss(f64),
    /// The profile is set back by this much over the whole width [m]; the pair carries
    /// load once the teeth approach by it, then with the healthy stiffness.
    Deviation(f64),
    /// A root crack.
    Cracked(RootCrack),
}

/// The fields of [`ToothDamage::Crack`], for the crack's equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RootCrack {
    /// Length q_0 at the deepest edge [m].
    pub length: f64,
    /// nu [rad].
    pub angle: f64,
    /// nu_2 [rad].
    pub angle_past_centreline: f64,
    /// Its front.
    pub along_width: CrackFront,
}

impl RootCrack {
    /// Crack-tip offset h_q [m] of a crack of length `q` [m] from a root of half thickness
    /// `h_r` [m] ([`crack_tip_offset`]).
    fn tip_offset(&self, h_r: f64, q: f64) -> f64 {
        crack_tip_offset(h_r, q, self.angle, self.angle_past_centreline)
    }

    /// Beam compliance (bending + shear + axial) of the cracked `tooth` loaded over the
    /// width `loaded` [m] of a pair of face width `face_width` [m], for contact at radius
    /// `rc` [m]; `healthy` is the tooth's healthy compliance at `rc` (over `face_width`).
    ///
    /// Uniform front: the cracked beam over the loaded width. Parabolic front: the loaded
    /// width from the deepest edge is [0, loaded] (a width lost on the mate is taken from
    /// the crack's shallow edge); its cracked part [0, min(L_c, loaded)] is cut into
    /// [`CRACK_SLICES`] slices of width dz, each a beam of the section of its own crack
    /// length, in parallel with the uncracked rest:
    ///
    ///   k = (1/L) [ sum_i dz / c(q(z_i)) + (loaded - L_c)^+ / c_healthy ],
    ///
    /// c(q) the compliance of the whole-width beam with the crack q (compliances scale as
    /// 1/width).
    pub(crate) fn beam_compliance(
        &self,
        tooth: &ToothBeam,
        rc: f64,
        healthy: &ToothCompliance,
        face_width: f64,
        loaded: f64,
    ) -> f64 {
        let h_r = tooth.root_half_thickness();
        let compliance_at = |q: f64| {
            tooth
                .cracked_compliance(rc, self.tip_offset(h_r, q))
                .total()
        };
        match self.along_width {
            CrackFront::Uniform => compliance_at(self.length) * (face_width / loaded),
            CrackFront::Parabolic { width } => {
                let cracked = width.min(loaded);
                let dz = cracked / CRACK_SLICES as f64;
                let slices: f64 = (0..CRACK_SLICES)
                    .map(|i| {
                        let z = (i as f64 + 0.5) * dz;
                        dz / compliance_at(parabolic_crack_length(self.length, z, width))
                    })
                    .sum();
                let rest = (loaded - cracked).max(0.0) / healthy.total();
                face_width / (slices + rest)
            }
        }
    }
}

impl ContactEffect {
    /// Profile deviation to close before contact [m] (a pit over the whole width).
    pub(crate) fn deviation(&self) -> f64 {
        match *self {
            ContactEffect::Deviation(d) => d,
            _ => 0.0,
        }
    }

    /// Face width lost at the contact [m].
    pub(crate) fn width_loss(&self) -> f64 {
        match *self {
            ContactEffect::WidthLoss(u) => u,
            _ => 0.0,
        }
    }

    /// True when the contact sees the healthy tooth (possibly set back by a deviation).
    pub(crate) fn keeps_shape(&self) -> bool {
        matches!(self, ContactEffect::Intact | ContactEffect::Deviation(_))
    }
}

/// True when `x` is a positive size (NaN is no size: an unvalidated NaN is no damage).
fn positive(x: f64) -> bool {
    x > 0.0
}

impl ToothDamage {
    /// True for a damage of zero size, which leaves the tooth healthy.
    pub fn is_zero_size(&self) -> bool {
        match *self {
            ToothDamage::Crack {
                length,
                along_width,
                ..
            } => {
                let front = match along_width {
                    CrackFront::Uniform => true,
                    CrackFront::Parabolic { width } => positive(width),
                };
                !(positive(length) && front)
            }
            ToothDamage::Spall {
                length,
                width,
                depth,
                ..
            } => !(positive(length) && positive(width) && positive(depth)),
            ToothDamage::Chip { height, width } => !(positive(height) && positive(width)),
            ToothDamage::Missing => false,
        }
    }

    /// The effect on a contact at radius `r` [m] of this tooth of `gear`, in a pair of
    /// loaded face width `face_width` [m].
    pub(crate) fn effect_at(&self, gear: &GearGeometry, face_width: f64, r: f64) -> ContactEffect {
        if self.is_zero_size() {
            return ContactEffect::Intact;
        }
        match *self {
            ToothDamage::Crack {
                length,
                angle,
                angle_past_centreline,
                along_width,
            } => ContactEffect::Cracked(RootCrack {
                length,
                angle,
                angle_past_centreline,
                along_width,
            }),
            ToothDamage::Spall {
                start_radius,
                length,
                width,
                depth,
            } => {
                if !on_pit(gear, start_radius, length, r) {
                    ContactEffect::Intact
                } else if width >= face_width {
                    ContactEffect::Deviation(depth)
                } else {
                    ContactEffect::WidthLoss(width)
                }
            }
            ToothDamage::Chip { height, width } => {
                let lost = chip_width_loss(gear, height, width.min(face_width), r);
                if positive(lost) {
                    ContactEffect::WidthLoss(lost)
                } else {
                    ContactEffect::Intact
                }
            }
            ToothDamage::Missing => ContactEffect::Missing,
        }
    }

    /// Check every field against `gear` (the damaged gear) and the pair's loaded face
    /// width `face_width` [m]; a violated rule names the field as `path.field`.
    pub fn validate(
        &self,
        gear: &GearGeometry,
        face_width: f64,
        path: &str,
    ) -> Result<(), FieldError> {
        let field = |name: &str| format!("{path}.{name}");
        match *self {
            ToothDamage::Crack {
                length,
                angle,
                angle_past_centreline,
                along_width,
            } => {
                non_negative(length, &field("length"), "m")?;
                if !(angle > 0.0 && angle <= std::f64::consts::FRAC_PI_2) {
                    return Err(FieldError::new(
                        field("angle"),
                        format!(
                            "the crack angle to the centreline must lie in (0, pi/2] rad ((0, 90] deg), got {angle} rad ({} deg)",
                            angle.to_degrees()
                        ),
                        "give the angle in radians; the papers use 45 deg = 0.785 rad",
                    ));
                }
                if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&angle_past_centreline) {
                    return Err(FieldError::new(
                        field("angle_past_centreline"),
                        format!(
                            "the angle of the crack's second segment to the centreline must lie in [0, pi/2] rad ([0, 90] deg), got {angle_past_centreline} rad ({} deg)",
                            angle_past_centreline.to_degrees()
                        ),
                        "give the angle in radians (90 deg = pi/2 = 1.571 rad)",
                    ));
                }
                if let CrackFront::Parabolic { width } = along_width {
                    within_face(width, face_width, &field("along_width.width"))?;
                }
                check_crack_length(gear, length, angle, angle_past_centreline, &field("length"))
            }
            ToothDamage::Spall {
                start_radius,
                length,
                width,
                depth,
            } => {
                non_negative(length, &field("length"), "m")?;
                within_face(width, face_width, &field("width"))?;
                non_negative(depth, &field("depth"), "m")?;
                check_spall(gear, start_radius, length, depth, path)
            }
            ToothDamage::Chip { height, width } => {
                non_negative(height, &field("height"), "m")?;
                within_face(width, face_width, &field("width"))?;
                let whole = whole_depth(gear);
                if height >= whole {
                    return Err(FieldError::new(
                        field("height"),
                        format!(
                            "a chip of {:.3} mm is not below the whole depth {:.3} mm of the tooth",
                            height * 1e3,
                            whole * 1e3
                        ),
                        "a chip removes part of the tooth; for a tooth broken at the root use `Missing`",
                    ));
                }
                Ok(())
            }
            ToothDamage::Missing => Ok(()),
        }
    }
}

fn non_negative(x: f64, path: &str, unit: &str) -> Result<(), FieldError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(FieldError::new(
            path,
            format!("must be finite and non-negative [{unit}], got {x}"),
            "give a size of zero or more (zero: no damage)",
        ))
    }
}

fn within_face(x: f64, face_width: f64, path: &str) -> Result<(), FieldError> {
    non_negative(x, path, "m")?;
    if x > face_width {
        return Err(FieldError::new(
            path,
            format!(
                "{:.3} mm is wider than the pair's face width {:.3} mm",
                x * 1e3,
                face_width * 1e3
            ),
            "give at most the face width (the whole width)",
        ));
    }
    Ok(())
}

/// Whole depth of the tooth, root to tip along the radius [m].
pub fn whole_depth(gear: &GearGeometry) -> f64 {
    (gear.tip_radius - gear.root_radius).abs()
}

/// Half thickness of the tooth at the root circle, where a root crack starts [m] (see
/// [`ToothBeam::root_half_thickness`]); the unit tests' shorthand.
#[cfg(test)]
fn root_half_thickness(gear: &GearGeometry) -> f64 {
    ToothBeam::new(gear, 1.0, 0.0, 1.0).root_half_thickness()
}

/// Length of the crack's first segment, from the root to the centreline,
/// q_c = h_r / sin nu [m] (infinite for nu = 0).
pub fn length_to_centreline(root_half_thickness: f64, angle: f64) -> f64 {
    root_half_thickness / angle.sin()
}

/// Distance h_q of the crack tip from the centreline [m], positive on the cracked side:
/// h_q = h_r - q sin nu up to the centreline, h_q = -(q - q_c) sin nu_2 past it.
pub fn crack_tip_offset(
    root_half_thickness: f64,
    length: f64,
    angle: f64,
    angle_past_centreline: f64,
) -> f64 {
    let q_c = length_to_centreline(root_half_thickness, angle);
    if length <= q_c {
        root_half_thickness - length * angle.sin()
    } else {
        -(length - q_c) * angle_past_centreline.sin()
    }
}

/// Crack length at face position `z` [m] of a parabolic front of depth `q0` [m] at z = 0
/// and width `front_width` [m]: q(z) = q_0 sqrt(1 - z / L_c), zero beyond L_c (Chen and
/// Shao 2011).
pub fn parabolic_crack_length(q0: f64, z: f64, front_width: f64) -> f64 {
    if z.is_nan() || z >= front_width {
        return 0.0;
    }
    q0 * (1.0 - z / front_width).max(0.0).sqrt()
}

/// The crack's limits on `gear`: the tip may pass the centreline by less than the half
/// thickness at the tooth tip (beyond it the limiting line would cut the top of the tooth
/// off), and its radial extent must stay below the whole depth.
fn check_crack_length(
    gear: &GearGeometry,
    length: f64,
    angle: f64,
    angle_past: f64,
    path: &str,
) -> Result<(), FieldError> {
    let beam = ToothBeam::new(gear, 1.0, 0.0, 1.0);
    let h_r = beam.root_half_thickness();
    let h_tip = beam.half_thickness(gear.tip_radius);
    let q_c = length_to_centreline(h_r, angle);
    let past = (length - q_c).max(0.0);
    if past * angle_past.sin() >= h_tip {
        let q_max = q_c + h_tip / angle_past.sin();
        return Err(FieldError::new(
            path,
            format!(
                "a crack of {:.3} mm passes the centreline by {:.3} mm, not less than the tooth's half thickness at the tip {:.3} mm: it would cut the tooth through",
                length * 1e3,
                past * angle_past.sin() * 1e3,
                h_tip * 1e3
            ),
            format!(
                "give less than {:.3} mm at these angles (or use `Missing` for a broken tooth)",
                q_max * 1e3
            ),
        ));
    }
    let radial = length.min(q_c) * angle.cos() + past * angle_past.cos();
    let whole = whole_depth(gear);
    if radial >= whole {
        return Err(FieldError::new(
            path,
            format!(
                "a crack of {:.3} mm reaches {:.3} mm from the root along the centreline, beyond the whole depth {:.3} mm",
                length * 1e3,
                radial * 1e3,
                whole * 1e3
            ),
            "give a shorter crack, or a larger angle to the centreline",
        ));
    }
    Ok(())
}

/// Involute arc length from the base circle to radius `r` on `gear`, rho^2 / (2 r_b) [m].
pub fn profile_arc_length(gear: &GearGeometry, r: f64) -> f64 {
    let rho = gear.roll_at(r);
    rho * rho / (2.0 * gear.base_radius)
}

/// Radii [lowest, highest] of the flank that can carry contact: form circle to tip for an
/// external tooth, tip to root circle for the internal one [m].
pub fn flank_radii(gear: &GearGeometry) -> (f64, f64) {
    match gear.kind {
        Kind::External => (gear.form_radius(), gear.tip_radius),
        Kind::Internal => (gear.tip_radius, gear.root_radius),
    }
}

/// True when a contact at radius `r` lies on the pit that starts at `start_radius` and
/// runs `length` along the profile towards the tip (outwards on an external tooth,
/// inwards on the ring).
pub fn on_pit(gear: &GearGeometry, start_radius: f64, length: f64, r: f64) -> bool {
    let s0 = profile_arc_length(gear, start_radius);
    let s = profile_arc_length(gear, r);
    match gear.kind {
        Kind::External => r >= start_radius && s <= s0 + length,
        Kind::Internal => r <= start_radius && s >= s0 - length,
    }
}

fn check_spall(
    gear: &GearGeometry,
    start_radius: f64,
    length: f64,
    depth: f64,
    path: &str,
) -> Result<(), FieldError> {
    let (lo, hi) = flank_radii(gear);
    if !(start_radius >= lo && start_radius <= hi) {
        return Err(FieldError::new(
            format!("{path}.start_radius"),
            format!(
                "the pit's edge at {:.3} mm is not on the flank, which runs from {:.3} to {:.3} mm",
                start_radius * 1e3,
                lo * 1e3,
                hi * 1e3
            ),
            "give a radius between the form circle and the tip (the ring: tip and root)",
        ));
    }
    let s_start = profile_arc_length(gear, start_radius);
    let s_tip = profile_arc_length(gear, gear.tip_radius);
    let room = (s_tip - s_start).abs();
    if length > room {
        return Err(FieldError::new(
            format!("{path}.length"),
            format!(
                "the pit runs {:.3} mm along the profile but only {:.3} mm of flank lie between its edge and the tip",
                length * 1e3,
                room * 1e3
            ),
            format!("give at most {:.3} mm", room * 1e3),
        ));
    }
    let h = ToothBeam::new(gear, 1.0, 0.0, 1.0).half_thickness(start_radius);
    if depth >= h {
        return Err(FieldError::new(
            format!("{path}.depth"),
            format!(
                "a pit {:.3} mm deep reaches the centreline (the half thickness there is {:.3} mm)",
                depth * 1e3,
                h * 1e3
            ),
            "give a shallower pit",
        ));
    }
    Ok(())
}

/// Part of the face width a chip of height `height` and width `width` [m] takes from a
/// contact at radius `r` [m]: the lowered tip r_a - H (1 - z / w) (the ring's: r_a +
/// H (1 - z / w)) passes r for z >= w (1 - d / H), d = |r - r_a| the contact's distance
/// below the tip; the lost width is w clamp(1 - d / H, 0, 1) [m].
pub fn chip_width_loss(gear: &GearGeometry, height: f64, width: f64, r: f64) -> f64 {
    if !(positive(height) && positive(width)) {
        return 0.0;
    }
    let below_tip = (r - gear.tip_radius).abs();
    width * (1.0 - below_tip / height).clamp(0.0, 1.0)
}

/// The stiffness of one pair in contact with damaged teeth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DamagedPair {
    /// Pair stiffness once in load-carrying contact [N/m] (0 for a missing tooth or no
    /// width left in contact).
    pub stiffness: f64,
    /// Profile separation the pair must close before it carries load [m]: the depth of a
    /// pit over the whole face width while the contact is on it, 0 otherwise (cracks,
    /// chips, partial-width pits; a missing tooth has stiffness 0 instead, and a pair of
    /// stiffness 0 reports no deviation).
    pub deviation: f64,
}

/// One damaged pair over its whole time in contact, beside the same pair healthy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Engagement {
    /// Base pitches since the pair entered contact, 0 ..= contact ratio.
    pub position: Vec<f64>,
    /// The same pair undamaged [N/m]: exactly `pair_compliance(roll_start + position *
    /// base_pitch).stiffness()`, the pair term of `mesh_stiffness`.
    pub healthy: Vec<f64>,
    /// The damaged pair [N/m].
    pub damaged: Vec<f64>,
    /// The pair's profile deviation [m] (see [`DamagedPair::deviation`]).
    pub deviation: Vec<f64>,
}

impl Engagement {
    /// Largest relative loss of pair stiffness over the engagement, max (1 - k_d / k_h).
    pub fn max_relative_loss(&self) -> f64 {
        self.healthy
            .iter()
            .zip(&self.damaged)
            .map(|(h, d)| 1.0 - d / h)
            .fold(0.0, f64::max)
    }

    /// Mean relative loss of pair stiffness over the engagement, 1 - sum k_d / sum k_h.
    pub fn mean_relative_loss(&self) -> f64 {
        1.0 - self.damaged.iter().sum::<f64>() / self.healthy.iter().sum::<f64>()
    }
}

/// The pair with damaged teeth: the healthy pair's energy method with the damages' effects
/// at each contact.
impl EnergyMethod {
    /// One pair in contact at roll distance `roll1` on gear 1 with a damage on the tooth of
    /// gear 1 (`on_gear1`), of gear 2 (`on_gear2`), or both (the models are in this
    /// module's documentation).
    ///
    /// With no damage in effect at this contact (none given, zero size, a pit the contact
    /// is not on, a chip below the contact) the stiffness is
    /// `pair_compliance(roll1).stiffness()` bit for bit. Width lost at the contact (a pit,
    /// a chip) on either tooth is added, L_c = L - u_1 - u_2 (the strips are taken apart
    /// from each other), and the Hertz, bending, shear and axial terms of both teeth are
    /// taken over L_c; the fillet foundation keeps the whole width (the tooth body under
    /// the root spreads the load). A crack changes its tooth's bending and shear. A
    /// missing tooth, or no width left, gives stiffness 0.
    pub fn damaged_pair(
        &self,
        roll1: f64,
        on_gear1: Option<&ToothDamage>,
        on_gear2: Option<&ToothDamage>,
    ) -> DamagedPair {
        let r1 = self.tooth1.gear().radius_at_roll(roll1);
        let r2 = self.tooth2.gear().radius_at_roll(self.pair.roll2(roll1));
        let l = self.pair.face_width;
        let effect = |d: Option<&ToothDamage>, tooth: &ToothBeam, r: f64| {
            d.map_or(ContactEffect::Intact, |d| d.effect_at(tooth.gear(), l, r))
        };
        let (e1, e2) = (
            effect(on_gear1, &self.tooth1, r1),
            effect(on_gear2, &self.tooth2, r2),
        );
        let deviation = e1.deviation() + e2.deviation();
        let stiffness = if e1 == ContactEffect::Missing || e2 == ContactEffect::Missing {
            0.0
        } else if e1.keeps_shape() && e2.keeps_shape() {
            self.pair_compliance(roll1).stiffness()
        } else {
            let loaded = l - e1.width_loss() - e2.width_loss();
            if loaded.is_nan() || loaded <= 0.0 {
                0.0
            } else {
                self.damaged_compliance((r1, e1), (r2, e2), loaded)
                    .stiffness()
            }
        };
        DamagedPair {
            stiffness,
            deviation: if stiffness > 0.0 { deviation } else { 0.0 },
        }
    }

    /// Compliances of a pair in contact at radii `r1`, `r2` with the teeth's effects at
    /// those radii, loaded over the width `loaded` [m] (the pair's face width L or less):
    /// Hertz and the healthy beams scale as L / loaded, a cracked beam is that of
    /// its crack, the foundations are the healthy ones.
    fn damaged_compliance(
        &self,
        (r1, e1): (f64, ContactEffect),
        (r2, e2): (f64, ContactEffect),
        loaded: f64,
    ) -> PairCompliance {
        let l = self.pair.face_width;
        let over_loaded = |c: f64| if loaded == l { c } else { c * (l / loaded) };
        let tooth = |t: &ToothBeam, rc: f64, e: ContactEffect, with_foundation: bool| {
            let c = t.compliance(rc);
            let beam = match e {
                ContactEffect::Cracked(crack) => crack.beam_compliance(t, rc, &c, l, loaded),
                _ => over_loaded(c.total()),
            };
            let foundation = if with_foundation {
                self.foundation(t, &c)
            } else {
                0.0
            };
            (beam, foundation)
        };
        let (beam1, foundation1) = tooth(&self.tooth1, r1, e1, self.options.foundation1);
        let (beam2, foundation2) = tooth(&self.tooth2, r2, e2, self.options.foundation2);
        PairCompliance {
            hertz: over_loaded(self.hertz),
            beam1,
            foundation1,
            beam2,
            foundation2,
        }
    }

    /// The pair with the damaged teeth over its whole time in contact, at `samples`
    /// positions spread evenly from entry (0) to exit (the contact ratio), beside the same
    /// pair healthy: the dynamic model adds (damaged - healthy) to the mesh stiffness
    /// while this pair is in contact.
    pub fn engagement(
        &self,
        on_gear1: Option<&ToothDamage>,
        on_gear2: Option<&ToothDamage>,
        samples: usize,
    ) -> Engagement {
        let eps = self.pair.contact_ratio();
        let position: Vec<f64> = (0..samples)
            .map(|i| match samples {
                1 => 0.0,
                _ => eps * i as f64 / (samples - 1) as f64,
            })
            .collect();
        let rolls = position
            .iter()
            .map(|p| self.pair.roll_start + p * self.pair.base_pitch);
        let (mut healthy, mut damaged, mut deviation) = (vec![], vec![], vec![]);
        for roll in rolls {
            let d = self.damaged_pair(roll, on_gear1, on_gear2);
            healthy.push(self.pair_compliance(roll).stiffness());
            damaged.push(d.stiffness);
            deviation.push(d.deviation);
        }
        Engagement {
            position,
            healthy,
            damaged,
            deviation,
        }
    }

    /// Mesh stiffness at `tau` [base pitches] when the pair that entered contact at
    /// tau = `entry_cycle` (pairs enter at whole tau) has the damaged teeth [N/m]; tau is
    /// not wrapped, so a window tau in [entry_cycle - 1, entry_cycle + 2] shows the
    /// healthy mesh, the damaged pair's engagement and the healthy mesh again. Outside
    /// that pair's engagement this is `mesh_stiffness(tau).0` bit for bit (the pairs are
    /// summed in the same order). A full-width pit's deviation is not in this figure: it
    /// shows the pair's stiffness once in contact.
    pub fn damaged_mesh_stiffness(
        &self,
        tau: f64,
        entry_cycle: i64,
        on_gear1: Option<&ToothDamage>,
        on_gear2: Option<&ToothDamage>,
    ) -> f64 {
        let pb = self.pair.base_pitch;
        let phase = tau.rem_euclid(1.0);
        // The pair at s = phase pb entered at the whole tau just below `tau`; each pair
        // further along the path entered one cycle earlier.
        let mut entered = tau - phase;
        let damaged_entry = entry_cycle as f64;
        let mut k = 0.0;
        let mut s = phase * pb;
        while s <= self.pair.path_length() * (1.0 + 1e-12) {
            let roll = self.pair.roll_start + s;
            k += if entered == damaged_entry {
                self.damaged_pair(roll, on_gear1, on_gear2).stiffness
            } else {
                self.pair_compliance(roll).stiffness()
            };
            entered -= 1.0;
            s += pb;
        }
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PlanetarySet;
    use crate::profile::{GaussLegendre, cracked_section};
    use crate::stiffness::{EnergyMethod, StiffnessOptions, ring_planet_method, sun_planet_method};
    use epicycle_params::{Config, load_str};

    const DEG45: f64 = std::f64::consts::FRAC_PI_4;

    fn paper_set() -> PlanetarySet {
        let cfg = Config::default();
        PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap()
    }

    fn set_of(text: &str) -> PlanetarySet {
        let cfg = load_str(text, "t.toml").unwrap();
        PlanetarySet::from_params(&cfg.gear, &cfg.planets).unwrap()
    }

    fn crack(length: f64) -> ToothDamage {
        ToothDamage::Crack {
            length,
            angle: DEG45,
            angle_past_centreline: DEG45,
            along_width: CrackFront::Uniform,
        }
    }

    fn parabolic(length: f64, width: f64) -> ToothDamage {
        ToothDamage::Crack {
            length,
            angle: DEG45,
            angle_past_centreline: DEG45,
            along_width: CrackFront::Parabolic { width },
        }
    }

    /// Both pairs of the paper's set with their gears 1 and 2.
    fn methods(
        set: &PlanetarySet,
    ) -> Vec<(&'static str, EnergyMethod, GearGeometry, GearGeometry)> {
        vec![
            (
                "sun-planet",
                sun_planet_method(set),
                set.sun.clone(),
                set.planet.clone(),
            ),
            (
                "ring-planet",
                ring_planet_method(set, false),
                set.planet.clone(),
                set.ring.clone(),
            ),
        ]
    }

    fn rolls(m: &EnergyMethod, n: usize) -> Vec<f64> {
        let p = m.pair();
        (0..=n)
            .map(|i| p.roll_start + p.path_length() * i as f64 / n as f64)
            .collect()
    }

    /// A pit on the middle of the flank of `gear`, of the given size.
    fn spall(gear: &GearGeometry, length: f64, width: f64, depth: f64) -> ToothDamage {
        let (lo, hi) = flank_radii(gear);
        let start_radius = match gear.kind {
            Kind::External => lo + 0.3 * (hi - lo),
            Kind::Internal => hi - 0.3 * (hi - lo),
        };
        ToothDamage::Spall {
            start_radius,
            length,
            width,
            depth,
        }
    }

    #[test]
    fn zero_size_damage_is_the_healthy_pair_bit_for_bit() {
        let set = paper_set();
        for (name, m, g1, g2) in methods(&set) {
            let l = m.pair().face_width;
            for g in [&g1, &g2] {
                let zeros = [
                    crack(0.0),
                    parabolic(1e-3, 0.0),
                    parabolic(0.0, l),
                    spall(g, 0.0, l / 2.0, 1e-5),
                    spall(g, 1e-3, 0.0, 1e-5),
                    spall(g, 1e-3, l / 2.0, 0.0),
                    spall(g, 1e-3, l, 0.0),
                    ToothDamage::Chip {
                        height: 0.0,
                        width: l,
                    },
                    ToothDamage::Chip {
                        height: 1e-3,
                        width: 0.0,
                    },
                ];
                for d in zeros {
                    assert!(d.is_zero_size(), "{d:?}");
                    d.validate(g, l, "fault").unwrap();
                    let on1 = (g == &g1).then_some(&d);
                    let on2 = (g == &g2).then_some(&d);
                    for roll in rolls(&m, 40) {
                        let healthy = m.pair_compliance(roll).stiffness();
                        let damaged = m.damaged_pair(roll, on1, on2);
                        assert_eq!(
                            damaged.stiffness.to_bits(),
                            healthy.to_bits(),
                            "{name} {d:?}"
                        );
                        assert_eq!(damaged.deviation, 0.0);
                    }
                    let e = m.engagement(on1, on2, 25);
                    assert!(
                        e.healthy
                            .iter()
                            .zip(&e.damaged)
                            .all(|(h, d)| h.to_bits() == d.to_bits())
                    );
                    for i in 0..30 {
                        let tau = -1.0 + 3.0 * i as f64 / 30.0;
                        let k = m.damaged_mesh_stiffness(tau, 0, on1, on2);
                        assert_eq!(
                            k.to_bits(),
                            m.mesh_stiffness(tau).0.to_bits(),
                            "{name} {d:?} at {tau}"
                        );
                    }
                }
            }
            // No damage at all, and a damage the contact never meets.
            for roll in rolls(&m, 10) {
                let healthy = m.pair_compliance(roll).stiffness();
                assert_eq!(
                    m.damaged_pair(roll, None, None).stiffness.to_bits(),
                    healthy.to_bits()
                );
            }
        }
    }

    #[test]
    fn engagement_healthy_is_the_mesh_stiffness_pair_term() {
        let set = paper_set();
        for (_, m, _, _) in methods(&set) {
            let e = m.engagement(Some(&crack(1e-3)), None, 33);
            let p = m.pair();
            assert_eq!(e.position.len(), 33);
            assert_eq!(e.position[0], 0.0);
            assert!((e.position[32] - p.contact_ratio()).abs() < 1e-12);
            for (pos, h) in e.position.iter().zip(&e.healthy) {
                let k = m
                    .pair_compliance(p.roll_start + pos * p.base_pitch)
                    .stiffness();
                assert_eq!(k.to_bits(), h.to_bits());
            }
            assert!(m.engagement(None, None, 0).position.is_empty());
            assert_eq!(m.engagement(None, None, 1).position, vec![0.0]);
        }
    }

    #[test]
    fn crack_tip_offset_has_two_segments() {
        let h_r = 2e-3;
        let q_c = length_to_centreline(h_r, DEG45);
        assert!((q_c - h_r * 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(crack_tip_offset(h_r, 0.0, DEG45, 0.3), h_r);
        let q = 1e-3;
        assert!((crack_tip_offset(h_r, q, DEG45, 0.3) - (h_r - q * DEG45.sin())).abs() < 1e-18);
        assert!(crack_tip_offset(h_r, q_c, DEG45, 0.3).abs() < 1e-18);
        let past = 0.5e-3;
        let hq = crack_tip_offset(h_r, q_c + past, DEG45, 0.3);
        assert!((hq + past * 0.3f64.sin()).abs() < 1e-18);
        // The parabolic front: q0 at the deepest edge, q0 / sqrt 2 half way, 0 at L_c.
        assert_eq!(parabolic_crack_length(2.0, 0.0, 4.0), 2.0);
        assert!((parabolic_crack_length(2.0, 2.0, 4.0) - 2f64.sqrt()).abs() < 1e-15);
        assert_eq!(parabolic_crack_length(2.0, 4.0, 4.0), 0.0);
        assert_eq!(parabolic_crack_length(2.0, 5.0, 4.0), 0.0);
    }

    #[test]
    fn cracked_section_is_the_rectangle_from_the_flank_to_the_crack_tip() {
        let l = 0.016;
        for (h, hq) in [
            (2e-3, 1.2e-3),
            (1.5e-3, 0.1e-3),
            (2e-3, -0.4e-3),
            (2e-3, 0.0),
        ] {
            let (a, i) = cracked_section(h, hq, l);
            let t = h + hq;
            assert!((a - t * l).abs() <= 1e-15 * a, "A at {h} {hq}");
            assert!(
                (i - t.powi(3) * l / 12.0).abs() <= 1e-15 * i,
                "I at {h} {hq}"
            );
        }
        // A section narrower than h_q is whole: A = 2 h L, I = (2h)^3 L / 12.
        let (a, i) = cracked_section(1e-3, 1.5e-3, l);
        assert!((a - 2e-3 * l).abs() < 1e-18);
        assert!((i - 8e-9 * l / 12.0).abs() < 1e-24);
        // A crack through the section leaves the minimal ligament, never zero or negative.
        let (a, i) = cracked_section(1e-3, -2e-3, l);
        assert!(a > 0.0 && i > 0.0 && (1.0 / i).is_finite());
    }

    /// Tian's (and Wu et al.'s) closed-form cracked compliances in the involute angle
    /// alpha for a tooth whose root circle is its base circle: with h = R_b [sin alpha +
    /// (alpha_2 - alpha) cos alpha] the healthy integrands of
    /// [`crate::profile::closed_form_compliance`] are multiplied, where h >= h_q, by
    /// (2h)^3 / (h + h_q)^3 (bending) and 2h / (h + h_q) (shear); the axial term is
    /// unchanged. Written here apart from the beam integral, in the other variable.
    fn closed_form_cracked(
        alpha1: f64,
        alpha2: f64,
        hq_over_rb: f64,
        e: f64,
        nu: f64,
        width: f64,
    ) -> (f64, f64, f64) {
        let rule = GaussLegendre::new(32);
        let c1 = alpha1.cos();
        let den = |a: f64| a.sin() + (alpha2 - a) * a.cos();
        let t = |a: f64| den(a) + den(a).min(hq_over_rb);
        let bending = |a: f64| {
            let num = 1.0 + c1 * ((alpha2 - a) * a.sin() - a.cos());
            12.0 * num * num * (alpha2 - a) * a.cos() / (e * width * t(a).powi(3))
        };
        let shear =
            |a: f64| 2.4 * (1.0 + nu) * (alpha2 - a) * a.cos() * c1 * c1 / (e * width * t(a));
        let axial =
            |a: f64| (alpha2 - a) * a.cos() * alpha1.sin().powi(2) / (2.0 * e * width * den(a));
        // Split where den = h_q / R_b on the tip side (alpha < 0, den rising with alpha).
        let split = if hq_over_rb <= 0.0 || den(-alpha1) >= hq_over_rb {
            -alpha1
        } else {
            let (mut lo, mut hi) = (-alpha1, 0.0);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if den(mid) < hq_over_rb {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let int = |f: &dyn Fn(f64) -> f64| {
            rule.integrate(-alpha1, split, 8, f) + rule.integrate(split, alpha2, 8, f)
        };
        (int(&bending), int(&shear), int(&axial))
    }

    fn root_on_base_gear() -> GearGeometry {
        let z = 41.0;
        let x = 1.25 - z * (1.0 - 20f64.to_radians().cos()) / 2.0;
        let s = set_of(&format!(
            "[gear]\nworking_center_distance_mm = 62.0\n[gear.sun]\nteeth = 21\n[gear.planet]\nteeth = 41\nprofile_shift = {x}\n[gear.ring]\nteeth = 103\n[planets]\ncount = 4\n"
        ));
        assert!((s.planet.root_radius - s.planet.base_radius).abs() < 1e-12);
        s.planet
    }

    #[test]
    fn cracked_beam_integral_matches_tians_closed_form() {
        let g = root_on_base_gear();
        let (e, nu, l) = (2.06e11, 0.3, 0.02);
        let beam = ToothBeam::new(&g, e, nu, l);
        let alpha2 = g.base_half_angle();
        let h_r = beam.root_half_thickness();
        assert!((h_r - g.base_radius * alpha2.sin()).abs() < 1e-15);
        let q_c = length_to_centreline(h_r, DEG45);
        let mut worst: f64 = 0.0;
        for frac_q in [0.1, 0.25, 0.5, 0.75, 1.0, 1.15] {
            let q = frac_q * q_c;
            let h_q = crack_tip_offset(h_r, q, DEG45, DEG45);
            for frac in [0.15, 0.4, 0.7, 0.95] {
                let rc = g.base_radius + frac * (g.tip_radius - g.base_radius);
                let c = beam.cracked_compliance(rc, h_q);
                let (kb, ks, ka) =
                    closed_form_cracked(c.load_angle, alpha2, h_q / g.base_radius, e, nu, l);
                for (name, ours, theirs) in [
                    ("bending", c.bending, kb),
                    ("shear", c.shear, ks),
                    ("axial", c.axial, ka),
                ] {
                    let rel = (ours / theirs - 1.0).abs();
                    worst = worst.max(rel);
                    assert!(
                        rel < 0.01,
                        "{name} at q = {frac_q} q_c, contact {frac}: beam {ours:e} vs closed form {theirs:e} ({rel:e})"
                    );
                }
                // The loss relative to the healthy tooth agrees more closely still.
                let healthy = beam.compliance(rc);
                let (hb, hs, ha) =
                    crate::profile::closed_form_compliance(c.load_angle, alpha2, e, nu, l);
                let ours = c.total() / healthy.total();
                let theirs = (kb + ks + ka) / (hb + hs + ha);
                assert!(
                    (ours / theirs - 1.0).abs() < 2e-3,
                    "ratio at {frac_q}, {frac}: {ours} vs {theirs}"
                );
            }
        }
        eprintln!("cracked beam vs closed form: largest relative deviation {worst:.2e}");
    }

    /// Pair stiffness at every sampled position of the engagement.
    fn engagement_of(
        m: &EnergyMethod,
        on1: Option<&ToothDamage>,
        on2: Option<&ToothDamage>,
    ) -> Engagement {
        m.engagement(on1, on2, 41)
    }

    /// True if `b` is nowhere above `a` and somewhere clearly below it.
    fn lower(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| y <= x)
            && a.iter().zip(b).any(|(x, y)| y < &(x * (1.0 - 1e-6)))
    }

    #[test]
    fn stiffness_falls_as_the_crack_grows() {
        let set = paper_set();
        for (name, m, g1, g2) in methods(&set) {
            for (which, g) in [(1, &g1), (2, &g2)] {
                let l = m.pair().face_width;
                let q_c = length_to_centreline(root_half_thickness(g), DEG45);
                let lengths = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.05].map(|f| f * q_c);
                for front in ["uniform", "parabolic"] {
                    let mut previous = m.engagement(None, None, 41).healthy;
                    for &q in &lengths[1..] {
                        let d = match front {
                            "uniform" => crack(q),
                            _ => parabolic(q, 0.6 * l),
                        };
                        d.validate(g, l, "fault").unwrap();
                        let (on1, on2) = if which == 1 {
                            (Some(&d), None)
                        } else {
                            (None, Some(&d))
                        };
                        let e = engagement_of(&m, on1, on2);
                        assert!(
                            lower(&previous, &e.damaged),
                            "{name} gear {which} {front} q = {q:e}"
                        );
                        assert!(e.damaged.iter().all(|k| *k > 0.0 && k.is_finite()));
                        assert!(e.deviation.iter().all(|d| *d == 0.0));
                        previous = e.damaged;
                    }
                }
            }
        }
    }

    #[test]
    fn parabolic_front_lies_between_healthy_and_uniform_and_widens_to_it() {
        let set = paper_set();
        let m = sun_planet_method(&set);
        let l = m.pair().face_width;
        let q = 0.5 * length_to_centreline(root_half_thickness(&set.sun), DEG45);
        let uniform = engagement_of(&m, Some(&crack(q)), None);
        let mut previous = uniform.healthy.clone();
        for w in [0.25, 0.5, 0.75, 1.0] {
            let e = engagement_of(&m, Some(&parabolic(q, w * l)), None);
            assert!(lower(&previous, &e.damaged), "front width {w} L");
            assert!(
                lower(&e.damaged, &uniform.damaged),
                "front width {w} L against uniform"
            );
            previous = e.damaged;
        }
    }

    #[test]
    fn a_pit_narrows_the_contact_while_the_contact_is_on_it() {
        let set = paper_set();
        for (name, m, g1, g2) in methods(&set) {
            let l = m.pair().face_width;
            for (which, g) in [(1, &g1), (2, &g2)] {
                let on = |d: &ToothDamage| -> Engagement {
                    d.validate(g, l, "fault").unwrap();
                    if which == 1 {
                        engagement_of(&m, Some(d), None)
                    } else {
                        engagement_of(&m, None, Some(d))
                    }
                };
                let healthy = m.engagement(None, None, 41).healthy;
                // Width: on the pit the stiffness is that of a pair L - w wide.
                let mut previous = healthy.clone();
                for w in [0.1, 0.3, 0.5, 0.7] {
                    let e = on(&spall(g, 2e-3, w * l, 20e-6));
                    assert!(
                        lower(&previous, &e.damaged),
                        "{name} gear {which} width {w}"
                    );
                    for (h, d) in healthy.iter().zip(&e.damaged) {
                        assert!(*d == *h || (*d > 0.0 && *d < *h));
                    }
                    previous = e.damaged;
                }
                // Length: a longer pit covers more of the engagement.
                let loss = |e: &Engagement| {
                    e.healthy
                        .iter()
                        .zip(&e.damaged)
                        .map(|(h, d)| h - d)
                        .sum::<f64>()
                };
                let mut last = 0.0;
                for len in [0.5e-3, 1e-3, 2e-3] {
                    let this = loss(&on(&spall(g, len, 0.4 * l, 20e-6)));
                    assert!(this > last, "{name} gear {which} length {len}");
                    last = this;
                }
                // Depth: a partial-width pit removes the contact whatever its depth; over the
                // whole width its depth is the deviation the pair must close.
                let shallow = on(&spall(g, 2e-3, 0.4 * l, 10e-6));
                let deep = on(&spall(g, 2e-3, 0.4 * l, 50e-6));
                assert_eq!(shallow.damaged, deep.damaged);
                let mut last_dev = 0.0;
                for depth in [10e-6, 20e-6, 50e-6] {
                    let e = on(&spall(g, 2e-3, l, depth));
                    let dev = e.deviation.iter().copied().fold(0.0, f64::max);
                    assert_eq!(dev, depth);
                    assert!(dev > last_dev);
                    last_dev = dev;
                    for (i, (h, d)) in e.healthy.iter().zip(&e.damaged).enumerate() {
                        assert_eq!(h.to_bits(), d.to_bits(), "after closing, the healthy pair");
                        assert!(e.deviation[i] == 0.0 || e.deviation[i] == depth);
                    }
                    assert!(e.deviation.contains(&0.0), "the pit is not the whole flank");
                }
            }
        }
    }

    #[test]
    fn stiffness_falls_near_the_tip_as_the_chip_grows() {
        let set = paper_set();
        for (name, m, g1, g2) in methods(&set) {
            let l = m.pair().face_width;
            for (which, g) in [(1, &g1), (2, &g2)] {
                let mut previous = m.engagement(None, None, 41).healthy;
                for h in [0.2e-3, 0.5e-3, 1e-3, 1.5e-3] {
                    let d = ToothDamage::Chip {
                        height: h,
                        width: 0.5 * l,
                    };
                    d.validate(g, l, "fault").unwrap();
                    let e = if which == 1 {
                        engagement_of(&m, Some(&d), None)
                    } else {
                        engagement_of(&m, None, Some(&d))
                    };
                    assert!(lower(&previous, &e.damaged), "{name} gear {which} chip {h}");
                    previous = e.damaged;
                }
                // A chip over the whole width leaves no width at the tip: the pair's stiffness
                // vanishes where that tooth's tip would touch (gear 1 at exit, gear 2 at entry).
                let d = ToothDamage::Chip {
                    height: 1e-3,
                    width: l,
                };
                let e = if which == 1 {
                    engagement_of(&m, Some(&d), None)
                } else {
                    engagement_of(&m, None, Some(&d))
                };
                let at_tip = if which == 1 {
                    *e.damaged.last().unwrap()
                } else {
                    e.damaged[0]
                };
                assert!(
                    at_tip < 1e-6 * e.healthy[20],
                    "{name} gear {which}: {at_tip}"
                );
            }
        }
    }

    #[test]
    fn a_missing_tooth_takes_its_pair_out_of_the_mesh() {
        let set = paper_set();
        for (name, m, _, _) in methods(&set) {
            let e = engagement_of(&m, None, Some(&ToothDamage::Missing));
            assert!(e.damaged.iter().all(|k| *k == 0.0));
            for i in 0..50 {
                let tau = 0.02 * i as f64 + 0.001;
                let healthy = m.mesh_stiffness(tau).0;
                let missing = m.damaged_mesh_stiffness(tau, 0, Some(&ToothDamage::Missing), None);
                let pair = m
                    .pair_compliance(m.pair().roll_start + tau * m.pair().base_pitch)
                    .stiffness();
                assert!(
                    (healthy - missing - pair).abs() < 1e-9 * healthy,
                    "{name} at {tau}"
                );
            }
            // The pair that entered a cycle later is not in contact at tau < 1: healthy.
            for tau in [0.1, 0.5, 0.9] {
                let k = m.damaged_mesh_stiffness(tau, 1, Some(&ToothDamage::Missing), None);
                assert_eq!(k.to_bits(), m.mesh_stiffness(tau).0.to_bits());
            }
        }
    }

    #[test]
    fn damaged_mesh_adds_the_pair_difference_over_its_engagement() {
        let set = paper_set();
        let m = sun_planet_method(&set);
        let d = crack(1.5e-3);
        let eps = m.pair().contact_ratio();
        for i in 0..60 {
            let tau = 3.0 - 1.0 + 3.0 * i as f64 / 60.0;
            let k = m.damaged_mesh_stiffness(tau, 3, Some(&d), None);
            let p = tau - 3.0;
            let expected = if (0.0..=eps).contains(&p) {
                let roll = m.pair().roll_start + p * m.pair().base_pitch;
                m.mesh_stiffness(tau).0 - m.pair_compliance(roll).stiffness()
                    + m.damaged_pair(roll, Some(&d), None).stiffness
            } else {
                m.mesh_stiffness(tau).0
            };
            assert!(
                (k - expected).abs() < 1e-9 * expected,
                "at {tau}: {k} vs {expected}"
            );
        }
    }

    #[test]
    fn each_rule_names_its_field() {
        let set = paper_set();
        let g = &set.sun;
        let l = set.sun_planet.face_width;
        let q_c = length_to_centreline(root_half_thickness(g), DEG45);
        let path_of = |d: ToothDamage| d.validate(g, l, "faults.sun").unwrap_err().path;
        let c = |length, angle, past, along_width| ToothDamage::Crack {
            length,
            angle,
            angle_past_centreline: past,
            along_width,
        };
        let u = CrackFront::Uniform;
        assert_eq!(path_of(c(-1e-3, DEG45, DEG45, u)), "faults.sun.length");
        assert_eq!(path_of(c(f64::NAN, DEG45, DEG45, u)), "faults.sun.length");
        assert_eq!(path_of(c(1e-3, 0.0, DEG45, u)), "faults.sun.angle");
        assert_eq!(path_of(c(1e-3, 2.0, DEG45, u)), "faults.sun.angle");
        // Reached from code, in SI: the rule gives the limit and the value in degrees too.
        let rule = c(1e-3, 2.0, DEG45, u).validate(g, l, "f").unwrap_err().rule;
        assert!(
            rule.contains("(0, 90] deg") && rule.contains("114.59"),
            "{rule}"
        );
        let rule = c(1e-3, DEG45, 2.0, u).validate(g, l, "f").unwrap_err().rule;
        assert!(rule.contains("[0, 90] deg"), "{rule}");
        assert_eq!(
            path_of(c(1e-3, DEG45, -0.1, u)),
            "faults.sun.angle_past_centreline"
        );
        assert_eq!(
            path_of(c(
                1e-3,
                DEG45,
                DEG45,
                CrackFront::Parabolic { width: 2.0 * l }
            )),
            "faults.sun.along_width.width"
        );
        assert_eq!(path_of(c(3.0 * q_c, DEG45, DEG45, u)), "faults.sun.length");
        // The second segment along the centreline: limited by the whole depth.
        assert_eq!(path_of(c(q_c + 10e-3, DEG45, 0.0, u)), "faults.sun.length");
        assert!(c(q_c + 0.1e-3, DEG45, DEG45, u).validate(g, l, "f").is_ok());
        let (lo, hi) = flank_radii(g);
        let s = |start_radius, length, width, depth| ToothDamage::Spall {
            start_radius,
            length,
            width,
            depth,
        };
        assert_eq!(
            path_of(s(lo - 1e-4, 1e-3, 1e-3, 1e-5)),
            "faults.sun.start_radius"
        );
        assert_eq!(
            path_of(s(hi + 1e-4, 1e-3, 1e-3, 1e-5)),
            "faults.sun.start_radius"
        );
        assert_eq!(path_of(s(lo, 50e-3, 1e-3, 1e-5)), "faults.sun.length");
        assert_eq!(path_of(s(lo, 1e-3, 2.0 * l, 1e-5)), "faults.sun.width");
        assert_eq!(path_of(s(lo, 1e-3, 1e-3, -1e-5)), "faults.sun.depth");
        assert_eq!(path_of(s(lo, 1e-3, 1e-3, 5e-3)), "faults.sun.depth");
        let chip = |height, width| ToothDamage::Chip { height, width };
        assert_eq!(path_of(chip(whole_depth(g), 1e-3)), "faults.sun.height");
        assert_eq!(path_of(chip(f64::INFINITY, 1e-3)), "faults.sun.height");
        assert_eq!(path_of(chip(1e-3, l + 1e-6)), "faults.sun.width");
        assert!(ToothDamage::Missing.validate(g, l, "f").is_ok());
        // The ring's flank runs from its tip out to its root; a pit there is checked on it.
        let ring = &set.ring;
        let (lo, hi) = flank_radii(ring);
        assert!(lo < hi && lo == ring.tip_radius);
        let pit = s(hi, 2e-3, 1e-3, 1e-5);
        assert!(pit.validate(ring, set.ring_planet.face_width, "f").is_ok());
        assert_eq!(
            s(lo + 1e-4, 2e-3, 1e-3, 1e-5)
                .validate(ring, set.ring_planet.face_width, "r")
                .unwrap_err()
                .path,
            "r.length"
        );
    }

    #[test]
    fn unchecked_damage_never_panics() {
        let set = paper_set();
        let bad = [f64::NAN, f64::INFINITY, -1.0, 1e3, 0.0];
        for (_, m, g1, _) in methods(&set) {
            for &x in &bad {
                let damages = [
                    ToothDamage::Crack {
                        length: x,
                        angle: x,
                        angle_past_centreline: x,
                        along_width: CrackFront::Parabolic { width: x },
                    },
                    crack(x),
                    ToothDamage::Spall {
                        start_radius: x,
                        length: x,
                        width: x,
                        depth: x,
                    },
                    spall(&g1, x, x, x),
                    ToothDamage::Chip {
                        height: x,
                        width: x,
                    },
                ];
                for d in damages {
                    let _ = d.validate(&g1, x, "f");
                    for roll in [f64::NAN, -1.0, m.pair().roll_start, 1.0] {
                        let p = m.damaged_pair(roll, Some(&d), Some(&d));
                        // Inside the path of contact a stiffness is never negative (outside
                        // it, where the contact is off the teeth, only no panic is asked).
                        if roll == m.pair().roll_start {
                            assert!(
                                p.stiffness.is_nan() || p.stiffness >= 0.0,
                                "{d:?} at {roll}: {p:?}"
                            );
                        }
                    }
                    let _ = m.damaged_mesh_stiffness(x, i64::MAX, Some(&d), None);
                    let _ = m.engagement(Some(&d), None, 3);
                }
            }
        }
    }

    /// The pair of Wu, Zuo and Parey (2008) (also used by Chen and Shao 2011 and Mohammed
    /// et al. 2013): z = 19 / 48, m = 3.2 mm, alpha = 20 deg, L = 16 mm, E = 2.068e11 Pa,
    /// nu = 0.3, standard teeth. Built as a planetary set (ring 115, two planets) for its
    /// sun-planet pair; Hertz, bending, shear and axial terms only, as in their model.
    fn wu_pair() -> (PlanetarySet, EnergyMethod) {
        let s = set_of(
            "[gear]\nmodule_mm = 3.2\nworking_center_distance_mm = 107.2\nyoungs_modulus_pa = 2.068e11\npoisson_ratio = 0.3\n[gear.sun]\nteeth = 19\nface_width_mm = 16.0\n[gear.planet]\nteeth = 48\nprofile_shift = 0.0\nface_width_mm = 16.0\n[gear.ring]\nteeth = 115\nface_width_mm = 16.0\n[planets]\ncount = 2\n",
        );
        let options = StiffnessOptions {
            foundation1: false,
            foundation2: false,
        };
        let m = EnergyMethod::new(
            &s.sun_planet,
            &s.sun,
            &s.planet,
            s.youngs_modulus,
            s.poisson_ratio,
            options,
        );
        (s, m)
    }

    /// The crack levels of Wu et al. (25 ... 100 % of the length that reaches the
    /// centreline at nu = 45 deg) on the 19-tooth pinion: measured losses of the pair
    /// stiffness and the mesh stiffness, printed for the documentation, with the
    /// qualitative findings of the papers checked (a loss growing with the crack, largest
    /// where the pinion tooth is loaded near its tip, i.e. at the end of the engagement).
    #[test]
    fn crack_levels_of_wu_zuo_parey_on_their_pair() {
        let (s, m) = wu_pair();
        let h_r = root_half_thickness(&s.sun);
        let q_c = length_to_centreline(h_r, DEG45);
        let healthy_mesh: Vec<f64> = (0..400)
            .map(|i| m.mesh_stiffness(i as f64 / 400.0).0)
            .collect();
        let mean_h = healthy_mesh.iter().sum::<f64>() / 400.0;
        eprintln!(
            "Wu pair: contact ratio {:.4}, h_r {:.4} mm, q_c {:.4} mm, healthy mesh min {:.4e} mean {:.4e} max {:.4e} N/m",
            m.pair().contact_ratio(),
            h_r * 1e3,
            q_c * 1e3,
            healthy_mesh.iter().copied().fold(f64::INFINITY, f64::min),
            mean_h,
            healthy_mesh.iter().copied().fold(0.0, f64::max)
        );
        let mut last = 0.0;
        for level in [0.25, 0.5, 0.75, 1.0] {
            let d = crack(level * q_c);
            d.validate(&s.sun, m.pair().face_width, "f").unwrap();
            let e = m.engagement(Some(&d), None, 201);
            // The mesh over the damaged pair's engagement and the cycles either side.
            let n = 600;
            let window: Vec<(f64, f64)> = (0..n)
                .map(|i| {
                    let tau = -1.0 + 3.0 * i as f64 / n as f64;
                    (
                        m.mesh_stiffness(tau).0,
                        m.damaged_mesh_stiffness(tau, 0, Some(&d), None),
                    )
                })
                .collect();
            let single_h = e.healthy[e.healthy.len() / 2];
            let single_d = e.damaged[e.damaged.len() / 2];
            let mean_loss = 1.0
                - window.iter().map(|w| w.1).sum::<f64>() / window.iter().map(|w| w.0).sum::<f64>();
            eprintln!(
                "crack {:>3.0} % ({:.3} mm): pair loss max {:.2} % mean {:.2} %, mid-engagement (single pair) {:.4e} -> {:.4e} N/m ({:.2} %), mesh mean over 3 cycles -{:.2} %",
                level * 100.0,
                level * q_c * 1e3,
                100.0 * e.max_relative_loss(),
                100.0 * e.mean_relative_loss(),
                single_h,
                single_d,
                100.0 * (1.0 - single_d / single_h),
                100.0 * mean_loss
            );
            assert!(e.mean_relative_loss() > last);
            last = e.mean_relative_loss();
            // The loss is largest where the pinion is loaded at its tip (exit), smallest at entry.
            let first = 1.0 - e.damaged[0] / e.healthy[0];
            let end = 1.0 - e.damaged[200] / e.healthy[200];
            assert!(end > first, "level {level}: entry {first} exit {end}");
        }
    }

    /// The parabolic front's [`CRACK_SLICES`] slices against a 2000-slice sum (the same
    /// sections): the midpoint rule in z is within 5e-4 of the converged beam compliance.
    #[test]
    fn parabolic_front_slices_are_converged() {
        let set = paper_set();
        let (g, l) = (&set.sun, set.sun_planet.face_width);
        let beam = ToothBeam::new(g, set.youngs_modulus, set.poisson_ratio, l);
        let h_r = beam.root_half_thickness();
        let q0 = length_to_centreline(h_r, DEG45);
        for frac in [0.2, 0.7] {
            let rc = g.base_radius + frac * (g.tip_radius - g.base_radius);
            let healthy = beam.compliance(rc);
            let front = CrackFront::Parabolic { width: l };
            let crack = RootCrack {
                length: q0,
                angle: DEG45,
                angle_past_centreline: 0.7,
                along_width: front,
            };
            let ours = crack.beam_compliance(&beam, rc, &healthy, l, l);
            let n = 2000;
            let dz = l / n as f64;
            let k: f64 = (0..n)
                .map(|i| {
                    let q = parabolic_crack_length(q0, (i as f64 + 0.5) * dz, l);
                    let h_q = crack_tip_offset(h_r, q, DEG45, 0.7);
                    dz / beam.cracked_compliance(rc, h_q).total()
                })
                .sum();
            let converged = l / k;
            assert!(
                (ours / converged - 1.0).abs() < 5e-4,
                "{ours:e} vs {converged:e}"
            );
            assert!(ours > 1.5 * healthy.total());
        }
    }

    /// Damage on both teeth of one pair: each loss adds to the other's.
    #[test]
    fn damage_on_both_teeth_adds_up() {
        let set = paper_set();
        let m = sun_planet_method(&set);
        let l = m.pair().face_width;
        let cracked = crack(1.5e-3);
        let chipped = ToothDamage::Chip {
            height: 1e-3,
            width: 0.5 * l,
        };
        let pitted = spall(&set.planet, 2e-3, 0.3 * l, 20e-6);
        for other in [chipped, pitted] {
            let one = engagement_of(&m, Some(&cracked), None).damaged;
            let two = engagement_of(&m, None, Some(&other)).damaged;
            let both = engagement_of(&m, Some(&cracked), Some(&other)).damaged;
            for i in 0..both.len() {
                assert!(both[i] <= one[i] && both[i] <= two[i], "{other:?} at {i}");
            }
            assert!(lower(&one, &both) && lower(&two, &both));
        }
        // A pit over the whole width beside a crack: the deviation, and the cracked pair.
        let full = spall(&set.planet, 2e-3, l, 20e-6);
        let e = engagement_of(&m, Some(&cracked), Some(&full));
        let alone = engagement_of(&m, Some(&cracked), None);
        assert_eq!(e.damaged, alone.damaged);
        assert!(e.deviation.contains(&20e-6) && e.deviation.contains(&0.0));
    }
}
