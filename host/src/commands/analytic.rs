//! `vibro pdf` and `vibro stats`: an averaged theory or the exact law at the points
//! asked for.

use crate::cli::{
    parse_pairs, parse_points, PdfArgs, PdfKind, StatsArgs, StatsFormat, TableFormat,
};
use crate::commands::guards;
use crate::engine::impact_speeds;
use crate::error::CliError;
use crate::exact::{Exact, Moments};
use crate::io::{check_finite, format_number};
use crate::law::{evaluate, exact_params_json, Law, Needs, RateAbove};
use crate::named::Named;
use serde_json::{json, Value};
use vibro_core::Params;

/// Grid size when neither `--at` nor `--grid` is given.
pub const DEFAULT_GRID: usize = 101;
/// The automatic grid ends at the energy `TAIL_FACTOR * E[H]` (for the exponential
/// law of `c = 0` the density there is `exp(-10) ~ 5e-5` of its peak).
const TAIL_FACTOR: f64 = 10.0;

/// The points of a one-variable density, from `--at` or the grid flags.
enum Points {
    Line(Vec<f64>),
    Plane(Vec<(f64, f64)>),
}

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let step = (hi - lo) / (n - 1) as f64;
    (0..n)
        .map(|i| if i + 1 == n { hi } else { lo + step * i as f64 })
        .collect()
}

fn points(args: &PdfArgs, model: &Law) -> Result<Points, CliError> {
    if let Some(text) = &args.at {
        if args.kind == PdfKind::Joint {
            return Ok(Points::Plane(parse_pairs(text)?));
        }
        let xs = parse_points(text)?;
        return Ok(Points::Line(xs));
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
        args.tol,
        Needs::Bulk,
    )?;
    guards::emit(&guards::law_warnings(&model, false));
    let kind_name = format!("{:?}", args.kind).to_lowercase();
    match points(args, &model)? {
        Points::Line(xs) => {
            let pdf = evaluate(&model, args.kind, &xs, "--at")?;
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
            let pdf = evaluate(&model, args.kind, &flat, "--at")?;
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
    let speeds = crate::cli::impact_speeds(args.impact_speeds.as_deref(), &params)?;
    let law = Law::new(&params, args.law.theory, args.tol, Needs::Impacts(&speeds))?;
    guards::emit(&guards::law_warnings(&law, true));
    let rates = law.rates_above(&speeds)?;
    let impacts = impacts_json(&law, &rates);
    let model = match law {
        Law::Averaged(model) => *model,
        Law::Exact(exact) => return exact_stats(args, &exact, &rates, impacts),
    };
    let m = model.moments()?;
    let p = model.params();
    check_finite([
        m.mean_energy,
        m.mean_displacement,
        m.velocity_variance,
        m.impact_rate,
    ])?;
    Ok(match args.format {
        StatsFormat::Json => json_line(json!({
            "params": crate::io::params_json(&model, args.law.theory),
            "mean_energy": m.mean_energy,
            "mean_displacement": m.mean_displacement,
            "velocity_variance": m.velocity_variance,
            "impact_rate": m.impact_rate,
            "b_eff": p.b_eff(),
            "c_eff": p.c_eff(),
            "f_eff": p.f_eff(),
            "loss_factor": model.loss_factor(),
            "impacts": impacts,
        })),
        StatsFormat::Text => {
            let rows = [
                ("a", p.a()),
                ("b_eff = eps*b", p.b_eff()),
                ("c_eff = eps*c", p.c_eff()),
                ("f_eff = sqrt(eps)*f", p.f_eff()),
                ("r", p.r()),
                ("loss factor", model.loss_factor()),
                ("mean energy E[H]", m.mean_energy),
                ("mean displacement E[x1]", m.mean_displacement),
                ("velocity variance E[x2^2]", m.velocity_variance),
                ("impact rate (1/time)", m.impact_rate),
            ];
            let mut out = format!(
                "averaged theory '{}', loss model '{}'\n",
                args.law.theory.name(),
                model.loss_model().name()
            );
            for (name, value) in rows {
                out.push_str(&format!("{name:<27} {}\n", format_number(value)));
            }
            out.push_str(&impacts_text(&rates));
            out.push_str("(impact rates: the averaged orbit's crossing rate, without the slow impacts of small r)\n");
            out
        }
    })
}

/// The `impacts` object of `vibro stats`: what the law counts, the rate above each
/// speed, the density between successive speeds (impacts per unit time and speed).
fn impacts_json(law: &Law, rates: &[RateAbove]) -> Value {
    let above: Vec<Value> = rates
        .iter()
        .map(|r| json!({ "speed": r.speed, "value": r.converged, "error_estimate": r.estimate }))
        .collect();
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
        "slow_impact_exponent": crate::exact::slow_impact_exponent(law.params().r()),
    })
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

/// `vibro stats --theory exact`: the five outputs, their error estimates and what the
/// solver did.
fn exact_stats(
    args: &StatsArgs,
    exact: &Exact,
    rates: &[RateAbove],
    impacts: Value,
) -> Result<String, CliError> {
    let mut m = exact.moments();
    let mut estimate = exact.error_estimate();
    // The totals over all impacts, slow ones included: limits in depth.
    (m.impact_rate, estimate[3]) = exact.total_impact_rate();
    (m.mean_impact_speed, estimate[4]) = exact.total_mean_impact_speed();
    check_finite(m.values())?;
    let p = exact.params();
    Ok(match args.format {
        StatsFormat::Json => {
            let mut value = json!({
                "params": exact_params_json(exact, args.law.theory),
                "b_eff": p.b_eff(),
                "c_eff": p.c_eff(),
                "f_eff": p.f_eff(),
                "solver": solver_json(exact, args.tol),
            });
            let mut errors = json!({});
            for (k, name) in Moments::NAMES.iter().enumerate() {
                value[*name] = json!(exact.converged((m.values()[k], estimate[k])));
                errors[*name] = json!(estimate[k]);
            }
            value["error_estimate"] = errors;
            value["impacts"] = impacts;
            json_line(value)
        }
        StatsFormat::Text => {
            let labels = [
                "mean energy E[H]",
                "mean displacement E[x1]",
                "velocity variance E[x2^2]",
                "impact rate (1/time)",
                "mean impact speed",
            ];
            let mut out = format!(
                "exact stationary law (Fokker-Planck, {} levels, finest {} cells, {:.2} s)\n",
                exact.levels().len(),
                exact.levels().last().map_or(0, |l| l.cells),
                exact.seconds()
            );
            for (k, label) in labels.iter().enumerate() {
                let value = (exact.converged((m.values()[k], estimate[k])))
                    .map_or("not converged".to_string(), format_number);
                out.push_str(&format!(
                    "{label:<27} {value}  (est. rel. error {:.1e})\n",
                    estimate[k]
                ));
            }
            out.push_str(&impacts_text(rates));
            out
        }
    })
}

/// The `solver` object of `vibro stats --theory exact`: every level's size and cost.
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

fn json_line(value: Value) -> String {
    let mut text = value.to_string();
    text.push('\n');
    text
}
