//! Hard cases: every one gives a result checked against an exact or reference value
//! (closed forms, scaling laws, mpmath in tests/reference/hard_cases.txt), or a typed
//! error naming the cause.
//! The long Monte Carlo runs are in the slow tier (`#[ignore]`d; .ci/run runs them).

use vibro::engine::{self, EngineError, EnsembleBuilder};
use vibro_core::sim::{path_rng, run_path, Chatter, CompensatedSum, Schedule, Splitting, Ziggurat};
use vibro_core::special::complete_elliptic;
use vibro_core::Param;
use vibro_core::Statistic;
use vibro_core::{Averaged, Error, LossModel, Params};
use vibro_suite::{assert_rel, read_words};

/// The paper's theory (the hard cases are of the analytic kernels, not of a loss model).
fn model(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> Averaged {
    Averaged::new(Params::new(a, b, c, f, r, eps).unwrap(), LossModel::Paper).unwrap()
}

/// The exact mean energy of the linear oscillator (docs/theory.md, section 3.2).
fn linear_mean_energy(p: &Params) -> f64 {
    let f2 = p.f_eff() * p.f_eff();
    f2 / (2.0 * p.b_eff() + 4.0 * p.a().sqrt() * (1.0 - p.r()) / std::f64::consts::PI)
}

/// The paper's theory at a hard case, from mpmath (tests/reference/hard_cases.txt).
struct HardCase {
    name: String,
    model: Averaged,
    /// E[H], E[x1], E[x2^2] and the impact rate.
    moments: [f64; 4],
}

fn hard_cases(name: &str) -> Vec<HardCase> {
    (read_words(HARD_CASES).into_iter())
        .filter(|f| f[0] == name)
        .map(|f| {
            let num: Vec<f64> = f[1..].iter().map(|t| t.parse().unwrap()).collect();
            let (a, b, c, f_e, r) = (num[0], num[1], num[2], num[3], num[4]);
            HardCase {
                name: format!("{name} a={a} b_e={b} c_e={c} f_e={f_e} r={r:e}"),
                model: model(a, b, c, f_e, r, 1.0),
                moments: [num[5], num[6], num[7], num[8]],
            }
        })
        .collect()
}

const HARD_CASES: &str = include_str!("../reference/hard_cases.txt");
const MOMENTS: [Statistic; 4] = [
    Statistic::MeanEnergy,
    Statistic::MeanDisplacement,
    Statistic::VelocityVariance,
    Statistic::ImpactRate,
];

/// The four moments of `model` within 1e-10 of mpmath's, as tests/suite/averaged.rs
/// asks of the ordinary cases.
fn check_moments(case: &HardCase) {
    let mo = case.model.moments().unwrap();
    for (statistic, want) in MOMENTS.iter().zip(case.moments) {
        let what = format!("{}: {}", case.name, statistic.key());
        assert_rel(&what, mo[*statistic].unwrap(), want, 1e-10);
    }
}

#[test]
fn restitution_from_elastic_to_the_smallest_positive_value() {
    let cases = hard_cases("restitution");
    assert_eq!(cases.len(), 6);
    for case in &cases {
        check_moments(case);
        // Hardening lowers E[H] below the linear law with the same loss factor.
        let lin = linear_mean_energy(case.model.params());
        let e_h = case.model.moments().unwrap()[Statistic::MeanEnergy].unwrap();
        assert!(e_h <= lin * (1.0 + 1e-12), "{}: {e_h} > {lin}", case.name);
    }
    // Below r = 1.1e-16 the loss factor 1 - r is 1 in binary64: the normal and the
    // subnormal extremes give the r = 5e-324 row's theory exactly.
    let smallest = model(1.0, 0.01, 0.01, 0.1, 5e-324, 1.0).moments().unwrap();
    let normal = model(1.0, 0.01, 0.01, 0.1, f64::MIN_POSITIVE, 1.0);
    assert_eq!(normal.moments().unwrap(), smallest);
    // r = 0.99999 sits below the elastic law by what the loss factor 1e-5 takes from
    // the linear law, (4 kappa / pi) / (2 b_e + 4 kappa / pi) = 6.36e-4, to 1 % (the
    // cubic term is small: c_e H ~ 0.005).
    let (near, elastic) = (
        model(1.0, 1.0, 1.0, 1.0, 0.99999, 0.01),
        model(1.0, 1.0, 1.0, 1.0, 1.0, 0.01),
    );
    let (a, b) = (
        near.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
        elastic.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
    );
    let impacts = 4.0 * (1.0 - 0.99999) / std::f64::consts::PI;
    assert_rel(
        "E[H] below elastic",
        (b - a) / b,
        impacts / (0.02 + impacts),
        1e-2,
    );
}

#[test]
fn coefficients_at_their_extremes() {
    // b = 0 (impact damping alone confines the energy), a stiff spring (c_e = 100) and
    // eps over four decades, against mpmath.
    for name in ["no_damping", "stiff", "eps"] {
        hard_cases(name).iter().for_each(check_moments);
    }
    // The eps rows are the model of `--eps`: b_e = c_e = eps, f_e = sqrt(eps).
    for case in hard_cases("eps") {
        let p = case.model.params();
        let scaled = model(1.0, 1.0, 1.0, 1.0, 0.9, p.b_eff());
        assert_eq!(scaled.moments().unwrap(), case.model.moments().unwrap());
    }
    // c = 0 is the linear law exactly.
    let linear = model(1.0, 1.0, 0.0, 1.0, 0.9, 0.01);
    assert_rel(
        "c = 0",
        linear.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
        linear_mean_energy(linear.params()),
        1e-12,
    );
    let stiff = model(1.0, 1.0, 10_000.0, 1.0, 0.9, 0.01);
    // Tiny noise (f_e = 1e-5): the energy lives where c H ~ 1e-12, so the linear law
    // holds to that order; log space keeps the density finite (p(0) ~ 1e9).
    let tiny = model(1.0, 1.0, 1.0, 1e-4, 0.9, 0.01);
    let lin = linear_mean_energy(tiny.params());
    assert_rel(
        "tiny noise E[H]",
        tiny.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
        lin,
        1e-6,
    );
    assert_rel(
        "tiny noise p(0)",
        tiny.pdf_energy(0.0).unwrap(),
        1.0 / lin,
        1e-6,
    );
    // Large noise (f_e = 10) equals the stiff case scaled by x -> 100 x (c -> c / 100^2).
    let large = model(1.0, 1.0, 1.0, 100.0, 0.9, 0.01);
    let (big, small) = (large.moments().unwrap(), stiff.moments().unwrap());
    assert_rel(
        "scaling: E[H]",
        big[Statistic::MeanEnergy].unwrap(),
        1e4 * small[Statistic::MeanEnergy].unwrap(),
        1e-10,
    );
    assert_rel(
        "scaling: rate",
        big[Statistic::ImpactRate].unwrap(),
        small[Statistic::ImpactRate].unwrap(),
        1e-10,
    );
    assert_rel(
        "scaling: p_X1",
        large.pdf_displacement(10.0).unwrap(),
        stiff.pdf_displacement(0.1).unwrap() / 100.0,
        1e-10,
    );
}

#[test]
fn analytic_arguments_far_out() {
    let m = model(1.0, 1.0, 1.0, 1.0, 0.9, 0.01);
    let mut last = f64::INFINITY;
    for e in -300..=12 {
        let h = 10f64.powi(e);
        let ln_p = m.ln_pdf_energy(h).unwrap();
        assert!(
            ln_p.is_finite() && ln_p <= last + 1e-9,
            "ln p({h:e}) = {ln_p}"
        );
        last = ln_p;
        assert!(m.pdf_energy(h).unwrap() >= 0.0);
        assert!(m.quarter_period(h).unwrap().is_finite() && m.quarter_area(h).unwrap().is_finite());
    }
    // K and E as m -> 1: K ~ ln(4 / sqrt(m1)), E -> 1, with relative corrections O(m1 ln m1).
    for m1 in [1e-20, 1e-100, 1e-300, f64::MIN_POSITIVE] {
        let ke =
            complete_elliptic(1.0, m1).or_else(|_| complete_elliptic(1.0 - f64::EPSILON / 2.0, m1));
        let ke = match ke {
            Ok(ke) => ke,
            Err(e) => panic!("m1 = {m1:e}: {e}"),
        };
        assert_rel(
            &format!("K at m1 = {m1:e}"),
            ke.k,
            (4.0 / m1.sqrt()).ln(),
            1e-15,
        );
        assert_rel(&format!("E at m1 = {m1:e}"), ke.e, 1.0, 1e-15);
    }
}

#[test]
fn p_of_h_on_a_million_point_grid_integrates_to_one() {
    let m = model(1.0, 1.0, 1.0, 1.0, 0.9, 0.01);
    let n = 1_000_000;
    let h = 2.0 / f64::from(n);
    let mut sum = 0.0;
    for i in 0..=n {
        let p = m.pdf_energy(h * f64::from(i)).unwrap();
        assert!(p.is_finite() && p >= 0.0);
        sum += if i == 0 || i == n { 0.5 * p } else { p };
    }
    // Trapezoid rule, error ~ h^2 p'(0) / 12 ~ 1e-10; the mass beyond H = 2 is ~1e-11.
    assert_rel("trapezoid sum of p(H) on [0, 2]", sum * h, 1.0, 1e-9);
}

fn spec(params: Params, dt: f64, paths: u64, time: f64) -> EnsembleBuilder {
    vibro_suite::ensemble(params, paths)
        .dt(dt)
        .burn(10.0)
        .time(time)
        .sample_every(1)
        .seed(9)
}

/// A step comparable to the period (omega h = 1.5 < 2: stable), on the linear
/// oscillator with an elastic stop, whose paths fold the free ones: there the splitting
/// scheme (BAOAB) keeps known closed forms at any stable step (Leimkuhler and Matthews,
/// 2013): the displacement's law exact, E[x1^2] = kT / a, and the velocity variance
/// kT (1 - (omega h / 2)^2), kT = f_e^2 / (2 b_e). Within 4 standard errors (0.13 % of
/// each). Beyond the stable step: a typed error naming the scheme and the step (how early
/// it is found: simulation::unstable_steps_are_typed_errors_found_early).
#[test]
fn a_step_near_the_period_keeps_the_schemes_closed_forms() {
    let (h, kt) = (1.5, 0.5);
    let p = Params::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.1).unwrap();
    let run = engine::run(&spec(p, h, 64, 2e5).build().unwrap(), 2).unwrap();
    for (statistic, exact) in [
        (Statistic::MeanSquareDisplacement, kt),
        (
            Statistic::MeanDisplacement,
            (2.0 * kt / std::f64::consts::PI).sqrt(),
        ),
        (
            Statistic::VelocityVariance,
            kt * (1.0 - (h / 2.0) * (h / 2.0)),
        ),
    ] {
        let estimate = run.estimate(statistic).unwrap();
        let se = estimate.stderr.unwrap();
        assert!(se < 2e-3 * exact, "{statistic:?}: {estimate:?}");
        assert!(
            (estimate.value - exact).abs() < 4.0 * se,
            "{statistic:?}: {estimate:?} against {exact}"
        );
    }
    let p = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01).unwrap();
    match engine::run(&spec(p, 2.5, 8, 2000.0).build().unwrap(), 2) {
        Err(e) => {
            assert!(
                matches!(e, EngineError::Core(Error::Unstable { .. })),
                "{e:?}"
            );
            let message = e.to_string();
            assert!(
                message.contains("splitting") && message.contains("2.5"),
                "{message}"
            );
        }
        Ok(_) => panic!("omega h = 2.5 must be refused"),
    }
}

