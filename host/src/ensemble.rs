//! Deterministic parallel ensembles: path `i` draws from `path_rng(seed, i)` alone,
//! histograms hold integer counts (merged in any order), and every floating
//! reduction runs over per-path values in path order. No printed number depends on
//! the thread count, and slices of paths merge into exactly the whole run.

use crate::error::CliError;
use crate::impact_speeds::SpeedLadder;
pub use crate::outputs::Observing;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use rayon::prelude::*;
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use vibro_core::sim::{
    energy_scale, run_lanes, Chatter, CompensatedSum, Euler, Histogram, Histogram2, IncrementLanes,
    Observer, PathSummary, Schedule, Scheme, Splitting, State, ThreePointLanes, XoshiroLanes,
    Ziggurat,
};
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
const HALF_LANES: u64 = 4;
const QUARTER_LANES: u64 = 2;

/// Largest bin count of the one-dimensional histograms.
pub const MAX_BINS: usize = 1000;
/// Largest bin count per axis of the joint histogram.
pub const MAX_JOINT_BINS: usize = 100;

/// Which scheme to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SchemeKind {
    /// BAOAB splitting with exact impacts.
    Splitting,
    /// Euler-Maruyama with located impacts.
    Euler,
    /// The splitting scheme with three-point increments instead of normal variates.
    SplittingThreePoint,
}

impl SchemeKind {
    /// The name on the command line and in output.
    pub fn name(self) -> &'static str {
        match self {
            SchemeKind::Splitting => "splitting",
            SchemeKind::Euler => "euler",
            SchemeKind::SplittingThreePoint => "splitting-3pt",
        }
    }

    /// The scheme of this name, if any.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            SchemeKind::Splitting,
            SchemeKind::Euler,
            SchemeKind::SplittingThreePoint,
        ]
        .into_iter()
        .find(|s| s.name() == name)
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
    pub fn automatic(params: &Params, factor: f64) -> Result<Self, CliError> {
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

/// The histograms a run fills.
#[derive(Debug, Clone, PartialEq)]
pub struct Histograms {
    /// Energy `H`.
    pub energy: Histogram<MAX_BINS>,
    /// Displacement `x`.
    pub displacement: Histogram<MAX_BINS>,
    /// Velocity `v`.
    pub velocity: Histogram<MAX_BINS>,
    /// Incoming speed at impacts.
    pub impact_speed: Histogram<MAX_BINS>,
    /// Joint `(x, v)`, when asked for.
    pub joint: Option<Box<Histogram2<MAX_JOINT_BINS, MAX_JOINT_BINS>>>,
    /// Impacts faster than each speed of the ladder, per lane of the group running
    /// (handed to its paths after each group, so never merged).
    pub ladder: SpeedLadder,
}

impl Histograms {
    /// Empty histograms for `spec`.
    pub fn new(spec: &EnsembleSpec) -> Result<Box<Self>, CliError> {
        let r = spec.ranges;
        let k = spec.bins;
        let joint = match spec.joint_bins {
            0 => None,
            j => Some(Box::new(Histogram2::new(
                0.0, r.x_max, j, -r.v_max, r.v_max, j,
            )?)),
        };
        Ok(Box::new(Histograms {
            energy: Histogram::new(0.0, r.energy_max, k)?,
            displacement: Histogram::new(0.0, r.x_max, k)?,
            velocity: Histogram::new(-r.v_max, r.v_max, k)?,
            impact_speed: Histogram::new(0.0, r.v_max, k)?,
            joint,
            ladder: SpeedLadder::new(&spec.impact_speeds),
        }))
    }

    /// Adds another set with the same bins.
    pub fn merge(&mut self, other: &Self) -> Result<(), CliError> {
        self.energy.merge(&other.energy)?;
        self.displacement.merge(&other.displacement)?;
        self.velocity.merge(&other.velocity)?;
        self.impact_speed.merge(&other.impact_speed)?;
        if let (Some(a), Some(b)) = (self.joint.as_mut(), other.joint.as_ref()) {
            a.merge(b)?;
        }
        Ok(())
    }
}

impl Observer for Histograms {
    #[inline]
    fn sample(&mut self, s: &State, energy: f64) {
        self.energy.push(energy);
        self.displacement.push(s.x);
        self.velocity.push(s.v);
        if let Some(joint) = self.joint.as_mut() {
            joint.push(s.x, s.v);
        }
    }

    #[inline]
    fn impact(&mut self, lane: usize, speed: f64) {
        self.impact_speed.push(speed);
        self.ladder.count(lane, speed);
    }

    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, x: &[f64; L], v: &[f64; L], energy: &[f64; L]) {
        self.energy.push_lanes(energy);
        self.displacement.push_lanes(x);
        self.velocity.push_lanes(v);
        if let Some(joint) = self.joint.as_mut() {
            for (&x, &v) in x.iter().zip(v) {
                joint.push(x, v);
            }
        }
    }
}

