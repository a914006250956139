//! `vibro bench`: speed against error for every scheme and step, the Gaussian-only
//! floor, and the analytic path's cost; writes bench.md, bench.json and bench.svg.
//!
//! The Monte Carlo is judged where its error can be resolved: a fast-relaxing setting
//! (`a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6`, relaxation time about 4) at `r = 1`
//! against the exact Gibbs law, and at `r = 0.9`, `0.5` against a reference (the
//! splitting scheme at the two smallest steps, Richardson-extrapolated to `h = 0`).

mod coupled_ladder;
mod exact;
mod work_precision;

use crate::coupled::Quantity;
use crate::ensemble::WithError;
use coupled_ladder::{FittedOrder, Ladder};

use crate::cli::BenchArgs;
use crate::compare::{bin_probabilities, bin_shares, distances};
use crate::ensemble::{self, Ensemble, EnsembleSpec, Ranges, SchemeKind};
use crate::error::CliError;
use crate::impact_speeds::default_speeds;
use crate::output::write_atomic;
use crate::simulate::threads_default;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::time::Instant;
use vibro_core::sim::{Chatter, XoshiroLanes, Ziggurat};
use vibro_core::special::{complete_elliptic, complete_elliptic_steps};
use vibro_core::{Averaged, LossModel, Params};

/// The restitutions of the bench.
const RESTITUTIONS: [f64; 3] = [1.0, 0.9, 0.5];

/// The schemes of the ladder: both of `vibro simulate`'s and the three-point variant.
const SCHEMES: [SchemeKind; 3] = [
    SchemeKind::Splitting,
    SchemeKind::SplittingThreePoint,
    SchemeKind::Euler,
];

/// One run of the ladder.
struct Rung {
    scheme: SchemeKind,
    r: f64,
    dt: f64,
    /// `None` when the scheme was unstable at this step.
    run: Option<Ensemble>,
    error: Option<String>,
}

/// The bench's model at restitution `r`: a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6, eps = 1.
fn params(r: f64) -> Result<Params, CliError> {
    Ok(Params::new(1.0, 0.25, 0.5, 0.6, r, 1.0)?)
}

fn spec(r: f64, scheme: SchemeKind, dt: f64, path_time: f64) -> Result<EnsembleSpec, CliError> {
    let p = params(r)?;
    let paths = 64u64.max((path_time / 2000.0).ceil() as u64);
    Ok(EnsembleSpec {
        params: p,
        scheme,
        dt,
        chatter: Chatter::default(),
        burn: 40.0,
        time: path_time / paths as f64,
        // Thinned as in `vibro simulate`: histogram updates at every step would cost
        // more than the step itself.
        sample_every: 4,
        paths,
        path_range: (0, paths),
        seed: 99,
        bins: 60,
        joint_bins: 0,
        impact_speeds: default_speeds(&p)?,
        ranges: Ranges::automatic(&p, 8.0)?,
    })
}

/// Relative error of `value` against `reference`, with the standard error of `value`.
fn rel(value: f64, se: f64, reference: f64) -> (f64, f64) {
    ((value - reference) / reference, se / reference.abs())
}

/// Runs `vibro bench`.
pub fn bench(args: &BenchArgs) -> Result<String, CliError> {
    crate::output::register_font()?;
    crate::output::prepare_out_dir(&args.out)?;
    let threads = threads_default();
    let steps: &[f64] = if args.quick {
        &[0.2, 0.1, 0.05]
    } else {
        &[0.2, 0.1, 0.05, 0.025, 0.0125]
    };
    // Path-time per rung: the same statistical error for every step size (the splitting
    // scheme's bias comes from the coupled ladder; these runs give the others' biases,
    // the spread of the paths and the histograms).
    let path_time = if args.quick { 1e6 } else { 5e6 };
    let started = Instant::now();
    let floor_all = gaussian_floor(threads, 4e8 as u64 / if args.quick { 10 } else { 1 });
    let rungs = independent_runs(steps, path_time, threads)?;
    let (single, default_sample_every) = single_core(path_time, args.quick)?;
    let scaling = parallel_scaling(&simulate_defaults(args.quick)?, threads)?;
    let ladders = coupled_ladders(args.quick, threads)?;
    let bench = Bench {
        rungs: &rungs,
        ladders: &ladders,
    };
    let rows = bench.run_rows(steps[steps.len() - 1])?;
    let orders = bench.weak_orders();
    let (work, reach) = bench.speed_against_error(&single, args.quick)?;
    let value = json!({
        "machine": format!("{} threads ({} cores available)", threads, threads),
        "quick": args.quick,
        "setting": "a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6 (eps = 1); every bias against the exact stationary law (vibro stats --theory exact)",
        "gaussian_floor": { "one_core": single[0], "all_cores": floor_all },
        "single_core": {
            "splitting": single[1],
            "splitting_default_sampling": single[2],
            "splitting_replayed_variates": single[3],
            "splitting_replayed_variates_unsampled": single[4],
            "default_sample_every": default_sample_every,
            "euler": single[5],
            "splitting-3pt": single[6],
        },
        "parallel_scaling": scaling,
        "runs": rows,
        "ladder": ladders.iter().flat_map(|l| l.rows.clone()).collect::<Vec<_>>(),
        "ladders": ladders,
        "weak_orders": orders,
        "work_precision": work,
        "time_to_error": reach,
        "analytic": analytic_costs()?,
        "analytic_accuracy": analytic_accuracy()?,
        "total_wall_seconds": started.elapsed().as_secs_f64(),
        "version": env!("CARGO_PKG_VERSION"),
    });
    write_atomic(&args.out.join("bench.json"), &format!("{value}\n"))?;
    let sections = format!(
        "{}{}{}{}",
        coupled_ladder::markdown(&ladders),
        bench.chain_checks(),
        coupled_ladder::orders_markdown(&orders),
        work_precision::reach_markdown(&reach),
    );
    let md = markdown(&value, &sections);
    write_atomic(&args.out.join("bench.md"), &md)?;
    work_precision::plot(&args.out.join("bench.svg"), &work)?;
    let exact = exact::run(&args.out, args.quick)?;
    Ok(format!("{md}\n{exact}"))
}

