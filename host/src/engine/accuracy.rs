//! Runs to a requested accuracy (`--tol T`): the step and the path time chosen so that
//! the total error of `E[H]`, `|bias| + 2 se`, is at most `T E[H]`, from a short coupled
//! pilot of the user's own model (docs/theory.md, section 8).
//!
//! The pilot runs pairs at coarse steps `H` and `H/2` (`H = 0.4 / omega`, omega the
//! Duffing frequency at the energy scale): two differences `D(H)`, `D(H/2)` give the
//! weak order `p = log2(D(H) / D(H/2))` (2, the splitting scheme's, where they do not
//! resolve it) and the bias `B(h) = C h^p` with `C h^p = D(h) / (1 - 2^-p)` through the
//! finer pair, its standard error added. The cost of a run, `(1/h) (2 s / (T - C h^p))^2`
//! path-steps for a spread `s` per unit path-time, is least where the bias takes
//! `T / (1 + 2p)` of the budget; the path time then makes `2 se` the rest, with a
//! margin for the uncertainty of `s` measured over seeds (`SPREAD_MARGIN`).

use crate::engine::coupled::{self, CoupledSpec};
use crate::engine::EngineError;
use crate::engine::{relaxation_time, typical_frequency, EnsembleSpec, SchemeKind, WithError};
use crate::named::Named;
use serde::Serialize;
use std::time::Instant;
use vibro_core::Param;
use vibro_core::Statistic;

/// Pilot pairs.
const PILOT_PATHS: u64 = 256;
/// Pilot sampled time per pair, in relaxation times of the energy.
const PILOT_RELAXATIONS: f64 = 100.0;
/// The pilot's coarse step is this over omega.
const PILOT_OMEGA_H: f64 = 0.4;
/// Resolution of a difference: `|D| > RESOLVED se`.
const RESOLVED: f64 = 3.0;
/// The order assumed where the pilot does not resolve it, and the range a measured one
/// is held to.
const DEFAULT_ORDER: f64 = 2.0;
/// The pilot's spread per unit time is less certain than its 256 paths suggest (their
/// means over 100 relaxation times are heavy-tailed, and the run's own standard error
/// is an estimate too): over 40 seeds of three models at `--tol 1e-2` the run's standard
/// error came out 0.82-1.25 times the projected one, and a margin of 1.088 (two
/// standard errors of a Gaussian spread) met the tolerance on 89 % of them. The run is
/// aimed at the budget over this (docs/bench/tol_seeds.md has the measurement).
const SPREAD_MARGIN: f64 = 1.25;
const ORDERS: (f64, f64) = (1.0, 3.0);

/// The plan with what the run achieved, for the run's JSON (`accuracy`).
pub fn outcome(plan: &Plan, mean_energy: WithError) -> serde_json::Value {
    let achieved = mean_energy.stderr.map(|se| se / mean_energy.value.abs());
    let reached = plan.reached(mean_energy);
    let mut value = serde_json::to_value(plan).unwrap_or_default();
    value["achieved_stderr"] = achieved.into();
    value["total_error_bound"] = reached.map(|r| r.0).into();
    value["met"] = reached.map(|r| r.1).into();
    value
}

impl Plan {
    /// The projected relative bias of `E[H]` with its sign: that of the pilot's finer
    /// difference `E_h - E_h/2` (the bias of a step has the sign of its difference from a
    /// finer one where the series is monotone).
    pub fn signed_bias(&self) -> f64 {
        self.bias_estimate.copysign(self.pilot_differences[1][0])
    }

    /// The run's bound on the relative total error of `E[H]`, `|bias| + 2 se`, and
    /// whether it meets the tolerance (`None` without a standard error: one path).
    pub fn reached(&self, mean_energy: WithError) -> Option<(f64, bool)> {
        let se = mean_energy.stderr? / mean_energy.value.abs();
        let bound = self.bias_estimate + 2.0 * se;
        Some((bound, bound <= self.tol))
    }
}

/// What `--tol` chose and why, as the run's JSON records it.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// The requested relative total error of `E[H]`.
    pub tol: f64,
    /// The pilot's coarse steps (each paired with half its size).
    pub pilot_steps: [f64; 2],
    /// Its differences `(E_h - E_h/2) / E`, with standard errors.
    pub pilot_differences: [[f64; 2]; 2],
    /// The weak order used, and whether it was measured or assumed.
    pub order: f64,
    pub order_measured: bool,
    /// The chosen step and the projected relative bias there (an upper estimate).
    pub dt: f64,
    pub bias_estimate: f64,
    /// The spread of `E[H]` per unit sampled path-time (relative), from the pilot.
    pub unit_stderr: f64,
    /// The sampled time per path chosen, and the relative standard error it projects.
    pub time: f64,
    pub projected_stderr: f64,
    /// The path-steps the run will take, burn-in included (its cost before it starts).
    pub path_steps: f64,
    /// The pilot's wall time.
    pub pilot_seconds: f64,
}

