//! The impact rule, in one place: what a stop does to a free flight that crosses it,
//! for every shape of scene (one stop below or above, two, none).
//!
//! A free flight over a sub-step that would carry the mass to `x_f` beyond a wall at
//! `x_s` is the exact flight with restitution (eq. 2): the mass reaches the wall inside
//! the sub-step and leaves with `-r v`, so it ends at `x_s + r (x_s - x_f)` with velocity
//! `-r v`; or, when that outgoing speed is below the chatter threshold, at rest on the
//! wall ([`Chatter`](super::Chatter)). Between two stops the rebound may carry it past
//! the other wall within the same sub-step: it bounces there too, and after
//! [`MAX_BOUNCES`] bounces in one sub-step it is left at rest on the wall it is beyond
//! (the same chatter limit: a flight that long between walls this close cannot be
//! resolved by the step).
//!
//! Each shape is a type, so that a scheme's loop is compiled for the walls it has and a
//! scene pays only for those: a one-stop loop tests one wall, a stop-free one none.

use super::scheme::{State, Step};
use crate::model::{Shape, Stop, Stops};

/// Most bounces within one free-flight sub-step (two stops only).
pub const MAX_BOUNCES: usize = 2;

/// Most impacts one path can make in one step of a scheme: two free-flight sub-steps.
pub const MAX_STEP_IMPACTS: usize = 2 * MAX_BOUNCES;

/// One wall: a lower one (`UPPER = false`: the mass lives above it) or an upper one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall<const UPPER: bool> {
    at: f64,
    r: f64,
}

/// The wall below the mass.
pub type LowerWall = Wall<false>;
/// The wall above the mass.
pub type UpperWall = Wall<true>;

impl<const UPPER: bool> Wall<UPPER> {
    fn of(stop: Stop) -> Self {
        Wall {
            at: stop.position(),
            r: stop.r(),
        }
    }

    /// Where the wall is.
    #[inline(always)]
    pub fn at(&self) -> f64 {
        self.at
    }

    /// Its restitution.
    #[inline(always)]
    pub fn r(&self) -> f64 {
        self.r
    }

    /// Whether `x` lies beyond the wall (a NaN does: the run's check then catches it).
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn beyond(&self, x: f64) -> bool {
        if UPPER {
            !(x <= self.at)
        } else {
            !(x >= self.at)
        }
    }

    /// Where a flight to `x` beyond the wall ends after the rebound.
    #[inline(always)]
    pub fn reflected(&self, x: f64) -> f64 {
        self.at + self.r * (self.at - x)
    }

    /// The velocity that leaves the wall at speed `speed`.
    #[inline(always)]
    pub fn away(&self, speed: f64) -> f64 {
        if UPPER {
            -speed
        } else {
            speed
        }
    }

    /// The impact of a flight to `flown`, beyond the wall, at velocity `s.v`.
    #[inline]
    pub fn impact(&self, s: &mut State, flown: f64, stick_speed: f64, step: &mut Step) {
        let speed = libm::fabs(s.v);
        let out = self.r * speed;
        if out < stick_speed {
            s.x = self.at;
            s.v = 0.0;
            step.record(speed, true);
        } else {
            s.x = self.reflected(flown);
            s.v = self.away(out);
            step.record(speed, false);
        }
    }
}

/// All ones where `flag`, else zero.
#[inline(always)]
pub(crate) fn mask(flag: bool) -> u64 {
    u64::from(flag).wrapping_neg()
}

/// `a` where `m` is all ones, `b` where it is zero.
#[inline(always)]
pub(crate) fn select(m: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}

/// One lane's free flight computed without branches ([`Walls::fly_lane`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneFlight {
    /// Where it ends.
    pub x: f64,
    /// Its velocity there.
    pub v: f64,
    /// All ones where it crossed a wall.
    pub crossed: u64,
    /// All ones where it crossed one and rests on it.
    pub stuck: u64,
    /// Its incoming speed (read only where it crossed).
    pub speed: f64,
}

