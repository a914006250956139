//! The stationary law a command evaluates: one of the averaged theories of the core, or
//! the exact solution of the impacting system's Fokker-Planck equation
//! ([`crate::exact`]). `vibro pdf` and `vibro stats` take either through `--theory`;
//! the Python package builds one per model and evaluates it on arrays.

use crate::error::Error;
use crate::exact::{Exact, ExactError, Target, DEFAULT_TOL};
use crate::io::{check_finite, params_json, params_json_of};
use crate::named::Named;
use serde_json::{json, Value};
use vibro_core::{Averaged, LossModel, Param, Params, Statistic};

/// A stationary law by name: one of the averaged theories, or the exact one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Theory {
    /// The paper as published (misprints fixed): kappa = 1 - r, eq. 20.
    Paper,
    /// Ivanov-type transformation: kappa = 2 (1 - r) / (1 + r).
    Ivanov,
    /// Exact energy lost per impact, spread over the half period: kappa = (1 - r^2) / 2.
    Energy,
    /// Sawtooth time average of the energy between impacts: kappa = (1 - r^2) / (1 + r^2).
    Sawtooth,
    /// Periodic jumps H -> r^2 H one half period apart, damping and noise between them
    /// (the sawtooth with damping; docs/fidelity.md).
    Jump,
    /// The loss factor with which the theory has the exact mean energy of the linear
    /// impact oscillator (its Fokker-Planck equation solved numerically; docs/fidelity.md).
    LinearExact,
    /// linear-exact with a correction for the cubic stiffness fitted to the exact
    /// Fokker-Planck solutions (docs/fidelity.md).
    Calibrated,
    /// The best of these on the validity map (docs/fidelity.md): today `calibrated`.
    Corrected,
    /// No averaging: the stationary Fokker-Planck equation of the impacting system
    /// itself, solved on refined grids to a tolerance (docs/theory.md).
    Exact,
}

impl Theory {
    /// The loss model of an averaged theory; `None` for `exact`.
    pub fn loss_model(self) -> Option<LossModel> {
        Some(match self {
            Theory::Paper => LossModel::Paper,
            Theory::Ivanov => LossModel::Ivanov,
            Theory::Energy => LossModel::EnergyJump,
            Theory::Sawtooth => LossModel::Sawtooth,
            Theory::Jump => LossModel::Jump,
            Theory::LinearExact => LossModel::LinearExact,
            Theory::Calibrated => LossModel::Calibrated,
            Theory::Corrected => LossModel::CORRECTED,
            Theory::Exact => return None,
        })
    }
}

impl Named for Theory {
    const ALL: &'static [Self] = &[
        Theory::Paper,
        Theory::Ivanov,
        Theory::Energy,
        Theory::Sawtooth,
        Theory::Jump,
        Theory::LinearExact,
        Theory::Calibrated,
        Theory::Corrected,
        Theory::Exact,
    ];

    /// The loss model's name, but for the two theories that are not one loss model by
    /// name.
    fn name(self) -> &'static str {
        match (self, self.loss_model()) {
            (Theory::Corrected, _) => "corrected",
            (_, Some(model)) => model.name(),
            (_, None) => "exact",
        }
    }

    fn help(self) -> &'static str {
        match self {
            Theory::Paper => "The paper as published (misprints fixed): kappa = 1 - r, eq. 20",
            Theory::Ivanov => "Ivanov-type transformation: kappa = 2 (1 - r) / (1 + r)",
            Theory::Energy => {
                "Exact energy lost per impact, spread over the half period: kappa = (1 - r^2) / 2"
            }
            Theory::Sawtooth => {
                "Sawtooth time average of the energy between impacts: kappa = (1 - r^2) / (1 + r^2)"
            }
            Theory::Jump => {
                "Periodic jumps H -> r^2 H one half period apart, damping and noise between them (the sawtooth with damping; docs/fidelity.md)"
            }
            Theory::LinearExact => {
                "The loss factor with which the theory has the exact mean energy of the linear impact oscillator (its Fokker-Planck equation solved numerically; docs/fidelity.md)"
            }
            Theory::Calibrated => {
                "linear-exact with a correction for the cubic stiffness fitted to the exact Fokker-Planck solutions (docs/fidelity.md)"
            }
            Theory::Corrected => {
                "The best of these on the validity map (docs/fidelity.md): today `calibrated`"
            }
            Theory::Exact => {
                "No averaging: the stationary Fokker-Planck equation of the impacting system itself, solved on refined grids to a tolerance (docs/theory.md). pdf, stats and compare"
            }
        }
    }
}

