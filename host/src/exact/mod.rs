//! The exact stationary law of the impacting system: its Fokker-Planck equation on
//! `x >= 0` with the rebound as boundary condition, solved by finite volumes
//! (docs/theory.md, "The exact stationary law"). No averaging: the judge of the
//! averaged theories and of the Monte Carlo below their noise floor.
//!
//! ```no_run
//! use vibro::exact::{Exact, Target};
//! use vibro_core::{Params, Statistic};
//! let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
//! let exact = Exact::solve(&params, &Target::default()).expect("converges");
//! let (m, e) = (exact.moments(), exact.error_estimate());
//! println!("E[H] = {} +- {}", m[Statistic::MeanEnergy], e[Statistic::MeanEnergy]);
//! println!("p_X2(0.1) = {}, p_X2(-0.1) = {}", exact.pdf_velocity(0.1), exact.pdf_velocity(-0.1));
//! # Ok::<(), vibro_core::Error>(())
//! ```

mod assemble;
mod density;
mod grid;
mod impacts;
mod moments;
mod pointwise;
mod refine;
mod scaling;
mod solve;
mod weights;

pub use impacts::slow_impact_exponent;
pub use moments::Moments;
pub use refine::{Level, Target};

use crate::law::PdfKind;
use assemble::Side;
use refine::Refined;
use scaling::Scaling;
use vibro_core::{Param, Params, Statistic, Statistics};

/// The smallest restitution the solver accepts: below it the slow impacts of the
/// corner dominate (`theta = 0.105` at `r = 0.2`) and toward `r_c = 0.163` the mass
/// comes to rest at the stop, where the density problem no longer holds.
pub const MIN_RESTITUTION: f64 = 0.2;

/// The default tolerance of `vibro stats` and `vibro pdf`: the relative error of the
/// required outputs. At it every model of the 20-model grid of docs/bench/exact.md
/// takes at most a few seconds and half a gigabyte.
pub const DEFAULT_TOL: f64 = 1e-3;

/// The default tolerance of the exact law as the judge of a Monte Carlo run (`vibro
/// compare`): well below the standard errors of a run.
pub const JUDGE_TOL: f64 = 1e-4;

/// The smallest tolerance accepted: a little above the domain's truncation (6.4e-9).
pub const MIN_TOL: f64 = 1e-8;

/// The default cell budget of one level: what the sparse LU's memory allows on a small
/// machine (docs/bench/exact.md has the memory of each tolerance).
pub const DEFAULT_MAX_CELLS: usize = 420_000;

impl Target {
    /// The statistics a default target requires: the bulk means `E[H]`, `E[x]`,
    /// `E[v^2]` and the flux's rate and mean speed (`E[x^2]` is computed beside them,
    /// to the accuracy the same grids give it).
    pub const FIVE: [Statistic; 5] = [
        Statistic::MeanEnergy,
        Statistic::MeanDisplacement,
        Statistic::VelocityVariance,
        Statistic::ImpactRate,
        Statistic::MeanImpactSpeed,
    ];

    /// The bulk means a density rests on: `E[H]`, `E[x]`, `E[v^2]`.
    pub const BULK: [Statistic; 3] = [
        Statistic::MeanEnergy,
        Statistic::MeanDisplacement,
        Statistic::VelocityVariance,
    ];
}

impl Default for Target {
    fn default() -> Self {
        Target {
            tol: DEFAULT_TOL,
            required: Target::FIVE.to_vec(),
            max_cells: DEFAULT_MAX_CELLS,
            impact_speeds: Vec::new(),
            impact_totals: false,
        }
    }
}

/// The impacts at one stop ([`Exact::stops`]): each value with its estimated relative
/// error, in model units.
#[derive(Debug, Clone, PartialEq)]
pub struct StopImpacts {
    /// Where the stop is.
    pub position: f64,
    /// Its restitution.
    pub r: f64,
    /// Impacts per unit time, slow ones included.
    pub impact_rate: (f64, f64),
    /// Their mean incoming speed.
    pub mean_impact_speed: (f64, f64),
    /// Impacts per unit time faster than each speed asked for.
    pub rates_above: Vec<(f64, f64)>,
}

