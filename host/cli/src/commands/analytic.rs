//! `vibro pdf` and `vibro stats`: an averaged theory or the exact law at the points
//! asked for.

use crate::args::values::Points;
use crate::args::{PdfArgs, StatsArgs, StatsFormat, TableFormat};
use crate::error::CliError;
use serde_json::{json, Value};
use vibro::against_exact;
use vibro::exact::Exact;
use vibro::io::format_number;
use vibro::law::{Law, Needs, PdfKind, PointDensity, RateAbove};
use vibro::named::Named;
use vibro::stats::{exact_outputs, Stats, StatsRequest};
use vibro::{warnings, Params};
use vibro_core::Statistic;

/// Grid size when neither `--at` nor `--grid` is given.
pub const DEFAULT_GRID: usize = 101;
/// The automatic grid ends at the energy `TAIL_FACTOR * E[H]` (for the exponential
/// law of `c = 0` the density there is `exp(-10) ~ 5e-5` of its peak).
const TAIL_FACTOR: f64 = 10.0;

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let step = (hi - lo) / (n - 1) as f64;
    (0..n)
        .map(|i| if i + 1 == n { hi } else { lo + step * i as f64 })
        .collect()
}

/// The points of the density, from `--at` (pairs for the joint density, numbers for
/// the others) or the grid flags.
fn points(args: &PdfArgs, model: &Law) -> Result<Points, CliError> {
    if let Some(at) = &args.at {
        return match (at, args.kind == PdfKind::Joint) {
            (Points::Plane(_), true) | (Points::Line(_), false) => Ok(at.clone()),
            (Points::Line(_), true) => Err(CliError::usage(
                "--at: the joint density takes x1:x2 pairs (joint points look like 0.5:-0.2)",
            )),
            (Points::Plane(_), false) => Err(CliError::usage(format!(
                "--at: the {} density takes numbers, not x1:x2 pairs",
                args.kind.name()
            ))),
        };
    }
    let n = args.grid.unwrap_or(DEFAULT_GRID);
    if n == 0 {
        return Err(CliError::usage("--grid must be at least 1"));
    }
    let max_points = if args.kind == PdfKind::Joint {
        4_000
    } else {
        10_000_000
    };
    if n > max_points {
        return Err(CliError::usage(
            format!(
                "--grid must be at most {max_points} for {:?} densities",
                args.kind
            )
            .to_lowercase(),
        ));
    }
    let (start, default_end) = default_span(args.kind, model)?;
    let max = match args.max {
        Some(x) if x.is_finite() && x > start => x,
        Some(_) => {
            return Err(CliError::usage(format!(
                "--max must be a finite number > {start} (where the grid starts)"
            )))
        }
        None => default_end,
    };
    Ok(match args.kind {
        PdfKind::Energy | PdfKind::Displacement => Points::Line(linspace(start, max, n)),
        PdfKind::Velocity => Points::Line(linspace(-max, max, n)),
        PdfKind::Joint => {
            let x1 = linspace(start, max, n);
            let v_max = (max - start).max(default_span(PdfKind::Velocity, model)?.1);
            let x2 = linspace(-v_max, v_max, n);
            Points::Plane(
                x1.iter()
                    .flat_map(|&p| x2.iter().map(move |&q| (p, q)))
                    .collect(),
            )
        }
    })
}

/// The default grid of `kind`, `(start, end)`: up to `TAIL_FACTOR` times the mean energy
/// above the scene's floor, the energies from the floor, the displacements of the
/// states below that energy (between the stops), the velocities from 0 (their grid is
/// symmetric); the joint grid's `x1` as far as its velocities reach, within the stops.
fn default_span(kind: PdfKind, model: &Law) -> Result<(f64, f64), CliError> {
    let params: &Params = model.params();
    let floor = params.energy_floor();
    let h_max = floor + TAIL_FACTOR * (model.mean_energy()? - floor);
    let v_max = (2.0 * (h_max - floor)).sqrt();
    let (x_lo, x_hi) = params.displacement_range(h_max);
    Ok(match kind {
        PdfKind::Energy => (floor, h_max),
        PdfKind::Displacement => (x_lo, x_hi),
        PdfKind::Velocity => (0.0, v_max),
        PdfKind::Joint => (x_lo, x_hi.max(x_lo + v_max).min(params.stops().domain().1)),
    })
}

