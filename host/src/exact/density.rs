//! The densities of one solution at arbitrary points, in reduced units: the scheme's own
//! model of the density, `q` constant in each cell times the exact Gibbs factor
//! `exp(-H)`. Every marginal then integrates to its cells' masses exactly, so the
//! densities are normalised and agree with the moments. Beyond the domain (reduced
//! energy above 22) every density is taken as zero.

use super::assemble::Mesh;
use super::grid::Axis;
use super::scaling::Scaling;
use super::solve::Solution;
use core::f64::consts::{FRAC_PI_2, PI};
use vibro_core::special::GK15;

/// The cell of `axis` holding `t`, or `None` outside the axis.
fn cell_of(axis: &Axis, t: f64) -> Option<usize> {
    let inside = t >= axis.faces[0] && t <= axis.faces[axis.len()];
    inside.then(|| axis.faces.partition_point(|&f| f <= t).clamp(1, axis.len()) - 1)
}

impl Solution {
    fn q(&self, i: usize, j: usize) -> f64 {
        self.q[self.mesh.grid.cell(i, j)]
    }

    /// The joint density at `(x, v)`, `x >= 0`.
    pub fn joint(&self, scaling: &Scaling, x: f64, v: f64) -> f64 {
        let grid = &self.mesh.grid;
        match (cell_of(&grid.x, x), cell_of(&grid.v, v)) {
            (Some(i), Some(j)) => {
                self.q(i, j) * (-(scaling.potential(x) - scaling.floor + 0.5 * v * v)).exp()
            }
            _ => 0.0,
        }
    }

    /// The displacement marginal at `x >= 0`: `exp(-U(x)) sum_j q_ij int_j exp(-V^2/2) dV`.
    pub fn displacement(&self, scaling: &Scaling, x: f64) -> f64 {
        let Mesh { grid, gv, .. } = &self.mesh;
        cell_of(&grid.x, x).map_or(0.0, |i| {
            let sum: f64 = (0..grid.v.len()).map(|j| self.q(i, j) * gv.mass[j]).sum();
            sum * scaling.gibbs(x)
        })
    }

    /// The probability of `lo <= x <= hi` under the displacement marginal: one G7K15
    /// panel per piece between the grid's faces, where the marginal jumps, so each
    /// panel integrates a smooth `exp(-U)` (to the scheme's own model, not its order).
    pub fn displacement_mass(&self, scaling: &Scaling, lo: f64, hi: f64) -> f64 {
        let faces = &self.mesh.grid.x.faces;
        let (start, end) = self.x_ends();
        let (lo, hi) = (lo.max(start), hi.min(end));
        if lo >= hi {
            return 0.0;
        }
        let inner = faces.iter().copied().filter(|&f| f > lo && f < hi);
        let cuts: Vec<f64> = core::iter::once(lo).chain(inner).chain([hi]).collect();
        (cuts.windows(2))
            .map(|w| {
                let mut density = |x: f64| Ok(self.displacement(scaling, x));
                GK15.panel(&mut density, w[0], w[1])
                    .map_or(0.0, |e| e.value)
            })
            .sum()
    }

    /// The velocity marginal at `v` (not symmetric for `r < 1`).
    pub fn velocity(&self, v: f64) -> f64 {
        let Mesh { grid, gx, .. } = &self.mesh;
        cell_of(&grid.v, v).map_or(0.0, |j| {
            let sum: f64 = (0..grid.x.len()).map(|i| self.q(i, j) * gx.mass[i]).sum();
            sum * (-0.5 * v * v).exp()
        })
    }

    /// The energy density at `h` (at least the domain's floor): the joint density
    /// integrated over the level set `H = h`, `int dx (p(x, v) + p(x, -v)) / v`, in a
    /// variable that removes the turning points' square roots: the angle
    /// `x = A sin(theta)` where the orbit is one interval (a single well, or a double
    /// well above its barrier), `x^2 = m + d sin(phi)` in each well below the barrier.
    pub fn energy(&self, scaling: &Scaling, h: f64) -> f64 {
        // As many panels as cells cross the orbit: q jumps at each face, which one
        // panel per cell integrates to the scheme's own order.
        let panels = 2 * self.mesh.grid.x.len();
        if scaling.alpha < 0.0 && h < 0.0 {
            return self.energy_in_wells(scaling, h, panels);
        }
        let amplitude = scaling.amplitude(h);
        let (lo, hi) = self.x_ends();
        // At a zero amplitude, the limit of the angle of a point as the orbit shrinks.
        let angle = |x: f64| match amplitude {
            0.0 => FRAC_PI_2 * x.signum() * f64::from(u8::from(x != 0.0)),
            _ => (x / amplitude).clamp(-1.0, 1.0).asin(),
        };
        let stretch = |s2: f64| {
            (scaling.alpha + 0.5 * scaling.gamma * amplitude * amplitude * (1.0 + s2)).sqrt()
        };
        let integrand = |theta: f64| {
            let (s, c) = theta.sin_cos();
            let root = stretch(s * s);
            let (x, v) = (amplitude * s, amplitude * c * root);
            Ok((self.joint(scaling, x, v) + self.joint(scaling, x, -v)) / root)
        };
        self.panels(integrand, (angle(lo), angle(hi)), panels)
    }

