//! The finite-volume operator of the stationary Fokker-Planck equation of the
//! impacting system (docs/theory.md, "The exact stationary law"):
//!
//! ```text
//! 0 = -V dp/dX + d/dV[ (X + gamma X^3 + beta V) p ] + D d2p/dV2,   X > 0,  D = sigma^2 / 2,
//! ```
//!
//! with the rebound as a flux condition at each stop: what leaves through the lower
//! stop at `V < 0` re-enters there at `-r V` (and through the upper one at `V > 0`, with
//! its own `r`). The unknown is `q = p / exp(-H)` (see `weights`); written
//! for `q`, the equation is
//!
//! ```text
//! 0 = g (-V dq/dX + U'(X) dq/dV) + d/dV[ g (D dq/dV + (beta - D) V q) ],   g = exp(-H).
//! ```
//!
//! Each row is the balance of one cell: the fluxes through its faces, so that every
//! column sums to zero and probability is conserved to rounding. `q` at an `X`-face is
//! reconstructed upwind at second order (linear from the two upwind cells; central at
//! the two faces where only one upwind cell exists); at a `V`-face it is interpolated
//! linearly. The far edges (reduced energy 22) close the domain by maps that conserve
//! probability (see `far_edges`).

use super::grid::{Axis, Grid};
use super::scaling::Scaling;
use super::weights::AxisWeights;
use faer::sparse::Triplet;

/// The operator's entries: `(row, column, value)`, duplicates summed.
pub(crate) type Entries = Vec<Triplet<usize, usize, f64>>;

/// A grid with its Gibbs weights: everything the operator and the moments need.
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    /// The cells.
    pub grid: Grid,
    /// Weights of the displacement axis.
    pub gx: AxisWeights,
    /// Weights of the velocity axis.
    pub gv: AxisWeights,
    /// The ends that are stops, each with its restitution.
    pub walls: Vec<(Side, f64)>,
}

impl Mesh {
    /// The weights of `grid` for the reduced model `scaling`.
    pub fn new(grid: Grid, scaling: &Scaling) -> Self {
        let gx = AxisWeights::displacement(&grid.x, scaling);
        let gv = AxisWeights::velocity(&grid.v);
        let ends = [(Side::Lower, scaling.lower), (Side::Upper, scaling.upper)];
        let walls = (ends.iter())
            .filter_map(|(side, edge)| Some((*side, edge.wall?)))
            .collect();
        Mesh {
            grid,
            gx,
            gv,
            walls,
        }
    }
}

/// The weights of a face value reconstructed linearly from two cell centres:
/// `q(face) = w_near q[near] + w_far q[far]`.
fn linear(axis: &Axis, face: f64, near: usize, far: usize) -> [(usize, f64); 2] {
    let t = (face - axis.centres[near]) / (axis.centres[far] - axis.centres[near]);
    [(near, 1.0 - t), (far, t)]
}

/// The upwind reconstruction in `X` at interior face `i` (between cells `i - 1` and
/// `i`) for a velocity of sign `positive`.
fn upwind_x(axis: &Axis, i: usize, positive: bool) -> [(usize, f64); 2] {
    let face = axis.faces[i];
    let last = axis.len() - 1;
    match (positive, i) {
        (true, 1) => linear(axis, face, 0, 1),
        (true, _) => linear(axis, face, i - 1, i - 2),
        (false, _) if i == last => linear(axis, face, last, last - 1),
        (false, _) => linear(axis, face, i, i + 1),
    }
}

/// One end of the displacement axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Side {
    /// The lower end (`X = faces[0]`): the mass leaves it at `V < 0`.
    Lower,
    /// The upper end: the mass leaves it at `V > 0`.
    Upper,
}

impl Side {
    /// The index of the face at this end.
    pub fn face(self, axis: &Axis) -> usize {
        match self {
            Side::Lower => 0,
            Side::Upper => axis.len(),
        }
    }

    /// The cell at this end and its neighbour.
    fn cells(self, axis: &Axis) -> (usize, usize) {
        match self {
            Side::Lower => (0, 1),
            Side::Upper => (axis.len() - 1, axis.len() - 2),
        }
    }

