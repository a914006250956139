//! The exact scalings that reduce the model to a few numbers, and the domain they fix
//! (docs/theory.md, "The exact stationary law").
//!
//! With `tau = w t` and `x = s X`, the free flight
//! `x'' + a x + b_e x' + c_e x^3 = f_e xi(t)` becomes
//!
//! ```text
//! X'' + beta X' + alpha X + gamma X^3 = sigma xi(tau),
//! beta = b_e / w,   alpha = a / w^2,   gamma = c_e s^2 / w^2,   sigma = f_e w^(-3/2) / s,
//! ```
//!
//! with `w` the scene's frequency scale (`sqrt(a)` for a single well, so `alpha = 1`;
//! `sqrt(-2a)` for a double well, `alpha = -1/2`; `c_e^(1/4)` for `a = 0`), and the
//! impact law `X' -> -r X'` at each stop unchanged. `s` is chosen so that the energy
//! scale `sigma^2 / (2 beta + 4 sum_stops (1 - r) / pi)` is 1: the mean energy of the
//! linear oscillator with the paper's loss factor (eq. 20) for each stop, an
//! over-estimate of the exact one for `r < 1`, so a domain sized on it is safe.
//! Energies scale by `s^2 w^2`, times by `1 / w`, velocities by `w s`.

use vibro_core::model::Stop;
use vibro_core::Params;

/// Energies beyond which the solver's domain ends, in units of the energy scale: the
/// Gibbs weight there is `exp(-22) ~ 3e-10`, below every tolerance the solver accepts.
pub(crate) const ENERGY_SPAN: f64 = 22.0;

/// One end of the displacement domain: a stop, or where the Gibbs weight has fallen
/// below the domain's truncation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Edge {
    /// Its position `X`.
    pub at: f64,
    /// The stop's restitution, or `None` for a far edge.
    pub wall: Option<f64>,
}

/// The reduced model and its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scaling {
    /// Displacement unit `s`.
    pub length: f64,
    /// Time rate `w`.
    pub rate: f64,
    /// Energy unit `s^2 w^2`.
    pub energy: f64,
    /// Reduced damping `beta`.
    pub beta: f64,
    /// Reduced linear stiffness `alpha = a / w^2` (1 for a single well).
    pub alpha: f64,
    /// Reduced cubic stiffness `gamma`.
    pub gamma: f64,
    /// Reduced noise intensity `sigma`.
    pub sigma: f64,
    /// The lowest reduced potential on the domain (0 in the paper's scene): the Gibbs
    /// weights are `exp(-(U - floor))`, so that no well deep in energy scales overflows.
    pub floor: f64,
    /// The lower end of the domain.
    pub lower: Edge,
    /// The upper end.
    pub upper: Edge,
    /// Whether the domain's energies hold both wells of a double well apart: its
    /// barrier above the span ([`Scaling::barrier`]).
    pub separated: bool,
}

impl Scaling {
    /// The reduction of `params`. A stop beyond the reach of the domain is no wall and
    /// takes no part in the energy scale either: its loss term would shrink the scale,
    /// and with it the domain, below the law's extent.
    pub fn new(params: &Params) -> Self {
        let scaling = Self::with_losses(params, |_| true);
        let walls = [scaling.lower.wall.is_some(), scaling.upper.wall.is_some()];
        let stops = [
            params.stops().lower().is_some(),
            params.stops().upper().is_some(),
        ];
        if walls == stops {
            return scaling;
        }
        let [lower_wall, upper_wall] = walls;
        let upper = params.stops().upper();
        Self::with_losses(params, |stop| {
            if Some(stop) == upper {
                upper_wall
            } else {
                lower_wall
            }
        })
    }

    /// The reduction with the loss terms of the stops `counted` selects.
    fn with_losses(params: &Params, counted: impl Fn(Stop) -> bool) -> Self {
        let a = params.a();
        let (w2, alpha, sigma_unscaled) = if a > 0.0 {
            (a, 1.0, params.f_eff() * a.powf(-0.75))
        } else {
            let w = params.frequency_scale();
            (w * w, a / (w * w), params.f_eff() * w.powf(-1.5))
        };
        let rate = w2.sqrt();
        let beta = params.b_eff() / rate;
        let impacts = (params.stops().iter().filter(|&s| counted(s))).fold(0.0, |sum, stop| {
            sum + 4.0 * (1.0 - stop.r()) / core::f64::consts::PI
        });
        let loss = 2.0 * beta + impacts;
        let length = sigma_unscaled / loss.sqrt();
        let mut scaling = Scaling {
            length,
            rate,
            energy: length * length * w2,
            beta,
            alpha,
            gamma: params.c_eff() * length * length / w2,
            sigma: sigma_unscaled / length,
            floor: 0.0,
            lower: Edge {
                at: f64::NEG_INFINITY,
                wall: None,
            },
            upper: Edge {
                at: f64::INFINITY,
                wall: None,
            },
            separated: false,
        };
        scaling.place_edges(params);
        scaling
    }

