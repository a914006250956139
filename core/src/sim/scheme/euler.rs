//! Euler-Maruyama with the impact located inside the step.

use super::{check_chatter, check_dt, impact, Chatter, Scheme, State, Step};
use crate::error::Error;
use crate::model::Params;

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
    /// As [`Splitting::new`](super::Splitting::new).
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
    type LaneState<const L: usize> = ();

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