/// The wall a flight crossed, if any.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crossed {
    /// None.
    No,
    /// The lower wall.
    Lower(LowerWall),
    /// The upper wall.
    Upper(UpperWall),
}

/// The walls of a scene's shape, as a scheme's loop meets them.
pub trait Walls: Copy + core::fmt::Debug + Send + Sync {
    /// The shape.
    const SHAPE: Shape;
    /// Whether a flight may bounce more than once (between two walls): then a lockstep
    /// step checks each lane after [`Walls::fly_lane`].
    const REBOUNDS: bool = false;
    /// The walls of `stops`, when they have this shape.
    fn of(stops: &Stops) -> Option<Self>;
    /// Whether `x` lies between the walls.
    fn inside(&self, x: f64) -> bool;
    /// The wall `x` lies beyond, if any.
    fn crossed(&self, x: f64) -> Crossed;
    /// `x` moved onto the wall it lies beyond, if any.
    fn clamp(&self, x: f64) -> f64;
    /// The free flight of `s` to `flown`: `s.x = flown` inside, else the impacts.
    fn fly(&self, s: &mut State, flown: f64, stick_speed: f64, step: &mut Step);
    /// The free flight of a lane at velocity `v` to `flown` with at most one bounce,
    /// both outcomes computed and one selected by masks: bit for bit [`Walls::fly`]
    /// wherever that makes at most one bounce.
    fn fly_lane(&self, v: f64, flown: f64, stick_speed: f64) -> LaneFlight;
}

/// The one-bounce flight of a lane at a wall `(at, r)` chosen by mask (`away` the
/// outgoing velocity's sign: `+1` from a lower wall).
#[inline(always)]
fn bounce_lane(
    crossed: u64,
    (at, r, away): (f64, f64, u64),
    v: f64,
    flown: f64,
    stick_speed: f64,
) -> LaneFlight {
    let speed = f64::from_bits(v.to_bits() & !(1 << 63));
    let outgoing = r * speed;
    let rests = mask(outgoing < stick_speed);
    let leaving = select(away, outgoing, -outgoing);
    LaneFlight {
        x: select(crossed, select(rests, at, at + r * (at - flown)), flown),
        v: select(crossed, select(rests, 0.0, leaving), v),
        crossed,
        stuck: crossed & rests,
        speed,
    }
}

/// One wall's [`Walls`] parts.
macro_rules! one_wall {
    ($shape:ident, $get:ident, $kind:ident, $away:expr) => {
        impl Walls for $shape {
            const SHAPE: Shape = Shape::$kind;
            fn of(stops: &Stops) -> Option<Self> {
                let stop = stops.$get().filter(|_| stops.shape() == Self::SHAPE)?;
                Some($shape(Wall::of(stop)))
            }
            #[inline(always)]
            fn inside(&self, x: f64) -> bool {
                !self.0.beyond(x)
            }
            #[inline(always)]
            fn crossed(&self, x: f64) -> Crossed {
                if self.0.beyond(x) {
                    Crossed::$kind(self.0)
                } else {
                    Crossed::No
                }
            }
            #[inline(always)]
            fn clamp(&self, x: f64) -> f64 {
                if self.0.beyond(x) {
                    self.0.at
                } else {
                    x
                }
            }
            #[inline(always)]
            fn fly(&self, s: &mut State, flown: f64, stick_speed: f64, step: &mut Step) {
                if self.0.beyond(flown) {
                    self.0.impact(s, flown, stick_speed, step);
                } else {
                    s.x = flown;
                }
            }
            #[inline(always)]
            fn fly_lane(&self, v: f64, flown: f64, stick_speed: f64) -> LaneFlight {
                let crossed = mask(self.0.beyond(flown));
                let wall = (self.0.at, self.0.r, mask($away));
                bounce_lane(crossed, wall, v, flown, stick_speed)
            }
        }
    };
}

/// The paper's shape: one stop below the mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Below(pub LowerWall);
/// One stop above the mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Above(pub UpperWall);
/// A stop below and one above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Between(pub LowerWall, pub UpperWall);
/// No stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unbounded;

one_wall!(Below, lower, Lower, true);
one_wall!(Above, upper, Upper, false);

