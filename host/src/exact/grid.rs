//! The tensor grid of the finite volumes: graded toward each stop and toward `V = 0`,
//! where the rebound map concentrates the density and, for `r < 1`, the density is
//! singular at the stop's corner (docs/theory.md, "Slow impacts").

/// One axis: faces, centres and widths of its cells.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Axis {
    /// Cell faces, increasing; `faces.len() == cells + 1`.
    pub faces: Vec<f64>,
    /// Cell centres (midpoints of the faces).
    pub centres: Vec<f64>,
    /// Cell widths.
    pub widths: Vec<f64>,
}

impl Axis {
    fn from_faces(faces: Vec<f64>) -> Self {
        let centres = faces.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        let widths = faces.windows(2).map(|w| w[1] - w[0]).collect();
        Axis {
            faces,
            centres,
            widths,
        }
    }

    /// `cells` cells on `[lo, hi]`, graded toward each end that is a wall (`toward`:
    /// lower, upper): faces at `lo + (hi - lo) (i / cells)^grading` toward the lower
    /// one alone, mirrored toward the upper one, half the cells toward each for two,
    /// evenly spaced for none.
    pub fn between(cells: usize, (lo, hi): (f64, f64), grading: f64, toward: (bool, bool)) -> Self {
        let span = hi - lo;
        let faces = match toward {
            (true, false) => graded_faces(cells, span, grading)
                .iter()
                .map(|&t| lo + t)
                .collect(),
            (false, true) => graded_faces(cells, span, grading)
                .iter()
                .rev()
                .map(|&t| hi - t)
                .collect(),
            (true, true) => {
                let half = graded_faces(cells.div_ceil(2), 0.5 * span, grading);
                let mut faces: Vec<f64> = half.iter().map(|&t| lo + t).collect();
                faces.extend(half.iter().rev().skip(1).map(|&t| hi - t));
                faces
            }
            (false, false) => graded_faces(cells, span, 1.0)
                .iter()
                .map(|&t| lo + t)
                .collect(),
        };
        Self::from_faces(faces)
    }

    /// `2 half` cells on `[-length, length]`, graded toward 0 on both sides alike.
    pub fn graded_symmetric(half: usize, length: f64, grading: f64) -> Self {
        let positive = graded_faces(half, length, grading);
        let mut faces: Vec<f64> = positive.iter().rev().map(|&v| -v).collect();
        faces.extend_from_slice(&positive[1..]);
        Self::from_faces(faces)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.centres.len()
    }
}

fn graded_faces(cells: usize, length: f64, grading: f64) -> Vec<f64> {
    (0..=cells)
        .map(|i| length * (i as f64 / cells as f64).powf(grading))
        .collect()
}

/// The grid: displacement cells `i` between the domain's ends, velocity cells `j` on
/// `[-v_max, v_max]`; the unknown of cell `(i, j)` is at `i * nv + j`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Grid {
    /// The displacement axis.
    pub x: Axis,
    /// The velocity axis.
    pub v: Axis,
}

impl Grid {
    /// Index of cell `(i, j)` in the unknown vector.
    pub fn cell(&self, i: usize, j: usize) -> usize {
        i * self.v.len() + j
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.x.len() * self.v.len()
    }
}
