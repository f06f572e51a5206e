//! Damaged teeth in the meshes: which pair of which mesh holds a damaged tooth, and that
//! pair's stiffness while it is in contact.
//!
//! The healthy mesh stiffness k(tau) of a mesh is the sum over the pairs in contact
//! (`epicycle_gear::stiffness`). A damaged tooth changes one pair: the one that holds it,
//! which enters contact at tau = entry + j P (P = z_s, z_p or z_r cycles: the tooth's own
//! kinematic period, [`epicycle_gear::tooth_engagements`]) and stays for a
//! contact ratio of cycles. While it is in contact, at u = tau - entry (mod P) cycles since
//! its entry,
//!
//!   F = (k(tau) - k_h(u)) delta + k_d(u) max(delta - e(u), 0)
//!
//! with k_h the healthy pair's stiffness, k_d the damaged pair's and e(u) the profile
//! deviation the pair must close first (a spall over the whole face width). Written as a
//! stiffness, k_eff = k(tau) + (k_d - k_h)(u) - k_d(u) min(e, delta) / delta for delta > 0,
//! never below zero (the Fourier model's ringing at the pair changes is not in k_h). A
//! sun or ring tooth acts on every planet's mesh in turn, a planet tooth on both meshes of
//! its planet (a spall only on the mesh of its flank).

use epicycle_gear::{
    CrackFront as GearCrackFront, EnergyMethod, Engagement, Memo, MeshPhases, MeshSide,
    PlanetarySet, ToothDamage, ToothEngagement, ToothOf, ring_planet_method, sun_phase0,
    sun_planet_method, tooth_engagements,
};
use epicycle_params::{BearingFault, CrackFront, FaultyGear, FieldError, Flank, GearFault, Mesh};
use serde::Serialize;

/// The damaged pairs' engagements of the last 32 faults computed in this process (some
/// 10 kB each), keyed by the pair's model, the damage and the sample count: a series of
/// runs with the same faults (speeds, loads, seeds) computes each once, as
/// [`epicycle_gear::mesh_stiffness`] does the healthy stiffness.
static ENGAGEMENTS: Memo<Engagement> = Memo::new(32);

/// Samples per mesh cycle of a damaged pair's tables (at most).
const ENGAGEMENT_SAMPLES_PER_CYCLE: usize = 192;

/// A damaged pair on one mesh: when it is in contact and how its stiffness differs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DamagedPair {
    /// When the pair holding the damaged tooth is in contact.
    pub engagement: ToothEngagement,
    /// Cycles in contact after each entry (the contact ratio).
    span: f64,
    /// Samples per cycle of the tables below.
    per_cycle: f64,
    /// k_d - k_h at u = i / per_cycle [N/m].
    delta: Vec<f64>,
    /// k_d [N/m] (only with a deviation).
    damaged: Vec<f64>,
    /// e [m] (empty: none).
    deviation: Vec<f64>,
}

impl DamagedPair {
    /// From the damaged pair's engagement tables: positions u_i = i / `per_cycle` cycles
    /// from 0 to the contact ratio `span`, the healthy and damaged pair stiffness and the
    /// deviation at each.
    pub fn new(
        engagement: ToothEngagement,
        span: f64,
        per_cycle: f64,
        healthy: &[f64],
        damaged: &[f64],
        deviation: &[f64],
    ) -> Self {
        let delta = damaged.iter().zip(healthy).map(|(d, h)| d - h).collect();
        let has_deviation = deviation.iter().any(|e| *e > 0.0);
        Self {
            engagement,
            span,
            per_cycle,
            delta,
            damaged: if has_deviation {
                damaged.to_vec()
            } else {
                Vec::new()
            },
            deviation: if has_deviation {
                deviation.to_vec()
            } else {
                Vec::new()
            },
        }
    }

    /// Linear interpolation in a table at `x` samples.
    #[inline(always)]
    fn lerp(v: &[f64], i: usize, f: f64) -> f64 {
        match (v.get(i), v.get(i + 1)) {
            (Some(a), Some(b)) => a + f * (b - a),
            (Some(a), None) => *a,
            _ => 0.0,
        }
    }

    /// The change of the mesh stiffness at mesh position `tau` [cycles] and deflection
    /// `delta` [m] (zero while the pair is out of contact) [N/m].
    #[inline(always)]
    pub fn correction(&self, tau: f64, delta: f64) -> f64 {
        let u = self.engagement.since_entry(tau);
        if u >= self.span {
            return 0.0;
        }
        let x = u * self.per_cycle;
        let i = x as usize;
        let f = x - i as f64;
        let dk = Self::lerp(&self.delta, i, f);
        if self.deviation.is_empty() || delta <= 0.0 {
            return dk;
        }
        let e = Self::lerp(&self.deviation, i, f);
        if e <= 0.0 {
            return dk;
        }
        dk - Self::lerp(&self.damaged, i, f) * e.min(delta) / delta
    }

