//! An averaged theory judged against the exact law of the same model: the exact solver
//! at a loose tolerance (a few tenths of a second) gives each statistic and density of
//! the averaged theory its error for this model, instead of a figure from another one.
//! The averaged law is a function of the energy alone and the true one is not, so its
//! mean displacement, impact rates and densities can be far off where its mean energy
//! is close (docs/fidelity.md).

use crate::error::Error;
use crate::exact::Exact;
use crate::io::format_number;
use crate::law::{evaluate_with_errors, Law, PdfKind, PointDensity, RateAbove, Theory};
use crate::named::Named;
use crate::stats::{exact_outputs, Judged};
use crate::warnings;
use vibro_core::{Averaged, Params, Statistics};

/// The tolerance of the judging solve: a hundredth, well below the errors worth a
/// warning.
pub const CHECK_TOL: f64 = 1e-2;

/// An error against the exact law worth a warning (relative).
pub const FAR: f64 = 0.01;

/// The exact law of `params` at [`CHECK_TOL`] for the bulk moments, or `None` where the
/// solver refuses the model or does not converge (nothing then judges the theory).
pub fn judge(params: &Params) -> Option<Exact> {
    Exact::solve_bulk(params, CHECK_TOL).ok()
}

/// The relative error of each statistic of `theory` against `exact`: `None` where the
/// theory has no value or the exact one has not converged to [`CHECK_TOL`].
pub fn statistic_errors(theory: &Averaged, exact: &Exact) -> Statistics<Option<f64>> {
    let (values, estimates) = exact_outputs(exact);
    Statistics::from_fn(|q| {
        let averaged = theory.statistic(q).ok().flatten()?;
        (estimates[q] <= CHECK_TOL).then(|| relative_error(averaged, values[q]))?
    })
}

/// The relative error of each rate above a speed against `exact`, as for
/// [`statistic_errors`].
pub fn rate_errors(rates: &[RateAbove], exact: &Exact) -> Vec<Option<f64>> {
    let speeds: Vec<f64> = rates.iter().map(|r| r.speed).collect();
    (rates.iter().zip(exact.rates_above(&speeds)))
        .map(|(r, (value, e))| (e <= CHECK_TOL).then(|| relative_error(r.value, value))?)
        .collect()
}

/// `value / exact - 1`, or `None` where the exact value is not a positive finite number
/// (a rate above a speed beyond the grid is zero on every level: no relative error).
fn relative_error(value: f64, exact: f64) -> Option<f64> {
    (exact > 0.0 && exact.is_finite()).then(|| value / exact - 1.0)
}

/// The warning for the statistics and rates whose error exceeds [`FAR`], naming each
/// with its error (none where all are within it).
pub fn far_warning(
    theory: &str,
    statistics: &Statistics<Option<f64>>,
    rates: &[(f64, Option<f64>)],
) -> Option<String> {
    let named = statistics.iter().map(|(q, e)| (q.label().to_string(), *e));
    let above = (rates.iter()).map(|(u, e)| (format!("rate above {}", format_number(*u)), *e));
    let far: Vec<String> = (named.chain(above))
        .filter_map(|(name, e)| e.filter(|e| e.abs() > FAR).map(|e| (name, e)))
        .map(|(name, e)| format!("{} {:+.1} %", name.trim(), 100.0 * e))
        .collect();
    (!far.is_empty()).then(|| {
        format!(
            "the averaged theory '{theory}' is off the exact law of this model by more than {:.0} % in: {} (the exact law at tol {CHECK_TOL:e} as the judge; without `theory` vibro gives the exact law)",
            100.0 * FAR,
            far.join(", ")
        )
    })
}

/// The absolute difference of an averaged density from the judge at each point
/// (`[x1, x2]` pairs for the joint density); `None` where the exact density is singular
/// (its value there is the grid's).
fn density_errors(
    exact: &Exact,
    kind: PdfKind,
    points: &[f64],
    values: &[f64],
) -> Vec<Option<f64>> {
    (points.chunks_exact(kind.point_width()).zip(values))
        .map(|(point, &value)| {
            let judged = (value - exact.pdf_at(kind, point)).abs();
            (!exact.is_singular(kind, point)).then_some(judged)
        })
        .collect()
}

