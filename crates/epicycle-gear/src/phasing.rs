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
    /// Position of a planet tooth's ring-mesh pair minus that of its own sun-mesh pair,
    /// not reduced to a cycle (about -z_p / 2: a tooth reaches the ring half a planet
    /// revolution after the sun); `ring_sun` is its fractional part.
    pub ring_sun_unwrapped: f64,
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
            ring_sun_unwrapped: tau_ring - tau_sun,
        }
    }

    /// Sun-mesh position of planet n for a planet rotation `theta_p` relative to the carrier
    /// (counter-clockwise positive), when all planets start at orientation zero.
    pub fn sun_position(&self, n: usize, theta_p: f64, zp: f64) -> f64 {
        frac(self.sun_at_zero - zp * theta_p / TAU - self.sun[n])
    }
}

/// One of a planet's two meshes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MeshSide {
    /// The sun-planet mesh.
    Sun,
    /// The ring-planet mesh.
    Ring,
}

/// Which gear a tooth belongs to, for [`tooth_engagements`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum ToothOf {
    /// The sun.
    Sun,
    /// Planet n (0-based).
    Planet(usize),
    /// The ring.
    Ring,
}

/// Where one tooth comes into one mesh of one planet, in that mesh's position tau
/// (base pitches, as the dynamic model counts them: the sun mesh of planet n at
/// tau_s = sun_phase0_n - z_p (theta_p - theta_c) / 2 pi, its ring mesh at tau_s + ring_sun).
///
/// The pair that holds the tooth enters contact at tau = `entry` + j `period` (j any
/// integer) and stays in contact for a contact ratio of cycles after each entry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ToothEngagement {
    /// The planet (0-based).
    pub planet: usize,
    /// Its mesh.
    pub mesh: MeshSide,
    /// Mesh cycles between two engagements of the tooth: z_s, z_p or z_r.
    pub period: f64,
    /// A mesh position at which the tooth's pair enters contact, in [0, period).
    pub entry: f64,
    /// 1 / `period`.
    inv_period: f64,
}

impl ToothEngagement {
    /// Cycles since the tooth's pair last entered contact at mesh position `tau`, in
    /// [0, period). Evaluated in the right-hand side: without a call to fmod or floor
    /// (libm calls on the baseline target), by the truncation of a cast corrected for
    /// negative arguments.
    #[inline(always)]
    pub fn since_entry(&self, tau: f64) -> f64 {
        let x = (tau - self.entry) * self.inv_period;
        let whole = x as i64 as f64;
        let whole = if whole > x { whole - 1.0 } else { whole };
        (x - whole) * self.period
    }
}

/// Planet angles [deg] at which `planets` planets assemble between a sun of `sun_teeth`
/// and a ring of `ring_teeth`: `None` when (z_s + z_r) / N is an integer (equal spacing,
/// the parameter file's default), else for each planet i the nearest multiple of
/// 360 / (z_s + z_r) deg to i 360 / N deg (`planets.angles_deg`).
pub fn assembling_angles_deg(sun_teeth: u32, ring_teeth: u32, planets: usize) -> Option<Vec<f64>> {
    let sum = (sun_teeth + ring_teeth) as usize;
    if sum % planets == 0 {
        return None;
    }
    let pitch = 360.0 / sum as f64;
    Some(
        (0..planets)
            .map(|i| (sum as f64 * i as f64 / planets as f64).round() * pitch)
            .collect(),
    )
}

/// Sun-mesh position of planet n at zero planet rotation, as the dynamic model sets it.
pub fn sun_phase0(phases: &MeshPhases, n: usize) -> f64 {
    phases.sun_at_zero - phases.sun[n]
}

/// Every mesh the tooth `tooth` of `of` takes part in, and when.
///
/// Teeth are numbered in the order they come into mesh (sun and ring teeth with planet 1,
/// planet teeth with the sun), tooth 0 being the one whose pair is nearest the pitch
/// point at zero rotation angles. With the sun turning counter-clockwise relative to the
/// carrier, a sun tooth meets planet n z_s (psi_n - psi_1) / 2 pi cycles after planet 1
/// (rounded to the pair that enters then), a ring tooth z_r (psi_n - psi_1) / 2 pi cycles
/// before; a planet tooth enters the ring mesh `ring_sun_unwrapped` cycles' worth of
/// planet rotation after the sun mesh.
pub fn tooth_engagements(
    set: &PlanetarySet,
    phases: &MeshPhases,
    of: ToothOf,
    tooth: u32,
) -> Vec<ToothEngagement> {
    let k = tooth as f64;
    let psi1 = set.planet_angles.first().copied().unwrap_or(0.0);
    // Position of the pitch point, in cycles from a pair's entry.
    let pitch = |pair: &crate::MeshPair, rb1: f64| {
        (rb1 * pair.working_pressure_angle.tan() - pair.roll_start) / pair.base_pitch
    };
    let p_sun = pitch(&set.sun_planet, set.sun.base_radius);
    let p_ring = pitch(&set.ring_planet, set.planet.base_radius);
    let ring_at = |n: usize| sun_phase0(phases, n) + phases.ring_sun;
    let engagement = |planet: usize, mesh: MeshSide, period: f64, entry: f64| ToothEngagement {
        planet,
        mesh,
        period,
        entry: entry.rem_euclid(period),
        inv_period: 1.0 / period,
    };
    let planets = set.planet_angles.len();
    match of {
        ToothOf::Sun => {
            let zs = set.sun.teeth as f64;
            let m0 = (sun_phase0(phases, 0) - p_sun).round();
            (0..planets)
                .map(|n| {
                    let lag = zs * (set.planet_angles[n] - psi1) / TAU;
                    let shift = (sun_phase0(phases, n) - sun_phase0(phases, 0) + lag).round();
                    engagement(n, MeshSide::Sun, zs, m0 + k + shift)
                })
                .collect()
        }
        ToothOf::Ring => {
            let zr = set.ring.teeth as f64;
            let m0 = (ring_at(0) - p_ring).round();
            (0..planets)
                .map(|n| {
                    let lead = zr * (set.planet_angles[n] - psi1) / TAU;
                    let shift = (ring_at(n) - ring_at(0) - lead).round();
                    engagement(n, MeshSide::Ring, zr, m0 + k + shift)
                })
                .collect()
        }
        ToothOf::Planet(n) => {
            let zp = set.planet.teeth as f64;
            let sun_entry = (sun_phase0(phases, n) - p_sun).round() + k;
            let ring_entry = sun_entry - phases.ring_sun_unwrapped.floor();
            vec![
                engagement(n, MeshSide::Sun, zp, sun_entry),
                engagement(n, MeshSide::Ring, zp, ring_entry),
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::assembling_angles_deg;

    #[test]
    fn planets_assemble_equally_spaced_or_on_the_nearest_tooth_pitch() {
        // 17 + 88 = 105 teeth: 3 and 5 planets space equally, 4 do not.
        assert_eq!(assembling_angles_deg(17, 88, 3), None);
        assert_eq!(assembling_angles_deg(17, 88, 5), None);
        let pitch = 360.0 / 105.0;
        let a = assembling_angles_deg(17, 88, 4).unwrap();
        assert_eq!(a.len(), 4);
        for (i, a) in a.iter().enumerate() {
            let k = a / pitch;
            assert!((k - k.round()).abs() < 1e-9, "{a} deg is not on the pitch");
            assert!((a - 90.0 * i as f64).abs() <= pitch / 2.0, "{a} deg");
        }
    }
}
