//! Coupled pairs (docs/theory.md, section 8): the difference of a pair's time averages
//! at `h` and `2h` estimates the same change of the stationary mean as two independent
//! runs do, with a far smaller standard error; and synchronous coupling, which the
//! unfolded coupling replaces, would not have reduced it at all. Fixed seeds; every
//! comparison states its standard error.
//!
//! The bench's model: `a = 1, b_e = 0.25, c_e = 0.5, f_e = 0.6`.

use vibro::engine::coupled::{self, CoupledSpec};
use vibro::engine::{self, SchemeKind, WithError};
use vibro_core::Params;
use vibro_core::Statistic;

fn model(r: f64) -> Params {
    Params::new(1.0, 0.25, 0.5, 0.6, r, 1.0).unwrap()
}

fn pairs_spec(r: f64, coarse: f64, paths: u64, time: f64) -> CoupledSpec {
    CoupledSpec {
        params: model(r),
        scheme: SchemeKind::Splitting,
        fine_dt: 0.5 * coarse,
        burn: 40.0,
        time,
        sample_every: 1,
        paths,
        seed: 11,
    }
}

fn pairs(r: f64, coarse: f64, paths: u64, time: f64) -> coupled::CoupledRun {
    coupled::run(&pairs_spec(r, coarse, paths, time), 2).unwrap()
}

fn independent(r: f64, dt: f64, paths: u64, time: f64, seed: u64) -> WithError {
    let p = model(r);
    let spec = vibro_suite::ensemble(p, paths)
        .dt(dt)
        .burn(40.0)
        .time(time)
        .sample_every(1)
        .seed(seed)
        .bins(10)
        .impact_speeds(Vec::new())
        .build()
        .unwrap();
    engine::run(&spec, 2).unwrap().mean_energy()
}

/// `E_2h[H] - E_h[H]` from pairs against the same from two independent runs of the
/// same path-time: within four combined standard errors; the change resolved by both
/// (more than six standard errors, so the comparison means something); and the pairs'
/// standard error under a quarter of the independent runs'.
fn check_pair_against_independent(r: f64, coarse: f64, paths: u64, time: f64) {
    let pair = pairs(r, coarse, paths, time).difference(Statistic::MeanEnergy);
    let (coarse_run, fine_run) = (
        independent(r, coarse, paths, time, 1),
        independent(r, 0.5 * coarse, paths, time, 2),
    );
    let plain = coarse_run.value - fine_run.value;
    let plain_se = coarse_run.stderr.unwrap().hypot(fine_run.stderr.unwrap());
    let pair_se = pair.stderr.unwrap();
    let z = (pair.value - plain) / plain_se.hypot(pair_se);
    eprintln!("r = {r}, h = {coarse}: pair {:.4e} +- {pair_se:.2e}, independent {plain:.4e} +- {plain_se:.2e}, z = {z:.2}", pair.value);
    assert!(
        z.abs() < 4.0,
        "r = {r}: pair {pair:?}, independent {plain} +- {plain_se}"
    );
    assert!(
        plain.abs() > 6.0 * plain_se,
        "r = {r}: {plain} +- {plain_se}"
    );
    assert!(
        pair_se < 0.25 * plain_se,
        "r = {r}: {pair_se} vs {plain_se}"
    );
}

/// At r = 1 (smooth unfolding) and r = 0.5 (dissipative impacts), h = 0.2 against 0.1
/// on 2048 paths of 20 000 time units (4.1e7 path-time; the runs' standard error about
/// 4e-4 of E[H]; the pairs' error measured a twelfth of the independent runs' at r = 1,
/// an eighth at r = 0.5).
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn a_pair_difference_is_the_difference_of_independent_runs() {
    for r in [1.0, 0.5] {
        check_pair_against_independent(r, 0.2, 2048, 20_000.0);
    }
}

/// The same checks on a sixteenth of the path-time at twice the step (h = 0.4 against
/// 0.2, where the change is four times larger: resolved by 12 and 21 standard errors).
#[test]
fn a_pair_difference_is_the_difference_of_independent_runs_at_a_coarse_step() {
    for r in [1.0, 0.5] {
        check_pair_against_independent(r, 0.4, 512, 5_000.0);
    }
}

/// The unfolded coupling's variance falls with the step (the pair's paths approach
/// each other), as the ladder needs: at r = 1 the difference's standard error at
/// `h = 0.025` is under a third of that at `h = 0.2` for the same path-time.
#[test]
fn the_pair_error_falls_with_the_step() {
    let se = |h: f64| {
        let d = pairs(1.0, h, 64, 2000.0).difference(Statistic::MeanEnergy);
        d.stderr.unwrap()
    };
    let (coarse, fine) = (se(0.2), se(0.025));
    assert!(fine < coarse / 3.0, "{fine} vs {coarse}");
}

/// Schemes without a coupling are refused with a message naming the one that has it.
#[test]
fn only_the_splitting_scheme_is_coupled() {
    let mut spec = CoupledSpec {
        params: model(0.9),
        scheme: SchemeKind::Euler,
        fine_dt: 0.01,
        burn: 1.0,
        time: 10.0,
        sample_every: 1,
        paths: 2,
        seed: 1,
    };
    for scheme in [SchemeKind::Euler, SchemeKind::SplittingThreePoint] {
        spec.scheme = scheme;
        let err = coupled::run(&spec, 1).unwrap_err();
        let err = err.to_string();
        assert!(err.contains("use splitting"), "{err}");
    }
}

/// The splitting scheme's step bias is of second order at r = 1 and 0.9 (README: weak
/// order 2.00, measured by the full bench): the pairs' change of E[H] from h to 2h
/// shrinks fourfold when h halves (twofold for a first-order bias). The order
/// log2(d(0.2, 0.4) / d(0.1, 0.2)) within 3 of its standard error (propagated from the
/// pairs' errors) of 2, and that error small enough to tell 2 from 1 by more than 6 of it.
#[test]
fn the_step_bias_is_of_second_order_at_r_1_and_0_9() {
    for r in [1.0, 0.9] {
        // Two seeds, so that the two differences' errors are independent.
        let [coarse, fine] = [(0.4, 21), (0.2, 22)].map(|(h, seed)| {
            let spec = CoupledSpec {
                seed,
                ..pairs_spec(r, h, 512, 4000.0)
            };
            coupled::run(&spec, 2)
                .unwrap()
                .difference(Statistic::MeanEnergy)
        });
        let order = (coarse.value / fine.value).log2();
        let relative_se =
            (coarse.stderr.unwrap() / coarse.value).hypot(fine.stderr.unwrap() / fine.value);
        let order_se = relative_se / std::f64::consts::LN_2;
        eprintln!("r = {r}: differences {coarse:?} {fine:?}: order {order:.3} +- {order_se:.3}");
        assert!(order_se < 1.0 / 6.0, "r = {r}: order {order} +- {order_se}");
        assert!(
            (order - 2.0).abs() < 3.0 * order_se,
            "r = {r}: order {order} +- {order_se}"
        );
    }
}
