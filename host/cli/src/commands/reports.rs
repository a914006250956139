//! `vibro figure`, `plot`, `bench` and `validity`: their flags as the reports' typed
//! requests.

use crate::args::{BenchArgs, FigureArgs, PlotArgs, ValidityArgs};
use crate::error::CliError;
use vibro_reports::bench::{BenchRequest, BenchSize};
use vibro_reports::figure::FigureRequest;
use vibro_reports::plot::PlotRequest;
use vibro_reports::validity::{ValidityRequest, EPS_GRID, R_GRID};
use vibro_reports::Budget;

/// The budget of `--quick` and `--tol` (which clap keeps apart).
fn budget(quick: bool, tol: Option<f64>) -> Budget {
    match tol {
        Some(t) => Budget::Tol(t),
        None if quick => Budget::Quick,
        None => Budget::Full,
    }
}

/// Runs `vibro figure`.
pub fn figure(args: &FigureArgs) -> Result<String, CliError> {
    Ok(vibro_reports::figure::figure(&FigureRequest {
        name: args.name,
        out_dir: args.out_dir.clone(),
        budget: budget(args.quick, args.tol),
    })?)
}

/// Runs `vibro plot`: every value of the varied parameter gives a model, each checked
/// before any Monte Carlo starts.
pub fn plot(args: &PlotArgs) -> Result<String, CliError> {
    let settings = (args.values.0.iter())
        .map(|&v| Ok((v, args.vary.set(&args.model, v).params()?)))
        .collect::<Result<Vec<_>, CliError>>()?;
    Ok(vibro_reports::plot::plot(&PlotRequest {
        vary: args.vary.param(),
        settings,
        theory: args.law.averaged_by_default(&args.model.params()?),
        out_dir: args.out_dir.clone(),
        budget: budget(args.quick, args.tol),
    })?)
}

/// Runs `vibro bench`.
pub fn bench(args: &BenchArgs) -> Result<String, CliError> {
    Ok(vibro_reports::bench::bench(&BenchRequest {
        out_dir: args.out_dir.clone(),
        size: match (args.quick, args.smoke) {
            (_, true) => BenchSize::Smoke,
            (true, false) => BenchSize::Quick,
            (false, false) => BenchSize::Full,
        },
    })?)
}

/// Runs `vibro validity`.
pub fn validity(args: &ValidityArgs) -> Result<String, CliError> {
    Ok(vibro_reports::validity::validity(&ValidityRequest {
        r_values: args
            .r_values
            .as_ref()
            .map_or(R_GRID.to_vec(), |v| v.0.clone()),
        eps_values: (args.eps_values.as_ref()).map_or(EPS_GRID.to_vec(), |v| v.0.clone()),
        out_dir: args.out_dir.clone(),
        budget: budget(args.quick, args.tol),
        threads: args.threads,
    })?)
}
