//! `vibro validity --quick`: the grid runs, every file is written, the exact law agrees
//! with the Monte Carlo within its standard errors, and the theories' distances from
//! the exact law obey what must hold: the whole grid in the slow tier, two cells of it
//! in the default one.

use crate::common;

use serde_json::Value;
use vibro_core::{Averaged, LossModel, Params};

fn number(v: &Value) -> f64 {
    v.as_f64().expect("a number")
}

/// The quick map of `r_values` by `eps_values` (the default grid where `None`): its
/// files, and every cell's checks.
fn check_quick_map(grid: Option<(&str, &str)>, rows: usize, cols: usize) -> Vec<Value> {
    let mut args = vec!["validity", "--quick"];
    if let Some((r, eps)) = grid {
        args.extend(["--r-values", r, "--eps-values", eps]);
    }
    let dir = common::run_into_temp_dir("validity", &args);
    for name in [
        "map.md",
        "mean_energy.svg",
        "impact_rate.svg",
        "l1_energy.svg",
        "l1_displacement.svg",
        "l1_velocity.svg",
    ] {
        let len = std::fs::metadata(dir.join(name))
            .map(|m| m.len())
            .unwrap_or(0);
        assert!(len > 1000, "{name} written ({len} bytes)");
    }
    let map: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("map.json")).unwrap()).unwrap();
    assert_eq!(map["corrected"], "calibrated");
    assert_eq!(map["reference"], "exact");
    let cells = map["cells"].as_array().unwrap().clone();
    assert_eq!(cells.len(), rows * cols, "r x eps grid");
    for cell in &cells {
        check_monte_carlo_against_exact(cell);
        check_theories_against_exact(cell);
    }
    let _ = std::fs::remove_dir_all(&dir);
    cells
}

#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn quick_map_covers_the_grid_and_judges_against_the_exact_law() {
    let cells = check_quick_map(None, 7, 4);
    check_asymmetry_vanishes_as_r_goes_to_one(&cells);
    // The rate check means something: 16 of the 28 cells resolve the speed.
    let resolved = cells.iter().filter(|c| resolves_half_scale(c)).count();
    assert!(
        resolved >= 12,
        "{resolved} cells resolve half the velocity scale"
    );
}

/// Three cells, r = 0.3, 0.9 and 0.99 at eps = 0.01 (each branch of the checks: the
/// slow impacts' deficit, the averaged rates' misses, a resolved rate): the exact
/// velocity density is asymmetric at the first (its L1 from its mirror image above
/// 0.1), nearly symmetric at the last.
#[test]
fn a_three_cell_map_judges_against_the_exact_law() {
    let cells = check_quick_map(Some(("0.3,0.9,0.99", "0.01")), 3, 1);
    let asymmetry = |c: &Value| number(&c["exact"]["velocity_asymmetry_l1"]);
    assert!(
        asymmetry(&cells[0]) > 0.1 && asymmetry(&cells[2]) < 0.01,
        "{cells:?}"
    );
    assert!(resolves_half_scale(&cells[1]) && resolves_half_scale(&cells[2]));
}

/// The quick run's standard errors are about 1 % (mean energy) and 0.03-2.5 % (impact
/// rate, extrapolated to step 0); 4 of them either side. Every cell runs seed 2026, so
/// the cells' errors are correlated, not independent draws.
fn check_monte_carlo_against_exact(cell: &Value) {
    let (r, mc) = (number(&cell["r"]), &cell["monte_carlo"]);
    let z = number(&mc["against_exact"]["mean_energy_diff_in_stderr"]);
    assert!(
        z.abs() < 4.0,
        "r = {r}, eps = {}: E[H] off by {z} se",
        cell["eps"]
    );
    let rate = &mc["impact_rate"];
    let exact_rate = number(&cell["exact"]["impact_rate"]["value"]);
    let rate_z = (number(&rate["value"]) - exact_rate) / number(&rate["stderr"]);
    if r >= 0.5 {
        assert!(
            rate_z.abs() < 4.0,
            "r = {r}: impact rate off by {rate_z} se"
        );
    } else {
        // r = 0.3: the slow impacts of the corner (docs/theory.md, section 7), which
        // the solver counts and the Monte Carlo's step cannot resolve: 15-20 % low
        // (README.md).
        let low = number(&mc["against_exact"]["impact_rate_rel_diff"]);
        eprintln!("r = {r}, eps = {}: total count {low:+.4}", cell["eps"]);
        assert!(
            rate_z < -5.0 && (-0.205..=-0.15).contains(&low),
            "r = {r}: the Monte Carlo misses slow impacts ({rate_z} se, {low})"
        );
    }
    check_rate_above_half_scale(cell);
    for key in ["l1_energy", "l1_displacement", "l1_velocity"] {
        let l1 = number(&mc["against_exact"][key]);
        // The quick run's own floor (fine against coarse histogram) is at most 0.018.
        assert!(l1 > 0.0 && l1 < 0.03, "{key} of the Monte Carlo: {l1}");
    }
}

/// The largest distance, in standard errors, of the Monte Carlo's rate of impacts faster
/// than half the velocity scale from the exact one over the cells whose finer step
/// resolves that speed (at least 4 f_e sqrt(dt)), as README.md and docs/fidelity.md
/// state it (the full map's; the quick map's is 1.5).
const RATE_ABOVE_Z: f64 = 2.2;