impl Walls for Between {
    const SHAPE: Shape = Shape::Both;
    const REBOUNDS: bool = true;
    fn of(stops: &Stops) -> Option<Self> {
        let (lower, upper) = (stops.lower()?, stops.upper()?);
        Some(Between(Wall::of(lower), Wall::of(upper)))
    }
    #[inline(always)]
    fn inside(&self, x: f64) -> bool {
        !self.0.beyond(x) && !self.1.beyond(x)
    }
    #[inline(always)]
    fn crossed(&self, x: f64) -> Crossed {
        if self.0.beyond(x) {
            Crossed::Lower(self.0)
        } else if self.1.beyond(x) {
            Crossed::Upper(self.1)
        } else {
            Crossed::No
        }
    }
    #[inline(always)]
    fn clamp(&self, x: f64) -> f64 {
        match self.crossed(x) {
            Crossed::Lower(w) => w.at,
            Crossed::Upper(w) => w.at,
            Crossed::No => x,
        }
    }
    #[inline(always)]
    fn fly_lane(&self, v: f64, flown: f64, stick_speed: f64) -> LaneFlight {
        let below = mask(self.0.beyond(flown));
        let above = mask(self.1.beyond(flown)) & !below;
        let at = select(below, self.0.at, self.1.at);
        let r = select(below, self.0.r, self.1.r);
        bounce_lane(below | above, (at, r, below), v, flown, stick_speed)
    }
    #[inline]
    fn fly(&self, s: &mut State, flown: f64, stick_speed: f64, step: &mut Step) {
        let mut x = flown;
        for _ in 0..MAX_BOUNCES {
            if self.0.beyond(x) {
                self.0.impact(s, x, stick_speed, step);
            } else if self.1.beyond(x) {
                self.1.impact(s, x, stick_speed, step);
            } else {
                s.x = x;
                return;
            }
            x = s.x;
        }
        if !self.inside(x) {
            // Still beyond a wall after MAX_BOUNCES: at rest on it.
            s.x = self.clamp(x);
            s.v = 0.0;
        }
    }
}

