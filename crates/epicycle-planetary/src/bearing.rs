//! The sun's rolling-element bearing: nonlinear Hertz point contact (Eqs. 10-13), with
//! local defects of the races and balls (Sawalhi and Randall 2008).
//!
//! Ball i sits at the fixed-frame angle phi_i = theta_cage + 2 pi (i - 1) / N_b; the cage
//! turns at the fraction (1 - (d / D) cos alpha_0) / 2 of the inner ring (the sun shaft),
//! the outer ring being fixed in the housing. With the inner ring displaced by (x, y) in the
//! fixed frame, ball i is compressed by delta_i = x cos phi_i + y sin phi_i - c_r (radial
//! clearance c_r) and pushes back with K_c delta_i^(3/2) when delta_i > 0. The force enters
//! the equations of motion directly; the equivalent stiffness of Eq. (13) is an output.
//!
//! A local defect ([`BearingDefect`]: outer race, inner race or one ball) lowers the
//! compression of a ball over it by beta_i C_d, C_d the depth the ball can drop into it and
//! beta_i in [0, 1] its profile ([`DefectProfile`]); [`HertzBearing::fault_frequencies`]
//! gives the rates at which the balls pass the defects.

use epicycle_analysis::{BearingFrequencies, cage_ratio, spin_ratio};
use epicycle_gear::{F64x2, floor};
use epicycle_params::{BearingModel, FieldError, SunBearing};
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// A deep-groove ball bearing between the sun shaft and the housing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HertzBearing {
    /// Number of rolling elements N_b.
    pub balls: usize,
    /// K_c [N/m^1.5].
    pub contact_stiffness: f64,
    /// Radial clearance [m].
    pub clearance: f64,
    /// Viscous damping in x and y [N s/m].
    pub damping: f64,
    /// Cage angle per radian of inner-ring rotation [-].
    pub cage_ratio: f64,
    /// Ball diameter d [m].
    pub ball_diameter: f64,
    /// Pitch diameter D_p, of the circle through the ball centres [m].
    pub pitch_diameter: f64,
    /// Contact angle alpha_0 [rad].
    pub contact_angle: f64,
    /// Spin angle of a ball relative to the cage per radian of inner-ring rotation,
    /// (D_p / 2d) (1 - (d cos alpha_0 / D_p)^2) [-] (rolling without slip; the ball turns
    /// the other way than the shaft).
    pub spin_ratio: f64,
    /// The balls' spacing 2 pi / N_b [rad].
    #[serde(skip)]
    step: f64,
    /// cos and sin of each ball's offset 2 pi (i - 1) / N_b from the cage angle.
    offsets: Vec<(f64, f64)>,
    /// The same offsets two balls at a time, ([cos, cos], [sin, sin]), padded to an even
    /// number of balls with a ball at (0, 0), which never touches: see `force_sum`.
    #[serde(skip)]
    pairs: Vec<[[f64; 2]; 2]>,
    /// The local defects, as given to [`Self::with_defects`].
    defects: Vec<BearingDefect>,
    /// Those of them that can change a contact (drop and width above zero), in the
    /// angles the force evaluation needs; empty for a healthy bearing.
    #[serde(skip)]
    active: Vec<DefectGeometry>,
}

/// Force of the bearing on the shaft and its equivalent stiffness (Eq. 13), fixed frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct BearingForce {
    /// Force on the shaft, X [N].
    pub fx: f64,
    /// Force on the shaft, Y [N].
    pub fy: f64,
    /// Equivalent stiffness k_bx [N/m].
    pub kx: f64,
    /// Equivalent stiffness k_by [N/m].
    pub ky: f64,
    /// Number of loaded balls.
    pub loaded: usize,
}

/// Where a local defect (a spall) of the bearing is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BearingDefectKind {
    /// On the outer race, fixed in the housing: every ball passes it, at BPFO.
    OuterRace,
    /// On the inner race, turning with the sun shaft: the balls pass it at BPFI.
    InnerRace,
    /// On one ball: it meets the outer race and the inner race once per spin revolution
    /// each, 2 BSF impacts per second.
    RollingElement,
}

/// How far the ball is in the defect along its width: the fraction beta in [0, 1] of the
/// drop C_d, against the distance travelled from the entry edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DefectProfile {
    /// beta = 1 over the whole width: the ball drops by C_d at the entry edge and comes
    /// back at the exit edge, a step in the compression at each.
    Rectangular,
    /// Sawalhi and Randall (2008): the ball descends gradually into the defect after the
    /// entry edge, beta rising linearly from 0 to 1 over the fraction `entry` of the width,
    /// and rises back over the fraction `exit` before the exit edge; beta = 1 between.
    /// `entry` = `exit` = 0 is the rectangular profile. Entry and exit are those of a shaft
    /// turning in the positive sense; turning backwards swaps them.
    Ramped {
        /// Fraction of the width over which the ball descends [-], in [0, 1].
        entry: f64,
        /// Fraction of the width over which it rises back [-], in [0, 1 - entry].
        exit: f64,
    },
}

