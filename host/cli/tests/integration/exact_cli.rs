//! `--theory exact` on the command line: agreement with seeded Monte Carlo runs of the
//! impacting system, and bad input refused with exit status 2 and nothing on stdout.

use crate::common::vibro;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let (code, out, err) = vibro(args);
    assert_eq!(code, Some(0), "vibro {args:?}: {err}");
    serde_json::from_str(&out).expect("JSON")
}

/// Three models: b = 0 (impacts alone remove energy), a stiff spring (c_e = 100) and a
/// user's own.
const MODELS: [[&str; 12]; 3] = [
    [
        "--a", "1", "--b", "0", "--c", "1", "--f", "1", "--r", "0.5", "--eps", "1",
    ],
    [
        "--a", "1", "--b", "0.1", "--c", "100", "--f", "1", "--r", "0.5", "--eps", "1",
    ],
    [
        "--a", "4", "--b", "0.3", "--c", "2", "--f", "0.8", "--r", "0.6", "--eps", "1",
    ],
];

/// Bulk moments of the exact law against the splitting Monte Carlo (seed 11, `paths`
/// paths of `time` time units after 50 of burn-in at step `dt`, whose bias is far below
/// the standard error): each within 3.5 standard errors, each standard error below
/// `resolves` of its value; the exact law to `tol`.
fn check_bulk_moments(tol: &str, paths: &str, time: &str, dt: &str, resolves: f64) {
    for model in MODELS {
        let mut stats = vec![
            "stats", "--theory", "exact", "--tol", tol, "--format", "json",
        ];
        stats.extend(model);
        let exact = json(&stats);
        let mut sim = vec![
            "simulate", "--paths", paths, "--time", time, "--burn", "50", "--dt", dt, "--seed",
            "11", "--format", "json",
        ];
        sim.extend(model);
        let mc = json(&sim);
        for key in [
            "mean_energy",
            "mean_displacement",
            "mean_square_displacement",
            "velocity_variance",
        ] {
            let (value, se) = (
                mc[key]["value"].as_f64().unwrap(),
                mc[key]["stderr"].as_f64().unwrap(),
            );
            let theory = exact[key].as_f64().unwrap();
            let z = (value - theory) / se;
            assert!(
                z.abs() < 3.5,
                "{model:?} {key}: exact {theory}, Monte Carlo {value} +- {se} (z = {z:.2})"
            );
            assert!(se < resolves * value, "{key}: the run resolves {resolves}");
        }
    }
}

/// The exact law at its default tolerance (1e-4), 400 paths of 1000 time units at
/// dt = 0.002 (standard errors 0.1-0.3 %).
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn bulk_moments_agree_with_seeded_monte_carlo() {
    check_bulk_moments("1e-4", "400", "1000", "0.002", 4e-3);
}

/// A fortieth of the Monte Carlo: 100 paths of 500 time units at dt = 0.005 (standard
/// errors 0.3-1 %), the exact law to 1e-3 (a third of the smallest standard error).
#[test]
fn bulk_moments_agree_with_a_short_seeded_monte_carlo() {
    check_bulk_moments("1e-3", "100", "500", "0.005", 1.2e-2);
}

#[test]
fn stats_json_carries_estimates_and_the_solver() {
    let v = json(&["stats", "--theory", "exact", "--format", "json"]);
    assert_eq!(v["params"]["theory"], "exact");
    for key in [
        "mean_energy",
        "mean_displacement",
        "velocity_variance",
        "impact_rate",
        "mean_impact_speed",
    ] {
        let value = v[key].as_f64().unwrap();
        let estimate = v["error_estimate"][key].as_f64().unwrap();
        assert!(
            value > 0.0 && estimate > 0.0 && estimate <= 1e-3,
            "{key}: {value} +- {estimate}"
        );
        // A converged value promises the default tolerance it met.
        assert_eq!(v["error_bound"][key].as_f64(), Some(1e-3), "{key}");
    }
    let levels = v["solver"]["levels"].as_array().unwrap();
    assert!(levels.len() >= 3);
    assert_eq!(v["solver"]["cells"], levels.last().unwrap()["cells"]);
}

