//! The averaged theories against the exact law, at the sizes README.md and
//! docs/fidelity.md state their accuracy: the corrected theory's mean energy over the
//! validity map (`a = b = c = f = 1`, so `b_e = c_e = eps`, `f_e = sqrt(eps)`), judged by
//! tests/reference/fidelity_map.txt: the exact solver on 1.6 million cells, two levels
//! beyond what `vibro stats --theory exact` reaches (host/examples/fidelity_reference.rs).
//! The judge is itself pinned by judges that share none of its code: the Gibbs law at
//! r = 1 (`exact::elastic_impacts_give_the_gibbs_law_to_3e_minus_9_on_any_grid`) and the
//! independent finite-volume solves of `tests/reference/gen_fidelity_check.py` at the
//! cells the claims turn on (and of `gen_linear_fpk.py` off the map).

use vibro::exact::Exact;
use vibro::exact::DEFAULT_MAX_CELLS;
use vibro_core::{Averaged, LossModel, Params, Statistic};
use vibro_suite::{assert_rel, read_table};

const FIDELITY_MAP: &str = include_str!("../reference/fidelity_map.txt");
const FIDELITY_CHECK: &str = include_str!("../reference/fidelity_check.txt");

/// The claims: the corrected theory's mean energy within 0.06 % of the exact law on the
/// whole map (measured 0.048 % against the table and 0.052 % +- 0.005 % against the
/// independent solver, at r = 0.3, eps = 0.3), within 0.01 % where `r >= 0.7` and
/// `eps <= 0.01` (measured 0.0026 %, at r = 0.95, eps = 0.01).
const WHOLE_MAP: f64 = 6e-4;
const LIGHT_LOSS: f64 = 1e-4;

/// The claim at a cell: the light-loss one where `r >= 0.7` and `eps <= 0.01`.
fn claim(r: f64, eps: f64) -> f64 {
    if r >= 0.7 && eps <= 0.01 {
        LIGHT_LOSS
    } else {
        WHOLE_MAP
    }
}

/// One cell of the reference table.
struct Reference {
    r: f64,
    eps: f64,
    /// The exact mean energy on the finer grids, and its error: the larger of its own
    /// estimate and its distance from the value at the default cell budget.
    mean_energy: f64,
    error: f64,
    /// The value at the default cell budget.
    budget: f64,
}

fn references() -> Vec<Reference> {
    let rows: Vec<Reference> = (read_table(FIDELITY_MAP).iter())
        .map(|row| Reference {
            r: row[0],
            eps: row[1],
            mean_energy: row[2],
            error: row[3].max((row[4] / row[2] - 1.0).abs()),
            budget: row[4],
        })
        .collect();
    assert_eq!(rows.len(), 28, "the 7 x 4 map of `vibro validity`");
    rows
}

fn params(r: f64, eps: f64) -> Params {
    Params::new(1.0, 1.0, 1.0, 1.0, r, eps).unwrap()
}

/// A theory's mean energy relative to the reference's.
fn relative_error(cell: &Reference, loss: LossModel) -> f64 {
    let theory = Averaged::new(params(cell.r, cell.eps), loss).unwrap();
    theory.mean_energy().unwrap() / cell.mean_energy - 1.0
}

/// Every cell's corrected error, widened by the judge's own, within the claim for its
/// region; the judge resolves the claim (its error at most a tenth of it).
#[test]
fn the_corrected_mean_energy_meets_its_claims_over_the_map() {
    for cell in references() {
        let claim = claim(cell.r, cell.eps);
        let error = relative_error(&cell, LossModel::CORRECTED);
        eprintln!(
            "r = {}, eps = {}: corrected {error:+.2e} (judge {:.1e})",
            cell.r, cell.eps, cell.error
        );
        assert!(
            cell.error <= 0.1 * claim,
            "r = {}: judge {:e}",
            cell.r,
            cell.error
        );
        assert!(
            error.abs() + cell.error <= claim,
            "r = {}, eps = {}: corrected {error:+e} +- {:e} beyond the claim {claim:e}",
            cell.r,
            cell.eps,
            cell.error
        );
    }
}

/// The second judge, which shares no code with vibro: the finite-volume solver of
/// tests/reference/gen_fidelity_check.py at the cells the claims turn on (the map's worst
/// and the light-loss region's). The table agrees with it within their errors (5e-5 and
/// 4e-5 of the independent solve's), and against it too the corrected theory meets its
/// claims, widened by its error.
#[test]
fn an_independent_solver_confirms_the_table_where_the_claims_turn() {
    let cells = references();
    for row in read_table(FIDELITY_CHECK) {
        let (r, eps, value, error) = (row[0], row[1], row[2], row[3] / row[2]);
        let cell = cells.iter().find(|c| (c.r, c.eps) == (r, eps)).unwrap();
        let gap = cell.mean_energy / value - 1.0;
        eprintln!("r = {r}, eps = {eps}: table {gap:+.2e} from the independent {error:.1e}");
        assert!(
            gap.abs() <= error + cell.error,
            "r = {r}, eps = {eps}: {gap:e}"
        );
        let theory = Averaged::new(params(r, eps), LossModel::CORRECTED).unwrap();
        let miss = theory.mean_energy().unwrap() / value - 1.0;
        assert!(
            miss.abs() + error <= claim(r, eps),
            "r = {r}, eps = {eps}: {miss:e}"
        );
    }
}

/// README: the paper's theory is up to 14 % off (docs: 14.4 %, at r = 0.5, eps = 0.001).
#[test]
fn the_papers_theory_is_up_to_14_percent_off() {
    let worst = (references().iter())
        .map(|cell| relative_error(cell, LossModel::Paper).abs())
        .fold(0.0, f64::max);
    assert!((0.1435..0.1445).contains(&worst), "paper's worst {worst}");
}

/// The slow check's twin: on a quarter of the default cell budget the solver agrees with
/// the table within the light-loss claim at its worst cell.
#[test]
fn a_quarter_budget_solve_agrees_with_the_reference_table() {
    let cell = (references().into_iter())
        .find(|c| (c.r, c.eps) == (0.95, 0.01))
        .unwrap();
    let exact = Exact::solve_to_budget(&params(cell.r, cell.eps), 102_152).unwrap();
    let value = exact.moments()[Statistic::MeanEnergy];
    eprintln!("quarter budget: {:+.2e}", value / cell.mean_energy - 1.0);
    assert_rel("r = 0.95, eps = 0.01", value, cell.mean_energy, LIGHT_LOSS);
}

/// The table is the solver's: at the default cell budget it reproduces the table's
/// budget column (to the rounding that the factorisation's order may change) at the
/// map's worst cell (the light-loss region's worst is the quarter-budget twin's).
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn the_reference_table_is_the_solvers_at_its_budget() {
    for cell in references() {
        if (cell.r, cell.eps) != (0.3, 0.3) {
            continue;
        }
        let exact = Exact::solve_to_budget(&params(cell.r, cell.eps), DEFAULT_MAX_CELLS).unwrap();
        let what = format!("r = {}, eps = {}", cell.r, cell.eps);
        assert_rel(
            &what,
            exact.moments()[Statistic::MeanEnergy],
            cell.budget,
            1e-9,
        );
    }
}
