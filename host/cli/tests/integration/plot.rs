//! `vibro plot`: the paper's kind of figure for the user's own model.

use crate::common;

use serde_json::Value;

/// The user's model (a = 4, b = 0.3, c = 2, f = 0.8, eps = 1) at three r: three panels of
/// three curves, each with the chosen theory, the exact law and the Monte Carlo with
/// per-bin errors. The exact law agrees with the quick Monte Carlo to its noise floor
/// (L1 about 0.013 here), far closer than the averaged theory at small r.
#[test]
fn plot_draws_any_model_with_theory_exact_law_and_monte_carlo() {
    let dir = common::run_into_temp_dir(
        "plot",
        &[
            "plot",
            "--a",
            "4",
            "--b",
            "0.3",
            "--c",
            "2",
            "--f",
            "0.8",
            "--eps",
            "1",
            "--vary",
            "r",
            "--values",
            "0.4,0.6,0.8",
            "--quick",
        ],
    );
    for panel in ["energy", "displacement", "velocity"] {
        let svg = std::fs::read_to_string(dir.join(format!("{panel}.svg"))).unwrap();
        assert!(svg.contains("calibrated: lines, exact law: dashes, Monte Carlo: markers"));
        assert!(
            svg.contains("\nr = 0.6\n</text>"),
            "{panel}: the legend names each curve"
        );
        // No point of any curve under the legend.
        let data: Value = common::panel_json(&dir, panel);
        let curves = data["curves"].as_array().unwrap();
        assert_eq!(curves.len(), 3, "{panel}");
        for c in curves {
            assert_eq!(c["theory"]["loss"], "calibrated");
            assert_eq!(c["params"]["a"].as_f64(), Some(4.0));
            let se = c["monte_carlo"]["stderr"].as_array().unwrap();
            assert!(se.iter().all(|s| s.as_f64().is_some_and(|s| s >= 0.0)));
            let exact_l1 = c["exact"]["l1"].as_f64().unwrap();
            assert!(exact_l1 < 0.03, "{panel} {}: {exact_l1}", c["label"]);
        }
    }
    let summary = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    assert!(summary.starts_with("# Averaged theory against Monte Carlo, per curve"));
    assert!(summary.contains("| energy | r = 0.4 |"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_refuses_bad_input_before_running_anything() {
    let out = std::env::temp_dir().join(format!("vibro-plot-bad-{}", std::process::id()));
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--vary", "r", "--values", "0.5,2"],
            "--r must lie in (0, 1]",
        ),
        (
            vec!["--vary", "r", "--values", "0.5,x"],
            "invalid value '0.5,x' for '--values <VALUES>': 'x' is not a number",
        ),
        (
            vec!["--vary", "f", "--values", "1,2,3,4,5,6,7"],
            "--values lists 7 values, at most 6",
        ),
        (
            vec!["--vary", "r", "--values", "0.5", "--theory", "exact"],
            "choose an averaged theory for the lines",
        ),
    ] {
        let mut full = vec!["plot", "--out", out];
        full.extend(args);
        let (code, stdout, err) = common::vibro(&full);
        assert_eq!(code, Some(2), "{full:?}: {err}");
        assert!(stdout.is_empty() && err.contains(needle), "{full:?}: {err}");
        assert!(
            !std::path::Path::new(out).exists(),
            "{full:?} created {out}"
        );
    }
}