/// Every scheme at every step at each r, independently (an unstable one recorded).
fn independent_runs(steps: &[f64], path_time: f64, threads: usize) -> Result<Vec<Rung>, CliError> {
    let mut rungs = Vec::new();
    for &r in &RESTITUTIONS {
        for scheme in SCHEMES {
            for &dt in steps {
                let run = ensemble::run(&spec(r, scheme, dt, path_time)?, threads);
                rungs.push(Rung {
                    scheme,
                    r,
                    dt,
                    error: run.as_ref().err().map(|e| e.message.clone()),
                    run: run.ok(),
                });
            }
        }
    }
    Ok(rungs)
}

/// Single-core throughput, alternated and best of five, since this machine's speed
/// drifts between runs: the Gaussian floor, splitting (sampled as on the ladder and as
/// `vibro simulate` samples by default), splitting with its variates replayed from a
/// table (sampled so, and unsampled: the step and its bookkeeping alone), euler,
/// splitting-3pt. Returns them with the default sampling interval.
fn single_core(path_time: f64, quick: bool) -> Result<([f64; 7], u64), CliError> {
    let single_spec = |scheme| spec(0.9, scheme, 0.05, path_time / 8.0);
    let default_spec = {
        let mut sp = single_spec(SchemeKind::Splitting)?;
        sp.sample_every = ensemble::auto_sample_every(&sp.params, sp.dt, sp.time);
        sp
    };
    let unsampled_spec = {
        let mut sp = default_spec.clone();
        sp.sample_every = (sp.time / sp.dt).round() as u64;
        sp
    };
    let rate = |sp: &EnsembleSpec| -> Result<f64, CliError> {
        let run = ensemble::run(sp, 1)?;
        Ok(run.path_steps as f64 / run.wall_seconds)
    };
    let floor_draws = 4e7 as u64 / if quick { 10 } else { 1 };
    let measures: [&dyn Fn() -> Result<f64, CliError>; 7] = [
        &|| Ok(gaussian_floor(1, floor_draws)),
        &|| rate(&single_spec(SchemeKind::Splitting)?),
        &|| rate(&default_spec),
        &|| ensemble::replayed_splitting_rate(&default_spec, 1),
        &|| ensemble::replayed_splitting_rate(&unsampled_spec, 1),
        &|| rate(&single_spec(SchemeKind::Euler)?),
        &|| rate(&single_spec(SchemeKind::SplittingThreePoint)?),
    ];
    let mut best = [0.0f64; 7];
    for _ in 0..5 {
        for (best, measure) in best.iter_mut().zip(measures) {
            *best = best.max(measure()?);
        }
    }
    Ok((best, default_spec.sample_every))
}

/// The coupled ladder of the splitting scheme at each r, with the exact law of its r.
fn coupled_ladders(quick: bool, threads: usize) -> Result<Vec<Ladder>, CliError> {
    let (pairs, pair_time, tol) = if quick {
        (32, 2000.0, 1e-4)
    } else {
        (256, 16000.0, 1e-5)
    };
    RESTITUTIONS
        .iter()
        .map(|&r| {
            // r = 0.5 resolves its differences more slowly (grazing sequences, sticking).
            let paths = if r == 0.5 { 2 * pairs } else { pairs };
            coupled_ladder::ladder(r, paths, pair_time, tol, threads)
        })
        .collect()
}

/// The independent runs and the coupled ladders, read together.
struct Bench<'a> {
    rungs: &'a [Rung],
    ladders: &'a [Ladder],
}

