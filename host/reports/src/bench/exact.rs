//! `vibro bench`, the exact solver's part: its cost per refinement level at the paper's
//! defaults (to 1e-4 and 1e-6), its accuracy against the Gibbs law at r = 1, the whole
//! process beside `vibro simulate`, and its agreement with long seeded Monte Carlo runs
//! of the splitting scheme on parameter sets the tests do not tune on. Writes exact.md
//! and exact.json; the structs below are the report, serialised once.

use super::Budget;
use serde::Serialize;
use std::fmt::Write;
use std::time::Instant;
use vibro::engine::threads_default;
use vibro::engine::{self, EnsembleSpec};
use vibro::exact::{Exact, Level, Target};
use vibro::io::write_atomic;
use vibro::Error;
use vibro_core::Params;
use vibro_core::Statistic;

const GIBBS: &str = include_str!("../../../../tests/reference/gibbs.txt");

/// The cost of one solve to one tolerance.
#[derive(Debug, Serialize)]
struct Cost {
    tol: f64,
    levels: Vec<LevelRow>,
    seconds: f64,
    /// The process's peak resident memory during the solve (the bench's first stage, so
    /// about what the solve alone needs).
    peak_memory_bytes: Option<u64>,
    estimate: [f64; 5],
}

#[derive(Debug, Serialize)]
struct LevelRow {
    n_x: usize,
    n_v: usize,
    cells: usize,
    seconds: f64,
}

impl From<&Level> for LevelRow {
    fn from(l: &Level) -> Self {
        LevelRow {
            n_x: l.n,
            n_v: 2 * l.n,
            cells: l.cells,
            seconds: l.seconds,
        }
    }
}

/// The worst error against the Gibbs law over the reference rows, at one tolerance.
#[derive(Debug, Serialize)]
struct GibbsCheck {
    tol: f64,
    worst_error: f64,
    worst_error_over_estimate: f64,
}

/// One parameter set: exact against the Monte Carlo, per output.
#[derive(Debug, Serialize)]
struct Agreement {
    name: &'static str,
    flags: String,
    exact_seconds: f64,
    monte_carlo: String,
    rows: Vec<AgreementRow>,
}

#[derive(Debug, Serialize)]
struct AgreementRow {
    quantity: &'static str,
    exact: f64,
    exact_error: f64,
    monte_carlo: f64,
    monte_carlo_se: f64,
    z: f64,
}

/// The whole report.
#[derive(Debug, Serialize)]
struct Report {
    default_costs: Vec<Cost>,
    whole_process_seconds: WholeProcess,
    gibbs: Vec<GibbsCheck>,
    agreement: Vec<Agreement>,
}

/// Best of three whole-process wall times, alternated.
#[derive(Debug, Serialize)]
struct WholeProcess {
    stats_exact: f64,
    simulate_defaults: f64,
}

fn solve(params: &Params, tol: f64, required: &[Statistic]) -> Result<Exact, Error> {
    let target = Target {
        tol,
        required: required.to_vec(),
        ..Target::default()
    };
    Ok(Exact::solve(params, &target)?)
}

fn cost(tol: f64) -> Result<Cost, Error> {
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01)?;
    // Without a restart the peak would be the previous solve's: then no number.
    let restarted = crate::provenance::reset_peak_memory();
    // The fastest of three below `1e-5` (short runs, whose times a busy machine moves
    // most), one run above it (long ones).
    let runs = if tol >= 1e-5 { 3 } else { 1 };
    let mut exact = solve(&params, tol, &Target::FIVE)?;
    for _ in 1..runs {
        let again = solve(&params, tol, &Target::FIVE)?;
        if again.seconds() < exact.seconds() {
            exact = again;
        }
    }
    Ok(Cost {
        tol,
        levels: exact.levels().iter().map(LevelRow::from).collect(),
        seconds: exact.seconds(),
        peak_memory_bytes: vibro::io::peak_memory_bytes().filter(|_| restarted),
        estimate: Target::FIVE.map(|s| exact.error_estimate()[s]),
    })
}

