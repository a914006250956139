//! The Monte Carlo of the original impacting system (eqs. 1-2): Gaussian source,
//! fixed-step schemes with exact or located impacts, the chatter rule, and
//! fixed-capacity streaming statistics. It never calls [`crate::averaging`]: the
//! simulator stays an independent judge of the theory.

mod coupled;
mod gauss;
mod lanes;
mod scheme;
mod stats;
// Generated (examples/gen_ziggurat_tables.rs) and checked against the generator, one
// value per line as printed.
#[rustfmt::skip]
mod ziggurat_tables;

pub use coupled::{run_coupled, CoupledSummary, Coupling};
pub use gauss::Ziggurat;
pub use lanes::{three_point, IncrementLanes, Lane, ThreePointLanes, XoshiroLanes};
pub use scheme::{
    Chatter, Euler, KernelTally, LaneTally, Scheme, Splitting, SplittingConstants, State, Step,
    TALLY_SLACK, TALLY_SPEEDS,
};
pub use stats::{CompensatedLanes, CompensatedSum, Histogram, Histogram2};

use crate::error::Error;
use crate::model::Params;
use core::f64::consts::PI;
use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The random stream of path `path` of a run seeded with `seed`: a function of the
/// pair alone, so any slice of paths on any thread reproduces the same numbers.
pub fn path_rng(seed: u64, path: u64) -> Xoshiro256PlusPlus {
    // splitmix64 is a bijection: distinct paths of one seed get distinct states.
    Xoshiro256PlusPlus::seed_from_u64(splitmix64(splitmix64(seed) ^ path))
}

/// SplitMix64's output function at `x` (the mix of `x` plus the golden increment).
pub(crate) fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The energy scale of the run: the exact mean energy of the linear oscillator with
/// the same `a, b, f, r` (docs/theory.md, section 3.2), `f^2 / (2b + 4 sqrt(a)(1-r)/pi)`. Used for
/// the initial state and the runaway limit, never as a result.
///
/// # Errors
/// [`Error::NotNormalisable`] without any dissipation (`b_e = 0` and `r = 1`).
pub fn energy_scale(params: &Params) -> Result<f64, Error> {
    let f2 = params.f_eff() * params.f_eff();
    let loss = 2.0 * params.b_eff() + 4.0 * libm::sqrt(params.a()) * (1.0 - params.r()) / PI;
    if loss <= 0.0 {
        return Err(Error::NotNormalisable {
            reason: "with b*eps = 0 and elastic impacts (r = 1) the energy grows without bound",
        });
    }
    Ok(f2 / loss)
}

/// A path whose energy passes this many energy scales has run away (the stationary
/// law puts less than `exp(-1e6)` of its mass there).
const RUNAWAY: f64 = 1e6;
/// Steps between stability checks.
const CHECK_EVERY: u64 = 256;

/// How long each path runs and how often it is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Schedule {
    /// Burn-in steps (not sampled).
    pub burn_steps: u64,
    /// Sampled steps.
    pub sample_steps: u64,
    /// Sample the state every this many steps (impacts are counted at every step).
    pub sample_every: u64,
}

impl Schedule {
    /// Steps for burn-in time `burn` and sampling time `time` at step `dt`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming `burn`, `time` or `sample-every`.
    pub fn new(dt: f64, burn: f64, time: f64, sample_every: u64) -> Result<Self, Error> {
        for (param, value) in [("dt", dt), ("burn", burn), ("time", time)] {
            if !value.is_finite() {
                return Err(Error::NonFinite { param });
            }
        }
        if burn < 0.0 {
            return Err(Error::OutOfRange {
                param: "burn",
                allowed: "[0, inf)",
            });
        }
        let max_steps = 1e15;
        if dt <= 0.0 || burn / dt > max_steps {
            return Err(Error::OutOfRange {
                param: "burn",
                allowed: "at most 1e15 steps of --dt",
            });
        }
        if time <= 0.0 || time / dt > max_steps {
            return Err(Error::OutOfRange {
                param: "time",
                allowed: "(0, 1e15 steps of --dt]",
            });
        }
        if sample_every == 0 {
            return Err(Error::OutOfRange {
                param: "sample-every",
                allowed: "[1, inf)",
            });
        }
        let sample_steps = (libm::ceil(time / dt) as u64).max(1);
        if sample_steps < sample_every {
            return Err(Error::OutOfRange {
                param: "time",
                allowed: "at least sample-every steps of --dt",
            });
        }
        Ok(Schedule {
            burn_steps: libm::round(burn / dt) as u64,
            sample_steps,
            sample_every,
        })
    }
}

