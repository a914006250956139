//! The histograms a run fills, and the observers that fill only part of them.

use super::spec::{EnsembleSpec, MAX_BINS, MAX_JOINT_BINS};
use crate::engine::impact_speeds::SpeedLadder;
use crate::engine::EngineError;
use vibro_core::sim::{Histogram, Histogram2, LaneTally, Observer, State};

/// The joint `(x, v)` histogram of a run.
pub type JointHistogram = Histogram2<MAX_JOINT_BINS, MAX_JOINT_BINS>;

/// The histograms a run fills.
#[derive(Debug, Clone, PartialEq)]
pub struct Histograms {
    /// Energy `H`.
    pub energy: Histogram<MAX_BINS>,
    /// Displacement `x`.
    pub displacement: Histogram<MAX_BINS>,
    /// Velocity `v`.
    pub velocity: Histogram<MAX_BINS>,
    /// Incoming speed at impacts.
    pub impact_speed: Histogram<MAX_BINS>,
    /// Joint `(x, v)`, when asked for.
    pub joint: Option<Box<JointHistogram>>,
    /// Impacts faster than each speed of the ladder, per lane of the group running
    /// (handed to its paths after each group, so never merged).
    pub ladder: SpeedLadder,
}

impl Histograms {
    /// Empty histograms for `spec`.
    pub fn new(spec: &EnsembleSpec) -> Result<Box<Self>, EngineError> {
        let r = spec.ranges;
        let k = spec.bins;
        let joint = match spec.joint_bins {
            0 => None,
            j => Some(Box::new(Histogram2::new(
                r.x_min, r.x_max, j, -r.v_max, r.v_max, j,
            )?)),
        };
        Ok(Box::new(Histograms {
            energy: Histogram::new(r.energy_min, r.energy_max, k)?,
            displacement: Histogram::new(r.x_min, r.x_max, k)?,
            velocity: Histogram::new(-r.v_max, r.v_max, k)?,
            impact_speed: Histogram::new(0.0, r.v_max, k)?,
            joint,
            ladder: SpeedLadder::new(&spec.impact_speeds),
        }))
    }

    /// Adds another set with the same bins.
    pub fn merge(&mut self, other: &Self) -> Result<(), EngineError> {
        self.energy.merge(&other.energy)?;
        self.displacement.merge(&other.displacement)?;
        self.velocity.merge(&other.velocity)?;
        self.impact_speed.merge(&other.impact_speed)?;
        if let (Some(a), Some(b)) = (self.joint.as_mut(), other.joint.as_ref()) {
            a.merge(b)?;
        }
        Ok(())
    }
}

impl Observer for Histograms {
    type Tally<const L: usize> = LaneTally<L>;

    #[inline]
    fn sample(&mut self, s: &State, energy: f64) {
        self.energy.push(energy);
        self.displacement.push(s.x);
        self.velocity.push(s.v);
        if let Some(joint) = self.joint.as_mut() {
            joint.push(s.x, s.v);
        }
    }

    #[inline]
    fn impact(&mut self, lane: usize, speed: f64) {
        self.impact_speed.push(speed);
        self.ladder.count(lane, speed);
    }

    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, x: &[f64; L], v: &[f64; L], energy: &[f64; L]) {
        self.energy.push_lanes(energy);
        self.displacement.push_lanes(x);
        self.velocity.push_lanes(v);
        if let Some(joint) = self.joint.as_mut() {
            for (&x, &v) in x.iter().zip(v) {
                joint.push(x, v);
            }
        }
    }
}

/// The histograms' observer for impacts alone: every impact's speed into the
/// impact-speed histogram and the ladder's counts, no sample into any histogram.
pub(super) struct ImpactsOnly<'a>(pub(super) &'a mut Histograms);

impl Observer for ImpactsOnly<'_> {
    type Tally<const L: usize> = LaneTally<L>;

    #[inline]
    fn sample(&mut self, _: &State, _: f64) {}

    #[inline]
    fn impact(&mut self, lane: usize, speed: f64) {
        self.0.impact(lane, speed);
    }

    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, _: &[f64; L], _: &[f64; L], _: &[f64; L]) {}
}
