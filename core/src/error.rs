//! The one error type of the core.

use core::fmt;

/// What went wrong, naming the parameter or quantity at fault.
///
/// `Copy` and free of allocation so that firmware can match on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// A parameter or argument is NaN or infinite.
    NonFinite {
        /// The parameter's name as the user spells it (`"r"`, `"x1"`, ...).
        param: &'static str,
    },
    /// A parameter or argument lies outside its allowed range.
    OutOfRange {
        /// The parameter's name.
        param: &'static str,
        /// The allowed range, as text for messages (`"(0, 1]"`).
        allowed: &'static str,
    },
    /// A finite value in range that this version does not model.
    Unsupported {
        /// The parameter's name.
        param: &'static str,
        /// Why, for the message.
        reason: &'static str,
    },
    /// The stationary density does not exist for these parameters.
    NotNormalisable {
        /// Why, for the message.
        reason: &'static str,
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
            Error::QuadratureNotConverged { what } => {
                write!(f, "quadrature of {what} did not converge")
            }
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `value` is finite, naming `param` otherwise.
pub(crate) fn finite(param: &'static str, value: f64) -> Result<f64, Error> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::NonFinite { param })
    }
}
