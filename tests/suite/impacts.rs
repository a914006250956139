//! Impact statistics by speed (docs/theory.md, section 7): the Monte Carlo's rates of
//! impacts faster than a speed against the exact law's at several r, the slow-impact
//! exponent measured from exact solutions against its equation, and the total count's
//! dependence on the step, shown rather than hidden. Fixed seeds; every comparison
//! states its standard error.
//!
//! The model throughout: `a = b = c = f = 1`, `eps = 1` (`f_e = 1`, relaxation time
//! about 1, velocity scale about 0.6), so that a few hundred paths mix fast.

use vibro::engine::impact_speeds::is_resolved;
use vibro::engine::{self, Ensemble};
use vibro::exact::{slow_impact_exponent, Exact, Target};
use vibro_core::Params;
use vibro_suite::ensemble;

fn model(r: f64) -> Params {
    Params::new(1.0, 1.0, 1.0, 1.0, r, 1.0).unwrap()
}

fn run(params: Params, dt: f64, speeds: &[f64]) -> Ensemble {
    let spec = ensemble(params, 256)
        .dt(dt)
        .impact_speeds(speeds.to_vec())
        .build()
        .unwrap();
    engine::run(&spec, 2).unwrap()
}

fn exact(params: Params, tol: f64, speeds: &[f64], totals: bool) -> Exact {
    let target = Target {
        tol,
        // The bulk moments must converge; the impact statistics are aimed at.
        required: Target::BULK.to_vec(),
        impact_speeds: speeds.to_vec(),
        impact_totals: totals,
        ..Target::default()
    };
    Exact::solve(&params, &target).unwrap_or_else(|e| panic!("{params:?}: {e}"))
}

/// Speeds resolved at both steps used (at least 4 f_e sqrt(dt) = 0.4 at dt = 0.01).
const RESOLVED: [f64; 3] = [0.4, 0.8, 1.6];

/// The splitting Monte Carlo's rates above the resolved speeds against the exact law's
/// (converged to 1e-4) at each of `restitutions` and `steps`: within 4 standard errors,
/// each standard error under 2 % of its rate (from the spread of 256 paths).
fn check_rates_above(restitutions: &[f64], steps: &[f64]) {
    for &r in restitutions {
        let law = exact(model(r), 1e-4, &RESOLVED, false);
        let expected = law.rates_above(&RESOLVED);
        for &dt in steps {
            let mc = run(model(r), dt, &RESOLVED);
            for ((u, got), (want, estimate)) in RESOLVED.iter().zip(mc.rates_above()).zip(&expected)
            {
                assert!(is_resolved(*u, &model(r), dt));
                assert!(
                    *estimate <= 1e-4,
                    "r = {r}, u = {u}: exact estimate {estimate}"
                );
                let se = got.stderr.unwrap();
                assert!(se < 0.02 * want, "r = {r}, u = {u}: se {se}");
                let z = (got.value - want) / se;
                assert!(
                    z.abs() < 4.0,
                    "r = {r}, dt = {dt}, u = {u}: {} vs {want} ({z:+.1} se)",
                    got.value
                );
            }
        }
    }
}

/// At r = 0.2, 0.3, 0.5, 0.9 and dt = 0.01, 0.005 (24 comparisons: noise alone crosses
/// 4 in any of them with probability 0.15 %; each standard error 0.3-1.5 % of its
/// rate), while at small r the total count does not agree.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn rates_above_resolved_speeds_agree_with_the_exact_law() {
    check_rates_above(&[0.2, 0.3, 0.5, 0.9], &[0.01, 0.005]);
}

/// The same at r = 0.3 (where most impacts are slow) and 0.9, dt = 0.01 only.
#[test]
fn rates_above_resolved_speeds_agree_with_the_exact_law_at_two_restitutions() {
    check_rates_above(&[0.3, 0.9], &[0.01]);
}

/// At a speed the step does not resolve the rate above it is biased high (slow bounces
/// merge into faster ones), and the bias goes as the step resolves it: at r = 0.3, the
/// rate above 0.15 at dt = 0.02 (0.15 = 1.06 f_e sqrt(dt)) is more than 4 standard
/// errors above the exact value, at dt = 0.00125 (3.5 f_e sqrt(dt)) within 3.
#[test]
fn the_rate_above_a_speed_converges_as_the_step_resolves_it() {
    let speeds = [0.15];
    let law = exact(model(0.3), 1e-4, &speeds, false);
    let (want, estimate) = law.rates_above(&speeds)[0];
    assert!(estimate <= 1e-4, "{estimate}");
    let z = |dt: f64| {
        let got = run(model(0.3), dt, &speeds).rates_above()[0];
        (got.value - want) / got.stderr.unwrap()
    };
    let coarse = z(0.02);
    assert!(coarse > 4.0, "dt = 0.02: {coarse:+.1} se");
    assert!(!is_resolved(0.15, &model(0.3), 0.02));
    let fine = z(0.00125);
    assert!(fine.abs() < 3.0, "dt = 0.00125: {fine:+.1} se");
}

