//! `vibro bench` writes its files with the speed/error report: `--quick` (slow tier)
//! checked in full, statistics included; `--smoke` (its twin) checked for every section,
//! row and key, and what holds at any size.

use crate::common;

use serde_json::Value;

/// The files a bench writes, with its two JSON reports read.
fn run_bench(name: &str, size: &str) -> (std::path::PathBuf, Value, String, Value) {
    let dir = common::run_into_temp_dir(name, &["bench", size]);
    for file in [
        "bench.md",
        "bench.json",
        "bench.svg",
        "bench_impact_rate.svg",
        "bench_l1_displacement.svg",
        "exact.md",
        "exact.json",
    ] {
        assert!(dir.join(file).metadata().unwrap().len() > 1000, "{file}");
    }
    let read = |file: &str| std::fs::read_to_string(dir.join(file)).unwrap();
    let v: Value = serde_json::from_str(&read("bench.json")).unwrap();
    let exact: Value = serde_json::from_str(&read("exact.json")).unwrap();
    let md = read("bench.md");
    (dir, v, md, exact)
}

/// What holds at every size: every section and row there, the deterministic tables
/// exact, nothing printed as NaN.
fn check_structure(v: &Value, md: &str, steps: usize) {
    check_run_rows(v, steps);
    check_rates(v, md);
    check_scaling(v);
    check_ladder_rows(v);
    check_weak_orders(v);
    check_work_precision(v);
    assert!(v["provenance"].as_str().unwrap().contains("commit"));
    check_outputs_and_sizes(v);
    check_time_to_error(v);
    check_analytic_accuracy(v);
}

#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn quick_bench_writes_the_report() {
    let (dir, v, md, exact) = run_bench("bench", "--quick");
    assert_eq!((&v["size"], &v["quick"]), (&"quick".into(), &true.into()));
    check_structure(&v, &md, 3);
    check_splitting_bias(&v);
    check_coupled_biases(&v);
    check_l1_noise(&v);
    check_exact_memory(&exact);
    std::fs::remove_dir_all(&dir).ok();
}

