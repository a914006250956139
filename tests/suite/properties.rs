//! Property tests over random valid parameters, and a fuzz campaign over the core's
//! public API and the CLI parser. Every run draws the same cases (a fixed seed in the
//! config, which no environment variable overrides); a failing case is saved in
//! `tests/suite/properties.proptest-regressions` and replayed first by every later run.

use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, RngSeed};
use vibro_cli::args::Cli;
use vibro_core::sim::{Chatter, Histogram, Schedule, Splitting};
use vibro_core::special::{complete_elliptic, integrate, Tolerance, GK21};
use vibro_core::Statistic;
use vibro_core::{Averaged, LossModel, Params};

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn valid_model() -> impl Strategy<Value = Averaged> {
    (
        log_uniform(0.1, 10.0),
        prop_oneof![Just(0.0), log_uniform(1e-3, 1.0)],
        prop_oneof![Just(0.0), log_uniform(1e-4, 100.0)],
        log_uniform(1e-2, 10.0),
        prop_oneof![Just(1.0), 0.01..1.0f64],
        prop::sample::select(LossModel::ALL.to_vec()),
    )
        .prop_filter("some dissipation", |&(_, b, _, _, r, _)| b > 0.0 || r < 1.0)
        .prop_map(|(a, b, c, f, r, loss)| {
            Averaged::new(Params::new(a, b, c, f, r, 1.0).unwrap(), loss).unwrap()
        })
}

fn normalisation(f: impl Fn(f64) -> f64, end: f64) -> f64 {
    integrate(
        &GK21,
        |x| Ok(f(x)),
        0.0,
        end,
        Tolerance::relative(1e-12),
        "test",
    )
    .unwrap()
    .value
}

/// A deterministic config: `cases` cases drawn from `seed`, failures persisted beside
/// this file.
fn config(cases: u32, seed: u64) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(seed),
        source_file: Some(file!()),
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "proptest-regressions",
        ))),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config(48, 20_261_218))]

    #[test]
    fn densities_are_non_negative_normalised_and_finite(m in valid_model()) {
        let mo = m.moments().unwrap();
        for v in [mo[Statistic::MeanEnergy].unwrap(), mo[Statistic::MeanDisplacement].unwrap(), mo[Statistic::VelocityVariance].unwrap(), mo[Statistic::ImpactRate].unwrap()] {
            prop_assert!(v.is_finite() && v > 0.0);
        }
        let h_end = 80.0 * mo[Statistic::MeanEnergy].unwrap();
        let x_end = m.amplitude(h_end).unwrap();
        let v_end = (2.0 * h_end).sqrt();
        let p_h = normalisation(|h| m.pdf_energy(h).unwrap(), h_end);
        let p_x = normalisation(|x| m.pdf_displacement(x).unwrap(), x_end);
        let p_v = 2.0 * normalisation(|v| m.pdf_velocity(v).unwrap(), v_end);
        for total in [p_h, p_x, p_v] {
            prop_assert!((total - 1.0).abs() < 1e-9, "{total}");
        }
        for t in [0.0, 0.3, 1.0, 3.0, 30.0] {
            let h = t * mo[Statistic::MeanEnergy].unwrap();
            let p = m.pdf_energy(h).unwrap();
            prop_assert!(p >= 0.0 && p.is_finite());
            if p > 1e-300 {
                prop_assert!((m.ln_pdf_energy(h).unwrap() - p.ln()).abs() < 1e-12 * p.ln().abs().max(1.0));
            }
        }
    }

    #[test]
    fn elastic_impacts_give_the_gibbs_law(
        a in log_uniform(0.1, 10.0), b in log_uniform(1e-3, 1.0), c in prop_oneof![Just(0.0), log_uniform(1e-4, 100.0)],
        f in log_uniform(1e-2, 10.0), points in prop::collection::vec((0.0..3.0f64, -3.0..3.0f64), 4),
    ) {
        let params = Params::new(a, b, c, f, 1.0, 1.0).unwrap();
        let m = Averaged::new(params, LossModel::Paper).unwrap();
        let beta = 2.0 * b / (f * f);
        let scale = (1.0 / beta).sqrt();
        // pbar * exp(beta H) is the same constant at every point.
        // Points with beta H below 600, where both factors are representable.
        let ratios: Vec<f64> = points.iter().map(|&(x, v)| (x * scale / a.sqrt(), v * scale))
            .filter(|&(x, v)| beta * params.energy(x, v) < 600.0)
            .map(|(x, v)| m.pdf_joint(x, v).unwrap() * (beta * params.energy(x, v)).exp())
            .collect();
        for r in &ratios {
            prop_assert!(r.is_finite() && ((r - ratios[0]) / ratios[0]).abs() < 1e-10, "{ratios:?}");
        }
        let var = m.moments().unwrap()[Statistic::VelocityVariance].unwrap();
        prop_assert!((var / (f * f / (2.0 * b)) - 1.0).abs() < 1e-10);
    }

    #[test]
    fn displacement_scaling_is_exact(m in valid_model(), s in log_uniform(0.1, 10.0)) {
        // x -> s x with f -> s f and c -> c / s^2 maps solutions onto solutions.
        let p = m.params();
        let scaled = Averaged::new(Params::new(p.a(), p.b(), p.c() / (s * s), p.f() * s, p.r(), 1.0).unwrap(), m.loss_model()).unwrap();
        let (mo, ms) = (m.moments().unwrap(), scaled.moments().unwrap());
        prop_assert!((ms[Statistic::MeanEnergy].unwrap() / (s * s * mo[Statistic::MeanEnergy].unwrap()) - 1.0).abs() < 1e-9);
        prop_assert!((ms[Statistic::ImpactRate].unwrap() / mo[Statistic::ImpactRate].unwrap() - 1.0).abs() < 1e-9);
        let x = mo[Statistic::MeanDisplacement].unwrap();
        prop_assert!((scaled.pdf_displacement(s * x).unwrap() * s / m.pdf_displacement(x).unwrap() - 1.0).abs() < 1e-9);
    }
}

