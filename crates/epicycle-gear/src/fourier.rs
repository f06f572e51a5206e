//! Angle-domain stiffness models: Fourier series (Eq. 8, with R^2 of Eq. 9) and periodic
//! tables with interpolation.
//!
//! Evaluating a 100-harmonic series naively costs 200 trigonometric calls per mesh per
//! right-hand-side evaluation; the dynamic model instead evaluates a [`PeriodicTable`] of
//! the chosen curve (the series itself sampled finely and interpolated by cubic Hermite
//! polynomials, or the energy-method samples interpolated linearly, which keeps the jumps
//! where pairs enter and leave contact sharp). A table lookup is a handful of flops.

use crate::trig::F64x2;
use epicycle_params::StiffnessModel;
use serde::Serialize;
use std::f64::consts::TAU;

/// 1.5 2^52: x + ROUND - ROUND is x rounded to the nearest integer (|x| < 2^51).
const ROUND: f64 = 6_755_399_441_055_744.0;

/// k(tau) = a_0 + sum_l [a_l cos(2 pi l tau) + b_l sin(2 pi l tau)], tau in mesh cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FourierSeries {
    /// Mean a_0.
    pub mean: f64,
    /// Cosine coefficients a_1 .. a_L.
    pub cos: Vec<f64>,
    /// Sine coefficients b_1 .. b_L.
    pub sin: Vec<f64>,
}

impl FourierSeries {
    /// Least-squares fit of `harmonics` harmonics to samples at tau_i = i / n (on a uniform
    /// grid this is the truncated discrete Fourier transform).
    pub fn fit(samples: &[f64], harmonics: usize) -> Self {
        let n = samples.len() as f64;
        let mean = samples.iter().sum::<f64>() / n;
        let mut cos = Vec::with_capacity(harmonics);
        let mut sin = Vec::with_capacity(harmonics);
        for l in 1..=harmonics {
            let (mut a, mut b) = (0.0, 0.0);
            for (i, y) in samples.iter().enumerate() {
                let (s, c) = (TAU * l as f64 * i as f64 / n).sin_cos();
                a += y * c;
                b += y * s;
            }
            // The Nyquist term (l = n/2) appears once, not twice.
            let scale = if 2 * l == samples.len() {
                1.0 / n
            } else {
                2.0 / n
            };
            cos.push(a * scale);
            sin.push(b * scale);
        }
        Self { mean, cos, sin }
    }

    /// Exact evaluation by the angle-addition recurrence (one sin_cos call).
    pub fn eval(&self, tau: f64) -> f64 {
        let (s1, c1) = (TAU * tau).sin_cos();
        let (mut s, mut c) = (s1, c1);
        let mut sum = self.mean;
        for (a, b) in self.cos.iter().zip(&self.sin) {
            sum += a * c + b * s;
            let next_c = c * c1 - s * s1;
            s = s * c1 + c * s1;
            c = next_c;
        }
        sum
    }

    /// Coefficient of determination of the fit against the samples it was fitted to (Eq. 9).
    pub fn r_squared(&self, samples: &[f64]) -> f64 {
        let n = samples.len();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let (mut ss_res, mut ss_tot) = (0.0, 0.0);
        for (i, y) in samples.iter().enumerate() {
            let f = self.eval(i as f64 / n as f64);
            ss_res += (y - f).powi(2);
            ss_tot += (y - mean).powi(2);
        }
        if ss_tot == 0.0 {
            1.0
        } else {
            1.0 - ss_res / ss_tot
        }
    }

    /// Number of harmonics.
    pub fn harmonics(&self) -> usize {
        self.cos.len()
    }
}

/// How a [`PeriodicTable`] interpolates between its nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Interpolation {
    /// Piecewise linear: exact at the nodes, keeps jumps sharp.
    Linear,
    /// Cubic Hermite (Catmull-Rom): for smooth curves such as a Fourier series.
    Cubic,
}

/// A periodic function of tau (period 1) given at n uniform nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PeriodicTable {
    /// Values with one node of padding before and two after, for branch-free lookups.
    data: Vec<f64>,
    /// For cubic tables, the polynomial of each interval i (nodes i to i + 1) as
    /// (a, b, c, value at node i), p(t) = ((a t + b) t + c) t + value: computed once from
    /// `data`, so that a lookup is a load and a Horner evaluation.
    #[serde(skip)]
    cubic: Vec<[f64; 4]>,
    n: usize,
    interpolation: Interpolation,
    /// Cubic with a power-of-two number of nodes: [`Self::eval_pair`] takes SIMD lanes.
    #[serde(skip)]
    paired: bool,
}

