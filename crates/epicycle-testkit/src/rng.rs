//! Seeded random numbers for tests: SplitMix64 (Steele, Lea and Flood 2014), a small
//! generator with the same sequence on every platform and release, and Gaussian white
//! noise from ChaCha8 ([`gaussian_noise`]).

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// `n` samples of Gaussian white noise of mean 0 and standard deviation `sigma`, drawn
/// from ChaCha8 seeded with `seed` (`rand_chacha`'s `seed_from_u64`): the same samples
/// for the same seed.
pub fn gaussian_noise(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let d = Normal::new(0.0, sigma).expect("a finite, non-negative standard deviation");
    (0..n).map(|_| d.sample(&mut r)).collect()
}

/// SplitMix64: 64-bit state, one addition and a mixing function per number.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator with the given seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1), 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-1, 1), 53 random bits (the planetary tests' `sym`).
    pub fn sym(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// `n` numbers uniform in [lo, hi).
    pub fn vec_in(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.uniform(lo, hi)).collect()
    }

    /// `n` numbers uniform in [-amp, amp) (`amp` times [`SplitMix64::sym`]).
    pub fn vec_sym(&mut self, n: usize, amp: f64) -> Vec<f64> {
        (0..n).map(|_| amp * self.sym()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_sequence_and_ranges() {
        // Reference values of SplitMix64 with seed 0 (Vigna's splitmix64.c).
        let mut r = SplitMix64::new(0);
        assert_eq!(r.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(r.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        let mut r = SplitMix64::new(7);
        let v = r.vec_in(1000, 2.0, 3.0);
        assert!(v.iter().all(|x| (2.0..3.0).contains(x)));
        let s = r.vec_sym(1000, 0.5);
        assert!(s.iter().all(|x| (-0.5..0.5).contains(x)));
        let mean = s.iter().sum::<f64>() / 1000.0;
        assert!(mean.abs() < 0.05, "{mean}");
    }
}
