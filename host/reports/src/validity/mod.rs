//! `vibro validity`: where the averaged theory holds. For the Figs 1-3 setting
//! (`a = b = c = 1`, `f = 1`) over a grid of `r` and `eps`, every loss model is judged
//! against the exact stationary law (no Monte Carlo noise floor) in mean energy, impact
//! rate, and the L1 distances of `p(H)`, `p_X1`, `p_X2`; the exact law itself is checked
//! against a Monte Carlo of the impacting system. Writes `map.md`, `map.json` and one
//! heat map (SVG) per quantity.
//!
//! Each cell runs the splitting scheme at two steps, `DT` and `DT / 2`. The finer run is
//! the estimate; the difference between the two is printed as the step effect, so a
//! reader sees where the step bias is negligible. The impact rate converges only at
//! first order in the step (chatter at the stop), so it is extrapolated as
//! `2 nu(DT/2) - nu(DT)`, with the same difference shown.

mod heat_map;
mod judge;
mod report;

use crate::drawing::register_font;
use crate::folder::prepare_out_dir;
use crate::Budget;
use judge::Reference;
use std::fmt::Write as _;
use vibro::compare::{bin_shares, compare_run, distances};
use vibro::engine::accuracy;
use vibro::engine::impact_speeds;
use vibro::engine::{self, Ensemble, EnsembleSpec, Ranges};
use vibro::io::{draw_tmp, write_atomic};
use vibro::law::{Law, Needs};
use vibro::Error;
use vibro_core::sim::Histogram;
use vibro_core::{Averaged, LossModel, Params, Statistic};

/// Restitution coefficients of the map.
pub const R_GRID: [f64; 7] = [0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99];
/// Small-parameter scales of the map.
pub const EPS_GRID: [f64; 4] = [0.001, 0.01, 0.1, 0.3];

/// A map to make: its grid of `r` and `eps` (a = b = c = f = 1), the folder, the
/// Monte Carlo's budget (`Quick`: also the exact law ten times looser), the threads.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidityRequest {
    /// The restitutions, across (default [`R_GRID`]).
    pub r_values: Vec<f64>,
    /// The small-parameter scales, down (default [`EPS_GRID`]).
    pub eps_values: Vec<f64>,
    /// The folder the map goes into.
    pub out_dir: std::path::PathBuf,
    /// The Monte Carlo's budget.
    pub budget: Budget,
    /// Worker threads (`None`: every core).
    pub threads: Option<usize>,
}

/// The map's axes as its cells hold them: the values of `r` across and of `eps` down,
/// in the order the cells were run.
fn axes(cells: &[Cell]) -> (Vec<f64>, Vec<f64>) {
    let (mut rs, mut epss) = (Vec::new(), Vec::new());
    for c in cells {
        if !rs.contains(&c.r) {
            rs.push(c.r);
        }
        if !epss.contains(&c.eps) {
            epss.push(c.eps);
        }
    }
    (rs, epss)
}
/// Seed of every run of the map.
pub const SEED: u64 = 2026;
/// The coarse step; the fine step is half of it.
const DT: f64 = 0.05;
/// Paths per run (the standard errors come from their spread).
const PATHS: u64 = 256;
/// Histogram bins.
const BINS: usize = 40;
/// Relative standard error of the mean energy wanted per run (`--quick`: ten times
/// larger, a hundredth of the work).
const TARGET_SE: f64 = 0.001;
/// The exact law's tolerance on its bulk moments (`--quick`: ten times larger): ten
/// times below the Monte Carlo's standard error, far below every theory's error.
const EXACT_TOL: f64 = 1e-4;

/// The quantities judged, in the order of the tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    MeanEnergy,
    ImpactRate,
    L1Energy,
    L1Displacement,
    L1Velocity,
    /// The rate of impacts faster than half the velocity scale: unlike the total, a
    /// number the Monte Carlo resolves at every `r` (docs/theory.md, section 7).
    RateAbove,
}

impl Quantity {
    const ALL: [Quantity; 6] = [
        Quantity::MeanEnergy,
        Quantity::ImpactRate,
        Quantity::L1Energy,
        Quantity::L1Displacement,
        Quantity::L1Velocity,
        Quantity::RateAbove,
    ];

    /// Its position in [`Quantity::ALL`] and in every cell's `values`.
    fn index(self) -> usize {
        Self::ALL.iter().position(|&x| x == self).unwrap_or(0)
    }

