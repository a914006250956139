//! `--tol`: runs to a requested accuracy of E[H], on models the bench does not tune on,
//! checked against the exact stationary law (`vibro::exact`, itself
//! checked against the Gibbs law in tests/suite/exact.rs): the run's total error bound meets
//! the tolerance and so does its actual error. Fixed seeds.

use crate::common;

/// The JSON a successful `vibro ARGS` prints.
fn json(args: &[&str]) -> serde_json::Value {
    let (status, stdout, stderr) = common::vibro(args);
    assert_eq!(status, Some(0), "{args:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap()
}

/// The exact E[H] to 1e-4, a twentieth of the tolerance tested (the other outputs not
/// required).
fn exact_mean_energy(flags: &[&str]) -> f64 {
    let value = |name: &str| {
        let at = flags.iter().position(|f| *f == name).unwrap();
        flags[at + 1].parse::<f64>().unwrap()
    };
    let [a, b, c, f, r, eps] = ["--a", "--b", "--c", "--f", "--r", "--eps"].map(value);
    let params = vibro_core::Params::new(a, b, c, f, r, eps).unwrap();
    let target = vibro::exact::Target {
        tol: 1e-4,
        required: vec![vibro_core::Statistic::MeanEnergy],
        ..Default::default()
    };
    vibro::exact::Exact::solve(&params, &target)
        .unwrap()
        .moments()[vibro_core::Statistic::MeanEnergy]
}

const MODELS: [&str; 3] = [
    // r = 1: the Gibbs law.
    "--a 2 --b 0.5 --c 1 --f 1 --r 1 --eps 1",
    "--a 4 --b 0.3 --c 2 --f 0.8 --r 0.6 --eps 1",
    "--a 2 --b 0.2 --c 1 --f 0.7 --r 0.7 --eps 1",
];

/// Each model's `--tol` run: the plan's step is the run's, its bound and its actual
/// error meet the tolerance, the cost announced is the cost run, and the pilot measured
/// an order near the splitting scheme's 2.
fn check_tol_runs(tol: f64) {
    for model in MODELS {
        let flags: Vec<&str> = model.split(' ').collect();
        let exact = exact_mean_energy(&flags);
        let tol_text = tol.to_string();
        let args = [
            &["simulate", "--tol", &tol_text, "--progress", "never"],
            &flags[..],
        ]
        .concat();
        let run = json(&args);
        let plan = &run["accuracy"];
        assert_eq!(run["sim"]["tol"], tol);
        assert_eq!(run["sim"]["dt"], plan["dt"]);
        assert_eq!(plan["met"], true, "{model}: {plan}");
        assert!(plan["total_error_bound"].as_f64().unwrap() <= tol);
        // The cost announced is the cost run.
        let (planned, ran) = (
            plan["path_steps"].as_f64().unwrap(),
            run["path_steps"].as_f64().unwrap(),
        );
        assert!((planned - ran).abs() < 1e-3 * ran, "{planned} vs {ran}");
        let value = run["mean_energy"]["value"].as_f64().unwrap();
        let error = ((value - exact) / exact).abs();
        assert!(error <= tol, "{model}: error {error:.2e}, plan {plan}");
        // The pilot resolved an order near the splitting scheme's 2.
        let order = plan["order"].as_f64().unwrap();
        assert!(
            plan["order_measured"] == true && (1.5..2.5).contains(&order),
            "{plan}"
        );
    }
}

#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn a_tol_run_meets_its_tolerance_against_the_exact_law() {
    check_tol_runs(2e-3);
}

/// The same at a tolerance five times looser (a twenty-fifth of the path-steps).
#[test]
fn a_loose_tol_run_meets_its_tolerance_against_the_exact_law() {
    check_tol_runs(1e-2);
}

#[test]
fn tol_is_refused_where_it_cannot_be_met() {
    let rejects = |args: &[&str], needle: &str| {
        let (status, stdout, err) = common::vibro(args);
        assert_eq!(status, Some(2), "{args:?}: {err}");
        assert!(stdout.is_empty() && err.contains(needle), "{args:?}: {err}");
    };
    rejects(
        &["simulate", "--tol", "1e-3", "--scheme", "euler"],
        "--tol needs --scheme splitting",
    );
    rejects(&["simulate", "--tol", "1e-3", "--dt", "0.01"], "--dt");
    rejects(&["simulate", "--tol", "1e-3", "--time", "100"], "--time");
    rejects(&["simulate", "--tol", "0"], "--tol must lie in");
    rejects(&["compare", "--tol", "nan"], "--tol must lie in");
    rejects(&["figure", "fig2a", "--tol", "1e-2", "--quick"], "--quick");
    rejects(&["validity", "--tol", "1e-2", "--quick"], "--quick");
    rejects(&["figure", "fig2a", "--tol", "2"], "--tol must lie in");
}

/// `vibro figure --tol` runs each setting of a panel to the tolerance: each curve
/// records the plan and its step (the run's), its bound meets the tolerance, and its
/// mean energy is within it of the exact law's (solved by the figure to 1e-3 of the
/// bulk moments, a tenth of the tolerance).
#[test]
fn figure_runs_each_setting_to_the_tolerance() {
    let tol = 1e-2;
    let dir = common::run_into_temp_dir("figure-tol", &["figure", "fig2a", "--tol", "1e-2"]);
    let text = std::fs::read_to_string(dir.join("fig2a.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 4, "the four restitutions of Fig. 2(a)");
    for c in curves {
        let (mc, accuracy) = (&c["monte_carlo"], &c["accuracy"]);
        assert_eq!(mc["tol"], tol);
        assert_eq!(mc["dt"], accuracy["dt"], "{accuracy}");
        let bound = accuracy["total_error_bound"].as_f64().unwrap();
        assert!(
            accuracy["met"] == true && bound > 0.0 && bound <= tol,
            "{accuracy}"
        );
        let exact = c["exact"]["mean_energy"].as_f64().unwrap();
        let value = c["mean_energy"]["monte_carlo"].as_f64().unwrap();
        let error = ((value - exact) / exact).abs();
        assert!(error <= tol, "{}: error {error:.2e}", c["label"]);
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A run that cannot show it met its `--tol` (one path has no standard error) writes its
/// output, says so on stderr and exits with status 3; its text prints the outcome.
#[test]
fn a_missed_tol_exits_3_with_the_output_written() {
    let (status, stdout, err) = common::vibro(&[
        "simulate", "--tol", "0.1", "--paths", "1", "--format", "text",
    ]);
    assert_eq!(status, Some(3), "{err}");
    assert!(stdout.contains("--tol 0.1: not shown met"), "{stdout}");
    assert!(
        err.contains("error: the run cannot show that it met --tol 0.1"),
        "{err}"
    );
}
