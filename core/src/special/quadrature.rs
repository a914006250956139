//! Gauss-Kronrod quadrature from const tables, with an error estimate, and a globally
//! adaptive driver with a fixed panel budget (no allocation).
//!
//! Nodes and weights: `tests/reference/gen_gauss_kronrod.py` (mpmath, 60 digits;
//! they agree with QUADPACK's tables to all printed digits). The error estimate of
//! a panel is QUADPACK's: `resasc * min(1, (200 |K - G| / resasc)^1.5)`, floored at
//! `50 eps resabs`.

// The tables keep all 30 generated digits, as printed by the script; the compiler
// rounds them correctly to binary64.
#![allow(clippy::excessive_precision)]

use crate::error::Error;
use crate::param::Param;

/// A Gauss-Kronrod rule on `[-1, 1]`: the non-negative Kronrod nodes in descending
/// order (the last is 0), their weights, and the weights of the embedded Gauss rule
/// (whose nodes are the odd-indexed Kronrod nodes, plus 0 when the Gauss order is odd).
#[derive(Debug)]
pub struct Rule {
    /// Kronrod nodes, descending, ending with 0.
    pub nodes: &'static [f64],
    /// Kronrod weights, one per node.
    pub kronrod: &'static [f64],
    /// Gauss weights for nodes 1, 3, 5, ... (and for 0 when `center_is_gauss`).
    pub gauss: &'static [f64],
    /// Whether the centre node belongs to the Gauss rule (odd Gauss order).
    pub center_is_gauss: bool,
}

/// The 7-point Gauss rule with its 15-point Kronrod extension.
pub const GK15: Rule = Rule {
    nodes: &[
        0.991455371120812639206854697526,
        0.949107912342758524526189684048,
        0.864864423359769072789712788641,
        0.741531185599394439863864773281,
        0.586087235467691130294144838259,
        0.405845151377397166906606412077,
        0.207784955007898467600689403773,
        0.0,
    ],
    kronrod: &[
        0.022935322010529224963732008059,
        0.0630920926299785532907006631892,
        0.104790010322250183839876322542,
        0.14065325971552591874518959051,
        0.169004726639267902826583426599,
        0.190350578064785409913256402421,
        0.204432940075298892414161999235,
        0.209482141084727828012999174892,
    ],
    gauss: &[
        0.129484966168869693270611432679,
        0.279705391489276667901467771424,
        0.381830050505118944950369775489,
        0.417959183673469387755102040816,
    ],
    center_is_gauss: true,
};

/// The 10-point Gauss rule with its 21-point Kronrod extension.
pub const GK21: Rule = Rule {
    nodes: &[
        0.995657163025808080735527280689,
        0.973906528517171720077964012084,
        0.93015749135570822600120718006,
        0.865063366688984510732096688423,
        0.780817726586416897063717578345,
        0.679409568299024406234327365115,
        0.562757134668604683339000099273,
        0.433395394129247190799265943166,
        0.294392862701460198131126603104,
        0.14887433898163121088482600113,
        0.0,
    ],
    kronrod: &[
        0.0116946388673718742780643960622,
        0.0325581623079647274788189724594,
        0.0547558965743519960313813002446,
        0.0750396748109199527670431409162,
        0.0931254545836976055350654650834,
        0.109387158802297641899210590326,
        0.123491976262065851077958109831,
        0.134709217311473325928054001772,
        0.142775938577060080797094273139,
        0.147739104901338491374841515972,
        0.14944555400291690566493646839,
    ],
    gauss: &[
        0.0666713443086881375935688098933,
        0.149451349150580593145776339658,
        0.219086362515982043995534934228,
        0.269266719309996355091226921569,
        0.295524224714752870173892994651,
    ],
    center_is_gauss: false,
};

/// Largest number of nodes on one side of a rule, for the fixed scratch arrays.
const MAX_HALF: usize = 11;

/// A quadrature result with its estimated absolute error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// The integral.
    pub value: f64,
    /// Estimated absolute error of `value`.
    pub abs_error: f64,
}

/// When an adaptive integration may stop: `abs_error <= max(abs, rel * |value|)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerance {
    /// Absolute tolerance.
    pub abs: f64,
    /// Relative tolerance.
    pub rel: f64,
}

impl Tolerance {
    /// A purely relative tolerance.
    pub const fn relative(rel: f64) -> Self {
        Tolerance { abs: 0.0, rel }
    }
}

