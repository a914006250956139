//! `vibro plot`: the paper's kind of figure for any model. One parameter takes a list of
//! values; for each, a Monte Carlo (markers with error bars from path slices), the chosen
//! averaged theory (lines) and the exact law (dashes), in three panels: `p(H)`, `p_X1`,
//! `p_X2`. Writes `energy`, `displacement`, `velocity` (`.svg`, `.json`) and `summary.md`.

use crate::cli::{parse_numbers, PlotArgs};
use crate::commands::figure::{
    curve, run_setting, summary_md, write_panel, McBudget, Panel, Quantity, Setting,
};
use crate::engine::threads_default;
use crate::error::CliError;
use crate::io::{prepare_out_dir, provenance, register_font, write_atomic};
use crate::named::Named;

/// One colour per curve.
const MAX_CURVES: usize = 6;

/// Runs `vibro plot`.
pub fn plot(args: &PlotArgs) -> Result<String, CliError> {
    let Some(loss) = args.law.theory.loss_model() else {
        return Err(CliError::usage(
            "--theory exact: vibro plot draws the exact law as dashes beside every theory; choose an averaged theory for the lines",
        ));
    };
    let values = parse_numbers("--values", &args.values)?;
    if values.len() > MAX_CURVES {
        return Err(CliError::usage(format!(
            "--values: {} values, at most {MAX_CURVES} (one colour each)",
            values.len()
        )));
    }
    // Every model is checked before any Monte Carlo starts.
    let name = args.vary.name();
    let params = values
        .iter()
        .map(|&v| args.vary.set(&args.model, v).params())
        .collect::<Result<Vec<_>, _>>()?;
    register_font()?;
    prepare_out_dir(&args.out)?;
    let threads = threads_default();
    let budget = McBudget::of(args.quick, args.tol);
    let settings = params
        .into_iter()
        .zip(&values)
        .map(|(p, v)| run_setting(p, format!("{name} = {v}"), loss, budget, false, threads))
        .collect::<Result<Vec<Setting>, _>>()?;
    let points = if args.quick { 80 } else { 200 };
    let (mut rows, mut report) = (Vec::new(), String::new());
    for (file, quantity, log_y, what) in [
        ("energy", Quantity::Energy, true, "energy PDF p(H)"),
        (
            "displacement",
            Quantity::Displacement,
            false,
            "displacement PDF",
        ),
        ("velocity", Quantity::Velocity, false, "velocity PDF"),
    ] {
        let curves = settings
            .iter()
            .map(|s| curve(s, quantity, points))
            .collect::<Result<Vec<_>, _>>()?;
        let panel = Panel {
            name: file.to_string(),
            title: format!(
                "{what}, several {name} (theory '{}')",
                args.law.theory.name()
            ),
            quantity,
            log_y,
        };
        write_panel(&args.out, &panel, &curves, &mut rows, &mut report)?;
    }
    let summary = args.out.join("summary.md");
    write_atomic(
        &summary,
        &summary_md(&rows, provenance().trim_end_matches('.')),
    )?;
    report.push_str(&format!("wrote {}\n", summary.display()));
    Ok(report)
}
