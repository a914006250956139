//! Grid refinement to a tolerance, with an error estimate from the sequence of grids
//! (docs/theory.md, section 6, "Error estimate").
//!
//! Level `k` has `n_k = 40 * sqrt(2)^k` displacement cells and `2 n_k` velocity cells.
//! For each output the differences `d_k = Q_k - Q_{k-1}` of successive levels shrink by
//! a ratio `rho` per level (estimated from the last three levels; 1/2 at second order).
//! The output is extrapolated along that geometric
//! series, `Q_k + d_k rho / (1 - rho)`, and its error estimate is the change of the
//! extrapolation from the previous level (the whole correction while there is no
//! previous one), never below a tenth of the larger of the last two differences nor below the
//! domain's truncation. An output whose differences do not shrink steadily (`rho` outside
//! `(0, 0.95)`: they change sign near the truncation, or the slow impacts of small `r`
//! creep in) is not extrapolated: its estimate is the larger of its last two differences,
//! and it meets a tolerance only when that is within 0.3 of it. Nothing meets a tolerance
//! before four levels.

use super::grid::{Axis, Grid};
use super::impacts;
use super::moments::{self, Moments};
use super::scaling::{Scaling, ENERGY_SPAN};
use super::solve::{solve, Solution};
use super::ExactError;
use crate::engine::Watch;
use std::time::Instant;
use vibro_core::{Statistic, Statistics};

/// Displacement cells of the first level.
const FIRST_CELLS: f64 = 40.0;
/// Grading exponents of the axes: faces at `L (i / n)^g`. The corner `(0, 0)` needs
/// more cells in `X` (its boundary layer is thin: `X ~ |V|^3`) than in `V`.
const GRADING_X: f64 = 3.0;
const GRADING_V: f64 = 2.0;
/// The error no grid removes, the domain's truncation at reduced energy
/// [`ENERGY_SPAN`]: the share of `E[H]` beyond it under the Gibbs weight,
/// `(1 + 22) exp(-22) = 6.4e-9` (relative). Every estimate is at least this.
const TRUNCATION: f64 = (1.0 + ENERGY_SPAN) * 2.789_468_092_868_925e-10;
/// The slowest convergence per level that still yields an estimate.
const SLOWEST_RATIO: f64 = 0.95;
/// Levels before any output counts as converged: three levels agree by accident too
/// often (the bulk moments of r = 0.3 and 0.7 moved by 4e-4 and 2e-5 after three levels
/// whose estimate said 5e-6 on the 20-model grid of docs/bench/exact.md).
const MIN_LEVELS: usize = 4;
/// The least share of the larger of the last two differences an extrapolated estimate
/// is given.
const DIFFERENCE_FLOOR: f64 = 0.1;
/// An output that cannot be extrapolated meets a tolerance when the larger of its last
/// two differences is within this share of it, the margin for having no rate of
/// convergence.
const UNEXTRAPOLATED_MARGIN: f64 = 0.3;

/// What the refinement aims for.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Relative tolerance of every required output.
    pub tol: f64,
    /// The statistics that must meet it (the others are computed as the grids give
    /// them, with their estimates).
    pub required: Vec<Statistic>,
    /// The most cells one level may have (the LU's memory grows with it).
    pub max_cells: usize,
    /// Speeds (model units) whose rates of faster impacts the refinement also aims
    /// at: it goes on refining while one's printed estimate misses the tolerance and
    /// the budget allows, but does not fail for them (slow speeds at small `r` may
    /// never converge; their estimates say so).
    pub impact_speeds: Vec<f64>,
    /// Whether it also aims, in the same way, at the totals over all impacts (the
    /// rate and the mean speed, limits in depth: [`super::Exact::total_impact_rate`]).
    pub impact_totals: bool,
}

/// One solved level: its size, its cost and its outputs (model units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// Displacement cells (the velocity axis has twice as many).
    pub n: usize,
    /// Unknowns.
    pub cells: usize,
    /// Wall time of assembly, factorisation and solve.
    pub seconds: f64,
    /// The statistics on this grid.
    pub moments: Moments,
}

/// The result of a refinement: every level and its solution (for outputs computed
/// after the refinement, such as the rates above a speed), the five outputs
/// extrapolated from the levels, and the estimated relative error of each.
#[derive(Debug, Clone)]
pub(crate) struct Refined {
    pub levels: Vec<Level>,
    pub solutions: Vec<Solution>,
    pub moments: Moments,
    pub estimate: Statistics<f64>,
    /// Wall seconds of the whole refinement (the levels and the checks between them).
    pub seconds: f64,
}

impl Refined {
    /// The finest grid's solution.
    pub fn finest(&self) -> &Solution {
        self.solutions
            .last()
            .expect("a refinement solves at least one level")
    }
}

pub(crate) fn grid(n: usize, scaling: &Scaling) -> Grid {
    let (lower, upper) = (scaling.lower, scaling.upper);
    let walls = (lower.wall.is_some(), upper.wall.is_some());
    Grid {
        x: Axis::between(n, (lower.at, upper.at), GRADING_X, walls),
        v: Axis::graded_symmetric(n, scaling.v_max(), GRADING_V),
    }
}

