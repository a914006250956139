//! Determinism of `vibro simulate` across thread counts and slices merged by `vibro merge`.

use crate::common::vibro;
use serde_json::Value;
use std::process::Command;

/// The result without what may differ between equivalent runs.
fn result(text: &str) -> Value {
    let mut v: Value = serde_json::from_str(text).expect("JSON");
    v.as_object_mut().unwrap().remove("wall_seconds");
    v["sim"].as_object_mut().unwrap().remove("threads");
    v
}

const RUN: [&str; 14] = [
    "simulate",
    "--paths",
    "10",
    "--time",
    "60",
    "--burn",
    "10",
    "--dt",
    "0.02",
    "--r",
    "0.7",
    "--seed",
    "42",
    "--joint-bins=8",
];

#[test]
fn thread_count_changes_no_printed_number() {
    let mut outputs = Vec::new();
    for threads in ["1", "2", "4"] {
        let mut args = RUN.to_vec();
        args.extend(["--threads", threads]);
        let (code, out, err) = vibro(&args);
        assert_eq!(code, Some(0), "{err}");
        outputs.push(result(&out));
    }
    assert_eq!(outputs[0], outputs[1]);
    assert_eq!(outputs[0], outputs[2]);
    let v = &outputs[0];
    for key in [
        "params",
        "sim",
        "mean_energy",
        "impact_rate",
        "histograms",
        "path_steps",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    for h in ["energy", "displacement", "velocity"] {
        let hist = &v["histograms"][h];
        assert_eq!(
            hist["edges"].as_array().unwrap().len(),
            hist["density"].as_array().unwrap().len() + 1
        );
    }
    assert!(v["mean_energy"]["stderr"].as_f64().unwrap() > 0.0);
    // 10 paths x (10 + 60) / 0.02 steps.
    assert_eq!(v["path_steps"].as_u64(), Some(10 * 3500));
}

#[test]
fn slices_merge_into_exactly_the_whole_run() {
    let dir = std::env::temp_dir().join(format!("vibro-merge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for (i, range) in ["7..10", "0..3", "3..7"].iter().enumerate() {
        let mut args = RUN.to_vec();
        args.extend(["--path-range", range, "--threads", "1"]);
        let (code, out, err) = vibro(&args);
        assert_eq!(code, Some(0), "{err}");
        let file = dir.join(format!("slice{i}.json"));
        std::fs::write(&file, out).unwrap();
        files.push(file.display().to_string());
    }
    let mut args = vec!["merge"];
    args.extend(files.iter().map(String::as_str));
    let (code, merged, err) = vibro(&args);
    assert_eq!(code, Some(0), "{err}");
    let (_, whole, _) = vibro(&RUN);
    assert_eq!(result(&merged), result(&whole));
    // Overlapping or gapped slices are refused.
    let (code, _, err) = vibro(&["merge", &files[0], &files[1]]);
    assert_eq!(code, Some(2));
    assert!(err.contains("do not continue"), "{err}");
    // Slices that tile only part of the study: refused, or merged with --partial and
    // marked so, their numbers those of a run over those paths.
    let (code, out, err) = vibro(&["merge", &files[1], &files[2]]);
    assert_eq!(code, Some(2), "{err}");
    assert!(out.is_empty(), "{out}");
    assert!(
        err.contains("cover paths 0..7 of the study's 0..10 (3 missing)")
            && err.contains("--partial"),
        "{err}"
    );
    let (code, part, err) = vibro(&["merge", "--partial", &files[1], &files[2]]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("warning: a partial merge"), "{err}");
    let part: Value = serde_json::from_str(&part).unwrap();
    assert_eq!(part["partial"], Value::Bool(true));
    assert_eq!(part["sim"]["path_range"], serde_json::json!([0, 7]));
    let mut args = RUN.to_vec();
    args.extend(["--path-range", "0..7"]);
    let (_, slice, _) = vibro(&args);
    let slice: Value = serde_json::from_str(&slice).unwrap();
    assert_eq!(part["mean_energy"], slice["mean_energy"]);
    assert_eq!(part["paths"], slice["paths"]);
    assert!(result(&merged).get("partial").is_none());
    // A slice of another study: the message names the flag that differs.
    let mut args: Vec<&str> = RUN
        .iter()
        .map(|&a| if a == "42" { "99" } else { a })
        .collect();
    args.extend(["--path-range", "3..7"]);
    let (_, other, _) = vibro(&args);
    let other_file = dir.join("other.json");
    std::fs::write(&other_file, other).unwrap();
    let (code, _, err) = vibro(&["merge", &files[1], &other_file.display().to_string()]);
    assert_eq!(code, Some(2));
    assert!(
        err.contains(": --seed differ from ") && err.contains("only --path-range may differ"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn simulate_rejects_bad_input_with_status_2() {
    for (args, needle) in [
        (vec!["simulate", "--paths", "0"], "--paths"),
        (vec!["simulate", "--dt", "0"], "--dt"),
        (vec!["simulate", "--dt", "nan"], "--dt"),
        (vec!["simulate", "--time", "-1"], "--time"),
        (vec!["simulate", "--bins", "0"], "--bins"),
        (vec!["simulate", "--bins", "100000"], "--bins"),
        (vec!["simulate", "--threads", "0"], "--threads"),
        (vec!["simulate", "--path-range", "5..2"], "--path-range"),
        (vec!["simulate", "--path-range", "0..999"], "--path-range"),
        (vec!["simulate", "--scheme", "rk4"], "--scheme"),
        (vec!["simulate", "--r", "1", "--b", "0"], "stationary"),
        (vec!["merge", "/nonexistent/file.json"], "cannot read"),
    ] {
        let (code, out, err) = vibro(&args);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        // One line, or clap's whole message for a value it cannot parse.
        let clap = err.contains("For more information, try '--help'.");
        assert!(
            out.is_empty() && (clap || err.trim_end().lines().count() == 1),
            "{args:?}: {err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // Euler beyond its stability limit: a clear error naming scheme and step, no NaN.
    let (code, out, err) = vibro(&[
        "simulate", "--scheme", "euler", "--dt", "0.2", "--r", "1", "--paths", "2", "--time",
        "100000",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        out.is_empty() && err.contains("euler") && err.contains("0.2"),
        "{err}"
    );
}

/// The level of the lockstep loop a `vibro` run takes with `VIBRO_SIMD=cap` (`None`: no
/// cap), from `vibro --version`.
fn simd_level_ran(cap: Option<&str>) -> String {
    let mut command = Command::new(env!("CARGO_BIN_EXE_vibro"));
    command.arg("--version").env_remove("VIBRO_SIMD");
    if let Some(cap) = cap {
        command.env("VIBRO_SIMD", cap);
    }
    let out = command.output().expect("vibro runs");
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().find_map(|l| l.strip_prefix("SIMD: "));
    let level = line.and_then(|l| l.split_whitespace().next());
    level
        .unwrap_or_else(|| panic!("no SIMD line in {text:?}"))
        .to_string()
}

const LEVELS: [&str; 3] = ["none", "avx2", "avx512"];

/// The levels this processor runs, best last; those above it are not run here (said on
/// stderr, and `.ci/run` prints them). `VIBRO_REQUIRE_SIMD=avx512` makes a processor
/// without it a failure instead.
fn simd_levels_here() -> Vec<&'static str> {
    let best = simd_level_ran(None);
    let position = LEVELS.iter().position(|l| *l == best).unwrap();
    for (i, level) in LEVELS.iter().enumerate() {
        // A cap at or below the best is the level that runs; above it, the best.
        let expected = LEVELS[i.min(position)];
        assert_eq!(simd_level_ran(Some(level)), expected, "VIBRO_SIMD={level}");
    }
    if let Ok(required) = std::env::var("VIBRO_REQUIRE_SIMD") {
        let needed = LEVELS.iter().position(|l| *l == required).expect("a level");
        assert!(
            needed <= position,
            "VIBRO_REQUIRE_SIMD={required}, but this processor's best is {best}"
        );
    }
    for level in &LEVELS[position + 1..] {
        eprintln!("not run here: the {level} level (this processor's best is {best})");
    }
    LEVELS[..=position].to_vec()
}

#[test]
fn every_simd_level_prints_the_same_numbers() {
    // 77 paths: two lockstep groups of 32, one of 8, one of 4 and one single path; r = 0.05 for
    // sticking and chatter, r = 0.7 for ordinary impacts; the splitting kernel and
    // Euler on the vectorised variates. Each level this processor has is compared with
    // the baseline (the level that ran checked by `vibro --version`).
    let levels = simd_levels_here();
    assert!(
        levels.len() >= 2 || !cfg!(target_arch = "x86_64"),
        "{levels:?}"
    );
    for (scheme, r) in [
        ("splitting", "0.05"),
        ("splitting", "0.7"),
        ("euler", "0.7"),
    ] {
        let args = [
            "simulate",
            "--scheme",
            scheme,
            "--paths",
            "77",
            "--time",
            "50",
            "--burn",
            "5",
            "--dt",
            if scheme == "euler" { "0.01" } else { "0.05" },
            "--r",
            r,
            "--seed",
            "3",
            "--joint-bins=8",
            "--format",
            "json",
        ];
        let runs: Vec<Value> = levels
            .iter()
            .map(|level| {
                let out = Command::new(env!("CARGO_BIN_EXE_vibro"))
                    .args(args)
                    .env("VIBRO_SIMD", level)
                    .output()
                    .expect("vibro runs");
                assert!(out.status.success(), "{scheme} r = {r} at {level}");
                result(std::str::from_utf8(&out.stdout).unwrap())
            })
            .collect();
        assert!(runs[0]["impact_rate"]["value"].as_f64().unwrap() > 0.0);
        if r == "0.05" {
            assert!(runs[0]["stick_rate"]["value"].as_f64().unwrap() > 0.0);
        }
        for (level, run) in levels.iter().zip(&runs).skip(1) {
            assert_eq!(&runs[0], run, "{scheme} r = {r}: {level} against none");
        }
    }
}

#[test]
fn default_sampling_is_eight_samples_per_impact_cycle() {
    // `--sample-every auto` (the default) samples every pi / (8 omega) in time, omega the
    // Duffing frequency sqrt(a + (3/4) c_e A^2) at the amplitude A of the energy scale
    // h = f_e^2 / (2 b_e + 4 sqrt(a) (1 - r) / pi), U(A) = a A^2/2 + c_e A^4/4 = h.
    let sample_every = |extra: &[&str]| -> u64 {
        let mut args = vec!["simulate", "--paths", "2", "--burn", "0"];
        args.extend_from_slice(extra);
        if !extra.contains(&"--time") {
            args.extend_from_slice(&["--time", "10"]);
        }
        args.extend_from_slice(&["--format", "json"]);
        let (code, out, err) = vibro(&args);
        assert_eq!(code, Some(0), "{args:?}: {err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        v["sim"]["sample_every"].as_u64().unwrap()
    };
    let expected = |a: f64, b: f64, c: f64, f: f64, r: f64, dt: f64| -> u64 {
        let h = f * f / (2.0 * b + 4.0 * a.sqrt() * (1.0 - r) / std::f64::consts::PI);
        let amp_sq = if c == 0.0 {
            2.0 * h / a
        } else {
            ((a * a + 4.0 * c * h).sqrt() - a) / c
        };
        let omega = (a + 0.75 * c * amp_sq).sqrt();
        (std::f64::consts::PI / (8.0 * omega * dt)).floor() as u64
    };
    // The defaults (eps = 0.01: b_e = c_e = 0.01, f_e = 0.1): 39 steps of 0.01.
    assert_eq!(expected(1.0, 0.01, 0.01, 0.1, 0.9, 0.01), 39);
    assert_eq!(sample_every(&[]), 39);
    assert_eq!(sample_every(&["--sample-every", "auto"]), 39);
    assert_eq!(sample_every(&["--sample-every=4"]), 4);
    // A stiff model samples more often, a coarse step fewer steps apart.
    let stiff = ["--eps", "1", "--c", "100"];
    assert_eq!(
        sample_every(&stiff),
        expected(1.0, 1.0, 100.0, 1.0, 0.9, 0.01)
    );
    assert_eq!(sample_every(&stiff), 12);
    assert_eq!(sample_every(&["--dt", "0.1"]), 3);
    // A run shorter than the interval samples at its last step.
    assert_eq!(sample_every(&["--time", "0.05"]), 5);
}

/// A file that is not a run, or a run whose per-path table was cut, is refused with
/// exit status 2 and a message naming the file and what is wrong, and nothing printed.
#[test]
fn merge_refuses_files_that_are_not_whole_runs() {
    let dir = std::env::temp_dir().join(format!("vibro-merge-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut args = RUN.to_vec();
    args.extend(["--path-range", "0..5"]);
    let (code, out, err) = vibro(&args);
    assert_eq!(code, Some(0), "{err}");
    let good = dir.join("good.json");
    std::fs::write(&good, &out).unwrap();
    let mut cut: Value = serde_json::from_str(&out).unwrap();
    cut["paths"]["sticks"].as_array_mut().unwrap().pop();
    let cases = [
        (
            "not_a_run.json",
            r#"{"params": {}}"#.to_string(),
            "missing field",
        ),
        (
            "cut.json",
            cut.to_string(),
            "the per-path arrays do not match sim.path_range",
        ),
    ];
    for (name, text, message) in cases {
        let file = dir.join(name);
        std::fs::write(&file, text).unwrap();
        let (code, out, err) = vibro(&["merge", good.to_str().unwrap(), file.to_str().unwrap()]);
        assert_eq!(code, Some(2), "{name}: {err}");
        assert!(out.is_empty(), "{name}: printed {out}");
        assert!(err.contains(name) && err.contains(message), "{name}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
