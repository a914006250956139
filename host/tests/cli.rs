//! The command-line contract of issue 2: names, flags, JSON keys, exit statuses.

use std::process::{Command, Output};

fn vibro(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vibro"))
        .args(args)
        .output()
        .expect("vibro runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = vibro(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON object")
}

/// Exit status 2, one line on stderr naming `needle`, nothing on stdout.
fn rejects(args: &[&str], needle: &str) {
    let out = vibro(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: one line, got {err:?}"
    );
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"));
}

#[test]
fn stats_json_has_the_contract_keys_and_exact_gibbs_values() {
    let v = json(&["stats", "--r", "1", "--format", "json"]);
    for key in [
        "mean_energy",
        "mean_displacement",
        "velocity_variance",
        "impact_rate",
        "b_eff",
        "c_eff",
        "f_eff",
        "params",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // r = 1: the Gibbs law (tests/reference/gibbs.txt, first row): E[x2^2] = f_e^2 / (2 b_e).
    let var = v["velocity_variance"].as_f64().unwrap();
    assert!((var - 0.5).abs() < 1e-12, "{var}");
    let rate = v["impact_rate"].as_f64().unwrap();
    assert!((rate / 0.31948275898594414 - 1.0).abs() < 1e-10, "{rate}");
    assert_eq!(v["params"]["eps"].as_f64(), Some(0.01));
}

#[test]
fn pdf_json_arrays_have_equal_length() {
    for kind in ["energy", "displacement", "velocity"] {
        let v = json(&[
            "pdf", kind, "--grid", "7", "--max", "1.5", "--format", "json",
        ]);
        let (x, p) = (v["x"].as_array().unwrap(), v["pdf"].as_array().unwrap());
        assert_eq!((x.len(), p.len()), (7, 7), "{kind}");
        assert!(p.iter().all(|p| p.as_f64().unwrap() >= 0.0));
        assert!(v["params"].is_object());
    }
    let v = json(&[
        "pdf", "velocity", "--grid", "5", "--max", "2", "--format", "json",
    ]);
    assert_eq!(
        v["x"][0].as_f64(),
        Some(-2.0),
        "velocity grids are symmetric"
    );
    let v = json(&[
        "pdf", "joint", "--grid", "4", "--max", "1", "--format", "json",
    ]);
    for key in ["x1", "x2", "pdf"] {
        assert_eq!(v[key].as_array().unwrap().len(), 16, "{key}");
    }
    let v = json(&["pdf", "joint", "--at", "0.5:-0.2,1:0.3", "--format", "json"]);
    assert_eq!(v["x2"][0].as_f64(), Some(-0.2));
}

#[test]
fn negative_values_and_equals_syntax_are_accepted() {
    let out = vibro(&["pdf", "velocity", "--at", "-1.5,0,1.5", "--r=0.7"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "x,pdf");
    assert_eq!(lines.len(), 4);
    assert!(lines[1].starts_with("-1.5,"));
    // Symmetry of p_X2, to the last digit.
    assert_eq!(lines[1].split(',').nth(1), lines[3].split(',').nth(1));
    assert!(vibro(&["pdf", "velocity", "--at=-1.5,0,1.5"])
        .status
        .success());
}

#[test]
fn bad_input_exits_2_with_one_line_naming_the_flag() {
    rejects(&["pdf", "energy", "--at", "-1"], "--at");
    rejects(&["pdf", "displacement", "--at", "0.5,-0.1"], "--at");
    rejects(&["pdf", "energy", "--at", ""], "--at");
    rejects(&["pdf", "energy", "--at", "1,,2"], "--at");
    rejects(&["pdf", "energy", "--at", "1,x"], "--at");
    rejects(&["pdf", "energy", "--at", "nan"], "--at");
    rejects(&["pdf", "joint", "--at", "0.5"], "--at");
    rejects(&["pdf", "energy", "--grid", "0"], "--grid");
    rejects(&["pdf", "energy", "--grid", "10", "--max", "-1"], "--max");
    rejects(&["pdf", "energy", "--grid", "10", "--max", "inf"], "--max");
    rejects(&["stats", "--r", "1.5"], "--r");
    rejects(&["stats", "--r", "0"], "--r");
    rejects(&["stats", "--a", "nan"], "--a");
    rejects(&["stats", "--f", "0"], "--f");
    rejects(&["stats", "--b", "-1"], "--b");
    rejects(&["stats", "--eps", "0"], "--eps");
    rejects(&["stats", "--a", "-1"], "not supported yet");
    rejects(&["stats", "--c", "-1"], "not supported yet");
    rejects(&["stats", "--b", "0", "--r", "1"], "no stationary density");
    rejects(&["stats", "--loss", "magic"], "--theory");
    rejects(&["stats", "--theory", "magic"], "--theory");
    rejects(&["pdf", "wobble"], "wobble");
    rejects(&["stats", "--r", "abc"], "--r");
    rejects(&["stats", "--r", "inf"], "--r");
    rejects(&["stats", "--eps", "-inf"], "--eps");
    rejects(&["stats", "--f", "1e-200", "--eps", "1e-200"], "--eps");
    rejects(&["pdf", "energy", "--grid", "100000000"], "--grid");
    rejects(&["pdf", "joint", "--grid", "5000"], "--grid");
    rejects(&["simulate", "--joint-bins", "1000"], "--joint-bins");
    rejects(&["simulate", "--stick", "nan"], "--stick");
    rejects(&["simulate", "--sample-every", "0"], "--sample-every");
    rejects(&["simulate", "--sample-every=often"], "--sample-every");
    rejects(&["figure", "fig9"], "fig9");
    rejects(
        &["figure", "fig1", "--out", "/proc/vibro-cannot-write-here"],
        "--out",
    );
}

#[test]
fn help_lists_examples() {
    for args in [
        vec!["--help"],
        vec!["pdf", "--help"],
        vec!["stats", "--help"],
    ] {
        let out = vibro(&args);
        assert!(out.status.success());
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Examples:"),
            "{args:?}"
        );
    }
}

#[test]
fn tails_print_zero_not_nan() {
    let out = vibro(&["pdf", "energy", "--at", "0,1e3,1e12", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p: Vec<f64> = v["pdf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(p[0] > 0.0 && p[1] == 0.0 && p[2] == 0.0);
    let text =
        String::from_utf8(vibro(&["pdf", "displacement", "--at", "0,10,1e300"]).stdout).unwrap();
    assert!(!text.to_lowercase().contains("nan") && !text.contains("inf"));
}

#[test]
fn no_partial_files_on_failure() {
    let dir = std::env::temp_dir().join(format!("vibro-nofile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A read-only directory: the figure command fails before writing anything.
    let ro = dir.join("ro");
    std::fs::create_dir_all(&ro).unwrap();
    let mut perm = std::fs::metadata(&ro).unwrap().permissions();
    perm.set_readonly(true);
    std::fs::set_permissions(&ro, perm).unwrap();
    let out = vibro(&["figure", "fig2a", "--quick", "--out", ro.to_str().unwrap()]);
    // root may write anyway; then the run succeeds and leaves complete files only.
    let names: Vec<String> = std::fs::read_dir(&ro)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    if out.status.code() == Some(2) {
        assert!(names.is_empty(), "{names:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn completions_and_the_man_page_come_from_the_clap_definitions() {
    for (shell, marker) in [
        ("bash", "_vibro()"),
        ("zsh", "#compdef vibro"),
        ("fish", "complete -c vibro"),
    ] {
        let out = vibro(&["completions", shell]);
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.contains(marker), "{shell}: no {marker}");
        for command in ["simulate", "compare", "validity", "completions"] {
            assert!(text.contains(command), "{shell} completes {command}");
        }
    }
    let out = vibro(&["man"]);
    assert!(out.status.success());
    let page = String::from_utf8(out.stdout).unwrap();
    assert!(
        page.contains(".TH vibro 1") && page.contains("vibro\\-simulate"),
        "{page}"
    );
    let out = vibro(&["completions", "tcsh"]);
    assert_eq!(out.status.code(), Some(2));
}