#[test]
fn bad_input_exits_2_with_a_message_and_no_output() {
    let cases: [(&[&str], &str); 6] = [
        (
            &["stats", "--theory", "exact", "--r", "0.1"],
            "--r 0.1 is below 0.2",
        ),
        (
            &["stats", "--theory", "exact", "--r", "1", "--b", "0"],
            // The default impact-speed ladder needs the energy scale, which refuses
            // the model first.
            "with b*eps = 0 and elastic impacts (r = 1) the energy grows without bound",
        ),
        (
            &["stats", "--theory", "exact", "--tol", "0"],
            "--exact-tol must lie in [1e-8, 1)",
        ),
        (
            &["stats", "--theory", "exact", "--tol", "2"],
            "--exact-tol must lie in [1e-8, 1)",
        ),
        (
            &["stats", "--theory", "paper", "--tol", "1e-3"],
            "--exact-tol applies to --theory exact only",
        ),
        (
            &["stats", "--theory", "exact", "--tol", "1e-12"],
            "--exact-tol must lie in [1e-8, 1)",
        ),
    ];
    for (args, message) in cases {
        let (code, out, err) = vibro(args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

/// On a model off the averaging's home ground (`b_e = 0.3`, `r = 0.5`), the exact law's
/// densities sit at the Monte Carlo's own noise floor where the corrected averaged
/// theory's do not (seed 1, `paths` paths of 500 time units at dt = 0.005): the exact
/// law's L1 below `exact_l1`, the averaged theory's above 0.1; the mean energies within
/// 3 standard errors. `exact_tol`: the exact solver's (as `--exact-tol`), or its default.
fn check_compare_beats_averaged(paths: &str, exact_tol: Option<&str>, exact_l1: f64) {
    let run = |theory: &str, tol: Option<&str>| {
        let mut args = vec![
            "compare", "--theory", theory, "--r", "0.5", "--b", "0.3", "--eps", "1", "--paths",
            paths, "--time", "500", "--dt", "0.005", "--format", "json",
        ];
        if let Some(tol) = tol {
            args.extend(["--exact-tol", tol]);
        }
        json(&args)
    };
    let (exact, averaged) = (run("exact", exact_tol), run("corrected", None));
    assert!(exact["theory"]["loss"].is_null());
    for pdf in ["energy", "displacement", "velocity"] {
        let l1_exact = exact["theory"]["pdfs"][pdf]["l1"].as_f64().unwrap();
        let l1_averaged = averaged["theory"]["pdfs"][pdf]["l1"].as_f64().unwrap();
        assert!(
            l1_exact < exact_l1 && l1_averaged > 0.1,
            "{pdf}: exact {l1_exact}, corrected {l1_averaged}"
        );
    }
    let z = exact["mean_energy_diff_in_stderr"].as_f64().unwrap();
    assert!(z.abs() < 3.0, "E[H] differs by {z} standard errors");
}

/// 200 paths (the Monte Carlo's L1 floor about 0.01), the exact law at its default
/// tolerance.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn compare_with_the_exact_law_beats_the_averaged_densities() {
    check_compare_beats_averaged("200", None, 0.02);
}

/// 100 paths (the floor 0.014-0.016), the exact law to `--exact-tol 1e-3`.
#[test]
fn compare_with_a_loose_exact_law_beats_the_averaged_densities() {
    check_compare_beats_averaged("100", Some("1e-3"), 0.03);
}

/// Without --theory: below the exact solver's range the averaged theory answers, with a
/// warning; a --tol named is the exact law's to meet, so there the refusal stands; where
/// the averaged theory refuses the model too, the exact solver's reason is given.
#[test]
fn the_default_falls_back_only_where_it_may() {
    let (status, stdout, err) = vibro(&["stats", "--r", "0.1", "--format", "json"]);
    assert_eq!(status, Some(0), "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["params"]["theory"], "corrected");
    assert!(
        err.contains("warning: the exact law is not available here (r 0.1 is below 0.2"),
        "{err}"
    );
    let (status, stdout, err) = vibro(&["stats", "--r", "0.1", "--tol", "1e-3"]);
    assert_eq!(status, Some(2), "{err}");
    assert!(
        stdout.is_empty() && err.contains("r 0.1 is below 0.2"),
        "{err}"
    );
    let (status, _, err) = vibro(&["stats", "--b", "0", "--r", "1"]);
    assert_eq!(status, Some(2), "{err}");
    assert!(!err.contains("corrected"), "no fallback announced: {err}");
}