/// Which stationary density.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PdfKind {
    /// p(H), eqs. 27-29: at energies H >= 0.
    Energy,
    /// p_X1(x1), eq. 33: at displacements x1 >= 0.
    Displacement,
    /// p_X2(x2), eq. 34: at velocities.
    Velocity,
    /// pbar(x1, x2), eq. 32: at (x1, x2) pairs.
    Joint,
}

impl PdfKind {
    /// The numbers of one point: two for the joint density's `(x1, x2)`, else one.
    pub fn point_width(self) -> usize {
        if self == PdfKind::Joint {
            2
        } else {
            1
        }
    }
}

impl Named for PdfKind {
    const ALL: &'static [Self] = &[
        PdfKind::Energy,
        PdfKind::Displacement,
        PdfKind::Velocity,
        PdfKind::Joint,
    ];

    fn name(self) -> &'static str {
        match self {
            PdfKind::Energy => "energy",
            PdfKind::Displacement => "displacement",
            PdfKind::Velocity => "velocity",
            PdfKind::Joint => "joint",
        }
    }

    fn help(self) -> &'static str {
        match self {
            PdfKind::Energy => "p(H), eqs. 27-29; points are energies H >= 0",
            PdfKind::Displacement => "p_X1(x1), eq. 33; points are displacements x1 >= 0",
            PdfKind::Velocity => "p_X2(x2), eq. 34; points are velocities",
            PdfKind::Joint => "pbar(x1, x2), eq. 32; points are x1:x2 pairs",
        }
    }
}

/// Which outputs of the exact solver must meet the tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Needs<'a> {
    /// The bulk moments (`E[H]`, `E[x]`, `E[v^2]`): what the densities rest on.
    Bulk,
    /// The bulk and the impact statistics (`vibro stats`, `vibro compare`): the totals,
    /// and the rates above these speeds as far as the cell budget allows.
    Impacts(&'a [f64]),
}

impl Needs<'_> {
    /// The grid outputs that must converge: the bulk moments. The impact statistics are
    /// aimed at as far as the budget allows, and printed as not converged where they
    /// miss: at small r the slow impacts may keep them from converging.
    fn required(self) -> Vec<Statistic> {
        Target::BULK.to_vec()
    }

    fn impact_speeds(self) -> Vec<f64> {
        match self {
            Needs::Bulk => Vec::new(),
            Needs::Impacts(speeds) => speeds.to_vec(),
        }
    }
}

impl RateAbove {
    /// The rates `rates` (value and estimate) of the exact law `exact` above `speeds`,
    /// each converged where its estimate meets the law's tolerance.
    pub fn of_exact(exact: &Exact, speeds: &[f64], rates: &[(f64, f64)]) -> Vec<RateAbove> {
        (speeds.iter().zip(rates))
            .map(|(&speed, &(value, estimate))| RateAbove {
                speed,
                value,
                estimate: Some(estimate),
                converged: exact.converged((value, estimate)),
            })
            .collect()
    }
}

/// Impacts per unit time faster than one speed, from a law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateAbove {
    /// The speed (model units).
    pub speed: f64,
    /// The rate.
    pub value: f64,
    /// The exact solver's estimated relative error (`None` for an averaged theory,
    /// whose value is exact for its own model).
    pub estimate: Option<f64>,
    /// The value where it is one: always for an averaged theory, where the estimate
    /// meets the solver's tolerance for the exact law.
    pub converged: Option<f64>,
}