fn cells_at(level: i32) -> usize {
    (FIRST_CELLS * 2f64.powf(0.5 * f64::from(level))).round() as usize
}

/// Statistic `q` of the last level extrapolated along the geometric series of its
/// differences, with the estimated relative error of that value; `None` without three
/// levels whose differences shrink steadily.
fn extrapolate(levels: &[Level], q: Statistic) -> Option<(f64, f64)> {
    extrapolate_values(&output(levels, q))
}

/// Statistic `q` of every level, coarsest first.
fn output(levels: &[Level], q: Statistic) -> Vec<f64> {
    levels.iter().map(|l| l.moments[q]).collect()
}

/// A sequence of one output over the levels, coarsest first, extrapolated as in
/// [`extrapolate`].
pub(crate) fn extrapolate_values(values: &[f64]) -> Option<(f64, f64)> {
    let [a, b, c] = match values {
        [.., a, b, c] => [*a, *b, *c],
        _ => return None,
    };
    let (d_old, d_new) = (b - a, c - b);
    if d_new.abs() <= TRUNCATION * c.abs() {
        // Converged to the domain's truncation: the differences are rounding.
        return Some((c, TRUNCATION));
    }
    let rho = d_new / d_old;
    if !(rho > 0.0 && rho < SLOWEST_RATIO) {
        return None;
    }
    let tail = d_new * rho / (1.0 - rho);
    let extrapolated = c + tail;
    // The change from the previous level's extrapolation, where there is one; else
    // the whole correction (the series has not yet shown that it is geometric).
    let change = match extrapolate_values(&values[..values.len() - 1]) {
        Some((previous, _)) => (extrapolated - previous).abs(),
        None => tail.abs(),
    };
    // Never below a tenth of the larger of the last two differences: grids that happen
    // to agree (levels that land their faces alike, a slow-impact corner not yet
    // resolved) make the change of the extrapolation small by accident.
    let error = change.max(DIFFERENCE_FLOOR * d_old.abs().max(d_new.abs()));
    Some((extrapolated, (error / extrapolated.abs()).max(TRUNCATION)))
}

/// Solves on finer and finer grids until every required output meets the tolerance.
///
/// # Errors
/// [`ExactError::NotConverged`] naming the first output that missed it when the next
/// level would exceed the cell budget; [`ExactError::Solver`] from a solve;
/// [`ExactError::Interrupted`] as [`solve_levels`].
pub(crate) fn refine(scaling: &Scaling, target: &Target) -> Result<Refined, ExactError> {
    let met =
        |levels: &[Level]| (target.required.iter()).all(|&q| meets(&output(levels, q), target.tol));
    let speed = scaling.rate * scaling.length;
    // The rates above a speed converge erratically (the speed's threshold falls at a
    // different place in each grid's cells), so their extrapolation often fails and
    // `meets` would ask ten times the tolerance of the plain estimate: refining on for
    // them ran every run to the cell budget. They are aimed at as they are printed:
    // by the estimate that marks them converged.
    let rates_met = |solutions: &[Solution]| {
        (target.impact_speeds.iter())
            .all(|&u| impacts::rate_above_levels(solutions, u / speed).1 <= target.tol)
    };
    let totals_met = |solutions: &[Solution]| {
        !target.impact_totals
            || (impacts::total_mean_speed(solutions)).is_some_and(|(_, e)| e <= target.tol)
    };
    let done = |levels: &[Level], solutions: &[Solution]| {
        met(levels) && rates_met(solutions) && totals_met(solutions)
    };
    let (levels, solutions, seconds) =
        solve_levels(scaling, target.max_cells, Watch::start(), done)?;
    if solutions.is_empty() || !met(&levels) {
        return Err(not_converged(&levels, target));
    }
    Ok(refined(levels, solutions, seconds))
}

/// Solves every level the cell budget allows and returns the extrapolated outputs with
/// their estimates, whatever they are (for tables that record their own accuracy).
///
/// # Errors
/// [`ExactError::Solver`] from a solve; [`ExactError::Interrupted`] as [`solve_levels`].
pub(crate) fn refine_to_budget(scaling: &Scaling, max_cells: usize) -> Result<Refined, ExactError> {
    let (levels, solutions, seconds) =
        solve_levels(scaling, max_cells, Watch::start(), |_, _| false)?;
    if solutions.is_empty() {
        return Err(ExactError::Solver("the cell budget allows no level".into()));
    }
    Ok(refined(levels, solutions, seconds))
}

