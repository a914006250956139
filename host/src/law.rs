//! The stationary law a command evaluates: one of the averaged theories of the core, or
//! the exact solution of the impacting system's Fokker-Planck equation
//! ([`crate::exact`]). `vibro pdf` and `vibro stats` take either through `--theory`.

use crate::cli::{ModelArgs, Theory};
use crate::error::CliError;
use crate::exact::{Exact, Target, DEFAULT_TOL};
use crate::output::{params_json, params_json_of};
use serde_json::{json, Value};
use vibro_core::{Averaged, Params};

/// Which outputs of the exact solver must meet the tolerance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Needs {
    /// The bulk moments (`E[H]`, `E[x]`, `E[v^2]`): what the densities rest on.
    Bulk,
    /// All five, the impact statistics too (`vibro stats`).
    All,
}

impl Needs {
    fn required(self) -> [bool; 5] {
        match self {
            Needs::Bulk => [true, true, true, false, false],
            Needs::All => [true; 5],
        }
    }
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
    /// Builds the law `theory` names for `model`; `tol` is the exact solver's tolerance and
    /// `needs` the outputs it must meet it for.
    ///
    /// # Errors
    /// A usage error for invalid parameters, for `--tol` with an averaged theory, and
    /// when the exact solver does not support the model or does not converge.
    pub fn new(
        model: &ModelArgs,
        theory: Theory,
        tol: Option<f64>,
        needs: Needs,
    ) -> Result<Self, CliError> {
        let params = model.params()?;
        match theory.loss_model() {
            Some(loss) => {
                if tol.is_some() {
                    return Err(CliError::usage(format!(
                        "--tol applies to --theory exact only (the averaged theory '{}' has no grid to refine)",
                        theory.name()
                    )));
                }
                Ok(Law::Averaged(Box::new(Averaged::new(params, loss)?)))
            }
            None => Self::exact(&params, tol.unwrap_or(DEFAULT_TOL), needs),
        }
    }

    /// The exact law of `params` with the outputs `needs` names refined to `tol`.
    ///
    /// # Errors
    /// When the exact solver does not support the model or does not converge.
    pub fn exact(params: &Params, tol: f64, needs: Needs) -> Result<Self, CliError> {
        let target = Target {
            tol,
            required: needs.required(),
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
    pub fn pdf_energy(&self, h: f64) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_energy(h)?),
            Law::Exact(e) => Ok(e.pdf_energy(h)),
        }
    }

    /// `p_X1(x1)` at `x1 >= 0`.
    pub fn pdf_displacement(&self, x1: f64) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_displacement(x1)?),
            Law::Exact(e) => Ok(e.pdf_displacement(x1)),
        }
    }

    /// `p_X2(x2)`.
    pub fn pdf_velocity(&self, x2: f64) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_velocity(x2)?),
            Law::Exact(e) => Ok(e.pdf_velocity(x2)),
        }
    }

    /// `pbar(x1, x2)` at `x1 >= 0`.
    pub fn pdf_joint(&self, x1: f64, x2: f64) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.pdf_joint(x1, x2)?),
            Law::Exact(e) => Ok(e.pdf_joint(x1, x2)),
        }
    }

    /// The impact rate (averaged: the conservative orbit's crossing rate; exact: the
    /// flux into the stop).
    pub fn impact_rate(&self) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.moments()?.impact_rate),
            Law::Exact(e) => Ok(e.moments().impact_rate),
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
                "exact stationary law (Fokker-Planck, {} cells, est. rel. error of E[H] {:.0e})",
                e.levels().last().map_or(0, |l| l.cells),
                e.error_estimate()[0]
            ),
        }
    }

    /// `E[H]`.
    pub fn mean_energy(&self) -> Result<f64, CliError> {
        match self {
            Law::Averaged(m) => Ok(m.mean_energy()?),
            Law::Exact(e) => Ok(e.moments().mean_energy),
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