/// A value with its standard error (`None` with fewer than two paths).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WithError {
    /// The estimate.
    pub value: f64,
    /// Its standard error from the spread of the per-path values.
    pub stderr: Option<f64>,
}

impl WithError {
    /// A value with a known standard error.
    pub fn new(value: f64, stderr: f64) -> Self {
        WithError {
            value,
            stderr: Some(stderr),
        }
    }

    /// Both divided by `scale` (a relative value and error for `scale` the reference).
    pub fn relative_to(self, scale: f64) -> Self {
        WithError {
            value: self.value / scale,
            stderr: self.stderr.map(|s| s / scale.abs()),
        }
    }

    /// The relative bias against `exact`, `(value - exact) / exact`, with its standard
    /// error relative to `exact`.
    pub fn bias_against(self, exact: f64) -> Self {
        WithError {
            value: (self.value - exact) / exact,
            stderr: self.stderr.map(|s| s / exact.abs()),
        }
    }
}

/// The per-path scalars of a run, in path order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PathTable {
    /// Index of the first path.
    pub first: u64,
    /// Mean sampled energy of each path.
    pub mean_energy: Vec<f64>,
    /// Mean sampled displacement of each path.
    pub mean_displacement: Vec<f64>,
    /// Mean sampled squared velocity of each path.
    pub velocity_variance: Vec<f64>,
    /// Impacts of each path during its sampled time.
    pub impacts: Vec<u64>,
    /// Sticking impacts of each path.
    pub sticks: Vec<u64>,
    /// Impacts of each path faster than each speed of the ladder (`spec.impact_speeds`).
    pub impacts_above: Vec<Vec<u64>>,
}

