//! The BAOAB splitting scheme: exact Ornstein-Uhlenbeck and free-flight sub-steps.

use super::{check_chatter, check_dt, walls_of, Chatter, Scheme, State, Step};
use crate::error::Error;
use crate::model::Params;
use crate::sim::impact::{Below, Walls};
use crate::sim::tally::ImpactTally;

/// BAOAB splitting with exact impacts in the free-flight sub-steps.
///
/// * B: kick `v -= (h/2)(a x + c x^3)`;
/// * A: free flight `x += v h/2`, and if that crosses a stop, the exact free flight
///   with restitution ([`impact`](crate::sim::impact)): the mass reaches the wall inside
///   the sub-step and leaves with `-r v`;
/// * O: the exact Ornstein-Uhlenbeck step `v -> e^{-bh} v + f sqrt((1 - e^{-2bh})/(2b)) xi`
///   (`f sqrt(h) xi` in the limit `b -> 0`).
///
/// Second order in `h` for the stationary law of smooth Langevin dynamics and with
/// elastic reflection (Leimkuhler, Sharma and Tretyakov 2024); measured for `r < 1`.
///
/// `W` is the shape of the scene's stops ([`Walls`]): the paper's one stop below the
/// mass by default.
#[derive(Debug, Clone, Copy)]
pub struct Splitting<W: Walls = Below> {
    dt: f64,
    half_dt: f64,
    a: f64,
    c: f64,
    walls: W,
    damping: f64,
    noise: f64,
    stick_speed: f64,
}

impl Splitting {
    /// The scheme for `params` (a scene with one stop below the mass) with step `dt`.
    ///
    /// # Errors
    /// As [`Splitting::with_walls`].
    pub fn new(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
        Self::with_walls(params, dt, chatter)
    }
}

impl<W: Walls> Splitting<W> {
    /// The scheme for `params`, whose stops have the shape `W`, with step `dt`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming `dt` (allowed `(0, 10]`) or
    /// `stick`; [`Error::Unsupported`] naming the stops when they do not have the
    /// shape `W`.
    pub fn with_walls(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
        let walls = walls_of::<W>(params)?;
        let dt = check_dt(dt)?;
        let chatter = check_chatter(chatter)?;
        let bh = params.b_eff() * dt;
        let f = params.f_eff();
        // (1 - e^{-2bh}) / (2b) = h (1 - e^{-2bh}) / (2bh), with expm1 for small bh.
        let variance = if bh == 0.0 {
            dt
        } else {
            -libm::expm1(-2.0 * bh) / (2.0 * params.b_eff())
        };
        Ok(Splitting {
            dt,
            half_dt: 0.5 * dt,
            a: params.a(),
            c: params.c_eff(),
            walls,
            damping: libm::exp(-bh),
            noise: f * libm::sqrt(variance),
            stick_speed: chatter.factor * f * libm::sqrt(dt),
        })
    }

    #[inline]
    fn kick(&self, s: &mut State) {
        s.v -= self.kick_of(s.x);
    }

    #[inline]
    fn drift(&self, s: &mut State, step: &mut Step) {
        let flown = s.x + self.half_dt * s.v;
        self.walls.fly(s, flown, self.stick_speed, step);
    }
}

/// The constants of a [`Splitting`] step, for explicit-SIMD builds of
/// [`Scheme::step_lanes`], which must run the same operations on them in the same
/// order (see `Splitting::step_lanes`).
#[doc(hidden)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplittingConstants {
    /// `h / 2`.
    pub half_dt: f64,
    /// Linear stiffness `a`.
    pub a: f64,
    /// Cubic stiffness `c_e`.
    pub c: f64,
    /// Restitution `r`.
    pub r: f64,
    /// `e^{-b h}`.
    pub damping: f64,
    /// The Ornstein-Uhlenbeck noise amplitude `f sqrt((1 - e^{-2bh}) / (2b))`.
    pub noise: f64,
    /// The chatter rule's outgoing-speed threshold.
    pub stick_speed: f64,
}

impl Splitting {
    /// The constants of the step (for explicit-SIMD builds only, which know the
    /// paper's stop at `x = 0` alone: `None` for a stop elsewhere).
    #[doc(hidden)]
    pub fn constants(&self) -> Option<SplittingConstants> {
        (self.walls.0.at() == 0.0).then_some(SplittingConstants {
            half_dt: self.half_dt,
            a: self.a,
            c: self.c,
            r: self.walls.0.r(),
            damping: self.damping,
            noise: self.noise,
            stick_speed: self.stick_speed,
        })
    }
}

