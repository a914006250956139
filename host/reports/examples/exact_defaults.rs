//! What the default answers cost: `vibro stats` and `vibro pdf energy` without
//! `--theory` (the exact law at its default tolerance) on a grid of 20 models spanning
//! r 0.3-1, eps 0.001-1 and c_e 0-100, each measured in a process of its own so that its
//! peak memory is its own. Writes docs/bench/exact_defaults.md:
//!
//! `cargo run --release -p vibro-reports --example exact_defaults -- docs/bench`
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;
use vibro::law::{evaluate_with_errors, Law, Needs, PdfKind};
use vibro::stats::{stats, StatsRequest};
use vibro::Params;

const RESTITUTIONS: [f64; 5] = [0.3, 0.5, 0.7, 0.9, 1.0];
const SCALES: [f64; 4] = [0.001, 0.01, 0.1, 1.0];
const CUBICS: [f64; 4] = [0.0, 1.0, 10.0, 100.0];
/// The limits the defaults are held to, per command and model.
const MAX_SECONDS: f64 = 2.0;
const MAX_BYTES: f64 = 0.5e9;

/// The 20 models `(r, eps, c_e)`: every r with every eps, c_e turning through its
/// four values so that each appears with every r.
fn models() -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for (i, &r) in RESTITUTIONS.iter().enumerate() {
        for (j, &eps) in SCALES.iter().enumerate() {
            out.push((r, eps, CUBICS[(i + j) % CUBICS.len()]));
        }
    }
    out
}

fn params(r: f64, eps: f64, c_e: f64) -> Params {
    Params::new(1.0, 1.0, c_e / eps, 1.0, r, eps).expect("a model of the grid")
}

/// One command on one model, in this process: prints `seconds peak_bytes law`.
fn child(command: &str, r: f64, eps: f64, c_e: f64) {
    let p = params(r, eps, c_e);
    let start = Instant::now();
    let law = match command {
        "stats" => {
            let request = StatsRequest {
                params: p,
                theory: None,
                exact_tol: None,
                impact_speeds: None,
            };
            let s = stats(&request).expect("stats");
            s.json().expect("a record");
            s.law
        }
        _ => {
            let (law, _) = Law::chosen(&p, None, None, Needs::Bulk).expect("a law");
            let h_max = 10.0 * law.mean_energy().expect("E[H]");
            let points: Vec<f64> = (0..101).map(|k| h_max * k as f64 / 100.0).collect();
            evaluate_with_errors(&law, PdfKind::Energy, &points).expect("a density");
            law
        }
    };
    let seconds = start.elapsed().as_secs_f64();
    let cells = match &law {
        Law::Exact(e) => e.levels().last().map_or(0, |l| l.cells),
        Law::Averaged(_) => 0,
    };
    let bytes = vibro::io::peak_memory_bytes().unwrap_or(0);
    println!("{seconds} {bytes} {cells}");
}

fn measure(command: &str, model: (f64, f64, f64)) -> (f64, f64, usize) {
    let exe = std::env::current_exe().expect("this example");
    let out = Command::new(exe)
        .args(["--child", command])
        .args([model.0, model.1, model.2].map(|v| v.to_string()))
        .output()
        .expect("a child run");
    let text = String::from_utf8_lossy(&out.stdout);
    let words: Vec<&str> = text.split_whitespace().collect();
    assert!(
        out.status.success() && words.len() == 3,
        "{command} {model:?}: {text}"
    );
    (
        words[0].parse().unwrap(),
        words[1].parse().unwrap(),
        words[2].parse().unwrap(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        let v: Vec<f64> = args[2..].iter().map(|s| s.parse().unwrap()).collect();
        return child(&args[1], v[0], v[1], v[2]);
    }
    let out_dir = std::path::PathBuf::from(args.first().map_or("docs/bench", String::as_str));
    let mut md = vibro_reports::provenance::report_header(
        "vibro bench: what the default answers cost",
        "cargo run --release -p vibro-reports --example exact_defaults -- docs/bench",
    );
    md.push_str("`vibro stats` and `vibro pdf energy` (101 points) without `--theory`: the exact law at its default tolerance 1e-3, on 20 models (a = b = f = 1, c = c_e / eps), each run in a process of its own; wall seconds and peak resident memory of the solve and the outputs (process start-up excluded).\n\n");
    md.push_str("| r | eps | c_e | stats s | stats MB | pdf s | pdf MB | finest cells |\n|---|---|---|---|---|---|---|---|\n");
    let mut worst = (0.0f64, 0.0f64);
    for model in models() {
        let (s_sec, s_bytes, cells) = measure("stats", model);
        let (p_sec, p_bytes, _) = measure("pdf", model);
        worst = (
            worst.0.max(s_sec).max(p_sec),
            worst.1.max(s_bytes).max(p_bytes),
        );
        let _ = writeln!(
            md,
            "| {} | {} | {} | {s_sec:.2} | {:.0} | {p_sec:.2} | {:.0} | {cells} |",
            model.0,
            model.1,
            model.2,
            s_bytes / 1e6,
            p_bytes / 1e6
        );
        eprintln!(
            "{model:?}: stats {s_sec:.2} s {:.0} MB, pdf {p_sec:.2} s",
            s_bytes / 1e6
        );
    }
    let verdict = if worst.0 <= MAX_SECONDS && worst.1 <= MAX_BYTES {
        "within"
    } else {
        "OUTSIDE"
    };
    let _ = writeln!(
        md,
        "\nWorst case: {:.2} s and {:.0} MB, {verdict} the limits of {MAX_SECONDS} s and {:.1} GB.",
        worst.0,
        worst.1 / 1e6,
        MAX_BYTES / 1e9
    );
    vibro::write_atomic(&out_dir.join("exact_defaults.md"), &md).expect("the report written");
    print!("{md}");
}
