//! The state layout, in one place.
//!
//! Bodies, in this order: carrier (0), ring (1), sun (2), planets 1..N (3..N+3). Each body
//! has three coordinates:
//!
//! - x, y: translation of its centre from its nominal position [m], in the frame that
//!   rotates with the carrier (for a planet the nominal position is on the carrier at the
//!   working centre distance and angle psi_n);
//! - theta: rotation [rad], absolute (fixed frame), counter-clockwise positive. A planet's
//!   rotation relative to the carrier is theta_pn - theta_c.
//!
//! The state vector is [positions (3 (N + 3)), velocities (3 (N + 3))]: the coordinate k of
//! body b is at `3 b + k`, its rate at `dof + 3 b + k`.

/// Index of the carrier.
pub const CARRIER: usize = 0;
/// Index of the ring.
pub const RING: usize = 1;
/// Index of the sun.
pub const SUN: usize = 2;
/// Index of planet n (0-based).
pub const fn planet(n: usize) -> usize {
    3 + n
}

/// Coordinate offsets within a body.
pub const X: usize = 0;
/// y offset.
pub const Y: usize = 1;
/// Rotation offset.
pub const THETA: usize = 2;

/// Number of mechanical degrees of freedom for N planets: 3 (N + 3).
pub(crate) const fn dof(planets: usize) -> usize {
    3 * (planets + 3)
}

/// Length of the state vector (positions and velocities).
pub(crate) const fn state_len(planets: usize) -> usize {
    2 * dof(planets)
}

/// Index of coordinate `k` of body `b` in the position half.
pub const fn pos(b: usize, k: usize) -> usize {
    3 * b + k
}

/// Names of the coordinates, for outputs and mode shapes.
pub fn coordinate_names(planets: usize) -> Vec<String> {
    let mut names = Vec::with_capacity(dof(planets));
    for b in 0..planets + 3 {
        let body = body_name(b);
        for k in ["x", "y", "theta"] {
            names.push(format!("{body}_{k}"));
        }
    }
    names
}

/// Name of body `b`.
pub fn body_name(b: usize) -> String {
    match b {
        CARRIER => "carrier".into(),
        RING => "ring".into(),
        SUN => "sun".into(),
        p => format!("planet{}", p - 2),
    }
}