/// Grazing: the mass released at rest on the stop with tiny noise (f_e = 1e-7) makes
/// many impacts at tiny speeds. Where c x^3 is negligible (x ~ 1e-7: 1e-16 of the
/// spring), the paths are those of f = 1 (f_e = 0.1) on the linear spring scaled by
/// 1e-6, the resolved speed and the sticking threshold with them: the same impacts and
/// sticks, and E[H] times 1e-12.
#[test]
fn grazing_impacts_scale_with_the_noise() {
    let graze = Params::new(1.0, 1.0, 1.0, 1e-6, 0.5, 0.01).unwrap();
    let unit = Params::new(1.0, 1.0, 0.0, 1.0, 0.5, 0.01).unwrap();
    let [tiny, scaled] =
        [graze, unit].map(|p| engine::run(&spec(p, 0.01, 4, 100.0).build().unwrap(), 1).unwrap());
    assert_eq!(tiny.paths.impacts, scaled.paths.impacts);
    assert_eq!(tiny.paths.sticks, scaled.paths.sticks);
    assert!(
        tiny.paths.impacts.iter().all(|&n| n > 20),
        "{:?}",
        tiny.paths.impacts
    );
    assert_rel(
        "E[H] scaled by 1e-12",
        tiny.mean_energy().value,
        1e-12 * scaled.mean_energy().value,
        1e-12,
    );
}

