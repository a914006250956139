//! The library's error: what a request could not do, by layer (the core, the Monte
//! Carlo engine, the exact solver), or a value of the request itself refused. A
//! parameter is named by identity ([`Param`]); a front end (the command line, the
//! Python package) spells it and adds its advice.

use crate::engine::EngineError;
use crate::exact::ExactError;
use std::fmt;
use vibro_core::Param;

/// Why the library gave no result.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// The core refused a value or a run turned unstable.
    Core(vibro_core::Error),
    /// The Monte Carlo engine refused or failed.
    Engine(EngineError),
    /// The exact solver refused or failed.
    Exact(ExactError),
    /// A value of the request refused: the parameter, and why (a phrase that follows
    /// its name; other parameters it names are in backquotes).
    Invalid {
        /// The parameter at fault.
        param: Param,
        /// Why.
        reason: String,
    },
    /// A file that could not be read or written, or that is not what it should be.
    File {
        /// The file, as the request named it.
        name: String,
        /// What went wrong.
        reason: String,
    },
    /// A computed value that is not finite: a bug, never the input's fault.
    NonFinite,
    /// A failure of vibro itself (drawing, a thread, a missing value).
    Internal(String),
}

impl Error {
    /// A value of `param` refused, for `reason`.
    pub fn invalid(param: Param, reason: impl Into<String>) -> Self {
        Error::Invalid {
            param,
            reason: reason.into(),
        }
    }

    /// The file `name` could not be used, for `reason`.
    pub fn file(name: impl Into<String>, reason: impl fmt::Display) -> Self {
        Error::File {
            name: name.into(),
            reason: reason.to_string(),
        }
    }

    /// A failure of vibro itself.
    pub fn internal(reason: impl fmt::Display) -> Self {
        Error::Internal(reason.to_string())
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Core(e) => e.fmt(f),
            Error::Engine(e) => e.fmt(f),
            Error::Exact(e) => e.fmt(f),
            Error::Invalid { param, reason } => write!(f, "{param} {reason}"),
            Error::File { name, reason } => write!(f, "{name}: {reason}"),
            Error::NonFinite => f.write_str(
                "internal error: a computed value is not finite; please report the settings",
            ),
            Error::Internal(reason) => f.write_str(reason),
        }
    }
}

impl std::error::Error for Error {}

impl From<vibro_core::Error> for Error {
    fn from(e: vibro_core::Error) -> Self {
        Error::Core(e)
    }
}

impl From<EngineError> for Error {
    fn from(e: EngineError) -> Self {
        match e {
            EngineError::Core(e) => Error::Core(e),
            other => Error::Engine(other),
        }
    }
}

impl From<ExactError> for Error {
    fn from(e: ExactError) -> Self {
        Error::Exact(e)
    }
}