fn gibbs(tol: f64) -> Result<GibbsCheck, Error> {
    let (mut worst, mut ratio) = (0.0f64, 0.0f64);
    for row in GIBBS.lines().filter(|l| !l.starts_with('#')) {
        let v: Vec<f64> = row
            .split_whitespace()
            .filter_map(|t| t.parse().ok())
            .collect();
        let temperature = v[3] * v[3] / (2.0 * v[1]);
        let speed = (core::f64::consts::PI * temperature / 2.0).sqrt();
        let exact = solve(
            &Params::new(v[0], v[1], v[2], v[3], 1.0, 1.0)?,
            tol,
            &Target::FIVE,
        )?;
        let reference = [v[5], v[6], v[7], v[8], speed];
        for (statistic, want) in Target::FIVE.into_iter().zip(reference) {
            let error = ((exact.moments()[statistic] - want) / want).abs();
            worst = worst.max(error);
            ratio = ratio.max(error / exact.error_estimate()[statistic]);
        }
    }
    Ok(GibbsCheck {
        tol,
        worst_error: worst,
        worst_error_over_estimate: ratio,
    })
}

fn vibro_seconds(args: &[&str]) -> Result<f64, Error> {
    let exe = std::env::current_exe().map_err(|e| Error::internal(e.to_string()))?;
    let start = Instant::now();
    let status = std::process::Command::new(exe)
        .args(args)
        .stdout(std::process::Stdio::null())
        .status()
        .map_err(|e| Error::internal(e.to_string()))?;
    if !status.success() {
        return Err(Error::internal(format!("vibro {args:?} failed")));
    }
    Ok(start.elapsed().as_secs_f64())
}

fn whole_process(rounds: usize) -> Result<WholeProcess, Error> {
    let (mut stats, mut sim) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..rounds {
        stats = stats.min(vibro_seconds(&["stats", "--theory", "exact"])?);
        sim = sim.min(vibro_seconds(&["simulate"])?);
    }
    Ok(WholeProcess {
        stats_exact: stats,
        simulate_defaults: sim,
    })
}

/// A parameter set of the agreement table: its name, the model `(a, b, c, f, r, eps)`,
/// the exact tolerance, and the Monte Carlo's paths, path time and step.
#[derive(Clone, Copy)]
pub(crate) struct AgreementSet {
    name: &'static str,
    model: [f64; 6],
    tol: f64,
    paths: u64,
    time: f64,
    dt: f64,
}

impl AgreementSet {
    /// The set with its Monte Carlo's path time scaled by `fraction`.
    fn shortened(&self, fraction: f64) -> Self {
        AgreementSet {
            time: self.time * fraction,
            ..*self
        }
    }

    /// The model as `vibro simulate` flags, for the table.
    fn flags(&self) -> String {
        let [a, b, c, f, r, eps] = self.model;
        format!("--a {a} --b {b} --c {c} --f {f} --r {r} --eps {eps}")
    }

    /// The Monte Carlo's settings as flags, for the table.
    fn monte_carlo_flags(&self) -> String {
        format!(
            "--paths {} --time {} --dt {}",
            self.paths, self.time, self.dt
        )
    }
}

const fn set(
    name: &'static str,
    model: [f64; 6],
    tol: f64,
    (paths, time, dt): (u64, f64, f64),
) -> AgreementSet {
    AgreementSet {
        name,
        model,
        tol,
        paths,
        time,
        dt,
    }
}

pub(crate) const SETS: [AgreementSet; 7] = [
    set(
        "paper defaults",
        [1.0, 1.0, 1.0, 1.0, 0.9, 0.01],
        1e-4,
        (400, 3000.0, 0.01),
    ),
    set(
        "b = 0",
        [1.0, 0.0, 1.0, 1.0, 0.5, 1.0],
        1e-4,
        (400, 1000.0, 0.005),
    ),
    set(
        "stiff, c_e = 100",
        [1.0, 0.1, 100.0, 1.0, 0.5, 1.0],
        1e-4,
        (400, 1000.0, 0.002),
    ),
    set(
        "r = 0.3",
        [1.0, 0.3, 1.0, 1.0, 0.3, 1.0],
        1e-4,
        (400, 1000.0, 0.005),
    ),
    set(
        "r = 0.2",
        [1.0, 0.3, 1.0, 1.0, 0.2, 1.0],
        3e-3,
        (400, 1000.0, 0.005),
    ),
    set(
        "a user's model",
        [4.0, 0.3, 2.0, 0.8, 0.6, 1.0],
        1e-4,
        (400, 1000.0, 0.005),
    ),
    set(
        "linear, r = 0.7",
        [1.0, 0.02, 0.0, 1.0, 0.7, 1.0],
        1e-4,
        (400, 3000.0, 0.01),
    ),
];