/// A local defect of the sun bearing, in SI units (see [`BearingDefect::from_mm_deg`] for
/// the units of a parameter file). Angles are positive in the sense of the shaft's
/// positive rotation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BearingDefect {
    /// Outer race, inner race or ball.
    pub kind: BearingDefectKind,
    /// Index of the defective ball, 0 to N_b - 1, ball i sitting at theta_cage + 2 pi i /
    /// N_b (ball 0 at the cage angle); used by [`BearingDefectKind::RollingElement`] only.
    pub ball: usize,
    /// Angle of the defect's centre [rad]. Outer race: in the fixed frame (from X towards
    /// Y, as the ball angles phi_i). Inner race: on the inner ring, the fixed-frame angle of
    /// the centre at zero shaft angle. Ball: on the ball in the frame that turns with the
    /// cage, from the ball's outward radial direction (its contact with the outer race) at
    /// zero spin angle.
    pub angle: f64,
    /// Circumferential extent on the race, or on the ball's surface [m]; at most the ball
    /// diameter.
    pub width: f64,
    /// Depth [m]; the ball drops at most to the lesser of this and its geometric limit
    /// (see [`Self::effective_depth`]).
    pub depth: f64,
    /// Shape of the drop along the width.
    pub profile: DefectProfile,
}

impl BearingDefect {
    /// A rectangular defect on the outer race at the fixed-frame `angle` [rad], `width` and
    /// `depth` [m].
    pub fn outer_race(angle: f64, width: f64, depth: f64) -> Self {
        Self {
            kind: BearingDefectKind::OuterRace,
            ball: 0,
            angle,
            width,
            depth,
            profile: DefectProfile::Rectangular,
        }
    }

    /// A rectangular defect on the inner race at `angle` [rad] on the ring (its fixed-frame
    /// angle at zero shaft angle), `width` and `depth` [m].
    pub fn inner_race(angle: f64, width: f64, depth: f64) -> Self {
        Self {
            kind: BearingDefectKind::InnerRace,
            ..Self::outer_race(angle, width, depth)
        }
    }

    /// A rectangular defect on ball `ball` (0-based) at `angle` [rad] on the ball, `width`
    /// and `depth` [m].
    pub fn rolling_element(ball: usize, angle: f64, width: f64, depth: f64) -> Self {
        Self {
            kind: BearingDefectKind::RollingElement,
            ball,
            ..Self::outer_race(angle, width, depth)
        }
    }

    /// The same defect with another profile.
    pub fn with_profile(self, profile: DefectProfile) -> Self {
        Self { profile, ..self }
    }

    /// From the units of a parameter file: angle in degrees, width and depth in mm.
    pub fn from_mm_deg(
        kind: BearingDefectKind,
        ball: usize,
        angle_deg: f64,
        width_mm: f64,
        depth_mm: f64,
        profile: DefectProfile,
    ) -> Self {
        Self {
            kind,
            ball,
            angle: angle_deg.to_radians(),
            width: width_mm * 1e-3,
            depth: depth_mm * 1e-3,
            profile,
        }
    }

    /// The depth C_d [m] a ball of diameter `ball_diameter` [m] can drop into the defect:
    /// the lesser of the depth and the sagitta of the ball over the defect's width,
    /// D/2 - sqrt((D/2)^2 - (w/2)^2) (the ball rests on the two edges; the curvature of the
    /// race across the width is neglected). A ball defect gives the same limit, the race
    /// reaching into the pit by the ball's sagitta.
    pub fn effective_depth(&self, ball_diameter: f64) -> f64 {
        let r = 0.5 * ball_diameter;
        // A defect wider than the ball lets it drop by its radius at most.
        let h = (0.5 * self.width).min(r);
        // r - sqrt(r^2 - h^2), written as h^2 / (r + sqrt(r^2 - h^2)): no cancellation of
        // two nearly equal numbers when the defect is narrow.
        let sagitta = if h > 0.0 {
            h * h / (r + (r * r - h * h).sqrt())
        } else {
            0.0
        };
        self.depth.min(sagitta)
    }

