//! Tooth profiles as cantilever beams and their compliance by the potential energy method.
//!
//! A tooth is a beam along its centreline (the x axis, pointing away from the gear centre),
//! fixed at the root circle, with the half thickness h(x) of the real section. A unit
//! force along the line of action at the contact point P = (x_P, y_P) gives at the section
//! at x the bending moment M = (x_P - x) d_y - y_P d_x, the shear force d_y and the axial
//! force d_x (d the force direction). The energy method then gives the compliances
//!
//!   1/k_b = int M^2 / (E I) dx,  1/k_s = int 1.2 d_y^2 / (G A) dx,  1/k_a = int d_x^2 / (E A) dx,
//!
//! with A = 2 h L, I = (2h)^3 L / 12 and G = E / (2 (1 + nu)), integrated from the root to
//! the contact section. For a root circle on the base circle this is exactly the integral
//! behind Eqs. (2)-(4) of the paper (Yang and Lin; Tian); it also handles the part of an
//! external tooth below the base circle (continued as a straight line parallel to the
//! centreline from the start of the involute down to the root circle, as in the "improved"
//! energy method of Chen and Shao 2011) and the internal ring tooth, which thickens towards
//! its root at the larger radius.

use crate::geometry::{GearGeometry, Kind};

/// Bending, shear and axial compressive compliance of one tooth for a unit load [m/N].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ToothCompliance {
    /// Bending 1/k_b.
    pub bending: f64,
    /// Shear 1/k_s.
    pub shear: f64,
    /// Axial compression 1/k_a.
    pub axial: f64,
    /// Load angle alpha_1 between the force and the normal to the centreline [rad].
    pub load_angle: f64,
    /// Distance from the root circle to where the line of action crosses the centreline [m].
    pub u_f: f64,
}

impl ToothCompliance {
    /// Sum of the beam compliances.
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.axial
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1].
#[derive(Debug, Clone)]
pub(crate) struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// An n-point rule (Newton iteration on the Legendre polynomial).
    pub fn new(n: usize) -> Self {
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        for i in 0..n {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            nodes[i] = x;
            weights[i] = 2.0 / ((1.0 - x * x) * dp * dp);
        }
        Self { nodes, weights }
    }

    /// Integrals of the three components of f over [a, b] in one pass (each component is
    /// summed exactly as [`Self::integrate`] would sum it alone).
    pub fn integrate3(
        &self,
        a: f64,
        b: f64,
        parts: usize,
        mut f: impl FnMut(f64) -> [f64; 3],
    ) -> [f64; 3] {
        let w = (b - a) / parts as f64;
        let mut sum = [0.0; 3];
        for p in 0..parts {
            let lo = a + p as f64 * w;
            let (mid, half) = (lo + w / 2.0, w / 2.0);
            for (x, wt) in self.nodes.iter().zip(&self.weights) {
                let v = f(mid + half * x);
                for k in 0..3 {
                    sum[k] += wt * v[k];
                }
            }
        }
        sum.map(|s| s * w / 2.0)
    }

    /// Integral of f over [a, b] split into `parts` equal panels.
    pub fn integrate(&self, a: f64, b: f64, parts: usize, mut f: impl FnMut(f64) -> f64) -> f64 {
        let w = (b - a) / parts as f64;
        let mut sum = 0.0;
        for p in 0..parts {
            let lo = a + p as f64 * w;
            let (mid, half) = (lo + w / 2.0, w / 2.0);
            for (x, wt) in self.nodes.iter().zip(&self.weights) {
                sum += wt * f(mid + half * x);
            }
        }
        sum * w / 2.0
    }
}

/// A tooth of one gear, ready for compliance evaluations.
#[derive(Debug, Clone)]
pub struct ToothBeam {
    gear: GearGeometry,
    e: f64,
    g: f64,
    width: f64,
    rule: GaussLegendre,
    /// The gear's [`GearGeometry::half_angle_offset`] [rad].
    half_angle_offset: f64,
}

impl ToothBeam {
    /// The tooth of `gear`, of material (E, nu), loaded over the face width `width` [m].
    pub fn new(gear: &GearGeometry, youngs: f64, poisson: f64, width: f64) -> Self {
        Self {
            gear: gear.clone(),
            e: youngs,
            g: youngs / (2.0 * (1.0 + poisson)),
            width,
            rule: GaussLegendre::new(24),
            half_angle_offset: gear.half_angle_offset(),
        }
    }

