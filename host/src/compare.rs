//! `vibro compare`: the Monte Carlo beside a theory (averaged or exact) on the same bins.

use crate::cli::{CompareArgs, SimFormat};
use crate::ensemble::{self, Ensemble, EnsembleSpec, WithError};
use crate::error::CliError;
use crate::grouped::{l1_floor, run_grouped, Grouped, Pick, GROUPS};
use crate::guards;
use crate::impact_speeds;
use crate::law::{Law, Needs};
use crate::output::format_number;
use crate::simulate::{describe_run, planned_spec, record_plan, threads, to_json};
use serde_json::json;
use vibro_core::sim::Histogram;
use vibro_core::special::GK15;

/// How a histogram compares with the theory.
#[derive(Debug, Clone, PartialEq)]
pub struct Distances {
    /// `sum |P_mc - P_theory|` over the bins and the mass outside them (0 to 2).
    pub l1: f64,
    /// Hellinger distance `sqrt(1 - sum sqrt(P_mc P_theory))` (0 to 1).
    pub hellinger: f64,
    /// The theory's bin averages of the density.
    pub theory_density: Vec<f64>,
}

/// Each bin's share of all the samples of `hist` (out-of-range ones included), so that
/// one Monte Carlo histogram can serve as the reference of another in [`distances`].
pub fn bin_shares<const N: usize>(hist: &Histogram<N>) -> Vec<f64> {
    let total = hist.total().max(1) as f64;
    hist.counts().map(|c| c as f64 / total).collect()
}

/// The theory's probability of each bin of `hist` (one G7K15 panel per bin, whose
/// error estimate is checked) and of the rest of the line.
pub fn bin_probabilities<const N: usize>(
    hist: &Histogram<N>,
    pdf: impl Fn(f64) -> Result<f64, vibro_core::Error>,
) -> Result<Vec<f64>, CliError> {
    let mut out = Vec::with_capacity(hist.bins());
    for i in 0..hist.bins() {
        let (lo, hi) = (hist.edge(i), hist.edge(i + 1));
        let mut f = |x: f64| pdf(x);
        let est = GK15.panel(&mut f, lo, hi)?;
        if est.abs_error > 1e-8 * est.value.abs().max(1e-12) {
            // A bin too wide for one panel: split it.
            let est = vibro_core::special::integrate(
                &GK15,
                &mut f,
                lo,
                hi,
                vibro_core::special::Tolerance {
                    abs: 1e-14,
                    rel: 1e-9,
                },
                "a bin of the theory",
            )?;
            out.push(est.value);
        } else {
            out.push(est.value);
        }
    }
    Ok(out)
}

/// L1 and Hellinger distances between a histogram and the theory's bin probabilities
/// (`total_theory`: the theory's mass on the histogram's whole line, 1 for a density,
/// 0.5 for the half line of a symmetric velocity density is not needed: pass 1).
pub fn distances<const N: usize>(hist: &Histogram<N>, theory: &[f64]) -> Distances {
    let total = hist.total().max(1) as f64;
    let (below, above) = hist.outside();
    let mc_out = (below + above) as f64 / total;
    let th_in: f64 = theory.iter().sum();
    let th_out = (1.0 - th_in).max(0.0);
    let mut l1 = (mc_out - th_out).abs();
    let mut affinity = (mc_out * th_out).sqrt();
    for (count, &p) in hist.counts().zip(theory) {
        let q = count as f64 / total;
        l1 += (q - p).abs();
        affinity += (q * p.max(0.0)).sqrt();
    }
    let width = hist.edge(1) - hist.edge(0);
    Distances {
        l1,
        hellinger: (1.0 - affinity).max(0.0).sqrt(),
        theory_density: theory.iter().map(|p| p / width).collect(),
    }
}