/// The judge of `law` where it is an averaged theory: [`judge`] of its model (`None` for
/// the exact law, and where no exact law can judge).
pub fn judge_of(law: &Law) -> Option<Exact> {
    match law {
        Law::Averaged(model) => judge(model.params()),
        Law::Exact(_) => None,
    }
}

/// The warning where no exact law judges the averaged theory `theory`: the error of
/// `what` is unknown.
fn unjudged(theory: Theory, what: &str) {
    warnings::emit(&[format!(
        "no exact law judges the averaged theory '{}' here (the exact solver refuses the model or does not converge): the error of its {what} is unknown",
        theory.name()
    )]);
}

/// The densities `vibro pdf` prints (and the Python package returns) at `points`, with
/// their warnings: each point's error estimate and singular mark for the exact law; for
/// an averaged theory each point's absolute difference from `judge` (its
/// [`judge_of`], which a caller may keep for many calls; `None` at singular points), and
/// a warning where the largest exceeds [`FAR`] of the largest density at the points, or
/// where there is no judge.
///
/// # Errors
/// As [`evaluate_with_errors`].
pub fn densities(
    law: &Law,
    theory: Theory,
    kind: PdfKind,
    points: &[f64],
    judge: Option<&Exact>,
) -> Result<Vec<PointDensity>, Error> {
    let mut densities = evaluate_with_errors(law, kind, points)?;
    warn_singular(&densities);
    if let Law::Averaged(_) = law {
        match judge {
            Some(exact) => judge_density(exact, theory, kind, points, &mut densities),
            None => unjudged(theory, "density"),
        }
    }
    Ok(densities)
}

/// Sets each point's error to its difference from `exact`, and warns where the largest
/// exceeds [`FAR`] of the largest density at the points.
fn judge_density(
    exact: &Exact,
    theory: Theory,
    kind: PdfKind,
    points: &[f64],
    densities: &mut [PointDensity],
) {
    let values: Vec<f64> = densities.iter().map(|d| d.value).collect();
    let errors = density_errors(exact, kind, points, &values);
    for (d, e) in densities.iter_mut().zip(&errors) {
        d.error = *e;
    }
    let largest = values.iter().copied().fold(0.0, f64::max);
    let worst = errors.iter().flatten().copied().fold(0.0, f64::max);
    if worst > FAR * largest && largest > 0.0 {
        warnings::emit(&[format!(
            "the averaged theory '{}' density is off the exact law of this model by up to {:.1} % of its largest value at these points (the exact law at tol {CHECK_TOL:e} as the judge; without `theory` vibro gives the exact law)",
            theory.name(),
            100.0 * worst / largest,
        )]);
    }
}

/// An averaged theory's statistics and rates judged by the exact law of its model, with
/// the warning where any is beyond [`FAR`] (or none judges it); `None` for the exact law.
pub fn judged_stats(law: &Law, rates: &[RateAbove], theory: Theory) -> Option<Judged> {
    let Law::Averaged(model) = law else {
        return None;
    };
    let Some(exact) = judge(model.params()) else {
        unjudged(theory, "statistics");
        return None;
    };
    let judged = Judged {
        statistics: statistic_errors(model, &exact),
        rates: rate_errors(rates, &exact),
    };
    let by_speed: Vec<(f64, Option<f64>)> = (rates.iter().map(|r| r.speed))
        .zip(judged.rates.iter().copied())
        .collect();
    if let Some(w) = far_warning(theory.name(), &judged.statistics, &by_speed) {
        warnings::emit(&[w]);
    }
    Some(judged)
}

/// Warns where densities of the exact law are given at points where they are singular.
fn warn_singular(densities: &[PointDensity]) {
    let singular = densities.iter().filter(|d| d.singular).count();
    if singular > 0 {
        warnings::emit(&[format!(
            "{singular} point(s) lie in the corner cell at the stop, where below r = 1 the density is singular: their values are the grid's and grow as it is refined (marked singular)"
        )]);
    }
}