impl PathTable {
    /// Mean and standard error over paths, summed in path order.
    pub fn estimate(values: impl Iterator<Item = f64> + Clone) -> WithError {
        let n = values.clone().count();
        let mut sum = CompensatedSum::default();
        values.clone().for_each(|v| sum.add(v));
        let mean = sum.value() / n as f64;
        let stderr = (n >= 2).then(|| {
            let mut sq = CompensatedSum::default();
            values.for_each(|v| sq.add((v - mean) * (v - mean)));
            (sq.value() / (n as f64 - 1.0) / n as f64).sqrt()
        });
        WithError {
            value: mean,
            stderr,
        }
    }
}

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
    /// The mean energy with its standard error.
    pub fn mean_energy(&self) -> WithError {
        PathTable::estimate(self.paths.mean_energy.iter().copied())
    }

    /// The mean displacement with its standard error.
    pub fn mean_displacement(&self) -> WithError {
        PathTable::estimate(self.paths.mean_displacement.iter().copied())
    }

    /// The mean squared velocity with its standard error.
    pub fn velocity_variance(&self) -> WithError {
        PathTable::estimate(self.paths.velocity_variance.iter().copied())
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
    pub fn append(&mut self, other: &Ensemble) -> Result<(), CliError> {
        if other.spec.path_range.0 != self.spec.path_range.1 {
            return Err(CliError::usage(format!(
                "paths {}..{} do not continue {}..{}; slices must tile the paths without gaps or overlap",
                other.spec.path_range.0, other.spec.path_range.1, self.spec.path_range.0, self.spec.path_range.1
            )));
        }
        self.histograms.merge(&other.histograms)?;
        let (a, b) = (&mut self.paths, &other.paths);
        a.mean_energy.extend(&b.mean_energy);
        a.mean_displacement.extend(&b.mean_displacement);
        a.velocity_variance.extend(&b.velocity_variance);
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
type PathRow = (u64, PathSummary, Vec<u64>);

/// What one worker has gathered: histograms and the rows of its paths.
type Partial = (Box<Histograms>, Vec<PathRow>);

/// Runs the paths of `spec.path_range` on `threads` threads, every output computed.
pub fn run(spec: &EnsembleSpec, threads: usize) -> Result<Ensemble, CliError> {
    run_observing(spec, threads, Observing::Everything)
}

/// Runs the paths of `spec.path_range` on `threads` threads with the observer
/// `observing` (what it does not observe is left empty: histograms, impact speeds and
/// the per-path counts above each speed).
pub fn run_observing(
    spec: &EnsembleSpec,
    threads: usize,
    observing: Observing,
) -> Result<Ensemble, CliError> {
    match spec.scheme {
        SchemeKind::Splitting => {
            let scheme = Splitting::new(&spec.params, spec.dt, spec.chatter)?;
            run_with::<_, Normal>(spec, &scheme, threads, observing)
        }
        SchemeKind::Euler => {
            let scheme = Euler::new(&spec.params, spec.dt, spec.chatter)?;
            run_with::<_, Normal>(spec, &scheme, threads, observing)
        }
        SchemeKind::SplittingThreePoint => {
            let scheme = Splitting::new(&spec.params, spec.dt, spec.chatter)?;
            run_with::<_, ThreePoint>(spec, &scheme, threads, observing)
        }
    }
}

/// The histograms' observer for impacts alone: every impact's speed into the
/// impact-speed histogram and the ladder's counts, no sample into any histogram.
struct ImpactsOnly<'a>(&'a mut Histograms);

impl Observer for ImpactsOnly<'_> {
    #[inline]
    fn sample(&mut self, _: &State, _: f64) {}

    #[inline]
    fn impact(&mut self, lane: usize, speed: f64) {
        self.0.impact(lane, speed);
    }

    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, _: &[f64; L], _: &[f64; L], _: &[f64; L]) {}
}

/// A kind of random increments, with the source of any group of `L` paths from
/// `(seed, first path)`.
trait SourceKind {
    /// The increments of `L` paths in lockstep.
    type Lanes<const L: usize>: IncrementLanes<L> + 'static;
    /// Paths `first .. first + L`.
    fn group<const L: usize>(seed: u64, first: u64) -> Self::Lanes<L>;
}

/// Normal variates (Xoshiro256++ and the ziggurat).
struct Normal;

impl SourceKind for Normal {
    type Lanes<const L: usize> = XoshiroLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> XoshiroLanes<L> {
        XoshiroLanes::new(seed, first)
    }
}

/// Three-point increments.
struct ThreePoint;

impl SourceKind for ThreePoint {
    type Lanes<const L: usize> = ThreePointLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> ThreePointLanes<L> {
        ThreePointLanes::new(seed, first)
    }
}

/// Steps of variates a [`ReplayedLanes`] holds before it starts over: 51 time units
/// at the bench's `dt = 0.05`, over ten relaxation times of its model, so the cycled
/// forcing drives the paths much as fresh noise would: at the bench's single-core
/// setting, 0.366 impacts per unit time against 0.367 with fresh variates, mean
/// energy 0.515 +- 0.019 against 0.511 +- 0.004.
const REPLAY_STEPS: usize = 1024;

