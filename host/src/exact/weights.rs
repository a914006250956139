//! The Gibbs weights of the grid (docs/theory.md, "Exponential fitting").
//!
//! The solver's unknown is `q = p / g` with `g = exp(-H)` (reduced units, where the
//! energy scale is 1). Within each cell the density is `q_ij g(X, V)`, and every flux is
//! an exact integral of `g` over the face it crosses, so that the discrete Liouville
//! operator annihilates every constant `q` exactly: at `r = 1` the Gibbs law is a
//! discrete solution on any grid, and elsewhere the error is set by the derivatives
//! of the slowly varying `q`, not of `p`.

use super::grid::Axis;
use super::scaling::Scaling;
use vibro_core::special::GK15;

/// Integrals of one axis's Gibbs factor: `g_x = exp(-U(X))` or `g_v = exp(-V^2 / 2)`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AxisWeights {
    /// The factor at each face.
    pub at_face: Vec<f64>,
    /// Its integral over each cell.
    pub mass: Vec<f64>,
    /// The integral over each cell of the factor times the axis's own flux speed:
    /// the force `U'(X)` for `x`, the velocity `V` for `v`. Exact: `g(lo) - g(hi)`.
    pub flux: Vec<f64>,
    /// The integral over each cell of the factor times the axis's observable:
    /// `X` for `x` (displacement), `V^2` for `v`.
    pub first: Vec<f64>,
    /// For `x`: the integral of the factor times `U(X)`; for `v`: unused (zero).
    pub potential: Vec<f64>,
    /// For `x`: the integral of the factor times `X^2`; for `v`: unused (zero).
    pub second: Vec<f64>,
}

/// One cell's integral of `f` by the 15-point Kronrod rule (the factor is smooth and
/// a cell is a small part of its scale: the rule is exact to rounding).
pub(crate) fn cell_integral(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    GK15.panel(&mut |x| Ok(f(x)), lo, hi)
        .map_or(f64::NAN, |e| e.value)
}

impl AxisWeights {
    /// The displacement axis: `g_x = exp(-(U(X) - floor))`.
    pub fn displacement(axis: &Axis, scaling: &Scaling) -> Self {
        let g = |x: f64| scaling.gibbs(x);
        Self::build(axis, g, |x| x, |x| scaling.potential(x), |x| x * x)
    }

    /// The velocity axis: `g_v = exp(-V^2 / 2)`.
    pub fn velocity(axis: &Axis) -> Self {
        Self::build(
            axis,
            |v: f64| (-0.5 * v * v).exp(),
            |v| v * v,
            |_| 0.0,
            |_| 0.0,
        )
    }

    fn build(
        axis: &Axis,
        g: impl Fn(f64) -> f64,
        first: impl Fn(f64) -> f64,
        potential: impl Fn(f64) -> f64,
        second: impl Fn(f64) -> f64,
    ) -> Self {
        let at_face: Vec<f64> = axis.faces.iter().map(|&f| g(f)).collect();
        let cells = axis.faces.windows(2);
        AxisWeights {
            mass: cells
                .clone()
                .map(|w| cell_integral(&g, w[0], w[1]))
                .collect(),
            flux: at_face.windows(2).map(|w| w[0] - w[1]).collect(),
            first: cells
                .clone()
                .map(|w| cell_integral(|x| g(x) * first(x), w[0], w[1]))
                .collect(),
            potential: cells
                .clone()
                .map(|w| cell_integral(|x| g(x) * potential(x), w[0], w[1]))
                .collect(),
            second: cells
                .map(|w| cell_integral(|x| g(x) * second(x), w[0], w[1]))
                .collect(),
            at_face,
        }
    }
}
