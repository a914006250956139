//! Errors of the host: one line for the user, and an exit status.

use std::fmt;

/// A failed command: a one-line message and the process exit status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    /// What went wrong, naming the flag where the user can fix it.
    pub message: String,
    /// 2 for bad input (the user's to fix), 1 for a failure of the tool itself, 130
    /// for an interrupted run.
    pub status: i32,
    /// What kind of failure, for callers that tell them apart (the Python package
    /// raises a different exception for each).
    pub kind: ErrorKind,
}

/// The kinds of [`CliError`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// Bad input, named in the message (exit status 2).
    Usage,
    /// A Monte Carlo run whose state left the stable range (exit status 2: a smaller
    /// step or another scheme fixes it).
    Unstable,
    /// A solver or quadrature that did not reach its tolerance, so no number.
    NotConverged,
    /// The run was asked to stop ([`crate::engine::interrupt`]).
    Interrupted,
    /// A failure of the tool itself (exit status 1).
    Internal,
}

impl CliError {
    /// Bad input: exit status 2.
    pub fn usage(message: impl Into<String>) -> Self {
        Self::of_kind(ErrorKind::Usage, message)
    }

    /// A failure that is not the input's fault: exit status 1.
    pub fn internal(message: impl Into<String>) -> Self {
        Self::of_kind(ErrorKind::Internal, message)
    }

    /// An error of `kind`, with that kind's exit status.
    pub fn of_kind(kind: ErrorKind, message: impl Into<String>) -> Self {
        let status = match kind {
            ErrorKind::Usage | ErrorKind::Unstable => 2,
            // A solver short of its tolerance is the input's limit when the exact
            // law's grid is (ExactError::NotConverged): the caller sets 2 there.
            ErrorKind::NotConverged | ErrorKind::Internal => 1,
            ErrorKind::Interrupted => 130,
        };
        CliError {
            message: message.into(),
            status,
            kind,
        }
    }

    /// A core error, with the parameter named as its command-line flag.
    pub fn from_core(err: vibro_core::Error) -> Self {
        use vibro_core::Error as E;
        let flag = |param: &str| match param {
            "H" | "x1" | "x2" => format!("--at ({param})"),
            other => format!("--{other}"),
        };
        match err {
            E::NonFinite { param } => {
                Self::usage(format!("{} must be a finite number", flag(param)))
            }
            E::OutOfRange { param, allowed } => {
                Self::usage(format!("{} must lie in {allowed}", flag(param)))
            }
            E::Unsupported { param, reason } => Self::usage(format!("{}: {reason}", flag(param))),
            E::NotNormalisable { reason } => Self::usage(format!(
                "no stationary density: {reason} (raise --b or lower --r)"
            )),
            E::Unstable { .. } => Self::of_kind(ErrorKind::Unstable, err.to_string()),
            E::QuadratureNotConverged { .. } => {
                Self::of_kind(ErrorKind::NotConverged, err.to_string())
            }
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}

impl From<vibro_core::Error> for CliError {
    fn from(err: vibro_core::Error) -> Self {
        Self::from_core(err)
    }
}

impl From<crate::exact::ExactError> for CliError {
    fn from(err: crate::exact::ExactError) -> Self {
        use crate::exact::ExactError as E;
        match err {
            E::Unsupported(_) => Self::usage(err.to_string()),
            // Exit status 2, as bad input: the message names the limit to change.
            E::NotConverged { .. } => CliError {
                status: 2,
                ..Self::of_kind(ErrorKind::NotConverged, err.to_string())
            },
            E::Solver(_) => Self::internal(format!("the exact solver failed: {err}")),
            E::Interrupted => Self::of_kind(ErrorKind::Interrupted, "interrupted"),
        }
    }
}

impl From<crate::engine::EngineError> for CliError {
    fn from(err: crate::engine::EngineError) -> Self {
        use crate::engine::EngineError as E;
        match err {
            E::Core(err) => Self::from_core(err),
            E::Invalid(message) => Self::usage(message),
            E::Threads(message) => Self::internal(message),
            E::Interrupted => Self::of_kind(ErrorKind::Interrupted, "interrupted"),
        }
    }
}