/// Why the exact solver gave no number.
#[derive(Debug, Clone, PartialEq)]
pub enum ExactError {
    /// The model or the target lies outside what the solver handles: the parameter,
    /// and why (a phrase that follows its name).
    Unsupported {
        /// The parameter at fault.
        param: Param,
        /// Why.
        reason: String,
    },
    /// The refinement ran out of its cell budget before an output met the tolerance.
    NotConverged {
        /// The statistic that missed it ([`Statistic::key`]).
        quantity: &'static str,
        /// Its estimated relative error on the finest grid (`None`: no estimate, the
        /// differences between grids did not shrink).
        estimate: Option<f64>,
        /// The tolerance asked for.
        tol: f64,
        /// Cells of the finest grid solved.
        cells: usize,
    },
    /// The linear algebra failed.
    Solver(String),
    /// [`crate::engine::interrupt`] was called during the refinement.
    Interrupted,
}

impl std::fmt::Display for ExactError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ExactError::Unsupported { param, reason } => write!(f, "{param} {reason}"),
            ExactError::Solver(m) => f.write_str(m),
            ExactError::Interrupted => f.write_str("interrupted"),
            ExactError::NotConverged {
                quantity,
                estimate,
                tol,
                cells,
            } => {
                let got = estimate.map_or(
                    "no estimate (the grids disagree without converging)".into(),
                    |e| format!("estimated relative error {e:.1e}"),
                );
                write!(
                    f,
                    "the exact solver did not reach its tolerance {tol:e} for {quantity}: {got} on the finest grid the cell budget allows ({cells} cells)"
                )
            }
        }
    }
}

impl ExactError {
    /// For [`ExactError::NotConverged`]: whether the output that missed is an impact
    /// statistic, which the slow impacts of small r keep from converging
    /// (docs/theory.md, section 7), rather than a bulk moment.
    pub fn missed_an_impact_statistic(&self) -> bool {
        matches!(self, ExactError::NotConverged { quantity, .. }
            if quantity.starts_with("impact") || *quantity == "mean_impact_speed")
    }
}

impl std::error::Error for ExactError {}

/// The exact stationary law of one model, refined to a tolerance.
#[derive(Debug, Clone)]
pub struct Exact {
    params: Params,
    scaling: Scaling,
    refined: Refined,
    tol: f64,
}

impl Exact {
    /// Solves the stationary Fokker-Planck equation of `params` on finer and finer
    /// grids until the outputs `target` requires meet its tolerance.
    ///
    /// # Errors
    /// [`ExactError::Unsupported`] for `r < 0.2`, or for `b = 0` with `r = 1` (no
    /// stationary law); [`ExactError::NotConverged`] when the cell budget ends first;
    /// [`ExactError::Solver`] when the linear algebra fails; [`ExactError::Interrupted`]
    /// when [`crate::engine::interrupt`] is called (checked between grids).
    pub fn solve(params: &Params, target: &Target) -> Result<Self, ExactError> {
        Self::check(params, target)?;
        Self::refined_by(params, target.tol, |scaling| {
            refine::refine(scaling, &Self::for_scene(params, scaling, target))
        })
    }

    /// `target` without what the scene leaves undefined (impact statistics with no
    /// stop) or fixes by symmetry ([`Exact::fixed`]).
    fn for_scene(params: &Params, scaling: &Scaling, target: &Target) -> Target {
        let needed = |q: &Statistic| Self::fixed(params, scaling, *q).is_none();
        Target {
            required: target.required.iter().copied().filter(needed).collect(),
            ..target.clone()
        }
    }

    /// The value of `q` the scene fixes, if any: `E[x] = 0` where the solver's domain is
    /// its own mirror image under `x -> -x` (no wall, far stops dropped, or two stops at
    /// `-d` and `d` with one `r`; the potential is even), and no impact without a stop.
    fn fixed(params: &Params, scaling: &Scaling, q: Statistic) -> Option<f64> {
        let (lower, upper) = (scaling.lower, scaling.upper);
        let mirror = lower.at == -upper.at && lower.wall == upper.wall;
        let symmetric = q == Statistic::MeanDisplacement && mirror;
        (symmetric || !q.is_defined_for(params)).then_some(0.0)
    }

