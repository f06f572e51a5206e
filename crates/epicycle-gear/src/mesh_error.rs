//! Mesh errors of Eq. (14), functions of rotation angles only (so they follow any speed
//! profile), projected on each mesh's line of action [m]:
//!
//!   e_in = E_in sin(2 pi tau_in + zeta_i) + E_pn sin(theta_pn - mu_i alpha_i + eta_n)
//!        + E_i sin(theta_i - theta_c - mu_i (psi_n - alpha_i) + eta_i),
//!
//! i = s (mu = +1) or r (mu = -1). The first term is the mesh-frequency error
//! (single-flank tangential composite deviation), written with the mesh position tau_in
//! of [`crate::phasing`] where the paper writes z_p theta_pn + mu z_i psi_n + gamma_n; the
//! other two are the once-per-revolution (accumulated pitch, runout) errors of the planet
//! and of the central gear, theta_pn being the planet's rotation relative to the carrier.
//!
//! The hot path takes precomputed sines and cosines: per evaluation the model needs one
//! sin_cos for each planet angle and one for each central gear's angle relative to the
//! carrier, whatever the number of meshes.

use epicycle_params::MeshError;
use serde::Serialize;
use std::f64::consts::TAU;

/// amp sin(x + phi) = sin x (amp cos phi) + cos x (amp sin phi), with the constant parts
/// precomputed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Harmonic {
    /// amp cos(phi).
    pub ac: f64,
    /// amp sin(phi).
    pub as_: f64,
}

impl Harmonic {
    /// amp sin(x + phi).
    pub fn new(amp: f64, phi: f64) -> Self {
        Self {
            ac: amp * phi.cos(),
            as_: amp * phi.sin(),
        }
    }

    /// Value for (sin x, cos x).
    #[inline]
    pub fn at(&self, sin_x: f64, cos_x: f64) -> f64 {
        sin_x * self.ac + cos_x * self.as_
    }

    /// Time derivative for (sin x, cos x) and dx/dt.
    #[inline]
    pub fn rate(&self, sin_x: f64, cos_x: f64, dx: f64) -> f64 {
        (cos_x * self.ac - sin_x * self.as_) * dx
    }
}

/// The error terms of every mesh of the set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshErrors {
    /// Mesh-frequency error of sun-planet meshes, in the argument 2 pi tau.
    pub sun_mesh: Harmonic,
    /// Mesh-frequency error of ring-planet meshes, in the argument 2 pi tau.
    pub ring_mesh: Harmonic,
    /// Planet n runout seen by its sun mesh, argument theta_pn.
    pub planet_sun: Vec<Harmonic>,
    /// Planet n runout seen by its ring mesh, argument theta_pn.
    pub planet_ring: Vec<Harmonic>,
    /// Sun runout seen by planet n's mesh, argument theta_s - theta_c.
    pub sun_runout: Vec<Harmonic>,
    /// Ring runout seen by planet n's mesh, argument theta_r - theta_c.
    pub ring_runout: Vec<Harmonic>,
}

impl MeshErrors {
    /// From the parameters, for planets at `planet_angles` and working pressure angles of
    /// the sun-planet and ring-planet pairs [rad].
    pub fn new(p: &MeshError, planet_angles: &[f64], alpha_sp: f64, alpha_rp: f64) -> Self {
        let um = 1e-6;
        let eta = |n: usize| {
            let ph = &p.planet_runout_phase_deg;
            ph.get(n)
                .or(ph.first())
                .copied()
                .unwrap_or(0.0)
                .to_radians()
        };
        let n = planet_angles.len();
        Self {
            sun_mesh: Harmonic::new(
                p.sun_planet_mesh_um * um,
                p.sun_planet_mesh_phase_deg.to_radians(),
            ),
            ring_mesh: Harmonic::new(
                p.ring_planet_mesh_um * um,
                p.ring_planet_mesh_phase_deg.to_radians(),
            ),
            planet_sun: (0..n)
                .map(|i| Harmonic::new(p.planet_runout_um * um, eta(i) - alpha_sp))
                .collect(),
            planet_ring: (0..n)
                .map(|i| Harmonic::new(p.planet_runout_um * um, eta(i) + alpha_rp))
                .collect(),
            sun_runout: planet_angles
                .iter()
                .map(|psi| {
                    Harmonic::new(
                        p.sun_runout_um * um,
                        p.sun_runout_phase_deg.to_radians() - (psi - alpha_sp),
                    )
                })
                .collect(),
            ring_runout: planet_angles
                .iter()
                .map(|psi| {
                    Harmonic::new(
                        p.ring_runout_um * um,
                        p.ring_runout_phase_deg.to_radians() + (psi - alpha_rp),
                    )
                })
                .collect(),
        }
    }

    /// No errors at all.
    pub fn none(planets: usize) -> Self {
        Self {
            sun_mesh: Harmonic::default(),
            ring_mesh: Harmonic::default(),
            planet_sun: vec![Harmonic::default(); planets],
            planet_ring: vec![Harmonic::default(); planets],
            sun_runout: vec![Harmonic::default(); planets],
            ring_runout: vec![Harmonic::default(); planets],
        }
    }

    /// Sun-planet error of planet n [m], from the mesh position tau and the angles
    /// theta_pn (planet, relative to carrier) and theta_s - theta_c. Slow path, for
    /// reporting and tests; the model uses the [`Harmonic`]s directly.
    pub fn sun_planet(&self, n: usize, tau: f64, theta_p: f64, sun_rel: f64) -> f64 {
        let (sm, cm) = (TAU * tau).sin_cos();
        let (sp, cp) = theta_p.sin_cos();
        let (ss, cs) = sun_rel.sin_cos();
        self.sun_mesh.at(sm, cm) + self.planet_sun[n].at(sp, cp) + self.sun_runout[n].at(ss, cs)
    }

    /// Ring-planet error of planet n [m] (see [`Self::sun_planet`]).
    pub fn ring_planet(&self, n: usize, tau: f64, theta_p: f64, ring_rel: f64) -> f64 {
        let (sm, cm) = (TAU * tau).sin_cos();
        let (sp, cp) = theta_p.sin_cos();
        let (sr, cr) = ring_rel.sin_cos();
        self.ring_mesh.at(sm, cm) + self.planet_ring[n].at(sp, cp) + self.ring_runout[n].at(sr, cr)
    }
}
