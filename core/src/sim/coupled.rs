//! Coupled pairs for bias estimates (docs/theory.md, section 8): every path runs twice,
//! at a step `h` and at `2h`, driven by the same Brownian path. The difference of the
//! two paths' time averages estimates the change of the scheme's stationary bias
//! between the steps with far less noise than two independent runs: the pair stays
//! close (damping and dissipative impacts pull them together), so most of the
//! statistical fluctuation is common to both and cancels.

use super::compensated::CompensatedSum;
use super::driver::{check_lanes, energy_scale, CHECK_EVERY, RUNAWAY};
use super::impact::Walls;
use super::observer::PathSummary;
use super::schedule::Schedule;
use super::scheme::{Scheme, Splitting, State, Step};
use super::ziggurat::Ziggurat;
use crate::error::Error;
use crate::model::Params;
use crate::param::Param;
use crate::statistic::{Statistic, Statistics};
use rand_core::Rng;

/// A scheme whose step at `2h` can be driven by the noise of two of its steps at `h`,
/// each path staying exactly its own scheme (its increments standard normal).
///
/// Synchronous coupling (the same increments for both paths) does not work for the
/// impacting system: while one path has rebounded and the other has not yet, they
/// receive the same noise with opposite effect on their motion relative to the stop,
/// and a timing difference `dt` becomes a velocity difference `~ f sqrt(dt)`, which
/// feeds the next timing difference: the pair decorrelates completely, at any step
/// (docs/theory.md, section 8). The coupling here drives the
/// *unfolded* paths (`x -> -x` at each impact, the fold that turns the elastic
/// oscillator with a stop into a smooth one) by the same noise: each path's increment
/// changes sign at each of its impacts.
pub trait Coupling: Scheme {
    /// The standard normal increment of one step at twice this scheme's step, from the
    /// increments `first` and `second` of two successive steps at this step.
    fn join(&self, first: f64, second: f64) -> f64;
    /// One step of the unfolded path: [`Scheme::step`] on `sign * xi`, `sign` flipping
    /// at each impact.
    fn step_unfolded(&self, state: &mut State, xi: f64, sign: &mut f64) -> Step;
}

impl<W: Walls> Coupling for Splitting<W> {
    /// The O sub-step's noise over two fine steps, `s (d xi_1 + xi_2)` with the fine
    /// damping `d = e^{-bh}` and amplitude `s^2 = f^2 (1 - d^2) / (2b)`, has variance
    /// `f^2 (1 - d^4) / (2b)`: exactly the coarse O step's, so the coarse increment is
    /// this sum normalised.
    #[inline]
    fn join(&self, first: f64, second: f64) -> f64 {
        let d = self.damping();
        (d * first + second) / libm::sqrt(1.0 + d * d)
    }

    #[inline]
    fn step_unfolded(&self, state: &mut State, xi: f64, sign: &mut f64) -> Step {
        Splitting::step_unfolded(self, state, xi, sign)
    }
}

/// One coupled path's results: the path at the fine step and at the coarse step,
/// sampled at the same times.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CoupledSummary {
    /// The path at step `h`.
    pub fine: PathSummary,
    /// The path at step `2h`.
    pub coarse: PathSummary,
}

/// One path of a pair: its state, the sign of its unfolded noise and its sums.
#[derive(Default)]
struct Unfolded {
    state: State,
    sign: f64,
    sums: Statistics<CompensatedSum>,
    impacts: u64,
    sticks: u64,
}

impl Unfolded {
    fn new(x: f64, v: f64) -> Self {
        Unfolded {
            state: State { x, v },
            sign: 1.0,
            ..Unfolded::default()
        }
    }

    #[inline]
    fn step<S: Coupling>(&mut self, scheme: &S, xi: f64) {
        let step = scheme.step_unfolded(&mut self.state, xi, &mut self.sign);
        self.impacts += u64::from(step.impacts);
        self.sticks += u64::from(step.sticks);
    }

    fn sample(&mut self, params: &Params) {
        let State { x, v } = self.state;
        for statistic in Statistic::ALL.into_iter().filter(|s| s.is_sampled()) {
            let value = statistic.observable(params, x, v).unwrap_or(0.0);
            self.sums[statistic].add(value);
        }
    }

    fn check<S: Scheme>(
        &self,
        params: &Params,
        dt: f64,
        limit: f64,
        steps: u64,
    ) -> Result<(), Error> {
        check_lanes::<S, 1>(params, dt, limit, &[self.state.x], &[self.state.v], steps)
    }

