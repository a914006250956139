//! Coupled ensembles: each path at the fine step `h` and at `2h` on the same noise
//! ([`vibro_core::sim::run_coupled`]), in parallel and deterministic as
//! [`crate::engine`]: path `i` draws from `path_rng(seed, i)` alone and every sum
//! runs over per-path values in path order.

use super::interrupt::Watch;
use crate::engine::EngineError;
use crate::engine::{PathTable, SchemeKind, WithError};
use crate::named::Named;
use rayon::prelude::*;
use std::time::Instant;
use vibro_core::sim::impact::{for_walls, ForWalls, Walls};
use vibro_core::sim::{
    path_rng, run_coupled, Chatter, CoupledSummary, Coupling, Schedule, Splitting, Ziggurat,
};
use vibro_core::{Params, Statistic};

/// Everything that defines a coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledSpec {
    /// Model parameters.
    pub params: Params,
    /// The scheme (only `splitting` has a coupling).
    pub scheme: SchemeKind,
    /// The fine step `h`; the coarse path runs at `2h`.
    pub fine_dt: f64,
    /// Burn-in time per path.
    pub burn: f64,
    /// Sampled time per path.
    pub time: f64,
    /// Sample both paths every this many coarse steps.
    pub sample_every: u64,
    /// Paths (pairs).
    pub paths: u64,
    /// The seed.
    pub seed: u64,
}

/// A path's mean of `q` (not a number for a statistic a path does not count).
fn mean(s: &vibro_core::sim::PathSummary, q: Statistic) -> f64 {
    s.mean(q).unwrap_or(f64::NAN)
}

/// A finished coupled run.
#[derive(Debug, Clone, PartialEq)]
pub struct CoupledRun {
    /// What was run.
    pub spec: CoupledSpec,
    /// Per path, in path order.
    pub pairs: Vec<CoupledSummary>,
    /// Wall time of the run.
    pub wall_seconds: f64,
}

impl CoupledRun {
    /// The mean of `q` at the coarse step `2h`.
    pub fn coarse(&self, q: Statistic) -> WithError {
        PathTable::estimate(self.pairs.iter().map(|p| mean(&p.coarse, q)))
    }

    /// The mean of `q` at the fine step `h`.
    pub fn fine(&self, q: Statistic) -> WithError {
        PathTable::estimate(self.pairs.iter().map(|p| mean(&p.fine, q)))
    }

    /// `E_2h[q] - E_h[q]` with its standard error from the spread of the paths'
    /// differences.
    pub fn difference(&self, q: Statistic) -> WithError {
        PathTable::estimate(
            self.pairs
                .iter()
                .map(|p| mean(&p.coarse, q) - mean(&p.fine, q)),
        )
    }

    /// Steps run in all, both paths, burn-in included.
    pub fn path_steps(&self) -> u64 {
        self.pairs
            .iter()
            .map(|p| p.fine.steps + p.coarse.steps)
            .sum()
    }
}

/// Runs `spec` on `threads` threads.
///
/// ```
/// use vibro::engine::coupled::{run, CoupledSpec};
/// use vibro_core::Statistic;
/// use vibro::engine::SchemeKind;
///
/// let spec = CoupledSpec {
///     params: vibro_core::Params::new(1.0, 0.25, 0.5, 0.6, 0.9, 1.0)?,
///     scheme: SchemeKind::Splitting,
///     fine_dt: 0.1,
///     burn: 40.0,
///     time: 400.0,
///     sample_every: 1,
///     paths: 64,
///     seed: 1,
/// };
/// let pairs = run(&spec, 1).map_err(|e| e.to_string())?;
/// // E_0.2[H] - E_0.1[H] with its standard error from the spread of the pairs.
/// let d = pairs.difference(Statistic::MeanEnergy);
/// assert!(d.stderr.unwrap() < d.value.abs());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// A scheme without a coupling (all but `splitting`), bad parameters, or an unstable
/// path at either step.
pub fn run(spec: &CoupledSpec, threads: usize) -> Result<CoupledRun, EngineError> {
    match spec.scheme {
        SchemeKind::Splitting => for_walls(spec.params.stops(), Pairs { spec, threads }),
        // Euler's impact, located inside the step with the step's whole noise on both
        // sides of it, has no unfolded form; two three-point increments do not sum to
        // one. Their biases are large enough for independent runs to resolve.
        SchemeKind::Euler | SchemeKind::SplittingThreePoint => Err(EngineError::invalid(
            vibro_core::Param::Scheme,
            format!(
                "{} has no coupling of steps h and 2h; use splitting",
                spec.scheme.name()
            ),
        )),
    }
}

/// The coupled run, for the shape of its scene's stops.
struct Pairs<'a> {
    spec: &'a CoupledSpec,
    threads: usize,
}

impl ForWalls for Pairs<'_> {
    type Output = Result<CoupledRun, EngineError>;
    fn run<W: Walls + 'static>(self) -> Self::Output {
        let (p, h, chatter) = (&self.spec.params, self.spec.fine_dt, Chatter::default());
        let fine = Splitting::<W>::with_walls(p, h, chatter)?;
        let coarse = Splitting::<W>::with_walls(p, 2.0 * h, chatter)?;
        run_with(self.spec, &fine, &coarse, self.threads)
    }
}

fn run_with<S: Coupling + Sync>(
    spec: &CoupledSpec,
    fine: &S,
    coarse: &S,
    threads: usize,
) -> Result<CoupledRun, EngineError> {
    let schedule = Schedule::new(2.0 * spec.fine_dt, spec.burn, spec.time, spec.sample_every)?;
    let gauss = Ziggurat::new();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EngineError::Threads(format!("cannot start {threads} threads: {e}")))?;
    let began = Instant::now();
    let watch = Watch::start();
    let pairs: Result<Vec<CoupledSummary>, EngineError> = pool.install(|| {
        (0..spec.paths)
            .into_par_iter()
            .map(|i| {
                if watch.stopped() {
                    return Err(EngineError::Interrupted);
                }
                let mut rng = path_rng(spec.seed, i);
                Ok(run_coupled(
                    fine,
                    coarse,
                    &spec.params,
                    &gauss,
                    &mut rng,
                    &schedule,
                )?)
            })
            .collect()
    });
    Ok(CoupledRun {
        spec: spec.clone(),
        pairs: pairs?,
        wall_seconds: began.elapsed().as_secs_f64(),
    })
}