impl Bench<'_> {
    /// The exact `E[H]` and total impact rate at `r`.
    fn reference(&self, r: f64) -> [f64; 2] {
        (self.ladders.iter())
            .find(|l| l.r == r)
            .map_or([f64::NAN; 2], |l| l.exact)
    }

    fn run(&self, r: f64, scheme: SchemeKind, dt: f64) -> Option<&Ensemble> {
        (self.rungs.iter())
            .find(|g| g.r == r && g.scheme == scheme && g.dt == dt)?
            .run
            .as_ref()
    }

    /// The relative biases of `q` of one scheme's independent runs at `r` against the
    /// exact law, by step.
    fn plain(&self, r: f64, scheme: SchemeKind, q: Quantity) -> Vec<(f64, WithError)> {
        let [ref_e, ref_rate] = self.reference(r);
        (self.rungs.iter())
            .filter(|g| g.r == r && g.scheme == scheme)
            .filter_map(|g| {
                let run = g.run.as_ref()?;
                let (value, reference) = match q {
                    Quantity::MeanEnergy => (run.mean_energy(), ref_e),
                    Quantity::ImpactRate => (run.impact_rate(), ref_rate),
                };
                let (bias, se) = rel(value.value, value.stderr?, reference);
                Some((
                    g.dt,
                    WithError {
                        value: bias,
                        stderr: Some(se),
                    },
                ))
            })
            .collect()
    }

    /// The independent runs' rows: biases against the exact law, L1 distances of the
    /// histograms (against the exact Gibbs law at r = 1, the finest splitting run else).
    fn run_rows(&self, finest: f64) -> Result<Vec<Value>, CliError> {
        let rungs = self.rungs;
        let exact = Averaged::new(params(1.0)?, LossModel::Paper)?;
        let mut rows = Vec::new();
        for g in rungs {
            let Some(run) = &g.run else {
                rows.push(
                    json!({ "scheme": g.scheme.name(), "r": g.r, "dt": g.dt, "unstable": g.error }),
                );
                continue;
            };
            let me = run.mean_energy();
            let rate = run.impact_rate();
            let [ref_e, ref_rate] = self.reference(g.r);
            let (e_err, e_se) = rel(me.value, me.stderr.unwrap_or(0.0), ref_e);
            let (r_err, r_se) = rel(rate.value, rate.stderr.unwrap_or(0.0), ref_rate);
            let (l1_h, l1_x) = if g.r == 1.0 {
                let ph = bin_probabilities(&run.histograms.energy, |x| exact.pdf_energy(x))?;
                let px =
                    bin_probabilities(&run.histograms.displacement, |x| exact.pdf_displacement(x))?;
                (
                    Some(distances(&run.histograms.energy, &ph).l1),
                    Some(distances(&run.histograms.displacement, &px).l1),
                )
            } else {
                let finest = rungs
                    .iter()
                    .find(|x| x.r == g.r && x.scheme == SchemeKind::Splitting && x.dt == finest)
                    .and_then(|x| x.run.as_ref());
                match finest {
                    Some(f) if f.spec.dt != g.dt || g.scheme != SchemeKind::Splitting => {
                        let probs = bin_shares::<{ ensemble::MAX_BINS }>;
                        (
                            Some(
                                distances(&run.histograms.energy, &probs(&f.histograms.energy)).l1,
                            ),
                            Some(
                                distances(
                                    &run.histograms.displacement,
                                    &probs(&f.histograms.displacement),
                                )
                                .l1,
                            ),
                        )
                    }
                    _ => (None, None),
                }
            };
            rows.push(json!({
                "scheme": g.scheme.name(), "r": g.r, "dt": g.dt,
                "path_steps": run.path_steps, "wall_seconds": run.wall_seconds,
                "path_steps_per_second": run.path_steps as f64 / run.wall_seconds,
                "mean_energy": { "value": me.value, "reference": ref_e, "bias": e_err, "stderr": e_se },
                "impact_rate": { "value": rate.value, "reference": ref_rate, "bias": r_err, "stderr": r_se },
                "l1_energy": l1_h, "l1_displacement": l1_x,
            }));
        }
        Ok(rows)
    }

    /// Weak orders: the splitting scheme's from its coupled differences, the others'
    /// from their independent runs against the exact law (their biases are large).
    fn weak_orders(&self) -> Vec<FittedOrder> {
        let mut orders: Vec<FittedOrder> =
            self.ladders.iter().flat_map(|l| l.orders.clone()).collect();
        for r in RESTITUTIONS {
            for scheme in [SchemeKind::SplittingThreePoint, SchemeKind::Euler] {
                for q in coupled_ladder::QUANTITIES {
                    let (steps, biases): (Vec<f64>, Vec<WithError>) =
                        self.plain(r, scheme, q).into_iter().unzip();
                    let (order, interval, points) = coupled_ladder::fit_order(&steps, &biases);
                    orders.push(FittedOrder {
                        scheme: scheme.name(),
                        r,
                        quantity: q.name(),
                        order,
                        interval,
                        points,
                    });
                }
            }
        }
        orders
    }

    /// One scheme at `r` as the work-precision diagram needs it, step by step: the
    /// splitting scheme's bias from the coupled ladder, the others' from their runs.
    fn measured(&self, l: &Ladder, scheme: SchemeKind, rate: f64) -> Vec<work_precision::Measured> {
        (self.plain(l.r, scheme, Quantity::MeanEnergy).into_iter())
            .filter_map(|(h, b)| {
                let run = self.run(l.r, scheme, h)?;
                let (bias, bias_se) = match scheme {
                    SchemeKind::Splitting => (l.rows.iter())
                        .find(|row| row.h == h && row.quantity == "mean_energy")
                        .map(|row| (row.bias, row.bias_se))?,
                    _ => (b.value, b.stderr?),
                };
                Some(work_precision::Measured {
                    h,
                    bias,
                    bias_se,
                    // The spread of the paths' means, scaled to one unit of sampled
                    // path-time in all.
                    unit_se: b.stderr?
                        * (run.paths.mean_energy.len() as f64 * run.sampled_time()).sqrt(),
                    path_steps_per_second: rate,
                })
            })
            .collect()
    }

    /// Speed against error of `E[H]` on one core: every scheme at every step, the exact
    /// solver over its tolerance, the averaged theories; and the least time to 1e-3
    /// and 1e-4 for each.
    fn speed_against_error(
        &self,
        single: &[f64; 7],
        quick: bool,
    ) -> Result<(Vec<work_precision::Point>, Vec<work_precision::Reach>), CliError> {
        let one_core_rate = |scheme: SchemeKind| match scheme {
            SchemeKind::Splitting => single[1],
            SchemeKind::Euler => single[5],
            SchemeKind::SplittingThreePoint => single[6],
        };
        let (mut work, mut reach) = (Vec::new(), Vec::new());
        for l in self.ladders {
            for scheme in SCHEMES {
                let steps = self.measured(l, scheme, one_core_rate(scheme));
                for m in &steps {
                    work.extend(work_precision::curve(scheme.name(), l.r, m));
                }
                reach.extend(work_precision::reach(scheme.name(), l.r, &steps));
            }
            let p = params(l.r)?;
            let tols: &[f64] = if quick {
                &[1e-2, 1e-3]
            } else {
                &[1e-2, 1e-3, 1e-4]
            };
            let exact_points = work_precision::exact_points(&p, tols, l.exact[0])?;
            reach.extend(work_precision::exact_reach(l.r, &exact_points));
            work.extend(exact_points);
            work.extend(work_precision::theory_points(&p, l.exact[0])?);
        }
        Ok((work, reach))
    }

    /// The chain checked against the independent splitting runs at the same steps.
    fn chain_checks(&self) -> String {
        let mut checks = String::from(
            "The chain against the independent splitting runs at the same steps (their \
             standard error only; the chain's is far smaller): E[H] bias, independent against \
             chained, and z.\n\n| r | h | independent | se | chained | z |\n|---|---|---|---|---|---|\n",
        );
        for l in self.ladders {
            for (h, b) in self.plain(l.r, SchemeKind::Splitting, Quantity::MeanEnergy) {
                let chained = l
                    .rows
                    .iter()
                    .find(|row| row.h == h && row.quantity == "mean_energy");
                if let (Some(c), Some(se)) = (chained, b.stderr) {
                    let z = (b.value - c.bias) / se.hypot(c.bias_se);
                    let _ = writeln!(
                        checks,
                        "| {} | {} | {:+.3e} | {:.1e} | {:+.3e} | {:+.2} |",
                        l.r, h, b.value, se, c.bias, z
                    );
                }
            }
        }
        checks.push('\n');
        checks
    }
}

