//! What a path reports: sampled states and impacts to an [`Observer`], and its
//! scalar [`PathSummary`].

use super::scheme::State;
use super::tally::{ImpactTally, LaneTally, NoTally};
use crate::statistic::{Statistic, Statistics};

/// What a path hands to its observer.
pub trait Observer {
    /// Where the run keeps its impacts: [`LaneTally`] to count them (and hand their
    /// speeds to [`Observer::impact`]), [`NoTally`] for a run that needs no impact
    /// statistic (its [`PathSummary`] impact counts stay zero, at no cost per step).
    type Tally<const L: usize>: ImpactTally<L>;
    /// A sampled state with its energy.
    fn sample(&mut self, state: &State, energy: f64);
    /// An impact of lane `lane` (0 for a single path) during the sampled time, with
    /// its incoming speed.
    fn impact(&mut self, lane: usize, speed: f64);
    /// Sampled states of `L` lanes at once: the same as [`Observer::sample`] on each
    /// lane; observers override it with a form that vectorises.
    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, x: &[f64; L], v: &[f64; L], energy: &[f64; L]) {
        for k in 0..L {
            self.sample(&State { x: x[k], v: v[k] }, energy[k]);
        }
    }
}

/// Observes nothing but counts impacts: for runs that need only the scalar summaries
/// ([`MeansOnly`] counts none).
impl Observer for () {
    type Tally<const L: usize> = LaneTally<L>;
    #[inline]
    fn sample(&mut self, _: &State, _: f64) {}
    #[inline]
    fn impact(&mut self, _: usize, _: f64) {}
}

/// Observes nothing and counts no impacts: for runs that need only the sampled means
/// (energy, displacement, squared velocity) of [`PathSummary`], whose `impacts` and
/// `sticks` it leaves at zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeansOnly;

impl Observer for MeansOnly {
    type Tally<const L: usize> = NoTally;
    #[inline]
    fn sample(&mut self, _: &State, _: f64) {}
    #[inline]
    fn impact(&mut self, _: usize, _: f64) {}
}

/// The scalar results of one path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathSummary {
    /// The (compensated) sum over the samples of each sampled statistic's observable
    /// ([`Statistic::observable`]; zero for the impact statistics).
    pub sums: Statistics<f64>,
    /// Number of samples.
    pub samples: u64,
    /// Impacts during the sampled time.
    pub impacts: u64,
    /// Of those, impacts that left the mass at rest (the chatter rule).
    pub sticks: u64,
    /// Steps run, burn-in included.
    pub steps: u64,
    /// Sampled model time.
    pub sampled_time: f64,
}

impl PathSummary {
    /// The path's mean of `statistic`: over its samples for a sampled one, per unit
    /// time for the impact rate; `None` for the mean impact speed (not counted).
    pub fn mean(&self, statistic: Statistic) -> Option<f64> {
        match statistic {
            Statistic::ImpactRate => Some(self.impact_rate()),
            Statistic::MeanImpactSpeed => None,
            sampled => Some(self.sums[sampled] / self.samples as f64),
        }
    }

    /// Mean sampled energy of the path.
    pub fn mean_energy(&self) -> f64 {
        self.sums[Statistic::MeanEnergy] / self.samples as f64
    }

    /// Mean sampled squared velocity of the path.
    pub fn velocity_variance(&self) -> f64 {
        self.sums[Statistic::VelocityVariance] / self.samples as f64
    }

    /// Impacts per unit time on the path.
    pub fn impact_rate(&self) -> f64 {
        self.impacts as f64 / self.sampled_time
    }
}
