//! Mesh phases (Parker and Lin 2004) and the phase between the two meshes of one planet.
//!
//! Positions in a mesh cycle are counted in base pitches, tau in [0, 1), from the instant a
//! tooth pair enters contact at the start of the path of contact. With the sun turning
//! counter-clockwise relative to the carrier, planet n's sun mesh lags planet 1's by
//! frac(z_s psi_n / 2 pi) cycles and its ring mesh by frac(-z_r psi_n / 2 pi); for a set
//! that assembles the two are equal.
//!
//! The ring mesh of a planet is offset from its sun mesh by a constant that follows from
//! the tooth geometry: the two meshes load opposite flanks of the planet teeth, on lines of
//! action tangent to the planet base circle at the angles pi - alpha_w,sp (towards the sun)
//! and alpha_w,rp (towards the ring). For a planet orientation theta_p (tooth centreline
//! angle in the carrier frame, planet on the x axis) the loaded flanks start on the base
//! circle at theta_p + psi_b and theta_p - psi_b (psi_b the planet's base half angle), so the
//! roll distances are rho_p,sun = r_bp (theta_p + psi_b - pi + alpha_w,sp) and
//! rho_p,ring = r_bp (alpha_w,rp - theta_p + psi_b), each modulo the base pitch. Both advance
//! at z_p / 2 pi cycles per radian of (clockwise) planet rotation; their difference is
//! [`MeshPhases::ring_sun`].

use crate::geometry::PlanetarySet;
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// Mesh phases of a planetary set, in mesh cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshPhases {
    /// Lag of planet n's sun-planet mesh behind planet 1's, frac(z_s psi_n / 2 pi).
    pub sun: Vec<f64>,
    /// Lag of planet n's ring-planet mesh behind planet 1's, frac(-z_r psi_n / 2 pi).
    pub ring: Vec<f64>,
    /// Position of a planet's ring mesh minus that of its sun mesh, in [0, 1).
    pub ring_sun: f64,
    /// Sun-mesh position of planet 1 when its orientation angle is zero.
    pub sun_at_zero: f64,
}

fn frac(x: f64) -> f64 {
    let f = x - x.floor();
    if (1.0 - f).abs() < 1e-12 { 0.0 } else { f }
}

impl MeshPhases {
    /// Phases of the set.
    pub fn new(set: &PlanetarySet) -> Self {
        let zs = set.sun.teeth as f64;
        let zr = set.ring.teeth as f64;
        let psi1 = set.planet_angles.first().copied().unwrap_or(0.0);
        let sun = set
            .planet_angles
            .iter()
            .map(|p| frac(zs * (p - psi1) / TAU))
            .collect();
        let ring = set
            .planet_angles
            .iter()
            .map(|p| frac(-zr * (p - psi1) / TAU))
            .collect();
        let sp = &set.sun_planet;
        let rp = &set.ring_planet;
        let pb = sp.base_pitch;
        let rbp = set.planet.base_radius;
        let psi_b = set.planet.base_half_angle();
        // Sun mesh at planet orientation zero: roll on the sun = tangent length - roll on planet.
        let rho_p_sun = rbp * (psi_b - PI + sp.working_pressure_angle);
        let tau_sun = (sp.tangent_length() - rho_p_sun - sp.roll_start) / pb;
        let rho_p_ring = rbp * (rp.working_pressure_angle + psi_b);
        let tau_ring = (rho_p_ring - rp.roll_start) / pb;
        Self {
            sun,
            ring,
            ring_sun: frac(tau_ring - tau_sun),
            sun_at_zero: frac(tau_sun),
        }
    }

    /// Sun-mesh position of planet n for a planet rotation `theta_p` relative to the carrier
    /// (counter-clockwise positive), when all planets start at orientation zero.
    pub fn sun_position(&self, n: usize, theta_p: f64, zp: f64) -> f64 {
        frac(self.sun_at_zero - zp * theta_p / TAU - self.sun[n])
    }
}
