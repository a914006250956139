//! `vibro compare`: the Monte Carlo beside a theory (averaged or exact) on the same bins.

use crate::cli::{CompareArgs, SimFormat};
use crate::commands::guards;
use crate::commands::simulate::{describe_run, planned_spec, record_plan, threads, to_json};
use crate::engine::grouped::{l1_floor, run_grouped, Grouped, Pick, GROUPS};
use crate::engine::impact_speeds;
use crate::engine::outputs::Outputs;
use crate::engine::{self, Ensemble, EnsembleSpec, WithError};
use crate::error::CliError;
use crate::io::format_number;
use crate::law::{Law, Needs};
use crate::named::Named;
use serde_json::{json, Value};
use vibro_core::sim::Histogram;
use vibro_core::special::GK15;

/// How a histogram compares with the theory (all zero and empty where not compared).
#[derive(Debug, Clone, PartialEq, Default)]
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
    compare_outputs(run, theory, Outputs::all(false))
}

/// Compares what `outputs` asks for (the densities not asked for are left empty, their
/// bins not integrated; the impact rates likewise).
pub fn compare_outputs(
    run: &Ensemble,
    theory: &Law,
    outputs: Outputs,
) -> Result<Comparison, CliError> {
    let h = &run.histograms;
    let hists = [&h.energy, &h.displacement, &h.velocity];
    let mut pdfs = PDFS.map(|name| (name, Distances::default()));
    for ((name, d), hist) in pdfs.iter_mut().zip(hists) {
        if outputs.wants(name) {
            *d = distances(hist, &theory_bins(theory, name, hist)?);
        }
    }
    let rates_above = if outputs.impact_rate {
        theory.rates_above(&run.spec.impact_speeds)?
    } else {
        Vec::new()
    };
    Ok(Comparison {
        pdfs,
        theory_mean_energy: theory.mean_energy()?,
        theory_impact_rate: if outputs.impact_rate {
            theory.impact_rate()?
        } else {
            None
        },
        theory_rates_above: rates_above.iter().map(|r| r.converged).collect(),
    })
}

/// The densities compared, in the order of [`Comparison::pdfs`].
const PDFS: [&str; 3] = ["energy", "displacement", "velocity"];

/// The theory's probability of each bin of `hist`, a histogram of the density `name`.
fn theory_bins(
    theory: &Law,
    name: &str,
    hist: &Histogram<{ crate::engine::MAX_BINS }>,
) -> Result<Vec<f64>, CliError> {
    match (theory, name) {
        (Law::Averaged(m), "energy") => bin_probabilities(hist, |x| m.pdf_energy(x)),
        (Law::Averaged(m), "displacement") => bin_probabilities(hist, |x| m.pdf_displacement(x)),
        (Law::Averaged(m), _) => bin_probabilities(hist, |x| m.pdf_velocity(x)),
        (Law::Exact(e), "energy") => Ok(exact_bin_probabilities(hist, EXACT_PANELS_ENERGY, |x| {
            e.pdf_energy(x)
        })),
        (Law::Exact(e), "displacement") => {
            Ok(exact_bin_probabilities(hist, EXACT_PANELS_MARGINAL, |x| {
                e.pdf_displacement(x)
            }))
        }
        (Law::Exact(e), _) => Ok(exact_bin_probabilities(hist, EXACT_PANELS_MARGINAL, |x| {
            e.pdf_velocity(x)
        })),
    }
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

/// One density's Monte Carlo L1 floor and each bin's standard error of the density.
type PdfNoise = (Option<f64>, Vec<f64>);
/// Per density (energy, displacement, velocity).
type Noise = [PdfNoise; 3];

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
    if outputs.mean_energy {
        let theory = Some(cmp.theory_mean_energy);
        out.push_str(&row("mean_energy", theory, run.mean_energy(), None));
    }
    if outputs.impact_rate {
        out.push_str(&row(
            "impact_rate",
            cmp.theory_impact_rate,
            run.impact_rate(),
            None,
        ));
    }
    // Empty unless the impact rates were asked for.
    for ((&u, mc), th) in (run.spec.impact_speeds.iter())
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

/// Runs `vibro compare`.
pub fn compare(args: &CompareArgs) -> Result<String, CliError> {
    // The exact law at its default tolerance, its bulk moments converged (the impact
    // rate is compared as the same grids give it, where it is asked for).
    engine::set_progress(args.sim.progress);
    let n_threads = threads(&args.sim)?;
    let (spec, plan) = planned_spec(&args.sim, n_threads)?;
    let outputs = Outputs::of(args.sim.outputs.as_deref(), spec.joint_bins)?;
    let needs = if outputs.impact_rate {
        Needs::Impacts(&spec.impact_speeds)
    } else {
        Needs::Bulk
    };
    let theory = Law::new(&spec.params, args.law.theory, None, needs)?;
    // In slices, merged exactly into the whole run, for each bin's standard error and
    // the L1 distance that noise alone would give.
    let grouped = run_grouped(&spec, GROUPS, n_threads, outputs.observing())?;
    let run = &grouped.run;
    guards::emit(&guards::law_warnings(&theory, outputs.impact_rate));
    guards::emit(&guards::run_warnings(run, outputs.impact_rate));
    let cmp = compare_outputs(run, &theory, outputs)?;
    let noise = pdf_noise(&grouped);
    let report = Report {
        args,
        theory: &theory,
        cmp: &cmp,
        noise: &noise,
        outputs,
    };
    Ok(match args.format {
        SimFormat::Json => {
            let mut value = report.json(run, n_threads);
            record_plan(&mut value, plan.as_ref(), run);
            format!("{value}\n")
        }
        SimFormat::Csv => compare_csv(&cmp, run, &noise, outputs),
        SimFormat::Text => report.text(run),
    })
}

/// What `vibro compare` prints from.
struct Report<'a> {
    args: &'a CompareArgs,
    theory: &'a Law,
    cmp: &'a Comparison,
    noise: &'a Noise,
    outputs: Outputs,
}