    /// Checks the defect against `bearing`: finite angle, width in [0, d] and narrower
    /// than the ball spacing on its race, depth zero or positive and finite, a ball index
    /// below N_b for a ball defect, ramp fractions in [0, 1] and together at most 1.
    /// Errors name the field `{prefix}.ball`, `.angle`, `.width`, `.depth` or `.profile`.
    pub fn validate(&self, bearing: &HertzBearing, prefix: &str) -> Result<(), FieldError> {
        let path = |f: &str| format!("{prefix}.{f}");
        let d = bearing.ball_diameter;
        if self.kind == BearingDefectKind::RollingElement && self.ball >= bearing.balls {
            return Err(FieldError::new(
                path("ball"),
                format!(
                    "the defective ball must be one of the {} balls (0 to {}), got {}",
                    bearing.balls,
                    bearing.balls.saturating_sub(1),
                    self.ball
                ),
                "balls are counted from 0, ball 0 at the cage angle",
            ));
        }
        if !self.angle.is_finite() {
            return Err(FieldError::new(
                path("angle"),
                format!(
                    "the defect's angle must be a finite number, got {}",
                    self.angle
                ),
                "give the angle of the defect's centre",
            ));
        }
        if !(self.width.is_finite() && self.width >= 0.0 && self.width <= d) {
            return Err(FieldError::new(
                path("width"),
                format!(
                    "the defect's width must lie between 0 and the ball diameter ({} mm), got {} mm",
                    d * 1e3,
                    self.width * 1e3
                ),
                "a ball over a wider defect would fall in: give a width up to the ball diameter",
            ));
        }
        if self.kind != BearingDefectKind::RollingElement {
            let g = DefectGeometry::new(self, bearing);
            if 2.0 * g.half_width >= TAU / bearing.balls as f64 {
                return Err(FieldError::new(
                    path("width"),
                    format!(
                        "the defect ({} mm) must be narrower than the spacing of the balls on its race",
                        self.width * 1e3
                    ),
                    "give a narrower defect: one ball at a time passes it",
                ));
            }
        }
        if !(self.depth.is_finite() && self.depth >= 0.0) {
            return Err(FieldError::new(
                path("depth"),
                format!(
                    "the defect's depth must be zero or positive, got {} mm",
                    self.depth * 1e3
                ),
                "give the depth in metres (0.1 mm is 1e-4)",
            ));
        }
        if let DefectProfile::Ramped { entry, exit } = self.profile {
            let fraction = |v: f64| v.is_finite() && (0.0..=1.0).contains(&v);
            if !(fraction(entry) && fraction(exit) && entry + exit <= 1.0) {
                return Err(FieldError::new(
                    path("profile"),
                    format!(
                        "the entry and exit ramps must be fractions of the width in [0, 1] adding up to at most 1, got {entry} and {exit}"
                    ),
                    "e.g. entry 0.5, exit 0.1: a gradual descent and a quick rise",
                ));
            }
        }
        Ok(())
    }
}

/// A defect in the angles of the force evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct DefectGeometry {
    kind: BearingDefectKind,
    /// The defective ball (ball defects).
    ball: usize,
    /// Angle of the centre [rad] (see [`BearingDefect::angle`]).
    centre: f64,
    /// Half the width as an angle: on the race about the bearing's axis (at the contact
    /// radius D_p / 2 +- d cos alpha_0 / 2 of the outer or inner race), on the ball about
    /// its centre [rad].
    half_width: f64,
    /// Length of the entry and the exit ramp, as angles [rad].
    entry: f64,
    exit: f64,
    /// C_d [m].
    drop: f64,
}

impl DefectGeometry {
    fn new(defect: &BearingDefect, b: &HertzBearing) -> Self {
        let rc = 0.5 * b.ball_diameter * b.contact_angle.cos();
        let radius = match defect.kind {
            BearingDefectKind::OuterRace => 0.5 * b.pitch_diameter + rc,
            BearingDefectKind::InnerRace => 0.5 * b.pitch_diameter - rc,
            BearingDefectKind::RollingElement => 0.5 * b.ball_diameter,
        };
        let angular_width = defect.width / radius;
        let (entry, exit) = match defect.profile {
            DefectProfile::Rectangular => (0.0, 0.0),
            DefectProfile::Ramped { entry, exit } => (entry, exit),
        };
        Self {
            kind: defect.kind,
            ball: defect.ball,
            centre: defect.angle,
            half_width: 0.5 * angular_width,
            entry: entry * angular_width,
            exit: exit * angular_width,
            drop: defect.effective_depth(b.ball_diameter),
        }
    }

    /// beta at the travel coordinate `s` [rad] (from the centre, in the sense the ball
    /// moves over the defect when the shaft turns positively).
    #[inline]
    fn beta(&self, s: f64) -> f64 {
        let w = 2.0 * self.half_width;
        // Distance from the entry edge.
        let t = s + self.half_width;
        if !(t > 0.0 && t < w) {
            0.0
        } else if t < self.entry {
            t / self.entry
        } else if w - t < self.exit {
            (w - t) / self.exit
        } else {
            1.0
        }
    }
}

impl HertzBearing {
    /// From the parameters; `None` when the model is "none". No defects.
    pub fn from_params(p: &SunBearing) -> Option<Self> {
        if p.model == BearingModel::None {
            return None;
        }
        let step = TAU / p.balls as f64;
        let offsets: Vec<(f64, f64)> = (0..p.balls)
            .map(|i| (step * i as f64).sin_cos())
            .map(|(s, c)| (c, s))
            .collect();
        let pairs = offsets
            .chunks(2)
            .map(|b| {
                let (c1, s1) = b.get(1).copied().unwrap_or((0.0, 0.0));
                [[b[0].0, c1], [b[0].1, s1]]
            })
            .collect();
        let (d, dp, alpha) = (
            p.ball_diameter_mm * 1e-3,
            p.pitch_diameter_mm * 1e-3,
            p.contact_angle_deg.to_radians(),
        );
        Some(Self {
            balls: p.balls as usize,
            contact_stiffness: p.contact_stiffness_n_per_m1_5,
            clearance: p.clearance_um * 1e-6,
            damping: p.damping_n_s_per_m,
            cage_ratio: cage_ratio(p.ball_diameter_mm, p.pitch_diameter_mm, alpha),
            ball_diameter: d,
            pitch_diameter: dp,
            contact_angle: alpha,
            spin_ratio: spin_ratio(d, dp, alpha),
            step,
            offsets,
            pairs,
            defects: Vec::new(),
            active: Vec::new(),
        })
    }

