//! Complete elliptic integrals of the first and second kind from one
//! arithmetic-geometric mean (AGM).
//!
//! Convention: the *parameter* `m = k^2` (not the modulus `k`), and its complement
//! `m1 = 1 - m` passed separately so that callers never form `1 - m` by subtraction
//! (which loses all digits of `m1` as `m -> 1`).
//!
//! With `a0 = 1`, `b0 = sqrt(m1)`, `c0^2 = m` and the AGM steps
//! `a' = (a + b)/2`, `b' = sqrt(a b)`, `c' = (a - b)/2`:
//!
//! ```text
//! K(m) = pi / (2 AGM(1, sqrt(m1)))
//! E(m) = K(m) (1 - sum_{n>=0} 2^(n-1) c_n^2) = K(m) ((1 + m1)/2 - sum_{n>=1} 2^(n-1) c_n^2)
//! ```
//!
//! The second form of `E` avoids the cancellation in `1 - m/2` (for `m > 1/2` the
//! public function uses Legendre's relation with the complementary AGM, see
//! [`complete_elliptic`]), and every `c_n` is
//! formed as `c_{n-1}^2 / (4 a_n)` instead of the difference `(a - b)/2`, which would
//! lose all relative accuracy once `a` and `b` agree (and with it the tail sum that
//! `quarter_area_integral` needs when `m` is tiny).

use crate::error::{finite, Error};
use crate::param::Param;
use core::f64::consts::PI;

/// `K(m)` and `E(m)` together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompleteElliptic {
    /// Complete elliptic integral of the first kind, `int_0^{pi/2} dt / sqrt(1 - m sin^2 t)`.
    pub k: f64,
    /// Complete elliptic integral of the second kind, `int_0^{pi/2} sqrt(1 - m sin^2 t) dt`.
    pub e: f64,
}

/// What one AGM run yields: `K` and the tail sum `sum_{n>=1} 2^(n-1) c_n^2`, divided by
/// `m` (exactly representable as a limit when `m = 0`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Agm {
    pub k: f64,
    pub tail_over_m: f64,
}

/// The AGM stops iterating once the next half-difference `delta = (a - b)/2` is below
/// `FINISH * a` and finishes with the series
/// `AGM(a, a - 2 delta) = a - delta - delta^2/(4a) - delta^3/(4a^2) - O(21 delta^4 / (64 a^3))`,
/// whose remainder is then below `4e-17 a`: one or two square roots fewer than
/// iterating to convergence (docs/performance.md has the cost).
const FINISH: f64 = 1e-4;
/// The AGM converges quadratically; 7 steps suffice down to `m1 = 1e-300`. The cap only
/// bounds the loop.
const MAX_STEPS: usize = 16;

/// The AGM kernel. Requires `0 <= m < 1`, `m1 = 1 - m > 0` (not checked: crate-internal).
#[inline]
pub(crate) fn agm(m: f64, m1: f64) -> Agm {
    agm_run(m, m1, MAX_STEPS, true)
}

/// The AGM with at most `1 + iterations` steps, finished by the series (the default)
/// or, when `by_series` is false, after exactly that many steps by `pi / (a + b)`.
#[inline(always)]
fn agm_run(m: f64, m1: f64, iterations: usize, by_series: bool) -> Agm {
    let b0 = libm::sqrt(m1);
    let one_plus_b0 = 1.0 + b0;
    // n = 1, formed without cancellation: c1 = (1 - b0)/2 = m / (2 (1 + b0)).
    let mut a = 0.5 * one_plus_b0;
    let mut b = libm::sqrt(b0);
    let c1 = m / (2.0 * one_plus_b0);
    let mut c2 = c1 * c1;
    // s_n = c_n^2 / m, so s_1 = m / (4 (1 + b0)^2).
    let mut s = m / (4.0 * one_plus_b0 * one_plus_b0);
    let mut tail_over_m = s;
    let mut weight = 1.0;
    for _ in 0..iterations {
        // delta = c_{n+1} = (a_n - b_n)/2 = c_n^2 / (2 (a_n + b_n)), without cancellation.
        let inv_sum = 1.0 / (a + b);
        let delta = 0.5 * c2 * inv_sum;
        // s_{n+1} = s_n c_n^2 / (16 a_{n+1}^2) with a_{n+1} = (a_n + b_n)/2.
        s *= 0.25 * c2 * inv_sum * inv_sum;
        weight *= 2.0;
        tail_over_m += weight * s;
        if by_series && delta <= FINISH * a {
            let x = delta / a;
            let mean = a - delta * (1.0 + 0.25 * x * (1.0 + x));
            return Agm {
                k: 0.5 * PI / mean,
                tail_over_m,
            };
        }
        let a_next = 0.5 * (a + b);
        b = libm::sqrt(a * b);
        a = a_next;
        c2 = delta * delta;
    }
    Agm {
        k: PI / (a + b),
        tail_over_m,
    }
}