/// r at its smallest positive value: every rebound is slower than the sticking
/// threshold, so every impact leaves the mass at rest on the stop, as it does at
/// r = 1e-3 on the same noise: the two runs agree bit for bit.
#[test]
fn the_smallest_restitution_sticks_at_every_impact() {
    let [dead, small] = [5e-324, 1e-3].map(|r| {
        let p = Params::new(1.0, 1.0, 1.0, 1.0, r, 0.01).unwrap();
        engine::run(&spec(p, 0.01, 4, 100.0).build().unwrap(), 1).unwrap()
    });
    assert_eq!(dead.paths.sticks, dead.paths.impacts);
    assert!(
        dead.paths.impacts.iter().all(|&n| n > 100),
        "{:?}",
        dead.paths
    );
    // Every path and its impacts the same (the default ladder of impact speeds scales
    // with r, so the counts above its speeds are not compared).
    assert_eq!(dead.paths.means, small.paths.means);
    assert_eq!(dead.paths.impacts, small.paths.impacts);
    assert_eq!(dead.paths.sticks, small.paths.sticks);
}

#[test]
fn compensated_sums_keep_their_digits() {
    // 1e8 additions of 0.1: a naive sum drifts by ~1e-6 relative; Neumaier's stays exact
    // to one rounding of the true sum 1e7.
    let mut s = CompensatedSum::default();
    let mut naive = 0.0f64;
    for _ in 0..100_000_000u64 {
        s.add(0.1);
        naive += 0.1;
    }
    assert!(
        (s.value() - 1e7).abs() <= 1e7 * f64::EPSILON * 2.0,
        "{}",
        s.value()
    );
    assert!(
        (naive - 1e7).abs() > 1e-3,
        "the naive sum does drift ({naive}), so the test can fail"
    );
}

