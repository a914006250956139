//! The stationary moments and impact statistics of one law: what `vibro stats` prints
//! and the Python package's `stats` returns. A request names the model, the law and
//! the ladder of impact speeds; the result holds the law and its rates, and writes the
//! JSON record every front end shares.

use crate::against_exact;
use crate::engine::impact_speeds;
use crate::error::Error;
use crate::exact::{Exact, Moments};
use crate::io::{check_finite, params_json};
use crate::law::{exact_params_json, Law, Needs, RateAbove, Theory};
use crate::warnings;
use serde_json::{json, Value};
use vibro_core::{Params, Statistic, Statistics};

/// What to compute: the model, the law, the exact solver's tolerance (exact only) and
/// the speeds whose exceedance rates to give (default: [`impact_speeds::default_speeds`]).
#[derive(Debug, Clone, PartialEq)]
pub struct StatsRequest {
    /// The model.
    pub params: Params,
    /// The law (`None`: the exact law where it converges, else `corrected`: [`Law::chosen`]).
    pub theory: Option<Theory>,
    /// The exact solver's tolerance (`None`: its default; refused for an averaged theory).
    pub exact_tol: Option<f64>,
    /// The ladder of impact speeds (`None`: the default ladder of the model, whose
    /// rates the exact law gives to the accuracy its grids reach for the bulk moments;
    /// a ladder named here is refined for, as far as the cell budget allows).
    pub impact_speeds: Option<Vec<f64>>,
}

/// The law of a [`StatsRequest`] and its rates above each speed of the ladder.
#[derive(Debug, Clone)]
pub struct Stats {
    /// The law, solved or normalised.
    pub law: Law,
    /// The theory it is (the default's choice where none was named).
    pub theory: Theory,
    /// The rate above each speed of the ladder.
    pub rates: Vec<RateAbove>,
    /// The exact solver's tolerance as requested.
    pub exact_tol: Option<f64>,
    /// An averaged theory's errors against the exact law of the model.
    pub judged: Option<Judged>,
}

/// Builds the law of `request` (its warnings emitted) and its rates above each speed.
///
/// # Errors
/// A bad ladder of speeds, the law's refusal (see [`Law::new`]), a failed quadrature.
pub fn stats(request: &StatsRequest) -> Result<Stats, Error> {
    let (speeds, needs) = match &request.impact_speeds {
        Some(speeds) => {
            impact_speeds::check_speeds(speeds)?;
            (speeds.clone(), Needs::Impacts(speeds))
        }
        None => (impact_speeds::default_speeds(&request.params)?, Needs::Bulk),
    };
    let (law, theory) = Law::chosen(&request.params, request.theory, request.exact_tol, needs)?;
    warnings::emit(&warnings::law_warnings(&law, true));
    let rates = law.rates_above(&speeds)?;
    let judged = against_exact::judged_stats(&law, &rates, theory);
    Ok(Stats {
        law,
        theory,
        rates,
        exact_tol: request.exact_tol,
        judged,
    })
}

/// An averaged theory's relative errors against the exact law at
/// [`against_exact::CHECK_TOL`] (`None` where the exact value has not converged).
#[derive(Debug, Clone)]
pub struct Judged {
    /// Each statistic's.
    pub statistics: Statistics<Option<f64>>,
    /// Each rate above a speed of the ladder's.
    pub rates: Vec<Option<f64>>,
}

impl Stats {
    /// The JSON record: the model, the moments (with their estimates and the solver's
    /// levels for the exact law), the impacts by speed.
    ///
    /// # Errors
    /// A moment that is not finite (a bug), a failed quadrature.
    pub fn json(&self) -> Result<Value, Error> {
        let impacts = impacts_json(&self.law, &self.rates);
        match &self.law {
            Law::Averaged(model) => {
                let m = model.moments()?;
                let p = model.params();
                check_finite(m.iter().filter_map(|(_, v)| *v))?;
                let mut value = json!({
                    "params": params_json(model, self.theory),
                    "b_eff": p.b_eff(),
                    "c_eff": p.c_eff(),
                    "f_eff": p.f_eff(),
                    "loss_factor": model.loss_factor(),
                    "impacts": impacts,
                });
                // Each statistic the theory gives, under its key.
                for (statistic, v) in m.iter() {
                    if let Some(v) = v {
                        value[statistic.key()] = json!(v);
                    }
                }
                if let Some(judged) = &self.judged {
                    value["error_against_exact"] = judged.json();
                }
                // The averaged theories treat the paper's scene alone: its one stop.
                let rate = |s| m[s].map_or(Value::Null, |v| json!(v));
                value["stops"] = json!([{
                    "position": 0.0,
                    "r": p.r(),
                    "impact_rate": rate(Statistic::ImpactRate),
                    "mean_impact_speed": rate(Statistic::MeanImpactSpeed),
                    "rate_above": value["impacts"]["rate_above"].clone(),
                }]);
                Ok(value)
            }
            Law::Exact(exact) => self.exact_json(exact, impacts),
        }
    }