    fn key(self) -> &'static str {
        match self {
            Quantity::MeanEnergy => "mean_energy",
            Quantity::ImpactRate => "impact_rate",
            Quantity::L1Energy => "l1_energy",
            Quantity::L1Displacement => "l1_displacement",
            Quantity::L1Velocity => "l1_velocity",
            Quantity::RateAbove => "rate_above_half_scale",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Quantity::MeanEnergy => "relative error of the mean energy E[H]",
            Quantity::ImpactRate => "relative error of the impact rate",
            Quantity::L1Energy => "L1 distance of p(H)",
            Quantity::L1Displacement => "L1 distance of p_X1",
            Quantity::L1Velocity => "L1 distance of p_X2",
            Quantity::RateAbove => {
                "relative error of the rate of impacts faster than half the velocity scale"
            }
        }
    }

    /// Signed relative errors for the moments, distances for the densities.
    fn is_relative(self) -> bool {
        matches!(
            self,
            Quantity::MeanEnergy | Quantity::ImpactRate | Quantity::RateAbove
        )
    }

    /// A value as the tables and heat maps print it: a signed percentage for the
    /// moments, four decimals for the distances.
    fn format(self, v: f64) -> String {
        if self.is_relative() {
            report::percent(v)
        } else {
            format!("{v:.4}")
        }
    }
}

/// The exact law of one cell.
struct ExactCell {
    mean_energy: f64,
    impact_rate: f64,
    /// Estimated relative errors of the two.
    mean_energy_estimate: f64,
    impact_rate_estimate: f64,
    /// Impacts per unit time faster than half the velocity scale, and its estimate.
    rate_above: (f64, f64),
    /// L1 distance between `p_X2` and its mirror image (see [`Reference`]).
    velocity_asymmetry: f64,
    cells: usize,
    seconds: f64,
}

/// The Monte Carlo side of one cell.
struct McCell {
    mean_energy: f64,
    mean_energy_se: f64,
    /// Fine minus coarse mean energy.
    mean_energy_step: f64,
    impact_rate: f64,
    impact_rate_se: f64,
    /// Fine minus coarse impact rate.
    impact_rate_step: f64,
    /// The fine run's rate above half the velocity scale, with its standard error.
    rate_above: (f64, f64),
    /// L1 distance between the fine and the coarse histograms of `H`, `x`, `v`: the
    /// floor below which no law's L1 can be told apart (noise and step together).
    l1_floor: [f64; 3],
    /// The fine run's histograms against the exact law's bin probabilities.
    l1_exact: [f64; 3],
    path_steps: u64,
    wall_seconds: f64,
    dt_coarse: f64,
    dt_fine: f64,
    sampled_time: f64,
    /// What `--tol` chose for the fine run and what it reached.
    accuracy: Option<serde_json::Value>,
}

/// One theory in one cell, against the exact law.
struct TheoryCell {
    values: [f64; 6],
    mean_energy: f64,
    impact_rate: f64,
}

struct Cell {
    params: Params,
    r: f64,
    eps: f64,
    exact: ExactCell,
    mc: McCell,
    theories: Vec<TheoryCell>,
}

impl Cell {
    /// The Monte Carlo's mean energy against the exact one, in its standard errors.
    fn mean_energy_z(&self) -> f64 {
        (self.mc.mean_energy - self.exact.mean_energy) / self.mc.mean_energy_se
    }

    /// The Monte Carlo's extrapolated impact rate against the exact one, relative.
    fn impact_rate_gap(&self) -> f64 {
        self.mc.impact_rate / self.exact.impact_rate - 1.0
    }

    /// The Monte Carlo's rate above half the velocity scale against the exact one,
    /// relative.
    fn rate_above_gap(&self) -> f64 {
        self.mc.rate_above.0 / self.exact.rate_above.0 - 1.0
    }
}

fn run_cell(r: f64, eps: f64, budget: Budget, threads: usize) -> Result<Cell, Error> {
    let quick = budget == Budget::Quick;
    let tol = match budget {
        Budget::Tol(tol) => Some(tol),
        Budget::Full | Budget::Quick => None,
    };
    let params = Params::new(1.0, 1.0, 1.0, 1.0, r, eps)?;
    let theories: Vec<Averaged> = LossModel::ALL
        .iter()
        .map(|&m| Averaged::new(params, m))
        .collect::<Result<_, _>>()?;
    let scale = if quick { 10.0 } else { 1.0 };
    let exact = Law::exact(&params, scale * EXACT_TOL, Needs::Bulk)?;
    let Law::Exact(solved) = &exact else {
        return Err(Error::internal("the exact law is not exact"));
    };
    let reference = Reference::of(solved);
    let (coarse, fine, plan) = monte_carlo(&params, &theories, scale * TARGET_SE, tol, threads)?;
    let mut mc = mc_cell(&coarse, &fine, &exact)?;
    mc.accuracy = plan.map(|plan| accuracy::outcome(&plan, fine.mean_energy()));
    let exact_cell = exact_cell(solved, &reference)?;
    let theories = theories
        .iter()
        .map(|t| theory_cell(t, &exact, &exact_cell, &reference))
        .collect::<Result<_, _>>()?;
    Ok(Cell {
        params,
        r,
        eps,
        exact: exact_cell,
        mc,
        theories,
    })
}