    /// The bearing with the local `defects` (replacing any it had). Each is checked by
    /// [`BearingDefect::validate`], the i-th with the field path `{path}[i]`. Defects that
    /// cannot change a contact (zero depth or width) are kept but not evaluated: the force
    /// stays that of the healthy bearing, bit for bit.
    pub fn with_defects(
        mut self,
        defects: Vec<BearingDefect>,
        path: &str,
    ) -> Result<Self, FieldError> {
        for (i, d) in defects.iter().enumerate() {
            d.validate(&self, &format!("{path}.{i}"))?;
        }
        self.active = defects
            .iter()
            .map(|d| DefectGeometry::new(d, &self))
            .filter(|g| g.drop > 0.0 && g.half_width > 0.0)
            .collect();
        self.defects = defects;
        Ok(self)
    }

    /// The local defects.
    pub fn defects(&self) -> &[BearingDefect] {
        &self.defects
    }

    /// Kinematic frequencies at the shaft (inner ring) speed `shaft_hz` [Hz], the outer
    /// ring fixed; with gamma = d cos alpha_0 / D_p: FTF = f_r (1 - gamma) / 2, BPFO = N_b
    /// FTF, BPFI = N_b (f_r - FTF), BSF = f_r D_p / (2 d) (1 - gamma^2), the spin relative
    /// to the cage (a ball defect shows at 2 BSF). These are the rates at which the model's
    /// balls pass its defects (FTF from the same cage ratio).
    pub fn fault_frequencies(&self, shaft_hz: f64) -> BearingFrequencies {
        BearingFrequencies::from_ratios(
            self.balls as u32,
            self.cage_ratio,
            self.spin_ratio,
            shaft_hz,
        )
    }

    /// Restoring force for an inner-ring displacement (x, y) and velocity (vx, vy) in the
    /// fixed frame and a shaft rotation angle `theta_shaft` [rad], with the defects.
    #[inline]
    pub fn force(&self, x: f64, y: f64, vx: f64, vy: f64, theta_shaft: f64) -> BearingForce {
        let cage = (self.cage_ratio * theta_shaft).sin_cos();
        self.force_at_angle(x, y, vx, vy, cage, theta_shaft)
    }

    /// [`Self::force`] of the healthy bearing (the defects need the shaft angle: see
    /// [`Self::force_at_angle`]), with the (sin, cos) of the cage angle given.
    #[inline]
    pub fn force_at(&self, x: f64, y: f64, vx: f64, vy: f64, cage: (f64, f64)) -> BearingForce {
        self.sum::<true, false>(x, y, vx, vy, cage, 0.0)
    }

    /// [`Self::force`] with the (sin, cos) of the cage angle given besides the shaft angle
    /// `theta_shaft` [rad] (which places the defects).
    #[inline]
    pub fn force_at_angle(
        &self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        cage: (f64, f64),
        theta_shaft: f64,
    ) -> BearingForce {
        self.force_sum::<true>(x, y, vx, vy, cage, theta_shaft)
    }

    /// How deep ball `ball` (0-based) is in the defects at the shaft angle `theta_shaft`
    /// [rad]: beta C_d [m], the deepest where several overlap; 0 over a healthy surface
    /// and for an index past the last ball.
    pub fn ball_drop(&self, ball: usize, theta_shaft: f64) -> f64 {
        self.drop_at(ball, self.cage_ratio * theta_shaft, theta_shaft)
    }

    /// [`Self::ball_drop`] with the cage angle `theta_cage` given [rad]: the deepest drop
    /// of the defects under the ball.
    #[inline]
    fn drop_at(&self, ball: usize, theta_cage: f64, theta_shaft: f64) -> f64 {
        let mut drop = 0.0f64;
        for g in &self.active {
            let (b, d) = self.hit(g, theta_cage, theta_shaft);
            if b == ball {
                drop = drop.max(d);
            }
        }
        drop
    }

    /// The one ball that can be over defect `g` and its drop beta C_d [m] (0 when it is
    /// not over it). A race defect is narrower than the ball spacing (see
    /// [`BearingDefect::validate`]), so only the ball nearest to its centre can be inside
    /// it; a ball defect is on its ball. The position on the defect is the travel
    /// coordinate s of [`DefectGeometry::beta`]:
    /// - outer race: phi_i - angle;
    /// - inner race: -(phi_i - theta_shaft - angle), the ball moving backwards over the
    ///   ring;
    /// - ball: with the defect at a = angle - spin_ratio theta_shaft on the ball (it spins
    ///   against the shaft), -a at the outer race (a = 0) and -(a - pi) at the inner race.
    ///
    /// Each angle is reduced once, to u in [0, 2 pi): float arithmetic only, no division.
    #[inline]
    fn hit(&self, g: &DefectGeometry, theta_cage: f64, theta_shaft: f64) -> (usize, f64) {
        let reduce = |a: f64| a - TAU * floor(a * (1.0 / TAU));
        // Ball j = round(u / step) sits at j step - u from the centre (j = N_b is ball 0).
        let nearest = |u: f64| {
            let j = (u * (self.balls as f64 * (1.0 / TAU)) + 0.5) as usize;
            (j, self.step * j as f64 - u)
        };
        let (ball, beta) = match g.kind {
            BearingDefectKind::OuterRace => {
                let (j, s) = nearest(reduce(g.centre - theta_cage));
                (j, g.beta(s))
            }
            BearingDefectKind::InnerRace => {
                let (j, s) = nearest(reduce(g.centre + theta_shaft - theta_cage));
                (j, g.beta(-s))
            }
            BearingDefectKind::RollingElement => {
                let u = reduce(g.centre - self.spin_ratio * theta_shaft);
                let outer = if u < PI { u } else { u - TAU };
                (g.ball, g.beta(-outer).max(g.beta(PI - u)))
            }
        };
        let ball = if ball == self.balls && g.kind != BearingDefectKind::RollingElement {
            0
        } else {
            ball
        };
        if ball >= self.balls {
            return (ball, 0.0);
        }
        (ball, beta * g.drop)
    }

