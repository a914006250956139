//! `vibro simulate --outputs`: a run computes and writes what it is asked for, and what it
//! writes is bit for bit what the full run writes for the same flags.

use crate::common;

use serde_json::Value;

/// The JSON of a successful `vibro simulate FLAGS`.
fn simulate(flags: &[&str]) -> Value {
    let mut args = vec!["simulate", "--paths", "64", "--time", "400", "--burn", "50"];
    args.extend_from_slice(flags);
    let (status, stdout, stderr) = common::vibro(&args);
    assert_eq!(status, Some(0), "{args:?}: {stderr}");
    serde_json::from_str(&stdout).unwrap()
}

/// The keys of a run's JSON, sorted.
fn keys(v: &Value) -> Vec<String> {
    v.as_object().unwrap().keys().cloned().collect()
}

#[test]
fn each_output_alone_equals_the_full_runs_bit_for_bit() {
    let full = simulate(&["--joint-bins", "8"]);
    let always = ["params", "path_steps", "sim", "wall_seconds"];
    let cases: [(&str, &[&str]); 5] = [
        ("mean_energy", &["mean_energy"]),
        ("impact_rate", &["impact_rate", "impacts", "stick_rate"]),
        (
            "moments",
            &[
                "mean_displacement",
                "mean_square_displacement",
                "velocity_variance",
            ],
        ),
        ("paths", &["paths"]),
        ("energy,joint", &["histograms"]),
    ];
    for (list, written) in cases {
        let part = simulate(&["--joint-bins", "8", "--outputs", list]);
        let mut want: Vec<String> = (always.iter().chain(written))
            .map(|k| k.to_string())
            .collect();
        want.sort();
        assert_eq!(keys(&part), want, "{list}");
        for key in written.iter().filter(|k| **k != "histograms") {
            assert!(
                part[key] == full[key],
                "{list}: {key} differs from the full run's"
            );
        }
        assert_eq!(
            part["sim"]["outputs"],
            serde_json::json!(list.split(',').collect::<Vec<_>>())
        );
        assert_eq!(part["path_steps"], full["path_steps"]);
    }
    let hist = simulate(&["--joint-bins", "8", "--outputs", "energy,joint"]);
    assert_eq!(keys(&hist["histograms"]), ["energy", "joint"]);
    assert_eq!(hist["histograms"]["energy"], full["histograms"]["energy"]);
    assert_eq!(hist["histograms"]["joint"], full["histograms"]["joint"]);
    let all =
        "mean_energy,impact_rate,moments,energy,displacement,velocity,impact_speed,joint,paths";
    assert_eq!(
        full["sim"]["outputs"],
        serde_json::json!(all.split(',').collect::<Vec<_>>())
    );
}

#[test]
fn bad_lists_and_merging_partial_runs_are_refused() {
    let rejects = |args: &[&str], needle: &str| {
        let (status, stdout, err) = common::vibro(args);
        assert_eq!(status, Some(2), "{args:?}: {err}");
        assert!(stdout.is_empty() && err.contains(needle), "{args:?}: {err}");
    };
    rejects(
        &["simulate", "--outputs", "mean_energy,heat"],
        "unknown output 'heat'",
    );
    rejects(&["simulate", "--outputs", "joint"], "--joint-bins");
    let dir = std::env::temp_dir().join(format!("vibro-outputs-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("part.json");
    let part = simulate(&["--outputs", "mean_energy,paths"]);
    std::fs::write(&file, part.to_string()).unwrap();
    let name = file.to_str().unwrap();
    rejects(
        &["merge", name, name],
        "without impact_rate, moments, energy",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `vibro compare --outputs`: the same selection, each compared value the full
/// comparison's bit for bit; no impact warning where no impact rate is compared.
#[test]
fn compare_compares_what_is_listed() {
    let run = |flags: &[&str]| {
        let mut args = vec![
            "compare", "--paths", "64", "--time", "400", "--format", "json",
        ];
        args.extend_from_slice(flags);
        let (status, stdout, stderr) = common::vibro(&args);
        assert_eq!(status, Some(0), "{args:?}: {stderr}");
        (serde_json::from_str::<Value>(&stdout).unwrap(), stderr)
    };
    let (full, _) = run(&[]);
    let (part, stderr) = run(&["--outputs", "mean_energy,displacement"]);
    assert!(!stderr.contains("impact rate"), "{stderr}");
    assert_eq!(
        keys(&part),
        [
            "conventions",
            "histograms",
            "mean_energy",
            "mean_energy_diff_in_stderr",
            "params",
            "path_steps",
            "sim",
            "theory",
            "wall_seconds"
        ]
    );
    assert_eq!(
        keys(&part["theory"]),
        ["loss", "mean_energy", "name", "pdfs"]
    );
    assert_eq!(keys(&part["theory"]["pdfs"]), ["displacement"]);
    for key in ["mean_energy", "mean_energy_diff_in_stderr"] {
        assert!(part[key] == full[key], "{key}");
    }
    assert!(part["theory"]["mean_energy"] == full["theory"]["mean_energy"]);
    let pdf = |v: &Value| v["theory"]["pdfs"]["displacement"].clone();
    assert!(pdf(&part) == pdf(&full));
    assert!(part["histograms"]["displacement"] == full["histograms"]["displacement"]);
}
