//! Fast sine and cosine for the right-hand sides: a 256-node table of exact values and the
//! angle-addition formula with a fifth-order polynomial for the remainder (|d| < pi/256),
//! accurate to a few ulp (error below 1e-15 in absolute terms). Written here because the
//! models need many sin/cos pairs of angles that are known only at run time, and no crate
//! offers a table-based pair with this accuracy.
//!
//! [`F64x2`] holds two f64 lanes (SSE2 on x86-64, the baseline, so portable there; a plain
//! pair elsewhere), for right-hand sides that compute two like quantities side by side;
//! [`FastTrig::sin_cos_cycles2`] takes two arguments at once with the scalar results.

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
    /// A fixed-size array: a masked index needs no bounds check.
    table: Box<[(f64, f64); N]>,
}

impl Default for FastTrig {
    fn default() -> Self {
        Self::new()
    }
}

impl FastTrig {
    /// Build the table.
    pub fn new() -> Self {
        let table: Vec<(f64, f64)> = (0..N)
            .map(|k| (TAU * k as f64 / N as f64).sin_cos())
            .collect();
        Self {
            table: table.into_boxed_slice().try_into().expect("N entries"),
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

    /// [`Self::sin_cos_cycles`] of two arguments at once (the same operations in two
    /// SIMD lanes, so the same results): (sin, cos), lane by lane.
    #[inline(always)]
    pub fn sin_cos_cycles2(&self, cycles: F64x2) -> (F64x2, F64x2) {
        let x = cycles * F64x2::splat(N as f64);
        let y = x + F64x2::splat(ROUND);
        let k = y - F64x2::splat(ROUND);
        let d = (x - k) * F64x2::splat(TAU / N as f64);
        let [b0, b1] = y.to_bits();
        let (s0, c0) = self.table[b0 as usize & (N - 1)];
        let (s1, c1) = self.table[b1 as usize & (N - 1)];
        let (sa, ca) = (F64x2::new(s0, s1), F64x2::new(c0, c1));
        let one = F64x2::splat(1.0);
        let d2 = d * d;
        let sd = d * (one - d2 * (F64x2::splat(1.0 / 6.0) - d2 * F64x2::splat(1.0 / 120.0)));
        let cd = one
            - d2 * (F64x2::splat(0.5)
                - d2 * (F64x2::splat(1.0 / 24.0) - d2 * F64x2::splat(1.0 / 720.0)));
        (sa * cd + ca * sd, ca * cd - sa * sd)
    }

    /// (sin, cos) of an angle in radians.
    #[inline]
    pub fn sin_cos(&self, angle: f64) -> (f64, f64) {
        self.sin_cos_cycles(angle * (1.0 / TAU))
    }
}

/// Two f64 lanes for the right-hand sides' paired computations: on x86-64 one SSE2
/// register (SSE2 is part of the x86-64 baseline, so no CPU check is needed), elsewhere a
/// plain pair. Every operation is the IEEE operation lane by lane, so results are those
/// of the same scalar code.
#[derive(Debug, Clone, Copy)]
pub struct F64x2(Lanes);

/// A lane mask from a comparison of [`F64x2`]s (all bits set where true).
#[derive(Debug, Clone, Copy)]
pub struct Mask2(Lanes);

#[cfg(target_arch = "x86_64")]
type Lanes = safe_arch::m128d;
#[cfg(not(target_arch = "x86_64"))]
type Lanes = [f64; 2];

/// SSE2 implementations through `safe_arch`'s safe wrappers of the intrinsics (SSE2 is
/// part of the x86-64 baseline).
#[cfg(target_arch = "x86_64")]
mod lanes {
    use super::Lanes;
    use safe_arch::*;

    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Lanes {
        m128d::from_array([lo, hi])
    }
    #[inline(always)]
    pub fn splat(v: f64) -> Lanes {
        set_splat_m128d(v)
    }
    #[inline(always)]
    pub fn lo(a: Lanes) -> f64 {
        get_f64_from_m128d_s(a)
    }
    #[inline(always)]
    pub fn hi(a: Lanes) -> f64 {
        get_f64_from_m128d_s(unpack_high_m128d(a, a))
    }
    #[inline(always)]
    pub fn load(v: &[f64; 2]) -> Lanes {
        load_unaligned_m128d(v)
    }
    #[inline(always)]
    pub fn store(a: Lanes, v: &mut [f64; 2]) {
        store_unaligned_m128d(v, a)
    }
    #[inline(always)]
    pub fn swap(a: Lanes) -> Lanes {
        shuffle_abi_f64_all_m128d::<1>(a, a)
    }
    #[inline(always)]
    pub fn splat_lo(a: Lanes) -> Lanes {
        unpack_low_m128d(a, a)
    }
    #[inline(always)]
    pub fn splat_hi(a: Lanes) -> Lanes {
        unpack_high_m128d(a, a)
    }
    #[inline(always)]
    pub fn add(a: Lanes, b: Lanes) -> Lanes {
        add_m128d(a, b)
    }
    #[inline(always)]
    pub fn sub(a: Lanes, b: Lanes) -> Lanes {
        sub_m128d(a, b)
    }
    #[inline(always)]
    pub fn mul(a: Lanes, b: Lanes) -> Lanes {
        mul_m128d(a, b)
    }
    #[inline(always)]
    pub fn sqrt(a: Lanes) -> Lanes {
        sqrt_m128d(a)
    }
    #[inline(always)]
    pub fn gt(a: Lanes, b: Lanes) -> Lanes {
        cmp_gt_mask_m128d(a, b)
    }
    #[inline(always)]
    pub fn and(a: Lanes, b: Lanes) -> Lanes {
        bitand_m128d(a, b)
    }
    #[inline(always)]
    pub fn or(a: Lanes, b: Lanes) -> Lanes {
        bitor_m128d(a, b)
    }
    /// Where `m`, a; elsewhere b.
    #[inline(always)]
    pub fn select(m: Lanes, a: Lanes, b: Lanes) -> Lanes {
        bitor_m128d(bitand_m128d(m, a), bitandnot_m128d(m, b))
    }
    /// Whether any lane of the mask is set.
    #[inline(always)]
    pub fn any(m: Lanes) -> bool {
        move_mask_m128d(m) != 0
    }
}

/// Portable implementations, lane by lane.
#[cfg(not(target_arch = "x86_64"))]
mod lanes {
    use super::Lanes;

    #[inline(always)]
    fn map2(a: Lanes, b: Lanes, f: impl Fn(f64, f64) -> f64) -> Lanes {
        [f(a[0], b[0]), f(a[1], b[1])]
    }
    #[inline(always)]
    fn bits2(a: Lanes, b: Lanes, f: impl Fn(u64, u64) -> u64) -> Lanes {
        map2(a, b, |x, y| f64::from_bits(f(x.to_bits(), y.to_bits())))
    }
    #[inline(always)]
    fn mask(v: bool) -> f64 {
        f64::from_bits(if v { u64::MAX } else { 0 })
    }
    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Lanes {
        [lo, hi]
    }
    #[inline(always)]
    pub fn splat(v: f64) -> Lanes {
        [v, v]
    }
    #[inline(always)]
    pub fn lo(a: Lanes) -> f64 {
        a[0]
    }
    #[inline(always)]
    pub fn hi(a: Lanes) -> f64 {
        a[1]
    }
    #[inline(always)]
    pub fn load(v: &[f64; 2]) -> Lanes {
        *v
    }
    #[inline(always)]
    pub fn store(a: Lanes, v: &mut [f64; 2]) {
        *v = a;
    }
    #[inline(always)]
    pub fn swap(a: Lanes) -> Lanes {
        [a[1], a[0]]
    }
    #[inline(always)]
    pub fn splat_lo(a: Lanes) -> Lanes {
        [a[0], a[0]]
    }
    #[inline(always)]
    pub fn splat_hi(a: Lanes) -> Lanes {
        [a[1], a[1]]
    }
    #[inline(always)]
    pub fn add(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x + y)
    }
    #[inline(always)]
    pub fn sub(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x - y)
    }
    #[inline(always)]
    pub fn mul(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| x * y)
    }
    #[inline(always)]
    pub fn sqrt(a: Lanes) -> Lanes {
        [a[0].sqrt(), a[1].sqrt()]
    }
    #[inline(always)]
    pub fn gt(a: Lanes, b: Lanes) -> Lanes {
        map2(a, b, |x, y| mask(x > y))
    }
    #[inline(always)]
    pub fn and(a: Lanes, b: Lanes) -> Lanes {
        bits2(a, b, |x, y| x & y)
    }
    #[inline(always)]
    pub fn or(a: Lanes, b: Lanes) -> Lanes {
        bits2(a, b, |x, y| x | y)
    }
    #[inline(always)]
    pub fn select(m: Lanes, a: Lanes, b: Lanes) -> Lanes {
        or(and(m, a), bits2(m, b, |x, y| !x & y))
    }
    #[inline(always)]
    pub fn any(m: Lanes) -> bool {
        m[0].to_bits() != 0 || m[1].to_bits() != 0
    }
}