    /// [`Self::force_at_angle`]; without `STIFFNESS` only the force (the right-hand side
    /// needs the equivalent stiffness and the loaded balls only as outputs), the rest zero.
    /// Branches once: the healthy bearing takes the path without defects.
    #[inline(always)]
    pub(crate) fn force_sum<const STIFFNESS: bool>(
        &self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        cage: (f64, f64),
        theta_shaft: f64,
    ) -> BearingForce {
        if self.active.is_empty() {
            self.sum::<STIFFNESS, false>(x, y, vx, vy, cage, theta_shaft)
        } else {
            self.sum::<STIFFNESS, true>(x, y, vx, vy, cage, theta_shaft)
        }
    }

    /// The force, with (`DEFECTS`) or without the defects.
    ///
    /// Ball i at phi_i = theta_cage + o_i is compressed by x cos phi_i + y sin phi_i - c_r
    /// = x' cos o_i + y' sin o_i - c_r, (x', y') being the displacement in the frame that
    /// turns with the cage: the force is summed in that frame and turned back once, two
    /// balls at a time in SIMD lanes (an unloaded ball of a loaded pair adds a zero
    /// force). This sums in another order than ball by ball: the force changes by
    /// rounding. A defect lowers the compression of the ball over it by beta_i C_d after
    /// the clearance is taken off: that ball's force is corrected after the sum, one
    /// evaluation per defect rather than per ball and defect; a bearing without a ball
    /// over a defect keeps the bits of the healthy one.
    #[inline(always)]
    fn sum<const STIFFNESS: bool, const DEFECTS: bool>(
        &self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        cage: (f64, f64),
        theta_shaft: f64,
    ) -> BearingForce {
        let (sc, cc) = cage;
        let xc = F64x2::splat(cc * x + sc * y);
        let yc = F64x2::splat(cc * y - sc * x);
        let (kc, cl) = (
            F64x2::splat(self.contact_stiffness),
            F64x2::splat(self.clearance),
        );
        let theta_cage = self.cage_ratio * theta_shaft;
        let zero = F64x2::splat(0.0);
        let (mut fx, mut fy) = (zero, zero);
        for &[co, so] in &self.pairs {
            let (co, so) = (F64x2::new(co[0], co[1]), F64x2::new(so[0], so[1]));
            let d = xc * co + yc * so - cl;
            let loaded = d.gt(zero);
            // The loaded balls change slowly with the cage angle, so this branch predicts
            // well, and it saves the square roots of unloaded pairs.
            if !loaded.any() {
                continue;
            }
            let d = loaded.and(d);
            let f = kc * d * d.sqrt();
            fx = fx + f * co;
            fy = fy + f * so;
        }
        let (mut fx, mut fy) = (fx.sum(), fy.sum());
        if DEFECTS {
            // A ball over a defect: its healthy force replaced by that of the compression
            // less its drop (the deepest, when several defects are under it). Without a
            // ball over a defect nothing is added and the force keeps the healthy bits.
            let (xc, yc) = (cc * x + sc * y, cc * y - sc * x);
            for (k, g) in self.active.iter().enumerate() {
                let (ball, drop) = self.hit(g, theta_cage, theta_shaft);
                let Some(&(co, so)) = self.offsets.get(ball) else {
                    continue;
                };
                // Corrected by the first defect under the ball only.
                let first = || {
                    !self.active[..k].iter().any(|e| {
                        let (b, d) = self.hit(e, theta_cage, theta_shaft);
                        b == ball && d > 0.0
                    })
                };
                // The compression as the SIMD lane computes it.
                let h = xc * co + yc * so - self.clearance;
                if !(drop > 0.0 && h > 0.0 && first()) {
                    continue;
                }
                let d = h - self.drop_at(ball, theta_cage, theta_shaft);
                let healthy = self.contact_stiffness * h * h.sqrt();
                let faulty = if d > 0.0 {
                    self.contact_stiffness * d * d.sqrt()
                } else {
                    0.0
                };
                fx += (faulty - healthy) * co;
                fy += (faulty - healthy) * so;
            }
        }
        let mut out = BearingForce {
            fx: -(cc * fx - sc * fy) - self.damping * vx,
            fy: -(sc * fx + cc * fy) - self.damping * vy,
            ..BearingForce::default()
        };
        if STIFFNESS {
            for (i, &(co, so)) in self.offsets.iter().enumerate() {
                let c = cc * co - sc * so;
                let s = sc * co + cc * so;
                let mut d = x * c + y * s - self.clearance;
                if DEFECTS {
                    d -= self.drop_at(i, theta_cage, theta_shaft);
                }
                if d > 0.0 {
                    let k = 1.5 * self.contact_stiffness * d.sqrt();
                    out.kx += k * c * c;
                    out.ky += k * s * s;
                    out.loaded += 1;
                }
            }
        }
        out
    }
}

