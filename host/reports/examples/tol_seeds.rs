//! How often `vibro simulate --tol` keeps its word: 40 seeds on each of three models at
//! one tolerance, each run's bound (|bias| + 2 se), whether it met the tolerance, its
//! achieved standard error over the one the plan projected, and its mean energy against
//! the exact law's. Writes docs/bench/tol_seeds.md:
//!
//! `cargo run --release -p vibro-reports --example tol_seeds -- docs/bench`
use std::fmt::Write as _;
use vibro::engine::outputs::Outputs;
use vibro::engine::EnsembleSpec;
use vibro::exact::Exact;
use vibro::simulation::{simulate, SimulateRequest};
use vibro::Params;
use vibro_core::Statistic;

const TOL: f64 = 1e-2;
const SEEDS: u64 = 40;
/// `(a, b, c, f, r, eps)`: the Gibbs law at r = 1, a user's study at r = 0.6, and a
/// second user's model at r = 0.45.
const MODELS: [[f64; 6]; 3] = [
    [2.0, 0.5, 1.0, 1.0, 1.0, 1.0],
    [4.0, 0.3, 2.0, 0.8, 0.6, 1.0],
    [3.0, 0.4, 1.5, 1.2, 0.45, 0.3],
];

fn main() {
    let out_dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or("docs/bench".into()));
    let mut md = vibro_reports::provenance::report_header(
        "vibro bench: `--tol` over seeds",
        "cargo run --release -p vibro-reports --example tol_seeds -- docs/bench",
    );
    let _ = writeln!(md, "`vibro simulate --tol {TOL}` (200 paths, the planner's step and time) on {SEEDS} seeds of each model; the exact law to 1e-4 as the judge of the mean energy.\n");
    md.push_str("| model (a, b, c, f, r, eps) | met | worst bound / tol | achieved / projected se (min, median, max) | worst error / tol | error > tol |\n|---|---|---|---|---|---|\n");
    let mut met_total = 0;
    for m in MODELS {
        let params = Params::new(m[0], m[1], m[2], m[3], m[4], m[5]).expect("a model");
        let exact = Exact::solve_bulk(&params, 1e-4).expect("the judge converges");
        let truth = exact.moments()[Statistic::MeanEnergy];
        let (mut met, mut worst_bound, mut worst_error, mut beyond) = (0, 0.0f64, 0.0f64, 0);
        let mut ratios = Vec::new();
        for seed in 1..=SEEDS {
            let spec = EnsembleSpec::builder(params)
                .seed(seed)
                .build()
                .expect("a spec");
            let request = SimulateRequest {
                spec,
                tol: Some(TOL),
                outputs: Outputs::all(false),
                threads: 2,
                in_slices: false,
            };
            let (sim, _) = vibro::capturing_warnings(|| simulate(&request));
            let sim = sim.expect("a run");
            let plan = sim.plan.as_ref().expect("a plan");
            let energy = sim.run().mean_energy();
            let (bound, ok) = plan.reached(energy).expect("a standard error");
            met += usize::from(ok);
            worst_bound = worst_bound.max(bound / TOL);
            let error = (energy.value / truth - 1.0).abs() / TOL;
            worst_error = worst_error.max(error);
            beyond += usize::from(error > 1.0);
            ratios.push(energy.stderr.unwrap() / energy.value / plan.projected_stderr);
        }
        ratios.sort_by(f64::total_cmp);
        met_total += met;
        let _ = writeln!(
            md,
            "| {m:?} | {met} / {SEEDS} | {worst_bound:.3} | {:.3}, {:.3}, {:.3} | {worst_error:.3} | {beyond} |",
            ratios[0],
            ratios[ratios.len() / 2],
            ratios[ratios.len() - 1]
        );
        eprintln!(
            "{m:?}: met {met}/{SEEDS}, ratios {:.3}..{:.3}",
            ratios[0],
            ratios[ratios.len() - 1]
        );
    }
    let total = SEEDS as usize * MODELS.len();
    md.push_str("\nThe bound is the bias estimate plus two standard errors: it covers the actual error on 95-98 % of runs, so an error beyond the tolerance on one or two runs in forty is chance, not a miss of the planner.\n");
    let _ = writeln!(
        md,
        "\nMet on {met_total} of {total} runs ({:.1} %; the target is 95 %).",
        100.0 * met_total as f64 / total as f64
    );
    vibro::write_atomic(&out_dir.join("tol_seeds.md"), &md).expect("the report written");
    print!("{md}");
}