impl PeriodicTable {
    /// A table through `values` at tau_i = i / n.
    pub fn new(values: &[f64], interpolation: Interpolation) -> Self {
        let n = values.len();
        assert!(n >= 4, "a periodic table needs at least 4 nodes");
        let mut data = Vec::with_capacity(n + 3);
        data.push(values[n - 1]);
        data.extend_from_slice(values);
        data.push(values[0]);
        data.push(values[1]);
        let cubic = match interpolation {
            Interpolation::Linear => Vec::new(),
            Interpolation::Cubic => data
                .windows(4)
                .map(|d| {
                    let (p0, p1, p2, p3) = (d[0], d[1], d[2], d[3]);
                    let a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
                    let b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
                    let c = 0.5 * (p2 - p0);
                    [a, b, c, p1]
                })
                .collect(),
        };
        Self {
            data,
            cubic,
            n,
            interpolation,
            paired: interpolation == Interpolation::Cubic && n.is_power_of_two(),
        }
    }

    /// A table of `f` sampled at n nodes.
    pub fn from_fn(n: usize, interpolation: Interpolation, f: impl Fn(f64) -> f64) -> Self {
        let values: Vec<f64> = (0..n).map(|i| f(i as f64 / n as f64)).collect();
        Self::new(&values, interpolation)
    }

    /// The interval i (nodes i and i + 1) that holds tau and the position t in [0, 1] in it.
    #[inline(always)]
    fn locate(&self, tau: f64) -> (usize, f64) {
        let n = self.n;
        if n.is_power_of_two() {
            // tau n is exact, so one floor of it gives the node; the mask reduces it modulo
            // n (two's complement: negative node numbers too). The floor is the nearest
            // integer from the 1.5 2^52 trick, less one where that lies above.
            let x = tau * n as f64;
            let y = x + ROUND;
            let k = y - ROUND;
            let above = k > x;
            let i = (y.to_bits() as usize).wrapping_sub(above as usize) & (n - 1);
            (i, x - if above { k - 1.0 } else { k })
        } else {
            let x = (tau - crate::trig::floor(tau)) * n as f64;
            let i = (x as u32 as usize).min(n - 1);
            (i, x - i as f64)
        }
    }

    /// Value at tau (any real; reduced modulo 1).
    #[inline(always)]
    pub fn eval(&self, tau: f64) -> f64 {
        let (i, t) = self.locate(tau);
        match self.interpolation {
            Interpolation::Linear => {
                // data[i + 1] is node i.
                let d = &self.data[i + 1..i + 3];
                d[0] + t * (d[1] - d[0])
            }
            Interpolation::Cubic => {
                let [a, b, c, p1] = self.cubic[i];
                ((a * t + b) * t + c) * t + p1
            }
        }
    }

    /// `first` at the first lane of tau and `second` at the second, the results of
    /// [`Self::eval`] of each; for two cubic tables with power-of-two node counts (the
    /// Fourier model) in SIMD lanes.
    #[inline(always)]
    pub fn eval_pair(first: &Self, second: &Self, tau: F64x2) -> F64x2 {
        if !(first.paired && second.paired) {
            return F64x2::new(first.eval(tau.lo()), second.eval(tau.hi()));
        }
        // As `locate`: tau n exact, the floor from the nearest integer, then masked.
        let x = tau * F64x2::new(first.n as f64, second.n as f64);
        let round = F64x2::splat(ROUND);
        let k = (x + round) - round;
        let floor = k.gt(x).select(k - F64x2::splat(1.0), k);
        let t = x - floor;
        let [b0, b1] = (floor + round).to_bits();
        let [a0, b0, c0, p0] = first.cubic[b0 as usize & (first.n - 1)];
        let [a1, b1, c1, p1] = second.cubic[b1 as usize & (second.n - 1)];
        let (a, b) = (F64x2::new(a0, a1), F64x2::new(b0, b1));
        let (c, p) = (F64x2::new(c0, c1), F64x2::new(p0, p1));
        ((a * t + b) * t + c) * t + p
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.n
    }

    /// The values at the nodes tau_i = i / n.
    pub fn values(&self) -> &[f64] {
        &self.data[1..=self.n]
    }

