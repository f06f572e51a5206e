//! Angle reduction for the per-grid-point sensor code: `x.rem_euclid(2 pi)` to the bit,
//! without the remainder's function call in the cases a run meets.
//!
//! Why: `f64::rem_euclid` calls `fmod` (no instruction for it on x86-64), about 46
//! instructions, and an accelerometer reduces one angle per planet at every solver grid
//! point. The remainder of a division is always exactly representable, so whenever it is
//! computed here with exact operations only it is the same number as `fmod`'s:
//!
//! - 0 <= x < 2 pi: x itself; -2 pi < x < 0: x + 2 pi, the same rounded sum as
//!   `rem_euclid` forms from `fmod`'s x;
//! - 2 pi <= x < 4 pi: x - 2 pi, exact (Sterbenz: the operands within a factor two);
//! - 4 pi <= x < 2^26 2 pi: n = trunc(x / 2 pi) (the quotient is correctly rounded, so
//!   n is never too small, at most one too large), and x - n 2 pi in two exact parts
//!   with 2 pi split into 26 and 27 significant bits: n times either part is exact for
//!   n < 2^26, x minus the first is exact by Sterbenz, and the last subtraction has an
//!   exactly representable result when n is the quotient. A result outside [0, 2 pi)
//!   means n was one too large: then, and for every other x (negative beyond -2 pi,
//!   huge, not finite), `rem_euclid` itself.

use std::f64::consts::TAU;

/// 2 pi with its 27 low significand bits cleared (26 significant bits).
const TAU_HI: f64 = f64::from_bits(TAU.to_bits() & !((1u64 << 27) - 1));
/// 2 pi - [`TAU_HI`], exactly (27 significant bits at most).
const TAU_LO: f64 = TAU - TAU_HI;
/// Up to here a quotient n times either part of 2 pi is exact.
const SPLIT_LIMIT: f64 = (1u64 << 26) as f64 * TAU;

/// `x.rem_euclid(2 pi)`, the same number to the bit.
#[inline]
pub fn rem_tau(x: f64) -> f64 {
    if (0.0..TAU).contains(&x) {
        return x;
    }
    if x < 0.0 && x > -TAU {
        return x + TAU;
    }
    if (TAU..2.0 * TAU).contains(&x) {
        return x - TAU;
    }
    if (2.0 * TAU..SPLIT_LIMIT).contains(&x) {
        let n = (x / TAU) as i64 as f64;
        let r = (x - n * TAU_HI) - n * TAU_LO;
        if (0.0..TAU).contains(&r) {
            return r;
        }
    }
    x.rem_euclid(TAU)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(x: f64) {
        assert_eq!(
            rem_tau(x).to_bits(),
            x.rem_euclid(TAU).to_bits(),
            "x = {x:e} ({:#x})",
            x.to_bits()
        );
    }

    /// The same bits as `rem_euclid` at random angles of every magnitude, at and next
    /// to every multiple of 2 pi up to past the split's limit, and at the special values.
    #[test]
    fn equals_rem_euclid_to_the_bit() {
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            s
        };
        for _ in 0..1_000_000 {
            let u = (next() >> 11) as f64 / (1u64 << 53) as f64;
            let scale = 10f64.powi((next() % 11) as i32 - 2);
            check((2.0 * u - 0.5) * scale);
        }
        let ulps = |x: f64, k: i64| f64::from_bits((x.to_bits() as i64 + k) as u64);
        for k in (-20i64..200_000).chain((0..40).map(|e| 1i64 << e)).chain([
            (1 << 26) - 1,
            1 << 26,
            (1 << 26) + 1,
        ]) {
            let x = k as f64 * TAU;
            if x == 0.0 {
                continue;
            }
            for d in -3..=3 {
                check(ulps(x, d));
                check(-ulps(x, d));
            }
        }
        for x in [
            0.0,
            -0.0,
            TAU,
            -TAU,
            2.0 * TAU,
            SPLIT_LIMIT,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            1e300,
            -1e300,
        ] {
            check(x);
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(rem_tau(x).is_nan());
        }
    }
}