/// The coarse and the fine run of one cell, sampled long enough for a relative standard
/// error `se` of the mean energy; or, with `tol`, the fine run as `--tol` plans it (and
/// the plan), the coarse at twice its step.
fn monte_carlo(
    params: &Params,
    theories: &[Averaged],
    se: f64,
    tol: Option<f64>,
    threads: usize,
) -> Result<(Ensemble, Ensemble, Option<accuracy::Plan>), Error> {
    let highest_mean = theories
        .iter()
        .map(|t| t.mean_energy())
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .fold(0.0, f64::max);
    let ranges = Ranges::up_to_energy(params, 8.0 * highest_mean);
    let tau = engine::relaxation_time(params);
    // Integrated autocorrelation of H ~ 1/tau and a coefficient of variation ~ 1 give
    // se^2 ~ 2 tau / T for T path-time units sampled in all.
    let total_time = 2.0 * tau / (se * se);
    let spec = |dt: f64| {
        EnsembleSpec::builder(*params)
            .dt(dt)
            .burn(10.0 * tau)
            .time(total_time / PATHS as f64)
            .sample_every(4)
            .paths(PATHS)
            .seed(SEED)
            .bins(BINS)
            .ranges(ranges)
            .build()
    };
    let Some(tol) = tol else {
        return Ok((
            engine::run(&spec(DT)?, threads)?,
            engine::run(&spec(0.5 * DT)?, threads)?,
            None,
        ));
    };
    let (fine, plan) = accuracy::plan(&spec(0.5 * DT)?, tol, threads)?;
    let coarse = fine.rebuild().dt(2.0 * fine.dt()).build()?;
    Ok((
        engine::run(&coarse, threads)?,
        engine::run(&fine, threads)?,
        Some(plan),
    ))
}

fn exact_cell(exact: &vibro::exact::Exact, reference: &Reference) -> Result<ExactCell, Error> {
    let estimate = exact.error_estimate();
    let m = exact.moments();
    // The total over all impacts, slow ones included (a limit in depth).
    let (impact_rate, impact_rate_estimate) = exact.total_impact_rate();
    let half_scale = impact_speeds::half_scale_speed(exact.params())?;
    Ok(ExactCell {
        mean_energy: m[Statistic::MeanEnergy],
        impact_rate,
        mean_energy_estimate: estimate[Statistic::MeanEnergy],
        impact_rate_estimate,
        rate_above: exact.rates_above(&[half_scale])[0],
        velocity_asymmetry: reference.velocity_asymmetry(),
        cells: exact.levels().last().map_or(0, |l| l.cells),
        seconds: exact.levels().iter().map(|l| l.seconds).sum(),
    })
}

fn mc_cell(coarse: &Ensemble, fine: &Ensemble, exact: &Law) -> Result<McCell, Error> {
    let (e_c, e_f) = (coarse.mean_energy(), fine.mean_energy());
    let (n_c, n_f) = (coarse.impact_rate(), fine.impact_rate());
    let floor = |pick: fn(&Ensemble) -> &Histogram<{ engine::MAX_BINS }>| {
        distances(pick(fine), &bin_shares(pick(coarse))).l1
    };
    let against_exact = compare_run(fine, exact)?;
    Ok(McCell {
        mean_energy: e_f.value,
        mean_energy_se: e_f.stderr.unwrap_or(f64::NAN),
        mean_energy_step: e_f.value - e_c.value,
        // First-order Richardson extrapolation of the rate (see the module docs).
        impact_rate: 2.0 * n_f.value - n_c.value,
        impact_rate_se: (4.0 * n_f.stderr.unwrap_or(f64::NAN).powi(2)
            + n_c.stderr.unwrap_or(f64::NAN).powi(2))
        .sqrt(),
        impact_rate_step: n_f.value - n_c.value,
        rate_above: rate_above_half_scale(fine)?,
        l1_floor: [
            floor(|e| &e.histograms.energy),
            floor(|e| &e.histograms.displacement),
            floor(|e| &e.histograms.velocity),
        ],
        l1_exact: against_exact.pdfs.map(|(_, d)| d.l1),
        path_steps: coarse.path_steps + fine.path_steps,
        wall_seconds: coarse.wall_seconds + fine.wall_seconds,
        dt_coarse: coarse.spec.dt(),
        dt_fine: fine.spec.dt(),
        sampled_time: fine.sampled_time() * PATHS as f64,
        accuracy: None,
    })
}

