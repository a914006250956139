//! The lockstep loop: burn-in, sampling, stability checks, and the per-path summaries.

use super::compensated::CompensatedLanes;
use super::increments::IncrementLanes;
use super::observer::{Observer, PathSummary};
use super::schedule::Schedule;
use super::scheme::Scheme;
use super::tally::ImpactTally;
use super::ziggurat::Ziggurat;
use crate::error::Error;
use crate::model::Params;
use crate::statistic::{Statistic, Statistics};
use core::f64::consts::PI;
use rand_core::Rng;

/// The energy scale of the run: the exact mean energy of the linear oscillator with
/// the same `a, b, f, r` (docs/theory.md, section 3.2), `f^2 / (2b + 4 sqrt(a)(1-r)/pi)`,
/// with one such impact term per stop (`sqrt(a)` read as the scene's frequency scale,
/// [`Params::frequency_scale`]). Used for the initial state and the runaway limit,
/// never as a result.
///
/// # Errors
/// [`Error::NotNormalisable`] without any dissipation (`b_e = 0` and every stop elastic,
/// or none).
pub fn energy_scale(params: &Params) -> Result<f64, Error> {
    let f2 = params.f_eff() * params.f_eff();
    let omega = params.frequency_scale();
    let impacts = params
        .stops()
        .iter()
        .fold(0.0, |sum, stop| sum + 4.0 * omega * (1.0 - stop.r()) / PI);
    let loss = 2.0 * params.b_eff() + impacts;
    if loss <= 0.0 {
        return Err(Error::NotNormalisable {
            reason: "with b*eps = 0 and elastic impacts (r = 1) the energy grows without bound (so it does with b*eps = 0 and no stop)",
        });
    }
    Ok(f2 / loss)
}

/// A path whose energy passes this many energy scales has run away (the stationary
/// law puts less than `exp(-1e6)` of its mass there).
pub(super) const RUNAWAY: f64 = 1e6;
/// Steps between stability checks.
pub(super) const CHECK_EVERY: u64 = 256;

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
/// `rngs` (`[G; L]` of any generators, or [`XoshiroLanes`](super::XoshiroLanes) for the vectorised draws).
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
    let mut x = [params.rest_point(); L];
    rngs.fill(gauss, &mut xi);
    let mut v = xi.map(|z| libm::sqrt(2.0 * scale) * z);
    let check =
        |x: &[f64; L], v: &[f64; L], step: u64| check_lanes::<S, L>(params, dt, limit, x, v, step);

    let mut tally = O::Tally::<L>::default();
    let mut lanes = S::LaneState::<L>::default();
    let mut done = 0;
    while done < schedule.burn_steps {
        let n = CHECK_EVERY.min(schedule.burn_steps - done);
        for _ in 0..n {
            rngs.fill(gauss, &mut xi);
            // Burn-in impacts are not counted.
            if tally.needs_drain() {
                tally.reset();
            }
            scheme.step_lanes(&mut x, &mut v, &xi, &mut lanes, &mut tally);
        }
        done += n;
        check(&x, &v, done)?;
    }
    tally.reset();

    // One compensated sum per lane of each statistic a path averages over its samples.
    let mut sums = Statistics::from_fn(|_| CompensatedLanes::<L>::default());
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
            scheme.step_lanes(&mut x, &mut v, &xi, &mut lanes, &mut tally);
            since_sample += 1;
            if since_sample == schedule.sample_every {
                since_sample = 0;
                add_samples(&mut sums, params, &x, &v);
                let energy = core::array::from_fn(|k| params.energy(x[k], v[k]));
                observer.sample_lanes(&x, &v, &energy);
            }
        }
        sampled += n;
        check(&x, &v, done + sampled)?;
    }
    tally.drain(|lane, speed| observer.impact(lane, speed));
    let samples = schedule.sample_steps / schedule.sample_every;
    for (k, summary) in summaries.iter_mut().enumerate() {
        summary.sums = sums.map(|_, lanes| lanes.value(k));
        summary.samples = samples;
        summary.impacts = tally.impacts()[k];
        summary.sticks = tally.sticks()[k];
        summary.steps = done + sampled;
        summary.sampled_time = sampled as f64 * dt;
    }
    Ok(summaries)
}

/// Adds each lane's sample of every sampled statistic ([`Statistic::observable`]) to
/// its sum.
#[inline(always)]
fn add_samples<const L: usize>(
    sums: &mut Statistics<CompensatedLanes<L>>,
    params: &Params,
    x: &[f64; L],
    v: &[f64; L],
) {
    for statistic in Statistic::ALL.into_iter().filter(|s| s.is_sampled()) {
        let value = |k: usize| statistic.observable(params, x[k], v[k]).unwrap_or(0.0);
        sums[statistic].add(&core::array::from_fn(value));
    }
}

/// [`Error::Unstable`] when a lane's state is non-finite, its energy is over `limit`, or
/// its local frequency makes `omega h >= 2`; checked every [`CHECK_EVERY`] steps.
pub(super) fn check_lanes<S: Scheme, const L: usize>(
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