impl Walls for Unbounded {
    const SHAPE: Shape = Shape::Free;
    fn of(stops: &Stops) -> Option<Self> {
        (stops.shape() == Self::SHAPE).then_some(Unbounded)
    }
    #[inline(always)]
    fn inside(&self, _: f64) -> bool {
        true
    }
    #[inline(always)]
    fn crossed(&self, _: f64) -> Crossed {
        Crossed::No
    }
    #[inline(always)]
    fn clamp(&self, x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn fly(&self, s: &mut State, flown: f64, _: f64, _: &mut Step) {
        s.x = flown;
    }
    #[inline(always)]
    fn fly_lane(&self, v: f64, flown: f64, _: f64) -> LaneFlight {
        LaneFlight {
            x: flown,
            v,
            crossed: 0,
            stuck: 0,
            speed: 0.0,
        }
    }
}

/// A computation written once for any shape of walls ([`for_walls`] runs it for a
/// scene's): the way a caller gets one monomorphised loop per shape.
pub trait ForWalls {
    /// What it returns.
    type Output;
    /// The computation for the walls of shape `W`.
    fn run<W: Walls + 'static>(self) -> Self::Output;
}

/// `job` run for the walls of `stops`' shape.
pub fn for_walls<F: ForWalls>(stops: &Stops, job: F) -> F::Output {
    match stops.shape() {
        Shape::Lower => job.run::<Below>(),
        Shape::Upper => job.run::<Above>(),
        Shape::Both => job.run::<Between>(),
        Shape::Free => job.run::<Unbounded>(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Params;

    fn scene(lower: Option<f64>, upper: Option<f64>) -> Params {
        Params::new(1.0, 0.1, 1.0, 1.0, 0.5, 1.0)
            .unwrap()
            .with_stops(lower, upper, Some(0.8))
            .unwrap()
    }

    #[test]
    fn a_lower_wall_reflects_with_its_restitution() {
        let w = Below::of(scene(Some(0.25), None).stops()).unwrap();
        let (mut s, mut step) = (State { x: 0.3, v: -2.0 }, Step::default());
        w.fly(&mut s, 0.15, 0.0, &mut step);
        // 0.1 past the wall, back by r = 0.5 of it; v -> -r v.
        assert_eq!((s.x, s.v, step.impacts), (0.25 + 0.5 * 0.1, 1.0, 1));
        assert_eq!(step.speeds[0], 2.0);
    }

    #[test]
    fn an_upper_wall_reflects_downward_with_its_own_restitution() {
        let w = Above::of(scene(None, Some(1.0)).stops()).unwrap();
        let (mut s, mut step) = (State { x: 0.9, v: 2.0 }, Step::default());
        w.fly(&mut s, 1.25, 0.0, &mut step);
        assert_eq!((s.x, s.v, step.impacts), (1.0 - 0.8 * 0.25, -1.6, 1));
    }

    #[test]
    fn between_close_walls_a_flight_bounces_twice_then_rests() {
        let w = Between::of(scene(Some(0.0), Some(0.1)).stops()).unwrap();
        // 0.3 below the lower wall: back to 0.15 (beyond the upper), then to 0.1 - 0.04.
        let (mut s, mut step) = (State { x: 0.05, v: -1.0 }, Step::default());
        w.fly(&mut s, -0.3, 0.0, &mut step);
        assert_eq!(step.impacts, 2);
        assert!((s.x - (0.1 - 0.8 * 0.05)).abs() < 1e-15, "{}", s.x);
        assert_eq!(s.v, -0.8 * 0.5);
        // Far enough to pass both walls twice: at rest on the last one.
        let (mut s, mut step) = (State { x: 0.05, v: -10.0 }, Step::default());
        w.fly(&mut s, -10.0, 0.0, &mut step);
        assert_eq!((step.impacts, s.v), (2, 0.0));
        assert!(w.inside(s.x));
    }

    /// The lane flight of the walls of `p` (of shape `W`) against the scalar one.
    fn lane_matches_scalar<W: Walls>(p: &Params, (x, v, flown): (f64, f64, f64), stick: f64) {
        let Some(walls) = W::of(p.stops()) else {
            return;
        };
        let (mut s, mut step) = (State { x, v }, Step::default());
        walls.fly(&mut s, flown, stick, &mut step);
        let lane = walls.fly_lane(v, flown, stick);
        assert_eq!(
            (lane.x.to_bits(), lane.v.to_bits()),
            (s.x.to_bits(), s.v.to_bits())
        );
        assert_eq!(lane.crossed != 0, step.impacts == 1);
        assert_eq!(lane.stuck != 0, step.sticks == 1);
    }

    #[test]
    fn a_lane_flight_is_the_scalar_flight_bit_for_bit() {
        let scenes = [
            scene(Some(0.0), None),
            scene(Some(0.3), None),
            scene(None, Some(-0.2)),
            scene(Some(-0.5), Some(0.5)),
            scene(None, None),
        ];
        let flights = [
            (0.1, -3.0, -0.2),
            (0.1, 2.0, 0.7),
            (-0.1, -0.01, -0.6),
            (0.0, 0.5, 0.01),
        ];
        for p in &scenes {
            for flight in flights {
                for stick in [0.0, 0.05] {
                    lane_matches_scalar::<Below>(p, flight, stick);
                    lane_matches_scalar::<Above>(p, flight, stick);
                    lane_matches_scalar::<Between>(p, flight, stick);
                    lane_matches_scalar::<Unbounded>(p, flight, stick);
                }
            }
        }
    }

    #[test]
    fn each_shape_takes_only_its_stops() {
        let paper = Params::new(1.0, 0.1, 1.0, 1.0, 0.5, 1.0).unwrap();
        assert!(Below::of(paper.stops()).is_some());
        assert!(Between::of(paper.stops()).is_none());
        assert!(Unbounded::of(scene(None, None).stops()).is_some());
        assert!(Above::of(scene(Some(0.0), Some(1.0)).stops()).is_none());
    }
}