    /// The damaged pair's stiffness change k_d - k_h over one engagement: (u [cycles],
    /// change [N/m]).
    pub fn change(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.delta
            .iter()
            .enumerate()
            .map(|(i, d)| (i as f64 / self.per_cycle, *d))
    }
}

/// The damaged pairs of one planet's meshes.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct PlanetFaults {
    /// On its sun-planet mesh.
    pub sun: Vec<DamagedPair>,
    /// On its ring-planet mesh.
    pub ring: Vec<DamagedPair>,
}

/// The gear crate's damage (SI) of a parameter-file fault on a pair of face width
/// `face_width` [m].
pub fn damage_of(f: &GearFault, face_width: f64) -> ToothDamage {
    let mm = 1e-3;
    match f {
        GearFault::Crack(c) => ToothDamage::Crack {
            length: c.length_mm * mm,
            angle: c.angle_deg.to_radians(),
            angle_past_centreline: c
                .angle_past_centreline_deg
                .unwrap_or(c.angle_deg)
                .to_radians(),
            along_width: match c.front {
                CrackFront::Uniform => GearCrackFront::Uniform,
                CrackFront::Parabolic => GearCrackFront::Parabolic {
                    width: c.front_width_mm.map_or(face_width, |w| w * mm),
                },
            },
        },
        GearFault::Spall(s) => ToothDamage::Spall {
            start_radius: s.start_radius_mm * mm,
            length: s.length_mm * mm,
            width: s.width_mm * mm,
            depth: s.depth_mm * mm,
        },
        GearFault::Chip(c) => ToothDamage::Chip {
            height: c.height_mm * mm,
            width: c.width_mm.map_or(face_width, |w| w * mm),
        },
        GearFault::Missing(_) => ToothDamage::Missing,
    }
}

/// The parameter file's name of a field of [`ToothDamage`] (in SI) in a rule's path.
fn parameter_path(path: &str) -> String {
    let Some((head, field)) = path.rsplit_once('.') else {
        return path.to_string();
    };
    let head = head.strip_suffix(".along_width").unwrap_or(head);
    let name = match field {
        "length" => "length_mm",
        "angle" => "angle_deg",
        "angle_past_centreline" => "angle_past_centreline_deg",
        "width" if path.ends_with("along_width.width") => "front_width_mm",
        "start_radius" => "start_radius_mm",
        "width" => "width_mm",
        "depth" => "depth_mm",
        "height" => "height_mm",
        other => other,
    };
    format!("{head}.{name}")
}

/// Check a fault against the damaged gear's geometry (a crack through the tooth, a pit off
/// the flank, a chip deeper than the tooth); the rule names the parameter file's field.
pub fn check_gear_fault(set: &PlanetarySet, f: &GearFault, path: &str) -> Result<(), FieldError> {
    let gear = match f.location().gear {
        FaultyGear::Sun => &set.sun,
        FaultyGear::Planet => &set.planet,
        FaultyGear::Ring => &set.ring,
    };
    if let GearFault::Crack(c) = f
        && c.front == CrackFront::Uniform
        && c.front_width_mm.is_some()
    {
        return Err(FieldError::new(
            format!("{path}.front_width_mm"),
            "a uniform crack runs across the whole face width".to_string(),
            "leave `front_width_mm` out, or set `front = \"parabolic\"` for a crack that runs out across part of the width",
        ));
    }
    let face_width = set.sun_planet.face_width.min(set.ring_planet.face_width);
    damage_of(f, face_width)
        .validate(gear, face_width, path)
        .map_err(|e| FieldError::new(parameter_path(&e.path), e.rule, e.help))
}

/// The meshes a fault acts on, each with whether the damaged tooth is gear 1 of that
/// mesh's pair (sun-planet: sun, planet; ring-planet: planet, ring).
pub fn damaged_meshes(f: &GearFault) -> Vec<(MeshSide, bool)> {
    [MeshSide::Sun, MeshSide::Ring]
        .into_iter()
        .filter_map(|side| acts_on(f, side).map(|g1| (side, g1)))
        .collect()
}

/// Which meshes a fault acts on, with the damage on gear 1 or gear 2 of that mesh's pair
/// (sun-planet: sun, planet; ring-planet: planet, ring).
fn acts_on(f: &GearFault, side: MeshSide) -> Option<bool> {
    let at = f.location();
    let flank_ok = match f {
        GearFault::Spall(s) if at.gear == FaultyGear::Planet => match side {
            MeshSide::Sun => s.flank == Flank::Sun,
            MeshSide::Ring => s.flank == Flank::Ring,
        },
        _ => true,
    };
    if !flank_ok {
        return None;
    }
    match (at.gear, side) {
        (FaultyGear::Sun, MeshSide::Sun) => Some(true),
        (FaultyGear::Planet, MeshSide::Sun) => Some(false),
        (FaultyGear::Planet, MeshSide::Ring) => Some(true),
        (FaultyGear::Ring, MeshSide::Ring) => Some(false),
        _ => None,
    }
}