/// The run of a set: its paths of its time after 50 of burn-in, seed 11, every other
/// setting `vibro simulate`'s default.
fn agreement_spec(set: &AgreementSet, params: Params) -> Result<EnsembleSpec, Error> {
    Ok(EnsembleSpec::builder(params)
        .dt(set.dt)
        .paths(set.paths)
        .time(set.time)
        .burn(50.0)
        .seed(11)
        .build()?)
}

/// The statistics of the agreement table.
const AGREEMENT: [Statistic; 4] = [
    Statistic::MeanEnergy,
    Statistic::MeanDisplacement,
    Statistic::VelocityVariance,
    Statistic::ImpactRate,
];

fn agreement(set: &AgreementSet) -> Result<Agreement, Error> {
    let [a, b, c, f, r, eps] = set.model;
    let params = Params::new(a, b, c, f, r, eps)?;
    // Bulk moments to `tol`; the impact rate is reported with whatever estimate the
    // same grids give (slow impacts keep it from converging at small r).
    let start = Instant::now();
    let exact = solve(&params, set.tol, &Target::BULK)?;
    let exact_seconds = start.elapsed().as_secs_f64();
    let run = engine::run(&agreement_spec(set, params)?, threads_default())?;
    let rows = (AGREEMENT.into_iter())
        .filter_map(|statistic| Some((statistic, run.estimate(statistic)?)))
        .map(|(statistic, mc)| {
            let (value, se) = (mc.value, mc.stderr.unwrap_or(f64::NAN));
            let theory = exact.moments()[statistic];
            AgreementRow {
                quantity: statistic.key(),
                exact: theory,
                exact_error: exact.error_estimate()[statistic],
                monte_carlo: value,
                monte_carlo_se: se,
                z: (value - theory) / se,
            }
        })
        .collect();
    Ok(Agreement {
        name: set.name,
        flags: set.flags(),
        exact_seconds,
        monte_carlo: format!("splitting {} --burn 50 --seed 11", set.monte_carlo_flags()),
        rows,
    })
}

/// The exact solver's cost at the paper's defaults, at each tolerance. Measured before
/// the rest of the bench runs: its peak memory is then the solve's, not what the
/// earlier stages left resident.
pub(crate) struct DefaultCosts(Vec<Cost>);

impl DefaultCosts {
    pub(crate) fn measure(tols: &[f64]) -> Result<Self, Error> {
        Ok(DefaultCosts(
            (tols.iter()).map(|&t| cost(t)).collect::<Result<_, _>>()?,
        ))
    }
}

/// Runs the exact solver's part of the bench into `out` and returns its markdown.
pub(crate) fn run(
    out: &std::path::Path,
    budget: &Budget,
    costs: DefaultCosts,
) -> Result<String, Error> {
    let default_costs = costs.0;
    let gibbs = (budget.exact_tols.iter())
        .map(|&t| gibbs(t))
        .collect::<Result<Vec<_>, _>>()?;
    let agreement = (SETS[..budget.agreement_sets].iter())
        .map(|set| agreement(&set.shortened(budget.agreement_time_fraction)))
        .collect::<Result<Vec<_>, _>>()?;
    let report = Report {
        default_costs,
        whole_process_seconds: whole_process(budget.whole_process_rounds)?,
        gibbs,
        agreement,
    };
    let json = serde_json::to_string(&report).map_err(|e| Error::internal(e.to_string()))?;
    write_atomic(&out.join("exact.json"), &format!("{json}\n"))?;
    let md = markdown(&report);
    write_atomic(&out.join("exact.md"), &md)?;
    Ok(md)
}

