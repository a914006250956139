//! `vibro simulate` and `vibro merge`: ensembles as JSON or CSV, and slices merged
//! back into the whole run.

use crate::cli::{parse_range, MergeArgs, SampleEvery, SimArgs, SimFormat, SimulateArgs};
use crate::commands::guards;
use crate::engine::accuracy;
use crate::engine::grouped::{run_grouped, Grouped, Pick, GROUPS};
use crate::engine::impact_speeds;
use crate::engine::outputs::Outputs;
use crate::engine::{self, Ensemble, EnsembleSpec, Sampling, WithError};
use crate::error::CliError;
use crate::io::run_file::RunFile;
use crate::io::{check_finite, format_number, json_numbers, params_json_of, round_significant};
use crate::named::Named;
use serde_json::{json, Value};
use vibro_core::sim::Histogram;

/// Validates the Monte Carlo flags into a run specification.
pub fn spec(args: &SimArgs) -> Result<EnsembleSpec, CliError> {
    let params = args.model.params()?;
    let mut builder = EnsembleSpec::builder(params)
        .scheme(args.scheme)
        .dt(args.dt)
        .stick(args.stick)
        .burn(args.burn)
        .time(args.time)
        .sampling(match args.sample_every {
            SampleEvery::Steps(n) => Sampling::Every(n),
            SampleEvery::Auto => Sampling::Auto,
        })
        .paths(args.paths)
        .seed(args.seed)
        .bins(args.bins)
        .joint_bins(args.joint_bins)
        .range_factor(args.range);
    if let Some(text) = &args.path_range {
        let (start, end) = parse_range(text, args.paths)?;
        builder = builder.path_range(start, end);
    }
    if let Some(text) = &args.impact_speeds {
        builder = builder.impact_speeds(crate::cli::parse_numbers("--impact-speeds", text)?);
    }
    Ok(builder.build()?)
}

/// The thread count: the flag, or every core.
pub fn threads(args: &SimArgs) -> Result<usize, CliError> {
    Ok(engine::checked_threads(args.threads)?)
}

/// The run's spec, with the step and path time `--tol` chose (and its plan) where it
/// is given.
pub fn planned_spec(
    args: &SimArgs,
    threads: usize,
) -> Result<(EnsembleSpec, Option<accuracy::Plan>), CliError> {
    let spec = spec(args)?;
    let Some(tol) = args.tol else {
        return Ok((spec, None));
    };
    let (chosen, plan) = accuracy::plan(&spec, tol, threads)?;
    vibro_core::sim::Schedule::new(chosen.dt, chosen.burn, chosen.time, chosen.sample_every)?;
    guards::note(&format!(
        "--tol {tol}: dt = {:.4e}, time = {:.4e} per path, {:.1e} path-steps (pilot order {:.2}{}, projected bias {:.1e}, standard error {:.1e})",
        plan.dt,
        plan.time,
        plan.path_steps,
        plan.order,
        if plan.order_measured { "" } else { " assumed" },
        plan.bias_estimate,
        plan.projected_stderr
    ));
    if plan.path_steps > LONG_RUN_STEPS {
        guards::emit(&[format!(
            "--tol {tol} needs {:.1e} path-steps: hours or more at a few 1e8 per second per core; a looser --tol or --theory exact (vibro stats) is faster",
            plan.path_steps
        )]);
    }
    Ok((chosen, Some(plan)))
}

/// Path-steps beyond which a `--tol` run is warned about: about an hour on two cores.
const LONG_RUN_STEPS: f64 = 1e12;

/// Records `--tol`'s plan and what the run reached in the run's JSON.
pub fn record_plan(value: &mut Value, plan: Option<&accuracy::Plan>, run: &Ensemble) {
    if let Some(plan) = plan {
        value["sim"]["tol"] = json!(plan.tol);
        value["accuracy"] = accuracy::outcome(plan, run.mean_energy());
    }
}