/// Normal variates drawn in advance from the paths' own streams and then replayed
/// in a cycle: the increments of a timing-only run that measures what a path-step
/// costs beyond drawing its variate (`vibro bench`). Its statistics are not those of
/// the model and are never printed.
pub(crate) struct ReplayedLanes<const L: usize> {
    table: Vec<[f64; L]>,
    next: usize,
}

impl<const L: usize> ReplayedLanes<L> {
    /// [`REPLAY_STEPS`] steps of the variates of paths `first .. first + L`.
    fn new(seed: u64, first: u64) -> Self {
        let gauss = Ziggurat::new();
        let mut rngs = XoshiroLanes::<L>::new(seed, first);
        let table = (0..REPLAY_STEPS)
            .map(|_| {
                let mut row = [0.0; L];
                rngs.fill(&gauss, &mut row);
                row
            })
            .collect();
        ReplayedLanes { table, next: 0 }
    }
}

impl<const L: usize> IncrementLanes<L> for ReplayedLanes<L> {
    #[inline(always)]
    fn fill(&mut self, _gauss: &Ziggurat, out: &mut [f64; L]) {
        // A copy from the table (256 KiB at 32 lanes: in the L2 cache), read in order.
        *out = self.table[self.next];
        self.next = (self.next + 1) % REPLAY_STEPS;
    }
}

/// Replayed variates (timing only).
struct Replayed;

impl SourceKind for Replayed {
    type Lanes<const L: usize> = ReplayedLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> ReplayedLanes<L> {
        ReplayedLanes::new(seed, first)
    }
}

/// Splitting path-steps per second of `spec` with its variates replayed from a
/// table drawn in advance (`ReplayedLanes`): the step, the impact tally and the
/// sampling alone, in the same kernels as [`run`]. Timing only: the run's statistics
/// are not printed.
///
/// # Errors
/// As [`run`].
pub fn replayed_splitting_rate(spec: &EnsembleSpec, threads: usize) -> Result<f64, CliError> {
    let scheme = Splitting::new(&spec.params, spec.dt, spec.chatter)?;
    let run = run_with::<_, Replayed>(spec, &scheme, threads, Observing::Everything)?;
    Ok(run.path_steps as f64 / run.wall_seconds)
}

/// How `start..end` is cut into lockstep groups: as many groups of LANES as fit,
/// then of SHORT_LANES, HALF_LANES and QUARTER_LANES, then single paths. Returns `(first path,
/// size)` pairs.
fn groups(start: u64, end: u64) -> Vec<(u64, u64)> {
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
struct RunContext<'a, S> {
    spec: &'a EnsembleSpec,
    scheme: &'a S,
    gauss: &'a Ziggurat,
    schedule: &'a Schedule,
    observing: Observing,
}

/// Runs the group of `L` paths from `first` into `hist`, appending their rows.
fn run_group<S: Scheme + 'static, K: SourceKind, const L: usize>(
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
        Observing::Everything => run_block(scheme, p, gauss, &mut rngs, schedule, hist)?,
        Observing::Impacts => {
            let impacts = &mut ImpactsOnly(hist);
            run_block(scheme, p, gauss, &mut rngs, schedule, impacts)?
        }
        Observing::Nothing => run_block(scheme, p, gauss, &mut rngs, schedule, &mut ())?,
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

