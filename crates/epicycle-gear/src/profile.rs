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
pub struct GaussLegendre {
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
