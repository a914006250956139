//! Fixed-step schemes for the impacting system (eqs. 1-2), one Gaussian per step.
//!
//! Every scheme borrows its parameters, mutates a small [`State`], and reports what
//! happened in the step ([`Step`]), so counting impacts needs no side channel.

use crate::error::Error;
use crate::model::Params;

/// Position and velocity of one path; `x >= 0` after every step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Displacement from the stop.
    pub x: f64,
    /// Velocity.
    pub v: f64,
}

/// What one step did: up to two impacts (one per free-flight sub-step).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Step {
    /// Impacts resolved in this step.
    pub impacts: u8,
    /// Their incoming speeds `|x'(t*-)|`.
    pub speeds: [f64; 2],
    /// Impacts slower than the sticking threshold, after which the mass rests at the
    /// stop (the chatter rule of [`Chatter`]); these are counted in `impacts` too.
    pub sticks: u8,
}

impl Step {
    #[inline]
    fn record(&mut self, speed: f64, stuck: bool) {
        let slot = usize::from(self.impacts.min(1));
        self.speeds[slot] = speed;
        self.impacts += 1;
        self.sticks += u8::from(stuck);
    }
}

/// The chatter rule: the regime a fixed step cannot resolve.
///
/// Below `r_c = exp(-pi/sqrt(3)) ~ 0.163` a randomly driven mass hitting the stop
/// makes infinitely many impacts in finite time and comes to rest (inelastic
/// collapse); above it, grazing sequences still pack many impacts into one step. The
/// rule: an impact whose *outgoing* speed `r |v|` is below `stick_speed` leaves the
/// mass at rest at the stop, `x = v = 0`, until force and noise carry it away. The
/// threshold is `factor * f_e * sqrt(h)`, a fraction of one step's velocity
/// increment, so it vanishes as `h -> 0`; tests check that the statistics do not
/// depend on `factor` at small `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chatter {
    /// `stick_speed / (f_e sqrt(h))`.
    pub factor: f64,
}

impl Default for Chatter {
    fn default() -> Self {
        Chatter { factor: 0.1 }
    }
}

/// Room for the incoming speeds of a [`LaneTally`]: enough for the `2 L <= 128` impacts
/// one step of 64 lanes can add above the drain threshold, and for an explicit-SIMD
/// step's full-register stores past the last speed.
pub const TALLY_SPEEDS: usize = 256;
/// The slack past the buffered speeds that an explicit-SIMD step may write into
/// (one register of eight).
#[doc(hidden)]
pub const TALLY_SLACK: usize = 8;

/// The impacts of `L` lanes, kept by [`Scheme::step_lanes`] without branches on the
/// lanes hit: counts per lane and a buffer of incoming speeds, each with its lane (of
/// all lanes, in no particular order), that the caller empties into its observer
/// every so often
/// ([`LaneTally::needs_drain`]). A branch per hit lane, taken at random, would throw
/// away the work the processor has in flight on the other lanes.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneTally<const L: usize> {
    /// Impacts of each lane since the counts were last reset.
    impacts: [u64; L],
    /// Of those, impacts that left the lane at rest (the [`Chatter`] rule).
    sticks: [u64; L],
    speeds: [f64; TALLY_SPEEDS],
    /// The lane of each buffered speed (per-path impact statistics need it).
    lanes: [u64; TALLY_SPEEDS],
    len: usize,
    /// The splitting scheme's last kick `(h/2) x (a + c x^2)` of each lane: a step's
    /// closing kick is the next step's opening one, so a step that finds `x`
    /// unchanged (its bits equal to `kick_at`) reuses it, bit for bit the value it
    /// would compute.
    kick: [f64; L],
    /// The bits of the `x` at which `kick` holds (all ones, a NaN, before any step).
    kick_at: [u64; L],
}

impl<const L: usize> Default for LaneTally<L> {
    fn default() -> Self {
        LaneTally {
            impacts: [0; L],
            sticks: [0; L],
            speeds: [0.0; TALLY_SPEEDS],
            lanes: [0; TALLY_SPEEDS],
            len: 0,
            kick: [f64::NAN; L],
            kick_at: [u64::MAX; L],
        }
    }
}