    /// [`Exact::solve`] with the bulk moments (`E[H]`, `E[x]`, `E[v^2]`) required to
    /// `tol`, the rest of the default target as it is.
    ///
    /// # Errors
    /// As [`Exact::solve`].
    pub fn solve_bulk(params: &Params, tol: f64) -> Result<Self, ExactError> {
        let target = Target {
            tol,
            required: Target::BULK.to_vec(),
            ..Target::default()
        };
        Self::solve(params, &target)
    }

    /// The law of `params` from a refinement of its reduced model.
    fn refined_by(
        params: &Params,
        tol: f64,
        refine: impl FnOnce(&Scaling) -> Result<Refined, ExactError>,
    ) -> Result<Self, ExactError> {
        let scaling = Scaling::new(params);
        let mut refined = refine(&scaling)?;
        for q in Statistic::ALL {
            if let Some(value) = Self::fixed(params, &scaling, q) {
                refined.moments[q] = value;
                refined.estimate[q] = 0.0;
            }
        }
        Ok(Exact {
            params: *params,
            scaling,
            refined,
            tol,
        })
    }

    /// The tolerance the law was refined to (for [`Exact::solve_to_budget`], the
    /// default one): an output whose estimate exceeds it has not converged.
    pub fn tol(&self) -> f64 {
        self.tol
    }

    /// `value` where its estimated relative error meets [`Exact::tol`], else `None`.
    pub fn converged(&self, (value, estimate): (f64, f64)) -> Option<f64> {
        (estimate <= self.tol).then_some(value)
    }

    /// Whether the solver treats the scene of `params`: every scene whose stops all
    /// have `r` of at least [`MIN_RESTITUTION`] (one stop anywhere, two, or none; a
    /// single or a double well).
    ///
    /// # Errors
    /// [`ExactError::Unsupported`] naming the restitution below it.
    pub fn supports(params: &Params) -> Result<(), ExactError> {
        let stops = params.stops();
        // The upper stop's r is --r's unless it was given its own.
        let upper_param = |r: f64| {
            if r == params.r() {
                Param::R
            } else {
                Param::UpperR
            }
        };
        let lowest = [
            (Param::R, stops.lower().map(|s| s.r())),
            (
                stops.upper().map_or(Param::UpperR, |s| upper_param(s.r())),
                stops.upper().map(|s| s.r()),
            ),
        ];
        for (param, r) in lowest {
            if let Some(r) = r.filter(|&r| r < MIN_RESTITUTION) {
                return Err(ExactError::Unsupported {
                    param,
                    reason: format!(
                        "{r} is below {MIN_RESTITUTION}, where the exact solver stops: slow impacts dominate and below r_c = 0.163 the mass rests at the stop"
                    ),
                });
            }
        }
        Ok(())
    }

    /// What the solver refuses: a scene it does not treat ([`Exact::supports`]: a stop's
    /// `r` below [`MIN_RESTITUTION`]), no energy loss at all, a tolerance outside
    /// `[MIN_TOL, 1)`.
    fn check(params: &Params, target: &Target) -> Result<(), ExactError> {
        Self::supports(params)?;
        let scaling = Scaling::new(params);
        let barrier = scaling.barrier();
        if barrier > scaling::ENERGY_SPAN {
            return Err(ExactError::Unsupported {
                param: Param::A,
                reason: format!(
                    "and `c` make a double well whose barrier is {barrier:.0} energy scales high, above the solver's domain of {}: its wells exchange no probability on its grids; the Monte Carlo (vibro simulate) treats it",
                    scaling::ENERGY_SPAN
                ),
            });
        }
        let elastic = params.stops().iter().all(|s| s.r() == 1.0);
        if params.b_eff() == 0.0 && elastic {
            return Err(ExactError::Unsupported {
                param: Param::B,
                reason: "0 with `r` 1 leaves no stationary law: nothing removes energy".into(),
            });
        }
        if !(target.tol >= MIN_TOL && target.tol < 1.0) {
            return Err(ExactError::Unsupported {
                param: Param::ExactTol,
                reason: format!(
                    "must lie in [{MIN_TOL:e}, 1) (the domain ends where the Gibbs weight is exp(-22): no grid resolves less)"
                ),
            });
        }
        Ok(())
    }