    /// The velocity cell that plays the part of `j` (a cell of `V < 0`, leaving the
    /// lower end) at this end: `j` itself, or its mirror `V -> -V` (the velocity axis
    /// is symmetric).
    pub fn mirrored(self, v: &Axis, j: usize) -> usize {
        match self {
            Side::Lower => j,
            Side::Upper => v.len() - 1 - j,
        }
    }
}

/// `q` at the end `side` of the axis, extrapolated from the two cells next to it.
pub(crate) fn at_wall(axis: &Axis, side: Side) -> [(usize, f64); 2] {
    let (near, far) = side.cells(axis);
    linear(axis, axis.faces[side.face(axis)], near, far)
}

/// Adds `flux * q[source]` leaving cell `from` and entering cell `to`.
fn transfer(entries: &mut Entries, from: usize, to: usize, source: usize, flux: f64) {
    entries.push(Triplet::new(from, source, -flux));
    entries.push(Triplet::new(to, source, flux));
}

/// Transport `V dp/dX` through the interior `X`-faces: `int V g_v dV * g_x(face) * q`.
fn transport(mesh: &Mesh, entries: &mut Entries) {
    let grid = &mesh.grid;
    for i in 1..grid.x.len() {
        for (j, &weight) in mesh.gv.flux.iter().enumerate() {
            let speed = weight * mesh.gx.at_face[i];
            for (k, w) in upwind_x(&grid.x, i, grid.v.centres[j] > 0.0) {
                let (lo, hi) = (grid.cell(i - 1, j), grid.cell(i, j));
                transfer(entries, lo, hi, grid.cell(k, j), speed * w);
            }
        }
    }
}

/// The far edges of the domain (reduced energy 22 above the floor): what leaves through
/// a far end of `X` at `V` re-enters there at `-V`, and what the force carries out
/// through `V = -v_max` (or `V = v_max`, where it pushes upward) re-enters at the other
/// end of the same column. Both maps conserve probability and leave the Gibbs law
/// `q = const` exact (a zero-flux edge would not: it bends `q` by O(1) in the edge
/// cells, and numerical diffusion carries that into the bulk). The error they make is
/// that of the domain: `exp(-22)`.
fn far_edges(mesh: &Mesh, scaling: &Scaling, entries: &mut Entries) {
    let grid = &mesh.grid;
    let nv = grid.v.len();
    let ends = [(Side::Lower, scaling.lower), (Side::Upper, scaling.upper)];
    for (side, _) in ends.into_iter().filter(|(_, edge)| edge.wall.is_none()) {
        let face = side.face(&grid.x);
        let (edge_cell, _) = side.cells(&grid.x);
        for j in (0..nv).filter(|&j| grid.v.centres[j] < 0.0) {
            let out = side.mirrored(&grid.v, j);
            let outflow = mesh.gv.flux[out].abs() * mesh.gx.at_face[face];
            for (i, w) in at_wall(&grid.x, side) {
                transfer(
                    entries,
                    grid.cell(edge_cell, out),
                    grid.cell(edge_cell, nv - 1 - out),
                    grid.cell(i, out),
                    outflow * w,
                );
            }
        }
    }
    let bottom = linear(&grid.v, grid.v.faces[0], 0, 1);
    let top = linear(&grid.v, grid.v.faces[nv], nv - 1, nv - 2);
    for i in 0..grid.x.len() {
        let force = mesh.gx.flux[i];
        // Out through the bottom where the force pushes down (U' > 0), else the top.
        let (edge, from, to, face) = if force >= 0.0 {
            (bottom, 0, nv - 1, 0)
        } else {
            (top, nv - 1, 0, nv)
        };
        let outflow = force.abs() * mesh.gv.at_face[face];
        for (j, w) in edge {
            transfer(
                entries,
                grid.cell(i, from),
                grid.cell(i, to),
                grid.cell(i, j),
                outflow * w,
            );
        }
    }
}