impl<const L: usize> LaneTally<L> {
    /// Records an impact of lane `k` with incoming speed `speed`.
    #[inline]
    pub fn record(&mut self, k: usize, speed: f64, stuck: bool) {
        self.impacts[k % L] += 1;
        self.sticks[k % L] += u64::from(stuck);
        // The caller drains before the buffer can fill; a full one keeps the count
        // and drops the speed rather than panic.
        if let (Some(slot), Some(lane)) =
            (self.speeds.get_mut(self.len), self.lanes.get_mut(self.len))
        {
            *slot = speed;
            *lane = (k % L) as u64;
            self.len += 1;
        }
    }

    /// True when the next step might not find room for its speeds: drain first.
    #[inline(always)]
    pub fn needs_drain(&self) -> bool {
        self.len + 2 * L + TALLY_SLACK > TALLY_SPEEDS
    }

    /// Hands every buffered `(lane, speed)` to `f` and empties the buffer.
    pub fn drain(&mut self, mut f: impl FnMut(usize, f64)) {
        let len = self.len.min(TALLY_SPEEDS);
        // Explicit-SIMD steps buffer the incoming velocities (negative); |v| is the speed.
        // A lane index out of range (never written by a correct step) is folded in
        // rather than trusted.
        for (&s, &lane) in self.speeds[..len].iter().zip(&self.lanes[..len]) {
            f(lane as usize % L, libm::fabs(s));
        }
        self.len = 0;
    }

    /// Forgets every impact (counts and speeds), keeping the kick: for the end of
    /// the burn-in.
    pub fn reset(&mut self) {
        self.impacts = [0; L];
        self.sticks = [0; L];
        self.len = 0;
    }

    /// Impacts of each lane since the counts were last reset.
    pub fn impacts(&self) -> &[u64; L] {
        &self.impacts
    }

    /// Of those, impacts that left the lane at rest (the [`Chatter`] rule).
    pub fn sticks(&self) -> &[u64; L] {
        &self.sticks
    }

    /// Every part of the tally, for an explicit-SIMD build of the splitting step
    /// (the host's AVX-512 kernel), which must keep them exactly as
    /// `Splitting::step_lanes` does: not an API for anything else.
    #[doc(hidden)]
    pub fn kernel_view(&mut self) -> KernelTally<'_, L> {
        KernelTally {
            impacts: &mut self.impacts,
            sticks: &mut self.sticks,
            kick: &mut self.kick,
            kick_at: &mut self.kick_at,
            speeds: &mut self.speeds,
            lanes: &mut self.lanes,
            len: &mut self.len,
        }
    }
}

/// A [`LaneTally`] opened for an explicit-SIMD step ([`LaneTally::kernel_view`]). The
/// step may append incoming speeds or velocities (the sign is dropped on draining)
/// with their lanes, and may write up to [`TALLY_SLACK`] values past the fill, which
/// the next append overwrites.
#[doc(hidden)]
pub struct KernelTally<'a, const L: usize> {
    pub impacts: &'a mut [u64; L],
    pub sticks: &'a mut [u64; L],
    pub kick: &'a mut [f64; L],
    pub kick_at: &'a mut [u64; L],
    pub speeds: &'a mut [f64; TALLY_SPEEDS],
    pub lanes: &'a mut [u64; TALLY_SPEEDS],
    pub len: &'a mut usize,
}

/// All ones where `flag`, else zero.
#[inline(always)]
fn mask(flag: bool) -> u64 {
    u64::from(flag).wrapping_neg()
}