/// Runs `vibro simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<String, CliError> {
    engine::set_progress(args.sim.progress);
    let n_threads = threads(&args.sim)?;
    let (spec, plan) = planned_spec(&args.sim, n_threads)?;
    let outputs = Outputs::of(args.sim.outputs.as_deref(), spec.joint_bins)?;
    // CSV runs in slices merged exactly into the whole run, for its per-bin errors.
    let grouped = match args.format {
        SimFormat::Csv => run_grouped(&spec, GROUPS, n_threads, outputs.observing())?,
        SimFormat::Json | SimFormat::Text => Grouped::whole(engine::run_observing(
            &spec,
            n_threads,
            outputs.observing(),
        )?),
    };
    guards::emit(&guards::run_warnings(&grouped.run, outputs.impact_rate));
    let mut value = finite_json(&grouped.run, n_threads)?;
    record_plan(&mut value, plan.as_ref(), &grouped.run);
    outputs.retain_json(&mut value);
    check_finite(json_numbers(&value))?;
    Ok(match args.format {
        SimFormat::Json => format!("{value}\n"),
        SimFormat::Csv => to_csv(&grouped, outputs),
        SimFormat::Text => to_text(&grouped.run, outputs),
    })
}

/// The JSON of a run, refused if any number in it is not finite.
fn finite_json(run: &Ensemble, threads: usize) -> Result<Value, CliError> {
    let value = to_json(run, threads);
    check_finite(json_numbers(&value))?;
    Ok(value)
}

/// The run in one sentence, for text outputs.
pub fn describe_run(spec: &EnsembleSpec) -> String {
    format!(
        "Monte Carlo ({}, dt = {}, {} paths x {} time units, seed {})",
        spec.scheme.name(),
        // Six digits: a step and time chosen by --tol have seventeen.
        round_significant(spec.dt, 6),
        spec.path_range.1 - spec.path_range.0,
        round_significant(spec.time, 6),
        spec.seed
    )
}

/// The scalars of a run with their standard errors (the histograms are in JSON and CSV).
fn to_text(run: &Ensemble, outputs: Outputs) -> String {
    let mut out = format!("{}\n", describe_run(&run.spec));
    out.push_str(&format!(
        "{:<20} {:>14} {:>10}\n",
        "quantity", "value", "stderr"
    ));
    let rows = [
        ("mean energy", "mean_energy", run.mean_energy()),
        ("impact rate", "impact_rate", run.impact_rate()),
        (
            "mean displacement",
            "mean_displacement",
            run.mean_displacement(),
        ),
        (
            "velocity variance",
            "velocity_variance",
            run.velocity_variance(),
        ),
        ("stick rate", "stick_rate", run.stick_rate()),
    ];
    for (name, _, w) in rows.into_iter().filter(|row| outputs.wants(row.1)) {
        let se = w.stderr.map_or("n/a".to_string(), |s| format!("{s:.2e}"));
        out.push_str(&format!("{name:<20} {:>14.6e} {se:>10}\n", w.value));
    }
    if outputs.impact_rate {
        out.push_str(&impact_text(run));
    }
    out.push_str(&format!(
        "({} path-steps in {:.2} s; the histograms are in --format json or csv)\n",
        run.path_steps, run.wall_seconds
    ));
    out
}

/// The text rows of the rates above each speed, and what the total count counts.
fn impact_text(run: &Ensemble) -> String {
    let mut out = String::new();
    let s = &run.spec;
    for (&u, w) in s.impact_speeds.iter().zip(run.rates_above()) {
        let se = w.stderr.map_or("n/a".to_string(), |s| format!("{s:.2e}"));
        let star = impact_speeds::unresolved_mark(u, &s.params, s.dt);
        let name = format!("rate above {}{star}", format_number(u));
        out.push_str(&format!("{name:<20} {:>14.6e} {se:>10}\n", w.value));
    }
    out.push_str(&format!(
        "(impact rate: every impact resolved at dt = {}; slower than about f_e sqrt(dt) = {:.2e} they are missed, so at small r it grows as dt shrinks; the rates above a speed converge, * where the speed is below {} f_e sqrt(dt))\n",
        s.dt,
        impact_speeds::resolved_speed(&s.params, s.dt),
        impact_speeds::RESOLVED_MULTIPLE
    ));
    out
}

/// A statistic with its standard error, and `step_bias: null`: the step's bias is not
/// estimated for it (only the mean energy's is, in [`to_json`]).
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

