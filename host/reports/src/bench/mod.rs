//! `vibro bench`: speed against error for every scheme and step, the Gaussian-only
//! floor, and the analytic path's cost; writes bench.md, bench.json, one
//! work-precision figure per measure (bench.svg for `E[H]`, bench_impact_rate.svg,
//! bench_l1_displacement.svg), and the exact solver's exact.md and exact.json.
//!
//! The Monte Carlo is judged where its error can be resolved: a fast-relaxing setting
//! (`a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6`, relaxation time about 4) at `r = 1`,
//! `0.9` and `0.5`, every bias against the exact stationary law of its `r`
//! (`reference`). The files of this module, in the order the bench runs them:
//! `reference`, `throughput`, `ensemble_sizes`, `runs` (independent runs of every scheme),
//! `coupled_ladder` (the splitting scheme's bias, resolved), `work_precision`
//! and `plot`, `analytic`, `report`, `exact`.

mod analytic;
mod coupled_ladder;
mod ensemble_sizes;
mod exact;
mod plot;
mod reference;
mod report;
mod runs;
mod throughput;
mod work_precision;

use coupled_ladder::{FittedOrder, Ladder};
use reference::Reference;
use runs::Rung;
use std::fmt::Write as _;
use std::time::Instant;
use vibro::engine::threads_default;
use vibro::engine::{EnsembleSpec, SchemeKind};
use vibro::io::write_atomic;
use vibro::named::Named;
use vibro::Error;
use vibro_core::Params;
use vibro_core::Statistic;
use work_precision::Measure;

/// The restitutions of the bench.
const RESTITUTIONS: [f64; 3] = [1.0, 0.9, 0.5];

/// The schemes of the ladder: both of `vibro simulate`'s and the three-point variant.
const SCHEMES: [SchemeKind; 3] = [
    SchemeKind::Splitting,
    SchemeKind::SplittingThreePoint,
    SchemeKind::Euler,
];

/// How much a bench run spends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchSize {
    /// The full bench, whose numbers docs/bench/ quotes.
    Full,
    /// About a tenth of the full budget, three steps per scheme.
    Quick,
    /// Seconds: every section runs and every file is written, on ensembles too small
    /// for the numbers to resolve anything (for checking the bench itself).
    Smoke,
}

impl BenchSize {
    /// The size's name in bench.json.
    pub fn name(self) -> &'static str {
        match self {
            BenchSize::Full => "full",
            BenchSize::Quick => "quick",
            BenchSize::Smoke => "smoke",
        }
    }
}

/// What a bench run spends, by [`BenchSize`].
pub struct Budget {
    pub size: BenchSize,
    /// The independent runs' steps.
    pub steps: &'static [f64],
    /// Sampled path-time per independent run.
    pub path_time: f64,
    /// Gaussian variates of the all-core floor (a tenth of them on one core).
    pub floor_draws: u64,
    /// Pairs and sampled time per pair on each rung of the coupled ladder.
    pub pairs: u64,
    pub pair_time: f64,
    /// The tolerance of the exact references, and those the exact solver is timed at.
    pub reference_tol: f64,
    pub timed_tols: &'static [f64],
    /// Path-steps per ensemble size of the ensemble-size table.
    pub ensemble_path_steps: f64,
    /// Path time of the run `vibro simulate` makes by default (256 paths).
    pub defaults_time: f64,
    /// The tolerances the exact solver's own report measures at.
    pub exact_tols: &'static [f64],
    /// How many of the agreement table's sets run, and the fraction of each set's
    /// Monte Carlo path time they run for.
    pub agreement_sets: usize,
    pub agreement_time_fraction: f64,
    /// Alternated rounds of the whole-process timings.
    pub whole_process_rounds: usize,
    /// How long each analytic kernel is timed for.
    pub timer: analytic::Timer,
}

impl Budget {
    fn new(size: BenchSize) -> Self {
        match size {
            BenchSize::Full => Budget {
                size,
                steps: &[0.2, 0.1, 0.05, 0.025, 0.0125],
                path_time: 5e6,
                floor_draws: 4e8 as u64,
                pairs: 256,
                pair_time: 16000.0,
                reference_tol: 1e-5,
                timed_tols: &[1e-2, 1e-3, 1e-4],
                ensemble_path_steps: 3e7,
                defaults_time: 5000.0,
                exact_tols: &[1e-4, 1e-6],
                agreement_sets: exact::SETS.len(),
                agreement_time_fraction: 1.0,
                whole_process_rounds: 3,
                timer: analytic::Timer { min_seconds: 0.05 },
            },
            BenchSize::Quick => Budget {
                size,
                steps: &[0.2, 0.1, 0.05],
                path_time: 1e6,
                floor_draws: 4e7 as u64,
                pairs: 32,
                pair_time: 2000.0,
                reference_tol: 1e-4,
                timed_tols: &[1e-2, 1e-3],
                ensemble_path_steps: 5e6,
                defaults_time: 500.0,
                exact_tols: &[1e-4],
                agreement_sets: 2,
                agreement_time_fraction: 1.0,
                whole_process_rounds: 3,
                timer: analytic::Timer { min_seconds: 0.05 },
            },
            BenchSize::Smoke => Budget {
                size,
                steps: &[0.2, 0.1],
                path_time: 2e4,
                floor_draws: 1e6 as u64,
                pairs: 8,
                pair_time: 1000.0,
                // Tighter than the timed tolerance, so that the timed solve has a
                // grid of its own and a measured distance.
                reference_tol: 1e-4,
                timed_tols: &[1e-2],
                ensemble_path_steps: 1e5,
                defaults_time: 20.0,
                exact_tols: &[1e-2],
                agreement_sets: 1,
                agreement_time_fraction: 0.02,
                whole_process_rounds: 1,
                timer: analytic::Timer { min_seconds: 1e-3 },
            },
        }
    }
}

