//! What a run is: the scheme, the model, the step, the path times and ranges, the
//! group sizes of the lockstep loop.

use crate::engine::{impact_speeds, EngineError};
use crate::named::Named;
use vibro_core::sim::impact::{for_walls, ForWalls, Walls};
use vibro_core::sim::{energy_scale, Chatter, Schedule, Splitting};
use vibro_core::{Param, Params};

/// Paths advanced in lockstep by one worker: four AVX-512 registers of eight, so that
/// four independent step chains overlap (one chain of eight lanes leaves the
/// processor waiting on its latency; docs/performance.md).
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
/// With several stops, one impact term per stop; `sqrt(a)` is the scene's frequency
/// scale ([`Params::frequency_scale`]).
pub fn relaxation_time(p: &Params) -> f64 {
    let omega = p.frequency_scale();
    let impacts = p.stops().iter().fold(0.0, |sum, stop| {
        sum + 2.0 * (1.0 - stop.r()) * omega / std::f64::consts::PI
    });
    1.0 / (p.b_eff() + impacts)
}

/// `omega = sqrt(a + (3/4) c_e A^2)`, the Duffing frequency at the amplitude `A` of the
/// energy scale: the rate a step must resolve.
/// (At least the scene's frequency scale, which it is for a single well: a double
/// well's `a + (3/4) c_e A^2` may be small or negative near the barrier.)
pub fn typical_frequency(params: &Params) -> f64 {
    let h = energy_scale(params).map_or(0.0, |h| params.energy_floor().max(0.0) + h);
    let amp_sq = params.amplitude_sq(h);
    let floor = match params.a() {
        a if a > 0.0 => a,
        _ => params.frequency_scale() * params.frequency_scale(),
    };
    (params.a() + 0.75 * params.c_eff() * amp_sq)
        .max(floor)
        .sqrt()
}

/// The default sampling interval in steps: an eighth of the time between impacts,
/// `pi / (8 omega)` with `omega^2 = a + (3/4) c_e A^2` the Duffing frequency at the
/// amplitude `A` of the energy scale, and at most one sample per run's worth of steps.
/// Samples closer than that are so correlated that they add nothing to the standard
/// errors while their histogram updates cost time (docs/cli.md, `--sample-every`).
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
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Ranges {
    /// Energy range `[energy_min, energy_max)`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub energy_min: f64,
    /// See `energy_min`.
    pub energy_max: f64,
    /// Displacement range `[x_min, x_max)`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub x_min: f64,
    /// See `x_min`.
    pub x_max: f64,
    /// Velocity range `[-v_max, v_max)`; impact speeds on `[0, v_max)`.
    pub v_max: f64,
}

/// A range's end at 0, which the paper's records leave out.
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Ranges {
    /// Ranges holding all but a negligible part of the mass: up to `factor` energy
    /// scales of the linear oscillator with the same `a, b, f, r` above the lowest
    /// energy of the scene.
    pub fn automatic(params: &Params, factor: f64) -> Result<Self, EngineError> {
        let floor = params.energy_floor();
        Ok(Self::up_to_energy(
            params,
            floor + factor * energy_scale(params)?,
        ))
    }

    /// The ranges of every state of energy below `h`: `x` between the turning points
    /// at `h` (within the stops), `v` up to `sqrt(2 (h - floor))`.
    pub fn up_to_energy(params: &Params, h: f64) -> Self {
        let floor = params.energy_floor();
        let (x_min, x_max) = params.displacement_range(h);
        Ranges {
            energy_min: floor,
            energy_max: h,
            x_min,
            x_max,
            v_max: (2.0 * (h - floor)).sqrt(),
        }
    }
}

/// How often a run samples its state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampling {
    /// About eight samples per impact cycle ([`auto_sample_every`]).
    Auto,
    /// Every this many steps (at least 1).
    Every(u64),
}

/// Everything that defines an ensemble run (and must agree between merged slices),
/// validated: built by [`EnsembleSpec::builder`], read through its methods.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleSpec {
    pub(crate) params: Params,
    pub(crate) scheme: SchemeKind,
    pub(crate) dt: f64,
    pub(crate) chatter: Chatter,
    pub(crate) burn: f64,
    pub(crate) time: f64,
    pub(crate) sample_every: u64,
    pub(crate) paths: u64,
    pub(crate) path_range: (u64, u64),
    pub(crate) seed: u64,
    pub(crate) bins: usize,
    pub(crate) joint_bins: usize,
    pub(crate) ranges: Ranges,
    pub(crate) impact_speeds: Vec<f64>,
}

impl EnsembleSpec {
    /// The step of a run that sets none.
    pub const DEFAULT_DT: f64 = 0.01;
    /// Its paths.
    pub const DEFAULT_PATHS: u64 = 200;
    /// Its burn-in time per path.
    pub const DEFAULT_BURN: f64 = 300.0;
    /// Its sampled time per path.
    pub const DEFAULT_TIME: f64 = 2000.0;
    /// Its seed.
    pub const DEFAULT_SEED: u64 = 1;
    /// Its bins per histogram.
    pub const DEFAULT_BINS: usize = 100;
    /// Its histograms' extent in energy scales ([`Ranges::automatic`]).
    pub const DEFAULT_RANGE: f64 = 8.0;