impl F64x2 {
    /// (lo, hi).
    #[inline(always)]
    pub fn new(lo: f64, hi: f64) -> Self {
        Self(lanes::new(lo, hi))
    }
    /// (v, v).
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        Self(lanes::splat(v))
    }
    /// (v[0], v[1]).
    #[inline(always)]
    pub fn load(v: &[f64; 2]) -> Self {
        Self(lanes::load(v))
    }
    /// The first two elements of `v` (which must have them).
    #[inline(always)]
    pub fn load_from(v: &[f64]) -> Self {
        Self::load(v[..2].try_into().expect("two elements"))
    }
    /// Write the lanes to v[0], v[1].
    #[inline(always)]
    pub fn store(self, v: &mut [f64; 2]) {
        lanes::store(self.0, v)
    }
    /// Write the lanes to the first two elements of `v` (which must have them).
    #[inline(always)]
    pub fn store_to(self, v: &mut [f64]) {
        self.store((&mut v[..2]).try_into().expect("two elements"))
    }
    /// (hi, lo).
    #[inline(always)]
    pub fn swap(self) -> Self {
        Self(lanes::swap(self.0))
    }
    /// The first lane.
    #[inline(always)]
    pub fn lo(self) -> f64 {
        lanes::lo(self.0)
    }
    /// The second lane.
    #[inline(always)]
    pub fn hi(self) -> f64 {
        lanes::hi(self.0)
    }
    /// (lo, lo).
    #[inline(always)]
    pub fn splat_lo(self) -> Self {
        Self(lanes::splat_lo(self.0))
    }
    /// (hi, hi).
    #[inline(always)]
    pub fn splat_hi(self) -> Self {
        Self(lanes::splat_hi(self.0))
    }
    /// lo + hi.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        self.lo() + self.hi()
    }
    /// The bits of each lane.
    #[inline(always)]
    pub fn to_bits(self) -> [u64; 2] {
        [self.lo().to_bits(), self.hi().to_bits()]
    }
    /// Square root of each lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        Self(lanes::sqrt(self.0))
    }
    /// self > other, lane by lane (false for NaN).
    #[inline(always)]
    pub fn gt(self, other: Self) -> Mask2 {
        Mask2(lanes::gt(self.0, other.0))
    }
}