/// The damaged pairs of every planet for the `[[gear_faults]]` `faults` on meshes of the
/// parameters `mesh` (empty without faults).
pub(crate) fn planet_faults(
    set: &PlanetarySet,
    phases: &MeshPhases,
    faults: &[GearFault],
    mesh: &Mesh,
) -> Result<Vec<PlanetFaults>, FieldError> {
    if faults.is_empty() {
        return Ok(Vec::new());
    }
    let sun_method = sun_planet_method(set);
    let ring_method = ring_planet_method(set, mesh.internal_foundation);
    let mut out = vec![PlanetFaults::default(); set.planet_count()];
    for (i, f) in faults.iter().enumerate() {
        let path = format!("gear_faults.{i}");
        let constant = [
            (
                mesh.sun_planet_stiffness_n_per_m,
                "sun_planet",
                MeshSide::Sun,
            ),
            (
                mesh.ring_planet_stiffness_n_per_m,
                "ring_planet",
                MeshSide::Ring,
            ),
        ];
        for (k, name, side) in constant {
            if k.is_some() && acts_on(f, side).is_some() {
                return Err(FieldError::new(
                    &path,
                    format!(
                        "a tooth fault needs the energy-method mesh stiffness, but \
                         `mesh.{name}_stiffness_n_per_m` replaces it by a constant"
                    ),
                    format!("remove `mesh.{name}_stiffness_n_per_m` or this fault"),
                ));
            }
        }
        check_gear_fault(set, f, &path)?;
        let at = f.location();
        let of = match at.gear {
            FaultyGear::Sun => ToothOf::Sun,
            FaultyGear::Planet => ToothOf::Planet(at.planet as usize - 1),
            FaultyGear::Ring => ToothOf::Ring,
        };
        for (side, on_gear1) in damaged_meshes(f) {
            let method: &EnergyMethod = match side {
                MeshSide::Sun => &sun_method,
                MeshSide::Ring => &ring_method,
            };
            let damage = damage_of(f, method.pair().face_width);
            let (d1, d2) = match on_gear1 {
                true => (Some(&damage), None),
                false => (None, Some(&damage)),
            };
            let span = method.pair().contact_ratio();
            // One pair's stiffness is smooth over its engagement but for the edges of a pit
            // or chip: a few hundred samples interpolate it to well within the energy
            // method's own accuracy, and keep a run's set-up short.
            let per_cycle = mesh
                .samples_per_cycle
                .clamp(16, ENGAGEMENT_SAMPLES_PER_CYCLE);
            let samples = (span * per_cycle as f64).ceil() as usize + 1;
            let key = format!("{method:?}\n{d1:?}\n{d2:?}\n{samples}");
            let e = ENGAGEMENTS.get_or_compute(key, || method.engagement(d1, d2, samples));
            let (healthy, damaged, deviation) = (e.healthy, e.damaged, e.deviation);
            // Positions i span / (samples - 1): that many samples per cycle.
            let per_cycle = (samples - 1) as f64 / span;
            let engagements = tooth_engagements(set, phases, of, at.tooth);
            for eng in engagements.into_iter().filter(|e| e.mesh == side) {
                let pair = DamagedPair::new(eng, span, per_cycle, &healthy, &damaged, &deviation);
                let planet = &mut out[eng.planet];
                match side {
                    MeshSide::Sun => planet.sun.push(pair),
                    MeshSide::Ring => planet.ring.push(pair),
                }
            }
        }
    }
    Ok(out)
}

/// Mesh cycles over which [`load_path_gap`] looks for an instant without a load path: the
/// pattern of missing teeth repeats after the least common multiple of the damaged gears'
/// tooth counts, which for three gears can exceed this; beyond it the check is not made.
pub(crate) const LOAD_PATH_HORIZON_CYCLES: u64 = 200_000;

/// Mesh positions sampled per cycle by [`load_path_gap`].
const LOAD_PATH_SAMPLES_PER_CYCLE: u64 = 64;

