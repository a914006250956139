//! `vibro compare`: the library's comparison of a Monte Carlo with a law, as JSON, CSV
//! or a text table.

use crate::args::{CompareArgs, SimFormat};
use crate::commands::simulate::{describe_run, request, tolerance_text};
use crate::error::CliError;
use crate::Finished;
use vibro::compare::{in_errors, CompareRequest, Compared, Comparison, Noise, SIGNS};
use vibro::engine::impact_speeds;
use vibro::engine::outputs::{Output, Outputs};
use vibro::engine::{Ensemble, EnsembleSpec, WithError};
use vibro::io::format_number;

/// Runs `vibro compare`.
pub fn compare(args: &CompareArgs) -> Result<Finished, CliError> {
    let simulation = request(&args.sim, true)?;
    let theory = args.law.averaged_by_default(simulation.spec.params());
    let compared = vibro::compare::compare(&CompareRequest {
        simulation,
        theory,
        exact_tol: args.exact_tol,
    })?;
    let run = compared.simulation.run();
    let text = match args.format {
        SimFormat::Json => format!("{}\n", compared.json()),
        SimFormat::Csv => compare_csv(
            &compared.comparison,
            run,
            &compared.noise,
            compared.simulation.outputs,
        ),
        SimFormat::Text => {
            let plan = compared.simulation.plan.as_ref();
            text(&compared) + &tolerance_text(plan, run)
        }
    };
    Ok(Finished {
        text,
        missed: compared.simulation.missed_tolerance(),
    })
}

/// The label of the rate above `speed` in the text and CSV outputs, starred where the
/// run's step does not resolve it ([`impact_speeds::is_resolved`]).
fn rate_label(speed: f64, spec: &EnsembleSpec) -> String {
    let star = impact_speeds::unresolved_mark(speed, spec.params(), spec.dt());
    format!("> {}{star}", format_number(speed))
}

/// One row of the text table: the theory's value (or "not converged"), the Monte
/// Carlo's with its standard error, and their difference in standard errors.
fn text_row(name: &str, theory: Option<f64>, mc: WithError) -> String {
    let na = || "n/a".to_string();
    let th = theory.map_or("not converged".to_string(), |t| format!("{t:.6e}"));
    let se = mc.stderr.map_or_else(na, |s| format!("{s:.2e}"));
    let diff = theory
        .and_then(|t| in_errors(mc, t))
        .map_or_else(na, |d| format!("{d:+.2}"));
    format!(
        "{name:<14} {th:>14} {:>14.6e} {se:>10} {diff:>10}\n",
        mc.value
    )
}

/// `vibro compare --format csv`: the scalars, each density's distances, and one row per
/// bin (theory and Monte Carlo densities, the latter's standard error, the difference in
/// standard errors, the bin's edges).
fn compare_csv(cmp: &Comparison, run: &Ensemble, noise: &Noise, outputs: Outputs) -> String {
    let mut out = String::from(
        "quantity,theory,monte_carlo,stderr,diff_in_stderr,l1,hellinger,l1_floor,lo,hi\n",
    );
    let number = |x: Option<f64>| {
        x.filter(|v| v.is_finite())
            .map(format_number)
            .unwrap_or_default()
    };
    let row = |name: &str, th: Option<f64>, mc: WithError, speed: Option<f64>| {
        format!(
            "{name},{},{},{},{},,,,{},\n",
            number(th),
            format_number(mc.value),
            number(mc.stderr),
            number(th.and_then(|t| in_errors(mc, t))),
            number(speed)
        )
    };
    if outputs.has(Output::MeanEnergy) {
        let theory = Some(cmp.theory_mean_energy);
        out.push_str(&row("mean_energy", theory, run.mean_energy(), None));
    }
    if outputs.has(Output::ImpactRate) {
        out.push_str(&row(
            "impact_rate",
            cmp.theory_impact_rate,
            run.impact_rate(),
            None,
        ));
    }
    // Empty unless the impact rates were asked for.
    for ((&u, mc), th) in (run.spec.impact_speeds().iter())
        .zip(run.rates_above())
        .zip(&cmp.theory_rates_above)
    {
        out.push_str(&row("impact_rate_above", *th, mc, Some(u)));
    }
    let h = &run.histograms;
    let hists = [&h.energy, &h.displacement, &h.velocity];
    let pdfs = (cmp.pdfs.iter().zip(noise).zip(hists)).filter(|(((n, _), _), _)| outputs.wants(n));
    for (((name, d), (floor, se)), hist) in pdfs {
        out.push_str(&format!(
            "{name}_pdf,,,,,{},{},{},,\n",
            format_number(d.l1),
            format_number(d.hellinger),
            number(*floor)
        ));
        for (i, (&th, &se)) in d.theory_density.iter().zip(se).enumerate() {
            let mc = WithError {
                value: hist.density(i),
                stderr: Some(se).filter(|s| s.is_finite()),
            };
            out.push_str(&format!(
                "{name}_bin,{},{},{},{},,,,{},{}\n",
                format_number(th),
                format_number(mc.value),
                number(mc.stderr),
                number(in_errors(mc, th)),
                format_number(hist.edge(i)),
                format_number(hist.edge(i + 1))
            ));
        }
    }
    out
}

/// The text table.
fn text(compared: &Compared) -> String {
    let (cmp, run, outputs) = (
        &compared.comparison,
        compared.simulation.run(),
        compared.simulation.outputs,
    );
    let spec = &run.spec;
    let mut out = format!(
        "{} against the {}\n",
        compared.law.describe(compared.theory),
        describe_run(spec)
    );
    out.push_str(&format!(
        "{:<14} {:>14} {:>14} {:>10} {:>10}\n",
        "quantity", "theory", "monte carlo", "stderr", "diff/se"
    ));
    if outputs.has(Output::MeanEnergy) {
        out.push_str(&text_row(
            "mean energy",
            Some(cmp.theory_mean_energy),
            run.mean_energy(),
        ));
    }
    if outputs.has(Output::ImpactRate) {
        out.push_str(&impacts_text(compared));
    }
    if compared.pdfs().next().is_some() {
        out.push_str(&format!(
            "{:<14} {:>14} {:>14} {:>14}\n",
            "pdf", "L1", "MC L1 floor", "Hellinger"
        ));
    }
    for ((name, d), (floor, _)) in compared.pdfs() {
        let floor = floor.map_or("n/a".to_string(), |f| format!("{f:.4e}"));
        out.push_str(&format!(
            "{:<14} {:>14.4e} {:>14} {:>14.4e}\n",
            name, d.l1, floor, d.hellinger
        ));
    }
    out.push_str(&format!(
        "({} path-steps in {:.2} s)\n{SIGNS}\n",
        run.path_steps, run.wall_seconds
    ));
    out
}

/// The impact rates' rows of the text table.
fn impacts_text(compared: &Compared) -> String {
    let (cmp, run) = (&compared.comparison, compared.simulation.run());
    let spec = &run.spec;
    let mut out = text_row("impact rate", cmp.theory_impact_rate, run.impact_rate());
    for ((&u, mc), th) in (spec.impact_speeds().iter())
        .zip(run.rates_above())
        .zip(&cmp.theory_rates_above)
    {
        out.push_str(&text_row(&rate_label(u, spec), *th, mc));
    }
    out.push_str(&format!(
            "(> u: impacts per unit time faster than u; * where u < {} f_e sqrt(dt), too slow for this dt to resolve. The total impact rate: {})\n",
            impact_speeds::RESOLVED_MULTIPLE,
            compared.law.impacts_counted()
        ));
    out
}