    /// The gear.
    pub fn gear(&self) -> &GearGeometry {
        &self.gear
    }

    /// Point of the involute flank at radius r, in tooth coordinates (x along the
    /// centreline from the gear centre, y the half thickness).
    fn point(&self, r: f64) -> (f64, f64) {
        let psi = self.gear.half_angle_after(self.half_angle_offset, r);
        (r * psi.cos(), r * psi.sin())
    }

    /// d(x, y)/dr along the involute flank.
    fn tangent(&self, r: f64) -> (f64, f64) {
        self.point_and_tangent(r).1
    }

    /// [`Self::point`] and [`Self::tangent`] with the half angle computed once.
    fn point_and_tangent(&self, r: f64) -> ((f64, f64), (f64, f64)) {
        let rb = self.gear.base_radius;
        let psi = self.gear.half_angle_after(self.half_angle_offset, r);
        let (sp, cp) = (psi.sin(), psi.cos());
        let point = (r * cp, r * sp);
        let dpsi = (r * r - rb * rb).max(0.0).sqrt() / (rb * r);
        let dpsi = match self.gear.kind {
            Kind::External => -dpsi,
            Kind::Internal => dpsi,
        };
        (point, (cp - r * sp * dpsi, sp + r * cp * dpsi))
    }

    /// Compliances for contact at radius `rc` on the involute flank.
    pub fn compliance(&self, rc: f64) -> ToothCompliance {
        let (xp, yp) = self.point(rc);
        // The force acts along the involute normal (the line of action).
        let (tx, ty) = self.tangent(rc);
        let norm = (tx * tx + ty * ty).sqrt();
        let (dx, dy) = (-ty / norm, tx / norm);
        let load_angle = dx.abs().atan2(dy.abs());
        let (e, g, l) = (self.e, self.g, self.width);
        let integrand = |x: f64, h: f64| -> (f64, f64, f64) {
            let m = (xp - x) * dy - yp * dx;
            let area = 2.0 * h * l;
            let inertia = 2.0 * h * h * h * l / 3.0;
            (
                m * m / (e * inertia),
                1.2 * dy * dy / (g * area),
                dx * dx / (e * area),
            )
        };
        let mut acc = ToothCompliance {
            load_angle,
            ..Default::default()
        };
        let mut add = |(b, s, a): (f64, f64, f64), w: f64| {
            acc.bending += b * w;
            acc.shear += s * w;
            acc.axial += a * w;
        };
        let gear = &self.gear;
        let parts = 8;
        match gear.kind {
            Kind::External => {
                let r_lo = gear.base_radius.max(gear.root_radius);
                let rule = &self.rule;
                // Involute part, from its start to the contact point (parametrised by r).
                let sums = rule.integrate3(r_lo, rc, parts, |r| {
                    let ((x, h), (dxdr, _)) = self.point_and_tangent(r);
                    let v = integrand(x, h);
                    [v.0 * dxdr, v.1 * dxdr, v.2 * dxdr]
                });
                add((sums[0], sums[1], sums[2]), 1.0);
                // Below the base circle: a straight flank parallel to the centreline.
                if gear.root_radius < gear.base_radius {
                    let (xb, yb) = self.point(gear.base_radius);
                    let xf = (gear.root_radius.powi(2) - yb * yb).max(0.0).sqrt();
                    let sums = rule.integrate3(xf, xb, 2, |x| {
                        let v = integrand(x, yb);
                        [v.0, v.1, v.2]
                    });
                    add((sums[0], sums[1], sums[2]), 1.0);
                }
                acc.u_f = xp - yp * (dx / dy).abs() - gear.root_radius;
            }
            Kind::Internal => {
                // From the contact point outwards to the root circle (x grows with r).
                let rule = &self.rule;
                let sums = rule.integrate3(rc, gear.root_radius, parts, |r| {
                    let ((x, h), (dxdr, _)) = self.point_and_tangent(r);
                    let v = integrand(x, h);
                    [v.0 * dxdr, v.1 * dxdr, v.2 * dxdr]
                });
                add((sums[0], sums[1], sums[2]), 1.0);
                acc.u_f = gear.root_radius - (xp + yp * (dx / dy).abs());
            }
        }
        acc
    }