fn run_with<S: Scheme + Sync + 'static, K: SourceKind>(
    spec: &EnsembleSpec,
    scheme: &S,
    threads: usize,
    observing: Observing,
) -> Result<Ensemble, CliError> {
    let schedule = Schedule::new(spec.dt, spec.burn, spec.time, spec.sample_every)?;
    let gauss = Ziggurat::new();
    let (start, end) = spec.path_range;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::internal(format!("cannot start {threads} threads: {e}")))?;
    let progress = Progress::new(end - start);
    let began = Instant::now();
    let empty = Histograms::new(spec)?;
    // Paths run in lockstep groups (run_lanes); each path's numbers depend only on its
    // own stream, so the grouping changes no result.
    let groups = groups(start, end);
    let context = RunContext {
        spec,
        scheme,
        gauss: &gauss,
        schedule: &schedule,
        observing,
    };
    let outcome: Result<Partial, CliError> = pool.install(|| {
        groups
            .par_iter()
            .try_fold(
                || (empty.clone(), Vec::new()),
                |(mut hist, mut rows), &(first, size)| {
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
        mean_energy: rows.iter().map(|(_, s, _)| s.mean_energy()).collect(),
        mean_displacement: rows.iter().map(|(_, s, _)| s.mean_displacement()).collect(),
        velocity_variance: rows.iter().map(|(_, s, _)| s.velocity_variance()).collect(),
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

/// The instruction sets the lockstep loop may use, best first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// The baseline build for the target.
    None,
    /// The core's loop compiled for AVX2 (x86-64).
    Avx2,
    /// The AVX-512 kernels of [`crate::simd`] (x86-64).
    Avx512,
}

impl SimdLevel {
    /// The name used by `VIBRO_SIMD` and in output.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::None => "none",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }
}

/// The level in use: the best this processor has, capped by the environment variable
/// `VIBRO_SIMD` (`none`, `avx2` or `avx512`; `VIBRO_NO_SIMD` set means `none`). Every
/// level prints the same numbers, bit for bit (the code has no multiply-add that a
/// wider build could fuse); the variable is there to compare them.
pub fn simd_level() -> SimdLevel {
    static LEVEL: std::sync::OnceLock<SimdLevel> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let cap = match std::env::var("VIBRO_SIMD").ok().as_deref() {
            _ if std::env::var_os("VIBRO_NO_SIMD").is_some() => SimdLevel::None,
            Some("none") => SimdLevel::None,
            Some("avx2") => SimdLevel::Avx2,
            Some("avx512") | None => SimdLevel::Avx512,
            Some(other) => {
                eprintln!("vibro: ignoring VIBRO_SIMD={other:?} (expected none, avx2 or avx512)");
                SimdLevel::Avx512
            }
        };
        cap.min(best_simd_level())
    })
}

fn best_simd_level() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if crate::simd::Avx512::detect().is_some() {
            return SimdLevel::Avx512;
        }
        if std::is_x86_feature_detected!("avx2") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::None
}

/// The AVX-512 token when that level is in use.
#[cfg(target_arch = "x86_64")]
fn avx512() -> Option<crate::simd::Avx512> {
    (simd_level() == SimdLevel::Avx512)
        .then(crate::simd::Avx512::detect)
        .flatten()
}

