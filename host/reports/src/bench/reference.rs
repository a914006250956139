//! `vibro bench`, the references: at each `r`, the exact stationary law of the bench's
//! model (`--theory exact`), which every bias and distance of the bench is measured
//! against, and its bin probabilities on the bench's histograms (at `r = 1` the Gibbs
//! law in closed form, which the exact solver is checked against).

use super::{params, spec};
use vibro::compare::bin_probabilities;
use vibro::engine::{Histograms, SchemeKind, MAX_BINS};
use vibro::exact::{Exact, Target};
use vibro::Error;
use vibro_core::sim::Histogram;
use vibro_core::{Averaged, LossModel, Params};

/// The exact law at one `r`, with what the bench reads of it.
pub struct Reference {
    pub r: f64,
    pub params: Params,
    /// The exact `E[H]` and total impact rate, and their estimated relative errors.
    pub mean_energy: f64,
    pub impact_rate: f64,
    pub errors: [f64; 2],
    /// Cells of the reference's finest grid.
    pub cells: usize,
    /// The bench's displacement bins (empty) and their exact probabilities.
    pub bins: Histogram<MAX_BINS>,
    pub displacement: Vec<f64>,
    /// The energy bins' probabilities, where the law is known in closed form (r = 1,
    /// where the displacement bins' are the closed form's too).
    pub energy: Option<Vec<f64>>,
}

/// The exact law of `params` to `tol` in `E[H]`, with the impact totals.
pub fn solve(params: &Params, tol: f64) -> Result<Exact, Error> {
    let target = Target {
        tol,
        required: vec![vibro_core::Statistic::MeanEnergy],
        impact_totals: true,
        ..Target::default()
    };
    Ok(Exact::solve(params, &target)?)
}

/// Cells of `exact`'s finest grid.
pub fn finest_cells(exact: &Exact) -> usize {
    exact.levels().last().map_or(0, |l| l.cells)
}

/// The probabilities of `bins` under `exact`'s displacement marginal.
pub fn displacement_bins(exact: &Exact, bins: &Histogram<MAX_BINS>) -> Vec<f64> {
    (0..bins.bins())
        .map(|i| exact.displacement_probability(bins.edge(i), bins.edge(i + 1)))
        .collect()
}

/// The L1 distance between two laws given by their bin probabilities, the probability
/// outside the bins (the rest of one) included.
pub fn l1_between(a: &[f64], b: &[f64]) -> f64 {
    let outside = |p: &[f64]| (1.0 - p.iter().sum::<f64>()).max(0.0);
    let inside: f64 = a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum();
    inside + (outside(a) - outside(b)).abs()
}

/// The path time of the run whose bins the references take (any valid one: bins do not
/// depend on it).
const RUN_PATH_TIME: f64 = 1e5;

impl Reference {
    /// Solves the exact law at `r` to `tol`.
    pub fn new(r: f64, tol: f64) -> Result<Self, Error> {
        let p = params(r)?;
        let exact = solve(&p, tol)?;
        let (impact_rate, rate_error) = exact.total_impact_rate();
        // The bins of every run of the bench (a run's path time does not change them).
        let any_run = spec(r, SchemeKind::Splitting, 0.1, RUN_PATH_TIME)?;
        let histograms = Histograms::new(&any_run)?;
        let gibbs = (r == 1.0)
            .then(|| Averaged::new(p, LossModel::Paper))
            .transpose()?;
        let displacement = match &gibbs {
            Some(g) => bin_probabilities(&histograms.displacement, |x| g.pdf_displacement(x))?,
            None => displacement_bins(&exact, &histograms.displacement),
        };
        let energy = (gibbs.as_ref())
            .map(|g| bin_probabilities(&histograms.energy, |h| g.pdf_energy(h)))
            .transpose()?;
        Ok(Reference {
            r,
            params: p,
            mean_energy: exact.moments()[vibro_core::Statistic::MeanEnergy],
            impact_rate,
            errors: [
                exact.error_estimate()[vibro_core::Statistic::MeanEnergy],
                rate_error,
            ],
            cells: finest_cells(&exact),
            bins: histograms.displacement.clone(),
            displacement,
            energy,
        })
    }
}
