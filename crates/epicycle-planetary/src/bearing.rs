//! The sun's rolling-element bearing: nonlinear Hertz point contact (Eqs. 10-13).
//!
//! Ball i sits at the fixed-frame angle phi_i = theta_cage + 2 pi (i - 1) / N_b; the cage
//! turns at the fraction (1 - (d / D) cos alpha_0) / 2 of the inner ring (the sun shaft),
//! the outer ring being fixed in the housing. With the inner ring displaced by (x, y) in the
//! fixed frame, ball i is compressed by delta_i = x cos phi_i + y sin phi_i - c_r (radial
//! clearance c_r) and pushes back with K_c delta_i^(3/2) when delta_i > 0. The force enters
//! the equations of motion directly; the equivalent stiffness of Eq. (13) is an output.

use epicycle_gear::trig::F64x2;
use epicycle_params::{BearingModel, SunBearing};
use serde::Serialize;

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
    /// cos and sin of each ball's offset 2 pi (i - 1) / N_b from the cage angle.
    offsets: Vec<(f64, f64)>,
    /// The same offsets two balls at a time, ([cos, cos], [sin, sin]), padded to an even
    /// number of balls with a ball at (0, 0), which never touches: see `force_sum`.
    #[serde(skip)]
    pairs: Vec<[[f64; 2]; 2]>,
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

impl HertzBearing {
    /// From the parameters; `None` when the model is "none".
    pub fn from_params(p: &SunBearing) -> Option<Self> {
        if p.model == BearingModel::None {
            return None;
        }
        let step = std::f64::consts::TAU / p.balls as f64;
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
        Some(Self {
            balls: p.balls as usize,
            contact_stiffness: p.contact_stiffness_n_per_m1_5,
            clearance: p.clearance_um * 1e-6,
            damping: p.damping_n_s_per_m,
            cage_ratio: 0.5
                * (1.0
                    - p.ball_diameter_mm / p.pitch_diameter_mm
                        * p.contact_angle_deg.to_radians().cos()),
            offsets,
            pairs,
        })
    }

    /// Restoring force for an inner-ring displacement (x, y) and velocity (vx, vy) in the
    /// fixed frame and a shaft rotation angle `theta_shaft` [rad].
    #[inline]
    pub fn force(&self, x: f64, y: f64, vx: f64, vy: f64, theta_shaft: f64) -> BearingForce {
        self.force_at(x, y, vx, vy, (self.cage_ratio * theta_shaft).sin_cos())
    }

    /// [`Self::force`] with the (sin, cos) of the cage angle given.
    #[inline]
    pub fn force_at(&self, x: f64, y: f64, vx: f64, vy: f64, cage: (f64, f64)) -> BearingForce {
        self.force_sum::<true>(x, y, vx, vy, cage)
    }

    /// [`Self::force_at`]; without `STIFFNESS` only the force (the right-hand side needs
    /// the equivalent stiffness and the loaded balls only as outputs), the rest zero.
    ///
    /// Ball i at phi_i = theta_cage + o_i is compressed by x cos phi_i + y sin phi_i - c_r
    /// = x' cos o_i + y' sin o_i - c_r, (x', y') being the displacement in the frame that
    /// turns with the cage: the force is summed in that frame and turned back once, two
    /// balls at a time in SIMD lanes (an unloaded ball of a loaded pair adds a zero
    /// force). This sums in another order than ball by ball: the force changes by
    /// rounding.
    #[inline(always)]
    pub(crate) fn force_sum<const STIFFNESS: bool>(
        &self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        cage: (f64, f64),
    ) -> BearingForce {
        let (sc, cc) = cage;
        let xc = F64x2::splat(cc * x + sc * y);
        let yc = F64x2::splat(cc * y - sc * x);
        let (kc, cl) = (
            F64x2::splat(self.contact_stiffness),
            F64x2::splat(self.clearance),
        );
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
        let (fx, fy) = (fx.sum(), fy.sum());
        let mut out = BearingForce {
            fx: -(cc * fx - sc * fy) - self.damping * vx,
            fy: -(sc * fx + cc * fy) - self.damping * vy,
            ..BearingForce::default()
        };
        if STIFFNESS {
            for &(co, so) in &self.offsets {
                let c = cc * co - sc * so;
                let s = sc * co + cc * so;
                let d = x * c + y * s - self.clearance;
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
    /// downward load `load` [N] at zero shaft angle; (0, 0) without load.
    pub fn equivalent_stiffness_under(&self, load: f64) -> (f64, f64) {
        if load <= 0.0 {
            return (0.0, 0.0);
        }
        // Bisection on the downward deflection: the restoring force grows monotonically.
        let (mut lo, mut hi) = (0.0, 1e-3);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.force(0.0, -mid, 0.0, 0.0, 0.0).fy < load {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let f = self.force(0.0, -0.5 * (lo + hi), 0.0, 0.0, 0.0);
        (f.kx, f.ky)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pure_radial_load_matches_direct_sum() {
        let p = SunBearing {
            clearance_um: 1.0,
            ..SunBearing::default()
        };
        let p = SunBearing {
            model: BearingModel::Hertz,
            balls: 9,
            contact_stiffness_n_per_m1_5: 1.334e10,
            ball_diameter_mm: 7.94,
            pitch_diameter_mm: 39.04,
            ..p
        };
        let b = HertzBearing::from_params(&p).unwrap();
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
}