/// `a` where `m` is all ones, `b` where it is zero.
#[inline(always)]
fn select(m: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// A fixed-step scheme for the impacting system.
pub trait Scheme {
    /// The name used on the command line and in errors.
    const NAME: &'static str;
    /// Advances `state` by one step using the standard normal variate `xi`.
    fn step(&self, state: &mut State, xi: f64) -> Step;
    /// The step size `h`.
    fn dt(&self) -> f64;

    /// Advances `L <= 64` independent paths (positions `x`, velocities `v`) by one step
    /// each, exactly as [`Scheme::step`] would one by one, and adds their impacts to
    /// `tally`, which must have room for them ([`LaneTally::needs_drain`] false).
    /// Schemes override it with a form the compiler can vectorise.
    #[inline(always)]
    fn step_lanes<const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        tally: &mut LaneTally<L>,
    ) {
        for k in 0..L {
            let mut s = State { x: x[k], v: v[k] };
            let step = self.step(&mut s, xi[k]);
            (x[k], v[k]) = (s.x, s.v);
            for j in 0..usize::from(step.impacts.min(2)) {
                tally.record(k, step.speeds[j], j < usize::from(step.sticks));
            }
        }
    }
}

/// Validates a step size.
fn check_dt(dt: f64) -> Result<f64, Error> {
    if !dt.is_finite() {
        return Err(Error::NonFinite { param: "dt" });
    }
    if dt <= 0.0 || dt > 10.0 {
        return Err(Error::OutOfRange {
            param: "dt",
            allowed: "(0, 10]",
        });
    }
    Ok(dt)
}

/// Validates the chatter factor.
fn check_chatter(chatter: Chatter) -> Result<Chatter, Error> {
    if !chatter.factor.is_finite() || chatter.factor < 0.0 || chatter.factor > 10.0 {
        return Err(Error::OutOfRange {
            param: "stick",
            allowed: "[0, 10]",
        });
    }
    Ok(chatter)
}

/// BAOAB splitting with exact impacts in the free-flight sub-steps.
///
/// * B: kick `v -= (h/2)(a x + c x^3)`;
/// * A: free flight `x += v h/2`, and if that crosses the stop, the exact free flight
///   with restitution: the mass reaches `x = 0` inside the sub-step and leaves with
///   `-r v`, so `x -> -r x`, `v -> -r v`;
/// * O: the exact Ornstein-Uhlenbeck step `v -> e^{-bh} v + f sqrt((1 - e^{-2bh})/(2b)) xi`
///   (`f sqrt(h) xi` in the limit `b -> 0`).
///
/// Second order in `h` for the stationary law of smooth Langevin dynamics and with
/// elastic reflection (Leimkuhler, Sharma and Tretyakov 2024); measured for `r < 1`.
#[derive(Debug, Clone, Copy)]
pub struct Splitting {
    dt: f64,
    half_dt: f64,
    a: f64,
    c: f64,
    r: f64,
    damping: f64,
    noise: f64,
    stick_speed: f64,
}