/// What a path hands to its observer.
pub trait Observer {
    /// A sampled state with its energy.
    fn sample(&mut self, state: &State, energy: f64);
    /// An impact of lane `lane` (0 for a single path) during the sampled time, with
    /// its incoming speed.
    fn impact(&mut self, lane: usize, speed: f64);
    /// Sampled states of `L` lanes at once: the same as [`Observer::sample`] on each
    /// lane; observers override it with a form that vectorises.
    #[inline(always)]
    fn sample_lanes<const L: usize>(&mut self, x: &[f64; L], v: &[f64; L], energy: &[f64; L]) {
        for k in 0..L {
            self.sample(&State { x: x[k], v: v[k] }, energy[k]);
        }
    }
}

/// Observes nothing: for runs that need only the scalar summaries.
impl Observer for () {
    #[inline]
    fn sample(&mut self, _: &State, _: f64) {}
    #[inline]
    fn impact(&mut self, _: usize, _: f64) {}
}

/// The scalar results of one path.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathSummary {
    /// Sum of the sampled energies (compensated).
    pub energy_sum: f64,
    /// Sum of the sampled displacements (compensated).
    pub x_sum: f64,
    /// Sum of the sampled squared velocities (compensated).
    pub v2_sum: f64,
    /// Number of samples.
    pub samples: u64,
    /// Impacts during the sampled time.
    pub impacts: u64,
    /// Of those, impacts that left the mass at rest (the chatter rule).
    pub sticks: u64,
    /// Steps run, burn-in included.
    pub steps: u64,
    /// Sampled model time.
    pub sampled_time: f64,
}

impl PathSummary {
    /// Mean sampled energy of the path.
    pub fn mean_energy(&self) -> f64 {
        self.energy_sum / self.samples as f64
    }

    /// Mean sampled displacement of the path.
    pub fn mean_displacement(&self) -> f64 {
        self.x_sum / self.samples as f64
    }

    /// Mean sampled squared velocity of the path.
    pub fn velocity_variance(&self) -> f64 {
        self.v2_sum / self.samples as f64
    }

    /// Impacts per unit time on the path.
    pub fn impact_rate(&self) -> f64 {
        self.impacts as f64 / self.sampled_time
    }
}

