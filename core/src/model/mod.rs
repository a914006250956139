//! The scene: the model of the seed paper, eqs. 1-4, with its stops anywhere:
//!
//! ```text
//! x'' + a x + b x' + c x^3 = f xi(t),   x_lo < x < x_hi   (free flight)
//! x'(t*+) = -r x'(t*-)                  at x = x_lo       (impact, 0 < r <= 1)
//! x'(t*+) = -r_hi x'(t*-)               at x = x_hi
//! ```
//!
//! The paper's scene is `x_lo = 0`, no upper stop, `a > 0`: what [`Params::new`]
//! builds. [`Params::with_stops`] places the stops elsewhere, or removes them; `a <= 0`
//! (with `c > 0`) is the double well `U = a x^2/2 + c x^4/4`, minima at
//! `+-sqrt(-a/c)`. The energy is `H = v^2/2 + U(x)` for every `a`.
//!
//! Section 4 of the paper replaces `b, c, f` by `eps b, eps c, sqrt(eps) f`. [`Params`]
//! keeps what the user gave and the effective coefficients
//! `b_e = eps b`, `c_e = eps c`, `f_e = sqrt(eps) f` that every formula uses.

mod stops;

pub use stops::{Shape, Stop, Stops};

use crate::error::{finite, Error};
use crate::param::Param;

/// Validated model parameters. Construct with [`Params::new`]; after that every value
/// is finite and in range, so hot loops need no checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    a: f64,
    b: f64,
    c: f64,
    f: f64,
    r: f64,
    eps: f64,
    b_eff: f64,
    c_eff: f64,
    f_eff: f64,
    stops: Stops,
}

impl Params {
    /// The paper's Figs 2(a)/3(a) setting: `a = b = c = 1`, `f = 1`, `r = 0.9`, `eps = 0.01`.
    pub const PAPER_DEFAULT: (f64, f64, f64, f64, f64, f64) = (1.0, 1.0, 1.0, 1.0, 0.9, 0.01);

    /// Validates `a, b, c, f, r, eps` and forms the effective coefficients.
    ///
    /// `b = 0` (impact damping only) and `c = 0` (linear restoring force) are valid.
    ///
    /// # Errors
    /// [`Error::NonFinite`] naming the first non-finite parameter;
    /// [`Error::OutOfRange`] for `r` outside `(0, 1]`, `b < 0`, `f <= 0`, `eps <= 0`, or
    /// effective coefficients that overflow or underflow;
    /// [`Error::Unsupported`] for `c < 0` (softening), or `a <= 0` without `c > 0` (no
    /// well to confine the mass).
    pub fn new(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> Result<Self, Error> {
        for (name, value) in [
            (Param::A, a),
            (Param::B, b),
            (Param::C, c),
            (Param::F, f),
            (Param::R, r),
            (Param::Eps, eps),
        ] {
            finite(name, value)?;
        }
        if c < 0.0 {
            return Err(Error::Unsupported {
                param: Param::C,
                reason: "c < 0 (softening cubic stiffness) is not supported yet; use c >= 0",
            });
        }
        if a <= 0.0 && c == 0.0 {
            return Err(Error::Unsupported {
                param: Param::A,
                reason: "a <= 0 needs c > 0 (a double well); with c = 0 nothing confines the mass",
            });
        }
        if b < 0.0 {
            return Err(Error::OutOfRange {
                param: Param::B,
                allowed: "[0, inf)",
            });
        }
        if f <= 0.0 {
            return Err(Error::OutOfRange {
                param: Param::F,
                allowed: "(0, inf)",
            });
        }
        if !(r > 0.0 && r <= 1.0) {
            return Err(Error::OutOfRange {
                param: Param::R,
                allowed: "(0, 1]",
            });
        }
        if eps <= 0.0 {
            return Err(Error::OutOfRange {
                param: Param::Eps,
                allowed: "(0, inf)",
            });
        }
        let b_eff = eps * b;
        let c_eff = eps * c;
        let f_eff = libm::sqrt(eps) * f;
        let f2 = f_eff * f_eff;
        if !(b_eff.is_finite() && c_eff.is_finite() && f2.is_finite() && f2 >= f64::MIN_POSITIVE) {
            return Err(Error::OutOfRange {
                param: Param::Eps,
                allowed: "a range where eps*b, eps*c and eps*f^2 are normal binary64 numbers",
            });
        }
        Ok(Params {
            a,
            b,
            c,
            f,
            r,
            eps,
            b_eff,
            c_eff,
            f_eff,
            stops: Stops::paper(r),
        })
    }

    /// The same model with its stops moved: `lower` and `upper` positions (`None`: no
    /// such stop), the lower one with restitution [`Params::r`], the upper one with
    /// `upper_r` (`None`: the same `r`).
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] naming the stop or its restitution
    /// (`(0, 1]`), or the upper stop when it does not lie above the lower one.
    pub fn with_stops(
        self,
        lower: Option<f64>,
        upper: Option<f64>,
        upper_r: Option<f64>,
    ) -> Result<Self, Error> {
        let lower = lower
            .map(|x| Stop::new(x, self.r, (Param::Stop, Param::R)))
            .transpose()?;
        let r_param = if upper_r.is_some() {
            Param::UpperR
        } else {
            Param::R
        };
        let upper_r = upper_r.unwrap_or(self.r);
        let upper = upper
            .map(|x| Stop::new(x, upper_r, (Param::UpperStop, r_param)))
            .transpose()?;
        if upper.is_none() {
            Stop::new(0.0, upper_r, (Param::UpperStop, r_param))?;
        }
        Ok(Params {
            stops: Stops::new(lower, upper)?,
            ..self
        })
    }

