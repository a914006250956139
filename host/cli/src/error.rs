//! Errors of the command line: one line for the user naming the flag, and an exit
//! status.

use std::fmt;
use vibro_core::Param;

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
    /// The run was asked to stop ([`vibro::engine::interrupt`]).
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

    /// A core error, with the parameter named as its command-line flag and, for an
    /// unstable run, the advice that fits its scheme.
    pub fn from_core(err: vibro_core::Error) -> Self {
        use vibro_core::Error as E;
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
            E::Unstable { scheme, .. } => Self::of_kind(
                ErrorKind::Unstable,
                format!("{err}; {}", unstable_advice(scheme)),
            ),
            E::QuadratureNotConverged { .. } => {
                Self::of_kind(ErrorKind::NotConverged, err.to_string())
            }
        }
    }
}

/// The flag that sets `param`, as messages name it (a density's argument by the flag
/// its points come from).
pub fn flag(param: Param) -> String {
    match param {
        Param::Energy | Param::Displacement | Param::Velocity => {
            format!("--at ({})", param.name())
        }
        Param::Points => "--at".into(),
        Param::File => "--out".into(),
        Param::Folder => "--out-dir".into(),
        other => format!("--{}", other.name()),
    }
}

/// A message about `param`: its flag, then `reason`, with the other parameters it names
/// in backquotes spelled as flags too.
pub fn about(param: Param, reason: &str) -> String {
    format!("{} {}", flag(param), with_flags(reason))
}

/// `text` with each backquoted parameter name (`` `joint-bins` ``) spelled as its flag.
pub fn with_flags(text: &str) -> String {
    let mut out = String::new();
    let mut parts = text.split('`');
    out.push_str(parts.next().unwrap_or(""));
    while let Some(quoted) = parts.next() {
        out.push_str(&format!("--{quoted}"));
        out.push_str(parts.next().unwrap_or(""));
    }
    out
}

/// What fixes an unstable run: the splitting schemes are the stable ones, so only a
/// smaller step helps them.
fn unstable_advice(scheme: &str) -> &'static str {
    if scheme.starts_with("splitting") {
        "use a smaller --dt"
    } else {
        "use a smaller --dt or the splitting scheme"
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

impl From<vibro::exact::ExactError> for CliError {
    fn from(err: vibro::exact::ExactError) -> Self {
        use vibro::exact::ExactError as E;
        match &err {
            E::Unsupported { param, reason } => Self::usage(about(*param, reason)),
            // Exit status 2, as bad input: the message names the limit to change.
            E::NotConverged { .. } => {
                let advice = if err.missed_an_impact_statistic() {
                    "at small r slow impacts keep the impact statistics from converging: vibro pdf and vibro compare need only the bulk moments, or raise --tol"
                } else {
                    "raise --tol"
                };
                CliError {
                    status: 2,
                    ..Self::of_kind(ErrorKind::NotConverged, format!("{err}; {advice}"))
                }
            }
            E::Solver(_) => Self::internal(format!("the exact solver failed: {err}")),
            E::Interrupted => Self::of_kind(ErrorKind::Interrupted, "interrupted"),
        }
    }
}

impl From<vibro::Error> for CliError {
    fn from(err: vibro::Error) -> Self {
        use vibro::Error as E;
        match err {
            E::Core(e) => Self::from_core(e),
            E::Engine(e) => Self::from(e),
            E::Exact(e) => Self::from(e),
            E::Invalid { param, reason } => Self::usage(about(param, &reason)),
            E::File { .. } => Self::usage(with_flags(&err.to_string())),
            E::NonFinite => Self::internal(
                "internal error: a computed value is not finite; please report these flags",
            ),
            E::Internal(reason) => Self::internal(reason),
        }
    }
}

impl From<vibro::engine::EngineError> for CliError {
    fn from(err: vibro::engine::EngineError) -> Self {
        use vibro::engine::EngineError as E;
        match err {
            E::Core(err) => Self::from_core(err),
            E::Invalid { param, reason } => Self::usage(about(param, &reason)),
            E::Threads(message) => Self::internal(message),
            E::Interrupted => Self::of_kind(ErrorKind::Interrupted, "interrupted"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The advice names the splitting scheme only to users of another scheme.
    #[test]
    fn unstable_advice_fits_the_scheme() {
        let unstable = |scheme| {
            CliError::from_core(vibro_core::Error::Unstable {
                scheme,
                dt: 1.0,
                reason: "non-finite state",
                time: 2.0,
            })
            .message
        };
        assert!(unstable("euler").ends_with("; use a smaller --dt or the splitting scheme"));
        for scheme in ["splitting", "splitting-3pt"] {
            assert!(unstable(scheme).ends_with("; use a smaller --dt"));
        }
    }
}