/// The quick bench's twin: the same sections in seconds.
#[test]
fn smoke_bench_writes_every_section() {
    let (dir, v, md, exact) = run_bench("bench-smoke", "--smoke");
    assert_eq!((&v["size"], &v["quick"]), (&"smoke".into(), &true.into()));
    assert!(md.contains("smoke run"), "{md}");
    check_structure(&v, &md, 2);
    assert_eq!(exact["agreement"].as_array().unwrap().len(), 1, "{exact}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The independent runs: every scheme at every r and step, Euler unstable where it is.
fn check_run_rows(v: &Value, steps: usize) {
    let ladder = v["runs"].as_array().unwrap();
    assert_eq!(
        ladder.len(),
        3 * 3 * steps,
        "3 restitutions x 3 schemes x the steps"
    );
    // Euler at h = 0.2 with light damping and r = 1 is found unstable, not printed as NaN.
    let euler = ladder
        .iter()
        .find(|r| r["scheme"] == "euler" && r["r"] == 1.0 && r["dt"] == 0.2)
        .unwrap();
    assert!(euler["unstable"].as_str().unwrap().contains("euler"));
}

/// The splitting scheme at r = 1 against the exact law: small bias, with its standard
/// error.
fn check_splitting_bias(v: &Value) {
    let ladder = v["runs"].as_array().unwrap();
    for row in ladder
        .iter()
        .filter(|r| r["scheme"].as_str().unwrap().starts_with("splitting") && r["r"] == 1.0)
    {
        let bias = row["mean_energy"]["bias"].as_f64().unwrap();
        let se = row["mean_energy"]["stderr"].as_f64().unwrap();
        assert!(se > 0.0 && bias.abs() < 0.02 + 4.0 * se, "{row}");
    }
}

/// The single-core rates and the report's text.
fn check_rates(v: &Value, md: &str) {
    assert!(v["gaussian_floor"]["one_core"].as_f64().unwrap() > 1e6);
    // Single-core rates, including the step measured alone on replayed variates:
    // positive and finite (timings, so no bound on their values).
    for k in [
        "splitting",
        "splitting_default_sampling",
        "splitting_replayed_variates",
        "splitting_replayed_variates_unsampled",
        "euler",
        "splitting-3pt",
    ] {
        let rate = v["single_core"][k].as_f64().unwrap();
        assert!(rate.is_finite() && rate > 1e5, "{k}: {rate}");
    }
    assert!(md.contains("the step and impact tally alone"), "{md}");
    assert!(!md.contains("NaN") && !md.contains(" inf"), "{md}");
}

/// The parallel scaling section.
fn check_scaling(v: &Value) {
    // The scaling section: three positive rates and efficiencies that are their ratios
    // (no bound on the values themselves: they are timings).
    let sc = &v["parallel_scaling"];
    let get = |k: &str| sc[k].as_f64().unwrap();
    let threads = sc["threads"].as_f64().unwrap();
    assert!(threads >= 1.0);
    for k in [
        "one_thread",
        "ensemble_on_all_threads",
        "independent_copies_at_once",
    ] {
        assert!(get(k) > 1e6, "{k}");
    }
    let ratio = get("ensemble_on_all_threads") / (threads * get("one_thread"));
    assert!((get("efficiency") - ratio).abs() < 1e-12);
}

/// The coupled ladder's rows: six steps x two quantities at each r.
fn check_ladder_rows(v: &Value) {
    // Every bias relative to the exact value, with a positive finite standard error.
    let coupled = v["ladder"].as_array().unwrap();
    assert_eq!(coupled.len(), 3 * 6 * 2);
    for row in coupled {
        let se = row["bias_se"].as_f64().unwrap();
        assert!(
            se > 0.0 && se.is_finite() && row["bias"].as_f64().is_some(),
            "{row}"
        );
        assert_eq!(row["scheme"], "splitting");
        assert!(["chained", "direct"].contains(&row["estimate"].as_str().unwrap()));
    }
}

/// The coupled ladder's biases, resolved where they must be: at the coarsest step the
/// splitting scheme's E[H] bias is resolved and negative (about -1 %).
fn check_coupled_biases(v: &Value) {
    let coupled = v["ladder"].as_array().unwrap();
    // At r = 0.5 the scheme misses slow impacts (a total impact rate 1-2 % low at the
    // finest step, converging like h^0.5): the chain's tail below the ladder is as
    // uncertain as that, so the rung's own run against the exact rate measures it (to
    // about 4e-3 on the quick budget, 4e-4 on the full one).
    let slow = coupled
        .iter()
        .find(|x| x["r"] == 0.5 && x["h"] == 0.00625 && x["quantity"] == "impact_rate")
        .unwrap();
    let (bias, se) = (
        slow["bias"].as_f64().unwrap(),
        slow["bias_se"].as_f64().unwrap(),
    );
    assert_eq!(slow["estimate"], "direct", "{slow}");
    assert!(
        bias < 0.0 && bias > -0.03 && bias.abs() > 2.0 * se,
        "{slow}"
    );
    for r in [1.0, 0.9, 0.5] {
        let coarsest = coupled
            .iter()
            .find(|x| x["r"] == r && x["h"] == 0.2 && x["quantity"] == "mean_energy")
            .unwrap();
        let (bias, se) = (
            coarsest["bias"].as_f64().unwrap(),
            coarsest["bias_se"].as_f64().unwrap(),
        );
        assert!(
            bias < -0.005 && bias > -0.02 && bias.abs() > 3.0 * se,
            "{coarsest}"
        );
    }
}

/// The fitted weak orders.
fn check_weak_orders(v: &Value) {
    // Fitted orders: an interval exactly when an order, around it.
    for o in v["weak_orders"].as_array().unwrap() {
        assert_eq!(o["order"].is_null(), o["interval"].is_null(), "{o}");
        if let Some(p) = o["order"].as_f64() {
            let ci = o["interval"].as_array().unwrap();
            assert!(
                ci[0].as_f64().unwrap() < p && p < ci[1].as_f64().unwrap(),
                "{o}"
            );
        }
    }
}

/// The work-precision diagrams' points.
fn check_work_precision(v: &Value) {
    // Work-precision points: positive finite seconds and errors, every method present.
    let work = v["work_precision"].as_array().unwrap();
    for method in ["splitting", "euler", "exact", "theory corrected"] {
        assert!(work.iter().any(|p| p["method"] == method), "{method}");
    }
    for p in work {
        let (s, e) = (p["seconds"].as_f64().unwrap(), p["error"].as_f64().unwrap());
        assert!(s > 0.0 && s.is_finite() && e >= 0.0 && e.is_finite(), "{p}");
    }
    // One diagram per measure: at each r, the splitting scheme, the exact solver and the
    // corrected theory in each.
    for quantity in ["mean_energy", "impact_rate", "l1_displacement"] {
        for r in [1.0, 0.9, 0.5] {
            for method in ["splitting", "exact", "theory corrected"] {
                assert!(
                    work.iter()
                        .any(|p| p["quantity"] == quantity && p["r"] == r && p["method"] == method),
                    "{quantity} {r} {method}"
                );
            }
        }
    }
}

/// The L1 distances of the histograms, split into noise and bias.
fn check_l1_noise(v: &Value) {
    // The histograms' L1 distances split into noise and bias: Euler's large bias at
    // r = 0.5, h = 0.2 (L1 about 0.19) stands far above its noise (about 5e-3); the
    // splitting scheme's at h = 0.05 is within a factor two of its noise either way.
    let ladder = v["runs"].as_array().unwrap();
    let l1 = |scheme: &str, r: f64, dt: f64| {
        let row = ladder
            .iter()
            .find(|x| x["scheme"] == scheme && x["r"] == r && x["dt"] == dt)
            .unwrap();
        let n = &row["l1_displacement_noise"];
        (n["l1"].as_f64().unwrap(), n["noise"].as_f64().unwrap())
    };
    let (euler_l1, euler_noise) = l1("euler", 0.5, 0.2);
    assert!(euler_l1 > 10.0 * euler_noise && euler_noise > 0.0);
    let (split_l1, split_noise) = l1("splitting", 1.0, 0.05);
    assert!(split_l1 < 2.0 * split_noise && split_l1 > 0.5 * split_noise);
}

/// The E[H]-only run beside the full one, and the cost at every ensemble size.
fn check_outputs_and_sizes(v: &Value) {
    // E[H] alone: the same numbers as the full run (a timing beside it, not bounded).
    let outputs = &v["outputs"];
    assert_eq!(outputs["identical"], true, "{outputs}");
    let speedup = outputs["speedup"].as_f64().unwrap();
    assert!(speedup.is_finite() && speedup > 0.0, "{outputs}");
    // Ensemble sizes: 1, 2, 4, 8 and 32 paths, each target min(P, 8) / 8 of the
    // 32-path rate (timings, not bounded).
    let sizes = v["ensemble_sizes"]["rows"].as_array().unwrap();
    let paths: Vec<u64> = sizes.iter().map(|r| r["paths"].as_u64().unwrap()).collect();
    assert_eq!(paths, [1, 2, 4, 8, 32]);
    let full = sizes[4]["path_steps_per_second"].as_f64().unwrap();
    for row in sizes {
        let (p, target) = (
            row["paths"].as_u64().unwrap(),
            row["target"].as_f64().unwrap(),
        );
        assert_eq!(target, full * p.min(8) as f64 / 8.0, "{row}");
        assert!(row["step_alone"].as_f64().unwrap() > 0.0, "{row}");
    }
}

/// The least times to a target error.
fn check_time_to_error(v: &Value) {
    // Least times: a step exactly when a time (Monte Carlo), every r and target.
    let reach = v["time_to_error"].as_array().unwrap();
    assert_eq!(reach.len(), 3 * (3 + 1) * 2);
    for t in reach.iter().filter(|t| t["method"] != "exact") {
        assert_eq!(t["h"].is_null(), t["seconds"].is_null(), "{t}");
    }
}

/// The analytic path's accuracy tables.
fn check_analytic_accuracy(v: &Value) {
    // The analytic accuracy tables, against the tests' mpmath references: the AGM's
    // error falls with each step and the default reaches a few ulp; the defaults of
    // T4 and R, p(H) and p_X1 are within the tests' budgets; a tolerance under the
    // panels' round-off floor is reported as not converged, never as a number.
    let acc = &v["analytic_accuracy"];
    let agm = acc["k_and_e"].as_array().unwrap();
    let k_errors: Vec<f64> = agm.iter().map(|r| r["k_error"].as_f64().unwrap()).collect();
    assert_eq!(agm.len(), 7);
    assert!(
        k_errors[..6].windows(2).all(|w| w[1] < w[0]),
        "{k_errors:?}"
    );
    assert!(k_errors[6] < 2e-15 && agm[6]["steps"] == "default");
    let default_row = |key: &str| {
        let rows = acc[key].as_array().unwrap();
        rows.iter()
            .find(|r| {
                r["default"] == true
                    || r["tolerance"]
                        .as_str()
                        .is_some_and(|t| t.contains("default"))
            })
            .unwrap()
            .clone()
    };
    let orbit = default_row("t4_and_r");
    assert!(
        orbit["t4_error"].as_f64().unwrap() < 2e-15 && orbit["r_error"].as_f64().unwrap() < 2e-15
    );
    assert!(default_row("pdf_energy")["error"].as_f64().unwrap() < 1e-12);
    assert!(default_row("pdf_displacement")["error"].as_f64().unwrap() < 1e-10);
    let floor = acc["pdf_displacement"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["tolerance"] == 1e-14)
        .unwrap();
    assert!(
        floor["failed"].as_u64().unwrap() > 0 && floor["error"].is_null(),
        "{floor}"
    );
}

/// The exact solver's peak memory at `1e-4` is its own solve's (`vibro pdf --theory
/// exact` at the defaults peaks at 0.1 GB as a process), not what the bench's other
/// stages left resident (0.38 GB on the quick budget, 0.7 GB on the full one).
fn check_exact_memory(exact: &Value) {
    let cost = &exact["default_costs"][0];
    assert_eq!(cost["tol"], 1e-4, "{cost}");
    let peak = cost["peak_memory_bytes"].as_f64();
    if cfg!(target_os = "linux") {
        let peak = peak.unwrap();
        assert!(peak > 3e7 && peak < 2.5e8, "{cost}");
    }
}
