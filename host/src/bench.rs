//! `vibro bench`: speed against error for every scheme and step, the Gaussian-only
//! floor, and the analytic path's cost; writes bench.md, bench.json and bench.svg.
//!
//! The Monte Carlo is judged where its error can be resolved: a fast-relaxing setting
//! (`a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6`, relaxation time about 4) at `r = 1`
//! against the exact Gibbs law, and at `r = 0.9`, `0.5` against a reference (the
//! splitting scheme at the two smallest steps, Richardson-extrapolated to `h = 0`).

use crate::cli::BenchArgs;
use crate::compare::{bin_probabilities, bin_shares, distances};
use crate::ensemble::{self, Ensemble, EnsembleSpec, Ranges, SchemeKind};
use crate::error::CliError;
use crate::impact_speeds::default_speeds;
use crate::output::write_atomic;
use crate::simulate::threads_default;
use plotters::prelude::*;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::time::Instant;
use vibro_core::sim::{Chatter, XoshiroLanes, Ziggurat};
use vibro_core::special::{complete_elliptic, complete_elliptic_steps};
use vibro_core::{Averaged, LossModel, Params};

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
    let ladder: Vec<f64> = if args.quick {
        vec![0.2, 0.1, 0.05]
    } else {
        vec![0.2, 0.1, 0.05, 0.025, 0.0125]
    };
    // Path-time per rung: the same statistical error for every step size.
    let path_time = if args.quick { 1e6 } else { 1e7 };
    let started = Instant::now();

    // 1. The Gaussian-only floor (single-core figures below, beside the schemes').
    let floor_all = gaussian_floor(threads, 4e8 as u64 / if args.quick { 10 } else { 1 });

    // 2. The ladder.
    let mut rungs = Vec::new();
    for &r in &[1.0, 0.9, 0.5] {
        for scheme in SCHEMES {
            for &dt in &ladder {
                let s = spec(r, scheme, dt, path_time)?;
                match ensemble::run(&s, threads) {
                    Ok(run) => rungs.push(Rung {
                        scheme,
                        r,
                        dt,
                        run: Some(run),
                        error: None,
                    }),
                    Err(e) => rungs.push(Rung {
                        scheme,
                        r,
                        dt,
                        run: None,
                        error: Some(e.message),
                    }),
                }
            }
        }
    }
    // Single-core throughput: the floor, each scheme, and splitting with its variates
    // replayed from a table (the step and its bookkeeping alone), alternated and best
    // of five, since this machine's speed drifts between runs.
    let single_spec = |scheme| spec(0.9, scheme, 0.05, path_time / 8.0);
    // The splitting run sampled as `vibro simulate` samples by default.
    let default_spec = {
        let mut sp = single_spec(SchemeKind::Splitting)?;
        sp.sample_every = ensemble::auto_sample_every(&sp.params, sp.dt, sp.time);
        sp
    };
    // And sampled once at the end only: the step and the impact tally alone.
    let unsampled_spec = {
        let mut sp = default_spec.clone();
        sp.sample_every = (sp.time / sp.dt).round() as u64;
        sp
    };
    let rate = |sp: &EnsembleSpec| -> Result<f64, CliError> {
        let run = ensemble::run(sp, 1)?;
        Ok(run.path_steps as f64 / run.wall_seconds)
    };
    let floor_draws = 4e7 as u64 / if args.quick { 10 } else { 1 };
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
    let [floor_1, single, single_default, replayed_default, replayed_unsampled, single_euler, single_three_point] =
        best;
    let scaling = parallel_scaling(&simulate_defaults(args.quick)?, threads)?;

    // 3. References: exact at r = 1; Richardson (order 2) from splitting's two finest steps.
    let exact = Averaged::new(params(1.0)?, LossModel::Paper)?;
    let exact_m = exact.moments()?;
    let (h1, h2) = (ladder[ladder.len() - 2], ladder[ladder.len() - 1]);
    let reference = |r: f64, pick: &dyn Fn(&Ensemble) -> f64| -> Option<f64> {
        let find = |h: f64| {
            rungs
                .iter()
                .find(|g| g.r == r && g.scheme == SchemeKind::Splitting && g.dt == h)?
                .run
                .as_ref()
                .map(pick)
        };
        let (a, b) = (find(h1)?, find(h2)?);
        let ratio = (h1 / h2).powi(2);
        Some((ratio * b - a) / (ratio - 1.0))
    };

    let mut rows = Vec::new();
    for g in &rungs {
        let Some(run) = &g.run else {
            rows.push(
                json!({ "scheme": g.scheme.name(), "r": g.r, "dt": g.dt, "unstable": g.error }),
            );
            continue;
        };
        let me = run.mean_energy();
        let rate = run.impact_rate();
        let (ref_e, ref_rate) = if g.r == 1.0 {
            (exact_m.mean_energy, exact_m.impact_rate)
        } else {
            (
                reference(g.r, &|e| e.mean_energy().value).unwrap_or(f64::NAN),
                reference(g.r, &|e| e.impact_rate().value).unwrap_or(f64::NAN),
            )
        };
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
                .find(|x| x.r == g.r && x.scheme == SchemeKind::Splitting && x.dt == h2)
                .and_then(|x| x.run.as_ref());
            match finest {
                Some(f) if f.spec.dt != g.dt || g.scheme != SchemeKind::Splitting => {
                    let probs = bin_shares::<{ ensemble::MAX_BINS }>;
                    (
                        Some(distances(&run.histograms.energy, &probs(&f.histograms.energy)).l1),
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

    // 4. Weak orders, times to 1 % and 0.1 %.
    let finest_step = ladder.iter().copied().fold(f64::INFINITY, f64::min);
    let mut orders = Vec::new();
    let mut reach = Vec::new();
    for &r in &[1.0, 0.9, 0.5] {
        for scheme in SCHEMES {
            // At r < 1 the reference is built from splitting's own two finest steps.
            let independent = r == 1.0 || scheme != SchemeKind::Splitting;
            let pts: Vec<(f64, f64, f64, f64)> = rows
                .iter()
                .filter(|v| {
                    v["scheme"] == scheme.name() && v["r"] == r && v.get("mean_energy").is_some()
                })
                .map(|v| {
                    (
                        v["dt"].as_f64().unwrap_or(0.0),
                        v["mean_energy"]["bias"].as_f64().unwrap_or(f64::NAN),
                        v["mean_energy"]["stderr"].as_f64().unwrap_or(f64::NAN),
                        v["path_steps_per_second"].as_f64().unwrap_or(f64::NAN),
                    )
                })
                .collect();
            // Resolved biases only (|bias| > 2 se), and not the reference's own steps at r < 1.
            let fit: Vec<(f64, f64)> = pts
                .iter()
                .filter(|(h, b, se, _)| {
                    b.abs() > 2.0 * se && (independent || (*h != h1 && *h != h2))
                })
                .map(|(h, b, _, _)| (h.ln(), b.abs().ln()))
                .collect();
            let order = slope(&fit);
            orders.push(json!({ "scheme": scheme.name(), "r": r, "weak_order": order, "points": fit.len() }));
            for target in [0.01, 0.001] {
                // Largest step whose bias (or 3 se where unresolved) is below half the target,
                // then the path-time for 2 se = target / 2 at that step's throughput.
                let best = pts
                    .iter()
                    .filter(|(h, b, se, _)| {
                        b.is_finite()
                            && b.abs().max(3.0 * se) < 0.5 * target
                            && (independent || *h != h2)
                    })
                    .map(|&(h, _, se, speed)| {
                        let needed = path_time * (se / (0.25 * target)).powi(2);
                        (h, needed / h / speed)
                    })
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                // Not reached on the ladder: project from the fitted order, |bias| =
                // C h^p through the finest resolved point, to the step whose bias is
                // half the target, at the finest rung's throughput and standard error.
                // Only with a plausible order, and not more than a hundredfold below
                // the ladder's finest step.
                let projected = match (best, order) {
                    (None, Some(p)) if (0.5..=4.0).contains(&p) && fit.len() >= 2 => {
                        let resolved = pts.iter().filter(|(h, b, se, _)| {
                            b.abs() > 2.0 * se && (independent || (*h != h1 && *h != h2))
                        });
                        let finest = resolved.min_by(|a, b| a.0.total_cmp(&b.0));
                        let last = pts
                            .iter()
                            .filter(|q| q.3.is_finite())
                            .min_by(|a, b| a.0.total_cmp(&b.0));
                        match (finest, last) {
                            (Some(&(h, b, _, _)), Some(&(_, _, se, speed))) => {
                                let step = (h * (0.5 * target / b.abs()).powf(1.0 / p)).min(h);
                                let needed = path_time * (se / (0.25 * target)).powi(2);
                                (step >= 0.01 * finest_step).then(|| (step, needed / step / speed))
                            }
                            _ => None,
                        }
                    }
                    _ => None,
                };
                let finer = |step: f64| {
                    if step * 1.5 <= finest_step {
                        format!(
                            "projected, {:.0}x below the finest rung",
                            finest_step / step
                        )
                    } else {
                        "projected".to_string()
                    }
                };
                let (dt, wall, how) = match (best, projected) {
                    (Some(b), _) => (Some(b.0), Some(b.1), "measured".to_string()),
                    (None, Some(q)) => (Some(q.0), Some(q.1), finer(q.0)),
                    (None, None) => (None, None, "not reached".to_string()),
                };
                reach.push(json!({ "scheme": scheme.name(), "r": r, "target": target, "dt": dt, "wall_seconds": wall, "how": how }));
            }
        }
    }

    // 5. The analytic path.
    let analytic = analytic_costs()?;
    let accuracy = analytic_accuracy()?;

    let value = json!({
        "machine": format!("{} threads ({} cores available)", threads, threads),
        "quick": args.quick,
        "setting": "a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6 (eps = 1); r = 1 exact, r = 0.9 and 0.5 against a Richardson reference",
        "gaussian_floor": { "one_core": floor_1, "all_cores": floor_all },
        "single_core": {
            "splitting": single,
            "splitting_default_sampling": single_default,
            "splitting_replayed_variates": replayed_default,
            "splitting_replayed_variates_unsampled": replayed_unsampled,
            "default_sample_every": default_spec.sample_every,
            "euler": single_euler,
            "splitting-3pt": single_three_point,
        },
        "parallel_scaling": scaling,
        "ladder": rows,
        "weak_orders": orders,
        "time_to_error": reach,
        "analytic": analytic,
        "analytic_accuracy": accuracy,
        "total_wall_seconds": started.elapsed().as_secs_f64(),
        "version": env!("CARGO_PKG_VERSION"),
    });
    write_atomic(&args.out.join("bench.json"), &format!("{value}\n"))?;
    let md = markdown(&value);
    write_atomic(&args.out.join("bench.md"), &md)?;
    plot(&args.out.join("bench.svg"), &value)?;
    let exact = crate::bench_exact::run(&args.out, args.quick)?;
    Ok(format!("{md}\n{exact}"))
}

fn slope(points: &[(f64, f64)]) -> Option<f64> {
    if points.len() < 2 {
        return None;
    }
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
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
const ELLIPTIC_REFERENCE: &str = include_str!("../../tests/reference/elliptic.txt");
const ORBIT_REFERENCE: &str = include_str!("../../tests/reference/orbit.txt");
const AVERAGED_REFERENCE: &str = include_str!("../../tests/reference/averaged.txt");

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

fn markdown(v: &Value) -> String {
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
    let sc = &v["parallel_scaling"];
    let num = |k: &str| sc[k].as_f64().unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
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
    let _ = writeln!(s, "## The ladder: relative bias of the mean energy and impact rate, with the standard error beside it\n\n| r | scheme | dt | E[H] bias | se | rate bias | se | L1 p(H) | L1 p_X1 | path-steps/s (all cores) |\n|---|---|---|---|---|---|---|---|---|---|");
    for row in v["ladder"].as_array().into_iter().flatten() {
        if let Some(msg) = row.get("unstable") {
            let _ = writeln!(
                s,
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
    let _ = writeln!(s, "\nAt r < 1 the reference is the splitting scheme itself, extrapolated from its two finest steps, so those two rows are not independent checks. L1 at r < 1 is against the finest splitting histogram (its statistical noise included).\n\n## Fitted weak order (mean energy, biases above 2 se only)\n\n| r | scheme | order | points |\n|---|---|---|---|");
    for o in v["weak_orders"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            o["r"],
            o["scheme"].as_str().unwrap_or(""),
            fmt(&o["weak_order"]),
            o["points"]
        );
    }
    let _ = writeln!(
        s,
        "\n## Wall time to reach a relative error of the mean energy (all cores)\n\n\
         Measured: the largest rung whose bias (or 3 se where unresolved) is under half the \
         target, run long enough for 2 se to be a quarter of it. Projected, where no rung \
         resolves that: the step from the fitted order through the finest resolved bias, \
         at the finest rung's speed and standard error.\n\n\
         | r | scheme | target | step | wall time | how |\n|---|---|---|---|---|---|"
    );
    for t in v["time_to_error"].as_array().into_iter().flatten() {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            t["r"],
            t["scheme"].as_str().unwrap_or(""),
            t["target"],
            fmt(&t["dt"]),
            t["wall_seconds"]
                .as_f64()
                .map_or("-".into(), |w| format!("{w:.3} s")),
            t["how"].as_str().unwrap_or("not reached")
        );
    }
    let a = &v["analytic"];
    let _ = writeln!(
        s,
        "\n## The analytic path (paper default)\n\n| quantity | cost | error |\n|---|---|---|"
    );
    let _ = writeln!(
        s,
        "| K and E (one AGM) | {} ns | within 2 ulp of mpmath (tests) |",
        fmt(&a["k_and_e_ns"])
    );
    let _ = writeln!(
        s,
        "| T4 closed form | {} ns | reference |",
        fmt(&a["t4_closed_form_ns"])
    );
    let _ = writeln!(
        s,
        "| T4 and R by adaptive G7K15 | {} ns | {} and {} relative to the closed forms |",
        fmt(&a["t4_r_quadrature_ns"]),
        fmt(&a["t4_quadrature_rel_diff"]),
        fmt(&a["r_quadrature_rel_diff"])
    );
    let _ = writeln!(
        s,
        "| lambda(H), Chebyshev table | {} ns | {} from the quadrature |",
        fmt(&a["lambda_table_ns"]),
        fmt(&a["lambda_table_vs_quadrature"])
    );
    let _ = writeln!(
        s,
        "| lambda(H), adaptive quadrature | {} ns | reference |",
        fmt(&a["lambda_quadrature_ns"])
    );
    let _ = writeln!(
        s,
        "| p(H) | {} ns | 1e-10 (tests, mpmath) |",
        fmt(&a["pdf_energy_ns"])
    );
    let _ = writeln!(
        s,
        "| p_X1(x1) | {} us | 1e-10 (tests, mpmath) |",
        fmt(&a["pdf_displacement_us"])
    );
    let _ = writeln!(
        s,
        "| Averaged::new | {} us | - |",
        fmt(&a["model_construction_us"])
    );
    accuracy_tables(&mut s, &v["analytic_accuracy"]);
    let _ = writeln!(
        s,
        "\nTotal: {:.1} s.",
        v["total_wall_seconds"].as_f64().unwrap_or(0.0)
    );
    s
}

fn plot(path: &std::path::Path, v: &Value) -> Result<(), CliError> {
    let err = |e: &dyn std::fmt::Display| CliError::internal(format!("cannot draw bench.svg: {e}"));
    let root = SVGBackend::new(path, (820, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Error of the mean energy against cost (path-steps per unit of path-time = 1/dt)",
            ("sans-serif", 17),
        )
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(
            // Ticks at the ladder's rungs (1/h for h = 0.2 ... 0.0125), which the
            // default log ticks crowded into overlapping labels at the right.
            (4.0..100.0f64)
                .log_scale()
                .with_key_points(vec![5.0, 10.0, 20.0, 40.0, 80.0]),
            (1e-4..1.0f64).log_scale(),
        )
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("steps per unit model time (1/dt)")
        .x_label_formatter(&|steps| format!("{steps:.0}"))
        .y_desc("|relative bias| of E[H], floored at 2 standard errors")
        .axis_desc_style(("sans-serif", 14))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(|e| err(&e))?;
    let colours = [
        RGBColor(0, 114, 178),
        RGBColor(0, 158, 115),
        RGBColor(213, 94, 0),
    ];
    let marks = [1.0, 0.9, 0.5];
    for (k, scheme) in SCHEMES.iter().map(|s| s.name()).enumerate() {
        for (j, r) in marks.iter().enumerate() {
            let pts: Vec<(f64, f64)> = v["ladder"]
                .as_array()
                .into_iter()
                .flatten()
                .filter(|row| {
                    row["scheme"] == scheme && row["r"] == *r && row.get("mean_energy").is_some()
                })
                .map(|row| {
                    let b = row["mean_energy"]["bias"]
                        .as_f64()
                        .unwrap_or(f64::NAN)
                        .abs();
                    let se = row["mean_energy"]["stderr"].as_f64().unwrap_or(f64::NAN);
                    (
                        1.0 / row["dt"].as_f64().unwrap_or(1.0),
                        b.max(2.0 * se).clamp(1e-5, 1.0),
                    )
                })
                .collect();
            let colour = colours[k].mix(1.0 - 0.3 * j as f64);
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(format!("{scheme}, r = {r}"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(|e| err(&e))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}