    /// The paper's Figs 2(a)/3(a) setting (see [`Params::PAPER_DEFAULT`]).
    pub fn paper_default() -> Self {
        let (a, b, c, f, r, eps) = Self::PAPER_DEFAULT;
        // The constants are in range; the fallback keeps this free of panics anyway.
        Self::new(a, b, c, f, r, eps).unwrap_or(Params {
            a,
            b,
            c,
            f,
            r,
            eps,
            b_eff: eps * b,
            c_eff: eps * c,
            f_eff: libm::sqrt(eps) * f,
            stops: Stops::paper(r),
        })
    }

    /// Linear stiffness `a` (not scaled by `eps`).
    pub fn a(&self) -> f64 {
        self.a
    }
    /// `b` as given (before scaling).
    pub fn b(&self) -> f64 {
        self.b
    }
    /// `c` as given (before scaling).
    pub fn c(&self) -> f64 {
        self.c
    }
    /// `f` as given (before scaling).
    pub fn f(&self) -> f64 {
        self.f
    }
    /// Restitution coefficient `r` in `(0, 1]`: the lower stop's (and the upper one's
    /// unless it has its own).
    pub fn r(&self) -> f64 {
        self.r
    }
    /// The stops of the scene.
    pub fn stops(&self) -> &Stops {
        &self.stops
    }
    /// Whether this is the paper's scene: one stop, at the spring's equilibrium `x = 0`
    /// of a single well (`a > 0`), the mass above it.
    pub fn is_paper_scene(&self) -> bool {
        self.a > 0.0 && self.stops == Stops::paper(self.r)
    }
    /// A frequency scale of the potential: `sqrt(a)` for a single well, the wells'
    /// `sqrt(-2a)` for a double well, and `c_e^(1/4)` (the quartic oscillator's at unit
    /// amplitude) for `a = 0`. Sizes runs and domains, never a result.
    pub fn frequency_scale(&self) -> f64 {
        if self.a > 0.0 {
            libm::sqrt(self.a)
        } else if self.a < 0.0 {
            libm::sqrt(-2.0 * self.a)
        } else {
            libm::sqrt(libm::sqrt(self.c_eff))
        }
    }
    /// The lowest energy the mass can have: the least `U` over the domain between the
    /// stops (0 in the paper's scene; `-a^2 / (4 c_e)` in a double well whose minimum
    /// lies inside; `U` at a stop that keeps the mass from the bottom).
    pub fn energy_floor(&self) -> f64 {
        let lowest = self.stops.clamp(0.0);
        let well = if self.a < 0.0 {
            let bottom = libm::sqrt(-self.a / self.c_eff);
            // The double well's two minima, each moved into the domain.
            let u = |x: f64| self.potential(self.stops.clamp(x));
            u(bottom).min(u(-bottom))
        } else {
            f64::INFINITY
        };
        self.potential(lowest).min(well)
    }

