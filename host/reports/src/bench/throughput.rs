//! `vibro bench`, throughput: the Gaussian-only floor, every scheme's single-core
//! path-steps per second, and the parallel scaling of `vibro simulate`'s defaults.

use super::{spec, Budget};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;
use vibro::engine::{self, EngineError, Ensemble, EnsembleSpec, Sampling, SchemeKind};
use vibro::Error;
use vibro_core::sim::{XoshiroLanes, Ziggurat};
use vibro_core::Params;

/// Gaussian variates per second: the floor of any scheme.
#[derive(Debug, Clone, Serialize)]
pub struct GaussianFloor {
    pub one_core: f64,
    pub all_cores: f64,
}

/// Single-core path-steps per second, each the best of five alternated runs.
#[derive(Debug, Clone, Serialize)]
pub struct SingleCore {
    /// Splitting, a sample every 4th step as on the bench's runs.
    pub splitting: f64,
    /// Splitting sampled as `vibro simulate` samples by default.
    pub splitting_default_sampling: f64,
    /// Splitting with its variates replayed from a table drawn in advance.
    pub splitting_replayed_variates: f64,
    /// The same without sampling: the step and its impact tally alone.
    pub splitting_replayed_variates_unsampled: f64,
    pub default_sample_every: u64,
    pub euler: f64,
    #[serde(rename = "splitting-3pt")]
    pub splitting_three_point: f64,
}

impl SingleCore {
    /// The rate of `scheme` as the bench's runs sample it.
    pub fn rate(&self, scheme: SchemeKind) -> f64 {
        match scheme {
            SchemeKind::Splitting => self.splitting,
            SchemeKind::Euler => self.euler,
            SchemeKind::SplittingThreePoint => self.splitting_three_point,
        }
    }
}

/// Splitting path-steps per second on one thread, on all threads of one ensemble, and
/// in as many independent one-thread ensembles run at once.
#[derive(Debug, Clone, Serialize)]
pub struct ParallelScaling {
    pub threads: usize,
    pub one_thread: f64,
    pub ensemble_on_all_threads: f64,
    pub independent_copies_at_once: f64,
    pub efficiency: f64,
    pub copies_efficiency: f64,
    pub ensemble_against_copies: f64,
}

/// `vibro simulate`'s defaults on one core computing `E[H]` alone against the full
/// output (`--outputs mean_energy` against none), best of five alternated runs each.
#[derive(Debug, Clone, Serialize)]
pub struct OutputsSpeed {
    /// Path-steps per second with every output, and with `E[H]` alone.
    pub full: f64,
    pub mean_energy_only: f64,
    pub speedup: f64,
    pub target: f64,
    pub met: bool,
    /// Whether `E[H]` and its standard error are bit for bit the full run's.
    pub identical: bool,
}

/// `E[H]` alone against every output on `spec`, one core, alternated.
pub fn outputs_speed(spec: &EnsembleSpec) -> Result<OutputsSpeed, Error> {
    let (mut full, mut alone) = (0.0f64, 0.0f64);
    let mut identical = true;
    for _ in 0..5 {
        let a = engine::run(spec, 1)?;
        let b = engine::run_observing(spec, 1, engine::Observing::Nothing)?;
        identical &= a.mean_energy() == b.mean_energy();
        full = full.max(rate(&a));
        alone = alone.max(rate(&b));
    }
    let speedup = alone / full;
    Ok(OutputsSpeed {
        full,
        mean_energy_only: alone,
        speedup,
        target: 1.25,
        met: speedup >= 1.25,
        identical,
    })
}

/// The outputs' line of the report.
pub fn outputs_markdown(o: &OutputsSpeed) -> String {
    format!(
        "## Computing only what a run asks for

`vibro simulate`'s defaults on one core, best of five alternated runs: every output {:.3e} path-steps/s, `--outputs mean_energy` {:.3e} ({:.2}x; target {:.2}x, {}). E[H] and its standard error {} the full run's bit for bit.

",
        o.full,
        o.mean_energy_only,
        o.speedup,
        o.target,
        if o.met { "met" } else { "missed" },
        if o.identical { "are" } else { "are NOT" },
    )
}

