//! The statistics of one grid's density, in reduced units (converted by the facade):
//! each bulk mean a sum over cells of the cell average times the exact cell average of
//! its observable, so the only error is the density's; the impact statistics from the
//! flux into the stop. This file is where the exact solver computes each statistic.

use super::assemble::{at_wall, Mesh, Side};
use super::scaling::Scaling;
use super::solve::Solution;
use super::weights::cell_integral;
use vibro_core::{Statistic, Statistics};

/// The stationary statistics of the exact law, by name ([`Statistic`]).
pub type Moments = Statistics<f64>;

/// The statistics of `solution` in reduced units.
pub(crate) fn reduced(solution: &Solution) -> Moments {
    let Mesh { gx, gv, .. } = &solution.mesh;
    let rate = rate_above(solution, 0.0, CutCell::Constant);
    let speed_flux = speed_flux(solution);
    Statistics::from_fn(|statistic| match statistic {
        Statistic::MeanEnergy => cell_sum(solution, |q, i, j| {
            q * (gx.potential[i] * gv.mass[j] + 0.5 * gx.mass[i] * gv.first[j])
        }),
        Statistic::MeanDisplacement => cell_sum(solution, |q, i, j| q * gx.first[i] * gv.mass[j]),
        Statistic::MeanSquareDisplacement => {
            cell_sum(solution, |q, i, j| q * gx.second[i] * gv.mass[j])
        }
        Statistic::VelocityVariance => cell_sum(solution, |q, i, j| q * gx.mass[i] * gv.first[j]),
        Statistic::ImpactRate => rate,
        // No stop, no impact: 0 rather than 0 / 0 (the commands print neither).
        Statistic::MeanImpactSpeed if rate == 0.0 => 0.0,
        Statistic::MeanImpactSpeed => speed_flux / rate,
    })
}

/// `sum term(q_ij, i, j)` over the cells: the mean of an observable, each term `q_ij`
/// times the observable's exact cell integral against the Gibbs factor.
fn cell_sum(solution: &Solution, term: impl Fn(f64, usize, usize) -> f64) -> f64 {
    let grid = &solution.mesh.grid;
    let mut sum = 0.0;
    for i in 0..grid.x.len() {
        for j in 0..grid.v.len() {
            sum += term(solution.q[grid.cell(i, j)], i, j);
        }
    }
    sum
}

/// `q` at the stop `side` in the velocity cell that mirrors `j` there (`j` itself at
/// the lower stop, where `V < 0` arrives), extrapolated from the two cells next to it.
fn wall_q(solution: &Solution, side: Side, j: usize) -> f64 {
    let grid = &solution.mesh.grid;
    let j = side.mirrored(&grid.v, j);
    at_wall(&grid.x, side)
        .iter()
        .map(|&(i, w)| w * solution.q[grid.cell(i, j)])
        .sum()
}

/// The Gibbs factor `g_x` at the stop `side`.
fn wall_weight(solution: &Solution, side: Side) -> f64 {
    let Mesh { grid, gx, .. } = &solution.mesh;
    gx.at_face[side.face(&grid.x)]
}

/// The speed flux into the stops, `int V^2 g_x(x_s) q(x_s, V) exp(-V^2 / 2) dV` over
/// incoming velocities, summed over the stops: the impact rate times the mean
/// incoming speed.
pub(crate) fn speed_flux(solution: &Solution) -> f64 {
    let walls = solution.mesh.walls.iter();
    walls.fold(0.0, |sum, &(side, _)| sum + speed_flux_at(solution, side))
}

/// [`speed_flux`] into the stop `side`.
pub(crate) fn speed_flux_at(solution: &Solution, side: Side) -> f64 {
    let Mesh { grid, gv, .. } = &solution.mesh;
    let weight = wall_weight(solution, side);
    (0..grid.v.len())
        .filter(|&j| grid.v.centres[j] < 0.0)
        .map(|j| gv.first[j] * weight * wall_q(solution, side, j))
        .sum()
}

/// How the velocity cell cut by a speed's threshold counts its part of the flux.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CutCell {
    /// `q` constant in it, the scheme's own cell model.
    Constant,
    /// `q` linear across it ([`cut_cell_flux`]).
    Linear,
}

/// Impacts per unit time faster than the reduced speed `u >= 0`: the flux into the stop
/// over incoming velocities `V < -u`, `int g_x(0) q(0, V) V exp(-V^2 / 2) dV`, with `q`
/// constant in each whole cell (the scheme's own model) and the cell cut by `-u`
/// counted as `cut` says.
pub(crate) fn rate_above(solution: &Solution, u: f64, cut: CutCell) -> f64 {
    let walls = solution.mesh.walls.iter();
    walls
        .map(|&(side, _)| rate_above_at(solution, side, u, cut))
        .sum()
}

/// [`rate_above`] at the stop `side` alone (in the velocities mirrored to `V < 0`).
pub(crate) fn rate_above_at(solution: &Solution, side: Side, u: f64, cut: CutCell) -> f64 {
    let Mesh { grid, gv, .. } = &solution.mesh;
    let faces = &grid.v.faces;
    let weight = wall_weight(solution, side);
    (0..grid.v.len())
        .filter(|&j| faces[j] < -u)
        .map(|j| {
            if cut == CutCell::Linear && faces[j + 1] > -u {
                return cut_cell_flux(solution, side, j, -u) * weight;
            }
            let flux = if faces[j + 1] <= -u {
                gv.flux[j]
            } else {
                (-0.5 * faces[j] * faces[j]).exp() - (-0.5 * u * u).exp()
            };
            -flux * weight * wall_q(solution, side, j)
        })
        .sum()
}

/// The part below `V = top` of velocity cell `j`'s flux into the stop, `int -V q(0, V)
/// exp(-V^2 / 2) dV` from its lower face, with `q` linear across the cell (its slope
/// from the neighbouring cells). With `q` constant there, the rate above a speed moved
/// by O(h^2) from grid to grid with where the speed fell in each grid's cells, which
/// the extrapolation over the levels could not follow, and a stiff spring's rate above
/// its largest default speed ran the refinement to the cell budget.
fn cut_cell_flux(solution: &Solution, side: Side, j: usize, top: f64) -> f64 {
    let axis = &solution.mesh.grid.v;
    let (below, above) = (j.saturating_sub(1), (j + 1).min(axis.len() - 1));
    let slope = (wall_q(solution, side, above) - wall_q(solution, side, below))
        / (axis.centres[above] - axis.centres[below]);
    let (q, centre) = (wall_q(solution, side, j), axis.centres[j]);
    cell_integral(
        |v| -v * (-0.5 * v * v).exp() * (q + slope * (v - centre)),
        axis.faces[j],
        top,
    )
}

/// The statistics in the model's own units: each by its dimension in the reduced
/// model's length and rate.
pub(crate) fn to_model_units(m: &Moments, scaling: &Scaling) -> Moments {
    let speed = scaling.rate * scaling.length;
    m.map(|statistic, &value| match statistic {
        Statistic::MeanEnergy => value * scaling.energy,
        Statistic::MeanDisplacement => value * scaling.length,
        Statistic::MeanSquareDisplacement => value * (scaling.length * scaling.length),
        Statistic::VelocityVariance => value * speed * speed,
        Statistic::ImpactRate => value * scaling.rate,
        Statistic::MeanImpactSpeed => value * speed,
    })
}