/// The JSON of a run: the public contract of issue 3 plus what `merge` needs.
pub fn to_json(run: &Ensemble, threads: usize) -> Value {
    let s = &run.spec;
    let energy = run.mean_energy();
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
    json!({
        "params": params_json_of(&s.params),
        "sim": {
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
        },
        // The step's bias beside the standard error: expected for the splitting schemes
        // (relative, times the value), not estimated (null) otherwise.
        "mean_energy": {
            "value": energy.value,
            "stderr": energy.stderr,
            "step_bias": guards::mean_energy_step_bias(run).map(|b| b * energy.value),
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
        "histograms": histograms,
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

/// `vibro simulate --format csv`: the scalars, then each histogram bin with its density
/// and the density's standard error from the spread of the run's slices.
fn to_csv(grouped: &Grouped, outputs: Outputs) -> String {
    let run = &grouped.run;
    let mut out = String::from("section,lo,hi,value,stderr\n");
    let scalar = |name: &str, w: WithError| {
        let se = w.stderr.map(format_number).unwrap_or_default();
        format!("{name},,,{},{se}\n", format_number(w.value))
    };
    let scalars = [
        ("mean_energy", run.mean_energy()),
        ("impact_rate", run.impact_rate()),
        ("mean_displacement", run.mean_displacement()),
        ("velocity_variance", run.velocity_variance()),
        ("stick_rate", run.stick_rate()),
    ];
    for (name, w) in scalars.into_iter().filter(|s| outputs.wants(s.0)) {
        out.push_str(&scalar(name, w));
    }
    let impacts = outputs.impact_rate;
    for (&u, w) in (run.spec.impact_speeds.iter().zip(run.rates_above())).filter(|_| impacts) {
        let se = w.stderr.map(format_number).unwrap_or_default();
        out.push_str(&format!(
            "impact_rate_above,{},,{},{se}\n",
            format_number(u),
            format_number(w.value)
        ));
    }
    for bin in run.speed_density().into_iter().filter(|_| impacts) {
        let se = bin.density.stderr.map(format_number).unwrap_or_default();
        out.push_str(&format!(
            "impact_speed_rate,{},{},{},{se}\n",
            format_number(bin.lo),
            format_number(bin.hi),
            format_number(bin.density.value)
        ));
    }
    let sections: [(&str, Pick); 4] = [
        ("energy", |e| &e.histograms.energy),
        ("displacement", |e| &e.histograms.displacement),
        ("velocity", |e| &e.histograms.velocity),
        ("impact_speed", |e| &e.histograms.impact_speed),
    ];
    for (name, pick) in sections.into_iter().filter(|s| outputs.wants(s.0)) {
        let hist = pick(run);
        for (i, se) in grouped.bin_stderr(pick).into_iter().enumerate() {
            let se = if se.is_finite() {
                format_number(se)
            } else {
                String::new()
            };
            out.push_str(&format!(
                "{name},{},{},{},{se}\n",
                format_number(hist.edge(i)),
                format_number(hist.edge(i + 1)),
                format_number(hist.density(i))
            ));
        }
    }
    out
}

/// The flags whose values make two runs' specifications differ.
fn differing_flags(a: &EnsembleSpec, b: &EnsembleSpec) -> Vec<&'static str> {
    let (pa, pb) = (&a.params, &b.params);
    let checks = [
        ("--a", pa.a() != pb.a()),
        ("--b", pa.b() != pb.b()),
        ("--c", pa.c() != pb.c()),
        ("--f", pa.f() != pb.f()),
        ("--r", pa.r() != pb.r()),
        ("--eps", pa.eps() != pb.eps()),
        ("--scheme", a.scheme != b.scheme),
        ("--dt", a.dt != b.dt),
        ("--stick", a.chatter != b.chatter),
        ("--burn", a.burn != b.burn),
        ("--time", a.time != b.time),
        ("--sample-every", a.sample_every != b.sample_every),
        ("--paths", a.paths != b.paths),
        ("--seed", a.seed != b.seed),
        ("--bins", a.bins != b.bins),
        ("--joint-bins", a.joint_bins != b.joint_bins),
        ("--range", a.ranges != b.ranges),
        ("--impact-speeds", a.impact_speeds != b.impact_speeds),
    ];
    let differ: Vec<&str> = checks.iter().filter(|c| c.1).map(|c| c.0).collect();
    if differ.is_empty() {
        vec!["the run flags"]
    } else {
        differ
    }
}

/// Runs `vibro merge`.
pub fn merge(args: &MergeArgs) -> Result<String, CliError> {
    let mut runs = Vec::new();
    for path in &args.files {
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
            return Err(CliError::usage(format!(
                "{name}: {} differ from {first_name}'s; only --path-range may differ",
                differing_flags(&run.spec, &key).join(", ")
            )));
        }
        merged
            .append(&run)
            .map_err(|e| CliError::usage(format!("{name}: {}", CliError::from(e).message)))?;
    }
    let mut value = finite_json(&merged, threads as usize)?;
    Outputs::all(merged.spec.joint_bins > 0).retain_json(&mut value);
    Ok(format!("{value}\n"))
}