/// The first mesh position (cycles of the mesh, from zero planet rotation) at which the
/// missing teeth among `faults` leave no planet with a tooth pair in contact on both of its
/// meshes, so that nothing carries torque from the sun to the carrier; `None` when every
/// instant has one (always without missing teeth).
///
/// In rigid kinematics every planet turns alike relative to the carrier, so its sun-mesh
/// position is `sun_phase0(n) + x` and its ring-mesh position that plus `ring_sun`, over
/// one common `x`. Pairs enter contact at whole mesh positions (the engagements of
/// [`tooth_engagements`]) and stay for a contact ratio of cycles; a pair is lost when
/// it holds a missing tooth of either gear. A planet carries load at `x` only when its
/// sun mesh and its ring mesh each have a pair left in contact. Cracks, spalls and chips
/// weaken a pair but leave it in contact, so only missing teeth count. Checked at 64
/// positions per cycle over one period of the missing teeth's pattern (at most
/// [`LOAD_PATH_HORIZON_CYCLES`]).
pub(crate) fn load_path_gap(
    set: &PlanetarySet,
    phases: &MeshPhases,
    faults: &[GearFault],
) -> Option<f64> {
    let missing: Vec<&GearFault> = faults
        .iter()
        .filter(|f| matches!(f, GearFault::Missing(_)))
        .collect();
    if missing.is_empty() {
        return None;
    }
    let planets = set.planet_count();
    // Engagements of the missing teeth, per planet and mesh (0: sun, 1: ring).
    let mut lost: Vec<[Vec<ToothEngagement>; 2]> = vec![[Vec::new(), Vec::new()]; planets];
    let mut period: u64 = 1;
    for f in &missing {
        let at = f.location();
        let (of, z) = match at.gear {
            FaultyGear::Sun => (ToothOf::Sun, set.sun.teeth),
            FaultyGear::Planet => (ToothOf::Planet(at.planet as usize - 1), set.planet.teeth),
            FaultyGear::Ring => (ToothOf::Ring, set.ring.teeth),
        };
        period = lcm(period, u64::from(z)).min(LOAD_PATH_HORIZON_CYCLES);
        for e in tooth_engagements(set, phases, of, at.tooth) {
            let side = usize::from(e.mesh == MeshSide::Ring);
            lost[e.planet][side].push(e);
        }
    }
    let span = [
        set.sun_planet.contact_ratio(),
        set.ring_planet.contact_ratio(),
    ];
    // Whether a pair in contact at mesh position `tau` on `side` of planet `n` holds no
    // missing tooth: the pairs in contact entered at the whole positions in
    // (tau - span, tau].
    let intact = |n: usize, side: usize, tau: f64| {
        let newest = tau.floor();
        let pairs = span[side].ceil() as usize + 1;
        (0..pairs).map(|j| newest - j as f64).any(|c| {
            tau - c < span[side]
                && !lost[n][side].iter().any(|e| {
                    let u = e.since_entry(c);
                    u < 0.5 || u > e.period - 0.5
                })
        })
    };
    let sun0: Vec<f64> = (0..planets).map(|n| sun_phase0(phases, n)).collect();
    (0..period * LOAD_PATH_SAMPLES_PER_CYCLE)
        .map(|i| i as f64 / LOAD_PATH_SAMPLES_PER_CYCLE as f64)
        .find(|&x| {
            !(0..planets)
                .any(|n| intact(n, 0, sun0[n] + x) && intact(n, 1, sun0[n] + phases.ring_sun + x))
        })
}

fn lcm(a: u64, b: u64) -> u64 {
    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    if a == 0 || b == 0 {
        return a.max(b);
    }
    a / gcd(a, b) * b
}

/// The sun-bearing defects of the `[[bearing_faults]]` `faults` (SI), in their order.
pub(crate) fn bearing_defects(faults: &[BearingFault]) -> Vec<crate::bearing::BearingDefect> {
    use crate::bearing::{BearingDefect, BearingDefectKind as Kind, DefectProfile as Profile};
    use epicycle_params::{BearingDefectKind, DefectProfile};
    faults
        .iter()
        .map(|f| {
            let kind = match f.kind {
                BearingDefectKind::OuterRace => Kind::OuterRace,
                BearingDefectKind::InnerRace => Kind::InnerRace,
                BearingDefectKind::RollingElement => Kind::RollingElement,
            };
            let profile = match f.profile {
                DefectProfile::Rectangular => Profile::Rectangular,
                DefectProfile::Ramped => Profile::Ramped {
                    entry: f.entry_fraction,
                    exit: f.exit_fraction,
                },
            };
            // The file counts balls from 1.
            let ball = (f.ball as usize).saturating_sub(1);
            BearingDefect::from_mm_deg(kind, ball, f.angle_deg, f.width_mm, f.depth_mm, profile)
        })
        .collect()
}

/// The parameter file's name of a field of [`crate::bearing::BearingDefect`] in a rule's
/// path (`bearing_faults.0.width` -> `bearing_faults.0.width_mm`).
pub(crate) fn bearing_parameter_path(path: &str) -> String {
    let Some((head, field)) = path.rsplit_once('.') else {
        return path.to_string();
    };
    let name = match field {
        "angle" => "angle_deg",
        "width" => "width_mm",
        "depth" => "depth_mm",
        "profile" => "exit_fraction",
        other => other,
    };
    format!("{head}.{name}")
}
