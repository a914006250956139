//! Euler-Maruyama with the impact located inside the step.

use super::{check_chatter, check_dt, walls_of, Chatter, Scheme, State, Step};
use crate::error::Error;
use crate::model::Params;
use crate::sim::impact::{Below, Crossed, Wall, Walls};

/// Euler-Maruyama with the impact located inside the step: the baseline most users
/// write. If `x + v h` lies beyond a stop at `x_s`, the crossing fraction
/// `theta = (x - x_s) / (x - x_new)` is found by linear interpolation, the velocity there
/// is interpolated, reflected with `-r` ([`Wall::impact`]), and the rest of the step's
/// velocity increment is applied after the impact, with the mass flying freely from the
/// stop for `(1 - theta) h`.
///
/// Unstable for light damping: its step has determinant `1 - b h + omega^2 h^2`, so the
/// energy grows once `h > b / omega^2` (docs/theory.md, section 5).
#[derive(Debug, Clone, Copy)]
pub struct Euler<W: Walls = Below> {
    dt: f64,
    a: f64,
    b: f64,
    c: f64,
    walls: W,
    noise: f64,
    stick_speed: f64,
}

impl Euler {
    /// The scheme for `params` (one stop below the mass) with step `dt`.
    ///
    /// # Errors
    /// As [`Splitting::with_walls`](super::Splitting::with_walls).
    pub fn new(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
        Self::with_walls(params, dt, chatter)
    }
}

impl<W: Walls> Euler<W> {
    /// The scheme for `params`, whose stops have the shape `W`, with step `dt`.
    ///
    /// # Errors
    /// As [`Splitting::with_walls`](super::Splitting::with_walls).
    pub fn with_walls(params: &Params, dt: f64, chatter: Chatter) -> Result<Self, Error> {
        let walls = walls_of::<W>(params)?;
        let dt = check_dt(dt)?;
        let chatter = check_chatter(chatter)?;
        let f = params.f_eff();
        Ok(Euler {
            dt,
            a: params.a(),
            b: params.b_eff(),
            c: params.c_eff(),
            walls,
            noise: f * libm::sqrt(dt),
            stick_speed: chatter.factor * f * libm::sqrt(dt),
        })
    }
}

impl<W: Walls> Euler<W> {
    /// The rest of a step whose flight to `x_new` crossed `wall`: the impact located
    /// by linear interpolation, the velocity increment `dv` split around it.
    #[inline]
    fn located<const UPPER: bool>(
        &self,
        wall: Wall<UPPER>,
        s: &mut State,
        x_new: f64,
        dv: f64,
        step: &mut Step,
    ) {
        let theta = (s.x - wall.at()) / (s.x - x_new);
        let v_hit = s.v + theta * dv;
        let toward = if UPPER { v_hit > 0.0 } else { v_hit < 0.0 };
        if !toward {
            // The interpolated velocity already points away: a grazing touch.
            s.x = wall.at();
            s.v = v_hit + (1.0 - theta) * dv;
            return;
        }
        let mut at_stop = State {
            x: wall.at(),
            v: v_hit,
        };
        wall.impact(&mut at_stop, wall.at(), self.stick_speed, step);
        let rest = 1.0 - theta;
        s.x = self.walls.clamp(wall.at() + at_stop.v * rest * self.dt);
        s.v = at_stop.v + rest * dv;
    }
}

impl<W: Walls> Scheme for Euler<W> {
    const NAME: &'static str = "euler";
    type LaneState<const L: usize> = ();

    #[inline]
    fn step(&self, s: &mut State, xi: f64) -> Step {
        let mut step = Step::default();
        let accel = -s.x * (self.a + self.c * s.x * s.x) - self.b * s.v;
        let dv = accel * self.dt + self.noise * xi;
        let x_new = s.x + s.v * self.dt;
        match self.walls.crossed(x_new) {
            Crossed::No => {
                s.x = x_new;
                s.v += dv;
            }
            Crossed::Lower(wall) => self.located(wall, s, x_new, dv, &mut step),
            Crossed::Upper(wall) => self.located(wall, s, x_new, dv, &mut step),
        }
        step
    }

    fn dt(&self) -> f64 {
        self.dt
    }
}
