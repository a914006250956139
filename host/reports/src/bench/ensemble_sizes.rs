//! `vibro bench`, cost at every ensemble size: path-steps per second on one core for
//! runs of 1 to 8 paths against a run of 32 (one lockstep group), on a lightly damped
//! model with few impacts, where the step itself dominates; and each size's step alone.

use serde::Serialize;
use std::fmt::Write as _;
use vibro::engine::{self, EnsembleSpec};
use vibro::Error;
use vibro_core::Params;

/// The sizes measured; the last is the full lockstep group the others are held to.
const SIZES: [u64; 5] = [1, 2, 4, 8, 32];

/// The model: `--a 1 --b 0.01 --c 0.01 --f 0.1 --r 0.9 --eps 1 --dt 0.01`.
pub const MODEL_FLAGS: &str = "--a 1 --b 0.01 --c 0.01 --f 0.1 --r 0.9 --eps 1 --dt 0.01";

/// One ensemble size: its rate, the rate of its step alone, and the target
/// `min(P, 8) / 8` of the 32-path rate.
#[derive(Debug, Clone, Serialize)]
pub struct SizeRow {
    pub paths: u64,
    /// Path-steps per second, one core, best of five alternated runs.
    pub path_steps_per_second: f64,
    /// The same with the variates replayed from a table drawn in advance and no
    /// sampling: the step and its impact tally alone, an upper bound of the run's rate.
    pub step_alone: f64,
    pub target: f64,
    /// The rate over the target.
    pub ratio: f64,
    pub met: bool,
}

/// Every size on the model.
#[derive(Debug, Clone, Serialize)]
pub struct EnsembleSizes {
    pub model: &'static str,
    pub rows: Vec<SizeRow>,
}

/// The model's run of `paths` paths, about `path_steps` path-steps, sampled as
/// `vibro simulate` samples it by default, every histogram on.
fn spec(paths: u64, path_steps: f64) -> Result<EnsembleSpec, Error> {
    let params = Params::new(1.0, 0.01, 0.01, 0.1, 0.9, 1.0)?;
    let dt = 0.01;
    let time = (path_steps / paths as f64 * dt).round();
    Ok(EnsembleSpec::builder(params)
        .dt(dt)
        .burn(0.0)
        .time(time)
        .paths(paths)
        .build()?)
}

/// Measures every size, one core, alternated five times (best of each: this
/// machine's speed drifts between runs).
pub fn measure(path_steps: f64) -> Result<EnsembleSizes, Error> {
    let runs = (SIZES.iter())
        .map(|&p| spec(p, path_steps))
        .collect::<Result<Vec<_>, _>>()?;
    let alone = (runs.iter())
        .map(|sp| {
            let unsampled = (sp.time() / sp.dt()).round() as u64;
            sp.rebuild().sample_every(unsampled).build()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut best = [(0.0f64, 0.0f64); SIZES.len()];
    for _ in 0..5 {
        for (b, (run, alone)) in best.iter_mut().zip(runs.iter().zip(&alone)) {
            let ensemble = engine::run(run, 1)?;
            b.0 = b.0.max(ensemble.path_steps as f64 / ensemble.wall_seconds);
            b.1 = b.1.max(engine::probes::replayed_splitting_rate(alone, 1)?);
        }
    }
    let full = best[SIZES.len() - 1].0;
    let rows = (SIZES.iter().zip(best))
        .map(|(&paths, (rate, step_alone))| {
            let target = full * paths.min(8) as f64 / 8.0;
            SizeRow {
                paths,
                path_steps_per_second: rate,
                step_alone,
                target,
                ratio: rate / target,
                met: rate >= target,
            }
        })
        .collect();
    Ok(EnsembleSizes {
        model: MODEL_FLAGS,
        rows,
    })
}

/// The section of the report.
pub fn markdown(e: &EnsembleSizes) -> String {
    let mut s = format!(
        "## Cost at every ensemble size\n\n`vibro simulate {}` on one core, every histogram \
         on, best of five alternated runs; the target is `min(P, 8) / 8` of the 32-path \
         rate. The step alone: the same paths with their variates replayed from a table \
         drawn in advance and no sampling (the step and its impact tally only).\n\n\
         | paths | path-steps/s | the step alone | target | rate / target |\n|---|---|---|---|---|\n",
        e.model
    );
    for row in &e.rows {
        let _ = writeln!(
            s,
            "| {} | {:.3e} | {:.3e} | {:.3e} | {:.2} ({}) |",
            row.paths,
            row.path_steps_per_second,
            row.step_alone,
            row.target,
            row.ratio,
            if row.met { "met" } else { "missed" }
        );
    }
    s.push_str(
        "\nEight paths are one register and one chain of dependent operations per step; 32 \
         are four chains that overlap. Where the step alone is below the target, no \
         ordering of the variates and the sampling around it can meet the target: the \
         chain itself would have to be shorter, and its order of operations is fixed by \
         every path's numbers being the same bit for bit in any group.\n\n",
    );
    s
}