impl Mask2 {
    /// `a` where true, `b` where false.
    #[inline(always)]
    pub fn select(self, a: F64x2, b: F64x2) -> F64x2 {
        F64x2(lanes::select(self.0, a.0, b.0))
    }
    /// `a` where true, 0 where false.
    #[inline(always)]
    pub fn and(self, a: F64x2) -> F64x2 {
        F64x2(lanes::and(self.0, a.0))
    }
    /// Whether any lane is true.
    #[inline(always)]
    pub fn any(self) -> bool {
        lanes::any(self.0)
    }
}

/// The lane-wise binary operators: `impl $trait for $ty` through `lanes::$lane`.
macro_rules! lane_op {
    ($ty:ident, $trait:ident, $method:ident, $lane:ident) => {
        impl std::ops::$trait for $ty {
            type Output = Self;
            #[inline(always)]
            fn $method(self, o: Self) -> Self {
                Self(lanes::$lane(self.0, o.0))
            }
        }
    };
}

lane_op!(Mask2, BitOr, bitor, or);
lane_op!(F64x2, Add, add, add);
lane_op!(F64x2, Sub, sub, sub);
lane_op!(F64x2, Mul, mul, mul);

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
        // The paired version gives the scalar results, bit for bit.
        for i in 0..20_000 {
            let (a, b) = (-300.0 + i as f64 * 0.031_7, 1e3 - i as f64 * 0.77);
            let (s2, c2) = t.sin_cos_cycles2(F64x2::new(a, b));
            let (sa, ca) = t.sin_cos_cycles(a);
            let (sb, cb) = t.sin_cos_cycles(b);
            assert_eq!([s2.lo(), c2.lo(), s2.hi(), c2.hi()], [sa, ca, sb, cb]);
        }
        let (s, c) = t.sin_cos_cycles(0.25);
        assert!((s - 1.0).abs() < 1e-15 && c.abs() < 1e-15);
    }
}
