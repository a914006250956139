//! The command-line contract: names, flags, JSON keys, exit statuses.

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

/// Exit status 2, nothing on stdout, and an error naming `needle`: one line for the
/// tool's own errors, clap's whole message (problem, possible values, usage, help hint)
/// for flags it cannot parse.
fn rejects(args: &[&str], needle: &str) {
    let out = vibro(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    assert!(err.starts_with("error: "), "{args:?}: {err:?}");
    if err.trim_end().lines().count() > 1 {
        assert!(
            err.contains("For more information, try '--help'."),
            "{args:?}: several lines, not clap's: {err:?}"
        );
    }
    assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    assert!(!err.contains("panicked"));
}

/// `vibro ARGS`: exit status 2, and stderr holding every one of `needles`.
fn explains(args: &[&str], needles: &[&str]) {
    let out = vibro(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    for needle in needles {
        assert!(err.contains(needle), "{args:?}: {err:?} lacks {needle:?}");
    }
}

#[test]
fn parse_errors_say_what_clap_knows() {
    explains(&[], &["Commands:", "simulate", "validity"]);
    explains(
        &["simualte"],
        &[
            "unrecognized subcommand 'simualte'",
            "a similar subcommand exists: 'simulate'",
        ],
    );
    explains(
        &["pdf"],
        &["required arguments were not provided", "<KIND>"],
    );
    explains(
        &["merge"],
        &["required arguments were not provided", "<FILES>..."],
    );
    explains(
        &["figure"],
        &["required arguments were not provided", "<NAME>"],
    );
    explains(
        &["stats", "--theory", "correct"],
        &[
            "invalid value 'correct' for '--theory <THEORY>'",
            "[possible values: paper, ivanov, energy, sawtooth, jump, linear-exact, calibrated, corrected, exact]",
            "a similar value exists: 'corrected'",
        ],
    );
    explains(
        &["stats", "--theroy", "exact"],
        &[
            "unexpected argument '--theroy'",
            "a similar argument exists: '--theory'",
        ],
    );
    explains(
        &["simulate", "--path", "3"],
        &[
            "unexpected argument '--path'",
            "a similar argument exists: '--paths'",
        ],
    );
    // simulate runs no theory: the flag is refused, not ignored.
    explains(
        &["simulate", "--theory", "jump"],
        &["unexpected argument '--theory'"],
    );
    explains(
        &["simulate", "--paths", "1.5"],
        &["expected a whole number such as 200 or 1e6, got `1.5`"],
    );
}

#[test]
fn counts_accept_exponent_form() {
    let v = json(&[
        "simulate", "--paths", "1e1", "--time", "5e1", "--burn", "10", "--bins", "2e1", "--format",
        "json",
    ]);
    assert_eq!(v["sim"]["paths"].as_u64(), Some(10));
    assert_eq!(v["sim"]["bins"].as_u64(), Some(20));
    let v = json(&["pdf", "energy", "--grid", "1e1", "--format", "json"]);
    assert_eq!(v["x"].as_array().map(Vec::len), Some(10));
}

#[test]
fn simulate_text_is_a_table_of_the_scalars() {
    let out = vibro(&[
        "simulate", "--paths", "8", "--time", "50", "--burn", "10", "--format", "text",
    ]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "Monte Carlo (splitting, dt = 0.01, 8 paths x 50 time units, seed 1)"
    );
    assert!(lines[1].starts_with("quantity") && lines[1].ends_with("stderr"));
    for (line, name) in lines[2..7].iter().zip([
        "mean energy",
        "impact rate",
        "mean displacement",
        "velocity variance",
        "stick rate",
    ]) {
        assert!(line.starts_with(name), "{line}");
    }
}

#[test]
fn stats_json_has_the_contract_keys_and_exact_gibbs_values() {
    // Without --theory: the exact law, within the Gibbs claim (docs/claims.md) of it.
    let exact = json(&["stats", "--r", "1", "--format", "json"]);
    assert_eq!(exact["params"]["theory"], "exact");
    let var = exact["velocity_variance"].as_f64().unwrap();
    assert!((var / 0.5 - 1.0).abs() < 3e-9, "{var}");
    let v = json(&[
        "stats",
        "--r",
        "1",
        "--theory",
        "corrected",
        "--format",
        "json",
    ]);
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
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines[0], "x,pdf,error_estimate,singular");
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
    rejects(&["stats", "--a", "-1", "--c", "0"], "a <= 0 needs c > 0");
    rejects(
        &["stats", "--a", "-1", "--theory", "paper"],
        "need a single well",
    );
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

/// The entries of `dir`, sorted.
fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

/// A failure after the drawing, at the rename into place: the output's name is taken by
/// a non-empty directory, which no user (root included) can replace with a file. The
/// run fails with exit 2 naming the file, and leaves no temporary file behind.
#[test]
fn no_partial_files_on_failure() {
    let dir = std::env::temp_dir().join(format!("vibro-nofile-{}", std::process::id()));
    // A name taken by a non-empty directory: no rename onto it succeeds, root's included.
    let squat = |taken: std::path::PathBuf| {
        std::fs::create_dir_all(&taken).unwrap();
        std::fs::write(taken.join("keep"), "").unwrap();
        taken
    };
    let taken = squat(dir.join("run.json"));
    let out = vibro(&[
        "simulate",
        "--paths",
        "2",
        "--time",
        "10",
        "--format",
        "json",
        "--out",
        taken.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("run.json") && err.contains("cannot write"),
        "{err}"
    );
    assert_eq!(entries(&dir), ["run.json"]);
    // A figure: its SVG's name taken; nothing but the figure's complete files remain.
    let figures = dir.join("figures");
    squat(figures.join("fig2a.svg"));
    let out = vibro(&[
        "figure",
        "fig2a",
        "--quick",
        "--out-dir",
        figures.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("fig2a.svg"), "{err}");
    let left = entries(&figures);
    assert!(left.iter().all(|n| !n.ends_with(".tmp")), "{left:?}");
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

#[test]
fn out_writes_the_result_atomically_and_a_failure_keeps_the_earlier_file() {
    let dir = std::env::temp_dir().join(format!("vibro-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("stats.json");
    let path = file.to_str().unwrap();
    // An averaged theory: its record has no timings, so two runs print the same.
    let averaged = ["stats", "--theory", "corrected", "--format", "json"];
    let out = vibro(&[&averaged[..], &["--out", path]].concat());
    assert!(out.status.success() && out.stdout.is_empty());
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(written, json(&averaged));
    // Bad input: exit 2, the earlier result untouched, no temporary file left.
    let out = vibro(&["stats", "--r", "2", "--format", "json", "--out", path]);
    assert_eq!(out.status.code(), Some(2));
    let again: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(again, written);
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("stats.json")]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Ctrl-C: exit 130, one line on stderr saying nothing was written, and `--out`'s earlier
/// file as it was.
#[cfg(unix)]
#[test]
fn an_interrupted_run_says_so_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("vibro-int-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("run.json");
    std::fs::write(&file, "earlier\n").unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_vibro"))
        .args([
            "simulate",
            "--paths",
            "1e6",
            "--time",
            "1e4",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&file)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("vibro runs");
    std::thread::sleep(std::time::Duration::from_millis(1000));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(killed.success());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    // 1e6 paths x 1e4 time units at dt 0.01 on one thread: the cost is announced first.
    let lines: Vec<&str> = err.trim_end().lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].starts_with("warning: this run takes 1.0e12 path-steps: about 2.9 hours"),
        "{err}"
    );
    assert_eq!(
        lines[1],
        format!(
            "vibro: interrupted; nothing was written; an earlier {} is unchanged",
            file.display()
        )
    );
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "earlier\n");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_states_its_sign_conventions() {
    let out = vibro(&["compare", "--paths", "4", "--time", "50", "--burn", "10"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(
            "diff/se = (Monte Carlo - theory) / stderr: positive when the Monte Carlo is higher"
        ),
        "{text}"
    );
    let v = json(&[
        "compare", "--paths", "4", "--time", "50", "--burn", "10", "--format", "json",
    ]);
    assert!(v["conventions"]
        .as_str()
        .unwrap()
        .starts_with("diff/se = (Monte Carlo - theory)"));
}

fn stderr_of(args: &[&str]) -> String {
    let out = vibro(args);
    assert!(out.status.success(), "{args:?}");
    String::from_utf8(out.stderr).unwrap()
}

/// The guards of the user's study (a = 4, b = 0.3, c = 2, f = 0.8, r = 0.6, eps = 1): a
/// step whose expected bias exceeds the standard error, a theory far from the corrected
/// one, the averaged impact rate at small r, a model outside the measured range. Quiet
/// where none applies.
#[test]
fn guards_warn_on_stderr_where_a_number_is_less_accurate_than_it_looks() {
    let user = [
        "--a", "4", "--b", "0.3", "--c", "2", "--f", "0.8", "--r", "0.6", "--eps", "1",
    ];
    let with = |head: &[&str], tail: &[&str]| -> Vec<String> {
        head.iter()
            .chain(&user)
            .chain(tail)
            .map(|s| s.to_string())
            .collect()
    };
    let run = |args: Vec<String>| stderr_of(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // omega = sqrt(4 + 0.75 c_e A^2) at the energy scale, so omega dt = 0.62 at dt 0.3:
    // the measured bias there is -7.5 % (docs/theory.md, section 5); 0.2 (omega dt)^2 = 7.7 %.
    let err = run(with(
        &["simulate"],
        &["--dt", "0.3", "--paths", "20", "--time", "100"],
    ));
    assert!(
        err.contains(
            "warning: at --dt 0.3 the splitting scheme's step bias of E[H] is expected near -7.7"
        ),
        "{err}"
    );
    assert!(
        err.contains("warning: at r = 0.6 (slow-impact exponent theta = ")
            && err.contains("many impacts are very slow")
            && err.contains("f_e sqrt(dt) = 4.38e-1"),
        "{err}"
    );
    // An averaged theory by name: its errors against the exact law of this model.
    let err = run(with(&["stats"], &["--theory", "paper"]));
    assert!(
        err.contains("warning: the averaged theory 'paper' is off the exact law of this model by more than 1 % in: mean energy E[H] +6.6 %"),
        "{err}"
    );
    assert!(err.contains("warning: the averaged impact rate misses the slow impacts"));
    assert!(stderr_of(&[
        "pdf",
        "energy",
        "--r",
        "0.2",
        "--at",
        "0.1",
        "--theory",
        "corrected"
    ])
    .contains("warning: r = 0.2: outside the range where the corrected theory was measured"));
    // The defaults: the exact law, within its printed tolerance, quiet.
    assert_eq!(stderr_of(&["stats"]), "");
    assert_eq!(stderr_of(&["pdf", "energy", "--at", "0.1"]), "");
    assert_eq!(
        stderr_of(&["simulate", "--paths", "8", "--time", "100"]),
        ""
    );
}

/// `compare` puts each L1 distance beside the Monte Carlo's own floor (from 8 path
/// slices merged exactly into the run). On the defaults (200 paths, seed 1, corrected)
/// p(H) and p_X1 sit at the floor, while p_X2 is several floors away: the averaged
/// velocity density is symmetric and the true one is not (docs/fidelity.md, section 2).
#[test]
fn compare_reports_the_monte_carlo_floor_and_per_bin_errors() {
    let v = json(&["compare", "--format", "json"]);
    let pdf = |name: &str| {
        let p = &v["theory"]["pdfs"][name];
        (p["l1"].as_f64().unwrap(), p["l1_floor"].as_f64().unwrap())
    };
    for name in ["energy", "displacement"] {
        let (l1, floor) = pdf(name);
        assert!(
            floor > 0.0 && l1 < 2.0 * floor && l1 > 0.5 * floor,
            "{name}: {l1} against {floor}"
        );
    }
    let (l1, floor) = pdf("velocity");
    assert!(l1 > 3.0 * floor, "velocity: {l1} against {floor}");
    // The slices change no number: the run is the one `simulate` gives.
    let sim = json(&["simulate", "--format", "json"]);
    assert_eq!(v["mean_energy"], sim["mean_energy"]);
    assert_eq!(v["histograms"], sim["histograms"]);
    let csv = String::from_utf8(
        vibro(&[
            "compare", "--paths", "64", "--time", "1000", "--format", "csv",
        ])
        .stdout,
    )
    .unwrap();
    let bins: Vec<&str> = csv
        .lines()
        .filter(|l| l.starts_with("energy_bin,"))
        .collect();
    assert_eq!(bins.len(), 100);
    for line in bins {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), 10, "{line}");
        let se: f64 = fields[3].parse().unwrap();
        assert!(se > 0.0 || fields[2] == "0", "{line}");
    }
}

/// `simulate --format csv`: every bin has its standard error, and the densities are the
/// JSON run's, bit for bit.
#[test]
fn simulate_csv_carries_per_bin_standard_errors() {
    let args = ["simulate", "--paths", "16", "--time", "200", "--bins", "10"];
    let csv = String::from_utf8(vibro(&[&args[..], &["--format", "csv"]].concat()).stdout).unwrap();
    let sim = json(&[&args[..], &["--format", "json"]].concat());
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .filter(|l| l.starts_with("energy,"))
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 10);
    for (i, row) in rows.iter().enumerate() {
        let density: f64 = row[3].parse().unwrap();
        assert_eq!(
            Some(density),
            sim["histograms"]["energy"]["density"][i].as_f64()
        );
        let se: f64 = row[4].parse().unwrap();
        assert!(se > 0.0 && se < density, "bin {i}: {density} +- {se}");
    }
}

/// One name, one meaning: the exact solver's tolerance is `--exact-tol` wherever it
/// applies (`--tol` is its alias in `pdf` and `stats`, where no Monte Carlo runs; in
/// `compare` `--tol` is the Monte Carlo's); a folder is `--out-dir` (`--out` its alias
/// in the reports), a file `--out`.
#[test]
fn old_spellings_parse_as_the_new_flags() {
    use clap::Parser;
    use vibro_cli::args::{Cli, Command as Cmd};
    let parse = |line: &str| {
        Cli::try_parse_from(line.split_whitespace())
            .unwrap()
            .command
    };
    for line in ["vibro stats --tol 1e-3", "vibro stats --exact-tol 1e-3"] {
        let Cmd::Stats(args) = parse(line) else {
            panic!("{line}")
        };
        assert_eq!(args.exact.exact_tol, Some(1e-3), "{line}");
    }
    let Cmd::Compare(args) = parse("vibro compare --tol 1e-2 --exact-tol 1e-3") else {
        panic!("compare")
    };
    assert_eq!((args.sim.tol, args.exact_tol), (Some(1e-2), Some(1e-3)));
    for line in ["vibro figure fig1 --out x", "vibro figure fig1 --out-dir x"] {
        let Cmd::Figure(args) = parse(line) else {
            panic!("{line}")
        };
        assert_eq!(args.out_dir, std::path::PathBuf::from("x"), "{line}");
    }
}

/// Lists, ranges and names are typed at parse time: a bad one is refused before any
/// work (here before the pilot a tolerance would run).
#[test]
fn list_values_are_refused_at_parse_time() {
    for (args, needle) in [
        (
            &["simulate", "--tol", "1e-2", "--outputs", "bogus"][..],
            "unknown output 'bogus'",
        ),
        (&["simulate", "--path-range", "5..2"], "START < END"),
        (
            &["stats", "--impact-speeds", "0.1,,0.2"],
            "item 2 of the list is empty",
        ),
        (&["pdf", "joint", "--at", "0.5"], "x1:x2 pairs"),
        (&["pdf", "energy", "--at", "0.5:0.1"], "takes numbers"),
    ] {
        let out = vibro(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn the_scene_flags_reach_every_output() {
    let scene = [
        "--eps",
        "1",
        "--stop",
        "-0.3",
        "--upper-stop",
        "0.2",
        "--upper-r",
        "0.6",
    ];
    let stats = json(&[&["stats", "--format", "json"][..], &scene].concat());
    assert_eq!(stats["params"]["stop"], -0.3);
    assert_eq!(stats["params"]["upper_stop"], 0.2);
    assert_eq!(stats["params"]["upper_r"], 0.6);
    let stops = stats["stops"].as_array().expect("a list of stops");
    assert_eq!(stops.len(), 2);
    assert_eq!(
        (stops[0]["position"].clone(), stops[1]["r"].clone()),
        (serde_json::json!(-0.3), serde_json::json!(0.6))
    );
    // The total is the stops' sum.
    let per_stop: f64 = stops
        .iter()
        .map(|s| s["impact_rate"]["value"].as_f64().unwrap())
        .sum();
    let total = stats["impact_rate"].as_f64().unwrap();
    assert!(
        (per_stop - total).abs() < 1e-12 * total,
        "{per_stop} vs {total}"
    );
    let run = json(
        &[
            &[
                "simulate", "--paths", "8", "--time", "50", "--format", "json",
            ][..],
            &scene,
        ]
        .concat(),
    );
    assert_eq!(run["params"]["upper_stop"], 0.2);
    assert_eq!(run["sim"]["ranges"]["x_min"], -0.3);
    assert_eq!(run["sim"]["ranges"]["x_max"], 0.2);
    // A free double well: E[x] = 0 by symmetry, and no impact statistic at all.
    let free = json(&[
        "stats", "--eps", "1", "--a", "-1", "--stop", "none", "--format", "json",
    ]);
    assert_eq!(free["mean_displacement"], 0.0);
    assert!(free.get("impact_rate").is_none() && free["stops"].as_array().unwrap().is_empty());
}

#[test]
fn a_scene_an_engine_cannot_treat_is_refused_by_name() {
    rejects(
        &["stats", "--stop", "0.5", "--upper-stop", "0.2"],
        "--upper-stop",
    );
    rejects(&["stats", "--upper-r", "1.5"], "--upper-r");
    rejects(&["stats", "--stop", "abc"], "--stop");
    rejects(
        &["stats", "--stop", "0.2", "--theory", "paper"],
        "the exact law",
    );
    rejects(
        &["stats", "--upper-stop", "1", "--upper-r", "0.1"],
        "--upper-r",
    );
    rejects(
        &["plot", "--stop", "0.2", "--vary", "r", "--values", "0.5"],
        "compare --theory exact",
    );
}
