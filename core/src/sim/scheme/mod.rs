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

use super::tally::ImpactTally;
use crate::error::Error;
use crate::param::Param;

/// Position and velocity of one path; `x >= 0` after every step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Displacement from the stop.
    pub x: f64,
    /// Velocity.
    pub v: f64,
}

/// What one step did: up to two impacts (one per free-flight sub-step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    /// Impacts resolved in this step.
    pub impacts: u8,
    /// Their incoming speeds `|x'(t*-)|`.
    pub speeds: [f64; 2],
    /// Impacts slower than the sticking threshold, after which the mass rests at the
    /// stop (the chatter rule of [`Chatter`]); these are counted in `impacts` too.
    pub sticks: u8,
}

impl Step {
    #[inline]
    pub(super) fn record(&mut self, speed: f64, stuck: bool) {
        let slot = usize::from(self.impacts.min(1));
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
            for j in 0..usize::from(step.impacts.min(2)) {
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

/// The exact free flight through the stop: `x -> -r x`, `v -> -r v`, or rest at the
/// stop when the outgoing speed is below `stick_speed` (the [`Chatter`] rule).
#[inline]
pub(super) fn impact(s: &mut State, x_crossed: f64, r: f64, stick_speed: f64, step: &mut Step) {
    let speed = libm::fabs(s.v);
    let out = r * speed;
    if out < stick_speed {
        s.x = 0.0;
        s.v = 0.0;
        step.record(speed, true);
    } else {
        s.x = -r * x_crossed;
        s.v = out;
        step.record(speed, false);
    }
}