    /// Compliances for contact at radius `rc` of a tooth with a root crack whose tip lies
    /// `h_q` [m] from the centreline (on the cracked side; negative once the crack has
    /// passed the centreline), see [`crate::tooth_fault`].
    ///
    /// Every section whose half thickness h reaches the crack's limiting line (the line
    /// through the crack tip parallel to the centreline, Tian 2004) keeps only the part
    /// between the uncracked flank and that line: bending and shear use the section of
    /// [`cracked_section`]; the axial term keeps the whole section (the crack is on the
    /// tension side and closes under the compressive normal force, as in Tian and Wu et
    /// al. 2008). The integration is split where the limiting line meets the flank, where
    /// the integrand jumps. Load angle and u_f are those of the healthy tooth.
    pub fn cracked_compliance(&self, rc: f64, h_q: f64) -> ToothCompliance {
        let (xp, yp) = self.point(rc);
        let (tx, ty) = self.tangent(rc);
        let norm = (tx * tx + ty * ty).sqrt();
        let (dx, dy) = (-ty / norm, tx / norm);
        let (e, g, l) = (self.e, self.g, self.width);
        let integrand = |x: f64, h: f64| -> [f64; 3] {
            let m = (xp - x) * dy - yp * dx;
            let (area, inertia) = cracked_section(h, h_q, l);
            [
                m * m / (e * inertia),
                1.2 * dy * dy / (g * area),
                dx * dx / (e * 2.0 * h * l),
            ]
        };
        let on_flank = |r: f64| {
            let ((x, h), (dxdr, _)) = self.point_and_tangent(r);
            integrand(x, h).map(|v| v * dxdr)
        };
        let rule = &self.rule;
        let parts = 8;
        let gear = &self.gear;
        let mut sum = [0.0; 3];
        let mut add = |v: [f64; 3]| (0..3).for_each(|k| sum[k] += v[k]);
        let split = self.limiting_line_radius(h_q);
        match gear.kind {
            Kind::External => {
                let r_lo = gear.base_radius.max(gear.root_radius);
                // max/min rather than clamp: no panic for a contact outside the flank.
                let r_g = split.max(r_lo).min(rc);
                add(rule.integrate3(r_lo, r_g, parts, on_flank));
                if r_g < rc {
                    add(rule.integrate3(r_g, rc, parts, on_flank));
                }
                if gear.root_radius < gear.base_radius {
                    let (xb, yb) = self.point(gear.base_radius);
                    let xf = (gear.root_radius.powi(2) - yb * yb).max(0.0).sqrt();
                    add(rule.integrate3(xf, xb, 2, |x| integrand(x, yb)));
                }
            }
            Kind::Internal => {
                let r_g = split.max(rc).min(gear.root_radius);
                if r_g > rc {
                    add(rule.integrate3(rc, r_g, parts, on_flank));
                }
                add(rule.integrate3(r_g, gear.root_radius, parts, on_flank));
            }
        }
        // Load angle and u_f as in [`Self::compliance`] (the same expressions).
        let u_f = match gear.kind {
            Kind::External => xp - yp * (dx / dy).abs() - gear.root_radius,
            Kind::Internal => gear.root_radius - (xp + yp * (dx / dy).abs()),
        };
        ToothCompliance {
            bending: sum[0],
            shear: sum[1],
            axial: sum[2],
            load_angle: dx.abs().atan2(dy.abs()),
            u_f,
        }
    }

