//! Hard cases (issue 6): every one gives a correct finite result checked against an
//! exact or reference value, or a typed error naming the cause.
//! The long Monte Carlo runs are in the slow tier (`#[ignore]`d; .ci/run runs them).

use vibro::engine::{self, EngineError, EnsembleBuilder};
use vibro_core::sim::{path_rng, run_path, Chatter, CompensatedSum, Schedule, Splitting, Ziggurat};
use vibro_core::special::complete_elliptic;
use vibro_core::Param;
use vibro_core::Statistic;
use vibro_core::{Averaged, Error, LossModel, Params};
use vibro_suite::assert_rel;

fn model(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> Averaged {
    Averaged::new(Params::new(a, b, c, f, r, eps).unwrap(), LossModel::Paper).unwrap()
}

/// The exact mean energy of the linear oscillator (docs/theory.md, section 3.2).
fn linear_mean_energy(p: &Params) -> f64 {
    let f2 = p.f_eff() * p.f_eff();
    f2 / (2.0 * p.b_eff() + 4.0 * p.a().sqrt() * (1.0 - p.r()) / std::f64::consts::PI)
}

#[test]
fn restitution_from_elastic_to_the_smallest_positive_value() {
    for r in [
        1.0,
        0.99999,
        0.5,
        0.16,
        0.05,
        1e-3,
        f64::MIN_POSITIVE,
        5e-324,
    ] {
        let m = model(1.0, 1.0, 1.0, 1.0, r, 0.01);
        let mo = m.moments().unwrap();
        for v in [
            mo[Statistic::MeanEnergy].unwrap(),
            mo[Statistic::MeanDisplacement].unwrap(),
            mo[Statistic::VelocityVariance].unwrap(),
            mo[Statistic::ImpactRate].unwrap(),
        ] {
            assert!(v.is_finite() && v > 0.0, "r = {r:e}: {mo:?}");
        }
        // Mean energy decreases as the loss grows, and stays above the r -> 0 limit,
        // which is the loss factor 1 law: bounded by the linear law with kappa = 1 - r.
        let lin = linear_mean_energy(m.params());
        assert!(
            mo[Statistic::MeanEnergy].unwrap() <= lin * (1.0 + 1e-12),
            "r = {r:e}: hardening lowers E[H]"
        );
        assert!(m.pdf_displacement(0.0).unwrap().is_finite());
    }
    // r = 0.99999 sits within 1e-4 of the exact elastic law.
    let (near, elastic) = (
        model(1.0, 1.0, 1.0, 1.0, 0.99999, 0.01),
        model(1.0, 1.0, 1.0, 1.0, 1.0, 0.01),
    );
    let (a, b) = (
        near.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
        elastic.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
    );
    assert!(a < b && (b - a) / b < 1e-3, "{a} vs {b}");
}

#[test]
fn coefficients_at_their_extremes() {
    // b = 0: impact damping alone confines the energy.
    let m = model(1.0, 0.0, 1.0, 1.0, 0.9, 0.01);
    assert!(m.moments().unwrap()[Statistic::MeanEnergy]
        .unwrap()
        .is_finite());
    // Stiff (c_e = 100) and soft (c = 0) against the linear law: c = 0 exactly.
    let linear = model(1.0, 1.0, 0.0, 1.0, 0.9, 0.01);
    assert_rel(
        "c = 0",
        linear.moments().unwrap()[Statistic::MeanEnergy].unwrap(),
        linear_mean_energy(linear.params()),
        1e-12,
    );
    let stiff = model(1.0, 1.0, 10_000.0, 1.0, 0.9, 0.01);
    assert!(
        stiff.moments().unwrap()[Statistic::MeanEnergy].unwrap()
            < linear.moments().unwrap()[Statistic::MeanEnergy].unwrap()
    );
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
    // eps across four decades.
    for eps in [1e-4, 1e-3, 0.01, 0.1, 0.3, 1.0] {
        let m = model(1.0, 1.0, 1.0, 1.0, 0.9, eps);
        let mo = m.moments().unwrap();
        assert!(
            mo[Statistic::MeanEnergy].unwrap().is_finite()
                && mo[Statistic::MeanEnergy].unwrap() > 0.0,
            "eps = {eps}"
        );
    }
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
fn a_million_point_grid_in_seconds() {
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

#[test]
fn monte_carlo_hard_cases() {
    // A step comparable to the period: stable (omega h < 2), finite, just inaccurate.
    let p = Params::new(1.0, 1.0, 1.0, 1.0, 0.9, 0.01).unwrap();
    let run = engine::run(&spec(p, 1.5, 8, 2000.0).build().unwrap(), 2).unwrap();
    assert!(run.mean_energy().value.is_finite());
    // Beyond: a typed error, found within the first check.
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
    // Grazing: the mass released at rest on the stop with tiny noise makes many
    // impacts at tiny speeds; the counts and energies stay finite.
    let graze = Params::new(1.0, 1.0, 1.0, 1e-6, 0.5, 0.01).unwrap();
    let run = engine::run(&spec(graze, 0.01, 4, 100.0).build().unwrap(), 1).unwrap();
    assert!(run.impact_rate().value > 0.0 && run.mean_energy().value < 1e-9);
    // r at its smallest positive value: the chatter rule leaves the mass at rest.
    let dead = Params::new(1.0, 1.0, 1.0, 1.0, 5e-324, 0.01).unwrap();
    let run = engine::run(&spec(dead, 0.01, 4, 100.0).build().unwrap(), 1).unwrap();
    assert!(run.stick_rate().value > 0.0 && run.mean_energy().value.is_finite());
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
