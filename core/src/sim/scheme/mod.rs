//! Fixed-step schemes for the impacting system (eqs. 1-2), one Gaussian per step.
//!
//! Every scheme borrows its parameters, mutates a small [`State`], and reports what
//! happened in the step ([`Step`]), so counting impacts needs no side channel. A
//! scheme is configuration (its constants, shared by every path); what a lockstep
//! run keeps per lane between steps is the scheme's own [`Scheme::LaneState`].

mod euler;
mod splitting;

pub use euler::Euler;
pub use splitting::{KickCache, Splitting, SplittingConstants};

use super::impact::{Walls, MAX_STEP_IMPACTS};
use super::tally::ImpactTally;
use crate::error::Error;
use crate::model::Params;
use crate::param::Param;

/// Position and velocity of one path; between the stops after every step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Displacement from the spring's equilibrium.
    pub x: f64,
    /// Velocity.
    pub v: f64,
}

/// What one step did: up to [`MAX_STEP_IMPACTS`] impacts (one per free-flight
/// sub-step with one stop, up to two between two stops).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    /// Impacts resolved in this step.
    pub impacts: u8,
    /// Their incoming speeds `|x'(t*-)|`, in order.
    pub speeds: [f64; MAX_STEP_IMPACTS],
    /// Impacts slower than the sticking threshold, after which the mass rests at the
    /// stop (the chatter rule of [`Chatter`]); these are counted in `impacts` too.
    pub sticks: u8,
}

impl Step {
    #[inline]
    pub(super) fn record(&mut self, speed: f64, stuck: bool) {
        let slot = usize::from(self.impacts).min(MAX_STEP_IMPACTS - 1);
        self.speeds[slot] = speed;
        self.impacts += 1;
        self.sticks += u8::from(stuck);
    }
}

/// The chatter rule: the regime a fixed step cannot resolve.
///
/// Below `r_c = exp(-pi/sqrt(3)) ~ 0.163` a randomly driven mass hitting the stop
/// makes infinitely many impacts in finite time and comes to rest (inelastic
/// collapse); above it, grazing sequences still pack many impacts into one step. The
/// rule: an impact whose *outgoing* speed `r |v|` is below `stick_speed` leaves the
/// mass at rest at the stop, `x = v = 0`, until force and noise carry it away. The
/// threshold is `factor * f_e * sqrt(h)`, a fraction of one step's velocity
/// increment, so it vanishes as `h -> 0`; tests check that the statistics do not
/// depend on `factor` at small `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chatter {
    /// `stick_speed / (f_e sqrt(h))`.
    pub factor: f64,
}

impl Chatter {
    /// The factor of the default rule.
    pub const DEFAULT_FACTOR: f64 = 0.1;
}

impl Default for Chatter {
    fn default() -> Self {
        Chatter {
            factor: Self::DEFAULT_FACTOR,
        }
    }
}

/// A fixed-step scheme for the impacting system.
pub trait Scheme {
    /// The name used on the command line and in errors.
    const NAME: &'static str;
    /// What the scheme keeps for each of `L` lanes between lockstep steps
    /// (`()` for a scheme that keeps nothing); a run starts from its default.
    type LaneState<const L: usize>: Default;

    /// Advances `state` by one step using the standard normal variate `xi`.
    fn step(&self, state: &mut State, xi: f64) -> Step;
    /// The step size `h`.
    fn dt(&self) -> f64;

    /// Advances `L <= 64` independent paths (positions `x`, velocities `v`) by one step
    /// each, exactly as [`Scheme::step`] would one by one, and adds their impacts to
    /// `tally`, which must have room for them ([`ImpactTally::needs_drain`] false).
    /// `lanes` is the scheme's per-lane state, carried from the last call. Schemes
    /// override it with a form the compiler can vectorise.
    #[inline(always)]
    fn step_lanes<T: ImpactTally<L>, const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        _lanes: &mut Self::LaneState<L>,
        tally: &mut T,
    ) {
        for k in 0..L {
            let mut s = State { x: x[k], v: v[k] };
            let step = self.step(&mut s, xi[k]);
            (x[k], v[k]) = (s.x, s.v);
            for j in 0..usize::from(step.impacts).min(MAX_STEP_IMPACTS) {
                tally.record(k, step.speeds[j], j < usize::from(step.sticks));
            }
        }
    }
}

/// Validates a step size.
pub(super) fn check_dt(dt: f64) -> Result<f64, Error> {
    if !dt.is_finite() {
        return Err(Error::NonFinite { param: Param::Dt });
    }
    if dt <= 0.0 || dt > 10.0 {
        return Err(Error::OutOfRange {
            param: Param::Dt,
            allowed: "(0, 10]",
        });
    }
    Ok(dt)
}

/// Validates the chatter factor.
pub(super) fn check_chatter(chatter: Chatter) -> Result<Chatter, Error> {
    if !chatter.factor.is_finite() || chatter.factor < 0.0 || chatter.factor > 10.0 {
        return Err(Error::OutOfRange {
            param: Param::Stick,
            allowed: "[0, 10]",
        });
    }
    Ok(chatter)
}

/// The walls of `params`' stops as the shape `W` a scheme is compiled for.
pub(super) fn walls_of<W: Walls>(params: &Params) -> Result<W, Error> {
    W::of(params.stops()).ok_or(Error::Unsupported {
        param: Param::Stop,
        reason:
            "the scheme was built for another shape of stops (one below, one above, two or none)",
    })
}