impl Rule {
    /// One panel on `[a, b]`. The integrand may fail; its error is passed on.
    pub fn panel<F>(&self, f: &mut F, a: f64, b: f64) -> Result<Estimate, Error>
    where
        F: FnMut(f64) -> Result<f64, Error>,
    {
        let center = 0.5 * (a + b);
        let half = 0.5 * (b - a);
        let last = self.nodes.len() - 1;
        let f_center = f(center)?;
        let mut res_k = f_center * self.kronrod[last];
        let mut res_g = if self.center_is_gauss {
            f_center * self.gauss[self.gauss.len() - 1]
        } else {
            0.0
        };
        let mut res_abs = libm::fabs(res_k);
        let mut left = [0.0; MAX_HALF];
        let mut right = [0.0; MAX_HALF];
        for j in 0..last {
            let dx = half * self.nodes[j];
            let f1 = f(center - dx)?;
            let f2 = f(center + dx)?;
            left[j] = f1;
            right[j] = f2;
            res_k += self.kronrod[j] * (f1 + f2);
            res_abs += self.kronrod[j] * (libm::fabs(f1) + libm::fabs(f2));
            if j % 2 == 1 {
                res_g += self.gauss[j / 2] * (f1 + f2);
            }
        }
        let mean = 0.5 * res_k;
        let mut res_asc = self.kronrod[last] * libm::fabs(f_center - mean);
        for j in 0..last {
            res_asc += self.kronrod[j] * (libm::fabs(left[j] - mean) + libm::fabs(right[j] - mean));
        }
        let scale = libm::fabs(half);
        let value = res_k * half;
        res_abs *= scale;
        res_asc *= scale;
        let mut abs_error = libm::fabs((res_k - res_g) * half);
        if res_asc != 0.0 && abs_error != 0.0 {
            let ratio = libm::pow(200.0 * abs_error / res_asc, 1.5);
            abs_error = res_asc * if ratio < 1.0 { ratio } else { 1.0 };
        }
        let floor = 50.0 * f64::EPSILON * res_abs;
        if floor > abs_error {
            abs_error = floor;
        }
        if !value.is_finite() || !abs_error.is_finite() {
            return Err(Error::NonFinite {
                param: Param::Integrand,
            });
        }
        Ok(Estimate { value, abs_error })
    }
}

/// Most panels the adaptive driver keeps; beyond that it reports non-convergence.
pub const MAX_PANELS: usize = 96;

/// Globally adaptive integration of `f` over `[a, b]` (QUADPACK's QAG strategy):
/// bisect the panel with the largest error estimate until the summed estimate meets
/// `tol`. `what` names the integral in the error.
///
/// # Errors
/// [`Error::QuadratureNotConverged`] when [`MAX_PANELS`] panels do not meet `tol`
/// (or the error estimate stops shrinking at round-off), any error of `f`, and
/// [`Error::NonFinite`] when the integrand is not finite.
pub fn integrate<F>(
    rule: &Rule,
    f: F,
    a: f64,
    b: f64,
    tol: Tolerance,
    what: &'static str,
) -> Result<Estimate, Error>
where
    F: FnMut(f64) -> Result<f64, Error>,
{
    integrate_split(rule, f, &[a, b], tol, what)
}

/// [`integrate`] over `[points[0], points[last]]`, starting from the panels between
/// consecutive `points` (at most [`MAX_PANELS`]). A caller that knows where the
/// integrand changes saves the bisections that would find it.
///
/// # Errors
/// As [`integrate`]; also non-convergence when fewer than two or too many points.
pub fn integrate_split<F>(
    rule: &Rule,
    mut f: F,
    points: &[f64],
    tol: Tolerance,
    what: &'static str,
) -> Result<Estimate, Error>
where
    F: FnMut(f64) -> Result<f64, Error>,
{
    if points.len() < 2 || points.len() > MAX_PANELS + 1 {
        return Err(Error::QuadratureNotConverged { what });
    }
    let mut lo = [0.0; MAX_PANELS];
    let mut hi = [0.0; MAX_PANELS];
    let mut val = [0.0; MAX_PANELS];
    let mut err = [0.0; MAX_PANELS];
    let mut count = 0;
    for pair in points.windows(2) {
        let est = rule.panel(&mut f, pair[0], pair[1])?;
        lo[count] = pair[0];
        hi[count] = pair[1];
        val[count] = est.value;
        err[count] = est.abs_error;
        count += 1;
    }
    loop {
        let total: f64 = val[..count].iter().sum();
        let total_err: f64 = err[..count].iter().sum();
        let goal = f64::max(tol.abs, tol.rel * libm::fabs(total));
        if total_err <= goal {
            return Ok(Estimate {
                value: total,
                abs_error: total_err,
            });
        }
        if count == MAX_PANELS {
            return Err(Error::QuadratureNotConverged { what });
        }
        let worst = (0..count)
            .max_by(|&i, &j| err[i].total_cmp(&err[j]))
            .unwrap_or(0);
        let (x0, x1) = (lo[worst], hi[worst]);
        let mid = 0.5 * (x0 + x1);
        if !(mid > x0 && mid < x1) {
            // The worst panel cannot be split further in binary64.
            return Err(Error::QuadratureNotConverged { what });
        }
        let left = rule.panel(&mut f, x0, mid)?;
        let right = rule.panel(&mut f, mid, x1)?;
        hi[worst] = mid;
        val[worst] = left.value;
        err[worst] = left.abs_error;
        lo[count] = mid;
        hi[count] = x1;
        val[count] = right.value;
        err[count] = right.abs_error;
        count += 1;
    }
}