    /// Solves every level that `max_cells` allows and returns the extrapolated outputs
    /// with their estimates, met or not (for tables that record their own accuracy,
    /// such as the `linear-exact` and `calibrated` loss models'). Read
    /// [`Exact::error_estimate`] before trusting a value.
    ///
    /// # Errors
    /// As [`Exact::solve`], except that it does not fail to converge.
    pub fn solve_to_budget(params: &Params, max_cells: usize) -> Result<Self, ExactError> {
        Self::check(params, &Target::default())?;
        Self::refined_by(params, DEFAULT_TOL, |scaling| {
            refine::refine_to_budget(scaling, max_cells)
        })
    }

    /// The model.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The five outputs, extrapolated from the levels (docs/theory.md, section 6,
    /// "Error estimate"), in the model's units. An output that was not required and
    /// cannot be extrapolated is the finest grid's value.
    pub fn moments(&self) -> Moments {
        self.refined.moments
    }

    /// The estimated relative error of each statistic: for one that cannot be
    /// extrapolated, the larger of its last two differences between levels (infinite
    /// with fewer than three levels).
    pub fn error_estimate(&self) -> Statistics<f64> {
        self.refined.estimate
    }

    /// Where the solution lives, in the model's units: `(x_max, v_max, h_max)`, the
    /// states of energy up to `h_max` (the density is zero beyond them), `x_max` the
    /// domain's upper end (see [`Exact::displacement_domain`] for both).
    pub fn domain(&self) -> (f64, f64, f64) {
        let s = &self.scaling;
        (
            s.upper.at * s.length,
            s.v_max() * s.rate * s.length,
            s.top() * s.energy,
        )
    }

    /// The displacements the solution covers, `(x_lo, x_hi)` in the model's units.
    pub fn displacement_domain(&self) -> (f64, f64) {
        let s = &self.scaling;
        (s.lower.at * s.length, s.upper.at * s.length)
    }

    /// Impacts per unit time faster than each of `speeds` (model units), each
    /// extrapolated over the levels as the moments are, with its estimated relative
    /// error (docs/theory.md, section 7): unlike the total rate at small `r`, these
    /// converge, since the grid resolves the speeds above a fixed one.
    pub fn rates_above(&self, speeds: &[f64]) -> Vec<(f64, f64)> {
        let s = &self.scaling;
        let speed = s.rate * s.length;
        (speeds.iter())
            .map(|&u| impacts::rate_above_levels(&self.refined.solutions, u / speed))
            .map(|(rate, estimate)| (rate * s.rate, estimate))
            .collect()
    }

    /// The total impact rate over all impacts, slow ones included: a limit in the depth
    /// of velocity resolved (`impacts::total_rate`), with its estimated relative error;
    /// at or below `r_c`, the finest grid's flux and its
    /// estimate.
    pub fn total_impact_rate(&self) -> (f64, f64) {
        let grid = (
            self.refined.moments[Statistic::ImpactRate],
            self.refined.estimate[Statistic::ImpactRate],
        );
        impacts::total_rate(&self.refined.solutions)
            .map_or(grid, |(rate, e)| (rate * self.scaling.rate, e))
    }

    /// The mean incoming speed of all impacts, slow ones included: the speed flux into
    /// the stop (which converges on the grids) over [`Exact::total_impact_rate`].
    pub fn total_mean_impact_speed(&self) -> (f64, f64) {
        let grid = (
            self.refined.moments[Statistic::MeanImpactSpeed],
            self.refined.estimate[Statistic::MeanImpactSpeed],
        );
        let speed = self.scaling.rate * self.scaling.length;
        impacts::total_mean_speed(&self.refined.solutions).map_or(grid, |(v, e)| (v * speed, e))
    }