    /// A run of `params` with every setting at its default, to change before
    /// [`EnsembleBuilder::build`].
    pub fn builder(params: Params) -> EnsembleBuilder {
        EnsembleBuilder {
            params,
            scheme: SchemeKind::Splitting,
            dt: Self::DEFAULT_DT,
            chatter: Chatter::default(),
            burn: Self::DEFAULT_BURN,
            time: Self::DEFAULT_TIME,
            sampling: Sampling::Auto,
            paths: Self::DEFAULT_PATHS,
            path_range: None,
            seed: Self::DEFAULT_SEED,
            bins: Self::DEFAULT_BINS,
            joint_bins: 0,
            ranges: RangeChoice::Factor(Self::DEFAULT_RANGE),
            impact_speeds: None,
        }
    }

    /// A builder holding this run's settings (its sampling interval and ranges as
    /// they are), to change some and build again.
    pub fn rebuild(&self) -> EnsembleBuilder {
        EnsembleBuilder {
            params: self.params,
            scheme: self.scheme,
            dt: self.dt,
            chatter: self.chatter,
            burn: self.burn,
            time: self.time,
            sampling: Sampling::Every(self.sample_every),
            paths: self.paths,
            path_range: Some(self.path_range),
            seed: self.seed,
            bins: self.bins,
            joint_bins: self.joint_bins,
            ranges: RangeChoice::Given(self.ranges),
            impact_speeds: Some(self.impact_speeds.clone()),
        }
    }

    /// The path-steps the run takes, burn-in included: its cost before it starts.
    pub fn path_steps(&self) -> f64 {
        (self.path_range.1 - self.path_range.0) as f64 * (self.burn + self.time) / self.dt
    }

    /// Model parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// The scheme.
    pub fn scheme(&self) -> SchemeKind {
        self.scheme
    }
    /// Step size.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// The chatter rule.
    pub fn chatter(&self) -> Chatter {
        self.chatter
    }
    /// Burn-in time per path.
    pub fn burn(&self) -> f64 {
        self.burn
    }
    /// Sampled time per path.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps between samples.
    pub fn sample_every(&self) -> u64 {
        self.sample_every
    }
    /// Total paths of the study.
    pub fn paths(&self) -> u64 {
        self.paths
    }
    /// The paths this run covers, `start..end`.
    pub fn path_range(&self) -> (u64, u64) {
        self.path_range
    }
    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Bins of the one-dimensional histograms.
    pub fn bins(&self) -> usize {
        self.bins
    }
    /// Bins per axis of the joint histogram (0: none).
    pub fn joint_bins(&self) -> usize {
        self.joint_bins
    }
    /// Histogram ranges.
    pub fn ranges(&self) -> Ranges {
        self.ranges
    }
    /// The ladder of impact speeds whose exceedances each path counts (increasing).
    pub fn impact_speeds(&self) -> &[f64] {
        &self.impact_speeds
    }
}

/// The histograms' ranges a builder is given: a factor of the energy scale, or fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum RangeChoice {
    Factor(f64),
    Given(Ranges),
}

/// The settings of a run before [`EnsembleBuilder::build`] checks them.
#[derive(Debug, Clone, PartialEq)]
#[must_use]
pub struct EnsembleBuilder {
    params: Params,
    scheme: SchemeKind,
    dt: f64,
    chatter: Chatter,
    burn: f64,
    time: f64,
    sampling: Sampling,
    paths: u64,
    path_range: Option<(u64, u64)>,
    seed: u64,
    bins: usize,
    joint_bins: usize,
    ranges: RangeChoice,
    impact_speeds: Option<Vec<f64>>,
}