    fn summary(&self, samples: u64, steps: u64, sampled_time: f64) -> PathSummary {
        PathSummary {
            sums: self.sums.map(|_, sum| sum.value()),
            samples,
            impacts: self.impacts,
            sticks: self.sticks,
            steps,
            sampled_time,
        }
    }
}

/// Runs one coupled pair: per coarse step of `schedule` (which counts coarse steps),
/// two fine steps on the next two normal variates of `rng` and one coarse step on their
/// [`Coupling::join`], both unfolded. Both paths start from the same state, are
/// sampled every `schedule.sample_every` coarse steps, and count impacts after the
/// burn-in.
///
/// ```
/// use vibro_core::sim::{path_rng, run_coupled, Chatter, Schedule, Splitting, Ziggurat};
/// use vibro_core::Params;
///
/// let params = Params::new(1.0, 0.25, 0.5, 0.6, 1.0, 1.0)?;
/// let fine = Splitting::new(&params, 0.1, Chatter::default())?;
/// let coarse = Splitting::new(&params, 0.2, Chatter::default())?;
/// // The schedule counts coarse steps.
/// let schedule = Schedule::new(0.2, 40.0, 400.0, 1)?;
/// let pair = run_coupled(&fine, &coarse, &params, &Ziggurat::new(), &mut path_rng(1, 0), &schedule)?;
/// // E_2h - E_h of this path: one term of a bias estimate (average it over paths).
/// let difference = pair.coarse.mean_energy() - pair.fine.mean_energy();
/// assert!(difference.abs() < 0.1 * pair.fine.mean_energy());
/// # Ok::<(), vibro_core::Error>(())
/// ```
///
/// # Errors
/// [`Error::OutOfRange`] naming `dt` unless `coarse` has twice `fine`'s step;
/// otherwise as [`super::run_lanes`], for either scheme.
pub fn run_coupled<S: Coupling, G: Rng>(
    fine: &S,
    coarse: &S,
    params: &Params,
    gauss: &Ziggurat,
    rng: &mut G,
    schedule: &Schedule,
) -> Result<CoupledSummary, Error> {
    if coarse.dt() != 2.0 * fine.dt() {
        return Err(Error::OutOfRange {
            param: Param::Dt,
            allowed: "a coarse step of exactly twice the fine step",
        });
    }
    let scale = energy_scale(params)?;
    let limit = RUNAWAY * scale;
    let v0 = libm::sqrt(2.0 * scale) * gauss.sample(rng);
    let x0 = params.rest_point();
    let (mut f, mut c) = (Unfolded::new(x0, v0), Unfolded::new(x0, v0));
    let total = schedule.burn_steps + schedule.sample_steps;
    let mut done = 0;
    while done < total {
        let n = CHECK_EVERY.min(total - done);
        for i in done..done + n {
            if i == schedule.burn_steps {
                // Burn-in impacts are not counted.
                (f.impacts, f.sticks, c.impacts, c.sticks) = (0, 0, 0, 0);
            }
            let (first, second) = (gauss.sample(rng), gauss.sample(rng));
            f.step(fine, first);
            f.step(fine, second);
            c.step(coarse, fine.join(first, second));
            if i >= schedule.burn_steps
                && (i + 1 - schedule.burn_steps).is_multiple_of(schedule.sample_every)
            {
                f.sample(params);
                c.sample(params);
            }
        }
        done += n;
        f.check::<S>(params, fine.dt(), limit, 2 * done)?;
        c.check::<S>(params, coarse.dt(), limit, done)?;
    }
    let samples = schedule.sample_steps / schedule.sample_every;
    let time = schedule.sample_steps as f64 * coarse.dt();
    Ok(CoupledSummary {
        fine: f.summary(samples, 2 * total, time),
        coarse: c.summary(samples, total, time),
    })
}

#[cfg(test)]
mod tests {
    use super::{run_coupled, Coupling};
    use crate::model::Params;
    use crate::sim::{path_rng, Chatter, Schedule, Scheme, Splitting, State, Ziggurat};

    fn params(r: f64) -> Params {
        Params::new(1.0, 0.25, 0.5, 0.6, r, 1.0).unwrap()
    }

    #[test]
    fn the_joined_increment_is_standard_normal() {
        let fine = Splitting::new(&params(0.9), 0.3, Chatter::default()).unwrap();
        let d = libm::exp(-0.25 * 0.3);
        // Unit variance: (d^2 + 1) / (1 + d^2), and the first weighted by d.
        let (a, b) = (fine.join(1.0, 0.0), fine.join(0.0, 1.0));
        assert!((a * a + b * b - 1.0).abs() < 1e-15);
        assert!((a / b - d).abs() < 1e-15);
    }

