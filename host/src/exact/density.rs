//! The densities of one solution at arbitrary points, in reduced units: `q` linearly
//! interpolated between cell centres (extrapolated beyond the first and last, as at
//! the wall), times the exact Gibbs factor `exp(-H)`. Beyond the domain (reduced energy
//! above 22) every density is taken as zero.

use super::assemble::Mesh;
use super::grid::Axis;
use super::scaling::Scaling;
use super::solve::Solution;
use vibro_core::special::GK15;

/// The two centres around `t` and their linear weights (extrapolating at the ends).
fn bracket(axis: &Axis, t: f64) -> [(usize, f64); 2] {
    let last = axis.len() - 1;
    let hi = axis.centres.partition_point(|&c| c <= t).clamp(1, last);
    let lo = hi - 1;
    let w = (t - axis.centres[lo]) / (axis.centres[hi] - axis.centres[lo]);
    [(lo, 1.0 - w), (hi, w)]
}

fn inside(axis: &Axis, t: f64) -> bool {
    t >= axis.faces[0] && t <= axis.faces[axis.len()]
}

impl Solution {
    fn q(&self, i: usize, j: usize) -> f64 {
        self.q[self.mesh.grid.cell(i, j)]
    }

    /// The joint density at `(x, v)`, `x >= 0`.
    pub fn joint(&self, scaling: &Scaling, x: f64, v: f64) -> f64 {
        let Mesh { grid, .. } = &self.mesh;
        if !inside(&grid.x, x) || !inside(&grid.v, v) {
            return 0.0;
        }
        let mut q = 0.0;
        for (i, wi) in bracket(&grid.x, x) {
            for (j, wj) in bracket(&grid.v, v) {
                q += wi * wj * self.q(i, j);
            }
        }
        (q * (-(scaling.potential(x) + 0.5 * v * v)).exp()).max(0.0)
    }

    /// The displacement marginal at `x >= 0`: `sum_j q(x, j) int_j exp(-V^2/2) dV`.
    pub fn displacement(&self, scaling: &Scaling, x: f64) -> f64 {
        let Mesh { grid, gv, .. } = &self.mesh;
        if !inside(&grid.x, x) {
            return 0.0;
        }
        let sum: f64 = bracket(&grid.x, x)
            .iter()
            .map(|&(i, w)| {
                w * (0..grid.v.len())
                    .map(|j| self.q(i, j) * gv.mass[j])
                    .sum::<f64>()
            })
            .sum();
        (sum * (-scaling.potential(x)).exp()).max(0.0)
    }

    /// The velocity marginal at `v` (not symmetric for `r < 1`).
    pub fn velocity(&self, v: f64) -> f64 {
        let Mesh { grid, gx, .. } = &self.mesh;
        if !inside(&grid.v, v) {
            return 0.0;
        }
        let sum: f64 = bracket(&grid.v, v)
            .iter()
            .map(|&(j, w)| {
                w * (0..grid.x.len())
                    .map(|i| self.q(i, j) * gx.mass[i])
                    .sum::<f64>()
            })
            .sum();
        (sum * (-0.5 * v * v).exp()).max(0.0)
    }

    /// The energy density at `h >= 0`: the joint density integrated over the level set
    /// `H = h`, `int dx (p(x, v) + p(x, -v)) / v`, in the angle `x = A sin(theta)` that
    /// removes the turning point's square root.
    pub fn energy(&self, scaling: &Scaling, h: f64) -> f64 {
        let amplitude = scaling.amplitude(h);
        let stretch =
            |s2: f64| (1.0 + 0.5 * scaling.gamma * amplitude * amplitude * (1.0 + s2)).sqrt();
        let integrand = |theta: f64| {
            let (s, c) = theta.sin_cos();
            let root = stretch(s * s);
            let (x, v) = (amplitude * s, amplitude * c * root);
            Ok((self.joint(scaling, x, v) + self.joint(scaling, x, -v)) / root)
        };
        // As many panels as cells cross the orbit: the interpolated q has a kink at
        // each centre, which one panel per cell integrates to the interpolation's order.
        let panels = 2 * self.mesh.grid.x.len();
        let width = core::f64::consts::FRAC_PI_2 / panels as f64;
        (0..panels)
            .map(|k| {
                let lo = k as f64 * width;
                GK15.panel(&mut |t| integrand(t), lo, lo + width)
                    .map_or(0.0, |e| e.value)
            })
            .sum()
    }
}