/// Gaussian variates per second from the same generator and ziggurat, on `threads`
/// threads, in the same per-path layout as the ensembles: the floor of any scheme.
fn gaussian_floor(threads: usize, draws: u64) -> f64 {
    let gauss = Ziggurat::new();
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(_) => return f64::NAN,
    };
    let chunks = 64u64;
    let per = draws / chunks;
    let t = Instant::now();
    let total: f64 = pool.install(|| {
        (0..chunks)
            .into_par_iter()
            .map(|i| {
                // The ensembles' generator and lane layout; one accumulator per lane so
                // that no addition chain limits the loop.
                let mut lanes = XoshiroLanes::<{ crate::ensemble::LANES as usize }>::new(1, i * 64);
                let acc =
                    crate::ensemble::sum_normals(&gauss, &mut lanes, per / crate::ensemble::LANES);
                acc.iter().sum::<f64>()
            })
            .collect::<Vec<f64>>()
            .iter()
            .sum()
    });
    std::hint::black_box(total);
    ((per / crate::ensemble::LANES) * crate::ensemble::LANES * chunks) as f64
        / t.elapsed().as_secs_f64()
}

/// The run `vibro simulate` makes with no flags (splitting, `dt = 0.01`, the Figs 1-3
/// model at `r = 0.9`), on 256 paths of 5000 time units each (`--quick`: 500), without
/// burn-in: 1.28e8 path-steps.
fn simulate_defaults(quick: bool) -> Result<EnsembleSpec, CliError> {
    let p = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
    Ok(EnsembleSpec {
        params: p,
        scheme: SchemeKind::Splitting,
        dt: 0.01,
        chatter: Chatter::default(),
        burn: 0.0,
        time: if quick { 500.0 } else { 5000.0 },
        sample_every: ensemble::auto_sample_every(&p, 0.01, if quick { 500.0 } else { 5000.0 }),
        paths: 256,
        path_range: (0, 256),
        seed: 1,
        bins: 100,
        joint_bins: 0,
        impact_speeds: default_speeds(&p)?,
        ranges: Ranges::automatic(&p, 8.0)?,
    })
}

/// Splitting path-steps per second on one thread, on `threads` threads of one ensemble,
/// and in `threads` independent one-thread ensembles run at once. The last is what the
/// machine gives that many copies of the loop side by side (shared caches, clocks, a
/// hypervisor's other guests), so the ensemble's own parallel overhead can be told apart
/// from the hardware's. Best of five, alternated, since timings here drift.
fn parallel_scaling(spec: &EnsembleSpec, threads: usize) -> Result<Value, CliError> {
    let rate = |run: &Ensemble| run.path_steps as f64 / run.wall_seconds;
    let (mut one, mut many, mut side_by_side) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..5 {
        one = one.max(rate(&ensemble::run(spec, 1)?));
        many = many.max(rate(&ensemble::run(spec, threads)?));
        let copies: Vec<Result<Ensemble, CliError>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|_| scope.spawn(|| ensemble::run(spec, 1)))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(CliError::internal("a bench thread panicked")))
                })
                .collect()
        });
        let mut total = 0.0;
        for copy in copies {
            total += rate(&copy?);
        }
        side_by_side = side_by_side.max(total);
    }
    Ok(json!({
        "threads": threads,
        "one_thread": one,
        "ensemble_on_all_threads": many,
        "independent_copies_at_once": side_by_side,
        "efficiency": many / (threads as f64 * one),
        "copies_efficiency": side_by_side / (threads as f64 * one),
        "ensemble_against_copies": many / side_by_side,
    }))
}

fn time_per_call(mut f: impl FnMut() -> f64) -> f64 {
    let mut n = 1u64;
    loop {
        let t = Instant::now();
        let mut acc = 0.0;
        for _ in 0..n {
            acc += f();
        }
        std::hint::black_box(acc);
        let dt = t.elapsed().as_secs_f64();
        if dt > 0.05 {
            return dt / n as f64;
        }
        n *= 4;
    }
}

