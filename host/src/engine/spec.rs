//! What a run is: the scheme, the model, the step, the path times and ranges, the
//! group sizes of the lockstep loop.

use crate::engine::EngineError;
use crate::named::Named;
use vibro_core::sim::{energy_scale, Chatter};
use vibro_core::Params;

/// Paths advanced in lockstep by one worker: four AVX-512 registers of eight, so that
/// four independent step chains overlap (one chain of eight lanes leaves the
/// processor waiting on its latency; measured 1.2e8 path-steps/s at 16 lanes, 1.4e8
/// at 32).
pub const LANES: u64 = 32;
/// The group size for the paths left over after the groups of LANES: one register.
pub const SHORT_LANES: u64 = 8;
/// The group sizes for the last few paths: half and a quarter of a register (a path run
/// alone waits on its own step's latency; four or two in lockstep overlap it).
pub(super) const HALF_LANES: u64 = 4;
pub(super) const QUARTER_LANES: u64 = 2;

/// Largest bin count of the one-dimensional histograms.
pub const MAX_BINS: usize = 1000;
/// Largest bin count per axis of the joint histogram.
pub const MAX_JOINT_BINS: usize = 100;

/// Which scheme a run steps with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SchemeKind {
    /// BAOAB splitting with exact impacts in the free-flight sub-steps (the default).
    Splitting,
    /// Euler-Maruyama with the impact located by interpolation.
    Euler,
    /// The splitting scheme driven by three-point increments (+-sqrt(3) with
    /// probability 1/6 each, else 0: the first five moments of a normal).
    SplittingThreePoint,
}

impl Named for SchemeKind {
    const ALL: &'static [Self] = &[
        SchemeKind::Splitting,
        SchemeKind::Euler,
        SchemeKind::SplittingThreePoint,
    ];

    fn name(self) -> &'static str {
        match self {
            SchemeKind::Splitting => "splitting",
            SchemeKind::Euler => "euler",
            SchemeKind::SplittingThreePoint => "splitting-3pt",
        }
    }

    fn help(self) -> &'static str {
        match self {
            SchemeKind::Splitting => {
                "BAOAB splitting with exact impacts in the free-flight sub-steps (default)"
            }
            SchemeKind::Euler => "Euler-Maruyama with the impact located by interpolation",
            SchemeKind::SplittingThreePoint => {
                "The splitting scheme driven by three-point increments (+-sqrt(3) with probability 1/6 each, else 0: the first five moments of a normal), cheaper than normal variates"
            }
        }
    }
}

/// The relaxation time of the energy, `1 / (b_e + 2 (1-r) sqrt(a) / pi)` (the linear
/// oscillator's with the same `a, b, f, r`): what sets burn-in and sampling budgets.
pub fn relaxation_time(p: &Params) -> f64 {
    1.0 / (p.b_eff() + 2.0 * (1.0 - p.r()) * p.a().sqrt() / std::f64::consts::PI)
}

/// `omega = sqrt(a + (3/4) c_e A^2)`, the Duffing frequency at the amplitude `A` of the
/// energy scale: the rate a step must resolve.
pub fn typical_frequency(params: &Params) -> f64 {
    let amp_sq = energy_scale(params).map_or(0.0, |h| params.amplitude_sq(h));
    (params.a() + 0.75 * params.c_eff() * amp_sq).sqrt()
}

/// The default sampling interval in steps: an eighth of the time between impacts,
/// `pi / (8 omega)` with `omega^2 = a + (3/4) c_e A^2` the Duffing frequency at the
/// amplitude `A` of the energy scale, and at most one sample per run's worth of steps.
/// Samples closer than that are so correlated that they add nothing: at the bench's
/// model (`h = 0.05`) every standard error stayed within 0.2 % of sampling at every step,
/// and at the `vibro simulate` defaults within 0.3 % of every 4th step.
pub fn auto_sample_every(params: &Params, dt: f64, time: f64) -> u64 {
    let omega = typical_frequency(params);
    let steps = (std::f64::consts::PI / (8.0 * omega * dt)).floor();
    let run_steps = (time / dt).ceil().max(1.0);
    if steps.is_finite() {
        steps.clamp(1.0, run_steps) as u64
    } else {
        1
    }
}

/// Histogram ranges, fixed before the run so that every path and slice shares bins.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
pub struct Ranges {
    /// Energy range `[0, energy_max)`.
    pub energy_max: f64,
    /// Displacement range `[0, x_max)`.
    pub x_max: f64,
    /// Velocity range `[-v_max, v_max)`; impact speeds on `[0, v_max)`.
    pub v_max: f64,
}

impl Ranges {
    /// Ranges holding all but a negligible part of the mass: up to `factor` energy
    /// scales of the linear oscillator with the same `a, b, f, r`.
    pub fn automatic(params: &Params, factor: f64) -> Result<Self, EngineError> {
        let h = factor * energy_scale(params)?;
        Ok(Ranges {
            energy_max: h,
            x_max: params.amplitude_sq(h).sqrt(),
            v_max: (2.0 * h).sqrt(),
        })
    }
}

/// Everything that defines an ensemble run (and must agree between merged slices).
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleSpec {
    /// Model parameters.
    pub params: Params,
    /// The scheme.
    pub scheme: SchemeKind,
    /// Step size.
    pub dt: f64,
    /// The chatter rule.
    pub chatter: Chatter,
    /// Burn-in time per path.
    pub burn: f64,
    /// Sampled time per path.
    pub time: f64,
    /// Sample every this many steps.
    pub sample_every: u64,
    /// Total paths of the study.
    pub paths: u64,
    /// The paths this run covers, `start..end`.
    pub path_range: (u64, u64),
    /// The seed.
    pub seed: u64,
    /// Bins of the one-dimensional histograms.
    pub bins: usize,
    /// Bins per axis of the joint histogram (0: none).
    pub joint_bins: usize,
    /// Histogram ranges.
    pub ranges: Ranges,
    /// The ladder of impact speeds whose exceedances each path counts (increasing).
    pub impact_speeds: Vec<f64>,
}