    /// The domain's ends from the stops: each stop within reach of the energy span is a
    /// wall; beyond it, and where there is none, the far edge at the span's amplitude.
    fn place_edges(&mut self, params: &Params) {
        let stops = params.stops();
        let lower = stops.lower().map(|s| (s.position() / self.length, s.r()));
        let upper = stops.upper().map(|s| (s.position() / self.length, s.r()));
        let clamp = |x: f64| {
            let x = lower.map_or(x, |(lo, _)| x.max(lo));
            upper.map_or(x, |(hi, _)| x.min(hi))
        };
        let bottom = self.bottom();
        self.floor = [clamp(0.0), clamp(bottom), clamp(-bottom)]
            .map(|x| self.potential(x))
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        let (span_lo, span_hi) = self.span(clamp);
        self.lower = match lower {
            Some((at, r)) if at > span_lo => Edge { at, wall: Some(r) },
            _ => Edge {
                at: span_lo,
                wall: None,
            },
        };
        self.upper = match upper {
            Some((at, r)) if at < span_hi => Edge { at, wall: Some(r) },
            _ => Edge {
                at: span_hi,
                wall: None,
            },
        };
    }

    /// The displacements of energy up to [`ENERGY_SPAN`] above the floor: between the
    /// outer turning points, or, where that level lies below a double well's barrier,
    /// between the turning points of the well holding the floor (the other well, its
    /// bottom as `clamp` leaves it above the level, holds no mass the domain keeps;
    /// where it does, both wells count and [`Scaling::barrier`] says so).
    fn span(&mut self, clamp: impl Fn(f64) -> f64) -> (f64, f64) {
        let top = self.top();
        let reach = self.amplitude(top);
        if !(self.alpha < 0.0 && top < 0.0) {
            return (-reach, reach);
        }
        let (m, d) = (
            -self.alpha / self.gamma,
            (self.alpha * self.alpha + 4.0 * self.gamma * top)
                .max(0.0)
                .sqrt()
                / self.gamma,
        );
        let inner = (m - d).max(0.0).sqrt();
        let bottom = self.bottom();
        let (right, left) = (
            self.potential(clamp(bottom)),
            self.potential(clamp(-bottom)),
        );
        self.separated = right <= top && left <= top;
        if right <= left {
            (inner, reach)
        } else {
            (-reach, -inner)
        }
    }

    /// The right well's minimum: `sqrt(-alpha / gamma)` in a double well, else 0.
    fn bottom(&self) -> f64 {
        if self.alpha < 0.0 {
            (-self.alpha / self.gamma).sqrt()
        } else {
            0.0
        }
    }

    /// The bottom of the well inside the domain (the right one of a double well),
    /// moved onto the nearest end where it lies beyond one.
    pub fn rest_point(&self) -> f64 {
        self.bottom().max(self.lower.at).min(self.upper.at)
    }

    /// The height of a double well's barrier `U(0)` above the floor where both wells
    /// hold mass and the barrier rises above the domain's span (0 elsewhere: a single
    /// well, a barrier within the span, or one well cut off by a stop or the energy).
    pub fn barrier(&self) -> f64 {
        if self.separated {
            self.potential(0.0) - self.floor
        } else {
            0.0
        }
    }

    /// The reduced potential `alpha X^2 / 2 + gamma X^4 / 4`.
    pub fn potential(&self, x: f64) -> f64 {
        let x2 = x * x;
        x2 * (0.5 * self.alpha + 0.25 * self.gamma * x2)
    }

    /// The Gibbs factor of the displacement, `exp(-(U(X) - floor))`.
    pub fn gibbs(&self, x: f64) -> f64 {
        (-(self.potential(x) - self.floor)).exp()
    }

    /// The outer amplitude of the reduced energy `h`: the largest root of
    /// `potential(A) = h`, in a form without cancellation (for a single well,
    /// `4h / (alpha + sqrt(alpha^2 + 4 gamma h))`, small `gamma h` included).
    pub fn amplitude(&self, h: f64) -> f64 {
        if self.alpha > 0.0 {
            let alpha = self.alpha;
            return (4.0 * h / (alpha + (alpha * alpha + 4.0 * self.gamma * h).sqrt())).sqrt();
        }
        let root = (self.alpha * self.alpha + 4.0 * self.gamma * h)
            .max(0.0)
            .sqrt();
        ((root - self.alpha) / self.gamma).sqrt()
    }

    /// The velocity bound `v_max` of the domain: every state of reduced energy up to
    /// [`ENERGY_SPAN`] above the floor.
    pub fn v_max(&self) -> f64 {
        (2.0 * ENERGY_SPAN).sqrt()
    }

    /// The reduced energy up to which the domain holds every state.
    pub fn top(&self) -> f64 {
        self.floor + ENERGY_SPAN
    }
}