/// Cost and error of the analytic kernels: T4 and R by quadrature against the closed
/// forms (one G7K15 panel after y = A sin(theta)), and the densities' costs.
fn analytic_costs() -> Result<Value, CliError> {
    let m = Averaged::new(Params::paper_default(), LossModel::Paper)?;
    let h = 0.3;
    let (t4, r) = (m.quarter_period(h)?, m.quarter_area(h)?);
    let (t4q, rq) = m.orbit_by_quadrature(h)?;
    Ok(json!({
        "k_and_e_ns": 1e9 * time_per_call(|| complete_elliptic(0.3, 0.7).map_or(0.0, |v| v.k + v.e)),
        "t4_closed_form_ns": 1e9 * time_per_call(|| m.quarter_period(h).unwrap_or(0.0)),
        "t4_r_quadrature_ns": 1e9 * time_per_call(|| m.orbit_by_quadrature(h).map_or(0.0, |(a, b)| a.value + b.value)),
        "t4_quadrature_rel_diff": ((t4q.value - t4) / t4).abs(),
        "r_quadrature_rel_diff": ((rq.value - r) / r).abs(),
        "pdf_energy_ns": 1e9 * time_per_call(|| m.pdf_energy(0.07).unwrap_or(0.0)),
        "lambda_table_ns": 1e9 * time_per_call(|| m.lambda_at(0.07).unwrap_or(0.0)),
        "lambda_quadrature_ns": 1e9 * time_per_call(|| m.lambda_by_quadrature(0.07).unwrap_or(0.0)),
        "lambda_table_vs_quadrature": (m.lambda_at(0.07)? - m.lambda_by_quadrature(0.07)?).abs(),
        "pdf_displacement_us": 1e6 * time_per_call(|| m.pdf_displacement(0.2).unwrap_or(0.0)),
        "model_construction_us": 1e6 * time_per_call(|| Averaged::new(Params::paper_default(), LossModel::Paper).map_or(0.0, |a| a.ln_normalisation())),
    }))
}

/// The mpmath references the tests use (tests/reference, made by gen_references.py).
const ELLIPTIC_REFERENCE: &str = include_str!("../../../tests/reference/elliptic.txt");
const ORBIT_REFERENCE: &str = include_str!("../../../tests/reference/orbit.txt");
const AVERAGED_REFERENCE: &str = include_str!("../../../tests/reference/averaged.txt");

/// The numeric rows of a reference file (comments and blank lines skipped).
fn reference_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            l.split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect()
        })
        .collect()
}

/// One line of tests/reference/averaged.txt: `name a b_e c_e f_e r loss kind values...`.
struct AveragedLine {
    name: &'static str,
    params: Vec<f64>,
    kind: &'static str,
    values: Vec<f64>,
}

fn averaged_lines() -> Vec<AveragedLine> {
    AVERAGED_REFERENCE
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|l| {
            let w: Vec<&'static str> = l.split_whitespace().collect();
            let number = |t: &&str| t.parse::<f64>().ok();
            (w.len() >= 9).then(|| AveragedLine {
                name: w[0],
                params: w[1..6].iter().filter_map(number).collect(),
                kind: w[7],
                values: w[8..].iter().filter_map(number).collect(),
            })
        })
        .collect()
}

/// Largest relative error of `got` against `want` over the pairs (0 for none).
fn worst(pairs: impl Iterator<Item = (f64, f64)>) -> f64 {
    pairs.fold(0.0, |w, (got, want)| {
        let e = if want == 0.0 {
            got.abs()
        } else {
            ((got - want) / want).abs()
        };
        if e.is_nan() {
            f64::INFINITY
        } else {
            w.max(e)
        }
    })
}

/// How many of the values failed (NaN: the kernel returned an error).
fn failures(pairs: &[(f64, f64)]) -> usize {
    pairs.iter().filter(|p| p.0.is_nan()).count()
}

/// The tolerances swept for the adaptive quadratures.
const TOLERANCES: [f64; 7] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14];

