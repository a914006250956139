//! A Monte Carlo study of the impacting system as a request: the run (to a tolerance
//! where one is asked for), its warnings, and the JSON record that `vibro simulate`
//! prints, `vibro merge` reads back and the Python package returns.

use crate::engine::accuracy::{self, Plan};
use crate::engine::grouped::{run_grouped, Grouped, GROUPS};
use crate::engine::impact_speeds;
use crate::engine::outputs::Outputs;
use crate::engine::{self, Ensemble, EnsembleSpec, WithError};
use crate::error::Error;
use crate::io::run_file::RunFile;
use crate::io::{check_finite, json_numbers, params_json_of};
use crate::named::Named;
use crate::warnings;
use serde_json::{json, Value};
use std::path::PathBuf;
use vibro_core::sim::{Histogram, Schedule};
use vibro_core::Param;

/// A run to make: its specification, a tolerance of the mean energy that chooses its
/// step and path time instead (`tol`), what it computes, the threads, and whether it
/// runs in slices for per-bin standard errors.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulateRequest {
    /// The run (its step and time replaced by the plan where `tol` is given).
    pub spec: EnsembleSpec,
    /// The relative total error of `E[H]` to reach (|bias| + 2 se).
    pub tol: Option<f64>,
    /// What the run computes and records.
    pub outputs: Outputs,
    /// Worker threads (no printed number depends on them).
    pub threads: usize,
    /// Run in [`GROUPS`] slices merged exactly, for each bin's standard error.
    pub in_slices: bool,
}

/// A finished run: the whole run (and its slices where asked), the plan of `tol`.
pub struct Simulation {
    /// The run and its slices.
    pub grouped: Grouped,
    /// What `tol` chose, where it was given.
    pub plan: Option<Plan>,
    /// What the run computed.
    pub outputs: Outputs,
    /// The threads it ran on.
    pub threads: usize,
}

/// Path-steps beyond which a run to a tolerance is warned about: about an hour on two
/// cores.
const LONG_RUN_STEPS: f64 = 1e12;

/// `spec` with the step and path time a tolerance `tol` of the mean energy chooses from
/// a coupled pilot (and the plan; a note says what was chosen), or as it is.
///
/// # Errors
/// As [`accuracy::plan`], or a chosen schedule the core refuses.
pub fn planned(
    spec: EnsembleSpec,
    tol: Option<f64>,
    threads: usize,
) -> Result<(EnsembleSpec, Option<Plan>), Error> {
    let Some(tol) = tol else {
        return Ok((spec, None));
    };
    let (chosen, plan) = accuracy::plan(&spec, tol, threads)?;
    Schedule::new(chosen.dt, chosen.burn, chosen.time, chosen.sample_every)?;
    warnings::note(&format!(
        "`tol` {tol}: dt = {:.4e}, time = {:.4e} per path, {:.1e} path-steps (pilot order {:.2}{}, projected bias {:.1e}, standard error {:.1e})",
        plan.dt,
        plan.time,
        plan.path_steps,
        plan.order,
        if plan.order_measured { "" } else { " assumed" },
        plan.bias_estimate,
        plan.projected_stderr
    ));
    if plan.path_steps > LONG_RUN_STEPS {
        warnings::emit(&[format!(
            "`tol` {tol} needs {:.1e} path-steps: hours or more at a few 1e8 per second per core; a looser `tol` or `theory` exact (vibro stats) is faster",
            plan.path_steps
        )]);
    }
    Ok((chosen, Some(plan)))
}

/// Makes the run of `request` (planned to its tolerance), emitting its warnings.
///
/// # Errors
/// As [`planned`] and [`engine::run_observing`].
pub fn simulate(request: &SimulateRequest) -> Result<Simulation, Error> {
    let threads = request.threads;
    let (spec, plan) = planned(request.spec.clone(), request.tol, threads)?;
    let observing = request.outputs.observing();
    let grouped = if request.in_slices {
        run_grouped(&spec, GROUPS, threads, observing)?
    } else {
        Grouped::whole(engine::run_observing(&spec, threads, observing)?)
    };
    warnings::emit(&warnings::run_warnings(
        &grouped.run,
        request.outputs.impact_rate,
    ));
    Ok(Simulation {
        grouped,
        plan,
        outputs: request.outputs,
        threads,
    })
}

impl Simulation {
    /// The whole run.
    pub fn run(&self) -> &Ensemble {
        &self.grouped.run
    }

    /// The run's JSON record: what it was asked to compute, the plan of its tolerance.
    ///
    /// # Errors
    /// [`Error::NonFinite`] should any number in it not be finite.
    pub fn json(&self) -> Result<Value, Error> {
        let mut value = finite_json(self.run(), self.threads)?;
        record_plan(&mut value, self.plan.as_ref(), self.run());
        self.outputs.retain_json(&mut value);
        check_finite(json_numbers(&value))?;
        Ok(value)
    }
}