/// The log-log slope of the total count's deficit from the exact total over `steps`
/// at each of `restitutions`, against theta / 2: within 3 of its standard error (each
/// count's, through the logarithm of its deficit) plus what the exact total's own
/// estimated error moves it by.
fn check_total_count_slope(restitutions: &[f64], steps: &[f64]) {
    for &r in restitutions {
        let (total, estimate) = exact(model(r), 1e-4, &[], false).total_impact_rate();
        assert!(estimate < 0.02, "r = {r}: exact total estimate {estimate}");
        // Per step: ln dt, the deficit and the count's standard error.
        let points: Vec<(f64, f64, f64)> = steps
            .iter()
            .map(|&dt| {
                let count = run(model(r), dt, &[1.0]).impact_rate();
                let deficit = total - count.value;
                assert!(deficit > 0.0, "r = {r}, dt = {dt}: {count:?} >= {total}");
                (dt.ln(), deficit, count.stderr.unwrap())
            })
            .collect();
        let weights = slope_weights(&points.iter().map(|p| p.0).collect::<Vec<_>>());
        let slope: f64 = weights.iter().zip(&points).map(|(w, p)| w * p.1.ln()).sum();
        let counts_se = (weights.iter().zip(&points))
            .map(|(w, p)| (w * p.2 / p.1).powi(2))
            .sum::<f64>()
            .sqrt();
        let total_shift: f64 = weights.iter().zip(&points).map(|(w, p)| w / p.1).sum();
        let allowed = 3.0 * counts_se + (total_shift * estimate * total).abs();
        let half_theta = 0.5 * slow_impact_exponent(r).unwrap();
        eprintln!("r = {r}: slope {slope:.4} vs theta/2 = {half_theta:.4}, allowed {allowed:.4}");
        assert!(
            (slope - half_theta).abs() <= allowed,
            "r = {r}: slope {slope:.4} vs theta/2 = {half_theta:.4} (allowed {allowed:.4})"
        );
    }
}

/// The total count misses the impacts slower than about f_e sqrt(dt), whose rate
/// vanishes like (f_e sqrt(dt))^theta: so its deficit from the exact total shrinks like
/// dt^(theta / 2), 0.20 at r = 0.3 and 0.052 at r = 0.2 (the slow creep users see as
/// they refine the step). Five steps from 0.02 to 0.00125.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn the_total_count_converges_only_like_dt_to_the_half_theta() {
    check_total_count_slope(&[0.3, 0.2], &[0.02, 0.01, 0.005, 0.0025, 0.00125]);
}

/// The same over the three coarsest steps (a quarter of the cost).
#[test]
fn the_total_count_converges_only_like_dt_to_the_half_theta_over_coarse_steps() {
    check_total_count_slope(&[0.3, 0.2], &[0.02, 0.01, 0.005]);
}

/// The least-squares slope of y against `x` is the sum of these weights times the y.
fn slope_weights(x: &[f64]) -> Vec<f64> {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let sxx: f64 = x.iter().map(|v| (v - mean).powi(2)).sum();
    x.iter().map(|v| (v - mean) / sxx).collect()
}

/// The exponent from exact solutions: the rate of impacts slower than u goes like
/// u^theta, so the rate between u/2 and u over the rate between u and 2u is 2^-theta.
/// Measured on speeds 0.019-0.15 (below them the grid's cells resolve the density as
/// constant, which gives 2; above, the corner's asymptotics fade) against the root of
/// 2 sin(5 pi / 6 - pi theta / 3) = r^-theta, within 0.04, at r = 0.5, 0.7, 0.85 (where
/// theta = 1, 1.515, 1.80; below r = 0.5 the grid does not resolve these speeds).
#[test]
fn the_slow_impact_exponent_shows_in_the_exact_rates() {
    let speeds = [0.01875, 0.0375, 0.075, 0.15];
    for r in [0.5, 0.7, 0.85] {
        let rates = exact(model(r), 1e-3, &speeds, false).rates_above(&speeds);
        let between: Vec<f64> = rates.windows(2).map(|w| w[0].0 - w[1].0).collect();
        let measured: Vec<f64> = between.windows(2).map(|w| (w[1] / w[0]).log2()).collect();
        let mean = measured.iter().sum::<f64>() / measured.len() as f64;
        let theta = slow_impact_exponent(r).unwrap();
        assert!(
            (mean - theta).abs() < 0.04,
            "r = {r}: measured {measured:?} vs theta = {theta}"
        );
    }
}