impl EnsembleBuilder {
    /// The scheme.
    pub fn scheme(mut self, scheme: SchemeKind) -> Self {
        self.scheme = scheme;
        self
    }
    /// The step.
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }
    /// The chatter rule's factor: an impact leaving slower than `stick f_e sqrt(dt)`
    /// rests at the stop.
    pub fn stick(mut self, stick: f64) -> Self {
        self.chatter = Chatter { factor: stick };
        self
    }
    /// Burn-in time per path.
    pub fn burn(mut self, burn: f64) -> Self {
        self.burn = burn;
        self
    }
    /// Sampled time per path.
    pub fn time(mut self, time: f64) -> Self {
        self.time = time;
        self
    }
    /// How often each path samples its state.
    pub fn sampling(mut self, sampling: Sampling) -> Self {
        self.sampling = sampling;
        self
    }
    /// A sample every `steps` steps.
    pub fn sample_every(self, steps: u64) -> Self {
        self.sampling(Sampling::Every(steps))
    }
    /// Paths of the study; the run covers them all unless [`Self::path_range`] says
    /// otherwise.
    pub fn paths(mut self, paths: u64) -> Self {
        self.paths = paths;
        self
    }
    /// The run covers paths `start..end` of the study only.
    pub fn path_range(mut self, start: u64, end: u64) -> Self {
        self.path_range = Some((start, end));
        self
    }
    /// The seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
    /// Bins of the one-dimensional histograms.
    pub fn bins(mut self, bins: usize) -> Self {
        self.bins = bins;
        self
    }
    /// Bins per axis of the joint histogram (0: none).
    pub fn joint_bins(mut self, joint_bins: usize) -> Self {
        self.joint_bins = joint_bins;
        self
    }
    /// Histograms up to `factor` energy scales ([`Ranges::automatic`]).
    pub fn range_factor(mut self, factor: f64) -> Self {
        self.ranges = RangeChoice::Factor(factor);
        self
    }
    /// Histograms on these ranges.
    pub fn ranges(mut self, ranges: Ranges) -> Self {
        self.ranges = RangeChoice::Given(ranges);
        self
    }
    /// The ladder of impact speeds (default: [`impact_speeds::default_speeds`]).
    pub fn impact_speeds(mut self, speeds: Vec<f64>) -> Self {
        self.impact_speeds = Some(speeds);
        self
    }

    /// The run, every setting checked.
    ///
    /// # Errors
    /// The setting at fault: no paths, a slice outside them, bin counts or a range
    /// factor out of bounds, a bad ladder of speeds, a schedule or step the schemes
    /// refuse.
    pub fn build(self) -> Result<EnsembleSpec, EngineError> {
        if self.paths == 0 {
            return Err(EngineError::invalid(Param::Paths, "must be at least 1"));
        }
        if self.bins == 0 || self.bins > MAX_BINS {
            return Err(EngineError::invalid(
                Param::Bins,
                format!("must lie in [1, {MAX_BINS}]"),
            ));
        }
        if self.joint_bins > MAX_JOINT_BINS {
            return Err(EngineError::invalid(
                Param::JointBins,
                format!("must lie in [0, {MAX_JOINT_BINS}]"),
            ));
        }
        let path_range = self.path_range.unwrap_or((0, self.paths));
        if path_range.0 >= path_range.1 || path_range.1 > self.paths {
            return Err(EngineError::invalid(
                Param::PathRange,
                format!(
                    "{}..{} is not START..END with 0 <= START < END <= `paths` ({})",
                    path_range.0, path_range.1, self.paths
                ),
            ));
        }
        let ranges = match self.ranges {
            RangeChoice::Given(ranges) => ranges,
            RangeChoice::Factor(factor) => {
                if !(factor.is_finite() && factor > 0.0 && factor <= 1e6) {
                    return Err(EngineError::invalid(Param::Range, "must lie in (0, 1e6]"));
                }
                Ranges::automatic(&self.params, factor)?
            }
        };
        let impact_speeds = match self.impact_speeds {
            Some(speeds) => {
                impact_speeds::check_speeds(&speeds)?;
                speeds
            }
            None => impact_speeds::default_speeds(&self.params)?,
        };
        let sample_every = match self.sampling {
            Sampling::Every(steps) => steps,
            Sampling::Auto => auto_sample_every(&self.params, self.dt, self.time),
        };
        // The schedule and the step as the schemes check them, before any thread starts.
        Schedule::new(self.dt, self.burn, self.time, sample_every)?;
        check_scheme(&self.params, self.dt, self.chatter)?;
        Ok(EnsembleSpec {
            params: self.params,
            scheme: self.scheme,
            dt: self.dt,
            chatter: self.chatter,
            burn: self.burn,
            time: self.time,
            sample_every,
            paths: self.paths,
            path_range,
            seed: self.seed,
            bins: self.bins,
            joint_bins: self.joint_bins,
            ranges,
            impact_speeds,
        })
    }
}

/// The worker threads a run asks for: `threads`, or every core; at most 1024.
///
/// # Errors
/// Zero threads, or more than 1024.
pub fn checked_threads(threads: Option<usize>) -> Result<usize, EngineError> {
    match threads {
        None => Ok(super::threads_default()),
        Some(n) if (1..=1024).contains(&n) => Ok(n),
        Some(_) => Err(EngineError::invalid(
            Param::Threads,
            "must lie in [1, 1024]",
        )),
    }
}

/// The step and chatter rule as the schemes check them, for the scene's shape.
fn check_scheme(params: &Params, dt: f64, chatter: Chatter) -> Result<(), vibro_core::Error> {
    struct Check<'a>(&'a Params, f64, Chatter);
    impl ForWalls for Check<'_> {
        type Output = Result<(), vibro_core::Error>;
        fn run<W: Walls + 'static>(self) -> Self::Output {
            Splitting::<W>::with_walls(self.0, self.1, self.2).map(|_| ())
        }
    }
    for_walls(params.stops(), Check(params, dt, chatter))
}
