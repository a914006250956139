//! One stationary solve on one grid: assemble, pin, factorise, normalise.
//!
//! The operator is singular (its columns sum to zero: probability is conserved), with
//! a one-dimensional null space, the stationary density. One balance equation is
//! implied by the others, so it is replaced by `p[pin] = 1`; the solution is then
//! scaled to unit mass. A sparse LU with partial pivoting (faer) factorises it: the
//! matrix is not symmetric, and with a fill-reducing ordering its factors of a
//! `n x 2n` grid stay near `O(N log N)`.

use super::assemble::{operator, Entries, Mesh};
use super::grid::Grid;
use super::scaling::Scaling;
use super::ExactError;
use faer::prelude::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Col;

/// The density of one grid: `p = q exp(-H)` in each cell, of unit total mass.
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    /// The grid and its weights.
    pub mesh: Mesh,
    /// `q` per cell, indexed by [`Grid::cell`].
    pub q: Vec<f64>,
}

impl Solution {
    /// The probability in cell `(i, j)`.
    pub fn mass(&self, i: usize, j: usize) -> f64 {
        self.q[self.mesh.grid.cell(i, j)] * self.mesh.gx.mass[i] * self.mesh.gv.mass[j]
    }
}

/// The cell whose balance is replaced: the one nearest `(X, V) = (0.5, 0)`, well
/// inside the bulk, so that its pinned value is far from zero; for a stiff spring,
/// whose domain ends before `X = 0.5`, nearest `0.3 x_max` instead (pinned at the far
/// edge, where the Gibbs weight is `exp(-22)`, the LU gave no finite density at
/// `r < 1` for `c_e >= 1e4`).
fn pin(grid: &Grid, scaling: &Scaling) -> usize {
    let nearest = |centres: &[f64], at: f64| {
        centres
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - at).abs().total_cmp(&(b.1 - at).abs()))
            .map_or(0, |(k, _)| k)
    };
    let (lo, hi) = (grid.x.faces[0], grid.x.faces[grid.x.len()]);
    // The bottom of the well; where that is a stop, a little into the domain from it.
    let bottom = scaling.rest_point();
    let at = if bottom == lo {
        lo + 0.5f64.min(0.3 * (hi - lo))
    } else if bottom == hi {
        hi - 0.5f64.min(0.3 * (hi - lo))
    } else {
        bottom
    };
    grid.cell(nearest(&grid.x.centres, at), nearest(&grid.v.centres, 0.0))
}

/// Solves the stationary problem on `grid`.
///
/// # Errors
/// [`ExactError::Solver`] when the factorisation fails (out of memory, or a singular
/// pivot), or when the solution is not finite.
pub(crate) fn solve(grid: Grid, scaling: &Scaling) -> Result<Solution, ExactError> {
    let n = grid.cells();
    let pinned = pin(&grid, scaling);
    let mesh = Mesh::new(grid, scaling);
    let mut entries: Entries = operator(&mesh, scaling);
    entries.retain(|t| t.row != pinned);
    entries.push(Triplet::new(pinned, pinned, 1.0));
    let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
        .map_err(|e| ExactError::Solver(format!("assembly: {e:?}")))?;
    drop(entries);
    let lu = matrix
        .sp_lu()
        .map_err(|e| ExactError::Solver(format!("sparse LU: {e:?}")))?;
    let rhs = Col::<f64>::from_fn(n, |k| if k == pinned { 1.0 } else { 0.0 });
    let x = lu.solve(&rhs);
    let mut solution = Solution {
        q: (0..n).map(|k| x[k]).collect(),
        mesh,
    };
    let grid = &solution.mesh.grid;
    let mass: f64 = (0..grid.x.len())
        .flat_map(|i| (0..grid.v.len()).map(move |j| (i, j)))
        .map(|(i, j)| solution.mass(i, j))
        .sum();
    if !mass.is_finite() || mass <= 0.0 {
        return Err(ExactError::Solver(
            "the linear solve gave no finite density".into(),
        ));
    }
    solution.q.iter_mut().for_each(|q| *q /= mass);
    Ok(solution)
}
