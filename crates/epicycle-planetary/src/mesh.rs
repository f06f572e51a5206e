//! The two meshes of a planet: deflections along the lines of action and the contact law.
//!
//! - [`sun_planet_deflection`], [`ring_planet_deflection`]: one mesh's deflection (or,
//!   given velocities and rates, its rate) without the mesh error, positive in contact;
//! - [`mesh_force`]: the contact law, k delta + c delta' in contact (delta > 0),
//!   k (delta + b) + c delta' in back-flank contact (delta < -b), none in the backlash b;
//! - [`mesh_energy`]: the potential energy of the same spring;
//! - [`mesh_deflections`], [`mesh_forces`]: the same for both meshes of a planet at once,
//!   in the two lanes of an [`F64x2`], lane 0 the sun-planet and lane 1 the ring-planet
//!   mesh (what the right-hand side [`crate::PlanetaryModel::rhs`] uses).
//!
//! The scalar functions are used by [`crate::PlanetaryModel::potential_energy`] and by the
//! reference model the right-hand side is tested against; the lane functions give the bits
//! of the scalar ones lane by lane (the ring mesh's signs are moved, see
//! [`mesh_deflections`]).

use epicycle_gear::F64x2;

/// Sun-planet mesh deflection [m] (or its rate [m/s], given velocities and rates):
/// (x_s - x_p) n_x + (y_s - y_p) n_y + r_bs (theta_s - theta_c) + r_bp (theta_p - theta_c),
/// n the unit vector of the line of action (force on the planet), `sun_twist` =
/// r_bs (theta_s - theta_c), `planet_twist` = r_bp (theta_p - theta_c). The mesh error is
/// not included: it is subtracted from the result.
///
/// The order of the terms is kept wherever a deflection is formed: with large angles the
/// two twists cancel to a micrometre, and any other rounding would show in the force.
#[inline(always)]
pub fn sun_planet_deflection(
    n_sun: (f64, f64),
    sun: (f64, f64),
    planet: (f64, f64),
    sun_twist: f64,
    planet_twist: f64,
) -> f64 {
    (sun.0 - planet.0) * n_sun.0 + (sun.1 - planet.1) * n_sun.1 + sun_twist + planet_twist
}

/// Ring-planet mesh deflection [m] (or its rate [m/s]):
/// (x_p - x_r) m_x + (y_p - y_r) m_y + r_br (theta_r - theta_c) - r_bp (theta_p - theta_c),
/// m the unit vector of the line of action (force on the ring), `ring_twist` =
/// r_br (theta_r - theta_c), `planet_twist` = r_bp (theta_p - theta_c). Without the mesh
/// error, as [`sun_planet_deflection`].
#[inline(always)]
pub fn ring_planet_deflection(
    n_ring: (f64, f64),
    ring: (f64, f64),
    planet: (f64, f64),
    ring_twist: f64,
    planet_twist: f64,
) -> f64 {
    (planet.0 - ring.0) * n_ring.0 + (planet.1 - ring.1) * n_ring.1 + ring_twist - planet_twist
}

/// Mesh force [N] along the line of action for the deflection `delta` [m], its rate
/// `rate` [m/s], stiffness `k` [N/m], damping `c` [N s/m] and backlash `backlash` [m].
#[inline(always)]
pub fn mesh_force(delta: f64, rate: f64, k: f64, c: f64, backlash: f64) -> f64 {
    if delta > 0.0 {
        k * delta + c * rate
    } else if delta < -backlash {
        k * (delta + backlash) + c * rate
    } else {
        0.0
    }
}

/// Potential energy [J] of a mesh of stiffness `k` [N/m] at the deflection `delta` [m]
/// (in contact, in back-flank contact beyond the backlash `backlash` [m], or none).
pub fn mesh_energy(delta: f64, k: f64, backlash: f64) -> f64 {
    if delta > 0.0 {
        0.5 * k * delta * delta
    } else if delta < -backlash {
        0.5 * k * (delta + backlash).powi(2)
    } else {
        0.0
    }
}

/// The central bodies' coordinates and twists in lanes (lane 0 sun, lane 1 ring), shared
/// by the meshes of every planet: positions (or velocities) x and y, and r_b times the
/// rotation (or rate) relative to the carrier.
#[derive(Clone, Copy)]
pub(crate) struct Central {
    /// (x_s, x_r).
    pub x: F64x2,
    /// (y_s, y_r).
    pub y: F64x2,
    /// (r_bs (theta_s - theta_c), r_br (theta_r - theta_c)).
    pub twist: F64x2,
}

/// Both meshes' deflections (or rates) of a planet at (`xp`, `yp`) with rotation (or rate)
/// `rel` relative to the carrier, mesh errors `err` in lanes: lane 0
/// [`sun_planet_deflection`], lane 1 [`ring_planet_deflection`], each minus its error.
///
/// The ring mesh is written with the signs moved so that both lanes are the same
/// expression: (x_p - x_r) m_x = (x_r - x_p)(-m_x) and - r_bp theta = (-r_bp) theta
/// exactly, so `normal` is (n, -m) and `rbp_signed` (r_bp, -r_bp), and each lane gives the
/// bits of the scalar formula.
#[inline(always)]
pub(crate) fn mesh_deflections(
    central: Central,
    normal_x: F64x2,
    normal_y: F64x2,
    (xp, yp): (f64, f64),
    rbp_signed: F64x2,
    rel: f64,
    err: F64x2,
) -> F64x2 {
    (central.x - F64x2::splat(xp)) * normal_x
        + (central.y - F64x2::splat(yp)) * normal_y
        + central.twist
        + rbp_signed * F64x2::splat(rel)
        - err
}

/// Both meshes' forces [N] (lane 0 sun-planet, lane 1 ring-planet): [`mesh_force`] in
/// lanes, without branches.
#[inline(always)]
pub(crate) fn mesh_forces(d: F64x2, dd: F64x2, k: F64x2, damping: F64x2, backlash: f64) -> F64x2 {
    let zero = F64x2::splat(0.0);
    let in_contact = d.gt(zero);
    let squeezed = d + F64x2::splat(backlash);
    let force = k * in_contact.select(d, squeezed) + damping * dd;
    (in_contact | F64x2::splat(-backlash).gt(d)).and(force)
}
