//! The expected relative bias of a run's `E[H]` from its step, for every scheme, where a
//! rule of thumb is known to hold (docs/theory.md, section 5): the splitting schemes are
//! of second order, `-0.2 (omega h)^2`; Euler-Maruyama of first order, its energy growing
//! by `(omega h)^2` per step against the relaxation of the energy over `tau`,
//! `g / (1 - g)` with `g = omega^2 h tau` (refused as a guide from `g = 0.5`). Both
//! rules were measured on underdamped models; with damping comparable to the frequency
//! (`b_e / omega` above [`TRUSTED_DAMPING`]) the bias comes from the velocity's
//! relaxation within a step instead and the rules say nothing: the estimate is then
//! unknown, and says so. docs/bench/step_bias.md has the rules against the measured bias.

use super::{relaxation_time, typical_frequency, SchemeKind};
use vibro_core::Params;

/// The splitting schemes' coefficient of `(omega h)^2`, fitted to the measured bias
/// against the exact law.
pub const SPLITTING: f64 = 0.2;

/// The damping, relative to the frequency, up to which the rules hold.
pub const TRUSTED_DAMPING: f64 = 0.5;

/// Euler's growth `omega^2 dt tau` beyond which its bias is +100 % or more, and the
/// first-order rule no guide.
pub const EULER_GROWTH_LIMIT: f64 = 0.5;

/// What is known of the step bias of `E[H]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepBias {
    /// The expected relative bias.
    Estimated(f64),
    /// No rule holds here: `b_e / omega`, above [`TRUSTED_DAMPING`].
    Unknown {
        /// `b_e / omega`.
        damping_ratio: f64,
    },
    /// Euler's energy grows per relaxation time by `growth = omega^2 dt tau`, at least
    /// [`EULER_GROWTH_LIMIT`]: the bias is +100 % or more, or the energy unbounded.
    Unbounded {
        /// `omega^2 dt tau`.
        growth: f64,
    },
}

impl StepBias {
    /// The estimate, where there is one.
    pub fn value(self) -> Option<f64> {
        match self {
            StepBias::Estimated(b) => Some(b),
            StepBias::Unknown { .. } | StepBias::Unbounded { .. } => None,
        }
    }
}

/// The expected relative step bias of `E[H]` for `scheme` at step `dt` on `params`.
pub fn mean_energy_step_bias(params: &Params, scheme: SchemeKind, dt: f64) -> StepBias {
    let omega = typical_frequency(params);
    let damping_ratio = params.b_eff() / omega;
    if damping_ratio > TRUSTED_DAMPING {
        return StepBias::Unknown { damping_ratio };
    }
    let omega_h = omega * dt;
    match scheme {
        SchemeKind::Splitting | SchemeKind::SplittingThreePoint => {
            StepBias::Estimated(-SPLITTING * omega_h * omega_h)
        }
        SchemeKind::Euler => {
            // The stationary balance of a growth g per relaxation time against the
            // relaxation itself: E_h / E = 1 / (1 - g).
            let growth = omega * omega_h * relaxation_time(params);
            if growth >= EULER_GROWTH_LIMIT {
                StepBias::Unbounded { growth }
            } else {
                StepBias::Estimated(growth / (1.0 - growth))
            }
        }
    }
}

/// The rule behind an estimate, for the warnings that print one.
pub fn rule(scheme: SchemeKind) -> &'static str {
    match scheme {
        SchemeKind::Splitting | SchemeKind::SplittingThreePoint => "-0.2 (omega dt)^2",
        SchemeKind::Euler => "g / (1 - g), g = omega^2 dt tau, first order",
    }
}
