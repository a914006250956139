//! The Monte Carlo beside a stationary law (averaged or exact) on the same bins: the
//! distances of the densities, each statistic's difference in standard errors, and the
//! JSON record that `vibro compare` prints and the Python package returns.

use crate::engine::grouped::{l1_floor, Grouped, Pick};
use crate::engine::impact_speeds;
use crate::engine::outputs::{Output, Outputs};
use crate::engine::{Ensemble, WithError};
use crate::error::Error;
use crate::law::{Law, Needs, Theory};
use crate::named::Named;
use crate::simulation::{self, SimulateRequest, Simulation};
use crate::warnings;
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
) -> Result<Vec<f64>, crate::Error> {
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

/// L1 and Hellinger distances between a histogram and the theory's bin probabilities,
/// the mass outside the bins (the theory's: the rest of one) included.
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
pub const EXACT_PANELS_MARGINAL: usize = 8;
pub const EXACT_PANELS_ENERGY: usize = 1;

/// The exact law's probability of each bin of `hist`, by a composite G7K15 rule of
/// `panels` panels per bin.
pub fn exact_bin_probabilities<const N: usize>(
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
pub fn compare_run(run: &Ensemble, theory: &Law) -> Result<Comparison, crate::Error> {
    compare_outputs(run, theory, Outputs::all(false))
}

/// Compares what `outputs` asks for (the densities not asked for are left empty, their
/// bins not integrated; the impact rates likewise).
pub fn compare_outputs(
    run: &Ensemble,
    theory: &Law,
    outputs: Outputs,
) -> Result<Comparison, crate::Error> {
    let h = &run.histograms;
    let hists = [&h.energy, &h.displacement, &h.velocity];
    let mut pdfs = PDFS.map(|name| (name, Distances::default()));
    for ((name, d), hist) in pdfs.iter_mut().zip(hists) {
        if outputs.wants(name) {
            *d = distances(hist, &theory_bins(theory, name, hist)?);
        }
    }
    let rates_above = if outputs.has(Output::ImpactRate) {
        theory.rates_above(&run.spec.impact_speeds)?
    } else {
        Vec::new()
    };
    Ok(Comparison {
        pdfs,
        theory_mean_energy: theory.mean_energy()?,
        theory_impact_rate: if outputs.has(Output::ImpactRate) {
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
) -> Result<Vec<f64>, crate::Error> {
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

/// A comparison to make: the Monte Carlo run, the law beside it, and the exact
/// solver's tolerance (exact only).
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRequest {
    /// The run (always in slices: the per-bin errors and the noise floor need them).
    pub simulation: SimulateRequest,
    /// The law.
    pub theory: Theory,
    /// The exact solver's tolerance (`None`: its default).
    pub exact_tol: Option<f64>,
}

/// A finished comparison: the run, the law, and how they compare.
pub struct Compared {
    /// The run and its slices.
    pub simulation: Simulation,
    /// The law, and its name as requested.
    pub law: Law,
    /// The name the law was requested by.
    pub theory: Theory,
    /// The distances and the law's statistics on the run's bins.
    pub comparison: Comparison,
    /// Each density's noise floor and per-bin standard errors.
    pub noise: Noise,
}

/// Runs the Monte Carlo of `request` and puts the law beside it, emitting the warnings
/// of both.
///
/// # Errors
/// As [`simulation::simulate`] and [`Law::new`], or a failed quadrature of a bin.
pub fn compare(request: &CompareRequest) -> Result<Compared, Error> {
    let outputs = request.simulation.outputs;
    let simulation = simulation::simulate(&SimulateRequest {
        in_slices: true,
        ..request.simulation.clone()
    })?;
    let run = simulation.run();
    // The exact law at its tolerance, its bulk moments converged (the impact rate is
    // compared as the same grids give it, where it is asked for).
    let needs = if outputs.has(Output::ImpactRate) {
        Needs::Impacts(&run.spec.impact_speeds)
    } else {
        Needs::Bulk
    };
    let exact_tol = match request.theory {
        Theory::Exact => request.exact_tol.or(Some(crate::exact::JUDGE_TOL)),
        _ => request.exact_tol,
    };
    let law = Law::new(&run.spec.params, request.theory, exact_tol, needs)?;
    warnings::emit(&warnings::law_warnings(
        &law,
        outputs.has(Output::ImpactRate),
    ));
    let comparison = compare_outputs(run, &law, outputs)?;
    let noise = pdf_noise(&simulation.grouped);
    Ok(Compared {
        simulation,
        law,
        theory: request.theory,
        comparison,
        noise,
    })
}

/// The sign conventions of every output of `vibro compare`.
pub const SIGNS: &str = "diff/se = (Monte Carlo - theory) / stderr: positive when the Monte Carlo is higher; L1 = sum over bins of |P_mc - P_theory| (0 to 2), Hellinger = sqrt(1 - sum sqrt(P_mc P_theory)) (0 to 1)";

pub fn in_errors(mc: WithError, theory: f64) -> Option<f64> {
    mc.stderr
        .filter(|se| *se > 0.0)
        .map(|se| (mc.value - theory) / se)
}

/// `(Monte Carlo - theory) / stderr` of each rate above a speed (`None` without a
/// theory value or a standard error).
pub fn rate_diffs(run: &Ensemble, cmp: &Comparison) -> Vec<Option<f64>> {
    (run.rates_above().into_iter())
        .zip(&cmp.theory_rates_above)
        .map(|(mc, th)| th.and_then(|t| in_errors(mc, t)))
        .collect()
}

/// `(Monte Carlo - theory) / stderr` of each bin of the impact-speed density.
pub fn speed_density_diffs(run: &Ensemble, theory: &[Option<f64>]) -> Vec<Option<f64>> {
    (run.speed_density().iter())
        .zip(theory)
        .map(|(bin, th)| th.and_then(|t| in_errors(bin.density, t)))
        .collect()
}

/// One density's Monte Carlo L1 floor and each bin's standard error of the density.
pub type PdfNoise = (Option<f64>, Vec<f64>);
/// Per density (energy, displacement, velocity).
pub type Noise = [PdfNoise; 3];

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

impl Compared {
    /// The densities asked for, with their noise.
    pub fn pdfs(&self) -> impl Iterator<Item = (&(&'static str, Distances), &PdfNoise)> {
        let outputs = self.simulation.outputs;
        (self.comparison.pdfs.iter().zip(&self.noise))
            .filter(move |((name, _), _)| outputs.wants(name))
    }

    /// The JSON record: the run's (what is asked for), the law beside it, the
    /// differences, the plan of a tolerance.
    pub fn json(&self) -> Value {
        let (cmp, run, outputs) = (
            &self.comparison,
            self.simulation.run(),
            self.simulation.outputs,
        );
        let mut value = simulation::run_json(run, self.simulation.threads);
        outputs.retain_json(&mut value);
        value["theory"] = json!({
            "name": self.theory.name(),
            "loss": match &self.law { Law::Averaged(m) => json!(m.loss_model().name()), Law::Exact(_) => json!(null) },
        });
        if outputs.has(Output::MeanEnergy) {
            value["theory"]["mean_energy"] = json!(cmp.theory_mean_energy);
            value["mean_energy_diff_in_stderr"] =
                json!(in_errors(run.mean_energy(), cmp.theory_mean_energy));
        }
        if outputs.has(Output::ImpactRate) {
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
        simulation::record_plan(&mut value, self.simulation.plan.as_ref(), run);
        value
    }

    /// The impact statistics' part of the JSON.
    fn impacts_json(&self, run: &Ensemble, value: &mut Value) {
        let cmp = &self.comparison;
        value["theory"]["impact_rate"] = json!(cmp.theory_impact_rate);
        value["theory"]["impacts_counted"] = json!(self.law.impacts_counted());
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
}