impl Report<'_> {
    /// The densities asked for, with their noise.
    fn pdfs(&self) -> impl Iterator<Item = (&(&'static str, Distances), &PdfNoise)> {
        let outputs = self.outputs;
        (self.cmp.pdfs.iter().zip(self.noise)).filter(move |((name, _), _)| outputs.wants(name))
    }

    /// The JSON: the run's (what is asked for), the theory beside it, the differences.
    fn json(&self, run: &Ensemble, n_threads: usize) -> Value {
        let (cmp, theory) = (self.cmp, self.theory);
        let mut value = to_json(run, n_threads);
        self.outputs.retain_json(&mut value);
        value["theory"] = json!({
            "name": self.args.law.theory.name(),
            "loss": match theory { Law::Averaged(m) => json!(m.loss_model().name()), Law::Exact(_) => json!(null) },
        });
        if self.outputs.mean_energy {
            value["theory"]["mean_energy"] = json!(cmp.theory_mean_energy);
            value["mean_energy_diff_in_stderr"] =
                json!(in_errors(run.mean_energy(), cmp.theory_mean_energy));
        }
        if self.outputs.impact_rate {
            self.impacts_json(run, &mut value);
        }
        let mut pdfs = json!({});
        for ((name, d), (floor, se)) in self.pdfs() {
            pdfs[*name] = json!({ "l1": d.l1, "l1_floor": floor, "hellinger": d.hellinger, "theory_density": d.theory_density, "monte_carlo_stderr": se });
        }
        if pdfs.as_object().is_some_and(|p| !p.is_empty()) {
            value["theory"]["pdfs"] = pdfs;
        }
        value["conventions"] = json!(SIGNS);
        value
    }

    /// The impact statistics' part of the JSON.
    fn impacts_json(&self, run: &Ensemble, value: &mut Value) {
        let cmp = self.cmp;
        value["theory"]["impact_rate"] = json!(cmp.theory_impact_rate);
        value["theory"]["impacts_counted"] = json!(self.theory.impacts_counted());
        value["theory"]["rates_above"] = json!(cmp.theory_rates_above);
        value["impact_rate_diff_in_stderr"] = json!(cmp
            .theory_impact_rate
            .and_then(|t| in_errors(run.impact_rate(), t)));
        value["rates_above_diff_in_stderr"] = json!(rate_diffs(run, cmp));
        let density =
            impact_speeds::density_between(&run.spec.impact_speeds, &cmp.theory_rates_above);
        value["speed_density_diff_in_stderr"] = json!(speed_density_diffs(run, &density));
        value["theory"]["speed_density"] = json!(density);
    }

    /// The text table.
    fn text(&self, run: &Ensemble) -> String {
        let (cmp, spec) = (self.cmp, &run.spec);
        let mut out = format!(
            "{} against the {}\n",
            self.theory.describe(self.args.law.theory),
            describe_run(spec)
        );
        out.push_str(&format!(
            "{:<14} {:>14} {:>14} {:>10} {:>10}\n",
            "quantity", "theory", "monte carlo", "stderr", "diff/se"
        ));
        if self.outputs.mean_energy {
            out.push_str(&text_row(
                "mean energy",
                Some(cmp.theory_mean_energy),
                run.mean_energy(),
            ));
        }
        if self.outputs.impact_rate {
            out.push_str(&self.impacts_text(run));
        }
        if self.pdfs().next().is_some() {
            out.push_str(&format!(
                "{:<14} {:>14} {:>14} {:>14}\n",
                "pdf", "L1", "MC L1 floor", "Hellinger"
            ));
        }
        for ((name, d), (floor, _)) in self.pdfs() {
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
    fn impacts_text(&self, run: &Ensemble) -> String {
        let (cmp, spec) = (self.cmp, &run.spec);
        let mut out = text_row("impact rate", cmp.theory_impact_rate, run.impact_rate());
        for ((&u, mc), th) in (spec.impact_speeds.iter())
            .zip(run.rates_above())
            .zip(&cmp.theory_rates_above)
        {
            out.push_str(&text_row(&rate_label(u, spec), *th, mc));
        }
        out.push_str(&format!(
            "(> u: impacts per unit time faster than u; * where u < {} f_e sqrt(dt), too slow for this dt to resolve. The total impact rate: {})\n",
            impact_speeds::RESOLVED_MULTIPLE,
            self.theory.impacts_counted()
        ));
        out
    }
}
