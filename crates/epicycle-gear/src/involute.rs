//! The involute function and its inverse.

/// inv(alpha) = tan(alpha) - alpha [rad].
pub fn inv(alpha: f64) -> f64 {
    alpha.tan() - alpha
}

/// The angle alpha in [0, pi/2) with inv(alpha) = `value` (Newton on a good start).
///
/// Returns `None` for a negative or non-finite value.
pub(crate) fn inv_inverse(value: f64) -> Option<f64> {
    if !(value.is_finite() && value >= 0.0) {
        return None;
    }
    if value == 0.0 {
        return Some(0.0);
    }
    // Start from the series inv(a) ~ a^3/3 for small angles, capped below pi/2.
    let mut a = (3.0 * value).cbrt().min(1.4);
    for _ in 0..60 {
        let t = a.tan();
        let f = t - a - value;
        let df = t * t; // d/da (tan a - a) = tan^2 a
        if df == 0.0 {
            break;
        }
        let step = f / df;
        a = (a - step).clamp(1e-12, std::f64::consts::FRAC_PI_2 - 1e-9);
        if step.abs() < 1e-15 {
            break;
        }
    }
    Some(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_round_trips() {
        for deg in [0.5f64, 5.0, 14.5, 20.0, 25.3, 35.0, 60.0, 80.0] {
            let a = deg.to_radians();
            let back = inv_inverse(inv(a)).unwrap();
            assert!((back - a).abs() < 1e-12, "{deg}: {back} vs {a}");
        }
        assert_eq!(inv_inverse(-1.0), None);
    }

    #[test]
    fn known_value() {
        // inv 20 deg = 0.014904383867336 (gear tables).
        assert!((inv(20f64.to_radians()) - 0.014_904_383_867_336).abs() < 1e-14);
    }
}