    /// Radius where the crack's limiting line at `h_q` from the centreline meets the
    /// cracked flank [m]: sections between it and the root are reduced. The flank's half
    /// thickness exceeds every admissible h_q between the root and its peak, so the
    /// reduced sections form one interval ending here (bisection on the one crossing).
    /// Past the centreline (h_q <= 0) the line never meets the flank: the tip radius is
    /// returned for an external tooth (everything reduced), and for the internal the tip
    /// radius too (the reduced interval runs from the root down to the tip).
    fn limiting_line_radius(&self, h_q: f64) -> f64 {
        let gear = &self.gear;
        let h = |r: f64| self.point(r).1;
        let reached = |r: f64| h(r) >= h_q;
        // The interval where `reached` flips: [reached, not reached] for the external,
        // [not reached, reached] for the internal tooth.
        let (mut lo, mut hi) = match gear.kind {
            Kind::External => (gear.base_radius.max(gear.root_radius), gear.tip_radius),
            Kind::Internal => (gear.tip_radius, gear.root_radius),
        };
        let inside = match gear.kind {
            Kind::External => reached(hi),
            Kind::Internal => reached(lo),
        };
        if h_q <= 0.0 || inside || h_q.is_nan() {
            return gear.tip_radius;
        }
        for _ in 0..64 {
            let mid = 0.5 * (lo + hi);
            let low_side = match gear.kind {
                Kind::External => reached(mid),
                Kind::Internal => !reached(mid),
            };
            if low_side {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Half thickness y of the tooth at the root circle, where a root crack starts [m]:
    /// on the straight flank below the base circle for an external tooth whose root lies
    /// inside it, on the involute otherwise.
    pub fn root_half_thickness(&self) -> f64 {
        let gear = &self.gear;
        match gear.kind {
            Kind::External if gear.root_radius < gear.base_radius => self.point(gear.base_radius).1,
            _ => self.point(gear.root_radius).1,
        }
    }

    /// Half thickness y of the tooth (distance of the involute flank from the centreline)
    /// at radius `r` [m].
    pub fn half_thickness(&self, r: f64) -> f64 {
        self.point(r).1
    }

    /// Half angle of the tooth at the root circle theta_f [rad] (for the foundation term).
    pub fn root_half_angle(&self) -> f64 {
        let gear = &self.gear;
        match gear.kind {
            Kind::External if gear.root_radius < gear.base_radius => {
                let (_, yb) = self.point(gear.base_radius);
                (yb / gear.root_radius).clamp(-1.0, 1.0).asin()
            }
            _ => gear.half_angle(gear.root_radius),
        }
    }
}

/// Smallest section thickness the cracked beam integral uses, 1 nm [m]: a section cut
/// through by an inadmissible crack stays finite (a huge compliance, no division by zero).
pub(crate) const MIN_LIGAMENT: f64 = 1e-9;

/// Area A [m^2] and second moment of area I [m^4] of a section of half thickness `h` [m]
/// and width `width` [m] with a root crack whose tip lies `h_q` [m] from the centreline
/// (Tian 2004; Wu, Zuo and Parey 2008): where the section reaches the crack's limiting
/// line (h > h_q) only the part from the uncracked flank (-h) to the line (h_q) carries,
/// A = (h + h_q) L and I = (h + h_q)^3 L / 12; a section narrower than h_q is whole,
/// A = 2 h L and I = (2 h)^3 L / 12. One formula for both: t = h + min(h, h_q). A crack
/// past the centreline (h_q < 0) leaves t = h - |h_q| on every section. The shift of the
/// neutral axis of the unsymmetric section is neglected, as in the papers. A section cut
/// through (t <= 0, only for a crack longer than the tooth allows) is given the smallest
/// positive thickness [`MIN_LIGAMENT`], so that its compliance is huge but finite.
pub(crate) fn cracked_section(h: f64, h_q: f64, width: f64) -> (f64, f64) {
    let t = (h + h.min(h_q)).max(MIN_LIGAMENT);
    (t * width, t * t * t * width / 12.0)
}

/// Eqs. (2)-(4) of the paper (Yang and Lin 1987; Tian 2004): bending, shear and axial
/// compliances of a tooth whose root circle coincides with its base circle, as closed
/// integrals over the involute angle. `alpha1` is the load angle at the contact point,
/// `alpha2` the half tooth angle at the base circle. Used to check the beam integral.
pub fn closed_form_compliance(
    alpha1: f64,
    alpha2: f64,
    e: f64,
    nu: f64,
    width: f64,
) -> (f64, f64, f64) {
    let rule = GaussLegendre::new(32);
    let c1 = alpha1.cos();
    let den = |a: f64| a.sin() + (alpha2 - a) * a.cos();
    let kb = rule.integrate(-alpha1, alpha2, 8, |a| {
        let num = 1.0 + c1 * ((alpha2 - a) * a.sin() - a.cos());
        3.0 * num * num * (alpha2 - a) * a.cos() / (2.0 * e * width * den(a).powi(3))
    });
    let ks = rule.integrate(-alpha1, alpha2, 8, |a| {
        1.2 * (1.0 + nu) * (alpha2 - a) * a.cos() * c1 * c1 / (e * width * den(a))
    });
    let ka = rule.integrate(-alpha1, alpha2, 8, |a| {
        (alpha2 - a) * a.cos() * alpha1.sin().powi(2) / (2.0 * e * width * den(a))
    });
    (kb, ks, ka)
}