    /// The impacts at each stop of the scene, lower first: its total rate and mean
    /// incoming speed (limits in depth, as [`Exact::total_impact_rate`]) and its rate
    /// above each of `speeds`, each with its estimated relative error, in model units.
    /// A stop beyond the domain's reach (its Gibbs weight below `exp(-22)`) has none.
    pub fn stops(&self, speeds: &[f64]) -> Vec<StopImpacts> {
        let s = &self.scaling;
        let speed = s.rate * s.length;
        let solutions = &self.refined.solutions;
        let stops = self.params.stops();
        let sides = [(stops.lower(), Side::Lower), (stops.upper(), Side::Upper)];
        (sides.into_iter())
            .filter_map(|(stop, side)| Some((stop?, side)))
            .map(|(stop, side)| {
                let wall = self.refined.finest().mesh.walls.iter().any(|w| w.0 == side);
                let totals = wall.then(|| impacts::totals_at(solutions, side, stop.r()));
                let [(rate, e_rate), (mean, e_mean)] =
                    totals.flatten().unwrap_or([(0.0, 0.0), (0.0, 0.0)]);
                let above = (speeds.iter())
                    .map(|&u| match wall {
                        true => impacts::rate_above_levels_at(solutions, side, u / speed),
                        false => (0.0, 0.0),
                    })
                    .map(|(rate, e)| (rate * s.rate, e))
                    .collect();
                StopImpacts {
                    position: stop.position(),
                    r: stop.r(),
                    impact_rate: (rate * s.rate, e_rate),
                    mean_impact_speed: (mean * speed, e_mean),
                    rates_above: above,
                }
            })
            .collect()
    }

    /// Every grid solved, coarsest first.
    pub fn levels(&self) -> &[Level] {
        &self.refined.levels
    }

    /// Wall seconds of the refinement: its levels and the checks between them.
    pub fn seconds(&self) -> f64 {
        self.refined.seconds
    }

    // The densities below are clamped at zero: second-order upwinding can undershoot by
    // up to about 1e-8 of the peak in the tails (tested below 1e-7 in `density`), far
    // below the solver's error.

    /// The joint density `pbar(x1, x2)` at `x1 >= 0`.
    pub fn pdf_joint(&self, x1: f64, x2: f64) -> f64 {
        self.pdf_at(PdfKind::Joint, &[x1, x2])
    }

    /// The displacement marginal `p_X1(x1)` at `x1 >= 0`.
    pub fn pdf_displacement(&self, x1: f64) -> f64 {
        self.pdf_at(PdfKind::Displacement, &[x1])
    }

    /// The density `kind` at `point` (`[x1, x2]` for the joint density, one number
    /// otherwise) on the finest grid.
    pub fn pdf_at(&self, kind: PdfKind, point: &[f64]) -> f64 {
        self.density(self.refined.finest(), kind, point)
    }

    /// The density `kind` of one level's solution at `point` (`[x1, x2]` for the joint
    /// density, one number otherwise), in the model's units.
    fn density(&self, solution: &solve::Solution, kind: PdfKind, point: &[f64]) -> f64 {
        let s = &self.scaling;
        let speed = s.rate * s.length;
        let value = match kind {
            PdfKind::Joint => {
                solution.joint(s, point[0] / s.length, point[1] / speed) / (s.length * speed)
            }
            PdfKind::Displacement => solution.displacement(s, point[0] / s.length) / s.length,
            PdfKind::Velocity => solution.velocity(point[0] / speed) / speed,
            PdfKind::Energy => solution.energy(s, point[0] / s.energy) / s.energy,
        };
        value.max(0.0)
    }

    /// The probability of `lo <= x1 <= hi` under the displacement marginal (a
    /// histogram bin's, integrated piece by piece between the grid's faces).
    pub fn displacement_probability(&self, lo: f64, hi: f64) -> f64 {
        let length = self.scaling.length;
        let mass = self
            .refined
            .finest()
            .displacement_mass(&self.scaling, lo / length, hi / length);
        mass.max(0.0)
    }

    /// The velocity marginal `p_X2(x2)` (not symmetric for `r < 1`).
    pub fn pdf_velocity(&self, x2: f64) -> f64 {
        self.pdf_at(PdfKind::Velocity, &[x2])
    }

    /// The energy density `p(H)` at `h >= 0`.
    pub fn pdf_energy(&self, h: f64) -> f64 {
        self.pdf_at(PdfKind::Energy, &[h])
    }
}
