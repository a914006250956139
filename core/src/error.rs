//! The one error type of the core.

use crate::param::Param;
use core::fmt;

/// What went wrong, naming the parameter or quantity at fault.
///
/// `Copy` and free of allocation so that firmware can match on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Error {
    /// A parameter or argument is NaN or infinite.
    NonFinite {
        /// The parameter.
        param: Param,
    },
    /// A parameter or argument lies outside its allowed range.
    OutOfRange {
        /// The parameter.
        param: Param,
        /// The allowed range, as text for messages (`"(0, 1]"`).
        allowed: &'static str,
    },
    /// A finite value in range that this version does not model.
    Unsupported {
        /// The parameter.
        param: Param,
        /// Why, for the message.
        reason: &'static str,
    },
    /// The stationary density does not exist for these parameters.
    NotNormalisable {
        /// Why, for the message.
        reason: &'static str,
    },
    /// A Monte Carlo path became non-finite, ran away in energy, or left the range
    /// where the fixed step resolves the motion.
    Unstable {
        /// The scheme's name (`"splitting"`, `"euler"`).
        scheme: &'static str,
        /// The step size.
        dt: f64,
        /// What was seen.
        reason: &'static str,
        /// Model time at which it was seen.
        time: f64,
    },
    /// A quadrature did not reach its tolerance within its fixed panel budget.
    QuadratureNotConverged {
        /// The quantity being integrated.
        what: &'static str,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite { param } => write!(f, "{param} must be a finite number"),
            Error::OutOfRange { param, allowed } => write!(f, "{param} must lie in {allowed}"),
            Error::Unsupported { param, reason } => write!(f, "{param}: {reason}"),
            Error::NotNormalisable { reason } => {
                write!(f, "no stationary density: {reason}")
            }
            Error::Unstable {
                scheme,
                dt,
                reason,
                time,
            } => write!(
                f,
                "scheme {scheme} with step {dt} is unstable here: {reason} at t = {time:.6e}"
            ),
            Error::QuadratureNotConverged { what } => {
                write!(f, "quadrature of {what} did not converge")
            }
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `value` is finite, naming `param` otherwise.
pub(crate) fn finite(param: Param, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { param })
    }
}