/// The force, drift and diffusion in `V` through the interior `V`-faces.
fn drift_diffusion(mesh: &Mesh, scaling: &Scaling, entries: &mut Entries) {
    let grid = &mesh.grid;
    let diffusion = 0.5 * scaling.sigma * scaling.sigma;
    let excess_drift = scaling.beta - diffusion;
    for j in 1..grid.v.len() {
        let face = grid.v.faces[j];
        let g_face = mesh.gv.at_face[j];
        let gap = grid.v.centres[j] - grid.v.centres[j - 1];
        let [(_, w_lo), (_, w_hi)] = linear(&grid.v, face, j - 1, j);
        for i in 0..grid.x.len() {
            // Flux from cell j-1 into cell j, per unit q: -(force + excess drift) q - D dq/dV.
            let advect = -(mesh.gx.flux[i] + mesh.gx.mass[i] * excess_drift * face) * g_face;
            let diffuse = mesh.gx.mass[i] * diffusion * g_face / gap;
            let (lo, hi) = (grid.cell(i, j - 1), grid.cell(i, j));
            transfer(entries, lo, hi, lo, advect * w_lo + diffuse);
            transfer(entries, lo, hi, hi, advect * w_hi - diffuse);
        }
    }
}

/// The share of the interval `[lo, hi]` (in `V > 0`) that falls in each cell of
/// `axis`, as `(cell, overlap_lo, overlap_hi)`.
fn overlaps(axis: &Axis, lo: f64, hi: f64) -> impl Iterator<Item = (usize, f64, f64)> + '_ {
    let start = axis.faces.partition_point(|&f| f <= lo).saturating_sub(1);
    (start..axis.len())
        .map_while(move |k| {
            (axis.faces[k] < hi).then(|| (k, axis.faces[k].max(lo), axis.faces[k + 1].min(hi)))
        })
        .filter(|&(_, o_lo, o_hi)| o_hi > o_lo)
}

/// The stops: at the lower one, the outflow of each cell with `V < 0` through it
/// re-enters the cells at the stop that its rebound interval `[r |V_hi|, r |V_lo|]`
/// covers, each receiving the flux of the incoming speeds that map into it (`q`
/// constant over the source cell, so the flux density is `|W| exp(-W^2 / 2)`); at the
/// upper one the same, mirrored in `V`, with its own `r`.
fn rebound(mesh: &Mesh, entries: &mut Entries) {
    for &(side, r) in &mesh.walls {
        rebound_at(mesh, side, r, entries);
    }
}

fn rebound_at(mesh: &Mesh, side: Side, r: f64, entries: &mut Entries) {
    let grid = &mesh.grid;
    let g = |w: f64| (-0.5 * w * w).exp();
    let face = side.face(&grid.x);
    let (wall_cell, _) = side.cells(&grid.x);
    for (j, &weight) in mesh
        .gv
        .flux
        .iter()
        .enumerate()
        .filter(|&(j, _)| grid.v.centres[j] < 0.0)
    {
        let outflow = -weight * mesh.gx.at_face[face];
        let (lo, hi) = (-r * grid.v.faces[j + 1], -r * grid.v.faces[j]);
        let from = side.mirrored(&grid.v, j);
        for (k, o_lo, o_hi) in overlaps(&grid.v, lo, hi) {
            let share = (g(o_lo / r) - g(o_hi / r)) / -weight;
            for (i, w) in at_wall(&grid.x, side) {
                transfer(
                    entries,
                    grid.cell(wall_cell, from),
                    grid.cell(wall_cell, side.mirrored(&grid.v, k)),
                    grid.cell(i, from),
                    outflow * share * w,
                );
            }
        }
    }
}

/// The whole operator: `(A q)[cell]` is the rate of change of the cell's mass.
pub(crate) fn operator(mesh: &Mesh, scaling: &Scaling) -> Entries {
    let mut entries = Entries::with_capacity(mesh.grid.cells() * 14);
    transport(mesh, &mut entries);
    far_edges(mesh, scaling, &mut entries);
    drift_diffusion(mesh, scaling, &mut entries);
    rebound(mesh, &mut entries);
    entries
}