/// Solves level after level until `done(levels)` says so or the next level would exceed
/// `max_cells`; returns the levels solved and their solutions, and the wall seconds.
///
/// # Errors
/// [`ExactError::Solver`] from a solve; [`ExactError::Interrupted`] when `watch` sees
/// [`crate::engine::interrupt`] called (checked before each level, so Ctrl-C waits at
/// most for the level in progress).
fn solve_levels(
    scaling: &Scaling,
    max_cells: usize,
    watch: Watch,
    done: impl Fn(&[Level], &[Solution]) -> bool,
) -> Result<(Vec<Level>, Vec<Solution>, f64), ExactError> {
    let begun = Instant::now();
    let mut levels: Vec<Level> = Vec::new();
    let mut solutions = Vec::new();
    for n in (0..).map(cells_at).take_while(|&n| 2 * n * n <= max_cells) {
        if watch.stopped() {
            return Err(ExactError::Interrupted);
        }
        let start = Instant::now();
        let solution = solve(grid(n, scaling), scaling)?;
        let reduced = moments::reduced(&solution);
        levels.push(Level {
            n,
            cells: 2 * n * n,
            seconds: start.elapsed().as_secs_f64(),
            moments: moments::to_model_units(&reduced, scaling),
        });
        solutions.push(solution);
        if done(&levels, &solutions) {
            break;
        }
    }
    Ok((levels, solutions, begun.elapsed().as_secs_f64()))
}

/// The outputs of `levels` extrapolated, beside the finest solution. An output that
/// cannot be extrapolated keeps the finest level's value, with the larger of its last
/// two differences as the estimate (a sequence that does not shrink steadily is at
/// least that far from its limit), or none with fewer than three levels.
fn refined(levels: Vec<Level>, solutions: Vec<Solution>, seconds: f64) -> Refined {
    let results = Statistics::from_fn(|q| {
        extrapolate(&levels, q).unwrap_or_else(|| unextrapolated(&levels, q))
    });
    Refined {
        moments: results.map(|_, r| r.0),
        estimate: results.map(|_, r| r.1),
        levels,
        solutions,
        seconds,
    }
}

/// Whether a sequence over the levels meets `tol`: at least [`MIN_LEVELS`] levels, and
/// extrapolated, its estimate within it; else (differences that change sign or stop
/// shrinking, as near the domain's truncation or where slow impacts creep in) the larger
/// of its last two differences within [`UNEXTRAPOLATED_MARGIN`] of it.
fn meets(values: &[f64], tol: f64) -> bool {
    if values.len() < MIN_LEVELS {
        return false;
    }
    match extrapolate_values(values) {
        Some((_, e)) => e <= tol,
        None => unextrapolated_values(values).1 <= UNEXTRAPOLATED_MARGIN * tol,
    }
}

/// A sequence over the levels extrapolated where it can be, else its last value with
/// the [`unextrapolated_values`] estimate.
pub(crate) fn estimate_values(values: &[f64]) -> (f64, f64) {
    extrapolate_values(values).unwrap_or_else(|| unextrapolated_values(values))
}

fn unextrapolated(levels: &[Level], q: Statistic) -> (f64, f64) {
    unextrapolated_values(&output(levels, q))
}

/// The last value of a sequence that cannot be extrapolated, with the larger of its
/// last two differences as the estimate (infinite with fewer than three values).
pub(crate) fn unextrapolated_values(values: &[f64]) -> (f64, f64) {
    match values {
        [.., a, b, c] => (*c, (b - a).abs().max((c - b).abs()) / c.abs()),
        [.., last] => (*last, f64::INFINITY),
        [] => (f64::NAN, f64::INFINITY),
    }
}

fn not_converged(levels: &[Level], target: &Target) -> ExactError {
    let missed = (target.required.iter())
        .find(|&&q| !meets(&output(levels, q), target.tol))
        .map(|&q| (q, extrapolate(levels, q).map(|r| r.1)));
    let (quantity, estimate) = missed.unwrap_or((Statistic::MeanEnergy, None));
    ExactError::NotConverged {
        quantity: quantity.key(),
        estimate,
        tol: target.tol,
        cells: levels.last().map_or(0, |l| l.cells),
    }
}

#[cfg(test)]
mod tests {
    use super::{solve_levels, Scaling};
    use crate::engine::Watch;
    use crate::exact::ExactError;
    use std::sync::atomic::{AtomicU64, Ordering};

    /// On a counter of its own (the global one would stop the other tests' runs): an
    /// interrupt before a level stops the refinement there; without one it runs to
    /// `done`.
    #[test]
    fn an_interrupt_stops_the_refinement_between_levels() {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let params = vibro_core::Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01).unwrap();
        let scaling = Scaling::new(&params);
        let one_level = |levels: &[_], _: &[_]| levels.len() == 1;
        let (levels, _, seconds) =
            solve_levels(&scaling, 10_000, Watch::on(&COUNTER), one_level).unwrap();
        assert_eq!(levels.len(), 1);
        assert!(seconds >= levels[0].seconds);
        let watch = Watch::on(&COUNTER);
        COUNTER.fetch_add(1, Ordering::Relaxed);
        let stopped = solve_levels(&scaling, 10_000, watch, one_level);
        assert!(matches!(stopped, Err(ExactError::Interrupted)));
    }
}