/// An averaged theory or the exact law, built from the model flags.
#[derive(Debug, Clone)]
pub enum Law {
    /// The paper's averaged theory with one of its loss models.
    Averaged(Box<Averaged>),
    /// The exact stationary law, refined to a tolerance.
    Exact(Box<Exact>),
}

impl Law {
    /// Builds the law `theory` names for `params`; `exact_tol` is the exact solver's
    /// tolerance (default [`DEFAULT_TOL`]) and `needs` the outputs it must meet it for.
    ///
    /// # Errors
    /// A tolerance given to an averaged theory (it has no grid to refine); the core's
    /// refusal of an averaged theory; the exact solver's refusal or failure to converge.
    pub fn new(
        params: &Params,
        theory: Theory,
        exact_tol: Option<f64>,
        needs: Needs,
    ) -> Result<Self, Error> {
        match theory.loss_model() {
            Some(loss) => {
                if exact_tol.is_some() {
                    return Err(Error::invalid(
                        Param::ExactTol,
                        format!(
                            "applies to `theory` exact only (the averaged theory '{}' has no grid to refine)",
                            theory.name()
                        ),
                    ));
                }
                Ok(Law::Averaged(Box::new(Averaged::new(*params, loss)?)))
            }
            None => Self::exact(params, exact_tol.unwrap_or(DEFAULT_TOL), needs),
        }
    }

    /// The law `theory` names, or without a name the default: the exact law at
    /// [`DEFAULT_TOL`] (or `exact_tol`) wherever it converges within the default cell
    /// budget, else (no `exact_tol` named) the averaged theory `corrected` with a
    /// warning saying why. Returns the law and the theory it is.
    ///
    /// # Errors
    /// As [`Law::new`]; without a name, the exact solver's refusal where `exact_tol` was
    /// named or the averaged theory refuses the model too, and an interrupted solve.
    pub fn chosen(
        params: &Params,
        theory: Option<Theory>,
        exact_tol: Option<f64>,
        needs: Needs,
    ) -> Result<(Self, Theory), Error> {
        if let Some(theory) = theory {
            return Ok((Self::new(params, theory, exact_tol, needs)?, theory));
        }
        let exact = Self::exact(params, exact_tol.unwrap_or(DEFAULT_TOL), needs);
        match exact {
            Ok(law) => Ok((law, Theory::Exact)),
            // A tolerance the user named is the exact law's to meet, or to refuse.
            Err(Error::Exact(why))
                if exact_tol.is_none() && !matches!(why, ExactError::Interrupted) =>
            {
                // The averaged theory first: where it refuses the model too, the exact
                // solver's reason is the one to give.
                let Ok(law) = Self::new(params, Theory::Corrected, None, needs) else {
                    return Err(Error::Exact(why));
                };
                crate::warnings::emit(&[format!(
                    "the exact law is not available here ({why}); these are the averaged theory 'corrected''s"
                )]);
                Ok((law, Theory::Corrected))
            }
            Err(other) => Err(other),
        }
    }

    /// The exact law of `params` with the outputs `needs` names refined to `tol`.
    ///
    /// # Errors
    /// When the exact solver does not support the model or does not converge.
    pub fn exact(params: &Params, tol: f64, needs: Needs) -> Result<Self, Error> {
        let target = Target {
            tol,
            required: needs.required(),
            impact_speeds: needs.impact_speeds(),
            impact_totals: matches!(needs, Needs::Impacts(_)),
            ..Target::default()
        };
        Ok(Law::Exact(Box::new(Exact::solve(params, &target)?)))
    }

    /// The model parameters.
    pub fn params(&self) -> &Params {
        match self {
            Law::Averaged(m) => m.params(),
            Law::Exact(e) => e.params(),
        }
    }

