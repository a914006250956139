//! Errors of the host: one line for the user, and an exit status.

use std::fmt;

/// A failed command: a one-line message and the process exit status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    /// What went wrong, naming the flag where the user can fix it.
    pub message: String,
    /// 2 for bad input (the user's to fix), 1 for a failure of the tool itself.
    pub status: i32,
}

impl CliError {
    /// Bad input: exit status 2.
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            status: 2,
        }
    }

    /// A failure that is not the input's fault: exit status 1.
    pub fn internal(message: impl Into<String>) -> Self {
        CliError {
            message: message.into(),
            status: 1,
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
            E::Unstable { .. } => Self::usage(err.to_string()),
            E::QuadratureNotConverged { .. } => Self::internal(err.to_string()),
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
            E::Unsupported(_) | E::NotConverged { .. } => Self::usage(err.to_string()),
            E::Solver(_) => Self::internal(format!("the exact solver failed: {err}")),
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
        }
    }
}
