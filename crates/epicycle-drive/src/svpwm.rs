//! Space-vector PWM: sector, dwell times and the seven-segment centre-aligned pattern.
//!
//! The six active vectors `V1..V6` (switching states 100, 110, 010, 011, 001, 101) have
//! magnitude `2 Vdc / 3` at angles `(n - 1) 60 deg`. A reference of magnitude `|v|` at angle
//! `theta` inside sector `n` (angle `g = theta - (n - 1) 60 deg`) is synthesised over one
//! period by the dwell fractions
//!
//! ```text
//! t1 = sqrt3 |v| / Vdc sin(60 deg - g),  t2 = sqrt3 |v| / Vdc sin(g),  t0 = 1 - t1 - t2
//! ```
//!
//! split as `V0 V_n V_{n+1} V7 V_{n+1} V_n V0` (t0/4, t1/2, t2/2, t0/2, ...): each leg's
//! upper switch is on for a centred interval of fraction `d_k = t1 s_n[k] + t2 s_{n+1}[k] + t0/2`.
//! The linear range is the inscribed circle `|v| <= Vdc / sqrt3`. Beyond it (`t1 + t2 > 1`)
//! the dwell times are scaled to `t1 + t2 = 1`, which keeps the vector's angle and puts it
//! on the hexagon (over-modulation limited to the hexagon, no zero vector).

use crate::motor::clarke;

/// Switching states of the active vectors V1..V6 (upper switch of a, b, c on).
pub(crate) const STATES: [[u8; 3]; 6] = [
    [1, 0, 0],
    [1, 1, 0],
    [0, 1, 0],
    [0, 1, 1],
    [0, 0, 1],
    [1, 0, 1],
];

/// Dwell times of one PWM period, as fractions of the period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Dwell {
    /// Sector 1..=6.
    pub sector: usize,
    /// Fraction of the first active vector V_n.
    pub t1: f64,
    /// Fraction of the second active vector V_{n+1}.
    pub t2: f64,
    /// Fraction of the zero vectors (V0 and V7 together).
    pub t0: f64,
    /// Whether the reference was beyond the hexagon and was scaled back onto it.
    pub overmodulated: bool,
}

/// Sector and dwell fractions of the reference `v = [v_alpha, v_beta]` [V] at DC link `vdc` [V].
#[inline]
pub(crate) fn dwell(v: [f64; 2], vdc: f64) -> Dwell {
    let mag = v[0].hypot(v[1]);
    let mut th = v[1].atan2(v[0]);
    if th < 0.0 {
        th += 2.0 * std::f64::consts::PI;
    }
    let sixty = std::f64::consts::FRAC_PI_3;
    let mut n = (th / sixty) as usize;
    if n > 5 {
        n = 5;
    }
    let g = th - n as f64 * sixty;
    let m = 3f64.sqrt() * mag / vdc;
    let mut t1 = m * (sixty - g).sin();
    let mut t2 = m * g.sin();
    let s = t1 + t2;
    let over = s > 1.0;
    if over {
        t1 /= s;
        t2 /= s;
    }
    Dwell {
        sector: n + 1,
        t1,
        t2,
        t0: (1.0 - t1 - t2).max(0.0),
        overmodulated: over,
    }
}

/// Duty cycles (upper switch on-fraction) of legs a, b, c for the reference `v` [V].
#[inline]
pub(crate) fn duties(v: [f64; 2], vdc: f64) -> [f64; 3] {
    let d = dwell(v, vdc);
    let s1 = STATES[d.sector - 1];
    let s2 = STATES[d.sector % 6];
    let mut out = [0.0; 3];
    for k in 0..3 {
        out[k] = (d.t1 * s1[k] as f64 + d.t2 * s2[k] as f64 + 0.5 * d.t0).clamp(0.0, 1.0);
    }
    out
}

/// The alpha-beta voltage [V] that duty cycles `d` produce on average at DC link `vdc`.
#[inline]
pub(crate) fn average_voltage(d: [f64; 3], vdc: f64) -> [f64; 2] {
    clarke([d[0] * vdc, d[1] * vdc, d[2] * vdc])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn dwell_times_follow_the_sector_geometry() {
        let vdc = 540.0;
        for k in 0..360 {
            let th = (k as f64 + 0.5) * PI / 180.0;
            let mag = 0.8 * vdc / 3f64.sqrt();
            let v = [mag * th.cos(), mag * th.sin()];
            let d = dwell(v, vdc);
            assert_eq!(d.sector, (k / 60) + 1);
            // The dwell-weighted active vectors reproduce the reference.
            let a1 = (d.sector - 1) as f64 * PI / 3.0;
            let a2 = d.sector as f64 * PI / 3.0;
            let vm = 2.0 * vdc / 3.0;
            let re = vm * (d.t1 * a1.cos() + d.t2 * a2.cos());
            let im = vm * (d.t1 * a1.sin() + d.t2 * a2.sin());
            assert!((re - v[0]).abs() < 1e-9 && (im - v[1]).abs() < 1e-9);
            assert!(d.t0 >= 0.0 && !d.overmodulated);
            // And so do the duty cycles (the average of the centred pattern).
            let avg = average_voltage(duties(v, vdc), vdc);
            assert!((avg[0] - v[0]).abs() < 1e-9 && (avg[1] - v[1]).abs() < 1e-9);
        }
    }

    #[test]
    fn linear_limit_is_vdc_over_sqrt3() {
        let vdc = 540.0;
        let lim = vdc / 3f64.sqrt();
        for k in 0..720 {
            let th = k as f64 * PI / 360.0;
            let at = |m: f64| dwell([m * th.cos(), m * th.sin()], vdc);
            let inside = at(lim * (1.0 - 1e-9));
            assert!(!inside.overmodulated && inside.t0 >= -1e-12);
        }
        // On the circle the zero vector vanishes exactly at the sector centres (30 deg).
        let th = PI / 6.0;
        let d = dwell([lim * th.cos(), lim * th.sin()], vdc);
        assert!(d.t0.abs() < 1e-12, "{d:?}");
        // Slightly beyond, the centre of a sector over-modulates.
        let d = dwell([1.001 * lim * th.cos(), 1.001 * lim * th.sin()], vdc);
        assert!(d.overmodulated);
    }

    #[test]
    fn overmodulation_keeps_the_angle_on_the_hexagon() {
        let vdc = 540.0;
        for k in 0..36 {
            let th = k as f64 * PI / 18.0 + 0.1;
            let v = [1000.0 * th.cos(), 1000.0 * th.sin()];
            let avg = average_voltage(duties(v, vdc), vdc);
            let ang = avg[1].atan2(avg[0]);
            let mut dth = ang - th;
            dth = (dth + PI).rem_euclid(2.0 * PI) - PI;
            assert!(dth.abs() < 1e-9, "angle error {dth}");
            // On the hexagon: the distance to the centre along the apothem direction is Vdc/sqrt3.
            let g = th.rem_euclid(PI / 3.0) - PI / 6.0;
            let r = avg[0].hypot(avg[1]) * g.cos();
            assert!((r - vdc / 3f64.sqrt()).abs() < 1e-9, "{r}");
        }
    }
}
