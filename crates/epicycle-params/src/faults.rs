//! The gearbox's own faults: damaged gear teeth (`[[gear_faults]]`) and local defects of
//! the sun bearing (`[[bearing_faults]]`).
//!
//! Each entry is one damage with its severity in the units a user measures it in (mm,
//! deg). The gear crate turns a tooth fault into the stiffness of that tooth's pairs
//! (potential energy method), the planetary model applies it while that tooth is in mesh;
//! the bearing model subtracts a defect's depth from the deflection of a ball over it.
//! `epicycle faults` lists the kinds and their fields.
//!
//! Teeth are numbered from 0 in the order they come into mesh: sun and ring teeth with
//! planet 1, planet teeth with the sun; tooth 0 is the one nearest the pitch point of that
//! mesh at the start of the run.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Which gear carries a damaged tooth.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FaultyGear {
    /// The sun: the tooth meets every planet in turn, once per sun revolution relative to
    /// the carrier each.
    #[default]
    Sun,
    /// One planet (`planet = n`): the tooth meets the sun on one flank and the ring on the
    /// other, once per planet revolution relative to the carrier each.
    Planet,
    /// The ring: the tooth meets every planet in turn, once per carrier revolution each.
    Ring,
}

impl FaultyGear {
    /// Every gear, in the order of the parameter file's documentation.
    pub const ALL: [FaultyGear; 3] = [FaultyGear::Sun, FaultyGear::Planet, FaultyGear::Ring];

    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            FaultyGear::Sun => "sun",
            FaultyGear::Planet => "planet",
            FaultyGear::Ring => "ring",
        }
    }
}

/// The flank of a planet tooth a spall is on.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Flank {
    /// The flank loaded by the sun mesh (for sun and ring teeth: their only loaded flank).
    #[default]
    Sun,
    /// The flank loaded by the ring mesh.
    Ring,
}

/// How a root crack's length varies along the face width.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CrackFront {
    /// The same length across the face width covered by the crack.
    #[default]
    Uniform,
    /// Longest at one face edge, falling to zero as the square root of the distance from
    /// the crack's end across the covered width (Chen and Shao 2011).
    Parabolic,
}

/// Where a damaged tooth is: the gear, the planet (for planet teeth) and the tooth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToothLocation {
    /// "sun", "planet" or "ring".
    pub gear: FaultyGear,
    /// For a planet tooth: the planet, 1 to N (ignored for sun and ring teeth).
    #[serde(default = "first_planet")]
    pub planet: u32,
    /// The tooth, 0 to z - 1, in the order the teeth come into mesh (see the module).
    #[serde(default)]
    pub tooth: u32,
}

fn first_planet() -> u32 {
    1
}

/// A root crack (Tian 2004; Wu, Zuo and Parey 2008; Chen and Shao 2011).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crack {
    /// The damaged tooth's gear.
    pub gear: FaultyGear,
    /// Its planet, 1 to N (planet teeth only).
    #[serde(default = "first_planet")]
    pub planet: u32,
    /// The tooth, 0 to z - 1.
    #[serde(default)]
    pub tooth: u32,
    /// Crack length q from its start on the tension-side root, at the deepest face edge
    /// [mm].
    pub length_mm: f64,
    /// Angle nu between the crack and the tooth centreline [deg]. Default 45.
    #[serde(default = "default_crack_angle")]
    pub angle_deg: f64,
    /// Angle of the crack's second segment, once it has passed the centreline [deg];
    /// absent: the same as `angle_deg`.
    #[serde(default)]
    pub angle_past_centreline_deg: Option<f64>,
    /// How the length varies along the face width: "uniform" or "parabolic".
    #[serde(default)]
    pub front: CrackFront,
    /// Face width the crack runs along from the deepest edge [mm]; absent: all of it.
    #[serde(default)]
    pub front_width_mm: Option<f64>,
}

fn default_crack_angle() -> f64 {
    45.0
}

