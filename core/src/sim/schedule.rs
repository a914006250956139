//! How long each path runs and how often it is sampled.

use crate::error::Error;
use crate::param::Param;

/// How long each path runs and how often it is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Burn-in steps (not sampled).
    pub burn_steps: u64,
    /// Sampled steps.
    pub sample_steps: u64,
    /// Sample the state every this many steps (impacts are counted at every step).
    pub sample_every: u64,
}

impl Schedule {
    /// Steps for burn-in time `burn` and sampling time `time` at step `dt`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming `dt` (as the schemes check it),
    /// `burn`, `time` or `sample-every`.
    pub fn new(dt: f64, burn: f64, time: f64, sample_every: u64) -> Result<Self, Error> {
        // The step first: the step counts below divide by it.
        let dt = super::scheme::check_dt(dt)?;
        for (param, value) in [(Param::Burn, burn), (Param::Time, time)] {
            if !value.is_finite() {
                return Err(Error::NonFinite { param });
            }
        }
        if burn < 0.0 {
            return Err(Error::OutOfRange {
                param: Param::Burn,
                allowed: "[0, inf)",
            });
        }
        let max_steps = 1e15;
        if burn / dt > max_steps {
            return Err(Error::OutOfRange {
                param: Param::Burn,
                allowed: "[0, 1e15 steps of dt]",
            });
        }
        if time <= 0.0 || time / dt > max_steps {
            return Err(Error::OutOfRange {
                param: Param::Time,
                allowed: "(0, 1e15 steps of dt]",
            });
        }
        if sample_every == 0 {
            return Err(Error::OutOfRange {
                param: Param::SampleEvery,
                allowed: "[1, inf)",
            });
        }
        let sample_steps = (libm::ceil(time / dt) as u64).max(1);
        if sample_steps < sample_every {
            return Err(Error::OutOfRange {
                param: Param::Time,
                allowed: "at least sample-every steps of dt",
            });
        }
        Ok(Schedule {
            burn_steps: libm::round(burn / dt) as u64,
            sample_steps,
            sample_every,
        })
    }
}