/// Arbitrary binary64 values, weighted towards the awkward ones.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(f64::MAX),
        Just(1.0),
        Just(-1.0),
        any::<f64>(),
        -10.0..10.0f64,
        log_uniform(1e-300, 1e300),
    ]
}

const FLAGS: [&str; 24] = [
    "--a",
    "--b",
    "--c",
    "--f",
    "--r",
    "--eps",
    "--loss",
    "--at",
    "--grid",
    "--max",
    "--format",
    "--dt",
    "--paths",
    "--burn",
    "--time",
    "--seed",
    "--threads",
    "--bins",
    "--path-range",
    "--scheme",
    "--stick",
    "--joint-bins",
    "--quick",
    "--out",
];
const WORDS: [&str; 16] = [
    "pdf", "stats", "simulate", "compare", "merge", "figure", "energy", "joint", "velocity",
    "json", "csv", "paper", "sawtooth", "euler", "0..5", "1:2,3",
];

fn cli_tokens() -> impl Strategy<Value = Vec<String>> {
    let token = prop_oneof![
        prop::sample::select(FLAGS.to_vec()).prop_map(String::from),
        prop::sample::select(WORDS.to_vec()).prop_map(String::from),
        any_f64().prop_map(|x| x.to_string()),
        "[-0-9.,:eE]{0,12}",
        ".{0,8}",
    ];
    prop::collection::vec(token, 0..8)
}

/// One fuzz case: the core API on arbitrary numbers, and the CLI parser on arbitrary
/// tokens, must return (Ok or a typed error) without panicking.
fn fuzz_case(x: [f64; 6], tokens: &[String], model: &Averaged) {
    let _ = Params::new(x[0], x[1], x[2], x[3], x[4], x[5]);
    let _ = complete_elliptic(x[0], x[1]);
    let _ = complete_elliptic(x[2], 1.0 - x[2]);
    for p in [
        model.pdf_energy(x[0]),
        model.pdf_displacement(x[1]),
        model.pdf_velocity(x[2]),
        model.pdf_joint(x[3], x[4]),
        model.ln_pdf_energy(x[5]),
    ]
    .into_iter()
    .flatten()
    {
        assert!(!p.is_nan() && p != f64::INFINITY, "a density returned {p}");
    }
    let _ = Schedule::new(x[0], x[1], x[2], x[3].to_bits() % 16);
    let _ = Splitting::new(model.params(), x[4], Chatter { factor: x[5] });
    if let Ok(mut h) = Histogram::<16>::new(x[0], x[1], (x[2].to_bits() % 20) as usize) {
        for v in x {
            h.push(v);
        }
        assert_eq!(h.total(), 6);
    }
    let mut argv = vec!["vibro".to_string()];
    argv.extend(tokens.iter().cloned());
    if let Ok(cli) = <Cli as clap::Parser>::try_parse_from(&argv) {
        // Only the cheap commands run; a parsed command must not panic.
        if let vibro_cli::args::Command::Pdf(args) = &cli.command {
            if args.grid.unwrap_or(101) <= 1000 {
                let _ = vibro_cli::run(&cli);
            }
        }
    }
}

fn campaign(cases: u32, seed: u64) {
    let model = Averaged::new(Params::paper_default(), LossModel::Paper).unwrap();
    let mut runner = proptest::test_runner::TestRunner::new(config(cases, seed));
    runner
        .run(
            &(prop::array::uniform6(any_f64()), cli_tokens()),
            |(x, tokens)| {
                fuzz_case(x, &tokens, &model);
                Ok(())
            },
        )
        .unwrap();
}

#[test]
fn fuzz_core_api_and_cli_parser_quick() {
    campaign(20_000, 1);
}

/// Ten times the default tier's campaign, on other cases.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn fuzz_core_api_and_cli_parser_long() {
    campaign(200_000, 2);
}