/// Gaussian variates per second from the same generator and ziggurat, on `threads`
/// threads, in the same per-path layout as the ensembles: the floor of any scheme.
pub fn gaussian_floor(threads: usize, draws: u64) -> Result<f64, Error> {
    let gauss = Ziggurat::new();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::internal(format!("cannot start the bench's threads: {e}")))?;
    let (chunks, lanes) = (64u64, engine::LANES);
    let per = draws / chunks / lanes;
    let t = Instant::now();
    let total: f64 = pool.install(|| {
        (0..chunks)
            .into_par_iter()
            .map(|i| {
                // The ensembles' generator and lane layout; one accumulator per lane so
                // that no addition chain limits the loop.
                let mut rng = XoshiroLanes::<{ engine::LANES as usize }>::new(1, i * 64);
                engine::probes::sum_normals(&gauss, &mut rng, per)
                    .iter()
                    .sum::<f64>()
            })
            .sum()
    });
    std::hint::black_box(total);
    Ok((per * lanes * chunks) as f64 / t.elapsed().as_secs_f64())
}

/// Single-core throughput, alternated and best of five, since this machine's speed
/// drifts between runs: the Gaussian floor on one core and the schemes' rates.
pub fn single_core(budget: &Budget) -> Result<(f64, SingleCore), Error> {
    let single_spec = |scheme| spec(0.9, scheme, 0.05, budget.path_time / 8.0);
    let default_spec = {
        let sp = single_spec(SchemeKind::Splitting)?;
        sp.rebuild().sampling(Sampling::Auto).build()?
    };
    let unsampled_spec = {
        let unsampled = (default_spec.time() / default_spec.dt()).round() as u64;
        default_spec.rebuild().sample_every(unsampled).build()?
    };
    let one_core = |sp: &EnsembleSpec| Ok(rate(&engine::run(sp, 1)?));
    let measures: [&dyn Fn() -> Result<f64, Error>; 7] = [
        &|| gaussian_floor(1, budget.floor_draws / 10),
        &|| one_core(&single_spec(SchemeKind::Splitting)?),
        &|| one_core(&default_spec),
        &|| Ok(engine::probes::replayed_splitting_rate(&default_spec, 1)?),
        &|| Ok(engine::probes::replayed_splitting_rate(&unsampled_spec, 1)?),
        &|| one_core(&single_spec(SchemeKind::Euler)?),
        &|| one_core(&single_spec(SchemeKind::SplittingThreePoint)?),
    ];
    let mut best = [0.0f64; 7];
    for _ in 0..5 {
        for (best, measure) in best.iter_mut().zip(measures) {
            *best = best.max(measure()?);
        }
    }
    let single = SingleCore {
        splitting: best[1],
        splitting_default_sampling: best[2],
        splitting_replayed_variates: best[3],
        splitting_replayed_variates_unsampled: best[4],
        default_sample_every: default_spec.sample_every(),
        euler: best[5],
        splitting_three_point: best[6],
    };
    Ok((best[0], single))
}

/// The run `vibro simulate` makes with no flags (splitting, `dt = 0.01`, the Figs 1-3
/// model at `r = 0.9`), on 256 paths of `time` each, without burn-in.
pub fn simulate_defaults(time: f64) -> Result<EnsembleSpec, Error> {
    let p = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
    Ok(EnsembleSpec::builder(p)
        .burn(0.0)
        .time(time)
        .paths(256)
        .build()?)
}

/// `threads` independent one-thread ensembles of `spec` at once: their summed rate.
fn copies_at_once(spec: &EnsembleSpec, threads: usize) -> Result<f64, Error> {
    let copies: Vec<Result<Ensemble, EngineError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|_| scope.spawn(|| engine::run(spec, 1)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(EngineError::Threads("a bench thread panicked".into())))
            })
            .collect()
    });
    copies.into_iter().map(|c| Ok(rate(&c?))).sum()
}

fn rate(run: &Ensemble) -> f64 {
    run.path_steps as f64 / run.wall_seconds
}

