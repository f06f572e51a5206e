//! Angle-domain stiffness models: Fourier series (Eq. 8, with R^2 of Eq. 9) and periodic
//! tables with interpolation.
//!
//! Evaluating a 100-harmonic series naively costs 200 trigonometric calls per mesh per
//! right-hand-side evaluation; the dynamic model instead evaluates a [`PeriodicTable`] of
//! the chosen curve (the series itself sampled finely and interpolated by cubic Hermite
//! polynomials, or the energy-method samples interpolated linearly, which keeps the jumps
//! where pairs enter and leave contact sharp). A table lookup is a handful of flops.

use epicycle_params::StiffnessModel;
use serde::Serialize;
use std::f64::consts::TAU;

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
    n: usize,
    interpolation: Interpolation,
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
        Self {
            data,
            n,
            interpolation,
        }
    }

    /// A table of `f` sampled at n nodes.
    pub fn from_fn(n: usize, interpolation: Interpolation, f: impl Fn(f64) -> f64) -> Self {
        let values: Vec<f64> = (0..n).map(|i| f(i as f64 / n as f64)).collect();
        Self::new(&values, interpolation)
    }

    /// Value at tau (any real; reduced modulo 1).
    #[inline]
    pub fn eval(&self, tau: f64) -> f64 {
        let x = (tau - crate::trig::floor(tau)) * self.n as f64;
        let i = (x as usize).min(self.n - 1);
        let t = x - i as f64;
        // data[i + 1] is node i.
        let d = &self.data[i..i + 4];
        match self.interpolation {
            Interpolation::Linear => d[1] + t * (d[2] - d[1]),
            Interpolation::Cubic => {
                let (p0, p1, p2, p3) = (d[0], d[1], d[2], d[3]);
                let a = -0.5 * p0 + 1.5 * p1 - 1.5 * p2 + 0.5 * p3;
                let b = p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3;
                let c = 0.5 * (p2 - p0);
                ((a * t + b) * t + c) * t + p1
            }
        }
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
pub const SERIES_TABLE_NODES: usize = 8192;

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
}