    /// `p(H)` at `h >= 0`.
    pub fn pdf_energy(&self, h: f64) -> Result<f64, Error> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_energy(h)?),
            Law::Exact(e) => Ok(e.pdf_energy(h)),
        }
    }

    /// `p_X1(x1)` at `x1 >= 0`.
    pub fn pdf_displacement(&self, x1: f64) -> Result<f64, Error> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_displacement(x1)?),
            Law::Exact(e) => Ok(e.pdf_displacement(x1)),
        }
    }

    /// `p_X2(x2)`.
    pub fn pdf_velocity(&self, x2: f64) -> Result<f64, Error> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_velocity(x2)?),
            Law::Exact(e) => Ok(e.pdf_velocity(x2)),
        }
    }

    /// `pbar(x1, x2)` at `x1 >= 0`.
    pub fn pdf_joint(&self, x1: f64, x2: f64) -> Result<f64, Error> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_joint(x1, x2)?),
            Law::Exact(e) => Ok(e.pdf_joint(x1, x2)),
        }
    }

    /// The impact rate (averaged: the conservative orbit's crossing rate; exact: the
    /// whole flux into the stop, `None` where its limit misses the tolerance).
    pub fn impact_rate(&self) -> Result<Option<f64>, Error> {
        match self {
            Law::Averaged(m) => Ok(m.statistic(Statistic::ImpactRate)?),
            Law::Exact(e) => Ok(e.converged(e.total_impact_rate())),
        }
    }

    /// Impacts per unit time faster than each of `speeds` (averaged: the crossing rate
    /// of the orbits with `H > u^2 / 2`; exact: the flux into the stop over `v < -u`).
    ///
    /// # Errors
    /// Should an averaged theory's quadrature fail.
    pub fn rates_above(&self, speeds: &[f64]) -> Result<Vec<RateAbove>, Error> {
        match self {
            Law::Averaged(m) => speeds
                .iter()
                .map(|&speed| {
                    let value = m.impact_rate_above(speed)?;
                    Ok(RateAbove {
                        speed,
                        value,
                        estimate: None,
                        converged: Some(value),
                    })
                })
                .collect(),
            Law::Exact(e) => Ok(RateAbove::of_exact(e, speeds, &e.rates_above(speeds))),
        }
    }

    /// What this law's impact rates count, for the outputs that print them.
    pub fn impacts_counted(&self) -> &'static str {
        match self {
            Law::Averaged(_) => "the averaged crossing rate of the conservative orbit: one impact per period at speed sqrt(2H), so no slow impacts; at small r the true total is far higher (docs/theory.md, section 7)",
            Law::Exact(_) => "the probability flux into the stop over incoming speeds above each speed; the total is the limit as the speed goes to 0 (docs/theory.md, section 7)",
        }
    }

    /// One line naming the law, for text outputs.
    pub fn describe(&self, theory: Theory) -> String {
        match self {
            Law::Averaged(m) => format!(
                "averaged theory '{}' ('{}' loss)",
                theory.name(),
                m.loss_model().name()
            ),
            Law::Exact(e) => format!(
                "exact stationary law (Fokker-Planck, {} cells, bulk moments to rel. error {:e})",
                e.levels().last().map_or(0, |l| l.cells),
                e.tol()
            ),
        }
    }

    /// `E[H]`.
    pub fn mean_energy(&self) -> Result<f64, Error> {
        match self {
            Law::Averaged(m) => Ok(m.mean_energy()?),
            Law::Exact(e) => Ok(e.moments()[Statistic::MeanEnergy]),
        }
    }

    /// The `params` object of the JSON outputs: the model, the theory and (averaged
    /// theories) the loss model.
    pub fn params_json(&self, theory: Theory) -> Value {
        match self {
            Law::Averaged(m) => params_json(m, theory),
            Law::Exact(e) => exact_params_json(e, theory),
        }
    }
}