    /// The exact law's record: each output converged or `null`, its estimate, the solver.
    fn exact_json(&self, exact: &Exact, impacts: Value) -> Result<Value, Error> {
        let (m, estimate) = exact_outputs(exact);
        check_finite(m.iter().map(|(_, v)| *v))?;
        let p = exact.params();
        let mut value = json!({
            "params": exact_params_json(exact, self.theory),
            "b_eff": p.b_eff(),
            "c_eff": p.c_eff(),
            "f_eff": p.f_eff(),
            "solver": solver_json(exact, self.exact_tol),
        });
        let (mut errors, mut bounds) = (json!({}), json!({}));
        for statistic in Statistic::ALL.into_iter().filter(|s| s.is_defined_for(p)) {
            let key = statistic.key();
            let converged = exact.converged((m[statistic], estimate[statistic]));
            value[key] = json!(converged);
            errors[key] = json!(estimate[statistic]);
            bounds[key] = json!(converged.map(|_| exact.tol()));
        }
        value["error_estimate"] = errors;
        // What a converged value promises: the tolerance its estimate met (an estimate
        // below it can understate the error: docs/theory.md, "Error estimate").
        value["error_bound"] = bounds;
        value["impacts"] = impacts;
        value["stops"] = self.exact_stops_json(exact);
        Ok(value)
    }

    /// The `stops` list of the exact law: for each stop its position and restitution,
    /// its impact rate and mean incoming speed (converged or `null`, with their
    /// estimates), and its rates above the ladder's speeds.
    fn exact_stops_json(&self, exact: &Exact) -> Value {
        let speeds: Vec<f64> = self.rates.iter().map(|r| r.speed).collect();
        let with_error = |(value, e): (f64, f64)| json!({ "value": exact.converged((value, e)), "error_estimate": e });
        let stops: Vec<Value> = (exact.stops(&speeds).into_iter())
            .map(|stop| {
                let above = RateAbove::of_exact(exact, &speeds, &stop.rates_above);
                json!({
                    "position": stop.position,
                    "r": stop.r,
                    "impact_rate": with_error(stop.impact_rate),
                    "mean_impact_speed": with_error(stop.mean_impact_speed),
                    "rate_above": rate_above_json(&above),
                })
            })
            .collect();
        json!(stops)
    }
}

impl Judged {
    /// The `error_against_exact` object: each statistic's relative error (`null` where
    /// the judge has not converged), the rates above each speed, and the judge.
    fn json(&self) -> Value {
        let mut value = json!({
            "judge": format!("the exact law at tol {:e}", against_exact::CHECK_TOL),
            "rate_above": self.rates,
        });
        for (statistic, e) in self.statistics.iter() {
            value[statistic.key()] = json!(e);
        }
        value
    }
}

/// The exact law's statistics and their estimates, with the impact totals over all
/// impacts (slow ones included: limits in depth).
pub fn exact_outputs(exact: &Exact) -> (Moments, Statistics<f64>) {
    let mut m = exact.moments();
    let mut estimate = exact.error_estimate();
    for (statistic, (value, e)) in [
        (Statistic::ImpactRate, exact.total_impact_rate()),
        (Statistic::MeanImpactSpeed, exact.total_mean_impact_speed()),
    ] {
        (m[statistic], estimate[statistic]) = (value, e);
    }
    (m, estimate)
}

/// The `impacts` object: what the law counts, the rate above each speed, the density
/// between successive speeds (impacts per unit time and speed).
fn impacts_json(law: &Law, rates: &[RateAbove]) -> Value {
    let above = rate_above_json(rates);
    let speeds: Vec<f64> = rates.iter().map(|r| r.speed).collect();
    let converged: Vec<Option<f64>> = rates.iter().map(|r| r.converged).collect();
    let density = impact_speeds::density_between(&speeds, &converged);
    json!({
        "counts": law.impacts_counted(),
        "rate_above": above,
        "speed_density": {
            "edges": speeds,
            "density": density,
        },
        "slow_impact_exponent": crate::exact::slow_impact_exponent(law.params().stops().least_r()),
    })
}

/// A `rate_above` list: each speed with its rate (converged or `null`) and estimate.
fn rate_above_json(rates: &[RateAbove]) -> Vec<Value> {
    (rates.iter())
        .map(|r| json!({ "speed": r.speed, "value": r.converged, "error_estimate": r.estimate }))
        .collect()
}

/// The `solver` object of the exact law: every level's size and cost.
fn solver_json(exact: &Exact, tol: Option<f64>) -> Value {
    let levels: Vec<Value> = exact
        .levels()
        .iter()
        .map(|l| json!({ "n_x": l.n, "n_v": 2 * l.n, "cells": l.cells, "seconds": l.seconds }))
        .collect();
    json!({
        "method": "finite volumes on q = p exp(H), graded tensor grid, sparse LU (faer); outputs extrapolated over the levels",
        "tol": tol.unwrap_or(crate::exact::DEFAULT_TOL),
        "levels": levels,
        "cells": exact.levels().last().map_or(0, |l| l.cells),
        "seconds": exact.seconds(),
        "peak_memory_bytes": crate::io::peak_memory_bytes(),
    })
}
