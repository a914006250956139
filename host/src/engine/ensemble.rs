//! Deterministic parallel ensembles: path `i` draws from `path_rng(seed, i)` alone,
//! histograms hold integer counts (merged in any order), and every floating
//! reduction runs over per-path values in path order. No printed number depends on
//! the thread count, and slices of paths merge into exactly the whole run.

use super::dispatch::{Blocks, EngineScheme};
use super::estimate::{PathTable, WithError};
use super::histograms::{Histograms, ImpactsOnly};
use super::interrupt::Watch;
use super::progress::Progress;
#[cfg(feature = "probes")]
use super::sources::Replayed;
use super::sources::{Normal, ThreePoint};
use super::spec::{EnsembleSpec, SchemeKind, HALF_LANES, LANES, QUARTER_LANES, SHORT_LANES};
use crate::engine::outputs::Observing;
use crate::engine::EngineError;
use rayon::prelude::*;
use std::time::Instant;
use vibro_core::sim::impact::{for_walls, ForWalls, Walls};
use vibro_core::sim::{Euler, MeansOnly, PathSummary, Schedule, Splitting, Ziggurat};
use vibro_core::{Statistic, Statistics};

/// A finished ensemble (or slice of one).
#[derive(Debug, Clone, PartialEq)]
pub struct Ensemble {
    /// What was run.
    pub spec: EnsembleSpec,
    /// The histograms over all paths run.
    pub histograms: Box<Histograms>,
    /// The per-path scalars.
    pub paths: PathTable,
    /// Steps run in all, burn-in included.
    pub path_steps: u64,
    /// Wall time of the run (not part of the deterministic result).
    pub wall_seconds: f64,
}

impl Ensemble {
    /// `statistic` with its standard error: the mean over paths of each path's mean
    /// for a sampled one, of its impacts per unit time for the impact rate; `None` for
    /// the mean impact speed (the run gives its histogram instead).
    pub fn estimate(&self, statistic: Statistic) -> Option<WithError> {
        match statistic {
            Statistic::ImpactRate => Some(self.impact_rate()),
            Statistic::MeanImpactSpeed => None,
            sampled => Some(PathTable::estimate(
                self.paths.means_of(sampled).iter().copied(),
            )),
        }
    }

    /// The mean of a sampled statistic with its standard error.
    fn sampled(&self, statistic: Statistic) -> WithError {
        PathTable::estimate(self.paths.means_of(statistic).iter().copied())
    }

    /// The mean energy with its standard error.
    pub fn mean_energy(&self) -> WithError {
        self.sampled(Statistic::MeanEnergy)
    }

    /// The mean displacement with its standard error.
    pub fn mean_displacement(&self) -> WithError {
        self.sampled(Statistic::MeanDisplacement)
    }

    /// The mean squared velocity with its standard error.
    pub fn velocity_variance(&self) -> WithError {
        self.sampled(Statistic::VelocityVariance)
    }

    /// Impacts per unit time with its standard error.
    pub fn impact_rate(&self) -> WithError {
        let t = self.sampled_time();
        PathTable::estimate(self.paths.impacts.iter().map(move |&n| n as f64 / t))
    }

    /// Sticking impacts (chatter rule) per unit time with its standard error.
    pub fn stick_rate(&self) -> WithError {
        let t = self.sampled_time();
        PathTable::estimate(self.paths.sticks.iter().map(move |&n| n as f64 / t))
    }

    /// Appends the run of the next slice of paths (`other.path_range` must start where
    /// this one ends): integer histograms add, per-path values concatenate in path order,
    /// so the result is exactly the run over both slices.
    pub fn append(&mut self, other: &Ensemble) -> Result<(), EngineError> {
        if other.spec.path_range.0 != self.spec.path_range.1 {
            return Err(EngineError::invalid(
                vibro_core::Param::PathRange,
                format!(
                    "paths {}..{} do not continue paths {}..{}; slices must tile the paths without gaps or overlap",
                    other.spec.path_range.0,
                    other.spec.path_range.1,
                    self.spec.path_range.0,
                    self.spec.path_range.1
                ),
            ));
        }
        self.histograms.merge(&other.histograms)?;
        let (a, b) = (&mut self.paths, &other.paths);
        for statistic in Statistic::ALL {
            a.means[statistic].extend(&b.means[statistic]);
        }
        a.impacts.extend(&b.impacts);
        a.sticks.extend(&b.sticks);
        a.impacts_above.extend(b.impacts_above.iter().cloned());
        self.path_steps += other.path_steps;
        self.wall_seconds += other.wall_seconds;
        self.spec.path_range.1 = other.spec.path_range.1;
        Ok(())
    }

