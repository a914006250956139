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
pub mod outputs;
mod progress;
#[cfg(target_arch = "x86_64")]
pub mod simd;
mod sources;
mod spec;

pub use dispatch::{simd_level, sum_normals, SimdLevel};
pub use ensemble::{replayed_splitting_rate, run, run_observing, threads_default, Ensemble};
pub use error::EngineError;
pub use estimate::{PathTable, WithError};
pub use histograms::Histograms;
pub use outputs::Observing;
pub use progress::{set_progress, ProgressMode};

pub use spec::{
    auto_sample_every, relaxation_time, typical_frequency, EnsembleSpec, Ranges, SchemeKind, LANES,
    MAX_BINS, MAX_JOINT_BINS, SHORT_LANES,
};
