//! A Monte Carlo study of the impacting system as a request: the run (to a tolerance
//! where one is asked for), its warnings, and the JSON record that `vibro simulate`
//! prints, `vibro merge` reads back and the Python package returns.

use crate::engine::accuracy::{self, Plan};
use crate::engine::grouped::{run_grouped, Grouped, GROUPS};
use crate::engine::outputs::{Output, Outputs};
use crate::engine::{self, Ensemble, EnsembleSpec};
use crate::error::Error;
use crate::io::run_record::RunRecord;
use crate::io::{check_finite, json_numbers};
use crate::warnings;
use serde_json::{json, Value};
use std::path::PathBuf;
use vibro_core::sim::Schedule;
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

/// Path-steps per second on one core that the cost announcement assumes: the slower end
/// of the measured throughput (docs/performance.md: 1.5-4e8 with impacts and sampling;
/// fewer paths than a lockstep batch run slower).
const STEPS_PER_CORE_SECOND: f64 = 1e8;

/// A run predicted to take longer than this announces its cost before it starts.
const ANNOUNCED_SECONDS: f64 = 60.0;

/// Says on stderr what a long run will cost before it starts: the path-steps and the
/// wall time they take at [`STEPS_PER_CORE_SECOND`] on `threads` cores (Ctrl-C stops it,
/// writing nothing).
fn announce_cost(spec: &EnsembleSpec, threads: usize) {
    let (first, end) = spec.path_range();
    let path_steps = spec.path_steps();
    let parallel = threads.min((end - first) as usize).max(1) as f64;
    let seconds = path_steps / (STEPS_PER_CORE_SECOND * parallel);
    if seconds > ANNOUNCED_SECONDS {
        warnings::emit(&[format!(
            "this run takes {path_steps:.1e} path-steps: about {} at {STEPS_PER_CORE_SECOND:.0e} per second on each of {parallel} core(s); Ctrl-C stops it and writes nothing",
            human_duration(seconds)
        )]);
    }
}

/// A duration in the largest unit that keeps it above one.
fn human_duration(seconds: f64) -> String {
    let units = [
        (86_400.0 * 365.25, "years"),
        (86_400.0, "days"),
        (3600.0, "hours"),
        (60.0, "minutes"),
    ];
    let (size, name) = units
        .into_iter()
        .find(|&(size, _)| seconds >= size)
        .unwrap_or((1.0, "seconds"));
    format!("{:.1} {name}", seconds / size)
}

/// Makes the run of `request` (planned to its tolerance), emitting its warnings.
///
/// # Errors
/// As [`planned`] and [`engine::run_observing`].
pub fn simulate(request: &SimulateRequest) -> Result<Simulation, Error> {
    let threads = request.threads;
    let (spec, plan) = planned(request.spec.clone(), request.tol, threads)?;
    announce_cost(&spec, threads);
    let observing = request.outputs.observing();
    let grouped = if request.in_slices {
        run_grouped(&spec, GROUPS, threads, observing)?
    } else {
        Grouped::whole(engine::run_observing(&spec, threads, observing)?)
    };
    warnings::emit(&warnings::run_warnings(
        &grouped.run,
        request.outputs.has(Output::ImpactRate),
        plan.is_some(),
    ));
    Ok(Simulation {
        grouped,
        plan,
        outputs: request.outputs,
        threads,
    })
}

impl Simulation {
    /// Where the run missed its tolerance: a sentence saying by how much (`None` when it
    /// met it or had none).
    pub fn missed_tolerance(&self) -> Option<String> {
        let plan = self.plan.as_ref()?;
        let text = match plan.reached(self.run().mean_energy()) {
            Some((_, true)) => return None,
            Some((bound, false)) => format!(
                "the run missed `tol` {}: its bound on the relative error of E[H], |bias| + 2 se, is {bound:.2e} ({:.1}x the tolerance; bias {:.1e}, se {:.1e}); more `paths` or a tighter `tol` plans a longer run",
                plan.tol,
                bound / plan.tol,
                plan.bias_estimate,
                0.5 * (bound - plan.bias_estimate)
            ),
            None => format!(
                "the run cannot show that it met `tol` {}: one path has no standard error",
                plan.tol
            ),
        };
        Some(text)
    }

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
        // One step-bias figure: the pilot's, which the bound uses, replaces the rule of
        // thumb (absolute, as every `step_bias`).
        value["mean_energy"]["step_bias"] = json!(plan.signed_bias() * run.mean_energy().value);
    }
}

/// The JSON of a run, refused if any number in it is not finite.
fn finite_json(run: &Ensemble, threads: usize) -> Result<Value, Error> {
    let value = run_json(run, threads);
    check_finite(json_numbers(&value))?;
    Ok(value)
}

/// The JSON of a run: its settings, its statistics with their standard errors, its
/// histograms, and the per-path values a merge needs ([`RunRecord`]).
pub fn run_json(run: &Ensemble, threads: usize) -> Value {
    serde_json::to_value(RunRecord::of(run, threads)).unwrap_or(Value::Null)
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
        (Param::Stop, pa.stops().lower() != pb.stops().lower()),
        (Param::UpperStop, pa.stops().upper() != pb.stops().upper()),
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
/// study, in any order) are parts of: exactly the JSON of a run over their paths. With
/// `partial`, slices that tile only part of the study's paths merge too, and the record
/// says so (`"partial": true`, with a warning); without it they are refused.
///
/// # Errors
/// A file that cannot be read or is not a whole run's record, slices of different
/// studies (the settings that differ named), slices that do not tile their paths, and
/// (unless `partial`) slices that do not cover every path of the study.
pub fn merge(files: &[PathBuf], partial: bool) -> Result<Value, Error> {
    let mut runs = Vec::new();
    for path in files {
        let name = path.display().to_string();
        let file = RunRecord::read_complete(path, &name)?;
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
    let covered = merged.spec.path_range;
    let whole = (0, merged.spec.paths);
    if covered != whole {
        let gap = format!(
            "cover paths {}..{} of the study's 0..{} ({} missing)",
            covered.0,
            covered.1,
            whole.1,
            whole.1 - (covered.1 - covered.0)
        );
        if !partial {
            let reason = format!("the slices {gap}; `partial` merges them anyway");
            return Err(Error::file(first_name, reason));
        }
        crate::warnings::emit(&[format!("a partial merge: the slices {gap}")]);
    }
    let mut value = finite_json(&merged, threads as usize)?;
    Outputs::all(merged.spec.joint_bins > 0).retain_json(&mut value);
    if covered != whole {
        value["partial"] = Value::Bool(true);
    }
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