    /// Sampled time of one path.
    pub fn sampled_time(&self) -> f64 {
        Schedule::new(
            self.spec.dt,
            self.spec.burn,
            self.spec.time,
            self.spec.sample_every,
        )
        .map(|s| s.sample_steps as f64 * self.spec.dt)
        .unwrap_or(self.spec.time)
    }
}

/// One path's results: its index, its summary, its impacts above each ladder speed.
pub(super) type PathRow = (u64, PathSummary, Vec<u64>);

/// What one worker has gathered: histograms and the rows of its paths.
pub(super) type Partial = (Box<Histograms>, Vec<PathRow>);

/// Every core of the machine: the default thread count.
pub fn threads_default() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Runs the paths of `spec.path_range` on `threads` threads, every output computed.
pub fn run(spec: &EnsembleSpec, threads: usize) -> Result<Ensemble, EngineError> {
    run_observing(spec, threads, Observing::Everything)
}

/// Runs the paths of `spec.path_range` on `threads` threads with the observer
/// `observing` (what it does not observe is left empty: histograms, impact speeds and
/// the per-path counts above each speed).
pub fn run_observing(
    spec: &EnsembleSpec,
    threads: usize,
    observing: Observing,
) -> Result<Ensemble, EngineError> {
    let job = RunShaped {
        spec,
        threads,
        observing,
    };
    for_walls(spec.params.stops(), job)
}

/// A run, for the shape of its scene's stops: one loop compiled per shape.
struct RunShaped<'a> {
    spec: &'a EnsembleSpec,
    threads: usize,
    observing: Observing,
}

impl ForWalls for RunShaped<'_> {
    type Output = Result<Ensemble, EngineError>;

    fn run<W: Walls + 'static>(self) -> Self::Output {
        let RunShaped {
            spec,
            threads,
            observing,
        } = self;
        let (p, dt, chatter) = (&spec.params, spec.dt, spec.chatter);
        match spec.scheme {
            SchemeKind::Splitting => {
                let scheme = Splitting::<W>::with_walls(p, dt, chatter)?;
                run_with::<_, Normal>(spec, &scheme, threads, observing)
            }
            SchemeKind::Euler => {
                let scheme = Euler::<W>::with_walls(p, dt, chatter)?;
                run_with::<_, Normal>(spec, &scheme, threads, observing)
            }
            SchemeKind::SplittingThreePoint => {
                let scheme = Splitting::<W>::with_walls(p, dt, chatter)?;
                run_with::<_, ThreePoint>(spec, &scheme, threads, observing)
            }
        }
    }
}

/// How `start..end` is cut into lockstep groups: as many groups of LANES as fit,
/// then of SHORT_LANES, HALF_LANES and QUARTER_LANES, then single paths. Returns `(first path,
/// size)` pairs.
pub(super) fn groups(start: u64, end: u64) -> Vec<(u64, u64)> {
    let mut out = Vec::new();
    let mut first = start;
    for size in [LANES, SHORT_LANES, HALF_LANES, QUARTER_LANES, 1] {
        while end - first >= size {
            out.push((first, size));
            first += size;
        }
    }
    out
}

/// What every group of one run shares.
pub(super) struct RunContext<'a, S> {
    spec: &'a EnsembleSpec,
    scheme: &'a S,
    gauss: &'a Ziggurat,
    schedule: &'a Schedule,
    observing: Observing,
}

/// Runs the group of `L` paths from `first` into `hist`, appending their rows.
pub(super) fn run_group<S: EngineScheme, K: Blocks, const L: usize>(
    run: &RunContext<S>,
    first: u64,
    hist: &mut Histograms,
    rows: &mut Vec<PathRow>,
) -> Result<(), vibro_core::Error> {
    let RunContext {
        spec,
        scheme,
        gauss,
        schedule,
        observing,
    } = *run;
    let mut rngs = K::group::<L>(spec.seed, first);
    let p = &spec.params;
    // One monomorphised loop per observer: the choice is made once per group.
    let summaries = match observing {
        Observing::Everything => {
            scheme.run_block::<K, _, L>(p, gauss, &mut rngs, schedule, hist)?
        }
        Observing::Impacts => {
            let impacts = &mut ImpactsOnly(hist);
            scheme.run_block::<K, _, L>(p, gauss, &mut rngs, schedule, impacts)?
        }
        Observing::Nothing => {
            scheme.run_block::<K, _, L>(p, gauss, &mut rngs, schedule, &mut MeansOnly)?
        }
    };
    let above = hist.ladder.take(L);
    rows.extend(
        (first..)
            .zip(summaries)
            .zip(above)
            .map(|((i, s), a)| (i, s, a)),
    );
    Ok(())
}