    /// The displacements of the domain where `U(x) <= h` (the outer turning points at
    /// `h`, clipped by the stops); `h` at least [`Params::energy_floor`].
    pub fn displacement_range(&self, h: f64) -> (f64, f64) {
        let amplitude = libm::sqrt(self.amplitude_sq(h));
        let (lo, hi) = self.stops.domain();
        ((-amplitude).max(lo), amplitude.min(hi))
    }

    /// Whether the potential is a double well (`a < 0`, `c > 0`).
    pub fn is_double_well(&self) -> bool {
        self.a < 0.0
    }
    /// The bottom of the potential inside the domain: the right well's minimum
    /// `sqrt(-a/c)` of a double well, else `x = 0`, moved onto the nearest stop where
    /// it lies beyond one. Where a path starts.
    pub fn rest_point(&self) -> f64 {
        let bottom = if self.a < 0.0 {
            libm::sqrt(-self.a / self.c_eff)
        } else {
            0.0
        };
        self.stops.clamp(bottom)
    }
    /// The paper's scale `eps`.
    pub fn eps(&self) -> f64 {
        self.eps
    }
    /// Effective damping `b_e = eps b`.
    pub fn b_eff(&self) -> f64 {
        self.b_eff
    }
    /// Effective cubic stiffness `c_e = eps c`.
    pub fn c_eff(&self) -> f64 {
        self.c_eff
    }
    /// Effective noise intensity `f_e = sqrt(eps) f`.
    pub fn f_eff(&self) -> f64 {
        self.f_eff
    }

    /// Potential `U(x) = a x^2/2 + c_e x^4/4` (eq. 13).
    #[inline]
    pub fn potential(&self, x: f64) -> f64 {
        let x2 = x * x;
        x2 * (0.5 * self.a + 0.25 * self.c_eff * x2)
    }

    /// Energy `H = v^2/2 + U(x)` (eq. 12).
    #[inline]
    pub fn energy(&self, x: f64, v: f64) -> f64 {
        0.5 * v * v + self.potential(x)
    }

    /// Squared amplitude `A^2` with `U(A) = H` (eq. 23; the outer turning point of a
    /// double well), in the form `4H / (a + sqrt(a^2 + 4 c_e H))` that does not cancel
    /// for small `c_e H` (for `a < 0`, `(sqrt(a^2 + 4 c_e H) - a) / c_e`), with
    /// the factor `4 / (...)` formed first (and `hypot` for the root at huge `c_e H`) so
    /// that no intermediate overflows for any finite `H` (the result is `inf` only
    /// where `A^2` itself is).
    /// Requires `H >= 0` (`H >= -a^2 / (4 c_e)` for a double well).
    #[inline]
    pub fn amplitude_sq(&self, h: f64) -> f64 {
        let a = self.a;
        if a < 0.0 {
            let root = libm::sqrt((a * a + 4.0 * self.c_eff * h).max(0.0));
            return (root - a) / self.c_eff;
        }
        let four_ch = 4.0 * self.c_eff * h;
        // hypot only where a^2 + 4 c H would overflow: it costs several times sqrt.
        let root = if four_ch < 1e300 {
            libm::sqrt(a * a + four_ch)
        } else {
            libm::hypot(a, 2.0 * libm::sqrt(self.c_eff) * libm::sqrt(h))
        };
        h * (4.0 / (a + root))
    }
}