/// A spall or pit on a flank (Chaari et al. 2008).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spall {
    /// The damaged tooth's gear.
    pub gear: FaultyGear,
    /// Its planet, 1 to N (planet teeth only).
    #[serde(default = "first_planet")]
    pub planet: u32,
    /// The tooth, 0 to z - 1.
    #[serde(default)]
    pub tooth: u32,
    /// For a planet tooth, the flank: "sun" or "ring" (sun and ring teeth: "sun", their
    /// loaded flank).
    #[serde(default)]
    pub flank: Flank,
    /// Radius of the pit's edge nearer the root, on the involute flank [mm].
    pub start_radius_mm: f64,
    /// Extent of the pit along the profile, towards the tip [mm].
    pub length_mm: f64,
    /// Extent along the face width [mm].
    pub width_mm: f64,
    /// Depth [mm]: deeper than the elastic approach over the whole face width, the pair
    /// loses contact on the pit.
    pub depth_mm: f64,
}

/// A chipped tooth: a plane through the tooth cuts off a corner at the tip.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chip {
    /// The damaged tooth's gear.
    pub gear: FaultyGear,
    /// Its planet, 1 to N (planet teeth only).
    #[serde(default = "first_planet")]
    pub planet: u32,
    /// The tooth, 0 to z - 1.
    #[serde(default)]
    pub tooth: u32,
    /// Tip height lost at the chipped face edge [mm], falling linearly to zero across the
    /// chipped width.
    pub height_mm: f64,
    /// Chipped extent along the face width [mm]; absent: all of it (a broken tip, which
    /// shortens the path of contact on that tooth).
    #[serde(default)]
    pub width_mm: Option<f64>,
}

/// A missing (broken-off) tooth: no stiffness while it would be in mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Missing {
    /// The gear.
    pub gear: FaultyGear,
    /// Its planet, 1 to N (planet teeth only).
    #[serde(default = "first_planet")]
    pub planet: u32,
    /// The tooth, 0 to z - 1.
    #[serde(default)]
    pub tooth: u32,
}

/// One damaged tooth (`[[gear_faults]]`, `kind = "crack" | "spall" | "chip" | "missing"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum GearFault {
    /// A root crack.
    Crack(Crack),
    /// A spall or pit on a flank.
    Spall(Spall),
    /// A chipped tip.
    Chip(Chip),
    /// A missing tooth.
    Missing(Missing),
}

impl GearFault {
    /// The kinds, with the name in the parameter file and a line on each.
    pub const KINDS: [(&'static str, &'static str); 4] = [
        (
            "crack",
            "root crack on the tension side: length, angle, front along the width",
        ),
        (
            "spall",
            "spall or pit on a flank: start radius, length, width, depth",
        ),
        (
            "chip",
            "chipped tip: height lost at one face edge, chipped width",
        ),
        ("missing", "missing tooth: no stiffness over its engagement"),
    ];

    /// The kind's name in the parameter file.
    pub fn kind(&self) -> &'static str {
        match self {
            GearFault::Crack(_) => "crack",
            GearFault::Spall(_) => "spall",
            GearFault::Chip(_) => "chip",
            GearFault::Missing(_) => "missing",
        }
    }

    /// Where the damaged tooth is.
    pub fn location(&self) -> ToothLocation {
        let (gear, planet, tooth) = match self {
            GearFault::Crack(f) => (f.gear, f.planet, f.tooth),
            GearFault::Spall(f) => (f.gear, f.planet, f.tooth),
            GearFault::Chip(f) => (f.gear, f.planet, f.tooth),
            GearFault::Missing(f) => (f.gear, f.planet, f.tooth),
        };
        ToothLocation {
            gear,
            // A sun or ring tooth belongs to no planet: one value, so that equal faults
            // compare (and name) equal.
            planet: if gear == FaultyGear::Planet {
                planet
            } else {
                1
            },
            tooth,
        }
    }

    /// The size and every other field that sets the damage, for run names: `1.5mm`
    /// (a crack's length, then `-30deg` for an angle other than 45 deg, `-past60deg` for
    /// a second segment's angle, `-parabolic` and `-front5.0mm` for its front),
    /// `0.2x1.0x5.0mm-r20.5mm` (a spall's depth, length and width and its start radius,
    /// `-ringflank` on a planet's ring flank), `0.5mm` (a chip's height, `-w4.0mm` for a
    /// chipped width), empty for a missing tooth. Two faults that differ in any field
    /// have different words.
    fn size(&self) -> String {
        match self {
            GearFault::Crack(c) => {
                let mut w = format!("{:?}mm", c.length_mm);
                if c.angle_deg != default_crack_angle() {
                    w += &format!("-{:?}deg", c.angle_deg);
                }
                if let Some(a) = c.angle_past_centreline_deg {
                    w += &format!("-past{a:?}deg");
                }
                if c.front == CrackFront::Parabolic {
                    w += "-parabolic";
                }
                if let Some(f) = c.front_width_mm {
                    w += &format!("-front{f:?}mm");
                }
                w
            }
            GearFault::Spall(s) => {
                let mut w = format!(
                    "{:?}x{:?}x{:?}mm-r{:?}mm",
                    s.depth_mm, s.length_mm, s.width_mm, s.start_radius_mm
                );
                if s.gear == FaultyGear::Planet && s.flank == Flank::Ring {
                    w += "-ringflank";
                }
                w
            }
            GearFault::Chip(c) => match c.width_mm {
                Some(width) => format!("{:?}mm-w{width:?}mm", c.height_mm),
                None => format!("{:?}mm", c.height_mm),
            },
            GearFault::Missing(_) => String::new(),
        }
    }
}