pub(super) fn run_with<S: EngineScheme, K: Blocks>(
    spec: &EnsembleSpec,
    scheme: &S,
    threads: usize,
    observing: Observing,
) -> Result<Ensemble, EngineError> {
    let schedule = Schedule::new(spec.dt, spec.burn, spec.time, spec.sample_every)?;
    let gauss = Ziggurat::new();
    let (start, end) = spec.path_range;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| EngineError::Threads(format!("cannot start {threads} threads: {e}")))?;
    let progress = Progress::new(end - start);
    let began = Instant::now();
    let empty = Histograms::new(spec)?;
    // Paths run in lockstep groups (run_lanes); each path's numbers depend only on its
    // own stream, so the grouping changes no result.
    let groups = groups(start, end);
    let watch = Watch::start();
    let context = RunContext {
        spec,
        scheme,
        gauss: &gauss,
        schedule: &schedule,
        observing,
    };
    let outcome: Result<Partial, EngineError> = pool.install(|| {
        groups
            .par_iter()
            .try_fold(
                || (empty.clone(), Vec::new()),
                |(mut hist, mut rows), &(first, size)| {
                    if watch.stopped() {
                        return Err(EngineError::Interrupted);
                    }
                    let (h, r) = (hist.as_mut(), &mut rows);
                    match size {
                        LANES => run_group::<S, K, { LANES as usize }>(&context, first, h, r)?,
                        SHORT_LANES => {
                            run_group::<S, K, { SHORT_LANES as usize }>(&context, first, h, r)?
                        }
                        HALF_LANES => {
                            run_group::<S, K, { HALF_LANES as usize }>(&context, first, h, r)?
                        }
                        QUARTER_LANES => {
                            run_group::<S, K, { QUARTER_LANES as usize }>(&context, first, h, r)?
                        }
                        _ => run_group::<S, K, 1>(&context, first, h, r)?,
                    }
                    progress.advance(size);
                    Ok((hist, rows))
                },
            )
            .try_reduce(
                || (empty.clone(), Vec::new()),
                |(mut a, mut rows_a), (b, rows_b)| {
                    a.merge(&b)?;
                    rows_a.extend(rows_b);
                    Ok((a, rows_a))
                },
            )
    });
    progress.finish();
    let (histograms, mut rows) = outcome?;
    rows.sort_by_key(|(i, _, _)| *i);
    let paths = PathTable {
        first: start,
        means: Statistics::from_fn(|statistic| match statistic.is_sampled() {
            true => (rows.iter())
                .filter_map(|(_, s, _)| s.mean(statistic))
                .collect(),
            false => Vec::new(),
        }),
        impacts: rows.iter().map(|(_, s, _)| s.impacts).collect(),
        sticks: rows.iter().map(|(_, s, _)| s.sticks).collect(),
        impacts_above: rows.iter().map(|(_, _, a)| a.clone()).collect(),
    };
    Ok(Ensemble {
        spec: spec.clone(),
        histograms,
        path_steps: rows.iter().map(|(_, s, _)| s.steps).sum(),
        paths,
        wall_seconds: began.elapsed().as_secs_f64(),
    })
}

#[cfg(feature = "probes")]
/// Splitting path-steps per second of `spec` with its variates replayed from a
/// table drawn in advance (`ReplayedLanes`): the step, the impact tally and the
/// sampling alone, in the same kernels as [`run`]. Timing only: the run's statistics
/// are not printed.
///
/// # Errors
/// As [`run`].
pub fn replayed_splitting_rate(spec: &EnsembleSpec, threads: usize) -> Result<f64, EngineError> {
    let scheme = Splitting::new(&spec.params, spec.dt, spec.chatter)?;
    let run = run_with::<_, Replayed>(spec, &scheme, threads, Observing::Everything)?;
    Ok(run.path_steps as f64 / run.wall_seconds)
}

#[cfg(test)]
mod tests {

    #[test]
    fn groups_cover_the_paths_in_order_largest_first() {
        for (start, end) in [(0, 0), (0, 1), (3, 10), (0, 7), (5, 77)] {
            let g = super::groups(start, end);
            let mut next = start;
            for &(first, size) in &g {
                assert_eq!(first, next);
                next += size;
            }
            assert_eq!(next, end);
            assert!(g.windows(2).all(|w| w[0].1 >= w[1].1), "{g:?}");
        }
        // Seven paths: one group each of four and two, then one alone.
        let sizes: Vec<u64> = super::groups(0, 7).iter().map(|g| g.1).collect();
        assert_eq!(sizes, [4, 2, 1]);
    }
}