/// The comparison of one run with the theory.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Energy, displacement, velocity, in that order.
    pub pdfs: [(&'static str, Distances); 3],
    /// Theory's mean energy.
    pub theory_mean_energy: f64,
    /// Theory's impact rate (`None`: the exact limit missed the tolerance).
    pub theory_impact_rate: Option<f64>,
    /// Theory's rates of impacts faster than each speed of the run's ladder; an exact
    /// rate whose estimate misses the solver's tolerance is `None`.
    pub theory_rates_above: Vec<Option<f64>>,
}

/// Sub-panels per bin for the exact law's marginals in `x` and `v`: piecewise smooth
/// (the cell model jumps at cell faces), so a fixed composite rule, not an adaptive
/// error estimate. `p(H)`, an integral over an orbit that crosses many cells, is smooth
/// enough for one panel per bin (and each of its points costs an orbit integral).
pub(crate) const EXACT_PANELS_MARGINAL: usize = 8;
pub(crate) const EXACT_PANELS_ENERGY: usize = 1;

/// The exact law's probability of each bin of `hist`, by a composite G7K15 rule of
/// `panels` panels per bin.
pub(crate) fn exact_bin_probabilities<const N: usize>(
    hist: &Histogram<N>,
    panels: usize,
    pdf: impl Fn(f64) -> f64,
) -> Vec<f64> {
    (0..hist.bins())
        .map(|i| {
            let (lo, hi) = (hist.edge(i), hist.edge(i + 1));
            let width = (hi - lo) / panels as f64;
            (0..panels)
                .map(|k| {
                    let a = lo + k as f64 * width;
                    GK15.panel(&mut |x| Ok(pdf(x)), a, a + width)
                        .map_or(0.0, |e| e.value)
                })
                .sum()
        })
        .collect()
}

/// Compares a finished run with the theory on its bins.
pub fn compare_run(run: &Ensemble, theory: &Law) -> Result<Comparison, CliError> {
    let h = &run.histograms;
    let (energy, disp, vel) = match theory {
        Law::Averaged(m) => (
            bin_probabilities(&h.energy, |x| m.pdf_energy(x))?,
            bin_probabilities(&h.displacement, |x| m.pdf_displacement(x))?,
            bin_probabilities(&h.velocity, |x| m.pdf_velocity(x))?,
        ),
        Law::Exact(e) => (
            exact_bin_probabilities(&h.energy, EXACT_PANELS_ENERGY, |x| e.pdf_energy(x)),
            exact_bin_probabilities(&h.displacement, EXACT_PANELS_MARGINAL, |x| {
                e.pdf_displacement(x)
            }),
            exact_bin_probabilities(&h.velocity, EXACT_PANELS_MARGINAL, |x| e.pdf_velocity(x)),
        ),
    };
    Ok(Comparison {
        pdfs: [
            ("energy", distances(&h.energy, &energy)),
            ("displacement", distances(&h.displacement, &disp)),
            ("velocity", distances(&h.velocity, &vel)),
        ],
        theory_mean_energy: theory.mean_energy()?,
        theory_impact_rate: theory.impact_rate()?,
        theory_rates_above: theory
            .rates_above(&run.spec.impact_speeds)?
            .iter()
            .map(|r| r.converged)
            .collect(),
    })
}

/// The label of the rate above `speed` in the text and CSV outputs, starred where the
/// run's step does not resolve it ([`impact_speeds::is_resolved`]).
fn rate_label(speed: f64, spec: &EnsembleSpec) -> String {
    let star = impact_speeds::unresolved_mark(speed, &spec.params, spec.dt);
    format!("> {}{star}", format_number(speed))
}

/// The sign conventions of every output of `vibro compare`.
const SIGNS: &str = "diff/se = (Monte Carlo - theory) / stderr: positive when the Monte Carlo is higher; L1 = sum over bins of |P_mc - P_theory| (0 to 2), Hellinger = sqrt(1 - sum sqrt(P_mc P_theory)) (0 to 1)";

fn in_errors(mc: WithError, theory: f64) -> Option<f64> {
    mc.stderr
        .filter(|se| *se > 0.0)
        .map(|se| (mc.value - theory) / se)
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

/// `(Monte Carlo - theory) / stderr` of each rate above a speed (`None` without a
/// theory value or a standard error).
fn rate_diffs(run: &Ensemble, cmp: &Comparison) -> Vec<Option<f64>> {
    (run.rates_above().into_iter())
        .zip(&cmp.theory_rates_above)
        .map(|(mc, th)| th.and_then(|t| in_errors(mc, t)))
        .collect()
}

/// `(Monte Carlo - theory) / stderr` of each bin of the impact-speed density.
fn speed_density_diffs(run: &Ensemble, theory: &[Option<f64>]) -> Vec<Option<f64>> {
    (run.speed_density().iter())
        .zip(theory)
        .map(|(bin, th)| th.and_then(|t| in_errors(bin.density, t)))
        .collect()
}

/// Per density (energy, displacement, velocity): the Monte Carlo's L1 floor and each
/// bin's standard error of the density.
type Noise = [(Option<f64>, Vec<f64>); 3];

fn pdf_noise(grouped: &Grouped) -> Noise {
    let of = |pick: Pick| {
        let stderr = grouped.bin_stderr(pick);
        (l1_floor(pick(&grouped.run), &stderr), stderr)
    };
    [
        of(|e| &e.histograms.energy),
        of(|e| &e.histograms.displacement),
        of(|e| &e.histograms.velocity),
    ]
}

/// `vibro compare --format csv`: the scalars, each density's distances, and one row per
/// bin (theory and Monte Carlo densities, the latter's standard error, the difference in
/// standard errors, the bin's edges).
fn compare_csv(cmp: &Comparison, run: &Ensemble, noise: &Noise) -> String {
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
    out.push_str(&row(
        "mean_energy",
        Some(cmp.theory_mean_energy),
        run.mean_energy(),
        None,
    ));
    out.push_str(&row(
        "impact_rate",
        cmp.theory_impact_rate,
        run.impact_rate(),
        None,
    ));
    for ((&u, mc), th) in (run.spec.impact_speeds.iter())
        .zip(run.rates_above())
        .zip(&cmp.theory_rates_above)
    {
        out.push_str(&row("impact_rate_above", *th, mc, Some(u)));
    }
    let h = &run.histograms;
    let hists = [&h.energy, &h.displacement, &h.velocity];
    for (((name, d), (floor, se)), hist) in cmp.pdfs.iter().zip(noise).zip(hists) {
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

/// Runs `vibro compare`.
pub fn compare(args: &CompareArgs) -> Result<String, CliError> {
    // The exact law at its default tolerance, its bulk moments converged (the impact
    // rate is compared as the same grids give it).
    ensemble::set_progress(args.sim.progress);
    let n_threads = threads(&args.sim);
    let (spec, plan) = planned_spec(&args.sim, n_threads)?;
    let needs = Needs::Impacts(&spec.impact_speeds);
    let theory = Law::new(&args.sim.model, args.law.theory, None, needs)?;
    // In slices, merged exactly into the whole run, for each bin's standard error and
    // the L1 distance that noise alone would give.
    let grouped = run_grouped(&spec, GROUPS, n_threads, ensemble::Observing::Everything)?;
    let run = &grouped.run;
    guards::emit(&guards::law_warnings(&theory, true));
    guards::emit(&guards::run_warnings(run));
    let cmp = compare_run(run, &theory)?;
    let noise = pdf_noise(&grouped);
    let (me, rate) = (run.mean_energy(), run.impact_rate());
    Ok(match args.format {
        SimFormat::Json => {
            let mut value = to_json(run, n_threads);
            record_plan(&mut value, plan.as_ref(), run);
            let mut pdfs = json!({});
            for ((name, d), (floor, se)) in cmp.pdfs.iter().zip(&noise) {
                pdfs[*name] = json!({ "l1": d.l1, "l1_floor": floor, "hellinger": d.hellinger, "theory_density": d.theory_density, "monte_carlo_stderr": se });
            }
            value["theory"] = json!({
                "name": args.law.theory.name(),
                "loss": match &theory { Law::Averaged(m) => json!(m.loss_model().name()), Law::Exact(_) => json!(null) },
                "mean_energy": cmp.theory_mean_energy,
                "impact_rate": cmp.theory_impact_rate,
                "impacts_counted": theory.impacts_counted(),
                "rates_above": cmp.theory_rates_above,
                "pdfs": pdfs,
            });
            value["mean_energy_diff_in_stderr"] = json!(in_errors(me, cmp.theory_mean_energy));
            value["impact_rate_diff_in_stderr"] =
                json!(cmp.theory_impact_rate.and_then(|t| in_errors(rate, t)));
            value["rates_above_diff_in_stderr"] = json!(rate_diffs(run, &cmp));
            let density =
                impact_speeds::density_between(&run.spec.impact_speeds, &cmp.theory_rates_above);
            value["speed_density_diff_in_stderr"] = json!(speed_density_diffs(run, &density));
            value["theory"]["speed_density"] = json!(density);
            value["conventions"] = json!(SIGNS);
            format!("{value}\n")
        }
        SimFormat::Csv => compare_csv(&cmp, run, &noise),
        SimFormat::Text => {
            let mut out = format!(
                "{} against the {}\n",
                theory.describe(args.law.theory),
                describe_run(&spec)
            );
            out.push_str(&format!(
                "{:<14} {:>14} {:>14} {:>10} {:>10}\n",
                "quantity", "theory", "monte carlo", "stderr", "diff/se"
            ));
            out.push_str(&text_row("mean energy", Some(cmp.theory_mean_energy), me));
            out.push_str(&text_row("impact rate", cmp.theory_impact_rate, rate));
            for ((&u, mc), th) in (spec.impact_speeds.iter())
                .zip(run.rates_above())
                .zip(&cmp.theory_rates_above)
            {
                out.push_str(&text_row(&rate_label(u, &spec), *th, mc));
            }
            out.push_str(&format!(
                "(> u: impacts per unit time faster than u; * where u < {} f_e sqrt(dt), too slow for this dt to resolve. The total impact rate: {})\n",
                impact_speeds::RESOLVED_MULTIPLE,
                theory.impacts_counted()
            ));
            out.push_str(&format!(
                "{:<14} {:>14} {:>14} {:>14}\n",
                "pdf", "L1", "MC L1 floor", "Hellinger"
            ));
            for ((name, d), (floor, _)) in cmp.pdfs.iter().zip(&noise) {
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
    })
}
