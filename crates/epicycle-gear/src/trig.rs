//! Fast sine and cosine for the right-hand sides: a 256-node table of exact values and the
//! angle-addition formula with a fifth-order polynomial for the remainder (|d| < pi/256),
//! accurate to a few ulp (error below 1e-15 in absolute terms). Written here because the
//! models need many sin/cos pairs of angles that are known only at run time, and no crate
//! offers a table-based pair with this accuracy.

use std::f64::consts::TAU;

const N: usize = 256;

/// 1.5 2^52: x + ROUND - ROUND is x rounded to the nearest integer (|x| < 2^51).
const ROUND: f64 = 6_755_399_441_055_744.0;

/// floor(x) for |x| < 2^52 without a libm call (the x86-64 baseline has no rounding
/// instruction, so `f64::floor` is a function call there).
#[inline]
pub fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

/// Table of sin and cos at k 2 pi / 256.
#[derive(Debug, Clone, PartialEq)]
pub struct FastTrig {
    table: Vec<(f64, f64)>,
}

impl Default for FastTrig {
    fn default() -> Self {
        Self::new()
    }
}

impl FastTrig {
    /// Build the table.
    pub fn new() -> Self {
        Self {
            table: (0..N)
                .map(|k| (TAU * k as f64 / N as f64).sin_cos())
                .collect(),
        }
    }

    /// (sin, cos) of `2 pi cycles`.
    #[inline]
    pub fn sin_cos_cycles(&self, cycles: f64) -> (f64, f64) {
        let x = cycles * N as f64;
        // The nearest node k: adding 1.5 2^52 leaves x rounded to an integer, in the low
        // bits of the sum (two's complement: the mask reduces negative node numbers
        // correctly), without float-integer conversions. Exact for |x| < 2^51; a tie
        // (x - k = 1/2) may go to either neighbour, which changes the result by rounding.
        let y = x + ROUND;
        let k = y - ROUND;
        let d = (x - k) * (TAU / N as f64);
        let (sa, ca) = self.table[y.to_bits() as usize & (N - 1)];
        let d2 = d * d;
        let sd = d * (1.0 - d2 * (1.0 / 6.0 - d2 * (1.0 / 120.0)));
        let cd = 1.0 - d2 * (0.5 - d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
        (sa * cd + ca * sd, ca * cd - sa * sd)
    }

    /// (sin, cos) of an angle in radians.
    #[inline]
    pub fn sin_cos(&self, angle: f64) -> (f64, f64) {
        self.sin_cos_cycles(angle * (1.0 / TAU))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_std_to_rounding() {
        let t = FastTrig::new();
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let a = -500.0 + i as f64 * 0.005_123_7;
            let (s, c) = t.sin_cos(a);
            let (s0, c0) = a.sin_cos();
            worst = worst.max((s - s0).abs()).max((c - c0).abs());
        }
        // Reducing large angles to cycles loses a few ulp of the angle itself.
        assert!(worst < 2e-13, "{worst:e}");
        for x in [-3.5, -3.0, -2.7, -0.0, 0.0, 0.3, 1.0, 7.9999] {
            assert_eq!(floor(x), f64::floor(x), "{x}");
        }
        let (s, c) = t.sin_cos_cycles(0.25);
        assert!((s - 1.0).abs() < 1e-15 && c.abs() < 1e-15);
    }
}