impl HertzBearing {
    /// Equivalent stiffness (k_x, k_y) of Eq. (13) at the static deflection under a
    /// downward load `load` [N] at zero shaft angle, of the healthy bearing (defects
    /// left out); (0, 0) without load.
    pub fn equivalent_stiffness_under(&self, load: f64) -> (f64, f64) {
        if load <= 0.0 {
            return (0.0, 0.0);
        }
        let cage = (0.0f64).sin_cos();
        // Bisection on the downward deflection: the restoring force grows monotonically.
        let (mut lo, mut hi) = (0.0, 1e-3);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.force_at(0.0, -mid, 0.0, 0.0, cage).fy < load {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let f = self.force_at(0.0, -0.5 * (lo + hi), 0.0, 0.0, cage);
        (f.kx, f.ky)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An SKF 6205 (9 balls of 7.94 mm on 39.04 mm, contact angle 0), 1 um clearance.
    fn skf_6205() -> HertzBearing {
        let p = SunBearing {
            model: BearingModel::Hertz,
            balls: 9,
            contact_stiffness_n_per_m1_5: 1.334e10,
            ball_diameter_mm: 7.94,
            pitch_diameter_mm: 39.04,
            clearance_um: 1.0,
            damping_n_s_per_m: 100.0,
            ..SunBearing::default()
        };
        HertzBearing::from_params(&p).unwrap()
    }

    fn with(b: &HertzBearing, d: BearingDefect) -> HertzBearing {
        b.clone().with_defects(vec![d], "bearing_faults").unwrap()
    }

    #[test]
    fn pure_radial_load_matches_direct_sum() {
        // At rest: the bearing's damping adds nothing.
        let b = skf_6205();
        let (x, y, th) = (3e-6, -1e-6, 0.37);
        let f = b.force(x, y, 0.0, 0.0, th);
        let (mut fx, mut fy) = (0.0, 0.0);
        for i in 0..9 {
            let phi = b.cage_ratio * th + std::f64::consts::TAU * i as f64 / 9.0;
            let d = x * phi.cos() + y * phi.sin() - 1e-6;
            if d > 0.0 {
                fx -= 1.334e10 * d.powf(1.5) * phi.cos();
                fy -= 1.334e10 * d.powf(1.5) * phi.sin();
            }
        }
        assert!((f.fx - fx).abs() < 1e-9 * fx.abs().max(1.0));
        assert!((f.fy - fy).abs() < 1e-9 * fy.abs().max(1.0));
        // Eq. (13) is the derivative of Eq. (11).
        let h = 1e-12;
        let fxp = b.force(x + h, y, 0.0, 0.0, th).fx;
        let fxm = b.force(x - h, y, 0.0, 0.0, th).fx;
        assert!(((fxm - fxp) / (2.0 * h) / f.kx - 1.0).abs() < 1e-4);
    }

    #[test]
    fn clearance_gives_no_force_inside_it() {
        let p = SunBearing {
            clearance_um: 5.0,
            ..SunBearing::default()
        };
        let p = SunBearing {
            model: BearingModel::Hertz,
            balls: 9,
            contact_stiffness_n_per_m1_5: 1e10,
            ball_diameter_mm: 8.0,
            pitch_diameter_mm: 40.0,
            damping_n_s_per_m: 0.0,
            ..p
        };
        let b = HertzBearing::from_params(&p).unwrap();
        let f = b.force(4e-6, 0.0, 0.0, 0.0, 0.0);
        assert_eq!((f.fx, f.fy, f.loaded), (0.0, 0.0, 0));
        assert!((b.cage_ratio - 0.4).abs() < 1e-12);
    }

    /// Displacements in every direction, some balls loaded, and shaft angles over a few
    /// turns.
    fn samples() -> impl Iterator<Item = (f64, f64, f64)> {
        (0..4000).map(|i| {
            let a = 0.37 * i as f64;
            let r = 1e-6 * (1.0 + (i % 17) as f64);
            (r * a.cos(), r * (1.3 * a).sin(), 0.011 * i as f64)
        })
    }

    #[test]
    fn a_defect_without_depth_or_width_leaves_the_force_bit_for_bit() {
        let b = skf_6205();
        for d in [
            BearingDefect::outer_race(-1.5, 1e-3, 0.0),
            BearingDefect::outer_race(-1.5, 0.0, 1e-4),
            BearingDefect::inner_race(0.3, 1e-3, 0.0),
            BearingDefect::rolling_element(4, 0.3, 0.0, 1e-4),
        ] {
            let bd = with(&b, d);
            assert_eq!(bd.defects(), &[d]);
            for (x, y, th) in samples() {
                let (f0, f1) = (
                    b.force(x, y, 1e-3, -2e-3, th),
                    bd.force(x, y, 1e-3, -2e-3, th),
                );
                assert_eq!(f0, f1);
                assert_eq!(f0.fx.to_bits(), f1.fx.to_bits());
                assert_eq!(f0.fy.to_bits(), f1.fy.to_bits());
            }
        }
    }

    /// With a defect, the force differs from the healthy bearing's exactly when a ball is
    /// over the defect (drop above zero) and loaded without it; otherwise it keeps the
    /// healthy bits, also on the path that evaluates the defects.
    #[test]
    fn the_force_changes_only_while_a_loaded_ball_is_over_the_defect() {
        let b = skf_6205();
        for d in [
            BearingDefect::outer_race(-1.2, 1.5e-3, 2e-6),
            BearingDefect::inner_race(2.0, 1.5e-3, 2e-6),
            BearingDefect::rolling_element(2, 0.4, 1.5e-3, 2e-6).with_profile(
                DefectProfile::Ramped {
                    entry: 0.6,
                    exit: 0.2,
                },
            ),
        ] {
            let bd = with(&b, d);
            let (mut changed, mut same) = (0, 0);
            for (x, y, th) in samples().chain(samples().map(|(x, y, t)| (x, y, 37.0 * t))) {
                let (f0, f1) = (b.force(x, y, 0.0, 0.0, th), bd.force(x, y, 0.0, 0.0, th));
                let cage = b.cage_ratio * th;
                // The largest drop of a ball that is loaded without it.
                let drop = (0..b.balls)
                    .filter(|&i| {
                        let phi = cage + TAU * i as f64 / b.balls as f64;
                        x * phi.cos() + y * phi.sin() > b.clearance
                    })
                    .map(|i| bd.ball_drop(i, th))
                    .fold(0.0, f64::max);
                if drop > 0.0 && drop < 1e-15 {
                    // At the foot of a ramp: a drop below the compression's rounding.
                    continue;
                }
                if drop > 0.0 {
                    assert!(f1.fx != f0.fx || f1.fy != f0.fy, "{d:?} at {x} {y} {th}");
                    // The ball is less compressed: the force along its direction drops.
                    changed += 1;
                } else {
                    assert_eq!(f0, f1, "{d:?} at {x} {y} {th}");
                    same += 1;
                }
            }
            assert!(changed > 20 && same > 1000, "{d:?}: {changed} {same}");
        }
    }

    /// The drop is beta C_d with C_d the lesser of the depth and the ball's sagitta over
    /// the width: a deep narrow defect lets the ball down by the sagitta only.
    #[test]
    fn the_drop_is_limited_by_the_ball_geometry() {
        let b = skf_6205();
        let r = 0.5 * b.ball_diameter;
        for (w, depth) in [(1e-3, 1e-3f64), (2e-3, 1e-3), (1e-3, 5e-6), (7.94e-3, 1.0)] {
            let sagitta = r - (r * r - 0.25 * w * w).sqrt();
            let expect = depth.min(sagitta);
            let d = BearingDefect::outer_race(0.0, w, depth);
            assert!((d.effective_depth(b.ball_diameter) - expect).abs() < 1e-12 * r);
            // Ball 0 at the centre of an outer-race defect at the cage angle.
            let bd = with(&b, BearingDefect::outer_race(0.0, w.min(2e-3), depth));
            let c = bd.ball_drop(0, 0.0);
            let sag = r - (r * r - 0.25 * w.min(2e-3).powi(2)).sqrt();
            assert!((c - depth.min(sag)).abs() < 1e-12 * r, "{w} {depth}: {c}");
        }
        // 1 mm wide and 1 mm deep under a 7.94 mm ball: the ball drops 31.61 um.
        let d = BearingDefect::outer_race(0.0, 1e-3, 1e-3);
        assert!((d.effective_depth(7.94e-3) - 31.612e-6).abs() < 0.001e-6);
        // A ball over the defect at full load: compressed 20 um, it loses contact.
        let bd = with(&b, d);
        let healthy = b.force(20e-6, 0.0, 0.0, 0.0, 0.0);
        let f = bd.force(20e-6, 0.0, 0.0, 0.0, 0.0);
        assert_eq!(f.loaded, healthy.loaded - 1);
    }

    #[test]
    fn the_ramped_profile_descends_and_rises_linearly() {
        let b = skf_6205();
        let ro = 0.5 * (b.pitch_diameter + b.ball_diameter);
        let (w, depth) = (1e-3, 4e-6);
        let d = BearingDefect::outer_race(0.0, w, depth).with_profile(DefectProfile::Ramped {
            entry: 0.5,
            exit: 0.25,
        });
        let bd = with(&b, d);
        let half = 0.5 * w / ro;
        // Ball 0 sits at the cage angle: place it along the defect by the shaft angle.
        let at = |s: f64| bd.ball_drop(0, s / b.cage_ratio);
        let ramp = 2.0 * half;
        assert_eq!(at(-1.01 * half), 0.0);
        assert!((at(-half + 0.25 * ramp) - 0.5 * depth).abs() < 1e-9 * depth);
        assert!((at(-half + 0.5 * ramp) - depth).abs() < 1e-9 * depth);
        assert!((at(half - 0.125 * ramp) - 0.5 * depth).abs() < 1e-9 * depth);
        assert_eq!(at(1.01 * half), 0.0);
    }

    /// The CWRU Bearing Data Center's multiples of the shaft speed for the 6205: BPFI
    /// 5.4152, BPFO 3.5848, FTF 0.39828, and 4.7135 for the ball defect (2 BSF).
    #[test]
    fn fault_frequencies_of_the_6205() {
        let f = skf_6205().fault_frequencies(10.0);
        assert!((f.ftf_hz / 10.0 - 0.39828).abs() < 1e-4);
        assert!((f.bpfo_hz / 10.0 - 3.5848).abs() < 1e-3);
        assert!((f.bpfi_hz / 10.0 - 5.4152).abs() < 1e-3);
        assert!((2.0 * f.bsf_hz / 10.0 - 4.7135).abs() < 1e-3);
    }

    /// Times at which some ball enters a defect, the shaft turning at `shaft_hz` for
    /// `seconds`, sampled every `dt`.
    fn entries(b: &HertzBearing, shaft_hz: f64, seconds: f64, dt: f64) -> Vec<f64> {
        let mut over = vec![false; b.balls];
        let mut times = Vec::new();
        let steps = (seconds / dt) as usize;
        for k in 0..=steps {
            let t = k as f64 * dt;
            let th = TAU * shaft_hz * t;
            for (i, o) in over.iter_mut().enumerate() {
                let now = b.ball_drop(i, th) > 0.0;
                if now && !*o && k > 0 {
                    times.push(t);
                }
                *o = now;
            }
        }
        times
    }

    /// Successive passages of the balls over an outer-race defect are 1/BPFO apart, over
    /// an inner-race defect 1/BPFI; a ball defect meets a race every 1/(2 BSF), the outer
    /// and the inner race in turn.
    #[test]
    fn defect_passages_come_at_the_fault_frequencies() {
        let b = skf_6205();
        let (fr, dt) = (25.0, 2e-7);
        let f = b.fault_frequencies(fr);
        for (d, rate) in [
            (BearingDefect::outer_race(1.0, 0.5e-3, 1e-5), f.bpfo_hz),
            (BearingDefect::inner_race(-2.0, 0.5e-3, 1e-5), f.bpfi_hz),
            (
                BearingDefect::rolling_element(3, 0.5, 0.5e-3, 1e-5),
                2.0 * f.bsf_hz,
            ),
        ] {
            // Four shaft revolutions.
            let t = entries(&with(&b, d), fr, 4.0 / fr, dt);
            assert!(t.len() > 10, "{d:?}: {} entries", t.len());
            let mean = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
            assert!(
                (mean * rate - 1.0).abs() < 1e-4,
                "{d:?}: {mean} s between passages, 1/rate {} s",
                1.0 / rate
            );
            for w in t.windows(2) {
                assert!((w[1] - w[0] - mean).abs() <= 2.0 * dt, "{d:?}: {w:?}");
            }
        }
    }

    #[test]
    fn invalid_defects_are_field_errors() {
        let b = skf_6205();
        let check = |d: BearingDefect, field: &str| {
            let e = b
                .clone()
                .with_defects(vec![d], "bearing_faults")
                .unwrap_err();
            assert_eq!(e.path, format!("bearing_faults.0.{field}"), "{d:?}: {e}");
        };
        check(BearingDefect::rolling_element(9, 0.0, 1e-3, 1e-5), "ball");
        check(BearingDefect::outer_race(f64::NAN, 1e-3, 1e-5), "angle");
        check(BearingDefect::outer_race(0.0, -1e-3, 1e-5), "width");
        check(BearingDefect::outer_race(0.0, 8e-3, 1e-5), "width");
        check(BearingDefect::inner_race(0.0, f64::INFINITY, 1e-5), "width");
        check(BearingDefect::inner_race(0.0, 1e-3, -1e-5), "depth");
        check(BearingDefect::inner_race(0.0, 1e-3, f64::NAN), "depth");
        let ramp = |entry, exit| {
            BearingDefect::outer_race(0.0, 1e-3, 1e-5)
                .with_profile(DefectProfile::Ramped { entry, exit })
        };
        check(ramp(0.7, 0.5), "profile");
        check(ramp(-0.1, 0.5), "profile");
        check(ramp(f64::NAN, 0.0), "profile");
        assert!(b.clone().with_defects(vec![ramp(0.7, 0.3)], "f").is_ok());
        // From millimetres and degrees.
        let d = BearingDefect::from_mm_deg(
            BearingDefectKind::OuterRace,
            0,
            270.0,
            1.0,
            0.05,
            DefectProfile::Rectangular,
        );
        assert_eq!(d, BearingDefect::outer_race(1.5 * PI, 1e-3, 5e-5));
    }

    /// Unvalidated values give no panic.
    #[test]
    fn any_input_evaluates_without_panic() {
        let mut b = skf_6205();
        b.active.push(DefectGeometry {
            kind: BearingDefectKind::RollingElement,
            ball: usize::MAX,
            centre: f64::NAN,
            half_width: f64::INFINITY,
            entry: 0.0,
            exit: f64::NAN,
            drop: 1.0,
        });
        let d = BearingDefect::inner_race(f64::INFINITY, 1.0, f64::NAN);
        b.active.push(DefectGeometry::new(&d, &b));
        for v in [0.0, 1e-5, f64::NAN, f64::INFINITY, -1e300] {
            let _ = b.force(v, -v, v, v, v);
            let _ = b.ball_drop(usize::MAX, v);
        }
    }
}
