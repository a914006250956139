//! The impact statistics of the exact law by speed, in reduced units (converted by the
//! facade): the rate of impacts faster than a speed, each extrapolated over the levels
//! like the moments, and the totals over all impacts, slow ones included, as limits in
//! the depth of velocity resolved (docs/theory.md, section 7).

use super::assemble::Side;
use super::moments::{rate_above, rate_above_at, CutCell};
use super::refine::estimate_values;
use super::solve::Solution;

/// The exponent `theta` of the slow impacts: the root in `(0, 2]` of
/// `2 sin(5 pi / 6 - pi theta / 3) = r^(-theta)` (docs/theory.md, section 7). The rate of
/// impacts slower than `u` vanishes like `u^theta`. `None` at or below
/// `r_c = exp(-pi / sqrt 3) = 0.163`, where no positive root exists.
pub fn slow_impact_exponent(r: f64) -> Option<f64> {
    use core::f64::consts::PI;
    let f = |t: f64| 2.0 * (5.0 * PI / 6.0 - PI * t / 3.0).sin() - r.powf(-t);
    // f(0) = 0 and f is concave, rising at 0 exactly when r > r_c: then it is
    // positive up to the root and negative beyond it.
    if !(r > (-PI / 3f64.sqrt()).exp() && r <= 1.0) {
        return None;
    }
    let (mut lo, mut hi) = (0.0, 2.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi)
}

/// Speeds halving from the velocity scale (1 in reduced units) along which
/// [`total_rate`] extrapolates: down to `2^-15`, below the finest grid's smallest
/// velocity cell.
const DEPTH_RUNGS: i32 = 16;

/// The rate above the reduced speed `u` on each level, coarsest first, the cell its
/// threshold cuts counted as `cut` says.
fn rate_levels(solutions: &[Solution], u: f64, cut: CutCell) -> Vec<f64> {
    solutions.iter().map(|s| rate_above(s, u, cut)).collect()
}

/// [`rate_levels`] at the stop `side` alone.
fn rate_levels_at(solutions: &[Solution], side: Side, u: f64, cut: CutCell) -> Vec<f64> {
    solutions
        .iter()
        .map(|s| rate_above_at(s, side, u, cut))
        .collect()
}

/// The stops of the solutions' scene, each with its restitution.
fn walls(solutions: &[Solution]) -> &[(Side, f64)] {
    solutions.first().map_or(&[], |s| &s.mesh.walls)
}

/// The sum over the stops of `each`'s value and relative error (`None` where one has
/// none); one stop's own, unchanged.
fn over_walls(
    walls: &[(Side, f64)],
    mut each: impl FnMut(Side, f64) -> Option<(f64, f64)>,
) -> Option<(f64, f64)> {
    if let [(side, r)] = walls {
        return each(*side, *r);
    }
    let parts: Option<Vec<(f64, f64)>> = walls.iter().map(|&(side, r)| each(side, r)).collect();
    let parts = parts?;
    let total = parts.iter().fold(0.0, |sum, p| sum + p.0);
    let error = parts.iter().fold(0.0, |sum, p| sum + p.1 * p.0.abs());
    Some((
        total,
        if total == 0.0 {
            0.0
        } else {
            error / total.abs()
        },
    ))
}

/// The rate above the reduced speed `u` extrapolated over the levels, with its
/// estimated relative error: `q` linear across the cell the threshold cuts, so that
/// the rate converges steadily from grid to grid (docs/theory.md, section 6).
pub(crate) fn rate_above_levels(solutions: &[Solution], u: f64) -> (f64, f64) {
    estimate_values(&rate_levels(solutions, u, CutCell::Linear))
}

/// The total impact rate as the limit of the rates above ever smaller speeds: the rate
/// slower than `u` vanishes like `u^theta`, so along speeds halving from the velocity
/// scale the differences `R_k - R_(k-1)` shrink by `2^-theta` and
/// `R_k + (R_k - R_(k-1)) / (2^theta - 1)` is the limit. The asymptotic law holds only
/// as `u -> 0`, where the grid resolves the rates least well, so these extrapolations
/// drift: each one's error is taken as its changes from both neighbours plus its
/// rates' own errors, and the one where that is least is returned with it as its
/// estimated relative error. `None` at or below `r_c` (no exponent). Summed over the
/// stops, each with its own exponent.
pub(crate) fn total_rate(solutions: &[Solution]) -> Option<(f64, f64)> {
    over_walls(walls(solutions), |side, r| {
        total_rate_at(solutions, side, r)
    })
}

/// [`total_rate`] into the stop `side`, of restitution `r`.
fn total_rate_at(solutions: &[Solution], side: Side, r: f64) -> Option<(f64, f64)> {
    let theta = slow_impact_exponent(r)?;
    let rates: Vec<(f64, f64)> = (0..DEPTH_RUNGS)
        // The cut cells keep `q` constant here: down at the corner's boundary layer a
        // slope from the neighbours overshoots (the limit's estimate at r = 0.3 doubled).
        .map(|k| {
            let u = 0.5f64.powi(k);
            estimate_values(&rate_levels_at(solutions, side, u, CutCell::Constant))
        })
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
/// The rate above the reduced speed `u` into the stop `side` alone, over the levels
/// (as [`rate_above_levels`]).
pub(crate) fn rate_above_levels_at(solutions: &[Solution], side: Side, u: f64) -> (f64, f64) {
    estimate_values(&rate_levels_at(solutions, side, u, CutCell::Linear))
}

/// The total rate into the stop `side` (restitution `r`) and its mean incoming speed,
/// each with its estimated relative error, as [`total_rate`] and [`total_mean_speed`]
/// for all stops.
pub(crate) fn totals_at(solutions: &[Solution], side: Side, r: f64) -> Option<[(f64, f64); 2]> {
    let (rate, rate_error) = total_rate_at(solutions, side, r)?;
    let fluxes: Vec<f64> = (solutions.iter())
        .map(|s| super::moments::speed_flux_at(s, side))
        .collect();
    let (flux, flux_error) = estimate_values(&fluxes);
    Some([(rate, rate_error), (flux / rate, flux_error + rate_error)])
}

pub(crate) fn total_mean_speed(solutions: &[Solution]) -> Option<(f64, f64)> {
    let (rate, rate_error) = total_rate(solutions)?;
    if rate == 0.0 {
        return Some((0.0, 0.0));
    }
    let (flux, flux_error) = speed_flux(solutions);
    Some((flux / rate, flux_error + rate_error))
}

#[cfg(test)]
mod tests {
    use super::slow_impact_exponent;

    /// The exponent's closed points: theta = 2 at r = 1, exactly 1 at r = 0.5 (where
    /// 2 sin(pi / 2) = 2 = 0.5^-1), and the values of docs/theory.md, section 7.
    #[test]
    fn the_slow_impact_exponent_solves_its_equation() {
        assert!((slow_impact_exponent(1.0).unwrap() - 2.0).abs() < 1e-12);
        assert!((slow_impact_exponent(0.5).unwrap() - 1.0).abs() < 1e-12);
        for (r, theta) in [(0.85, 1.80), (0.3, 0.40), (0.2, 0.105)] {
            let t = slow_impact_exponent(r).unwrap();
            assert!((t - theta).abs() < 0.006, "r = {r}: {t}");
        }
        assert_eq!(slow_impact_exponent(0.16), None);
        assert_eq!(slow_impact_exponent(1.01), None);
    }
}