    #[test]
    fn a_coarse_step_of_any_other_size_is_refused() {
        let p = params(0.9);
        let fine = Splitting::new(&p, 0.01, Chatter::default()).unwrap();
        let coarse = Splitting::new(&p, 0.03, Chatter::default()).unwrap();
        let schedule = Schedule::new(0.03, 1.0, 10.0, 1).unwrap();
        let got = run_coupled(
            &fine,
            &coarse,
            &p,
            &Ziggurat::new(),
            &mut path_rng(1, 0),
            &schedule,
        );
        assert!(got.is_err());
    }

    /// The unfolded step is the plain step on `+-xi`: the same state bit for bit, the
    /// sign flipped once per impact, and before the noise for an impact in the first
    /// free flight.
    #[test]
    fn the_unfolded_step_is_the_plain_step_with_the_sign_of_its_impacts() {
        let p = params(0.7);
        let s = Splitting::new(&p, 0.05, Chatter::default()).unwrap();
        let mut impacts_seen = 0;
        for (x, v, xi) in [
            (0.01, -1.0, 0.3),
            (0.5, 0.2, -0.4),
            (0.002, 0.01, -3.0),
            (0.01, -2.0, -1.0),
        ] {
            for start_sign in [1.0, -1.0] {
                let mut sign = start_sign;
                let mut unfolded = State { x, v };
                let step = s.step_unfolded(&mut unfolded, xi, &mut sign);
                // Which sign reached the noise: the one after the first flight's impacts.
                let mut probe = State { x, v };
                let mut first_flight = State { x, v };
                first_flight.v -= 0.5 * 0.05 * x * (1.0 + 0.5 * 0.7 * x * x);
                let crossed = first_flight.x + 0.025 * first_flight.v < 0.0;
                let used = if crossed { -start_sign } else { start_sign };
                let plain = s.step(&mut probe, used * xi);
                assert_eq!(unfolded, probe);
                assert_eq!(step, plain);
                let flips = if step.impacts % 2 == 1 { -1.0 } else { 1.0 };
                assert_eq!(sign, start_sign * flips);
                impacts_seen += step.impacts;
            }
        }
        assert!(impacts_seen >= 4);
    }

    /// The coarse path of a pair is the scheme at `2h` on the joined increments and the
    /// fine path the scheme at `h` on the stream itself, each unfolded: replaying them
    /// step by step gives the driver's sums bit for bit.
    #[test]
    fn each_path_of_a_pair_is_its_own_scheme_on_its_own_increments() {
        let p = params(0.5);
        let h = 0.02;
        let fine = Splitting::new(&p, h, Chatter::default()).unwrap();
        let coarse = Splitting::new(&p, 2.0 * h, Chatter::default()).unwrap();
        let schedule = Schedule::new(2.0 * h, 2.0, 100.0, 3).unwrap();
        let gauss = Ziggurat::new();
        let pair = run_coupled(&fine, &coarse, &p, &gauss, &mut path_rng(7, 3), &schedule).unwrap();
        let mut rng = path_rng(7, 3);
        let v0 = libm::sqrt(2.0 * crate::sim::energy_scale(&p).unwrap()) * gauss.sample(&mut rng);
        let (mut f, mut c) = (State { x: 0.0, v: v0 }, State { x: 0.0, v: v0 });
        let (mut sf, mut sc) = (1.0, 1.0);
        let (mut ef, mut ec, mut impacts) = (0.0f64, 0.0f64, 0u64);
        let total = schedule.burn_steps + schedule.sample_steps;
        for i in 0..total {
            let (a, b) = (gauss.sample(&mut rng), gauss.sample(&mut rng));
            fine.step_unfolded(&mut f, a, &mut sf);
            fine.step_unfolded(&mut f, b, &mut sf);
            let hit = coarse.step_unfolded(&mut c, fine.join(a, b), &mut sc);
            if i >= schedule.burn_steps {
                impacts += u64::from(hit.impacts);
                if (i + 1 - schedule.burn_steps).is_multiple_of(3) {
                    ef += p.energy(f.x, f.v);
                    ec += p.energy(c.x, c.v);
                }
            }
        }
        assert!((pair.fine.sums[crate::Statistic::MeanEnergy] - ef).abs() < 1e-12 * ef);
        assert!((pair.coarse.sums[crate::Statistic::MeanEnergy] - ec).abs() < 1e-12 * ec);
        assert_eq!(pair.coarse.impacts, impacts);
        assert!(impacts > 10);
        assert_eq!(pair.fine.samples, pair.coarse.samples);
        assert_eq!(pair.fine.steps, 2 * pair.coarse.steps);
    }
}