/// The rate of impacts faster than half the velocity scale: where the finer step
/// resolves it, within [`RATE_ABOVE_Z`] standard errors of the exact law.
fn check_rate_above_half_scale(cell: &Value) {
    let (r, eps) = (number(&cell["r"]), number(&cell["eps"]));
    let mc = &cell["monte_carlo"]["rate_above_half_scale"];
    let exact = number(&cell["exact"]["rate_above_half_scale"]["value"]);
    let z = (number(&mc["value"]) - exact) / number(&mc["stderr"]);
    let resolved = resolves_half_scale(cell);
    eprintln!(
        "r = {r}, eps = {eps}: rate above half the scale: z = {z:+.2} (resolved: {resolved})"
    );
    if resolved {
        assert!(z.abs() <= RATE_ABOVE_Z, "r = {r}, eps = {eps}: {z} se");
    }
}

/// Whether the cell's finer step resolves half the velocity scale: at least
/// 4 f_e sqrt(dt).
fn resolves_half_scale(cell: &Value) -> bool {
    let (r, eps) = (number(&cell["r"]), number(&cell["eps"]));
    let params = Params::new(1.0, 1.0, 1.0, 1.0, r, eps).unwrap();
    let speed = vibro::engine::impact_speeds::half_scale_speed(&params).unwrap();
    let fine_dt = number(&cell["monte_carlo"]["dt"][1]);
    speed >= 4.0 * params.f_eff() * fine_dt.sqrt()
}

fn check_theories_against_exact(cell: &Value) {
    let (r, eps) = (number(&cell["r"]), number(&cell["eps"]));
    let asymmetry = number(&cell["exact"]["velocity_asymmetry_l1"]);
    let theories = cell["theories"].as_object().unwrap();
    assert_eq!(theories.len(), 7);
    let exact_energy = number(&cell["exact"]["mean_energy"]["value"]);
    let exact_rate = number(&cell["exact"]["impact_rate"]["value"]);
    let params = Params::new(1.0, 1.0, 1.0, 1.0, r, eps).unwrap();
    for (name, t) in theories {
        // The map's numbers are the library's: the theory's own loss factor and mean
        // energy bit for bit, its relative errors from them and the exact values.
        let loss = LossModel::from_name(name).unwrap();
        let theory = Averaged::new(params, loss).unwrap();
        assert_eq!(number(&t["loss_factor"]), loss.factor(&params), "{name}");
        let mean_energy = theory.mean_energy().unwrap();
        assert_eq!(number(&t["mean_energy"]), mean_energy, "{name}");
        let rate = theory.impact_rate_above(0.0).unwrap();
        for (key, value, exact) in [
            ("mean_energy_rel_error", mean_energy, exact_energy),
            ("impact_rate_rel_error", rate, exact_rate),
        ] {
            let error = number(&t[key]);
            assert!(
                (error - (value / exact - 1.0)).abs() < 1e-12,
                "{name} {key}: {error}"
            );
        }
        // An L1 distance between two densities lies in [0, 2].
        for key in ["l1_energy", "l1_displacement"] {
            assert!((0.0..=2.0).contains(&number(&t[key])), "{name} {key}");
        }
        // Every averaged velocity density is symmetric, so its L1 distance from the
        // exact one is at least half the exact one's distance from its mirror image
        // (slack: the exact law's tolerance and the quadrature).
        let l1_velocity = number(&t["l1_velocity"]);
        assert!(
            l1_velocity >= 0.5 * asymmetry - 1e-3 && l1_velocity < 1.0,
            "r = {r}, eps = {eps}, {name}: L1 of p_X2 {l1_velocity}, asymmetry {asymmetry}"
        );
    }
    // The quick map's judge is solved to 1e-3 only, so it cannot resolve the corrected
    // theory's claims (tests/suite/fidelity.rs pins them against a reference table):
    // here the report's own judge must find it within twice its tolerance. The paper's
    // loss factor is more than 1 % high wherever 0.5 <= r <= 0.9 and eps <= 0.1 (it is
    // exact only as r -> 1 and the averaging's premise fails as eps grows).
    let error = |name: &str| number(&theories[name]["mean_energy_rel_error"]);
    assert!(
        error("calibrated").abs() < 2e-3,
        "corrected at r = {r}, eps = {eps}"
    );
    if (0.5..=0.9).contains(&r) && eps <= 0.1 {
        assert!(error("paper") > 0.01, "paper at r = {r}, eps = {eps}");
    }
    // README.md: every averaged impact rate misses the slow impacts (half the true rate
    // at r = 0.3); its rate above half the velocity scale is 1.2 % low at r = 0.9 and
    // 14 % at r = 0.3 (eps <= 0.01).
    let corrected = &theories["calibrated"];
    let rate_above = number(&corrected["rate_above_half_scale_rel_error"]);
    if eps <= 0.01 && r == 0.9 {
        assert!(
            (-0.0125..=-0.0115).contains(&rate_above),
            "r = 0.9: {rate_above}"
        );
    }
    if eps <= 0.01 && r == 0.3 {
        assert!(
            (-0.145..=-0.135).contains(&rate_above),
            "r = 0.3: {rate_above}"
        );
        for (name, t) in theories {
            let total = number(&t["impact_rate_rel_error"]);
            assert!((-0.55..=-0.45).contains(&total), "r = 0.3, {name}: {total}");
        }
    }
}

/// The exact velocity density is symmetric at r = 1 only: its asymmetry falls with r at
/// every eps, below 0.01 at r = 0.99.
fn check_asymmetry_vanishes_as_r_goes_to_one(cells: &[Value]) {
    for eps in [0.001, 0.01, 0.1, 0.3] {
        let row: Vec<f64> = cells
            .iter()
            .filter(|c| number(&c["eps"]) == eps)
            .map(|c| number(&c["exact"]["velocity_asymmetry_l1"]))
            .collect();
        assert_eq!(row.len(), 7);
        assert!(row.windows(2).all(|w| w[1] < w[0]), "eps = {eps}: {row:?}");
        assert!(row[6] < 0.01 && row[0] > 0.3, "eps = {eps}: {row:?}");
    }
}