/// The splitting step's per-lane state in a lockstep run: each lane's last kick
/// `(h/2) x (a + c x^2)`. A step's closing kick is the next step's opening one, so a
/// step that finds `x` unchanged (its bits equal to `kick_at`) reuses it, bit for bit
/// the value it would compute.
#[derive(Debug, Clone, PartialEq)]
pub struct KickCache<const L: usize> {
    kick: [f64; L],
    /// The bits of the `x` at which `kick` holds (all ones, a NaN, before any step).
    kick_at: [u64; L],
}

impl<const L: usize> Default for KickCache<L> {
    fn default() -> Self {
        KickCache {
            kick: [f64::NAN; L],
            kick_at: [u64::MAX; L],
        }
    }
}

impl<const L: usize> KickCache<L> {
    /// The kicks and the bits of the `x` they hold at, for an explicit-SIMD build of
    /// the splitting step (the host's AVX-512 kernel), which must keep them exactly as
    /// `Splitting::step_lanes` does: not an API for anything else.
    #[doc(hidden)]
    pub fn kernel_view(&mut self) -> (&mut [f64; L], &mut [u64; L]) {
        (&mut self.kick, &mut self.kick_at)
    }
}

/// The widest group whose free flights branch on whether any lane crossed.
const FEW_LANES: usize = 8;

impl<W: Walls> Scheme for Splitting<W> {
    const NAME: &'static str = "splitting";
    type LaneState<const L: usize> = KickCache<L>;

    #[inline]
    fn step(&self, s: &mut State, xi: f64) -> Step {
        let mut step = Step::default();
        self.kick(s);
        self.drift(s, &mut step);
        s.v = self.damping * s.v + self.noise * xi;
        self.drift(s, &mut step);
        self.kick(s);
        step
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    /// [`Scheme::step`] on `L` lanes without branches: every lane computes both the
    /// free flight and the impact, and selects; the same operations in the same order
    /// as the scalar step, so each lane's numbers are identical to it.
    #[inline(always)]
    fn step_lanes<T: ImpactTally<L>, const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        cache: &mut KickCache<L>,
        tally: &mut T,
    ) {
        // The opening kick is the last step's closing one where x is unchanged.
        for k in 0..L {
            let kick = if x[k].to_bits() == cache.kick_at[k] {
                cache.kick[k]
            } else {
                self.kick_of(x[k])
            };
            v[k] -= kick;
        }
        let mut hit = [[0u64; L]; 2];
        let mut stuck = [[0u64; L]; 2];
        let mut speeds = [[0.0; L]; 2];
        let [hit0, hit1] = &mut hit;
        let [stuck0, stuck1] = &mut stuck;
        let [speeds0, speeds1] = &mut speeds;
        self.drift_lanes(x, v, (hit0, stuck0, speeds0), tally);
        for k in 0..L {
            v[k] = self.damping * v[k] + self.noise * xi[k];
        }
        self.drift_lanes(x, v, (hit1, stuck1, speeds1), tally);
        for k in 0..L {
            cache.kick[k] = self.kick_of(x[k]);
            cache.kick_at[k] = x[k].to_bits();
            v[k] -= cache.kick[k];
        }
        if !T::KEEPS {
            return;
        }
        for slot in 0..2 {
            let lanes_hit = hit[slot].iter().enumerate();
            let mut lanes = lanes_hit.fold(0u64, |m, (k, &h)| m | ((h & 1) << k));
            while lanes != 0 {
                let k = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                tally.record(k, speeds[slot][k], stuck[slot][k] != 0);
            }
        }
    }
}

impl<W: Walls> Splitting<W> {
    /// [`Scheme::step`] with the increment `sign * xi`, where `sign` (`+1` or `-1`)
    /// flips at every impact, before the O sub-step for an impact in the first free
    /// flight: the step of the unfolded path (docs/theory.md, section 8). Each step's
    /// sign depends only on the path's past, so `sign * xi` is a standard normal
    /// independent of it and the path is exactly the scheme's.
    pub fn step_unfolded(&self, s: &mut State, xi: f64, sign: &mut f64) -> Step {
        let mut step = Step::default();
        self.kick(s);
        self.drift(s, &mut step);
        if step.impacts == 1 {
            *sign = -*sign;
        }
        s.v = self.damping * s.v + self.noise * (*sign * xi);
        let before = step.impacts;
        self.drift(s, &mut step);
        if step.impacts > before {
            *sign = -*sign;
        }
        self.kick(s);
        step
    }
}

