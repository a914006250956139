//! The densities at a point with their estimated errors, and the points where a density
//! is singular (docs/theory.md, "The exact stationary law": below `r = 1` the density
//! grows without bound toward the stop's slow-impact corner `x = 0, v = 0`, so its value
//! there is the grid's, not the law's).

use super::assemble::Side;
use super::Exact;
use crate::law::PdfKind;

/// A density's pointwise change per level continued to its limit: the scheme's density
/// is constant in each cell (times the Gibbs factor), so at a point it converges like the
/// cell width, by `1/sqrt(2)` per level, and the error of the finest level is its last
/// change times `1 / (sqrt(2) - 1)`.
const POINTWISE_TAIL: f64 = 1.0 / (core::f64::consts::SQRT_2 - 1.0);

impl Exact {
    /// The density `kind` at `point` (`[x1, x2]` for the joint density, one number
    /// otherwise) with its estimated absolute error: the larger of its last two changes
    /// between levels, continued to the limit (a point falls at another place in each
    /// level's cells, so one change alone can be small by accident; infinite with fewer
    /// than three levels).
    pub fn pdf_with_error(&self, kind: PdfKind, point: &[f64]) -> (f64, f64) {
        let solutions = &self.refined.solutions;
        let at = |k: usize| self.density(&solutions[k], kind, point);
        let n = solutions.len();
        let finest = self.pdf_at(kind, point);
        if n < 3 {
            return (finest, f64::INFINITY);
        }
        let (previous, before) = (at(n - 2), at(n - 3));
        let change = (finest - previous).abs().max((previous - before).abs());
        (finest, POINTWISE_TAIL * change)
    }

    /// Whether the density `kind` is singular at `point`: at a stop with `r < 1`,
    /// inside the finest grid's corner cell there (the displacement within the stop's
    /// cell, the energy within the corner cell's of the stop's potential, the joint
    /// point in the cell itself), where each refinement raises the value.
    pub fn is_singular(&self, kind: PdfKind, point: &[f64]) -> bool {
        let s = &self.scaling;
        let mesh = &self.refined.finest().mesh;
        let (faces, n) = (&mesh.grid.x.faces, mesh.grid.x.len());
        let half = mesh.grid.v.len() / 2;
        let v_face = mesh.grid.v.faces[half + 1];
        let v_edge = v_face * s.rate * s.length;
        let corners = mesh.walls.iter().filter(|&&(_, r)| r < 1.0);
        corners.into_iter().any(|&(side, _)| {
            let (wall, inner) = match side {
                Side::Lower => (faces[0], faces[1]),
                Side::Upper => (faces[n], faces[n - 1]),
            };
            let near = |x: f64| (x - wall * s.length).abs() < ((inner - wall) * s.length).abs();
            let u_wall = s.potential(wall);
            match kind {
                PdfKind::Displacement => near(point[0]),
                PdfKind::Energy => {
                    (point[0] - u_wall * s.energy).abs()
                        < ((s.potential(inner) - u_wall).abs() + 0.5 * v_face.powi(2)) * s.energy
                }
                PdfKind::Joint => near(point[0]) && point[1].abs() < v_edge,
                PdfKind::Velocity => false,
            }
        })
    }
}