/// Runs `vibro pdf` and returns what goes to stdout.
pub fn pdf(args: &PdfArgs) -> Result<String, CliError> {
    let params = args.model.params()?;
    let (law, theory) = Law::chosen(&params, args.law.theory, args.exact.exact_tol, Needs::Bulk)?;
    warnings::emit(&warnings::law_warnings(&law, false));
    let points = points(args, &law)?;
    let flat: Vec<f64> = match &points {
        Points::Line(xs) => xs.clone(),
        Points::Plane(pairs) => pairs.iter().flat_map(|&(x1, x2)| [x1, x2]).collect(),
    };
    let judge = against_exact::judge_of(&law);
    let densities = against_exact::densities(&law, theory, args.kind, &flat, judge.as_ref())?;
    let mut record = json!({
        "params": law.params_json(theory),
        "kind": args.kind.name(),
        "law": law.describe(theory),
        "pdf": densities.iter().map(|d| d.value).collect::<Vec<_>>(),
    });
    let errors: Vec<Option<f64>> = densities.iter().map(|d| d.error).collect();
    if let Law::Exact(exact) = &law {
        record["tol"] = json!(exact.tol());
        record["error_estimate"] = json!(errors);
        record["singular"] = json!(densities.iter().map(|d| d.singular).collect::<Vec<_>>());
    } else if errors.iter().any(Option::is_some) {
        record["error_against_exact"] = json!(errors);
    }
    let columns = match &points {
        Points::Line(xs) => {
            record["x"] = json!(xs);
            vec![xs.clone()]
        }
        Points::Plane(pairs) => {
            let (x1, x2): (Vec<f64>, Vec<f64>) = pairs.iter().copied().unzip();
            record["x1"] = json!(x1);
            record["x2"] = json!(x2);
            vec![x1, x2]
        }
    };
    Ok(match args.format {
        TableFormat::Json => json_line(record),
        TableFormat::Csv => pdf_csv(&record, &columns, &densities, matches!(law, Law::Exact(_))),
    })
}

/// `vibro pdf --format csv`: a `#` header naming the model, the law and its tolerance,
/// then the points, the density and (exact law) its estimated absolute error and
/// singular mark.
fn pdf_csv(
    record: &Value,
    columns: &[Vec<f64>],
    densities: &[PointDensity],
    exact: bool,
) -> String {
    let names = if columns.len() == 2 { "x1,x2" } else { "x" };
    let mut out = format!(
        "# vibro pdf {}: {}\n# params: {}\n",
        record["kind"].as_str().unwrap_or_default(),
        record["law"].as_str().unwrap_or_default(),
        record["params"]
    );
    let judged = densities.iter().any(|d| d.error.is_some());
    out.push_str(&match (exact, judged) {
        (true, _) => format!("{names},pdf,error_estimate,singular\n"),
        (false, true) => format!("{names},pdf,error_against_exact\n"),
        (false, false) => format!("{names},pdf\n"),
    });
    for (k, d) in densities.iter().enumerate() {
        for column in columns {
            out.push_str(&format_number(column[k]));
            out.push(',');
        }
        out.push_str(&format_number(d.value));
        if judged || exact {
            out.push(',');
            out.push_str(&d.error.map(format_number).unwrap_or_default());
        }
        if exact {
            out.push_str(&format!(",{}", d.singular));
        }
        out.push('\n');
    }
    out
}

/// Runs `vibro stats` and returns what goes to stdout.
pub fn stats(args: &StatsArgs) -> Result<String, CliError> {
    let params = args.model.params()?;
    let impact_speeds = args.impact_speeds.as_ref().map(|speeds| speeds.0.clone());
    let stats = vibro::stats::stats(&StatsRequest {
        params,
        theory: args.law.theory,
        exact_tol: args.exact.exact_tol,
        impact_speeds,
    })?;
    let value = stats.json()?;
    Ok(match args.format {
        StatsFormat::Json => json_line(value),
        StatsFormat::Text => match &stats.law {
            Law::Averaged(model) => averaged_text(&stats, model)?,
            Law::Exact(exact) => exact_text(exact, &stats.rates),
        },
    })
}