impl<W: Walls> Splitting<W> {
    /// The O sub-step's damping `e^{-b h}`.
    #[inline(always)]
    pub(crate) fn damping(&self) -> f64 {
        self.damping
    }

    /// B's velocity decrement `(h/2) x (a + c x^2)`.
    #[inline(always)]
    fn kick_of(&self, x: f64) -> f64 {
        self.half_dt * x * (self.a + self.c * x * x)
    }

    /// The A sub-step on every lane, recording which lanes crossed a stop (`hit`,
    /// `stuck` and `speeds` are left as they are, zero, on a flight without one):
    /// both outcomes computed and selected by masks ([`Walls::fly_lane`], bit for bit
    /// [`Walls::fly`]). Between two stops, a lane whose rebound carries it past the
    /// other wall (rare) takes the scalar flight, its second impact recorded at once.
    #[inline(always)]
    fn drift_lanes<T: ImpactTally<L>, const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        slot: (&mut [u64; L], &mut [u64; L], &mut [f64; L]),
        tally: &mut T,
    ) {
        let (hit, stuck, speeds) = slot;
        let flown: [f64; L] = core::array::from_fn(|k| x[k] + self.half_dt * v[k]);
        // A few lanes are one chain of dependent operations per step, with no other
        // to overlap with: where none crosses (one branch, predicted), nothing is
        // selected, and the selection's latency leaves the chain. Wider groups keep
        // the branch-free form (their chains overlap; impacts are common among many).
        if L <= FEW_LANES && flown.iter().all(|&f| self.walls.inside(f)) {
            *x = flown;
            return;
        }
        let v_in = *v;
        let mut outside = 0u64;
        for k in 0..L {
            let flight = self.walls.fly_lane(v[k], flown[k], self.stick_speed);
            if W::REBOUNDS {
                outside |= u64::from(!self.walls.inside(flight.x)) << k;
            }
            (x[k], v[k]) = (flight.x, flight.v);
            hit[k] = flight.crossed;
            stuck[k] = flight.stuck;
            speeds[k] = flight.speed;
        }
        while outside != 0 {
            let k = outside.trailing_zeros() as usize;
            outside &= outside - 1;
            let mut s = State {
                x: flown[k],
                v: v_in[k],
            };
            let mut step = Step::default();
            self.walls
                .fly(&mut s, flown[k], self.stick_speed, &mut step);
            (x[k], v[k]) = (s.x, s.v);
            for j in 1..usize::from(step.impacts) {
                tally.record(k, step.speeds[j], false);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{KickCache, Splitting};
    use crate::model::Params;
    use crate::sim::{Chatter, ImpactTally, LaneTally, Scheme, State};

    #[test]
    fn lockstep_splitting_tallies_the_impacts_of_single_steps() {
        // A lane near the stop moving fast towards it impacts in the first sub-step;
        // the kick cache must not change any lane's numbers, whatever it holds.
        let p = Params::new(1.0, 0.5, 1.0, 1.0, 0.7, 1.0).unwrap();
        let scheme = Splitting::new(&p, 0.05, Chatter::default()).unwrap();
        let mut x = [0.0, 0.01, 0.5, 1.0, 0.001, 0.3, 0.0, 2.0];
        let mut v = [-1.0, -0.5, 0.2, -3.0, -0.001, 0.0, 0.0, -40.0];
        let xi = [0.3, -1.2, 0.0, 2.5, -0.4, 1.0, -3.0, 0.1];
        let mut tally = LaneTally::<8>::default();
        let mut cache = KickCache::default();
        let mut impacts = [0u64; 8];
        for step in 0..3 {
            let before = (x, v);
            scheme.step_lanes(&mut x, &mut v, &xi, &mut cache, &mut tally);
            for k in 0..8 {
                let mut s = State {
                    x: before.0[k],
                    v: before.1[k],
                };
                let one = scheme.step(&mut s, xi[k]);
                assert_eq!(
                    (s.x.to_bits(), s.v.to_bits()),
                    (x[k].to_bits(), v[k].to_bits()),
                    "step {step} lane {k}"
                );
                impacts[k] += u64::from(one.impacts);
            }
            if step == 1 {
                // Another caller's x: the cache no longer matches and must not be used.
                x[2] = 0.75;
            }
        }
        assert_eq!(tally.impacts(), impacts);
        assert!(impacts.iter().sum::<u64>() >= 3);
    }
}