/// One group of LANES paths: with the AVX-512 kernels where they apply (normal
/// variates for every scheme, and the splitting step), else [`run_lanes`] compiled
/// for AVX2 where the processor has it, else as is.
fn run_block<S: Scheme + 'static, R: IncrementLanes<L> + 'static, O: Observer, const L: usize>(
    scheme: &S,
    params: &vibro_core::Params,
    gauss: &Ziggurat,
    rngs: &mut R,
    schedule: &Schedule,
    hist: &mut O,
) -> Result<[PathSummary; L], vibro_core::Error> {
    #[cfg(target_arch = "x86_64")]
    {
        use std::any::Any;
        if let (Some(cpu), true) = (avx512(), L.is_multiple_of(SHORT_LANES as usize)) {
            // The kernels are written for these concrete types and whole registers;
            // other sources (the three-point law) take the AVX2 build below.
            let splitting = (scheme as &dyn Any).downcast_ref::<Splitting>();
            let replayed = (rngs as &mut dyn Any).downcast_mut::<ReplayedLanes<L>>();
            if let (Some(splitting), Some(replayed)) = (splitting, replayed) {
                return crate::simd::run_splitting_from(
                    cpu, splitting, params, gauss, replayed, schedule, hist,
                );
            }
            let normals = (rngs as &mut dyn Any).downcast_mut::<XoshiroLanes<L>>();
            if let Some(normals) = normals {
                return match splitting {
                    Some(splitting) => crate::simd::run_splitting(
                        cpu, splitting, params, gauss, normals, schedule, hist,
                    ),
                    None => crate::simd::run_with_normals(
                        cpu, scheme, params, gauss, normals, schedule, hist,
                    ),
                };
            }
        }
        if simd_level() >= SimdLevel::Avx2 {
            // SAFETY: run_block_avx2 is compiled for AVX2, and simd_level() found it
            // on this processor; nothing else about the call is unsafe.
            return unsafe { run_block_avx2(scheme, params, gauss, rngs, schedule, hist) };
        }
    }
    run_lanes(scheme, params, gauss, rngs, schedule, hist)
}

/// The sum of `rounds` fills of LANES normal variates from `rngs`, by the same
/// code the ensembles use at the level in use: the floor of `vibro bench`.
pub fn sum_normals(
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<{ LANES as usize }>,
    rounds: u64,
) -> [f64; LANES as usize] {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(cpu) = avx512() {
            return crate::simd::sum_normals(cpu, gauss, rngs, rounds);
        }
        if simd_level() >= SimdLevel::Avx2 {
            // SAFETY: as in run_block.
            return unsafe { sum_normals_avx2(gauss, rngs, rounds) };
        }
    }
    sum_fills(gauss, rngs, rounds)
}

/// The per-lane sum of `rounds` fills of `source`: the loop of the floor, shared by
/// every build of it.
#[inline(always)]
pub(crate) fn sum_fills<R: IncrementLanes<L>, const L: usize>(
    gauss: &Ziggurat,
    source: &mut R,
    rounds: u64,
) -> [f64; L] {
    let mut xi = [0.0; L];
    let mut sum = [0.0; L];
    for _ in 0..rounds {
        source.fill(gauss, &mut xi);
        for (s, z) in sum.iter_mut().zip(xi) {
            *s += z;
        }
    }
    sum
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sum_normals_avx2(
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<{ LANES as usize }>,
    rounds: u64,
) -> [f64; LANES as usize] {
    sum_fills(gauss, rngs, rounds)
}

/// [`run_lanes`] (inlined with everything it calls) in AVX2 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn run_block_avx2<S: Scheme, R: IncrementLanes<L>, O: Observer, const L: usize>(
    scheme: &S,
    params: &vibro_core::Params,
    gauss: &Ziggurat,
    rngs: &mut R,
    schedule: &Schedule,
    hist: &mut O,
) -> Result<[PathSummary; L], vibro_core::Error> {
    run_lanes(scheme, params, gauss, rngs, schedule, hist)
}

/// When a run reports its progress on stderr (`--progress`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ProgressMode {
    /// A bar on a terminal, for runs over a second; nothing in logs.
    Auto,
    /// A bar on a terminal from the start; in logs, a line every ten seconds.
    Always,
    /// Nothing.
    Never,
}

/// The mode of every later run of this process (the commands set it from `--progress`).
static PROGRESS_MODE: AtomicU8 = AtomicU8::new(0);

/// Sets how later runs report their progress.
pub fn set_progress(mode: ProgressMode) {
    PROGRESS_MODE.store(mode as u8, Ordering::Relaxed);
}

fn progress_mode() -> ProgressMode {
    match PROGRESS_MODE.load(Ordering::Relaxed) {
        1 => ProgressMode::Always,
        2 => ProgressMode::Never,
        _ => ProgressMode::Auto,
    }
}