impl Splitting {
    /// The scheme for `params` with step `dt`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming `dt` (allowed `(0, 10]`) or
    /// `stick`.
    pub fn new(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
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
            r: params.r(),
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
        let x = s.x + self.half_dt * s.v;
        if x >= 0.0 {
            s.x = x;
        } else {
            impact(s, x, self.r, self.stick_speed, step);
        }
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
    /// The constants of the step (for explicit-SIMD builds only).
    #[doc(hidden)]
    pub fn constants(&self) -> SplittingConstants {
        SplittingConstants {
            half_dt: self.half_dt,
            a: self.a,
            c: self.c,
            r: self.r,
            damping: self.damping,
            noise: self.noise,
            stick_speed: self.stick_speed,
        }
    }
}

/// The exact free flight through the stop: `x -> -r x`, `v -> -r v`, or rest at the
/// stop when the outgoing speed is below `stick_speed` (the [`Chatter`] rule).
#[inline]
fn impact(s: &mut State, x_crossed: f64, r: f64, stick_speed: f64, step: &mut Step) {
    let speed = libm::fabs(s.v);
    let out = r * speed;
    if out < stick_speed {
        s.x = 0.0;
        s.v = 0.0;
        step.record(speed, true);
    } else {
        s.x = -r * x_crossed;
        s.v = out;
        step.record(speed, false);
    }
}

impl Scheme for Splitting {
    const NAME: &'static str = "splitting";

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
    fn step_lanes<const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        tally: &mut LaneTally<L>,
    ) {
        // The opening kick is the last step's closing one where x is unchanged.
        for k in 0..L {
            let kick = if x[k].to_bits() == tally.kick_at[k] {
                tally.kick[k]
            } else {
                self.kick_of(x[k])
            };
            v[k] -= kick;
        }
        let mut hit = [[0u64; L]; 2];
        let mut stuck = [[0u64; L]; 2];
        let mut speeds = [[0.0; L]; 2];
        self.drift_lanes(x, v, &mut hit[0], &mut stuck[0], &mut speeds[0]);
        for k in 0..L {
            v[k] = self.damping * v[k] + self.noise * xi[k];
        }
        self.drift_lanes(x, v, &mut hit[1], &mut stuck[1], &mut speeds[1]);
        for k in 0..L {
            tally.kick[k] = self.kick_of(x[k]);
            tally.kick_at[k] = x[k].to_bits();
            v[k] -= tally.kick[k];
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

impl Splitting {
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

impl Splitting {
    /// B's velocity decrement `(h/2) x (a + c x^2)`.
    #[inline(always)]
    fn kick_of(&self, x: f64) -> f64 {
        self.half_dt * x * (self.a + self.c * x * x)
    }

    /// The A sub-step on every lane, recording which lanes crossed the stop: both
    /// outcomes computed and selected by masks (as [`impact`] does with branches, bit
    /// for bit).
    #[inline(always)]
    fn drift_lanes<const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        hit: &mut [u64; L],
        stuck: &mut [u64; L],
        speeds: &mut [f64; L],
    ) {
        for k in 0..L {
            let flown = x[k] + self.half_dt * v[k];
            // The complement of the scalar `x >= 0.0` test, so NaN counts as crossed there too.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let crossed = mask(!(flown >= 0.0));
            let speed = f64::from_bits(v[k].to_bits() & !(1 << 63));
            let outgoing = self.r * speed;
            let rests = mask(outgoing < self.stick_speed);
            x[k] = select(crossed, select(rests, 0.0, -self.r * flown), flown);
            v[k] = select(crossed, select(rests, 0.0, outgoing), v[k]);
            hit[k] = crossed;
            stuck[k] = crossed & rests;
            speeds[k] = speed;
        }
    }
}

/// Euler-Maruyama with the impact located inside the step: the baseline most users
/// write. If `x + v h < 0`, the crossing fraction `theta = x / (x - x_new)` is found by
/// linear interpolation, the velocity there is interpolated, reflected with `-r`, and
/// the rest of the step's velocity increment is applied after the impact, with the
/// mass flying freely from the stop for `(1 - theta) h`.
///
/// Unstable for light damping: its step has determinant `1 - b h + omega^2 h^2`, so the
/// energy grows once `h > b / omega^2` (docs/theory.md, section 5).
#[derive(Debug, Clone, Copy)]
pub struct Euler {
    dt: f64,
    a: f64,
    b: f64,
    c: f64,
    r: f64,
    noise: f64,
    stick_speed: f64,
}

impl Euler {
    /// The scheme for `params` with step `dt`.
    ///
    /// # Errors
    /// As [`Splitting::new`].
    pub fn new(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
        let dt = check_dt(dt)?;
        let chatter = check_chatter(chatter)?;
        let f = params.f_eff();
        Ok(Euler {
            dt,
            a: params.a(),
            b: params.b_eff(),
            c: params.c_eff(),
            r: params.r(),
            noise: f * libm::sqrt(dt),
            stick_speed: chatter.factor * f * libm::sqrt(dt),
        })
    }
}

impl Scheme for Euler {
    const NAME: &'static str = "euler";

    #[inline]
    fn step(&self, s: &mut State, xi: f64) -> Step {
        let mut step = Step::default();
        let accel = -s.x * (self.a + self.c * s.x * s.x) - self.b * s.v;
        let dv = accel * self.dt + self.noise * xi;
        let x_new = s.x + s.v * self.dt;
        if x_new >= 0.0 {
            s.x = x_new;
            s.v += dv;
            return step;
        }
        let theta = s.x / (s.x - x_new);
        let v_hit = s.v + theta * dv;
        if v_hit >= 0.0 {
            // The interpolated velocity already points away: a grazing touch.
            s.x = 0.0;
            s.v = v_hit + (1.0 - theta) * dv;
            return step;
        }
        let mut at_stop = State { x: 0.0, v: v_hit };
        impact(&mut at_stop, 0.0, self.r, self.stick_speed, &mut step);
        let rest = 1.0 - theta;
        s.x = at_stop.v * rest * self.dt;
        s.v = at_stop.v + rest * dv;
        if s.x < 0.0 {
            s.x = 0.0;
        }
        step
    }

    fn dt(&self) -> f64 {
        self.dt
    }
}

#[cfg(test)]
mod tests {
    use super::{LaneTally, Scheme, Splitting, State, TALLY_SLACK, TALLY_SPEEDS};
    use crate::model::Params;
    use crate::sim::Chatter;

    #[test]
    fn tally_counts_drains_and_never_overflows() {
        let mut tally = LaneTally::<32>::default();
        assert!(!tally.needs_drain());
        tally.record(3, -1.5, false);
        tally.record(3, 0.25, true);
        tally.record(31, 2.0, false);
        assert_eq!(
            (tally.impacts[3], tally.sticks[3], tally.impacts[31]),
            (2, 1, 1)
        );
        let mut seen = [(0, 0.0); 3];
        let mut n = 0;
        tally.drain(|lane, s| {
            seen[n] = (lane, s);
            n += 1;
        });
        // Drained as speeds (the sign of a buffered velocity dropped) with their
        // lanes, in order.
        assert_eq!((n, seen), (3, [(3, 1.5), (3, 0.25), (31, 2.0)]));
        tally.drain(|_, _| panic!("drained twice"));
        // The drain threshold leaves room for a whole step of 32 lanes and the slack:
        // a step may start with up to `room` speeds buffered.
        let room = TALLY_SPEEDS - 2 * 32 - TALLY_SLACK + 1;
        for k in 0..room {
            assert!(!tally.needs_drain(), "at {k}");
            tally.record(k, 1.0, false);
        }
        assert!(tally.needs_drain());
        // Recording past the buffer keeps counting and drops speeds, without a panic.
        for k in 0..2 * TALLY_SPEEDS {
            tally.record(k, 1.0, false);
        }
        let mut drained = 0;
        tally.drain(|_, _| drained += 1);
        assert_eq!(drained, TALLY_SPEEDS);
        assert_eq!(
            tally.impacts.iter().sum::<u64>(),
            (3 + room + 2 * TALLY_SPEEDS) as u64
        );
        tally.reset();
        assert_eq!(tally.impacts, [0; 32]);
        assert!(!tally.needs_drain());
    }

    #[test]
    fn lockstep_splitting_tallies_the_impacts_of_single_steps() {
        // A lane near the stop moving fast towards it impacts in the first sub-step;
        // the kick cache must not change any lane's numbers, whatever it holds.
        let p = Params::new(1.0, 0.5, 1.0, 1.0, 0.7, 1.0).unwrap();
        let scheme = Splitting::new(&p, 0.05, Chatter::default()).unwrap();
        let mut x = [0.0, 0.01, 0.5, 1.0, 0.001, 0.3, 0.0, 2.0];
        let mut v = [-1.0, -0.5, 0.2, -3.0, -0.001, 0.0, 0.0, -40.0];
        let xi = [0.3, -1.2, 0.0, 2.5, -0.4, 1.0, -3.0, 0.1];
        let mut tally = LaneTally::default();
        let mut impacts = [0u64; 8];
        for step in 0..3 {
            let before = (x, v);
            scheme.step_lanes(&mut x, &mut v, &xi, &mut tally);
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
        assert_eq!(tally.impacts, impacts);
        assert!(impacts.iter().sum::<u64>() >= 3);
    }
}