    /// How the table interpolates.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Always false: a table has at least 4 nodes.
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// Number of nodes of the table that stands for a Fourier series in simulation.
pub(crate) const SERIES_TABLE_NODES: usize = 8192;

/// The stiffness of one kind of mesh as the dynamic model evaluates it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStiffnessModel {
    /// Which model.
    pub model: StiffnessModel,
    /// Mean stiffness of the energy-method curve [N/m].
    pub mean: f64,
    /// The table evaluated in simulation (for "mean": a constant table).
    pub table: PeriodicTable,
    /// The fitted series (also for the other models, for reporting).
    pub series: FourierSeries,
    /// R^2 of the series against the energy-method samples.
    pub r_squared: f64,
}

impl MeshStiffnessModel {
    /// Build from energy-method samples over one cycle.
    pub fn from_samples(samples: &[f64], model: StiffnessModel, harmonics: usize) -> Self {
        let series = FourierSeries::fit(samples, harmonics);
        let r_squared = series.r_squared(samples);
        let mean = series.mean;
        let table = match model {
            StiffnessModel::Fourier => {
                PeriodicTable::from_fn(SERIES_TABLE_NODES, Interpolation::Cubic, |t| series.eval(t))
            }
            StiffnessModel::Table => PeriodicTable::new(samples, Interpolation::Linear),
            StiffnessModel::Mean => PeriodicTable::new(&[mean; 4], Interpolation::Linear),
        };
        Self {
            model,
            mean,
            table,
            series,
            r_squared,
        }
    }

    /// A constant stiffness given directly [N/m].
    pub fn constant(k: f64) -> Self {
        Self {
            model: StiffnessModel::Mean,
            mean: k,
            table: PeriodicTable::new(&[k; 4], Interpolation::Linear),
            series: FourierSeries {
                mean: k,
                cos: vec![],
                sin: vec![],
            },
            r_squared: 1.0,
        }
    }

    /// Stiffness at mesh position tau [N/m].
    #[inline]
    pub fn eval(&self, tau: f64) -> f64 {
        self.table.eval(tau)
    }

    /// `first` at the first lane of tau, `second` at the second [N/m].
    #[inline(always)]
    pub fn eval_pair(first: &Self, second: &Self, tau: F64x2) -> F64x2 {
        PeriodicTable::eval_pair(&first.table, &second.table, tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The lookup as first written: the fraction of tau, then the interval, then the
    /// interpolation from the four nodes around it.
    fn eval_from_nodes(t: &PeriodicTable, tau: f64) -> f64 {
        let x = (tau - crate::trig::floor(tau)) * t.n as f64;
        let i = (x as usize).min(t.n - 1);
        let u = x - i as f64;
        let d = &t.data[i..i + 4];
        match t.interpolation {
            Interpolation::Linear => d[1] + u * (d[2] - d[1]),
            Interpolation::Cubic => {
                let (p0, p1, p2, p3) = (d[0], d[1], d[2], d[3]);
                let a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
                let b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
                let c = 0.5 * (p2 - p0);
                ((a * u + b) * u + c) * u + p1
            }
        }
    }

    #[test]
    fn lookups_match_the_interpolation_from_the_nodes() {
        let f = |t: f64| 5e8 + 1e8 * (TAU * t).sin() + 3e7 * (TAU * 7.0 * t).cos();
        for n in [4, 720, 1000, 8192] {
            for interpolation in [Interpolation::Linear, Interpolation::Cubic] {
                let table = PeriodicTable::from_fn(n, interpolation, f);
                let mut worst: f64 = 0.0;
                for i in 0..20_000 {
                    // Negative and large mesh positions, nodes and interval ends included.
                    let tau = -3.0e4 + i as f64 * 3.017_3 + (i % 7) as f64 * 0.25;
                    for tau in [tau, tau / 1e4, (i as f64 - 1e4) / n as f64] {
                        let (a, b) = (table.eval(tau), eval_from_nodes(&table, tau));
                        worst = worst.max((a - b).abs() / 6.3e8);
                        let pair = PeriodicTable::eval_pair(&table, &table, F64x2::new(tau, -tau));
                        assert_eq!((pair.lo(), pair.hi()), (a, table.eval(-tau)));
                    }
                }
                assert!(worst < 1e-14, "{n} nodes, {interpolation:?}: {worst:e}");
            }
        }
    }
}