/// Accuracy against cost of each analytic kernel against the mpmath references of the
/// tests: AGM steps for K and E, and the quadrature tolerance (with the integrand
/// evaluations it took) for T4 and R, p(H) and p_X1; each table with the default beside.
fn analytic_accuracy() -> Result<Value, CliError> {
    // K and E: 157 parameters m on [0, 1 - 1e-15].
    let elliptic = reference_rows(ELLIPTIC_REFERENCE);
    let agm_row = |steps: Option<usize>| -> Value {
        let run = |m: f64, m1: f64| match steps {
            Some(n) => complete_elliptic_steps(m, m1, n),
            None => complete_elliptic(m, m1),
        };
        let mut k_pairs = Vec::new();
        let mut e_pairs = Vec::new();
        for row in &elliptic {
            if let Ok(v) = run(row[0], row[1]) {
                k_pairs.push((v.k, row[2]));
                e_pairs.push((v.e, row[3]));
            } else {
                k_pairs.push((f64::NAN, row[2]));
            }
        }
        let ns =
            1e9 * time_per_call(|| {
                elliptic
                    .iter()
                    .map(|r| run(r[0], r[1]).map_or(0.0, |v| v.k + v.e))
                    .sum()
            }) / elliptic.len() as f64;
        json!({
            "steps": steps.map_or(json!("default"), |n| json!(n)),
            "k_error": worst(k_pairs.into_iter()),
            "e_error": worst(e_pairs.into_iter()),
            "ns": ns,
        })
    };
    let mut agm: Vec<Value> = (1..=6).map(|n| agm_row(Some(n))).collect();
    agm.push(agm_row(None));

    // T4 and R: 136 energies on four models, from 1e-8 to far beyond the linear range.
    let orbit = reference_rows(ORBIT_REFERENCE);
    let mut models = Vec::new();
    for row in &orbit {
        models.push(Averaged::new(
            Params::new(row[0], 0.01, row[1], 0.1, 0.9, 1.0)?,
            LossModel::Paper,
        )?);
    }
    let orbit_row = |tol: Option<f64>| -> Value {
        let mut evaluations = 0u64;
        let mut t_pairs = Vec::new();
        let mut r_pairs = Vec::new();
        let eval = |m: &Averaged, h: f64, count: &mut u64| -> Option<(f64, f64)> {
            match tol {
                Some(t) => m
                    .orbit_by_quadrature_to(h, t, count)
                    .ok()
                    .map(|(a, b)| (a.value, b.value)),
                None => Some((m.quarter_period(h).ok()?, m.quarter_area(h).ok()?)),
            }
        };
        for (m, row) in models.iter().zip(&orbit) {
            let (t4, r) = eval(m, row[2], &mut evaluations).unwrap_or((f64::NAN, f64::NAN));
            t_pairs.push((t4, row[3]));
            r_pairs.push((r, row[4]));
        }
        let ns =
            1e9 * time_per_call(|| {
                models
                    .iter()
                    .zip(&orbit)
                    .map(|(m, row)| eval(m, row[2], &mut 0).map_or(0.0, |(a, b)| a + b))
                    .sum()
            }) / orbit.len() as f64;
        json!({
            "tolerance": tol.map_or(json!("closed forms (default)"), |t| json!(t)),
            "failed": failures(&t_pairs).max(failures(&r_pairs)),
            "evaluations": evaluations as f64 / orbit.len() as f64,
            "t4_error": worst(t_pairs.into_iter()),
            "r_error": worst(r_pairs.into_iter()),
            "ns": ns,
        })
    };
    let mut orbit_rows: Vec<Value> = TOLERANCES.iter().map(|&t| orbit_row(Some(t))).collect();
    orbit_rows.push(orbit_row(None));

    // p(H) and p_X1: the four models of tests/averaged.rs with the paper's loss.
    let lines = averaged_lines();
    let mut densities = Vec::new();
    for name in ["default", "fig4", "impact_only", "stiff"] {
        let Some(first) = lines.iter().find(|l| l.name == name && l.params.len() == 5) else {
            continue;
        };
        let p = &first.params;
        let model = Averaged::new(
            Params::new(p[0], p[1], p[2], p[3], p[4], 1.0)?,
            LossModel::Paper,
        )?;
        let points = |kind: &str| -> Vec<(f64, f64)> {
            lines
                .iter()
                .filter(|l| l.name == name && l.kind == kind && l.values.len() == 2)
                .map(|l| (l.values[0], l.values[1]))
                .collect()
        };
        densities.push((model, points("energy"), points("displacement")));
    }
    let energy_points: Vec<(&Averaged, f64, f64)> = densities
        .iter()
        .flat_map(|(m, e, _)| e.iter().map(move |&(h, want)| (m, h, want)))
        .collect();
    let displacement_points: Vec<(&Averaged, f64, f64)> = densities
        .iter()
        .flat_map(|(m, _, d)| d.iter().map(move |&(x, want)| (m, x, want)))
        .collect();
    let energy_row = |tol: Option<f64>| -> Value {
        let mut row = sweep(&energy_points, |m, h, evaluations| match tol {
            Some(t) => m
                .lambda_by_quadrature_to(h, t, evaluations)
                .map_or(f64::NAN, |l| (-m.ln_normalisation() - l).exp()),
            None => m.pdf_energy(h).unwrap_or(f64::NAN),
        });
        row["tolerance"] = tol.map_or(json!("Chebyshev table (default)"), |t| json!(t));
        row
    };
    let mut energy_rows: Vec<Value> = TOLERANCES.iter().map(|&t| energy_row(Some(t))).collect();
    energy_rows.push(energy_row(None));
    let displacement_row = |tol: f64| -> Value {
        let mut row = sweep(&displacement_points, |m, x, evaluations| {
            m.pdf_displacement_to(x, tol, evaluations)
                .unwrap_or(f64::NAN)
        });
        row["tolerance"] = json!(tol);
        row["default"] = json!(tol == Averaged::MARGINAL_TOLERANCE);
        row
    };
    let mut tolerances = TOLERANCES.to_vec();
    tolerances.push(Averaged::MARGINAL_TOLERANCE);
    tolerances.sort_by(|a, b| b.total_cmp(a));
    let displacement_rows: Vec<Value> = tolerances.iter().map(|&t| displacement_row(t)).collect();
    Ok(json!({
        "k_and_e": agm,
        "t4_and_r": orbit_rows,
        "pdf_energy": energy_rows,
        "pdf_displacement": displacement_rows,
    }))
}

/// `kernel` (model, argument, evaluation counter) at every `(model, argument, mpmath
/// value)` of `points`: the largest relative error, the failures, the integrand
/// evaluations and the time per value.
fn sweep(
    points: &[(&Averaged, f64, f64)],
    kernel: impl Fn(&Averaged, f64, &mut u64) -> f64,
) -> Value {
    let mut evaluations = 0u64;
    let pairs: Vec<(f64, f64)> = points
        .iter()
        .map(|&(m, x, want)| (kernel(m, x, &mut evaluations), want))
        .collect();
    let per_value = points.len().max(1) as f64;
    let seconds = time_per_call(|| points.iter().map(|&(m, x, _)| kernel(m, x, &mut 0)).sum());
    json!({
        "failed": failures(&pairs),
        "evaluations": evaluations as f64 / per_value,
        "error": worst(pairs.into_iter()),
        "ns": 1e9 * seconds / per_value,
    })
}

