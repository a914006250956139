//! `vibro`: the host library of vibro. On top of the `no_std` core (the model, the
//! averaged theories, the Monte Carlo step), it runs ensembles on every core
//! ([`engine`]), solves the impacting system's stationary Fokker-Planck equation
//! ([`exact`]), evaluates a stationary law of either kind ([`law`]), and answers the
//! requests a front end makes ([`stats`], [`simulation`], [`compare`]) with the JSON
//! records they all print. It knows no command line: parameters are named by
//! [`Param`], choices by [`named::Named`], and errors are [`Error`].

pub mod against_exact;
pub mod compare;
pub mod engine;
pub mod error;
pub mod exact;
pub mod io;
pub mod law;
pub mod named;
pub mod simulation;
pub mod stats;
pub mod warnings;

pub use error::Error;
pub use io::write_atomic;
pub use vibro_core::{Error as CoreError, Param, Params};

/// Runs `f`, returning the warnings vibro gives on this thread meanwhile instead of
/// printing them.
pub fn capturing_warnings<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    warnings::capturing(f)
}

/// The warnings a density of `law` carries: an averaged theory far from the corrected
/// one here, or a model outside the range the corrected theory was measured on.
pub fn density_warnings(law: &law::Law) -> Vec<String> {
    warnings::law_warnings(law, false)
}