    /// [`Solution::energy`] below a double well's barrier: in each well
    /// `x^2 = m + d sin(phi)`, with `m = -alpha / gamma` and `d` the half-width in `x^2`,
    /// where `v = sqrt(gamma / 2) d cos(phi)` and `dx / v = dphi / (2 x sqrt(gamma / 2))`.
    fn energy_in_wells(&self, scaling: &Scaling, h: f64, panels: usize) -> f64 {
        let (alpha, gamma) = (scaling.alpha, scaling.gamma);
        let (m, d) = (
            -alpha / gamma,
            (alpha * alpha + 4.0 * gamma * h).max(0.0).sqrt() / gamma,
        );
        let (lo, hi) = self.x_ends();
        let scale = (0.5 * gamma).sqrt();
        let phi = |x: f64| ((x * x - m) / d).clamp(-1.0, 1.0).asin();
        let (inner, outer) = ((m - d).max(0.0).sqrt(), (m + d).sqrt());
        let mut total = 0.0;
        for sign in [1.0, -1.0] {
            // The well's part of the domain, as |x| from the inner to the outer turning point.
            let (a, b) = if sign > 0.0 { (lo, hi) } else { (-hi, -lo) };
            let (from, to) = (inner.max(a), outer.min(b));
            if d == 0.0 && from >= a && from <= b {
                // At the well's bottom: the integrand's limit, constant in phi.
                let x = sign * m.sqrt();
                total += PI * 2.0 * self.joint(scaling, x, 0.0) / (2.0 * m.sqrt() * scale);
                continue;
            }
            if from >= to {
                continue;
            }
            let integrand = |p: f64| {
                let (s, c) = p.sin_cos();
                let x = (m + d * s).max(0.0).sqrt();
                let v = scale * d * c;
                let joint = self.joint(scaling, sign * x, v) + self.joint(scaling, sign * x, -v);
                Ok(joint / (2.0 * x * scale))
            };
            total += self.panels(integrand, (phi(from), phi(to)), panels / 2);
        }
        total
    }

    /// The ends of the displacement axis.
    fn x_ends(&self) -> (f64, f64) {
        let faces = &self.mesh.grid.x.faces;
        (faces[0], faces[faces.len() - 1])
    }

    /// The integral of `f` over `[lo, hi]` in `panels` equal G7K15 panels.
    fn panels(
        &self,
        mut f: impl FnMut(f64) -> Result<f64, vibro_core::Error>,
        (lo, hi): (f64, f64),
        panels: usize,
    ) -> f64 {
        let width = (hi - lo) / panels as f64;
        (0..panels)
            .map(|k| {
                let start = lo + k as f64 * width;
                GK15.panel(&mut f, start, start + width)
                    .map_or(0.0, |e| e.value)
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::super::solve::solve;
    use super::*;

    /// The displacement marginal's bin masses add up to its cells' masses: split at
    /// the faces, each piece's panel integrates `exp(-U)` to round-off, so bins that
    /// tile the axis (their edges off the faces) sum to one, and a bin inside one cell
    /// has that cell's share.
    #[test]
    fn displacement_bins_tile_the_cells_masses() {
        let params = vibro_core::Params::new(1.0, 0.3, 1.0, 0.6, 0.7, 1.0).unwrap();
        let scaling = Scaling::new(&params);
        let grid = super::super::refine::grid(40, &scaling);
        let x_max = scaling.upper.at;
        let solution = solve(grid, &scaling).unwrap();
        let edges: Vec<f64> = (0..=37).map(|k| x_max * k as f64 / 37.0).collect();
        let total: f64 = (edges.windows(2))
            .map(|w| solution.displacement_mass(&scaling, w[0], w[1]))
            .sum();
        assert!((total - 1.0).abs() < 1e-12, "{total}");
        let beyond = solution.displacement_mass(&scaling, -1.0, 0.0)
            + solution.displacement_mass(&scaling, x_max, 2.0 * x_max);
        assert_eq!(beyond, 0.0);
        let faces = &solution.mesh.grid.x.faces;
        let whole_cell = solution.displacement_mass(&scaling, faces[5], faces[6]);
        let halves = solution.displacement_mass(&scaling, faces[5], 0.5 * (faces[5] + faces[6]))
            + solution.displacement_mass(&scaling, 0.5 * (faces[5] + faces[6]), faces[6]);
        assert!((whole_cell - halves).abs() < 1e-15 * whole_cell.max(1e-300) + 1e-18);
    }

    /// Undershoots of the unlimited second-order upwinding stay below 1e-7 of the peak,
    /// far below every tolerance the solver accepts, so clamping the printed densities
    /// at zero changes nothing that matters.
    #[test]
    fn undershoots_are_negligible() {
        for (r, b) in [(0.9, 0.01), (0.5, 0.3), (0.2, 0.3)] {
            let params = vibro_core::Params::new(1.0, b, 1.0, 0.3, r, 1.0).unwrap();
            let scaling = Scaling::new(&params);
            let grid = super::super::refine::grid(80, &scaling);
            let solution = solve(grid, &scaling).unwrap();
            let grid = &solution.mesh.grid;
            let density = |i: usize, j: usize| {
                solution.q(i, j)
                    * (-(scaling.potential(grid.x.centres[i]) + 0.5 * grid.v.centres[j].powi(2)))
                        .exp()
            };
            let cells = (0..grid.x.len()).flat_map(|i| (0..grid.v.len()).map(move |j| (i, j)));
            let (low, peak) = cells.fold((0.0f64, 0.0f64), |(lo, hi), (i, j)| {
                (lo.min(density(i, j)), hi.max(density(i, j)))
            });
            assert!(low >= -1e-7 * peak, "r = {r}: {low} against peak {peak}");
        }
    }
}