/// The markdown of [`analytic_accuracy`]'s tables.
fn accuracy_tables(s: &mut String, acc: &Value) {
    let rows = |key: &str| acc[key].as_array().cloned().unwrap_or_default();
    // Mean integrand evaluations per value.
    let evaluations = |r: &Value| match r["evaluations"].as_f64() {
        Some(0.0) => "0".to_string(),
        Some(n) => format!("{n:.1}"),
        None => "-".into(),
    };
    // An error over values of which some failed: say how many.
    let error = |r: &Value, key: &str| match r["failed"].as_u64() {
        Some(n) if n > 0 => format!("{n} not converged"),
        _ => fmt(&r[key]),
    };
    let setting = |v: &Value| match v.as_str() {
        Some(text) => text.to_string(),
        None => fmt(v),
    };
    let _ = writeln!(
        s,
        "\n## The analytic path: accuracy against cost\n\n\
         Largest relative error against the mpmath references of the tests \
         (tests/reference, `gen_references.py`), and the time per value.\n\n\
         K and E, 157 parameters `m` on `[0, 1 - 1e-15]`:\n\n\
         | AGM steps | K error | E error | ns per (K, E) |\n|---|---|---|---|"
    );
    for r in rows("k_and_e") {
        let steps = match r["steps"].as_u64() {
            Some(n) => n.to_string(),
            None => "default: to `(a - b)/2 < 1e-4 a`, then a series".into(),
        };
        let _ = writeln!(
            s,
            "| {steps} | {} | {} | {} |",
            fmt(&r["k_error"]),
            fmt(&r["e_error"]),
            fmt(&r["ns"])
        );
    }
    let _ = writeln!(
        s,
        "\nT4 and R, 136 energies on four models (`c_e/a` from `1e-6` to 100, `H` from \
         `1e-8` to far past the linear range), adaptive G7K15:\n\n\
         | tolerance | evaluations | T4 error | R error | ns per (T4, R) |\n|---|---|---|---|---|"
    );
    for r in rows("t4_and_r") {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            setting(&r["tolerance"]),
            evaluations(&r),
            error(&r, "t4_error"),
            error(&r, "r_error"),
            fmt(&r["ns"])
        );
    }
    let _ = writeln!(
        s,
        "\np(H), 24 energies on the four models of tests/averaged.rs, the inner integral of \
         lambda by adaptive G10K21:\n\n\
         | tolerance | evaluations | error | ns per value |\n|---|---|---|---|"
    );
    for r in rows("pdf_energy") {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            setting(&r["tolerance"]),
            evaluations(&r),
            error(&r, "error"),
            fmt(&r["ns"])
        );
    }
    let _ = writeln!(
        s,
        "\np_X1, 20 displacements on the same models, adaptive G10K21 (each evaluation \
         one lambda from the table):\n\n\
         | tolerance | evaluations | error | us per value |\n|---|---|---|---|"
    );
    for r in rows("pdf_displacement") {
        let tol = if r["default"].as_bool() == Some(true) {
            format!("{} (default)", fmt(&r["tolerance"]))
        } else {
            fmt(&r["tolerance"])
        };
        let us = r["ns"]
            .as_f64()
            .map(|ns| json!(ns / 1e3))
            .unwrap_or(Value::Null);
        let _ = writeln!(
            s,
            "| {tol} | {} | {} | {} |",
            evaluations(&r),
            error(&r, "error"),
            fmt(&us)
        );
    }
}

fn fmt(v: &Value) -> String {
    match v.as_f64() {
        Some(x) if x.abs() >= 1e-3 && x.abs() < 1e5 => format!("{x:.4}"),
        Some(x) => format!("{x:.2e}"),
        None => "-".into(),
    }
}

fn markdown(v: &Value, sections: &str) -> String {
    let mut s = format!(
        "# vibro bench: speed against error\n\n{}\n\n",
        crate::output::provenance()
    );
    let _ = writeln!(
        s,
        "vibro {}{}. {}.\n",
        v["version"].as_str().unwrap_or(""),
        if v["quick"].as_bool() == Some(true) {
            ", quick run (a tenth of the budget)"
        } else {
            ""
        },
        v["setting"].as_str().unwrap_or("")
    );
    let floor1 = v["gaussian_floor"]["one_core"].as_f64().unwrap_or(f64::NAN);
    let single = |k: &str| v["single_core"][k].as_f64().unwrap_or(f64::NAN);
    let split1 = single("splitting");
    let euler1 = single("euler");
    let three1 = single("splitting-3pt");
    let _ = writeln!(
        s,
        "## Throughput\n\n| | one core | all cores |\n|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| Gaussian variates only (the floor) | {:.3e}/s | {:.3e}/s |",
        floor1,
        v["gaussian_floor"]["all_cores"]
            .as_f64()
            .unwrap_or(f64::NAN)
    );
    let _ = writeln!(s, "| splitting path-steps (all histograms on, a sample every 4th step as on the ladder) | {:.3e}/s ({:.0} % of the floor) | see ladder |", split1, 100.0 * split1 / floor1);
    let split_default = single("splitting_default_sampling");
    let _ = writeln!(
        s,
        "| splitting path-steps (all histograms on, a sample every {} steps as `vibro simulate` samples by default) | {:.3e}/s ({:.0} % of the floor) | |",
        v["single_core"]["default_sample_every"],
        split_default,
        100.0 * split_default / floor1
    );
    let replayed = single("splitting_replayed_variates");
    let _ = writeln!(
        s,
        "| splitting path-steps with the variates replayed from a table drawn in advance (the step, impact tally and sampling alone, sampled as the row above) | {:.3e}/s | |",
        replayed
    );
    let unsampled = single("splitting_replayed_variates_unsampled");
    let _ = writeln!(
        s,
        "| the same without sampling (the step and impact tally alone) | {:.3e}/s | |",
        unsampled
    );
    let _ = writeln!(s, "| splitting-3pt path-steps (three-point increments) | {:.3e}/s ({:.0} % of the floor) | see ladder |", three1, 100.0 * three1 / floor1);
    let _ = writeln!(
        s,
        "| euler path-steps | {:.3e}/s ({:.0} % of the floor) | see ladder |\n",
        euler1,
        100.0 * euler1 / floor1
    );
    // Where a path-step's time goes: 70 % of the floor leaves 1/0.7 - 1 = 0.43 of a
    // variate's time for everything but the variate.
    let ns = |rate: f64| 1e9 / rate;
    let budget = 1.0 / 0.7 - 1.0;
    let _ = writeln!(
        s,
        "Single-core figures are the best of five alternated runs. Per path-step, sampled as `vibro simulate` samples: its variate takes {:.2} ns; the step and impact tally {:.2} ns ({:.2} of a variate) and the sampling {:.2} ns more ({:.2}), measured alone; all in one loop {:.2} ns. Splitting at 70 % of the floor would leave {:.2} ns ({:.2} of a variate) for everything but the variate.\n",
        ns(floor1),
        ns(unsampled),
        floor1 / unsampled,
        ns(replayed) - ns(unsampled),
        (ns(replayed) - ns(unsampled)) / ns(floor1),
        ns(split_default),
        ns(floor1) * budget,
        budget
    );
    parallel_markdown(&mut s, v);
    s.push_str(sections);
    analytic_markdown(&mut s, v);
    accuracy_tables(&mut s, &v["analytic_accuracy"]);
    let _ = writeln!(
        s,
        "\nTotal: {:.1} s.",
        v["total_wall_seconds"].as_f64().unwrap_or(0.0)
    );
    s
}

