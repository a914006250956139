//! `vibro-reports`: the reports of vibro, apart from the library so that the library,
//! the Python package and the library's tests compile none of their plotting or
//! provenance. Each report takes a typed request and writes its files into a folder:
//!
//! * [`figure`]: the paper's Figures 1-4, the exact law and a Monte Carlo beside them;
//! * [`plot`]: the paper's kind of figure for any model and one varied parameter;
//! * [`validity`]: every averaged theory against the exact law over `r` and `eps`;
//! * [`bench`](mod@bench): speed against error of every scheme, the exact solver and the theories.

pub mod bench;
mod drawing;
pub mod figure;
mod folder;
pub mod plot;
pub mod provenance;
pub mod validity;

/// How much Monte Carlo a figure or a map spends: the full budget, a tenth of it
/// (`Quick`), or what a tolerance of each run's mean energy needs (`Tol`: the step and
/// time chosen from a coupled pilot of each setting).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// The full budget.
    Full,
    /// A smoke run: a tenth of the Monte Carlo (the validity map: a hundredth, and the
    /// exact law to a looser tolerance).
    Quick,
    /// Each run to this relative total error of its mean energy.
    Tol(f64),
}