/// Records a tolerance's plan and what the run reached in the run's JSON.
pub fn record_plan(value: &mut Value, plan: Option<&Plan>, run: &Ensemble) {
    if let Some(plan) = plan {
        value["sim"]["tol"] = json!(plan.tol);
        value["accuracy"] = accuracy::outcome(plan, run.mean_energy());
    }
}

/// The JSON of a run, refused if any number in it is not finite.
fn finite_json(run: &Ensemble, threads: usize) -> Result<Value, Error> {
    let value = run_json(run, threads);
    check_finite(json_numbers(&value))?;
    Ok(value)
}

/// A statistic with its standard error, and `step_bias: null`: the step's bias is not
/// estimated for it (only the mean energy's is, in [`run_json`]).
fn with_error(w: WithError) -> Value {
    json!({ "value": w.value, "stderr": w.stderr, "step_bias": null })
}

fn histogram_json<const N: usize>(h: &Histogram<N>) -> Value {
    let edges: Vec<f64> = (0..=h.bins()).map(|i| h.edge(i)).collect();
    let density: Vec<f64> = (0..h.bins()).map(|i| h.density(i)).collect();
    let (below, above) = h.outside();
    json!({ "edges": edges, "density": density, "counts": h.counts().collect::<Vec<u64>>(), "below": below, "above": above })
}

/// What the total impact count is, in every output that prints it.
pub const TOTAL_COUNTS: &str = "every impact the scheme resolves: at small r most impacts are slower than resolved_speed = f_e sqrt(dt) and the count grows as dt or --stick shrinks; the rates above a speed converge";

/// The impacts by speed: the rate above each speed of the ladder, the density between
/// them (impacts per unit time and unit speed), each with its standard error over
/// paths, and the exponent of the slow impacts.
pub fn impacts_json(run: &Ensemble) -> Value {
    let s = &run.spec;
    let above: Vec<Value> = (s.impact_speeds.iter())
        .zip(run.rates_above())
        .map(|(&u, w)| {
            let resolved = impact_speeds::is_resolved(u, &s.params, s.dt);
            json!({ "speed": u, "value": w.value, "stderr": w.stderr, "step_bias": null, "resolved": resolved })
        })
        .collect();
    let bins = run.speed_density();
    json!({
        "rate_above": above,
        "speed_density": {
            "edges": s.impact_speeds,
            "density": bins.iter().map(|b| b.density.value).collect::<Vec<_>>(),
            "stderr": bins.iter().map(|b| b.density.stderr).collect::<Vec<_>>(),
        },
        "slow_impact_exponent": crate::exact::slow_impact_exponent(s.params.r()),
    })
}

/// The histograms of a run (the joint one where it has one).
fn histograms_json(run: &Ensemble) -> Value {
    let h = &run.histograms;
    let mut histograms = json!({
        "energy": histogram_json(&h.energy),
        "displacement": histogram_json(&h.displacement),
        "velocity": histogram_json(&h.velocity),
        "impact_speed": histogram_json(&h.impact_speed),
    });
    if let Some(j) = &h.joint {
        let (bx, by) = j.shape();
        let x_edges: Vec<f64> = (0..=bx).map(|i| j.edges(i, 0).0).collect();
        let v_edges: Vec<f64> = (0..=by).map(|k| j.edges(0, k).1).collect();
        let density: Vec<Vec<f64>> = (0..bx)
            .map(|i| (0..by).map(|k| j.density(i, k)).collect())
            .collect();
        let counts: Vec<Vec<u64>> = (0..bx)
            .map(|i| (0..by).map(|k| j.count(i, k)).collect())
            .collect();
        histograms["joint"] = json!({
            "x_edges": x_edges, "v_edges": v_edges, "density": density, "counts": counts, "outside": j.outside(),
        });
    }
    histograms
}

/// The `sim` object: every setting of the run, as a merge checks them.
fn sim_json(s: &EnsembleSpec, threads: usize) -> Value {
    json!({
        "scheme": s.scheme.name(),
        "dt": s.dt,
        "paths": s.paths,
        "path_range": [s.path_range.0, s.path_range.1],
        "burn": s.burn,
        "time": s.time,
        "seed": s.seed,
        "threads": threads,
        "bins": s.bins,
        "joint_bins": s.joint_bins,
        "sample_every": s.sample_every,
        "stick": s.chatter.factor,
        "ranges": { "energy_max": s.ranges.energy_max, "x_max": s.ranges.x_max, "v_max": s.ranges.v_max },
        "impact_speeds": s.impact_speeds,
        "version": env!("CARGO_PKG_VERSION"),
    })
}