/// The parallel scaling and the independent runs' table.
fn parallel_markdown(s: &mut String, v: &Value) {
    let sc = &v["parallel_scaling"];
    let num = |k: &str| sc[k].as_f64().unwrap_or(f64::NAN);
    let _ = writeln!(
        *s,
        "## Parallel scaling (`vibro simulate` defaults: splitting, r = 0.9, eps = 0.01, dt = 0.01, 256 paths, histograms on; best of five)\n\n| | path-steps/s | efficiency |\n|---|---|---|\n| one thread | {:.3e} | |\n| one ensemble on {} threads | {:.3e} | {:.0} % |\n| {} independent one-thread ensembles at once (the machine's share for {} copies) | {:.3e} | {:.0} % |\n\nThe ensemble reaches {:.0} % of what {} independent copies of the loop get side by side on this machine.\n",
        num("one_thread"),
        sc["threads"],
        num("ensemble_on_all_threads"),
        100.0 * num("efficiency"),
        sc["threads"],
        sc["threads"],
        num("independent_copies_at_once"),
        100.0 * num("copies_efficiency"),
        100.0 * num("ensemble_against_copies"),
        sc["threads"],
    );
    let _ = writeln!(*s, "## Independent runs: relative bias of the mean energy and impact rate, with the standard error beside it\n\n| r | scheme | dt | E[H] bias | se | rate bias | se | L1 p(H) | L1 p_X1 | path-steps/s (all cores) |\n|---|---|---|---|---|---|---|---|---|---|");
    for row in v["runs"].as_array().into_iter().flatten() {
        if let Some(msg) = row.get("unstable") {
            let _ = writeln!(
                *s,
                "| {} | {} | {} | unstable: {} | | | | | | |",
                row["r"],
                row["scheme"].as_str().unwrap_or(""),
                row["dt"],
                msg.as_str().unwrap_or("")
            );
            continue;
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            row["r"],
            row["scheme"].as_str().unwrap_or(""),
            row["dt"],
            fmt(&row["mean_energy"]["bias"]),
            fmt(&row["mean_energy"]["stderr"]),
            fmt(&row["impact_rate"]["bias"]),
            fmt(&row["impact_rate"]["stderr"]),
            fmt(&row["l1_energy"]),
            fmt(&row["l1_displacement"]),
            fmt(&row["path_steps_per_second"]),
        );
    }
    let _ = writeln!(*s, "\nEvery bias is against the exact stationary law of the impacting system (`--theory exact`; E[H] to 1e-5, the total impact rate as its limit in depth). Independent runs resolve a bias only above about twice their standard error (about 1e-3 of E[H] here); the coupled ladder below resolves the splitting scheme's to 1e-5. L1 at r < 1 is against the finest splitting histogram (its statistical noise included).\n");
}

/// The analytic path's costs.
fn analytic_markdown(s: &mut String, v: &Value) {
    let a = &v["analytic"];
    let _ = writeln!(
        *s,
        "\n## The analytic path (paper default)\n\n| quantity | cost | error |\n|---|---|---|"
    );
    let _ = writeln!(
        *s,
        "| K and E (one AGM) | {} ns | within 2 ulp of mpmath (tests) |",
        fmt(&a["k_and_e_ns"])
    );
    let _ = writeln!(
        *s,
        "| T4 closed form | {} ns | reference |",
        fmt(&a["t4_closed_form_ns"])
    );
    let _ = writeln!(
        *s,
        "| T4 and R by adaptive G7K15 | {} ns | {} and {} relative to the closed forms |",
        fmt(&a["t4_r_quadrature_ns"]),
        fmt(&a["t4_quadrature_rel_diff"]),
        fmt(&a["r_quadrature_rel_diff"])
    );
    let _ = writeln!(
        *s,
        "| lambda(H), Chebyshev table | {} ns | {} from the quadrature |",
        fmt(&a["lambda_table_ns"]),
        fmt(&a["lambda_table_vs_quadrature"])
    );
    let _ = writeln!(
        *s,
        "| lambda(H), adaptive quadrature | {} ns | reference |",
        fmt(&a["lambda_quadrature_ns"])
    );
    let _ = writeln!(
        *s,
        "| p(H) | {} ns | 1e-10 (tests, mpmath) |",
        fmt(&a["pdf_energy_ns"])
    );
    let _ = writeln!(
        *s,
        "| p_X1(x1) | {} us | 1e-10 (tests, mpmath) |",
        fmt(&a["pdf_displacement_us"])
    );
    let _ = writeln!(
        *s,
        "| Averaged::new | {} us | - |",
        fmt(&a["model_construction_us"])
    );
}
