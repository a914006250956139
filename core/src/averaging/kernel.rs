//! The universal loss kernel `G(m) = int_0^m g(mu) d mu` with
//! `g(m) = (1 - m) / ((1 - 2m)^{7/2} J(m))`, tabulated as Chebyshev series.
//!
//! `lambda(H)` (eq. 29) needs `I(H) = int_0^H u / R(u) du`. In the variable `m` of
//! eq. 25 this is `(a^{5/2} / (2c)) G(m(H))` for every `a > 0, c > 0` (see
//! [`super::Averaged`]), so one function of one variable serves every parameter set.
//! Tabulating it once per model turns each `lambda` from a quadrature (21 AGMs) into
//! one Chebyshev sum. The quadrature stays as the reference and as the fallback
//! beyond the table.
//!
//! * `m` in `[0, 1/4]`: `G(m) / m = int_0^1 g(m t) dt`, analytic with its nearest
//!   singularity at `m = 1/2`, one series of [`TERMS`] terms (relative error ~1e-18).
//! * `w = 1 - 2m` in `[2^-(j+2), 2^-(j+1)]`, `j = 0, 1, ...`: `w^{5/2} G`, which tends
//!   to a constant as `w -> 0`, one series per octave (singularity at `w = 0`, three
//!   half-widths away: relative error ~1e-17).

use crate::error::Error;
use crate::special::elliptic::{agm, quarter_area_integral};
use crate::special::quadrature::{integrate, Tolerance, GK21};
use core::f64::consts::PI;

/// Chebyshev terms per series.
pub(crate) const TERMS: usize = 24;
/// Most octaves of `w` in the table: down to `w = 2^-25 ~ 3e-8`, which covers every
/// energy up to `H ~ 2.8e11` even at `c_e = 100` (far further for softer springs);
/// beyond, adaptive quadrature takes over. The table is about 5 KiB, which matters
/// on a microcontroller's stack.
pub(crate) const MAX_OCTAVES: usize = 24;
/// Tolerance of the quadratures that fill the table.
const TOL: f64 = 2e-14;

/// `g(m)` for `0 <= m <= 1/4`.
pub(crate) fn kernel_m(m: f64) -> f64 {
    let m1 = 1.0 - m;
    let w = 1.0 - 2.0 * m;
    let j = quarter_area_integral(&agm(m, m1), m, w);
    m1 / (w * w * w * libm::sqrt(w) * j)
}

/// `w^{-7/2} k(w)` with `k(w) = (1 + w) / (4 J((1 - w)/2))`: `g(m) dm` in `w = 1 - 2m`.
pub(crate) fn kernel_w(w: f64) -> f64 {
    let m = 0.5 * (1.0 - w);
    let m1 = 0.5 * (1.0 + w);
    let j = quarter_area_integral(&agm(m, m1), m, w);
    (1.0 + w) / (4.0 * j * w * w * w * libm::sqrt(w))
}

/// A Chebyshev series on `[lo, hi]`.
#[derive(Debug, Clone, Copy)]
struct Series {
    lo: f64,
    hi: f64,
    coef: [f64; TERMS],
}

impl Series {
    const EMPTY: Series = Series {
        lo: 0.0,
        hi: 0.0,
        coef: [0.0; TERMS],
    };

    /// Interpolates `f` at the Chebyshev points of the first kind.
    fn fit<F>(lo: f64, hi: f64, mut f: F) -> Result<Self, Error>
    where
        F: FnMut(f64) -> Result<f64, Error>,
    {
        let mut values = [0.0; TERMS];
        let n = TERMS as f64;
        for (k, value) in values.iter_mut().enumerate() {
            let x = libm::cos(PI * (k as f64 + 0.5) / n);
            *value = f(0.5 * (hi + lo) + 0.5 * (hi - lo) * x)?;
        }
        let mut coef = [0.0; TERMS];
        for (j, c) in coef.iter_mut().enumerate() {
            let sum: f64 = values
                .iter()
                .enumerate()
                .map(|(k, v)| v * libm::cos(PI * j as f64 * (k as f64 + 0.5) / n))
                .sum();
            *c = 2.0 * sum / n;
        }
        coef[0] *= 0.5;
        Ok(Series { lo, hi, coef })
    }

    /// Clenshaw's recurrence.
    #[inline]
    fn eval(&self, x: f64) -> f64 {
        let t = (2.0 * x - self.lo - self.hi) / (self.hi - self.lo);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.coef[1..].iter().rev() {
            let b0 = 2.0 * t * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        t * b1 - b2 + self.coef[0]
    }
}

/// The tabulated `G`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LossKernel {
    /// `G(m) / m` on `[0, 1/4]`.
    near: Series,
    /// `G(1/4)`.
    quarter: f64,
    /// `w^{5/2} G` on the octaves `[2^-(j+2), 2^-(j+1)]` of `w`.
    octaves: [Series; MAX_OCTAVES],
    /// How many octaves are filled; below `w = 2^-(count+1)` the caller integrates.
    count: usize,
}

impl LossKernel {
    /// Tabulates `G` for `m` up to `m_max` (`w` down to `1 - 2 m_max`).
    pub(crate) fn new(w_min: f64) -> Result<Self, Error> {
        let tol = Tolerance::relative(TOL);
        let mean_over = |m: f64| {
            integrate(
                &GK21,
                |t| Ok(kernel_m(m * t)),
                0.0,
                1.0,
                tol,
                "the loss kernel",
            )
            .map(|e| e.value)
        };
        let near = Series::fit(0.0, 0.25, mean_over)?;
        let quarter = 0.25 * mean_over(0.25)?;
        let mut table = LossKernel {
            near,
            quarter,
            octaves: [Series::EMPTY; MAX_OCTAVES],
            count: 0,
        };
        // G at the top of the current octave, G(w = 1/2) = G(1/4) first.
        let mut g_hi = quarter;
        let mut hi = 0.5;
        while table.count < MAX_OCTAVES && hi > w_min {
            let lo = 0.5 * hi;
            let series = Series::fit(lo, hi, |w| {
                let rest = integrate(&GK21, |s| Ok(kernel_w(s)), w, hi, tol, "the loss kernel")?;
                Ok(w * w * libm::sqrt(w) * (g_hi + rest.value))
            })?;
            g_hi += integrate(&GK21, |s| Ok(kernel_w(s)), lo, hi, tol, "the loss kernel")?.value;
            table.octaves[table.count] = series;
            table.count += 1;
            hi = lo;
        }
        Ok(table)
    }

    /// `G(1/4)`.
    pub(crate) fn quarter(&self) -> f64 {
        self.quarter
    }

    /// `G(m) / m` for `0 <= m <= 1/4`.
    #[inline]
    pub(crate) fn mean_near(&self, m: f64) -> f64 {
        self.near.eval(m)
    }

    /// `G` at `w = 1 - 2m < 1/2`, or `None` below the table.
    #[inline]
    pub(crate) fn far(&self, w: f64) -> Option<f64> {
        let (_, exponent) = libm::frexp(w);
        // w in [2^(e-1), 2^e) lies in octave j = -e - 1 (w = 1/2 itself in octave 0).
        let j = usize::try_from(-i64::from(exponent) - 1).unwrap_or(0);
        let series = self.octaves[..self.count].get(j)?;
        Some(series.eval(w) / (w * w * libm::sqrt(w)))
    }
}
