//! The Monte Carlo against exact results, with stated standard errors and fixed seeds.

use vibro::engine::{self, EnsembleSpec, PathTable, SchemeKind, WithError};
use vibro::exact::Target;
use vibro::named::Named;
use vibro_core::sim::{path_rng, run_path, Chatter, Euler, Schedule, Splitting, Ziggurat};
use vibro_core::Param;
use vibro_core::{Error, Params, Statistic};
use vibro_suite::{ensemble, read_table};

const GIBBS: &str = include_str!("../reference/gibbs.txt");

/// Standard normal tail `P(|Z| > t)`.
fn two_sided_tail(t: f64) -> f64 {
    // erfc by its continued fraction is overkill here: integrate the density.
    let n = 200_000;
    let end = 12.0;
    let h = (end - t) / n as f64;
    let f = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    // Simpson's rule, error far below the test's standard errors.
    let mut s = f(t) + f(end);
    for i in 1..n {
        s += f(t + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    2.0 * s * h / 3.0
}

#[test]
fn ziggurat_moments_and_tails_within_four_standard_errors() {
    let gauss = Ziggurat::new();
    let mut rng = path_rng(2026, 0);
    let n = 4_000_000usize;
    let (mut m1, mut m2, mut m4) = (0.0, 0.0, 0.0);
    let thresholds = [1.0, 2.0, 3.654_152_885_361_009, 4.5];
    let mut beyond = [0usize; 4];
    for _ in 0..n {
        let z = gauss.sample(&mut rng);
        m1 += z;
        m2 += z * z;
        m4 += z * z * z * z;
        for (count, t) in beyond.iter_mut().zip(thresholds) {
            *count += usize::from(z.abs() > t);
        }
    }
    let nf = n as f64;
    let (m1, m2, m4) = (m1 / nf, m2 / nf, m4 / nf);
    // Standard errors of the sample moments of N(0,1): sqrt(1/n), sqrt(2/n), sqrt(96/n).
    assert!(m1.abs() < 4.0 * (1.0 / nf).sqrt(), "mean {m1}");
    assert!((m2 - 1.0).abs() < 4.0 * (2.0 / nf).sqrt(), "variance {m2}");
    assert!(
        (m4 - 3.0).abs() < 4.0 * (96.0 / nf).sqrt(),
        "fourth moment {m4}"
    );
    for (count, t) in beyond.iter().zip(thresholds) {
        let p = two_sided_tail(t);
        let se = (p * (1.0 - p) / nf).sqrt();
        let got = *count as f64 / nf;
        assert!(
            (got - p).abs() < 4.0 * se,
            "P(|Z| > {t}) = {got} vs {p} (se {se})"
        );
    }
}

fn spec(
    params: Params,
    scheme: SchemeKind,
    dt: f64,
    paths: u64,
    burn: f64,
    time: f64,
    seed: u64,
) -> EnsembleSpec {
    ensemble(params, paths)
        .scheme(scheme)
        .dt(dt)
        .burn(burn)
        .time(time)
        .sample_every(2)
        .seed(seed)
        .bins(50)
        .build()
        .unwrap()
}

fn se(w: WithError) -> f64 {
    w.stderr.expect("several paths give a standard error")
}

/// Sampled time per path of the elastic check, and the relative standard error it must
/// reach on each extrapolated statistic.
const TIME: f64 = 4000.0;
const RESOLVES: f64 = 4e-3;

#[test]
fn elastic_monte_carlo_matches_the_gibbs_law_after_removing_a_second_order_bias() {
    // The last row of gibbs.txt relaxes fast (b_e = 0.25): exact E[H], E[x2^2], rate.
    // Normal and three-point increments alike (the latter's first five moments are
    // normal, so the same weak order is expected).
    let row = read_table(GIBBS).pop().unwrap();
    let (a, b, c, f) = (row[0], row[1], row[2], row[3]);
    assert_eq!((a, b, c, f), (1.0, 0.25, 0.5, 0.6));
    let (mean_h, mean_x, var_v, rate) = (row[5], row[6], row[7], row[8]);
    let params = Params::new(a, b, c, f, 1.0, 1.0).unwrap();
    for scheme in [SchemeKind::Splitting, SchemeKind::SplittingThreePoint] {
        let coarse = engine::run(&spec(params, scheme, 0.1, 256, 40.0, TIME, 11), 2).unwrap();
        let fine = engine::run(&spec(params, scheme, 0.05, 256, 40.0, TIME, 12), 2).unwrap();
        for (name, exact, pick) in [
            (
                "E[H]",
                mean_h,
                engine::Ensemble::mean_energy as fn(&engine::Ensemble) -> WithError,
            ),
            ("E[x1]", mean_x, engine::Ensemble::mean_displacement),
            ("E[x2^2]", var_v, engine::Ensemble::velocity_variance),
            ("impact rate", rate, engine::Ensemble::impact_rate),
        ] {
            let (c, f) = (pick(&coarse), pick(&fine));
            // Weak order 2: bias(h) = 4 bias(h/2), so the extrapolation (4 fine - coarse)
            // / 3 removes it; a first-order bias would leave two thirds of the fine
            // run's (seen here only above about 2.4 % at h = 0.05, 4 se of at most 0.4 %
            // over two thirds; the order itself is pinned far tighter by
            // coupled::the_step_bias_is_of_second_order_at_r_1_and_0_9).
            // The two runs are independent: their errors add in quadrature.
            let extrapolated = (4.0 * f.value - c.value) / 3.0;
            let stderr = (16.0 * se(f).powi(2) + se(c).powi(2)).sqrt() / 3.0;
            let scheme = scheme.name();
            println!(
                "{scheme} {name}: fine {} +- {} coarse {} extrapolated {extrapolated} +- {stderr}, exact {exact}",
                f.value,
                se(f),
                c.value
            );
            assert!(
                (extrapolated - exact).abs() <= 4.0 * stderr,
                "{scheme} {name}: extrapolated {extrapolated} +- {stderr} vs exact {exact}"
            );
            assert!(
                stderr < RESOLVES * exact,
                "{name}: the test resolves {RESOLVES} ({stderr})"
            );
        }
    }
}

#[test]
fn three_point_increments_have_the_normal_low_moments() {
    use vibro_core::sim::{three_point, IncrementLanes, ThreePointLanes};
    let s3 = 3f64.sqrt();
    // The word boundaries: lowest sixth -sqrt 3, next sixth +sqrt 3, the rest 0.
    let sixth = 3_074_457_345_618_258_603u64;
    for (bits, want) in [
        (0, -s3),
        (sixth - 1, -s3),
        (sixth, s3),
        (2 * sixth - 1, s3),
        (2 * sixth, 0.0),
        (u64::MAX, 0.0),
    ] {
        assert_eq!(three_point(bits), want, "word {bits:#x}");
    }
    // Sample moments against 0, 1, 0, 3 (the fifth is 0 too; the sixth is 9, not the
    // normal 15), standard errors sqrt(Var[z^k] / n) from the law itself.
    let mut lanes = ThreePointLanes::<8>::new(4, 0);
    let gauss = Ziggurat::new();
    let mut z = [0.0; 8];
    let n = 4_000_000usize;
    let mut m = [0.0f64; 4];
    for _ in 0..n / 8 {
        lanes.fill(&gauss, &mut z);
        for x in z {
            let x2 = x * x;
            m[0] += x;
            m[1] += x2;
            m[2] += x2 * x;
            m[3] += x2 * x2;
        }
    }
    let nf = n as f64;
    // Var[z] = 1, Var[z^2] = 3 - 1 = 2, Var[z^3] = 9, Var[z^4] = 27 - 9 = 18.
    for (k, (want, var)) in [(0.0, 1.0), (1.0, 2.0), (0.0, 9.0), (3.0, 18.0)]
        .into_iter()
        .enumerate()
    {
        let got = m[k] / nf;
        let se = (var / nf).sqrt();
        assert!(
            (got - want).abs() < 4.0 * se,
            "moment {}: {got} vs {want} (se {se})",
            k + 1
        );
    }
}

/// Both schemes on hard parameter sets against a reference: the exact law where the
/// solver reaches (c = 0; b = 0, impacts alone removing energy), else (r = 0.05 and 0.01,
/// below the solver's r = 0.2) a splitting run at a quarter of its step (0.0025) on
/// other noise; Euler runs at 0.002 against the same reference, its second-order
/// partner's bias there below its own.
/// The bulk moments within 4 standard errors (those of the difference where the
/// reference is a run), over 32 paths of 2000 after 100 of burn-in (about 1-3 %).
#[test]
fn hard_parameter_sets_agree_with_a_reference() {
    for (name, params) in [
        ("c = 0", Params::new(1.0, 1.0, 0.0, 1.0, 0.9, 0.01).unwrap()),
        ("b = 0", Params::new(1.0, 0.0, 1.0, 1.0, 0.8, 0.01).unwrap()),
        (
            "r = 0.05",
            Params::new(1.0, 1.0, 1.0, 1.0, 0.05, 0.01).unwrap(),
        ),
        (
            "r = 0.01",
            Params::new(1.0, 1.0, 1.0, 1.0, 0.01, 0.1).unwrap(),
        ),
    ] {
        let reference = hard_set_reference(params);
        for (scheme, dt) in [(SchemeKind::Splitting, 0.01), (SchemeKind::Euler, 0.002)] {
            let run = engine::run(&spec(params, scheme, dt, 32, 100.0, 2000.0, 3), 2).unwrap();
            for (statistic, (want, want_se)) in &reference {
                let got = run.estimate(*statistic).unwrap();
                let z = (got.value - want) / se(got).hypot(*want_se);
                eprintln!("{name} {scheme:?}: {} z = {z:+.2}", statistic.key());
                assert!(
                    z.abs() < 4.0,
                    "{name} {scheme:?}: {got:?} vs {want} +- {want_se}"
                );
            }
        }
    }
}

/// The reference bulk moments of a hard set with their standard errors (0 for the
/// exact law, solved to 1e-4).
fn hard_set_reference(params: Params) -> Vec<(Statistic, (f64, f64))> {
    use vibro::exact::Exact;
    if params.r() >= 0.2 {
        let target = Target {
            tol: 1e-4,
            required: Target::BULK.to_vec(),
            ..Target::default()
        };
        let exact = Exact::solve(&params, &target).unwrap();
        return (Target::BULK.iter())
            .map(|&s| (s, (exact.moments()[s], 0.0)))
            .collect();
    }
    let fine = spec(params, SchemeKind::Splitting, 0.0025, 32, 100.0, 2000.0, 4);
    let run = engine::run(&fine, 2).unwrap();
    (Target::BULK.iter())
        .map(|&s| {
            let w = run.estimate(s).unwrap();
            (s, (w.value, se(w)))
        })
        .collect()
}

#[test]
fn chatter_rule_threshold_does_not_matter_at_small_steps() {
    // r = 0.05 < r_c: inelastic collapse at the stop. The resting rule's threshold
    // (a fraction of one step's velocity increment) must not move the statistics.
    let params = Params::new(1.0, 1.0, 1.0, 1.0, 0.05, 0.1).unwrap();
    let mut runs = Vec::new();
    for factor in [0.02, 1.0] {
        let s = spec(params, SchemeKind::Splitting, 0.002, 64, 20.0, 200.0, 5)
            .rebuild()
            .stick(factor)
            .build()
            .unwrap();
        runs.push(engine::run(&s, 2).unwrap());
    }
    // Both runs draw the same noise (one seed), so their difference is measured path by
    // path, with the paired standard error: far smaller than the two runs' own.
    for statistic in [Statistic::MeanEnergy, Statistic::MeanDisplacement] {
        let (a, b) = (
            runs[0].paths.means_of(statistic),
            runs[1].paths.means_of(statistic),
        );
        let difference = PathTable::estimate(a.iter().zip(b).map(|(x, y)| x - y));
        let own = se(runs[0].estimate(statistic).unwrap());
        let paired = se(difference);
        assert!(paired < own, "{statistic:?}: paired {paired} against {own}");
        assert!(
            difference.value.abs() < 4.0 * paired,
            "{statistic:?}: {difference:?} (relative to {own})"
        );
    }
    assert!(
        runs[1].stick_rate().value > runs[0].stick_rate().value,
        "a higher threshold sticks more often"
    );
}

#[test]
fn unstable_steps_are_typed_errors_found_early() {
    // Euler on a lightly damped oscillator: energy grows once h > b / omega^2.
    let params = Params::new(1.0, 0.01, 0.0, 0.1, 1.0, 1.0).unwrap();
    let gauss = Ziggurat::new();
    let schedule = Schedule::new(0.2, 0.0, 1e6, 1).unwrap();
    let euler = Euler::new(&params, 0.2, Chatter::default()).unwrap();
    let err = run_path(
        &euler,
        &params,
        &gauss,
        &mut path_rng(1, 0),
        &schedule,
        &mut (),
    )
    .unwrap_err();
    match err {
        Error::Unstable {
            scheme, dt, time, ..
        } => {
            assert_eq!((scheme, dt), ("euler", 0.2));
            assert!(time < 1e4, "found after {time} of 1e6 time units");
        }
        other => panic!("expected Unstable, got {other:?}"),
    }
    // Splitting beyond omega h = 2.
    let splitting = Splitting::new(&params, 2.5, Chatter::default()).unwrap();
    let schedule = Schedule::new(2.5, 0.0, 1e4, 1).unwrap();
    let err = run_path(
        &splitting,
        &params,
        &gauss,
        &mut path_rng(1, 0),
        &schedule,
        &mut (),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Unstable {
                scheme: "splitting",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(matches!(
        Splitting::new(&params, f64::NAN, Chatter::default()),
        Err(Error::NonFinite { param: Param::Dt })
    ));
    assert!(matches!(
        Euler::new(&params, 0.0, Chatter::default()),
        Err(Error::OutOfRange {
            param: Param::Dt,
            ..
        })
    ));
    assert!(matches!(
        Schedule::new(0.01, -1.0, 10.0, 1),
        Err(Error::OutOfRange {
            param: Param::Burn,
            ..
        })
    ));
}

#[test]
fn lane_generators_are_the_scalar_streams_bit_for_bit() {
    use rand_core::Rng;
    use vibro_core::sim::{IncrementLanes, XoshiroLanes};
    // Raw words: lane k of XoshiroLanes(seed, first) is rand_xoshiro's path_rng(seed, first + k).
    for (seed, first) in [(0u64, 0u64), (2026, 17), (u64::MAX, 1 << 40)] {
        let mut lanes = XoshiroLanes::<8>::new(seed, first);
        let mut scalar: Vec<_> = (0..8).map(|k| path_rng(seed, first + k)).collect();
        for _ in 0..1000 {
            let words = lanes.next_u64s();
            for (k, rng) in scalar.iter_mut().enumerate() {
                assert_eq!(
                    words[k],
                    rng.next_u64(),
                    "seed {seed} path {}",
                    first + k as u64
                );
            }
        }
    }
    // Normals, slow paths (wedges, tail: about 1 % of draws) included.
    let gauss = Ziggurat::new();
    let mut lanes = XoshiroLanes::<4>::new(9, 100);
    let mut scalar: Vec<_> = (0..4).map(|k| path_rng(9, 100 + k)).collect();
    let mut xi = [0.0; 4];
    let mut slow = 0;
    for _ in 0..200_000 {
        lanes.fill(&gauss, &mut xi);
        for (k, rng) in scalar.iter_mut().enumerate() {
            let z = gauss.sample(rng);
            assert_eq!(xi[k].to_bits(), z.to_bits());
            slow += usize::from(z.abs() > 3.654_152_885_361_009);
        }
    }
    assert!(slow > 50, "the tail was exercised ({slow} draws)");
}

/// Runs `L` paths in lockstep and each alone with its own stream; returns the lockstep
/// summaries after checking that they are the single paths' exactly.
fn lockstep_equals_single_paths<S: vibro_core::sim::Scheme, const L: usize>(
    scheme: &S,
    params: &Params,
    schedule: &Schedule,
) -> [vibro_core::sim::PathSummary; L] {
    use vibro_core::sim::{run_lanes, XoshiroLanes};
    let gauss = Ziggurat::new();
    let lanes = run_lanes(
        scheme,
        params,
        &gauss,
        &mut XoshiroLanes::<L>::new(5, 40),
        schedule,
        &mut (),
    )
    .unwrap();
    for (k, lane) in lanes.iter().enumerate() {
        let mut rng = path_rng(5, 40 + k as u64);
        let one = run_path(scheme, params, &gauss, &mut rng, schedule, &mut ()).unwrap();
        assert_eq!(*lane, one, "{} lane {k}", S::NAME);
    }
    let impacts: u64 = lanes.iter().map(|s| s.impacts).sum();
    assert!(impacts > 20, "impacts happened ({impacts})");
    lanes
}

#[test]
fn lockstep_lanes_reproduce_single_paths_exactly() {
    // r = 0.05 and a coarse step: impacts, sticking and the chatter rule on many steps.
    for (r, dt) in [(0.9, 0.05), (0.05, 0.2)] {
        let params = Params::new(1.0, 1.0, 1.0, 1.0, r, 0.1).unwrap();
        let schedule = Schedule::new(dt, 20.0, 400.0, 3).unwrap();
        let split = Splitting::new(&params, dt, Chatter::default()).unwrap();
        // Eight lanes take the few-lane form of the splitting step (a branch on whether
        // any lane crossed), 32 the branch-free one: both must be the single paths.
        let lanes = lockstep_equals_single_paths::<_, 8>(&split, &params, &schedule);
        lockstep_equals_single_paths::<_, 32>(&split, &params, &schedule);
        let euler = Euler::new(&params, dt.min(0.01), Chatter::default()).unwrap();
        lockstep_equals_single_paths::<_, 8>(&euler, &params, &schedule);
        if r < 0.1 {
            assert!(
                lanes.iter().any(|s| s.sticks > 0),
                "the chatter rule was exercised"
            );
        }
    }
}
