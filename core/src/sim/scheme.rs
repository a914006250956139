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

/// What one step did on each of `L` lanes, in two impact slots (one per free-flight
/// sub-step of the splitting scheme). Flags are lane masks, all ones or zero, so that
/// the step can set them without branches. Only the lanes that
/// [`Scheme::step_lanes`] reports as hit are read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneSteps<const L: usize> {
    /// `hit[j][k]`: lane `k` had an impact in slot `j`.
    pub hit: [[u64; L]; 2],
    /// `stuck[j][k]`: that impact left the lane at rest (the [`Chatter`] rule).
    pub stuck: [[u64; L]; 2],
    /// `speeds[j][k]`: the incoming speed of that impact (meaningless where not hit).
    pub speeds: [[f64; L]; 2],
}

impl<const L: usize> Default for LaneSteps<L> {
    fn default() -> Self {
        LaneSteps {
            hit: [[0; L]; 2],
            stuck: [[0; L]; 2],
            speeds: [[0.0; L]; 2],
        }
    }
}

impl<const L: usize> LaneSteps<L> {
    /// Impacts of lane `k` in this step.
    #[inline]
    pub fn impacts(&self, k: usize) -> u64 {
        (self.hit[0][k] & 1) + (self.hit[1][k] & 1)
    }

    /// Impacts of lane `k` that left it at rest.
    #[inline]
    pub fn sticks(&self, k: usize) -> u64 {
        (self.stuck[0][k] & 1) + (self.stuck[1][k] & 1)
    }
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
    /// each, exactly as [`Scheme::step`] would one by one; returns the lanes that had
    /// an impact (bit `k` for lane `k`), so that a caller visits only those. Schemes
    /// override it with a form the compiler can vectorise.
    #[inline(always)]
    fn step_lanes<const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        out: &mut LaneSteps<L>,
    ) -> u64 {
        let mut hit = 0;
        for k in 0..L {
            let mut s = State { x: x[k], v: v[k] };
            let step = self.step(&mut s, xi[k]);
            (x[k], v[k]) = (s.x, s.v);
            for j in 0..2 {
                out.hit[j][k] = mask(j < usize::from(step.impacts));
                out.stuck[j][k] = mask(j < usize::from(step.sticks));
                out.speeds[j][k] = step.speeds[j];
            }
            hit |= u64::from(step.impacts > 0) << k;
        }
        hit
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
        s.v -= self.half_dt * s.x * (self.a + self.c * s.x * s.x);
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
    /// The constants of the step.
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
        out: &mut LaneSteps<L>,
    ) -> u64 {
        self.kick_lanes(x, v);
        self.drift_lanes(x, v, 0, out);
        for k in 0..L {
            v[k] = self.damping * v[k] + self.noise * xi[k];
        }
        self.drift_lanes(x, v, 1, out);
        self.kick_lanes(x, v);
        let mut hit = 0;
        for k in 0..L {
            hit |= ((out.hit[0][k] | out.hit[1][k]) & 1) << k;
        }
        hit
    }
}

impl Splitting {
    #[inline(always)]
    fn kick_lanes<const L: usize>(&self, x: &[f64; L], v: &mut [f64; L]) {
        for k in 0..L {
            v[k] -= self.half_dt * x[k] * (self.a + self.c * x[k] * x[k]);
        }
    }

    /// The A sub-step on every lane, recording impacts in slot `slot`: both outcomes
    /// computed and selected by masks (as [`impact`] does with branches, bit for bit).
    #[inline(always)]
    fn drift_lanes<const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        slot: usize,
        out: &mut LaneSteps<L>,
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
            out.hit[slot][k] = crossed;
            out.stuck[slot][k] = crossed & rests;
            out.speeds[slot][k] = speed;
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
/// energy grows once `h > b / omega^2` (physics notes, section 5).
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