/// The bench's model at restitution `r`: a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6, eps = 1.
fn params(r: f64) -> Result<Params, Error> {
    Ok(Params::new(1.0, 0.25, 0.5, 0.6, r, 1.0)?)
}

/// An independent run of the bench's model: an even number of paths (at least 64) of
/// 2000 time units or less, `path_time` in all.
fn spec(r: f64, scheme: SchemeKind, dt: f64, path_time: f64) -> Result<EnsembleSpec, Error> {
    let p = params(r)?;
    let paths = 2 * 32u64.max((path_time / 4000.0).ceil() as u64);
    Ok(EnsembleSpec::builder(p)
        .scheme(scheme)
        .dt(dt)
        .burn(40.0)
        .time(path_time / paths as f64)
        // Thinned as in `vibro simulate`: histogram updates at every step would cost
        // more than the step itself.
        .sample_every(4)
        .paths(paths)
        .seed(99)
        .bins(60)
        .build()?)
}

/// A bench to run: the folder of its reports, and how much it spends.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRequest {
    /// The folder the reports go into.
    pub out_dir: std::path::PathBuf,
    pub size: BenchSize,
}

/// Runs the bench of `request` and writes its reports; returns what it wrote.
///
/// # Errors
/// An unwritable folder, a run or solve that fails.
pub fn bench(request: &BenchRequest) -> Result<String, Error> {
    crate::drawing::register_font()?;
    crate::folder::prepare_out_dir(&request.out_dir)?;
    let threads = threads_default();
    let budget = Budget::new(request.size);
    let started = Instant::now();
    let exact_costs = exact::DefaultCosts::measure(budget.exact_tols)?;
    let references = (RESTITUTIONS.iter())
        .map(|&r| Reference::new(r, budget.reference_tol))
        .collect::<Result<Vec<_>, Error>>()?;
    let floor_all = throughput::gaussian_floor(threads, budget.floor_draws)?;
    let rungs = runs::independent_runs(&budget, &references, threads)?;
    let (floor_one, single) = throughput::single_core(&budget)?;
    let defaults = throughput::simulate_defaults(budget.defaults_time)?;
    let scaling = throughput::parallel_scaling(&defaults, threads)?;
    let outputs = throughput::outputs_speed(&defaults)?;
    let sizes = ensemble_sizes::measure(budget.ensemble_path_steps)?;
    let ladders = coupled_ladders(&budget, &references, threads)?;
    let bench = Bench {
        references: &references,
        rungs: &rungs,
        ladders: &ladders,
    };
    let (work, reach) =
        work_precision::speed_against_error(&bench, |s| single.rate(s), budget.timed_tols)?;
    let report = report::Report {
        provenance: crate::provenance::provenance(),
        machine: format!("{threads} threads ({threads} cores available)"),
        quick: budget.size != BenchSize::Full,
        size: budget.size.name(),
        setting: "a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6 (eps = 1); every bias against the exact stationary law (vibro stats --theory exact)",
        gaussian_floor: throughput::GaussianFloor { one_core: floor_one, all_cores: floor_all },
        single_core: single,
        parallel_scaling: scaling,
        outputs,
        ensemble_sizes: sizes,
        runs: (rungs.iter())
            .map(|g| Ok(g.row(bench.reference_of(g.r)?)))
            .collect::<Result<_, Error>>()?,
        ladder: ladders.iter().flat_map(|l| l.rows.clone()).collect(),
        weak_orders: bench.weak_orders(),
        ladders: ladders.clone(),
        work_precision: work,
        time_to_error: reach,
        analytic: analytic::costs(budget.timer)?,
        analytic_accuracy: analytic::accuracy(budget.timer)?,
        total_wall_seconds: started.elapsed().as_secs_f64(),
        version: env!("CARGO_PKG_VERSION"),
    };
    let md = report.markdown(&bench.chain_checks());
    write_atomic(&request.out_dir.join("bench.json"), &report.json()?)?;
    write_atomic(&request.out_dir.join("bench.md"), &md)?;
    for (measure, file) in FIGURES {
        plot::plot(&request.out_dir.join(file), &report.work_precision, measure)?;
    }
    let exact = exact::run(&request.out_dir, &budget, exact_costs)?;
    Ok(format!("{md}\n{exact}"))
}

