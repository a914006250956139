//! The step-bias rules of thumb (`vibro::engine::step_bias`) against the bias measured
//! with the exact law as the judge, for every scheme on ten models spanning light and
//! heavy damping, stiff cubics, small `a`, elastic and strongly inelastic impacts. Each
//! run takes the step at which its rule predicts a 5 % bias (the CLI's 0.001 where no
//! rule holds), 400 paths of 400 relaxation times. Writes docs/bench/step_bias.md:
//!
//! `cargo run --release -p vibro-reports --example step_bias -- docs/bench`
use std::fmt::Write as _;
use vibro::engine::step_bias::{mean_energy_step_bias, StepBias};
use vibro::engine::{self, relaxation_time, typical_frequency, EnsembleSpec, SchemeKind};
use vibro::exact::Exact;
use vibro::named::Named;
use vibro::Params;
use vibro_core::Statistic;

/// `(a, b, c, f, r, eps)` and what each stands for.
const MODELS: [([f64; 6], &str); 10] = [
    ([1.0, 1.0, 1.0, 1.0, 0.9, 0.01], "paper's defaults"),
    ([1.0, 1.0, 1.0, 1.0, 0.9, 0.001], "light damping"),
    ([3.0, 0.4, 1.5, 1.2, 0.45, 0.3], "a user's model"),
    ([1.0, 1.0, 100.0, 1.0, 0.7, 1.0], "stiff cubic, c_e = 100"),
    ([0.01, 1.0, 1.0, 1.0, 0.7, 0.1], "small a"),
    ([1.0, 1.0, 1.0, 1.0, 1.0, 0.1], "elastic"),
    ([1.0, 1.0, 1.0, 1.0, 0.3, 0.1], "r = 0.3"),
    ([1.0, 4.0, 1.0, 1.0, 0.7, 0.1], "damping b_e/omega 0.4"),
    ([1.0, 1.0, 1.0, 1.0, 0.9, 1e6], "heavy damping, eps = 1e6"),
    ([3.0, 0.4, 1.5, 1.2, 0.45, 1e6], "the user's, eps = 1e6"),
];
/// The bias each run is stepped to, where a rule predicts one.
const AIMED_BIAS: f64 = 0.05;
const UNKNOWN_DT: f64 = 1e-3;
const PATHS: u64 = 400;
/// The most path-steps one run takes (some seconds).
const MAX_PATH_STEPS: f64 = 1e9;

/// The step at which the rule predicts [`AIMED_BIAS`], or [`UNKNOWN_DT`].
fn step(p: &Params, scheme: SchemeKind) -> f64 {
    let probe = 1e-3 / typical_frequency(p);
    match (mean_energy_step_bias(p, scheme, probe), scheme) {
        (StepBias::Unknown { .. } | StepBias::Unbounded { .. }, _) => UNKNOWN_DT,
        // g / (1 - g) = AIMED_BIAS at g = AIMED_BIAS / (1 + AIMED_BIAS).
        (StepBias::Estimated(b), SchemeKind::Euler) => {
            probe * (AIMED_BIAS / (1.0 + AIMED_BIAS)) / (b / (1.0 + b))
        }
        (StepBias::Estimated(b), _) => probe * (AIMED_BIAS / b.abs()).sqrt(),
    }
}

fn main() {
    let out_dir = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or("docs/bench".into()));
    let mut md = vibro_reports::provenance::report_header(
        "vibro bench: the step bias, predicted and measured",
        "cargo run --release -p vibro-reports --example step_bias -- docs/bench",
    );
    md.push_str("Relative bias of `E[H]` of each scheme at the step where its rule of thumb predicts 5 % (splitting `-0.2 (omega dt)^2`, Euler `g / (1 - g)`, `g = omega^2 dt tau`; `dt = 0.001` where no rule holds, damping `b_e/omega > 0.5`), measured as the Monte Carlo's `E[H]` (400 paths of 400 relaxation times or 1e9 path-steps, whichever is less, seed 1) over the exact law's (`1e-4`) minus one, with its standard error. Agreement: the prediction within a factor 2 of the measurement, or within a factor 2 of its 2-se interval where that is unresolved; `unknown` where the run says it cannot tell.\n\n");
    md.push_str(
        "| model | scheme | dt | predicted | measured | agrees |\n|---|---|---|---|---|---|\n",
    );
    let mut failures = 0;
    for (m, name) in MODELS {
        let p = Params::new(m[0], m[1], m[2], m[3], m[4], m[5]).expect("a model");
        let exact = Exact::solve_bulk(&p, 1e-4).expect("the judge converges");
        let truth = exact.moments()[Statistic::MeanEnergy];
        let tau = relaxation_time(&p).max(p.b_eff() / typical_frequency(&p).powi(2));
        for scheme in [
            SchemeKind::Splitting,
            SchemeKind::SplittingThreePoint,
            SchemeKind::Euler,
        ] {
            let dt = step(&p, scheme);
            // 400 relaxation times, or what MAX_PATH_STEPS allows (heavy damping: the
            // displacement relaxes over b_e / omega^2, a million steps of 0.001).
            let time = (400.0 * tau).min(MAX_PATH_STEPS * dt / PATHS as f64 / 1.05);
            let spec = EnsembleSpec::builder(p)
                .scheme(scheme)
                .dt(dt)
                .paths(PATHS)
                .burn(0.05 * time)
                .time(time)
                .seed(1)
                .build()
                .expect("a spec");
            let (run, _) = vibro::capturing_warnings(|| engine::run(&spec, 2));
            let row = match run {
                Ok(run) => {
                    let e = run.mean_energy();
                    let measured = e.value / truth - 1.0;
                    let se = e.stderr.unwrap_or(f64::INFINITY) / truth;
                    let predicted = mean_energy_step_bias(&p, scheme, dt);
                    let (text, ok) = match predicted {
                        StepBias::Unknown { .. } | StepBias::Unbounded { .. } => {
                            ("unknown".to_string(), true)
                        }
                        StepBias::Estimated(b) => {
                            let ratio = b / measured;
                            let resolved = measured.abs() > 3.0 * se;
                            let ok = if resolved {
                                (0.5..=2.0).contains(&ratio)
                            } else {
                                b.abs() <= 2.0 * (measured.abs() + 2.0 * se)
                            };
                            (format!("{:+.2} %", 100.0 * b), ok)
                        }
                    };
                    failures += usize::from(!ok);
                    format!(
                        "{text} | {:+.2} % +- {:.2} % | {} |",
                        100.0 * measured,
                        100.0 * se,
                        if ok { "yes" } else { "NO" }
                    )
                }
                Err(err) => {
                    // A run the scheme cannot make is a failure of the estimate only
                    // where it predicted a number.
                    let unknown = mean_energy_step_bias(&p, scheme, dt).value().is_none();
                    failures += usize::from(!unknown);
                    let verdict = if unknown { "yes" } else { "NO" };
                    format!(
                        "{} | run refused: {} | {verdict} |",
                        if unknown { "unknown" } else { "?" },
                        err.to_string().split(';').next().unwrap_or_default()
                    )
                }
            };
            let _ = writeln!(md, "| {name} | {} | {:.3e} | {row}", scheme.name(), dt);
            eprintln!("{name} {} dt {dt:.3e}: {row}", scheme.name());
        }
    }
    let _ = writeln!(md, "\n{failures} row(s) where the estimate does not agree.");
    vibro::write_atomic(&out_dir.join("step_bias.md"), &md).expect("the report written");
    print!("{md}");
}