/// The `params` object of an exact law: the model and the theory's name.
pub fn exact_params_json(exact: &Exact, theory: Theory) -> Value {
    let mut v = params_json_of(exact.params());
    v["theory"] = json!(theory.name());
    v
}

/// The density `kind` of `law` at `points`: one value per point, or (`joint`) one per
/// `(x1, x2)` pair of consecutive values.
///
/// # Errors
/// [`Error::Invalid`] for a non-finite point, a negative energy or displacement, or
/// an odd count of joint values; the law's own errors; a non-finite density.
pub fn evaluate(law: &Law, kind: PdfKind, points: &[f64]) -> Result<Vec<f64>, Error> {
    check_points(law.params(), kind, points)?;
    let density: Result<Vec<f64>, Error> = match kind {
        PdfKind::Energy => points.iter().map(|&h| law.pdf_energy(h)).collect(),
        PdfKind::Displacement => points.iter().map(|&x| law.pdf_displacement(x)).collect(),
        PdfKind::Velocity => points.iter().map(|&v| law.pdf_velocity(v)).collect(),
        PdfKind::Joint => (points.chunks_exact(2))
            .map(|pair| law.pdf_joint(pair[0], pair[1]))
            .collect(),
    };
    let density: Vec<f64> = density?;
    check_finite(density.iter().copied())?;
    Ok(density)
}

/// A density at one point with what is known of its accuracy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointDensity {
    /// The density.
    pub value: f64,
    /// The exact law's estimated absolute error there (`None` for an averaged theory,
    /// exact for its own model).
    pub error: Option<f64>,
    /// Whether the density is singular there, its value the grid's
    /// ([`Exact::is_singular`]).
    pub singular: bool,
}

/// [`evaluate`] with each value's estimated error and singular mark.
///
/// # Errors
/// As [`evaluate`], and a non-finite error estimate (fewer than three levels).
pub fn evaluate_with_errors(
    law: &Law,
    kind: PdfKind,
    points: &[f64],
) -> Result<Vec<PointDensity>, Error> {
    let Law::Exact(exact) = law else {
        let values = evaluate(law, kind, points)?;
        return Ok(values
            .into_iter()
            .map(|value| PointDensity {
                value,
                error: None,
                singular: false,
            })
            .collect());
    };
    check_points(law.params(), kind, points)?;
    let densities: Vec<PointDensity> = (points.chunks_exact(kind.point_width()))
        .map(|point| {
            let (value, error) = exact.pdf_with_error(kind, point);
            PointDensity {
                value,
                error: Some(error),
                singular: exact.is_singular(kind, point),
            }
        })
        .collect();
    check_finite(
        densities
            .iter()
            .flat_map(|d| [d.value, d.error.unwrap_or(0.0)]),
    )?;
    Ok(densities)
}

/// The points a density of `kind` is defined at (see [`evaluate`]).
fn check_points(params: &Params, kind: PdfKind, points: &[f64]) -> Result<(), Error> {
    let refuse = |reason: &str| Err(Error::invalid(Param::Points, reason));
    if points.iter().any(|x| !x.is_finite()) {
        return refuse("must each be a finite number");
    }
    let floor = params.energy_floor();
    let (lo, hi) = params.stops().domain();
    let outside = points.iter().any(|&x| x < lo || x > hi);
    match kind {
        PdfKind::Energy if points.iter().any(|&h| h < floor) => refuse(&format!(
            "must be energies >= {floor} (the least energy of the scene)"
        )),
        PdfKind::Displacement if outside && params.is_paper_scene() => {
            refuse("must be displacements >= 0 (the stop is at x = 0)")
        }
        PdfKind::Displacement if outside => refuse(&format!(
            "must be displacements in [{lo}, {hi}] (between the stops)"
        )),
        PdfKind::Joint if !points.len().is_multiple_of(2) => {
            refuse("must be (x1, x2) pairs for the joint density")
        }
        _ => Ok(()),
    }
}