/// `vibro stats` of an averaged theory as text: the model, the loss factor, the
/// moments and the rates above each speed, each beside its error against the exact law
/// of the model where one judges it.
fn averaged_text(stats: &Stats, model: &vibro_core::Averaged) -> Result<String, CliError> {
    let m = model.moments()?;
    let p = model.params();
    let judged = stats.judged.as_ref();
    let mut out = format!(
        "averaged theory '{}', loss model '{}'{}\n",
        stats.theory.name(),
        model.loss_model().name(),
        if judged.is_some() {
            format!(
                "; error against the exact law at tol {:e}",
                against_exact::CHECK_TOL
            )
        } else {
            String::new()
        }
    );
    let model_rows = [
        ("a", p.a()),
        ("b_eff = eps*b", p.b_eff()),
        ("c_eff = eps*c", p.c_eff()),
        ("f_eff = sqrt(eps)*f", p.f_eff()),
        ("r", p.r()),
        ("loss factor", model.loss_factor()),
    ];
    for (name, value) in model_rows {
        out.push_str(&format!("{name:<27} {}\n", format_number(value)));
    }
    for (statistic, value) in m.iter() {
        if let Some(value) = value {
            let error = judged.map(|j| j.statistics[statistic]);
            out.push_str(&averaged_row(statistic.label(), *value, error));
        }
    }
    for (k, rate) in stats.rates.iter().enumerate() {
        let name = format!("rate above {}", format_number(rate.speed));
        let error = judged.map(|j| j.rates[k]);
        out.push_str(&averaged_row(&name, rate.value, error));
    }
    out.push_str(
        "(impact rates: the averaged orbit's crossing rate, without the slow impacts of small r)\n",
    );
    Ok(out)
}

/// One row of an averaged theory's text: the value and its error against the exact law
/// (`Some(None)`: the judge has not converged for it; `None`: no judge).
fn averaged_row(name: &str, value: f64, error: Option<Option<f64>>) -> String {
    let judged = match error {
        Some(Some(e)) => format!("  ({:+.2} % against the exact law)", 100.0 * e),
        Some(None) => "  (error unknown: the exact law has not converged for it)".into(),
        None => String::new(),
    };
    format!("{name:<27} {}{judged}\n", format_number(value))
}

/// The exact law's rates above each speed as text rows.
fn impacts_text(rates: &[RateAbove], exact: &Exact) -> String {
    let mut out = String::new();
    for r in rates {
        let name = format!("rate above {}", format_number(r.speed));
        let row = exact_value_text(exact, r.value, r.estimate);
        out.push_str(&format!("{name:<27} {row}\n"));
    }
    out
}

/// `vibro stats --theory exact` as text: the five outputs with their error estimates,
/// what the solver did, the rates above each speed.
fn exact_text(exact: &Exact, rates: &[RateAbove]) -> String {
    let (m, estimate) = exact_outputs(exact);
    let mut out = format!(
        "exact stationary law (Fokker-Planck, {} levels, finest {} cells, {:.2} s)\n",
        exact.levels().len(),
        exact.levels().last().map_or(0, |l| l.cells),
        exact.seconds()
    );
    let defined = |s: &Statistic| s.is_defined_for(exact.params());
    for statistic in Statistic::ALL.into_iter().filter(defined) {
        let row = exact_value_text(exact, m[statistic], Some(estimate[statistic]));
        out.push_str(&format!("{:<27} {row}\n", statistic.label()));
    }
    out.push_str(&impacts_text(rates, exact));
    let missed = estimate
        .iter()
        .any(|(_, e)| exact.converged((1.0, *e)).is_none())
        || rates.iter().any(|r| r.converged.is_none());
    if missed {
        out.push_str(&format!(
            "(not converged: the grids that meet --tol {:e} for the bulk moments do not resolve these; a looser --tol prints them to it, --impact-speeds LIST refines for the rates named, at the cost it takes)\n",
            exact.tol()
        ));
    }
    out
}

/// A value of the exact law as text: converged, with the tolerance it met as its bound;
/// else "not converged" with the estimate that missed it.
fn exact_value_text(exact: &Exact, value: f64, estimate: Option<f64>) -> String {
    let tol = exact.tol();
    match estimate {
        Some(e) if e <= tol => format!("{}  (rel. error <= {tol:e})", format_number(value)),
        Some(e) => format!("not converged  (est. rel. error {e:.1e} > tol {tol:e})"),
        None => format_number(value),
    }
}

fn json_line(value: Value) -> String {
    let mut text = value.to_string();
    text.push('\n');
    text
}