impl fmt::Display for ToothLocation {
    /// `sun-t3`, `planet2-t0`, `ring-t40`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.gear {
            FaultyGear::Planet => write!(f, "planet{}-t{}", self.planet, self.tooth),
            g => write!(f, "{}-t{}", g.name(), self.tooth),
        }
    }
}

impl fmt::Display for GearFault {
    /// The fault in a run name: `sun-t0-crack-1.5mm`, `planet2-t4-missing`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let size = self.size();
        write!(f, "{}-{}", self.location(), self.kind())?;
        if !size.is_empty() {
            write!(f, "-{size}")?;
        }
        Ok(())
    }
}

/// Where on the sun bearing a local defect is.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BearingDefectKind {
    /// On the outer race, fixed in the housing: struck at BPFO.
    #[default]
    OuterRace,
    /// On the inner race, turning with the sun shaft: struck at BPFI.
    InnerRace,
    /// On one rolling element: strikes both races, at twice BSF.
    RollingElement,
}

impl BearingDefectKind {
    /// Every kind.
    pub const ALL: [BearingDefectKind; 3] = [
        BearingDefectKind::OuterRace,
        BearingDefectKind::InnerRace,
        BearingDefectKind::RollingElement,
    ];

    /// The name in the parameter file.
    pub fn name(self) -> &'static str {
        match self {
            BearingDefectKind::OuterRace => "outer-race",
            BearingDefectKind::InnerRace => "inner-race",
            BearingDefectKind::RollingElement => "rolling-element",
        }
    }
}

/// How deep a rolling element sinks along a defect.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DefectProfile {
    /// The full depth at once over the whole width (a sharp-edged pit).
    #[default]
    Rectangular,
    /// The depth reached gradually at entry and left over a shorter stretch at exit
    /// (Sawalhi and Randall 2008), over `entry_fraction` and `exit_fraction` of the width.
    Ramped,
}

/// A local defect of the sun bearing (`[[bearing_faults]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BearingFault {
    /// "outer-race", "inner-race" or "rolling-element".
    pub kind: BearingDefectKind,
    /// Angle of the defect's centre [deg]: on the outer race in the fixed frame,
    /// counter-clockwise from the x axis (270: at the bottom, in the load zone of the
    /// weight); on the inner race from the x axis at zero shaft angle; on a rolling
    /// element, on the ball at zero spin angle. Default 270.
    #[serde(default = "default_defect_angle")]
    pub angle_deg: f64,
    /// The damaged rolling element, 1 to N_b (rolling-element defects only).
    #[serde(default = "first_planet")]
    pub ball: u32,
    /// Circumferential extent of the defect [mm].
    pub width_mm: f64,
    /// Depth [mm]; a ball sinks at most as deep as its curvature over the width allows.
    pub depth_mm: f64,
    /// "rectangular" or "ramped".
    #[serde(default)]
    pub profile: DefectProfile,
    /// Ramped profile: fraction of the width over which the ball sinks in [-]. Default
    /// 0.5.
    #[serde(default = "default_entry")]
    pub entry_fraction: f64,
    /// Ramped profile: fraction of the width over which it rises back, at the far edge
    /// where it strikes [-]. Default 0.1.
    #[serde(default = "default_exit")]
    pub exit_fraction: f64,
}

