//! `vibro simulate` and `vibro merge`: the library's run records as JSON, CSV or a text
//! table.

use crate::args::values::SampleEvery;
use crate::args::{MergeArgs, SimArgs, SimFormat, SimulateArgs};
use crate::error::CliError;
use crate::Finished;
use vibro::engine::accuracy::Plan;
use vibro::engine::grouped::{Grouped, Pick};
use vibro::engine::impact_speeds;
use vibro::engine::outputs::{Output, Outputs};
use vibro::engine::round_significant;
use vibro::engine::{self, Ensemble, EnsembleSpec, Sampling, WithError};
use vibro::io::format_number;
use vibro::named::Named;
use vibro::simulation::SimulateRequest;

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
    if let Some((start, end)) = args.path_range {
        builder = builder.path_range(start, end);
    }
    if let Some(speeds) = &args.impact_speeds {
        builder = builder.impact_speeds(speeds.0.clone());
    }
    Ok(builder.build()?)
}

/// The thread count: the flag, or every core.
pub fn threads(args: &SimArgs) -> Result<usize, CliError> {
    Ok(engine::checked_threads(args.threads)?)
}

/// The run the Monte Carlo flags ask for: its spec, its tolerance, what it computes,
/// its threads; `in_slices` for per-bin standard errors.
pub fn request(args: &SimArgs, in_slices: bool) -> Result<SimulateRequest, CliError> {
    engine::set_progress(args.progress);
    let spec = spec(args)?;
    let outputs = Outputs::of(
        args.outputs.as_ref().map(|o| o.0.as_str()),
        spec.joint_bins(),
    )?;
    Ok(SimulateRequest {
        spec,
        tol: args.tol,
        outputs,
        threads: threads(args)?,
        in_slices,
    })
}

/// Runs `vibro simulate`.
pub fn simulate(args: &SimulateArgs) -> Result<Finished, CliError> {
    // CSV runs in slices merged exactly into the whole run, for its per-bin errors.
    let in_slices = args.format == SimFormat::Csv;
    let simulation = vibro::simulation::simulate(&request(&args.sim, in_slices)?)?;
    let value = simulation.json()?;
    let text = match args.format {
        SimFormat::Json => format!("{value}\n"),
        SimFormat::Csv => to_csv(&simulation.grouped, simulation.outputs),
        SimFormat::Text => {
            let mut text = to_text(simulation.run(), simulation.outputs);
            text.push_str(&tolerance_text(simulation.plan.as_ref(), simulation.run()));
            text
        }
    };
    Ok(Finished {
        text,
        missed: simulation.missed_tolerance(),
    })
}

/// The text line of a run to a tolerance: the bound it reached and whether it met it.
pub fn tolerance_text(plan: Option<&Plan>, run: &Ensemble) -> String {
    let Some(plan) = plan else {
        return String::new();
    };
    match plan.reached(run.mean_energy()) {
        Some((bound, met)) => format!(
            "--tol {}: relative error bound of E[H] |bias| + 2 se = {bound:.2e} ({}; bias {:+.2e})\n",
            plan.tol,
            if met { "met" } else { "MISSED" },
            plan.signed_bias()
        ),
        None => format!("--tol {}: not shown met (one path, no standard error)\n", plan.tol),
    }
}

/// The run in one sentence, for text outputs.
pub fn describe_run(spec: &EnsembleSpec) -> String {
    format!(
        "Monte Carlo ({}, dt = {}, {} paths x {} time units, seed {})",
        spec.scheme().name(),
        // Six digits: a step and time chosen by --tol have seventeen.
        round_significant(spec.dt(), 6),
        spec.path_range().1 - spec.path_range().0,
        round_significant(spec.time(), 6),
        spec.seed()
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
    // A scene without a stop has no impact: its rows say nothing.
    let stops = run.spec.params().stops().shape() != vibro_core::model::Shape::Free;
    let impact_row = |key: &str| key == "impact_rate" || key == "stick_rate";
    let shown = |row: &(&str, &str, _)| outputs.wants(row.1) && (stops || !impact_row(row.1));
    for (name, _, w) in rows.into_iter().filter(shown) {
        let se = w.stderr.map_or("n/a".to_string(), |s| format!("{s:.2e}"));
        out.push_str(&format!("{name:<20} {:>14.6e} {se:>10}\n", w.value));
    }
    if outputs.has(Output::ImpactRate) && stops {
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
    for (&u, w) in s.impact_speeds().iter().zip(run.rates_above()) {
        let se = w.stderr.map_or("n/a".to_string(), |s| format!("{s:.2e}"));
        let star = impact_speeds::unresolved_mark(u, s.params(), s.dt());
        let name = format!("rate above {}{star}", format_number(u));
        out.push_str(&format!("{name:<20} {:>14.6e} {se:>10}\n", w.value));
    }
    out.push_str(&format!(
        "(impact rate: every impact resolved at dt = {}; slower than about f_e sqrt(dt) = {:.2e} they are missed, so at small r it grows as dt shrinks; the rates above a speed converge, * where the speed is below {} f_e sqrt(dt))\n",
        s.dt(),
        impact_speeds::resolved_speed(s.params(), s.dt()),
        impact_speeds::RESOLVED_MULTIPLE
    ));
    out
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
    let impacts = outputs.has(Output::ImpactRate);
    for (&u, w) in (run.spec.impact_speeds().iter().zip(run.rates_above())).filter(|_| impacts) {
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

/// Runs `vibro merge`.
pub fn merge(args: &MergeArgs) -> Result<String, CliError> {
    let value = vibro::simulation::merge(&args.files, args.partial)?;
    Ok(format!("{value}\n"))
}