/// Splitting path-steps per second on one thread, on `threads` threads of one ensemble,
/// and in `threads` independent one-thread ensembles run at once. The last is what the
/// machine gives that many copies of the loop side by side (shared caches, clocks, a
/// hypervisor's other guests), so the ensemble's own parallel overhead can be told apart
/// from the hardware's. Best of five, alternated, since timings here drift.
pub fn parallel_scaling(spec: &EnsembleSpec, threads: usize) -> Result<ParallelScaling, Error> {
    let (mut one, mut many, mut side_by_side) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..5 {
        one = one.max(rate(&engine::run(spec, 1)?));
        many = many.max(rate(&engine::run(spec, threads)?));
        side_by_side = side_by_side.max(copies_at_once(spec, threads)?);
    }
    Ok(ParallelScaling {
        threads,
        one_thread: one,
        ensemble_on_all_threads: many,
        independent_copies_at_once: side_by_side,
        efficiency: many / (threads as f64 * one),
        copies_efficiency: side_by_side / (threads as f64 * one),
        ensemble_against_copies: many / side_by_side,
    })
}

/// The throughput table and where a path-step's time goes.
pub fn markdown(floor: &GaussianFloor, single: &SingleCore) -> String {
    let f = floor.one_core;
    let share = |rate: f64| format!("{rate:.3e}/s ({:.0} % of the floor)", 100.0 * rate / f);
    let mut s = String::from("## Throughput\n\n| | one core | all cores |\n|---|---|---|\n");
    let rows = [
        ("Gaussian variates only (the floor)".to_string(), format!("{f:.3e}/s"), format!("{:.3e}/s", floor.all_cores)),
        ("splitting path-steps (all histograms on, a sample every 4th step as on the ladder)".into(), share(single.splitting), "see ladder".into()),
        (format!("splitting path-steps (all histograms on, a sample every {} steps as `vibro simulate` samples by default)", single.default_sample_every), share(single.splitting_default_sampling), String::new()),
        ("splitting path-steps with the variates replayed from a table drawn in advance (the step, impact tally and sampling alone, sampled as the row above)".into(), format!("{:.3e}/s", single.splitting_replayed_variates), String::new()),
        ("the same without sampling (the step and impact tally alone)".into(), format!("{:.3e}/s", single.splitting_replayed_variates_unsampled), String::new()),
        ("splitting-3pt path-steps (three-point increments)".into(), share(single.splitting_three_point), "see ladder".into()),
        ("euler path-steps".into(), share(single.euler), "see ladder".into()),
    ];
    for (what, one, all) in rows {
        let _ = writeln!(s, "| {what} | {one} | {all} |");
    }
    let ns = |rate: f64| 1e9 / rate;
    let (variate, step) = (ns(f), ns(single.splitting_replayed_variates_unsampled));
    let sampling = ns(single.splitting_replayed_variates) - step;
    let _ = writeln!(
        s,
        "\nSingle-core figures are the best of five alternated runs. Per path-step, sampled as \
         `vibro simulate` samples: its variate takes {variate:.2} ns; the step and impact tally \
         {step:.2} ns ({:.2} of a variate) and the sampling {sampling:.2} ns more ({:.2}), \
         measured alone; all in one loop {:.2} ns.\n",
        f / single.splitting_replayed_variates_unsampled,
        sampling / variate,
        ns(single.splitting_default_sampling),
    );
    s
}

/// The parallel scaling section.
pub fn scaling_markdown(sc: &ParallelScaling) -> String {
    let t = sc.threads;
    format!(
        "## Parallel scaling (`vibro simulate` defaults: splitting, r = 0.9, eps = 0.01, dt = 0.01, 256 paths, histograms on; best of five)\n\n\
         | | path-steps/s | efficiency |\n|---|---|---|\n\
         | one thread | {:.3e} | |\n\
         | one ensemble on {t} threads | {:.3e} | {:.0} % |\n\
         | {t} independent one-thread ensembles at once (the machine's share for {t} copies) | {:.3e} | {:.0} % |\n\n\
         The ensemble reaches {:.0} % of what {t} independent copies of the loop get side by side on this machine.\n\n",
        sc.one_thread,
        sc.ensemble_on_all_threads,
        100.0 * sc.efficiency,
        sc.independent_copies_at_once,
        100.0 * sc.copies_efficiency,
        100.0 * sc.ensemble_against_copies,
    )
}
