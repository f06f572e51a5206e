//! A scenario's functions of time and its load: the piecewise-linear [`Profile`] of the
//! speed reference and the load torque, and how the load acts ([`LoadSpec`],
//! [`LoadModel`]).

use epicycle_params::FieldError;
use serde::{Deserialize, Serialize};

/// A piecewise-linear function of time: `points = [[t_s, value], ...]` with
/// non-decreasing times; two points at the same time make a step; constant before the
/// first point and after the last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Break points (time [s], value).
    #[serde(deserialize_with = "pairs")]
    pub points: Vec<[f64; 2]>,
}

/// Points of exactly two numbers each: a third number (`[0.0, 1200.0, 5.0]`) is a
/// mistake, not something to ignore.
fn pairs<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<[f64; 2]>, D::Error> {
    let raw: Vec<Vec<f64>> = Vec::deserialize(d)?;
    raw.into_iter()
        .enumerate()
        .map(|(i, p)| match p[..] {
            [t, v] => Ok([t, v]),
            _ => Err(serde::de::Error::custom(format!(
                "point {i} has {} number{}, not 2: write each point as [time_s, value]",
                p.len(),
                if p.len() == 1 { "" } else { "s" }
            ))),
        })
        .collect()
}

impl Profile {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Self {
            points: vec![[0.0, v]],
        }
    }

    /// Value at time t (after a step at exactly t: the new value).
    pub fn at(&self, t: f64) -> f64 {
        let p = &self.points;
        if p.is_empty() {
            return 0.0;
        }
        if t < p[0][0] {
            return p[0][1];
        }
        // Last point with time <= t.
        let i = p.partition_point(|q| q[0] <= t) - 1;
        if i + 1 >= p.len() {
            return p[i][1];
        }
        let (t0, v0) = (p[i][0], p[i][1]);
        let (t1, v1) = (p[i + 1][0], p[i + 1][1]);
        if t1 <= t0 {
            v1
        } else {
            v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        }
    }

    /// Times at which the profile has a step (two points at one time).
    pub fn steps(&self) -> impl Iterator<Item = f64> + '_ {
        self.points
            .windows(2)
            .filter(|w| w[0][0] == w[1][0])
            .map(|w| w[0][0])
    }

    pub(crate) fn check(&self, path: &str, what: &str, errors: &mut Vec<FieldError>) {
        if self.points.is_empty() {
            errors.push(FieldError::new(
                format!("{path}.points"),
                format!("the {what} profile has no points"),
                "give at least one [time_s, value] point, e.g. points = [[0.0, 1200.0]]",
            ));
        }
        for (i, w) in self.points.windows(2).enumerate() {
            if w[1][0] < w[0][0] {
                errors.push(FieldError::new(
                    format!("{path}.points.{}", i + 1),
                    format!(
                        "the times of the {what} profile must not decrease ({} s after {} s)",
                        w[1][0], w[0][0]
                    ),
                    "sort the points by time; repeat a time to make a step",
                ));
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            if !(p[0].is_finite() && p[1].is_finite() && p[0] >= 0.0) {
                errors.push(FieldError::new(
                    format!("{path}.points.{i}"),
                    format!("the {what} profile point {:?} is not a finite, non-negative time and a finite value", p),
                    "write points as [time_s, value]",
                ));
            }
        }
    }
}

/// How the load acts on the load inertia.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LoadModel {
    /// A passive brake (the rig's magnetic powder brake): opposes the rotation with the
    /// given torque magnitude, passing smoothly through zero speed.
    #[default]
    Brake,
    /// An active torque of constant direction (a load motor): negative on the carrier.
    Active,
}

/// The load torque on the carrier side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// "brake" or "active".
    #[serde(default)]
    pub model: LoadModel,
    /// Torque magnitude against time [N m] at the load (the paper's "12 N m on the gearbox").
    pub torque: Profile,
    /// Brake: speed at which the braking torque reaches 76 % (tanh 1) of its value [rpm].
    #[serde(default = "default_brake_speed")]
    pub brake_speed_rpm: f64,
}

fn default_brake_speed() -> f64 {
    2.0
}

impl Default for LoadSpec {
    fn default() -> Self {
        Self {
            model: LoadModel::Brake,
            torque: Profile::constant(12.0),
            brake_speed_rpm: default_brake_speed(),
        }
    }
}