fn default_entry() -> f64 {
    0.5
}

fn default_exit() -> f64 {
    0.1
}

fn default_defect_angle() -> f64 {
    270.0
}

impl fmt::Display for BearingFault {
    /// The defect in a run name: `outer-race-0.5x0.05mm` (width x depth), with `-ball3`
    /// for a rolling element, `-at180deg` for an angle other than 270 deg and `-ramped`
    /// (`-ramped0.3-0.2` for entry and exit fractions other than 0.5 and 0.1) for a ramped
    /// profile: two defects that differ in any field have different names.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.kind.name())?;
        if self.kind == BearingDefectKind::RollingElement {
            write!(f, "-ball{}", self.ball)?;
        }
        write!(f, "-{:?}x{:?}mm", self.width_mm, self.depth_mm)?;
        if self.angle_deg != default_defect_angle() {
            write!(f, "-at{:?}deg", self.angle_deg)?;
        }
        if self.profile == DefectProfile::Ramped {
            write!(f, "-ramped")?;
            if self.entry_fraction != default_entry() || self.exit_fraction != default_exit() {
                write!(f, "{:?}-{:?}", self.entry_fraction, self.exit_fraction)?;
            }
        }
        Ok(())
    }
}

/// A list of faults in a name: `healthy`, or the faults joined by `+`.
pub fn faults_name<T: fmt::Display>(faults: &[T]) -> String {
    if faults.is_empty() {
        return "healthy".into();
    }
    faults
        .iter()
        .map(|f| f.to_string())
        .collect::<Vec<_>>()
        .join("+")
}

/// One field of a fault kind, for `epicycle faults`: what a user writes in the entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultField {
    /// The key.
    pub name: &'static str,
    /// Its unit (`-` for none, `text` for a word).
    pub unit: &'static str,
    /// The default when left out (`required` when it must be given).
    pub default: &'static str,
    /// What it means.
    pub meaning: &'static str,
}

/// One kind of fault and its fields, for `epicycle faults`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FaultKind {
    /// The list it goes in: `gear_faults` or `bearing_faults`.
    pub list: &'static str,
    /// The `kind`.
    pub kind: &'static str,
    /// A line on it.
    pub summary: &'static str,
    /// Its fields besides `kind`.
    pub fields: &'static [FaultField],
}

const fn field(
    name: &'static str,
    unit: &'static str,
    default: &'static str,
    meaning: &'static str,
) -> FaultField {
    FaultField {
        name,
        unit,
        default,
        meaning,
    }
}

const LOCATION: [FaultField; 3] = [
    field(
        "gear",
        "text",
        "required",
        "\"sun\", \"planet\" or \"ring\"",
    ),
    field("planet", "-", "1", "the planet, 1 to N (planet teeth only)"),
    field(
        "tooth",
        "-",
        "0",
        "the tooth, 0 to z - 1, in the order the teeth come into mesh (sun and ring teeth with planet 1, planet teeth with the sun); tooth 0 is nearest the pitch point at the start",
    ),
];

const CRACK: [FaultField; 8] = [
    LOCATION[0],
    LOCATION[1],
    LOCATION[2],
    field(
        "length_mm",
        "mm",
        "required",
        "crack length from the tension-side root, at the deepest face edge",
    ),
    field(
        "angle_deg",
        "deg",
        "45",
        "angle between the crack and the tooth centreline, above 0 and at most 90",
    ),
    field(
        "angle_past_centreline_deg",
        "deg",
        "angle_deg",
        "direction of the second segment once the crack has passed the centreline",
    ),
    field(
        "front",
        "text",
        "\"uniform\"",
        "\"uniform\" across the face width, or \"parabolic\": falling to zero as a square root across front_width_mm",
    ),
    field(
        "front_width_mm",
        "mm",
        "face width",
        "face width a parabolic front runs along from the deepest edge",
    ),
];

