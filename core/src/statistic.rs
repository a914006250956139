//! The stationary statistics vibro computes, named once: each has its key in every
//! record, its label in every table, and (for the means of a function of the state) the
//! function a Monte Carlo path averages. Each engine computes a statistic by its name:
//! the Monte Carlo from [`Statistic::observable`], the exact solver and the averaged
//! theories by their own rule for it.

use crate::model::{Params, Shape};
use core::ops::{Index, IndexMut};

/// A stationary statistic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Statistic {
    /// `E[H]`, `H = v^2 / 2 + a x^2 / 2 + c_e x^4 / 4`.
    MeanEnergy,
    /// `E[x]`.
    MeanDisplacement,
    /// `E[x^2]`.
    MeanSquareDisplacement,
    /// `E[v^2]` (the mean velocity is zero in the stationary state).
    VelocityVariance,
    /// Impacts per unit time.
    ImpactRate,
    /// Mean incoming speed per impact.
    MeanImpactSpeed,
}

/// How many statistics there are.
const COUNT: usize = 6;

impl Statistic {
    /// Every statistic, in the order tables list them.
    pub const ALL: [Statistic; COUNT] = [
        Statistic::MeanEnergy,
        Statistic::MeanDisplacement,
        Statistic::MeanSquareDisplacement,
        Statistic::VelocityVariance,
        Statistic::ImpactRate,
        Statistic::MeanImpactSpeed,
    ];

    /// The key of the statistic in every record (JSON, CSV).
    pub const fn key(self) -> &'static str {
        match self {
            Statistic::MeanEnergy => "mean_energy",
            Statistic::MeanDisplacement => "mean_displacement",
            Statistic::MeanSquareDisplacement => "mean_square_displacement",
            Statistic::VelocityVariance => "velocity_variance",
            Statistic::ImpactRate => "impact_rate",
            Statistic::MeanImpactSpeed => "mean_impact_speed",
        }
    }

    /// Its label in text tables.
    pub const fn label(self) -> &'static str {
        match self {
            Statistic::MeanEnergy => "mean energy E[H]",
            Statistic::MeanDisplacement => "mean displacement E[x1]",
            Statistic::MeanSquareDisplacement => "mean square displ. E[x1^2]",
            Statistic::VelocityVariance => "velocity variance E[x2^2]",
            Statistic::ImpactRate => "impact rate (1/time)",
            Statistic::MeanImpactSpeed => "mean impact speed",
        }
    }

    /// The function of the state `(x, v)` whose stationary mean the statistic is, for
    /// the means a path averages over its samples; `None` for the impact statistics
    /// (counted at impacts, not sampled).
    #[inline]
    pub fn observable(self, params: &Params, x: f64, v: f64) -> Option<f64> {
        match self {
            Statistic::MeanEnergy => Some(params.energy(x, v)),
            Statistic::MeanDisplacement => Some(x),
            Statistic::MeanSquareDisplacement => Some(x * x),
            Statistic::VelocityVariance => Some(v * v),
            Statistic::ImpactRate | Statistic::MeanImpactSpeed => None,
        }
    }

    /// Whether the scene of `params` has it: the impact statistics need a stop.
    pub fn is_defined_for(self, params: &Params) -> bool {
        self.is_sampled() || params.stops().shape() != Shape::Free
    }

    /// Whether it is the mean of a function of the state ([`Statistic::observable`]).
    pub const fn is_sampled(self) -> bool {
        !matches!(self, Statistic::ImpactRate | Statistic::MeanImpactSpeed)
    }

    const fn index(self) -> usize {
        self as usize
    }
}

/// One value per statistic, read and written by the statistic's name.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Statistics<T> {
    values: [T; COUNT],
}

impl<T> Statistics<T> {
    /// The value of each statistic from `value`.
    pub fn from_fn(mut value: impl FnMut(Statistic) -> T) -> Self {
        Statistics {
            values: core::array::from_fn(|k| value(Statistic::ALL[k])),
        }
    }

    /// Each statistic with its value, in the order of [`Statistic::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (Statistic, &T)> {
        Statistic::ALL.into_iter().zip(self.values.iter())
    }

    /// Each value mapped by `f`, which also sees its statistic.
    pub fn map<U>(&self, mut f: impl FnMut(Statistic, &T) -> U) -> Statistics<U> {
        Statistics::from_fn(|s| f(s, &self[s]))
    }
}

impl<T> Index<Statistic> for Statistics<T> {
    type Output = T;
    fn index(&self, statistic: Statistic) -> &T {
        &self.values[statistic.index()]
    }
}

impl<T> IndexMut<Statistic> for Statistics<T> {
    fn index_mut(&mut self, statistic: Statistic) -> &mut T {
        &mut self.values[statistic.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every statistic has its own place and its own key.
    #[test]
    fn each_statistic_is_named_once() {
        let stats = Statistics::from_fn(|s| s.key());
        for s in Statistic::ALL {
            assert_eq!(stats[s], s.key());
            let same_key = Statistic::ALL.iter().filter(|t| t.key() == s.key()).count();
            assert_eq!(same_key, 1, "{s:?}");
        }
    }
}
