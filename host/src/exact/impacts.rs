//! The impact statistics of the exact law by speed, in reduced units (converted by the
//! facade): the rate of impacts faster than a speed, each extrapolated over the levels
//! like the moments, and the totals over all impacts, slow ones included, as limits in
//! the depth of velocity resolved (docs/theory.md, section 7).

use super::moments::rate_above;
use super::refine::estimate_values;
use super::solve::Solution;
use crate::engine::impact_speeds::slow_impact_exponent;

/// Speeds halving from the velocity scale (1 in reduced units) along which
/// [`total_rate`] extrapolates: down to `2^-15`, below the finest grid's smallest
/// velocity cell.
const DEPTH_RUNGS: i32 = 16;

/// The rate above the reduced speed `u` on each level, coarsest first.
pub(crate) fn rate_levels(solutions: &[Solution], u: f64) -> Vec<f64> {
    solutions.iter().map(|s| rate_above(s, u)).collect()
}

/// The rate above the reduced speed `u` extrapolated over the levels, with its
/// estimated relative error.
pub(crate) fn rate_above_levels(solutions: &[Solution], u: f64) -> (f64, f64) {
    estimate_values(&rate_levels(solutions, u))
}

/// The total impact rate as the limit of the rates above ever smaller speeds: the rate
/// slower than `u` vanishes like `u^theta`, so along speeds halving from the velocity
/// scale the differences `R_k - R_(k-1)` shrink by `2^-theta` and
/// `R_k + (R_k - R_(k-1)) / (2^theta - 1)` is the limit. The asymptotic law holds only
/// as `u -> 0`, where the grid resolves the rates least well, so these extrapolations
/// drift: each one's error is taken as its changes from both neighbours plus its
/// rates' own errors, and the one where that is least is returned with it as its
/// estimated relative error. `None` at or below `r_c` (no exponent).
pub(crate) fn total_rate(solutions: &[Solution], r: f64) -> Option<(f64, f64)> {
    let theta = slow_impact_exponent(r)?;
    let rates: Vec<(f64, f64)> = (0..DEPTH_RUNGS)
        .map(|k| rate_above_levels(solutions, 0.5f64.powi(k)))
        .collect();
    let gain = 1.0 / (2f64.powf(theta) - 1.0);
    let limits: Vec<(f64, f64)> = rates
        .windows(2)
        .map(|w| {
            let ((coarse, e_c), (fine, e_f)) = (w[0], w[1]);
            let own = e_f * fine * (1.0 + gain) + e_c * coarse * gain;
            (fine + (fine - coarse) * gain, own)
        })
        .collect();
    limits
        .windows(3)
        .map(|w| {
            let ((previous, _), (limit, own), (next, _)) = (w[0], w[1], w[2]);
            let drift = (limit - previous).abs() + (next - limit).abs();
            (limit, (drift + own) / limit.abs())
        })
        .filter(|(_, e)| e.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The speed flux into the stop, `int |v| v p(0, v) dv` over incoming velocities,
/// extrapolated over the levels with its estimate: unlike the rate it converges on
/// the grids at every `r` (its integrand vanishes at `v = 0`).
pub(crate) fn speed_flux(solutions: &[Solution]) -> (f64, f64) {
    let values: Vec<f64> = solutions.iter().map(super::moments::speed_flux).collect();
    estimate_values(&values)
}

/// The mean incoming speed of all impacts: [`speed_flux`] over [`total_rate`], with the
/// sum of their estimated relative errors.
pub(crate) fn total_mean_speed(solutions: &[Solution], r: f64) -> Option<(f64, f64)> {
    let (rate, rate_error) = total_rate(solutions, r)?;
    let (flux, flux_error) = speed_flux(solutions);
    Some((flux / rate, flux_error + rate_error))
}