const SPALL: [FaultField; 8] = [
    LOCATION[0],
    LOCATION[1],
    LOCATION[2],
    field(
        "flank",
        "text",
        "\"sun\"",
        "for a planet tooth, the flank: \"sun\" (loaded by the sun mesh) or \"ring\"",
    ),
    field(
        "start_radius_mm",
        "mm",
        "required",
        "radius of the pit's edge nearer the root, on the involute flank",
    ),
    field(
        "length_mm",
        "mm",
        "required",
        "extent along the profile, towards the tip",
    ),
    field(
        "width_mm",
        "mm",
        "required",
        "extent along the face width; the whole width makes the pair lose contact on the pit",
    ),
    field(
        "depth_mm",
        "mm",
        "required",
        "depth: over the whole width, the pair must close it before it carries load",
    ),
];

const CHIP: [FaultField; 5] = [
    LOCATION[0],
    LOCATION[1],
    LOCATION[2],
    field(
        "height_mm",
        "mm",
        "required",
        "tip height lost at the chipped face edge, falling linearly to zero across the chipped width",
    ),
    field(
        "width_mm",
        "mm",
        "face width",
        "chipped extent along the face width (the whole width: a broken tip, a shorter path of contact)",
    ),
];

const DEFECT_COMMON: [FaultField; 3] = [
    field(
        "angle_deg",
        "deg",
        "270",
        "angle of the defect's centre: outer race in the fixed frame (270: the bottom), inner race at zero shaft angle, on the ball at zero spin",
    ),
    field(
        "width_mm",
        "mm",
        "required",
        "circumferential extent, narrower than a ball",
    ),
    field(
        "depth_mm",
        "mm",
        "required",
        "depth; a ball sinks at most as deep as its curvature over the width allows",
    ),
];

const PROFILE: [FaultField; 3] = [
    field(
        "profile",
        "text",
        "\"rectangular\"",
        "\"rectangular\" (the full depth at once) or \"ramped\" (Sawalhi and Randall 2008)",
    ),
    field(
        "entry_fraction",
        "-",
        "0.5",
        "ramped: share of the width over which the ball sinks in",
    ),
    field(
        "exit_fraction",
        "-",
        "0.1",
        "ramped: share of the width over which it rises back at the far edge",
    ),
];

const RACE: [FaultField; 6] = [
    DEFECT_COMMON[0],
    DEFECT_COMMON[1],
    DEFECT_COMMON[2],
    PROFILE[0],
    PROFILE[1],
    PROFILE[2],
];

const BALL: [FaultField; 7] = [
    field("ball", "-", "1", "the damaged rolling element, 1 to N_b"),
    DEFECT_COMMON[0],
    DEFECT_COMMON[1],
    DEFECT_COMMON[2],
    PROFILE[0],
    PROFILE[1],
    PROFILE[2],
];

/// Every fault kind with its fields: what `epicycle faults` prints (a test keeps it equal
/// to the fields the parameter file takes).
pub const FAULT_KINDS: [FaultKind; 7] = [
    FaultKind {
        list: "gear_faults",
        kind: "crack",
        summary: GearFault::KINDS[0].1,
        fields: &CRACK,
    },
    FaultKind {
        list: "gear_faults",
        kind: "spall",
        summary: GearFault::KINDS[1].1,
        fields: &SPALL,
    },
    FaultKind {
        list: "gear_faults",
        kind: "chip",
        summary: GearFault::KINDS[2].1,
        fields: &CHIP,
    },
    FaultKind {
        list: "gear_faults",
        kind: "missing",
        summary: GearFault::KINDS[3].1,
        fields: &LOCATION,
    },
    FaultKind {
        list: "bearing_faults",
        kind: "outer-race",
        summary: "defect on the outer race, fixed in the housing: struck at BPFO",
        fields: &RACE,
    },
    FaultKind {
        list: "bearing_faults",
        kind: "inner-race",
        summary: "defect on the inner race, turning with the sun shaft: struck at BPFI",
        fields: &RACE,
    },
    FaultKind {
        list: "bearing_faults",
        kind: "rolling-element",
        summary: "defect on one ball: strikes both races, at twice BSF",
        fields: &BALL,
    },
];
