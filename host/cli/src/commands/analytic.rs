//! `vibro pdf` and `vibro stats`: an averaged theory or the exact law at the points
//! asked for.

use crate::args::values::Points;
use crate::args::{PdfArgs, StatsArgs, StatsFormat, TableFormat};
use crate::error::CliError;
use serde_json::{json, Value};
use vibro::exact::Exact;
use vibro::io::format_number;
use vibro::law::{evaluate, Law, Needs, PdfKind, RateAbove};
use vibro::named::Named;
use vibro::stats::{exact_outputs, StatsRequest};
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
    let max = match args.max {
        Some(x) if x.is_finite() && x > 0.0 => x,
        Some(_) => return Err(CliError::usage("--max must be a finite number > 0")),
        None => default_max(args.kind, model)?,
    };
    Ok(match args.kind {
        PdfKind::Energy | PdfKind::Displacement => Points::Line(linspace(0.0, max, n)),
        PdfKind::Velocity => Points::Line(linspace(-max, max, n)),
        PdfKind::Joint => {
            let x1 = linspace(0.0, max, n);
            let x2 = linspace(-max, max, n);
            Points::Plane(
                x1.iter()
                    .flat_map(|&p| x2.iter().map(move |&q| (p, q)))
                    .collect(),
            )
        }
    })
}

fn default_max(kind: PdfKind, model: &Law) -> Result<f64, CliError> {
    let h_max = TAIL_FACTOR * model.mean_energy()?;
    let params: &Params = model.params();
    Ok(match kind {
        PdfKind::Energy => h_max,
        PdfKind::Displacement => params.amplitude_sq(h_max).sqrt(),
        PdfKind::Velocity => (2.0 * h_max).sqrt(),
        PdfKind::Joint => params.amplitude_sq(h_max).sqrt().max((2.0 * h_max).sqrt()),
    })
}

/// Runs `vibro pdf` and returns what goes to stdout.
pub fn pdf(args: &PdfArgs) -> Result<String, CliError> {
    let model = Law::new(
        &args.model.params()?,
        args.law.theory,
        args.exact.exact_tol,
        Needs::Bulk,
    )?;
    warnings::emit(&warnings::law_warnings(&model, false));
    let kind_name = format!("{:?}", args.kind).to_lowercase();
    match points(args, &model)? {
        Points::Line(xs) => {
            let pdf = evaluate(&model, args.kind, &xs)?;
            Ok(match args.format {
                TableFormat::Csv => {
                    let mut out = String::from("x,pdf\n");
                    for (x, p) in xs.iter().zip(&pdf) {
                        out.push_str(&format!("{},{}\n", format_number(*x), format_number(*p)));
                    }
                    out
                }
                TableFormat::Json => json_line(json!({
                    "params": model.params_json(args.law.theory),
                    "kind": kind_name,
                    "x": xs,
                    "pdf": pdf,
                })),
            })
        }
        Points::Plane(pairs) => {
            let flat: Vec<f64> = pairs.iter().flat_map(|&(x1, x2)| [x1, x2]).collect();
            let pdf = evaluate(&model, args.kind, &flat)?;
            Ok(match args.format {
                TableFormat::Csv => {
                    let mut out = String::from("x1,x2,pdf\n");
                    for ((x1, x2), p) in pairs.iter().zip(&pdf) {
                        out.push_str(&format!(
                            "{},{},{}\n",
                            format_number(*x1),
                            format_number(*x2),
                            format_number(*p)
                        ));
                    }
                    out
                }
                TableFormat::Json => {
                    let (x1, x2): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
                    json_line(json!({
                        "params": model.params_json(args.law.theory),
                        "kind": kind_name,
                        "x1": x1,
                        "x2": x2,
                        "pdf": pdf,
                    }))
                }
            })
        }
    }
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
            Law::Averaged(model) => averaged_text(args, model, &stats.rates)?,
            Law::Exact(exact) => exact_text(exact, &stats.rates),
        },
    })
}

/// `vibro stats` of an averaged theory as text: the model, the loss factor, the
/// moments and the rates above each speed.
fn averaged_text(
    args: &StatsArgs,
    model: &vibro_core::Averaged,
    rates: &[RateAbove],
) -> Result<String, CliError> {
    let m = model.moments()?;
    let p = model.params();
    let mut rows = vec![
        ("a", p.a()),
        ("b_eff = eps*b", p.b_eff()),
        ("c_eff = eps*c", p.c_eff()),
        ("f_eff = sqrt(eps)*f", p.f_eff()),
        ("r", p.r()),
        ("loss factor", model.loss_factor()),
    ];
    rows.extend(m.iter().filter_map(|(s, v)| Some((s.label(), (*v)?))));
    let mut out = format!(
        "averaged theory '{}', loss model '{}'\n",
        args.law.theory.name(),
        model.loss_model().name()
    );
    for (name, value) in rows {
        out.push_str(&format!("{name:<27} {}\n", format_number(value)));
    }
    out.push_str(&impacts_text(rates));
    out.push_str(
        "(impact rates: the averaged orbit's crossing rate, without the slow impacts of small r)\n",
    );
    Ok(out)
}

/// The rates above each speed as text rows.
fn impacts_text(rates: &[RateAbove]) -> String {
    let mut out = String::new();
    for r in rates {
        let name = format!("rate above {}", format_number(r.speed));
        let value = r
            .converged
            .map_or("not converged".to_string(), format_number);
        let estimate = r
            .estimate
            .map_or(String::new(), |e| format!("  (est. rel. error {e:.1e})"));
        out.push_str(&format!("{name:<27} {value}{estimate}\n"));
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
    for statistic in Statistic::ALL {
        let value = (exact.converged((m[statistic], estimate[statistic])))
            .map_or("not converged".to_string(), format_number);
        out.push_str(&format!(
            "{:<27} {value}  (est. rel. error {:.1e})\n",
            statistic.label(),
            estimate[statistic]
        ));
    }
    out.push_str(&impacts_text(rates));
    out
}

fn json_line(value: Value) -> String {
    let mut text = value.to_string();
    text.push('\n');
    text
}
