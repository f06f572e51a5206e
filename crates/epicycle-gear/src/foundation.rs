//! Fillet-foundation compliance of Sainsot, Velex and Duverger (2004), Eq. (5) of the paper.
//!
//! 1/k_f = cos^2(alpha_m) / (E L) [ L* (u_f/S_f)^2 + M* (u_f/S_f) + P* (1 + Q* tan^2 alpha_m) ]
//!
//! with S_f = 2 r_f theta_f the root thickness, u_f the distance from the root circle to the
//! point where the line of action crosses the tooth centreline, and the coefficients
//! X*(h_f, theta_f) = A/theta_f^2 + B h_f^2 + C h_f/theta_f + D/theta_f + E h_f + F fitted by
//! Sainsot et al. to finite-element results, h_f = r_f / r_int (root over bore radius).
//! The fit is made for external gears on a hub; for the internal ring (optional) it is
//! used with the rim radius as r_int, an approximation.

/// Coefficients (A, B, C, D, E, F) of L*, M*, P*, Q* (Sainsot et al. 2004, Table 1).
const COEF: [[f64; 6]; 4] = [
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [
        -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
    ],
];

fn poly(c: &[f64; 6], hf: f64, theta: f64) -> f64 {
    c[0] / (theta * theta) + c[1] * hf * hf + c[2] * hf / theta + c[3] / theta + c[4] * hf + c[5]
}

/// Foundation compliance [m/N] for load angle `alpha_m` [rad], root radius `r_f` [m], root
/// half angle `theta_f` [rad], bore radius `r_int` [m], distance `u_f` [m], Young's
/// modulus `e` [Pa] and face width `width` [m].
pub(crate) fn compliance(
    alpha_m: f64,
    r_f: f64,
    theta_f: f64,
    r_int: f64,
    u_f: f64,
    e: f64,
    width: f64,
) -> f64 {
    let hf = r_f / r_int;
    let sf = 2.0 * r_f * theta_f;
    let [l, m, p, q] = COEF.map(|c| poly(&c, hf, theta_f));
    let ratio = u_f / sf;
    alpha_m.cos().powi(2) / (e * width)
        * (l * ratio * ratio + m * ratio + p * (1.0 + q * alpha_m.tan().powi(2)))
}