/// Runs one path: burn-in, then sampling, checking stability every few hundred steps.
///
/// ```
/// use vibro_core::sim::{path_rng, run_path, Chatter, Schedule, Splitting, Ziggurat};
/// use vibro_core::Params;
///
/// // a, b, c, f, r, eps: the paper's defaults with eps = 1.
/// let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 1.0)?;
/// let scheme = Splitting::new(&params, 0.01, Chatter::default())?;
/// // 20 time units of burn-in, 200 sampled, a sample every 10th step.
/// let schedule = Schedule::new(0.01, 20.0, 200.0, 10)?;
/// let mut rng = path_rng(1, 0);
/// let path = run_path(&scheme, &params, &Ziggurat::new(), &mut rng, &schedule, &mut ())?;
/// assert_eq!(path.samples, 2000);
/// assert!(path.mean_energy() > 0.0 && path.impact_rate() > 0.0);
/// # Ok::<(), vibro_core::Error>(())
/// ```
///
/// # Errors
/// As [`run_lanes`].
pub fn run_path<S, G, O>(
    scheme: &S,
    params: &Params,
    gauss: &Ziggurat,
    rng: &mut G,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<PathSummary, Error>
where
    S: Scheme,
    G: Rng,
    O: Observer,
{
    let [summary] = run_lanes(
        scheme,
        params,
        gauss,
        core::array::from_mut(rng),
        schedule,
        observer,
    )?;
    Ok(summary)
}

/// Runs `L` independent paths in lockstep, path `k` drawing only from lane `k` of
/// `rngs` (`[G; L]` of any generators, or [`XoshiroLanes`] for the vectorised draws).
///
/// One path's step is a chain of dependent multiply-adds; interleaving independent
/// paths lets the processor overlap their chains, and the lanes' state is kept as
/// arrays so that the compiler can run them as vectors. Each path's numbers are
/// exactly those of [`run_path`] with the same stream.
///
/// # Errors
/// [`Error::Unstable`] naming the scheme and step when a state turns non-finite,
/// the energy runs away, or the local frequency makes `omega h >= 2`;
/// [`Error::NotNormalisable`] as [`energy_scale`].
// Always inlined, with everything it calls, so that a caller compiled for wider vector
// registers (the host's AVX2 path) gets the whole loop in them.
#[inline(always)]
pub fn run_lanes<S, R, O, const L: usize>(
    scheme: &S,
    params: &Params,
    gauss: &Ziggurat,
    rngs: &mut R,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<[PathSummary; L], Error>
where
    S: Scheme,
    R: IncrementLanes<L>,
    O: Observer,
{
    const { assert!(L <= 64, "one bit per lane in the impact mask") };
    let scale = energy_scale(params)?;
    let limit = RUNAWAY * scale;
    let dt = scheme.dt();
    let mut xi = [0.0; L];
    let mut x = [0.0; L];
    rngs.fill(gauss, &mut xi);
    let mut v = xi.map(|z| libm::sqrt(2.0 * scale) * z);
    let check =
        |x: &[f64; L], v: &[f64; L], step: u64| check_lanes::<S, L>(params, dt, limit, x, v, step);

    let mut tally = LaneTally::default();
    let mut done = 0;
    while done < schedule.burn_steps {
        let n = CHECK_EVERY.min(schedule.burn_steps - done);
        for _ in 0..n {
            rngs.fill(gauss, &mut xi);
            // Burn-in impacts are not counted.
            if tally.needs_drain() {
                tally.reset();
            }
            scheme.step_lanes(&mut x, &mut v, &xi, &mut tally);
        }
        done += n;
        check(&x, &v, done)?;
    }
    tally.reset();

    let mut energy_sums = CompensatedLanes::<L>::default();
    let mut x_sums = CompensatedLanes::<L>::default();
    let mut v2_sums = CompensatedLanes::<L>::default();
    let mut summaries = [PathSummary::default(); L];
    let mut since_sample = 0;
    let mut sampled = 0;
    while sampled < schedule.sample_steps {
        let n = CHECK_EVERY.min(schedule.sample_steps - sampled);
        for _ in 0..n {
            rngs.fill(gauss, &mut xi);
            // The speeds buffered in the tally go to the observer now and then, not
            // lane by lane as they happen.
            if tally.needs_drain() {
                tally.drain(|lane, speed| observer.impact(lane, speed));
            }
            scheme.step_lanes(&mut x, &mut v, &xi, &mut tally);
            since_sample += 1;
            if since_sample == schedule.sample_every {
                since_sample = 0;
                let energy = core::array::from_fn(|k| params.energy(x[k], v[k]));
                energy_sums.add(&energy);
                x_sums.add(&x);
                v2_sums.add(&core::array::from_fn(|k| v[k] * v[k]));
                observer.sample_lanes(&x, &v, &energy);
            }
        }
        sampled += n;
        check(&x, &v, done + sampled)?;
    }
    tally.drain(|lane, speed| observer.impact(lane, speed));
    let samples = schedule.sample_steps / schedule.sample_every;
    for (k, summary) in summaries.iter_mut().enumerate() {
        summary.energy_sum = energy_sums.value(k);
        summary.x_sum = x_sums.value(k);
        summary.v2_sum = v2_sums.value(k);
        summary.samples = samples;
        summary.impacts = tally.impacts()[k];
        summary.sticks = tally.sticks()[k];
        summary.steps = done + sampled;
        summary.sampled_time = sampled as f64 * dt;
    }
    Ok(summaries)
}

/// [`Error::Unstable`] when a lane's state is non-finite, its energy is over `limit`, or
/// its local frequency makes `omega h >= 2`; checked every [`CHECK_EVERY`] steps.
fn check_lanes<S: Scheme, const L: usize>(
    params: &Params,
    dt: f64,
    limit: f64,
    x: &[f64; L],
    v: &[f64; L],
    step: u64,
) -> Result<(), Error> {
    for (&x, &v) in x.iter().zip(v) {
        let energy = params.energy(x, v);
        let omega2 = params.a() + 3.0 * params.c_eff() * x * x;
        let unstable = |reason| Error::Unstable {
            scheme: S::NAME,
            dt,
            reason,
            time: step as f64 * dt,
        };
        if !energy.is_finite() {
            return Err(unstable("the state is no longer finite"));
        }
        if energy > limit {
            return Err(unstable("the energy ran away (over 1e6 times its scale)"));
        }
        if omega2 * dt * dt >= 4.0 {
            return Err(unstable("the local frequency omega gives omega*dt >= 2"));
        }
    }
    Ok(())
}