/// More path-steps than a 32-bit counter holds (5e9 > 2^32), each path 5e7 steps long
/// (its sums compensated), against the Gibbs law's velocity variance.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn five_billion_path_steps_without_overflow_or_drift() {
    let p = Params::new(1.0, 25.0, 50.0, 0.6, 1.0, 0.01).unwrap();
    // b_e = 0.25, c_e = 0.5, f_e = 0.06, r = 1: Gibbs law, E[x2^2] = f_e^2 / (2 b_e).
    let s = spec(p, 0.05, 100, 2.5e6).sample_every(10).build().unwrap();
    let run = engine::run(&s, 2).unwrap();
    assert!(run.path_steps >= 5_000_000_000);
    let v = run.velocity_variance();
    let exact = 0.06f64.powi(2) / 0.5;
    assert!(
        (v.value - exact).abs() < 4.0 * v.stderr.unwrap() + 2e-3 * exact,
        "{v:?} vs {exact}"
    );
}

#[test]
fn core_inputs_give_typed_errors() {
    let p = Params::paper_default();
    assert!(matches!(
        Splitting::new(&p, f64::INFINITY, Chatter::default()),
        Err(Error::NonFinite { param: Param::Dt })
    ));
    assert!(matches!(
        Splitting::new(&p, 0.01, Chatter { factor: f64::NAN }),
        Err(Error::OutOfRange {
            param: Param::Stick,
            ..
        })
    ));
    assert!(matches!(
        Schedule::new(0.01, 1.0, 0.0, 1),
        Err(Error::OutOfRange {
            param: Param::Time,
            ..
        })
    ));
    // A step of zero or below is named as the step, not as the burn-in it divides.
    for dt in [0.0, -1.0] {
        assert!(matches!(
            Schedule::new(dt, 1.0, 1.0, 1),
            Err(Error::OutOfRange {
                param: Param::Dt,
                ..
            })
        ));
    }
    assert!(matches!(
        Schedule::new(0.01, 1.0, 1.0, 0),
        Err(Error::OutOfRange {
            param: Param::SampleEvery,
            ..
        })
    ));
    assert!(matches!(
        Schedule::new(1e-300, 1.0, 1e300, 1),
        Err(Error::OutOfRange { .. })
    ));
    let elastic = Params::new(1.0, 0.0, 1.0, 1.0, 1.0, 0.01).unwrap();
    let s = Splitting::new(&elastic, 0.01, Chatter::default()).unwrap();
    let sched = Schedule::new(0.01, 0.0, 1.0, 1).unwrap();
    let err = run_path(
        &s,
        &elastic,
        &Ziggurat::new(),
        &mut path_rng(0, 0),
        &sched,
        &mut (),
    )
    .unwrap_err();
    assert!(matches!(err, Error::NotNormalisable { .. }));
}