/// Chooses `dt` and `time` for `spec` so that `E[H]` meets `tol`, and returns the spec to
/// run with the plan.
///
/// # Errors
/// A scheme other than splitting (only it has a coupled pilot), a tolerance outside
/// `[1e-5, 0.5]`, or a failing pilot.
pub fn plan(
    spec: &EnsembleSpec,
    tol: f64,
    threads: usize,
) -> Result<(EnsembleSpec, Plan), EngineError> {
    if spec.scheme != SchemeKind::Splitting {
        return Err(EngineError::invalid(
            Param::Tol,
            format!(
                "needs `scheme` splitting (the step is chosen from a coupled pilot, which only the splitting scheme has); got {}",
                spec.scheme.name()
            ),
        ));
    }
    if !(1e-5..=0.5).contains(&tol) {
        return Err(EngineError::invalid(
            Param::Tol,
            "must lie in [1e-5, 0.5] (a relative error of E[H])",
        ));
    }
    let began = Instant::now();
    let coarse = PILOT_OMEGA_H / typical_frequency(&spec.params);
    let steps = [coarse, 0.5 * coarse];
    let pilot: Vec<coupled::CoupledRun> = steps
        .iter()
        .map(|&h| coupled::run(&pilot_spec(spec, h), threads))
        .collect::<Result<_, _>>()?;
    let fine = pilot[1].fine(Statistic::MeanEnergy);
    let scale = fine.value;
    let d: Vec<WithError> = (pilot.iter())
        .map(|run| run.difference(Statistic::MeanEnergy).relative_to(scale))
        .collect();
    let (order, order_measured) = order_of(d[0], d[1]);
    let q = 0.5f64.powf(order);
    // The finer pair's difference with its error, continued down the geometric series.
    let bias_at_finer = (d[1].value.abs() + d[1].stderr.unwrap_or(0.0)) / (1.0 - q);
    let c = bias_at_finer / steps[1].powf(order);
    let dt = (tol / ((1.0 + 2.0 * order) * c))
        .powf(1.0 / order)
        .min(steps[0]);
    let bias = c * dt.powf(order);
    let unit_stderr = fine.stderr.unwrap_or(f64::INFINITY) / scale
        * (pilot[1].pairs.len() as f64 * pilot[1].spec.time).sqrt();
    // Aimed below the budget by SPREAD_MARGIN, so that the run's own standard error
    // meets it on nearly every seed, not just on average.
    let target_se = 0.5 * (tol - bias) / SPREAD_MARGIN;
    let total = (unit_stderr / target_se).powi(2);
    let time = (total / spec.paths as f64).max(dt * spec.sample_every as f64);
    let mut chosen = spec.clone();
    chosen.dt = dt;
    chosen.time = time;
    chosen.sample_every = crate::engine::auto_sample_every(&spec.params, dt, time);
    let plan = Plan {
        tol,
        pilot_steps: steps,
        pilot_differences: [pair(d[0]), pair(d[1])],
        order,
        order_measured,
        dt,
        bias_estimate: bias,
        unit_stderr,
        time,
        projected_stderr: unit_stderr / (spec.paths as f64 * time).sqrt(),
        path_steps: chosen.path_steps(),
        pilot_seconds: began.elapsed().as_secs_f64(),
    };
    Ok((chosen, plan))
}

/// The pilot's pairs at coarse step `h`: the user's model and seed (offset, so the
/// pilot's paths are not the run's), burnt in for ten relaxation times.
fn pilot_spec(spec: &EnsembleSpec, h: f64) -> CoupledSpec {
    let tau = relaxation_time(&spec.params);
    CoupledSpec {
        params: spec.params,
        scheme: SchemeKind::Splitting,
        fine_dt: 0.5 * h,
        burn: 10.0 * tau,
        time: PILOT_RELAXATIONS * tau,
        sample_every: 1,
        paths: PILOT_PATHS,
        seed: spec.seed ^ 0x5851_F42D_4C95_7F2D,
    }
}

/// The order from two successive differences, where both are resolved and their ratio
/// gives one in the plausible range; else the splitting scheme's.
fn order_of(coarse: WithError, fine: WithError) -> (f64, bool) {
    let resolved = |d: WithError| d.stderr.is_some_and(|se| d.value.abs() > RESOLVED * se);
    if resolved(coarse) && resolved(fine) && coarse.value.signum() == fine.value.signum() {
        let p = (coarse.value / fine.value).log2();
        if (ORDERS.0..=ORDERS.1).contains(&p) {
            return (p, true);
        }
    }
    (DEFAULT_ORDER, false)
}

fn pair(d: WithError) -> [f64; 2] {
    [d.value, d.stderr.unwrap_or(f64::INFINITY)]
}

#[cfg(test)]
mod tests {
    use super::order_of;
    use crate::engine::WithError;

    fn d(value: f64, se: f64) -> WithError {
        WithError::new(value, se)
    }

    #[test]
    fn a_resolved_ratio_gives_the_order_and_anything_else_the_default() {
        assert_eq!(order_of(d(-8e-3, 1e-4), d(-2e-3, 1e-4)), (2.0, true));
        assert!(!order_of(d(-8e-3, 1e-4), d(-2e-4, 1e-4)).1);
        assert!(!order_of(d(-8e-3, 1e-4), d(2e-3, 1e-4)).1);
        // A ratio of 64 (order 6) is not trusted.
        assert_eq!(order_of(d(-6.4e-3, 1e-5), d(-1e-4, 1e-5)), (2.0, false));
    }
}