impl Agm {
    /// `E(m)` from the same run.
    #[inline]
    pub(crate) fn e(&self, m: f64, m1: f64) -> f64 {
        self.k * (0.5 * (1.0 + m1) - m * self.tail_over_m)
    }
}

/// `K(m)` and `E(m)` for `0 <= m < 1`, given `m` and `m1 = 1 - m`.
///
/// Accuracy (tests/suite/elliptic.rs against mpmath at 50 digits): within 4 ulp for
/// `m` in `[0, 0.9]`, within 8 ulp up to `m = 1 - 1e-15`.
///
/// # Errors
/// [`Error::NonFinite`] for NaN or infinite input; [`Error::OutOfRange`] when `m < 0`,
/// `m1 <= 0`, or `m + m1` differs from 1 by more than `4e-16`.
pub fn complete_elliptic(m: f64, m1: f64) -> Result<CompleteElliptic, Error> {
    check_parameter(m, m1)?;
    Ok(assemble(m, m1, MAX_STEPS, true))
}

/// `K` and `E` from the AGM runs of `m` (and of `m1` where `m > 1/2`).
#[inline(always)]
fn assemble(m: f64, m1: f64, iterations: usize, by_series: bool) -> CompleteElliptic {
    let run = agm_run(m, m1, iterations, by_series);
    let e = if m <= 0.5 {
        run.e(m, m1)
    } else {
        // Near m = 1 the sum form subtracts numbers close to 1/2. Legendre's relation
        // E K' + E' K - K K' = pi/2 with K' - E' = K' m1 (1/2 + T') from the
        // complementary AGM gives E = pi / (2 K') + K m1 (1/2 + T'): positive terms only.
        let complement = agm_run(m1, m, iterations, by_series);
        PI / (2.0 * complement.k) + run.k * m1 * (0.5 + complement.tail_over_m)
    };
    CompleteElliptic { k: run.k, e }
}

/// The checks of [`complete_elliptic`] on `m` and `m1`.
fn check_parameter(m: f64, m1: f64) -> Result<(), Error> {
    finite(Param::EllipticM, m)?;
    finite(Param::EllipticM1, m1)?;
    if !(0.0..1.0).contains(&m) {
        return Err(Error::OutOfRange {
            param: Param::EllipticM,
            allowed: "[0, 1)",
        });
    }
    if !(m1 > 0.0 && m1 <= 1.0) || libm::fabs((m + m1) - 1.0) > 4e-16 {
        return Err(Error::OutOfRange {
            param: Param::EllipticM1,
            allowed: "(0, 1] with m + m1 = 1",
        });
    }
    Ok(())
}

/// [`complete_elliptic`] with exactly `steps` AGM steps and no finishing series: what
/// each step buys, for the table of error against cost in `vibro bench` (the default
/// needs three to five steps and the series).
///
/// # Errors
/// As [`complete_elliptic`]; [`Error::OutOfRange`] for `steps` outside `[1, 16]`.
pub fn complete_elliptic_steps(m: f64, m1: f64, steps: usize) -> Result<CompleteElliptic, Error> {
    if !(1..=MAX_STEPS).contains(&steps) {
        return Err(Error::OutOfRange {
            param: Param::Steps,
            allowed: "[1, 16]",
        });
    }
    check_parameter(m, m1)?;
    Ok(assemble(m, m1, steps - 1, false))
}

/// `J(m) = int_0^{pi/2} sin^2 t sqrt(1 - m sin^2 t) dt` for `0 <= m <= 1/2`, given
/// `m1 = 1 - m` and `w = 1 - 2m`, all from the caller's stable forms.
///
/// The textbook closed form `((2m - 1) E + m1 K) / (3m)` cancels as `m -> 0`. With
/// `E = K ((1 + m1)/2 - m T)` (`T`: the AGM tail over `m`) it becomes
/// `K (1/2 - m/3 + w T / 3)`, a sum of non-negative terms on `[0, 1/2]`.
#[inline]
pub(crate) fn quarter_area_integral(run: &Agm, m: f64, w: f64) -> f64 {
    run.k * (0.5 - m / 3.0 + w * run.tail_over_m / 3.0)
}
