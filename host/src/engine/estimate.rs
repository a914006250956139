//! Estimates with standard errors from per-path values, and the per-path table.

use vibro_core::sim::CompensatedSum;
use vibro_core::{Statistic, Statistics};

/// A value with its standard error (`None` with fewer than two paths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithError {
    /// The estimate.
    pub value: f64,
    /// Its standard error from the spread of the per-path values.
    pub stderr: Option<f64>,
}

impl WithError {
    /// A value with a known standard error.
    pub fn new(value: f64, stderr: f64) -> Self {
        WithError {
            value,
            stderr: Some(stderr),
        }
    }

    /// Both divided by `scale` (a relative value and error for `scale` the reference).
    pub fn relative_to(self, scale: f64) -> Self {
        WithError {
            value: self.value / scale,
            stderr: self.stderr.map(|s| s / scale.abs()),
        }
    }

    /// The relative bias against `exact`, `(value - exact) / exact`, with its standard
    /// error relative to `exact`.
    pub fn bias_against(self, exact: f64) -> Self {
        WithError {
            value: (self.value - exact) / exact,
            stderr: self.stderr.map(|s| s / exact.abs()),
        }
    }
}

/// The per-path scalars of a run, in path order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathTable {
    /// Index of the first path.
    pub first: u64,
    /// Each sampled statistic's mean over each path's samples ([`Statistic::is_sampled`];
    /// empty for the impact statistics).
    pub means: Statistics<Vec<f64>>,
    /// Impacts of each path during its sampled time.
    pub impacts: Vec<u64>,
    /// Sticking impacts of each path.
    pub sticks: Vec<u64>,
    /// Impacts of each path faster than each speed of the ladder (`spec.impact_speeds`).
    pub impacts_above: Vec<Vec<u64>>,
}

impl PathTable {
    /// The paths in the table.
    pub fn len(&self) -> usize {
        self.impacts.len()
    }

    /// Whether the table has no path.
    pub fn is_empty(&self) -> bool {
        self.impacts.is_empty()
    }

    /// The per-path means of `statistic` (empty for an impact statistic).
    pub fn means_of(&self, statistic: Statistic) -> &[f64] {
        &self.means[statistic]
    }

    /// Mean and standard error over paths, summed in path order.
    pub fn estimate(values: impl Iterator<Item = f64> + Clone) -> WithError {
        let n = values.clone().count();
        let mut sum = CompensatedSum::default();
        values.clone().for_each(|v| sum.add(v));
        let mean = sum.value() / n as f64;
        let stderr = (n >= 2).then(|| {
            let mut sq = CompensatedSum::default();
            values.for_each(|v| sq.add((v - mean) * (v - mean)));
            (sq.value() / (n as f64 - 1.0) / n as f64).sqrt()
        });
        WithError {
            value: mean,
            stderr,
        }
    }
}