fn markdown(r: &Report) -> String {
    let mut s = format!(
        "# vibro bench: the exact solver\n\n{}\n\n",
        crate::provenance::provenance()
    );
    s.push_str("Cost per refinement level at the paper's defaults (a = b = c = f = 1, r = 0.9, eps = 0.01), measured first (so the peak memory is the solve's), the fastest of three runs at `1e-4`:\n\n");
    for c in &r.default_costs {
        let _ = writeln!(
            s,
            "- `--tol {:e}`: {:.2} s in {} levels, finest {} cells, peak memory {}; estimates {:.1e} (E[H]) ... {:.1e}",
            c.tol,
            c.seconds,
            c.levels.len(),
            c.levels.last().map_or(0, |l| l.cells),
            c.peak_memory_bytes.map_or("n/a".into(), |b| format!("{:.2} GB", b as f64 / 1e9)),
            c.estimate[0],
            c.estimate.iter().copied().fold(0.0, f64::max)
        );
        s.push_str("  levels (n_x x n_v: seconds): ");
        let parts: Vec<String> = c
            .levels
            .iter()
            .map(|l| format!("{}x{}: {:.3}", l.n_x, l.n_v, l.seconds))
            .collect();
        s.push_str(&parts.join(", "));
        s.push('\n');
    }
    let w = &r.whole_process_seconds;
    let _ = writeln!(
        s,
        "\nWhole process, best of three alternated: `vibro stats --theory exact` {:.2} s, `vibro simulate` (defaults, E[H] to about 0.5 %) {:.2} s.\n",
        w.stats_exact, w.simulate_defaults
    );
    s.push_str(
        "Gibbs law at r = 1 (the five rows of tests/reference/gibbs.txt, all five outputs):\n\n",
    );
    for g in &r.gibbs {
        let _ = writeln!(
            s,
            "- `--tol {:e}`: worst relative error {:.1e}, worst error / estimate {:.2}",
            g.tol, g.worst_error, g.worst_error_over_estimate
        );
    }
    s.push_str("\nAgainst long seeded Monte Carlo runs of the splitting scheme (z = (MC - exact) / se):\n\n");
    s.push_str("| set | flags | quantity | exact | est. error | Monte Carlo | se | z |\n|---|---|---|---|---|---|---|---|\n");
    for a in &r.agreement {
        for row in &a.rows {
            let _ = writeln!(
                s,
                "| {} | `{}` | {} | {:.6} | {:.1e} | {:.6} | {:.1e} | {:+.2} |",
                a.name,
                a.flags,
                row.quantity,
                row.exact,
                row.exact_error,
                row.monte_carlo,
                row.monte_carlo_se,
                row.z
            );
        }
    }
    s.push_str("\nThe bulk moments converge to the tolerance; the impact rate is reported with the estimate the same grids give: at small r its refinement converges slowly (slow impacts, docs/theory.md section 7), and the Monte Carlo's count is below it by what its step and chatter threshold miss.\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// README: the exact bulk moments lie within 2.2 standard errors of the long Monte
    /// Carlo runs on all seven sets (`docs/bench/exact.json`: at most 2.195, the user's
    /// model's velocity variance). The runs are seeded, so the full-size table is
    /// reproduced here, not redrawn; a change of 2x in any bulk moment's exact value or
    /// in the scheme's bias moves its row by tens of standard errors.
    #[test]
    #[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
    fn bulk_moments_agree_within_2_2_standard_errors_on_all_seven_sets() {
        for set in &SETS {
            let table = agreement(set).unwrap();
            for row in table.rows.iter().filter(|r| r.quantity != "impact_rate") {
                eprintln!("{}: {} z = {:+.3}", set.name, row.quantity, row.z);
                assert!(
                    row.z.abs() <= 2.2,
                    "{}: {} off by {} standard errors",
                    set.name,
                    row.quantity,
                    row.z
                );
                assert!(row.exact_error <= set.tol, "{}: {row:?}", set.name);
            }
        }
    }
}
