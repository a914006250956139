//! The engine's errors: what the core refused, a run the engine cannot make, a
//! thread pool that would not start, or a run asked to stop. The command line turns them into its own
//! messages and exit statuses.

use std::fmt;

/// Why a run was not made.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// The core refused the model, the step or the schedule (the parameter named).
    Core(vibro_core::Error),
    /// A run the engine cannot make as asked: the parameter at fault, and why (a phrase
    /// that follows the parameter's name; other parameters it names are in backquotes,
    /// `` `scheme` ``, for a front end to spell as it spells them).
    Invalid {
        /// The parameter at fault.
        param: vibro_core::Param,
        /// Why.
        reason: String,
    },
    /// The worker threads could not be started or did not finish (not the input's fault).
    Threads(String),
    /// The run stopped early because [`super::interrupt`] asked it to.
    Interrupted,
}

impl fmt::Display for EngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EngineError::Core(err) => err.fmt(f),
            EngineError::Invalid { param, reason } => write!(f, "{param} {reason}"),
            EngineError::Threads(message) => f.write_str(message),
            EngineError::Interrupted => f.write_str("interrupted"),
        }
    }
}

impl std::error::Error for EngineError {}

impl EngineError {
    /// A run `param` makes invalid, for the reason given.
    pub fn invalid(param: vibro_core::Param, reason: impl Into<String>) -> Self {
        EngineError::Invalid {
            param,
            reason: reason.into(),
        }
    }
}

impl From<vibro_core::Error> for EngineError {
    fn from(err: vibro_core::Error) -> Self {
        EngineError::Core(err)
    }
}