/// The work-precision figures, one per measure.
const FIGURES: [(Measure, &str); 3] = [
    (Measure::MeanEnergy, "bench.svg"),
    (Measure::ImpactRate, "bench_impact_rate.svg"),
    (Measure::L1Displacement, "bench_l1_displacement.svg"),
];

/// The coupled ladder of the splitting scheme at each r, against its exact law.
fn coupled_ladders(
    budget: &Budget,
    refs: &[Reference],
    threads: usize,
) -> Result<Vec<Ladder>, Error> {
    (refs.iter())
        .map(|reference| {
            // r = 0.5 resolves its differences more slowly (grazing sequences, sticking).
            let pairs = budget.pairs * if reference.r == 0.5 { 2 } else { 1 };
            coupled_ladder::ladder(reference, pairs, budget.pair_time, threads)
        })
        .collect()
}

/// The references, the independent runs and the coupled ladders, read together.
pub struct Bench<'a> {
    pub references: &'a [Reference],
    pub rungs: &'a [Rung],
    pub ladders: &'a [Ladder],
}

impl Bench<'_> {
    /// The exact law at `r`.
    pub fn reference(&self, r: f64) -> Option<&Reference> {
        self.references.iter().find(|x| x.r == r)
    }

    /// The exact law at `r`, which the bench solved for every `r` it runs.
    fn reference_of(&self, r: f64) -> Result<&Reference, Error> {
        (self.reference(r)).ok_or_else(|| Error::internal(format!("no reference at r = {r}")))
    }

    /// One scheme's independent runs at `r`, by step.
    pub fn rungs_of(&self, r: f64, scheme: SchemeKind) -> impl Iterator<Item = &Rung> {
        (self.rungs.iter()).filter(move |g| g.r == r && g.scheme == scheme)
    }

    /// The coupled ladder's bias of `q` at a splitting rung's step, with its standard
    /// error (`None` for the other schemes).
    pub fn ladder_bias(&self, rung: &Rung, q: Statistic) -> Option<(f64, f64)> {
        if rung.scheme != SchemeKind::Splitting {
            return None;
        }
        let ladder = self.ladders.iter().find(|l| l.r == rung.r)?;
        (ladder.rows.iter())
            .find(|row| row.h == rung.dt && row.quantity == q.key())
            .map(|row| (row.bias, row.bias_se))
    }

    /// Weak orders: the splitting scheme's from its coupled differences, the others'
    /// from their independent runs against the exact law (their biases are large).
    fn weak_orders(&self) -> Vec<FittedOrder> {
        let mut orders: Vec<FittedOrder> =
            self.ladders.iter().flat_map(|l| l.orders.clone()).collect();
        for reference in self.references {
            for scheme in [SchemeKind::SplittingThreePoint, SchemeKind::Euler] {
                for q in coupled_ladder::QUANTITIES {
                    let (steps, biases): (Vec<f64>, Vec<_>) = (self.rungs_of(reference.r, scheme))
                        .filter_map(|g| Some((g.dt, g.bias(q, reference)?)))
                        .unzip();
                    let (order, interval, points) = coupled_ladder::fit_order(&steps, &biases);
                    orders.push(FittedOrder {
                        scheme: scheme.name(),
                        r: reference.r,
                        quantity: q.key(),
                        order,
                        interval,
                        points,
                    });
                }
            }
        }
        orders
    }

    /// The chain checked against the independent splitting runs at the same steps.
    fn chain_checks(&self) -> String {
        let mut checks = String::from(
            "The chain against the independent splitting runs at the same steps (their \
             standard error only; the chain's is far smaller): E[H] bias, independent against \
             chained, and z.\n\n| r | h | independent | se | chained | z |\n|---|---|---|---|---|---|\n",
        );
        for reference in self.references {
            for g in self.rungs_of(reference.r, SchemeKind::Splitting) {
                let plain = g.bias(Statistic::MeanEnergy, reference);
                let chained = self.ladder_bias(g, Statistic::MeanEnergy);
                if let (Some(b), Some((bias, bias_se))) = (plain, chained) {
                    let se = b.stderr.unwrap_or(f64::INFINITY);
                    let z = (b.value - bias) / se.hypot(bias_se);
                    let _ = writeln!(
                        checks,
                        "| {} | {} | {:+.3e} | {:.1e} | {:+.3e} | {:+.2} |",
                        g.r, g.dt, b.value, se, bias, z
                    );
                }
            }
        }
        checks.push('\n');
        checks
    }
}