/// A run's rate above half the velocity scale (a speed of its ladder), with its
/// standard error.
fn rate_above_half_scale(run: &Ensemble) -> Result<(f64, f64), Error> {
    let speed = impact_speeds::half_scale_speed(run.spec.params())?;
    let k = (run.spec.impact_speeds().iter())
        .position(|&u| u == speed)
        .ok_or_else(|| Error::internal("half the velocity scale is not on the ladder"))?;
    let w = run.rates_above()[k];
    Ok((w.value, w.stderr.unwrap_or(f64::NAN)))
}

fn theory_cell(
    theory: &Averaged,
    exact: &Law,
    exact_cell: &ExactCell,
    reference: &Reference,
) -> Result<TheoryCell, Error> {
    let mean_energy = theory.mean_energy()?;
    let impact_rate = theory.impact_rate_above(0.0)?;
    let [l1_energy, l1_displacement, l1_velocity] = reference.distances(theory)?;
    Ok(TheoryCell {
        values: [
            mean_energy / exact.mean_energy()? - 1.0,
            impact_rate / exact_cell.impact_rate - 1.0,
            l1_energy,
            l1_displacement,
            l1_velocity,
            theory.impact_rate_above(impact_speeds::half_scale_speed(theory.params())?)?
                / exact_cell.rate_above.0
                - 1.0,
        ],
        mean_energy,
        impact_rate,
    })
}

/// The loss model of each theory column, with `corrected` marked.
fn theory_label(model: LossModel) -> String {
    if model == LossModel::CORRECTED {
        format!("{} (= corrected)", model.name())
    } else {
        model.name().to_string()
    }
}

/// Makes the map of `request`: every theory against the exact law in every cell, the
/// exact law against the Monte Carlo; writes `map.md`, `map.json` and the heat maps.
///
/// # Errors
/// A thread count out of range, an unwritable folder, a cell the engine or the exact
/// solver refuses.
pub fn validity(request: &ValidityRequest) -> Result<String, Error> {
    let threads = engine::checked_threads(request.threads)?;
    register_font()?;
    prepare_out_dir(&request.out_dir)?;
    let quick = request.budget == Budget::Quick;
    let mut cells = Vec::new();
    for &eps in &request.eps_values {
        for &r in &request.r_values {
            let cell = run_cell(r, eps, request.budget, threads)?;
            eprintln!(
                "eps = {eps}, r = {r}: exact E[H] = {:.6e} ({} cells, {:.1} s), Monte Carlo {:.6e} +- {:.1e} ({:.1} s)",
                cell.exact.mean_energy,
                cell.exact.cells,
                cell.exact.seconds,
                cell.mc.mean_energy,
                cell.mc.mean_energy_se,
                cell.mc.wall_seconds,
            );
            cells.push(cell);
        }
    }
    let json_text = format!("{:#}\n", report::map_json(&cells, quick));
    let md = report::map_md(&cells, quick);
    let out = &request.out_dir;
    for q in Quantity::ALL {
        let path = out.join(format!("{}.svg", q.key()));
        draw_tmp(&path, |tmp| heat_map::draw(tmp, q, &cells))?;
    }
    write_atomic(&out.join("map.json"), &json_text)?;
    write_atomic(&out.join("map.md"), &md)?;
    Ok(format!(
        "{}wrote map.md, map.json and {} heat maps to {}\n",
        summary(&cells),
        Quantity::ALL.len(),
        out.display()
    ))
}

/// The worst mean-energy error of each theory where `r >= 0.7` and `eps <= 0.01`, and
/// over the whole map; and the worst disagreement of the Monte Carlo with the exact law.
fn summary(cells: &[Cell]) -> String {
    let mut out = String::from(
        "worst |mean-energy error| against the exact law: r >= 0.7 and eps <= 0.01 / whole map\n",
    );
    for (k, model) in LossModel::ALL.iter().enumerate() {
        let worst = |keep: &dyn Fn(&Cell) -> bool| {
            cells
                .iter()
                .filter(|c| keep(c))
                .map(|c| c.theories[k].values[0].abs())
                .fold(0.0, f64::max)
        };
        let target = worst(&|c: &Cell| c.r >= 0.7 && c.eps <= 0.01);
        let all = worst(&|_| true);
        let _ = writeln!(
            out,
            "  {:<22} {:>7.3} % / {:>7.3} %",
            theory_label(*model),
            100.0 * target,
            100.0 * all
        );
    }
    let worst_z = cells
        .iter()
        .map(|c| c.mean_energy_z().abs())
        .fold(0.0, f64::max);
    let _ = writeln!(
        out,
        "Monte Carlo against the exact law: worst |E[H] difference| {worst_z:.2} standard errors"
    );
    out
}
