//! The Monte Carlo engine: run specs, lockstep ensembles on a thread pool, histograms
//! and estimates with their standard errors, coupled pairs, runs to an accuracy. It
//! knows no command and no command-line type.

pub mod accuracy;
pub mod coupled;
mod dispatch;
mod ensemble;
mod error;
mod estimate;
pub mod grouped;
mod histograms;
pub mod impact_speeds;
mod interrupt;
/// What only the bench measures: the Gaussian floor of the lockstep loop and the step
/// alone on replayed variates (with the `probes` feature).
#[cfg(feature = "probes")]
pub mod probes {
    pub use super::dispatch::sum_normals;
    pub use super::ensemble::replayed_splitting_rate;
}
pub mod outputs;
mod progress;
#[cfg(target_arch = "x86_64")]
pub(crate) mod simd;
mod sources;
mod spec;
pub mod step_bias;

pub use dispatch::{best_simd_level, simd_level, SimdLevel};
pub use ensemble::{run, run_observing, threads_default, Ensemble};
pub use error::EngineError;
pub use estimate::{PathTable, WithError};
pub use histograms::{Histograms, JointHistogram};
pub use interrupt::interrupt;
pub(crate) use interrupt::Watch;
pub use outputs::Observing;
pub use progress::{set_progress, ProgressMode};

pub use spec::{
    auto_sample_every, checked_threads, relaxation_time, typical_frequency, EnsembleBuilder,
    EnsembleSpec, Ranges, Sampling, SchemeKind, LANES, MAX_BINS, MAX_JOINT_BINS, SHORT_LANES,
};

/// `x` rounded to `digits` significant digits (zero and non-finite values unchanged).
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}