/// The JSON of a run: its settings, its statistics with their standard errors, its
/// histograms, and the per-path values a merge needs.
pub fn run_json(run: &Ensemble, threads: usize) -> Value {
    let s = &run.spec;
    let energy = run.mean_energy();
    json!({
        "params": params_json_of(&s.params),
        "sim": sim_json(s, threads),
        // The step's bias beside the standard error: expected for the splitting schemes
        // (relative, times the value), not estimated (null) otherwise.
        "mean_energy": {
            "value": energy.value,
            "stderr": energy.stderr,
            "step_bias": warnings::mean_energy_step_bias(run).map(|b| b * energy.value),
        },
        "impact_rate": {
            "value": run.impact_rate().value,
            "stderr": run.impact_rate().stderr,
            "step_bias": null,
            "counts": TOTAL_COUNTS,
            "resolved_speed": impact_speeds::resolved_speed(&s.params, s.dt),
        },
        "impacts": impacts_json(run),
        "mean_displacement": with_error(run.mean_displacement()),
        "velocity_variance": with_error(run.velocity_variance()),
        "stick_rate": with_error(run.stick_rate()),
        "histograms": histograms_json(run),
        "paths": {
            "first": run.paths.first,
            "mean_energy": run.paths.mean_energy,
            "mean_displacement": run.paths.mean_displacement,
            "velocity_variance": run.paths.velocity_variance,
            "impacts": run.paths.impacts,
            "sticks": run.paths.sticks,
            "impacts_above": run.paths.impacts_above,
        },
        "path_steps": run.path_steps,
        "wall_seconds": run.wall_seconds,
    })
}

/// The settings whose values make two runs' specifications differ.
fn differing(a: &EnsembleSpec, b: &EnsembleSpec) -> Vec<Param> {
    let (pa, pb) = (&a.params, &b.params);
    let checks = [
        (Param::A, pa.a() != pb.a()),
        (Param::B, pa.b() != pb.b()),
        (Param::C, pa.c() != pb.c()),
        (Param::F, pa.f() != pb.f()),
        (Param::R, pa.r() != pb.r()),
        (Param::Eps, pa.eps() != pb.eps()),
        (Param::Scheme, a.scheme != b.scheme),
        (Param::Dt, a.dt != b.dt),
        (Param::Stick, a.chatter != b.chatter),
        (Param::Burn, a.burn != b.burn),
        (Param::Time, a.time != b.time),
        (Param::SampleEvery, a.sample_every != b.sample_every),
        (Param::Paths, a.paths != b.paths),
        (Param::Seed, a.seed != b.seed),
        (Param::Bins, a.bins != b.bins),
        (Param::JointBins, a.joint_bins != b.joint_bins),
        (Param::Range, a.ranges != b.ranges),
        (Param::ImpactSpeeds, a.impact_speeds != b.impact_speeds),
    ];
    checks.iter().filter(|c| c.1).map(|c| c.0).collect()
}

/// The record of the whole run that the slices in `files` (the JSON of runs of one
/// study, in any order) are parts of: exactly the JSON of a run over their paths.
///
/// # Errors
/// A file that cannot be read or is not a whole run's record, slices of different
/// studies (the settings that differ named), slices that do not tile their paths.
pub fn merge(files: &[PathBuf]) -> Result<Value, Error> {
    let mut runs = Vec::new();
    for path in files {
        let name = path.display().to_string();
        let file = RunFile::read_complete(path, &name)?;
        runs.push((name.clone(), file.into_ensemble(&name)?));
    }
    runs.sort_by_key(|(_, (run, _))| run.spec.path_range.0);
    let (first_name, (mut merged, threads)) = runs.remove(0);
    let mut key = merged.spec.clone();
    for (name, (run, _)) in runs {
        key.path_range = run.spec.path_range;
        if run.spec != key {
            let differ: Vec<String> = (differing(&run.spec, &key).iter())
                .map(|p| format!("`{}`", p.name()))
                .collect();
            let differ = if differ.is_empty() {
                "the run settings".to_string()
            } else {
                differ.join(", ")
            };
            return Err(Error::file(
                name,
                format!("{differ} differ from {first_name}'s; only `path-range` may differ"),
            ));
        }
        merged.append(&run).map_err(|e| in_file(&name, e.into()))?;
    }
    let mut value = finite_json(&merged, threads as usize)?;
    Outputs::all(merged.spec.joint_bins > 0).retain_json(&mut value);
    Ok(value)
}

/// `err` as the error of the file `name`: its parameter in backquotes, for a front end
/// to spell.
pub(crate) fn in_file(name: &str, err: Error) -> Error {
    let reason = match err {
        Error::Invalid { param, reason } => format!("`{}` {reason}", param.name()),
        Error::Engine(crate::engine::EngineError::Invalid { param, reason }) => {
            format!("`{}` {reason}", param.name())
        }
        other => other.to_string(),
    };
    Error::file(name, reason)
}
