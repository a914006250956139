//! The five numbers of `vibro stats` from one grid's density, in reduced units
//! (converted by the facade): each a sum over cells of the cell average times the
//! exact cell average of the observable, so the only error is the density's.

use super::assemble::{at_wall, Mesh};
use super::scaling::Scaling;
use super::solve::Solution;
use super::weights::cell_integral;

/// Moments of the stationary law, and the impact statistics of the flux into the stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// `E[H]`, `H = v^2 / 2 + a x^2 / 2 + c_e x^4 / 4`.
    pub mean_energy: f64,
    /// `E[x]`.
    pub mean_displacement: f64,
    /// `E[v^2]` (the mean velocity is zero in the stationary state).
    pub velocity_variance: f64,
    /// Impacts per unit time: the probability flux into the stop.
    pub impact_rate: f64,
    /// Mean incoming speed per impact.
    pub mean_impact_speed: f64,
}

impl Moments {
    /// The five values in the order of [`Moments::NAMES`].
    pub fn values(&self) -> [f64; 5] {
        [
            self.mean_energy,
            self.mean_displacement,
            self.velocity_variance,
            self.impact_rate,
            self.mean_impact_speed,
        ]
    }

    /// The output keys of the five values.
    pub const NAMES: [&'static str; 5] = [
        "mean_energy",
        "mean_displacement",
        "velocity_variance",
        "impact_rate",
        "mean_impact_speed",
    ];

    /// Builds the moments from values in the order of [`Moments::NAMES`].
    pub fn from_values(v: [f64; 5]) -> Self {
        Moments {
            mean_energy: v[0],
            mean_displacement: v[1],
            velocity_variance: v[2],
            impact_rate: v[3],
            mean_impact_speed: v[4],
        }
    }
}

/// The moments of `solution` in reduced units.
pub(crate) fn reduced(solution: &Solution) -> Moments {
    let Mesh { grid, gx, gv } = &solution.mesh;
    let (mut energy, mut displacement, mut speed_sq) = (0.0, 0.0, 0.0);
    for i in 0..grid.x.len() {
        for j in 0..grid.v.len() {
            let q = solution.q[grid.cell(i, j)];
            energy += q * (gx.potential[i] * gv.mass[j] + 0.5 * gx.mass[i] * gv.first[j]);
            displacement += q * gx.first[i] * gv.mass[j];
            speed_sq += q * gx.mass[i] * gv.first[j];
        }
    }
    let rate = rate_above(solution, 0.0, CutCell::Constant);
    let speed_flux = speed_flux(solution);
    Moments {
        mean_energy: energy,
        mean_displacement: displacement,
        velocity_variance: speed_sq,
        impact_rate: rate,
        mean_impact_speed: speed_flux / rate,
    }
}

/// `q` at the stop `X = 0` in velocity cell `j`, extrapolated from the first two cells.
fn wall_q(solution: &Solution, j: usize) -> f64 {
    let grid = &solution.mesh.grid;
    at_wall(&grid.x)
        .iter()
        .map(|&(i, w)| w * solution.q[grid.cell(i, j)])
        .sum()
}

/// The speed flux into the stop, `int V^2 g_x(0) q(0, V) exp(-V^2 / 2) dV` over
/// incoming velocities: the impact rate times the mean incoming speed.
pub(crate) fn speed_flux(solution: &Solution) -> f64 {
    let Mesh { grid, gx, gv } = &solution.mesh;
    (0..grid.v.len())
        .filter(|&j| grid.v.centres[j] < 0.0)
        .map(|j| gv.first[j] * gx.at_face[0] * wall_q(solution, j))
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
    let Mesh { grid, gx, gv } = &solution.mesh;
    let faces = &grid.v.faces;
    (0..grid.v.len())
        .filter(|&j| faces[j] < -u)
        .map(|j| {
            if cut == CutCell::Linear && faces[j + 1] > -u {
                return cut_cell_flux(solution, j, -u) * gx.at_face[0];
            }
            let flux = if faces[j + 1] <= -u {
                gv.flux[j]
            } else {
                (-0.5 * faces[j] * faces[j]).exp() - (-0.5 * u * u).exp()
            };
            -flux * gx.at_face[0] * wall_q(solution, j)
        })
        .sum()
}

/// The part below `V = top` of velocity cell `j`'s flux into the stop, `int -V q(0, V)
/// exp(-V^2 / 2) dV` from its lower face, with `q` linear across the cell (its slope
/// from the neighbouring cells). With `q` constant there, the rate above a speed moved
/// by O(h^2) from grid to grid with where the speed fell in each grid's cells, which
/// the extrapolation over the levels could not follow: a stiff spring's rate above its
/// largest default speed ran the refinement to the cell budget (`--c 1e4 --eps 1`:
/// 8 levels and 15-24 s, against 7 levels and 4.6 s).
fn cut_cell_flux(solution: &Solution, j: usize, top: f64) -> f64 {
    let axis = &solution.mesh.grid.v;
    let (below, above) = (j.saturating_sub(1), (j + 1).min(axis.len() - 1));
    let slope = (wall_q(solution, above) - wall_q(solution, below))
        / (axis.centres[above] - axis.centres[below]);
    let (q, centre) = (wall_q(solution, j), axis.centres[j]);
    cell_integral(
        |v| -v * (-0.5 * v * v).exp() * (q + slope * (v - centre)),
        axis.faces[j],
        top,
    )
}

/// The moments in the model's own units.
pub(crate) fn to_model_units(m: &Moments, scaling: &Scaling) -> Moments {
    let speed = scaling.rate * scaling.length;
    Moments {
        mean_energy: m.mean_energy * scaling.energy,
        mean_displacement: m.mean_displacement * scaling.length,
        velocity_variance: m.velocity_variance * speed * speed,
        impact_rate: m.impact_rate * scaling.rate,
        mean_impact_speed: m.mean_impact_speed * speed,
    }
}