/// Seconds left at the rate measured since the start (`done` of `total` in `elapsed`):
/// paths cost alike, so the whole run's average rate is the honest predictor.
fn eta_seconds(done: u64, total: u64, elapsed: f64) -> Option<f64> {
    (done > 0).then(|| elapsed * (total.saturating_sub(done)) as f64 / done as f64)
}

/// The progress of a run on stderr: a bar on a terminal, lines in a log.
struct Progress {
    bar: ProgressBar,
    began: Instant,
    mode: ProgressMode,
    terminal: bool,
    /// When the last log line was printed.
    last_line: Mutex<Instant>,
}

/// Between two log lines of [`ProgressMode::Always`].
const LOG_EVERY: Duration = Duration::from_secs(10);

impl Progress {
    fn new(total: u64) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} paths, eta {rate_eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .with_key(
                "rate_eta",
                |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let eta = eta_seconds(
                        state.pos(),
                        state.len().unwrap_or(0),
                        state.elapsed().as_secs_f64(),
                    );
                    let _ = write!(w, "{}", eta.map_or("?".into(), |s| format!("{s:.0} s")));
                },
            )
            .progress_chars("=> "),
        );
        let mode = progress_mode();
        let terminal = std::io::stderr().is_terminal();
        if mode == ProgressMode::Always && terminal {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        Progress {
            bar,
            began: Instant::now(),
            mode,
            terminal,
            last_line: Mutex::new(Instant::now()),
        }
    }

    fn advance(&self, paths: u64) {
        self.bar.inc(paths);
        match (self.mode, self.terminal) {
            (ProgressMode::Auto, true)
                if self.bar.is_hidden() && self.began.elapsed() > Duration::from_secs(1) =>
            {
                self.bar.set_draw_target(ProgressDrawTarget::stderr());
            }
            (ProgressMode::Always, false) => self.log_line(),
            _ => {}
        }
    }

    /// One line for a log, at most every [`LOG_EVERY`].
    fn log_line(&self) {
        let Ok(mut last) = self.last_line.lock() else {
            return;
        };
        if last.elapsed() < LOG_EVERY {
            return;
        }
        *last = Instant::now();
        let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let elapsed = self.began.elapsed().as_secs_f64();
        let eta = eta_seconds(done, total, elapsed).map_or("?".into(), |s| format!("{s:.0} s"));
        eprintln!("progress: {done}/{total} paths, {elapsed:.0} s elapsed, eta {eta}");
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    use super::{ReplayedLanes, REPLAY_STEPS};
    use vibro_core::sim::{IncrementLanes, XoshiroLanes, Ziggurat};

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

    /// The ETA extrapolates the rate of the whole run so far: a quarter done in 10 s
    /// leaves 30 s; nothing done, no estimate.
    #[test]
    fn eta_is_the_remaining_paths_at_the_measured_rate() {
        assert_eq!(super::eta_seconds(25, 100, 10.0), Some(30.0));
        assert_eq!(super::eta_seconds(100, 100, 10.0), Some(0.0));
        assert_eq!(super::eta_seconds(0, 100, 10.0), None);
    }

    #[test]
    fn replayed_variates_are_the_streams_own_in_a_cycle() {
        let gauss = Ziggurat::new();
        let mut fresh = XoshiroLanes::<8>::new(7, 40);
        let mut replayed = ReplayedLanes::<8>::new(7, 40);
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        let mut first = [0.0; 8];
        for step in 0..REPLAY_STEPS {
            fresh.fill(&gauss, &mut a);
            replayed.fill(&gauss, &mut b);
            assert_eq!(a, b, "step {step}");
            if step == 0 {
                first = b;
            }
        }
        // Then it starts over, where fresh draws go on.
        replayed.fill(&gauss, &mut b);
        fresh.fill(&gauss, &mut a);
        assert_eq!(b, first);
        assert_ne!(a, first);
    }
}
