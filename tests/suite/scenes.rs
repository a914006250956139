//! Scenes beyond the paper's: a stop anywhere, two stops, none, a double well.
//!
//! At `r = 1` on every stop the stationary law is the Gibbs law
//! `p ~ exp(-2 b_e H / f_e^2)` on the domain between the stops, whatever the geometry
//! (docs/theory.md, "Scenes"): its moments and the impact rate at each stop,
//! `p_X(x_s) f_e / sqrt(4 pi b_e)`, come from the core's own adaptive quadrature here.
//! The exact solver must meet them to 1e-6, the Monte Carlo within 3 standard errors.
//! Below `r = 1` the judges are each other (and the mirror `x -> -x`).

use vibro::engine::{self, EnsembleSpec};
use vibro::exact::{Exact, Target};
use vibro_core::special::quadrature::{integrate_split, Tolerance, GK21};
use vibro_core::{Params, Statistic};

/// `a, b, c, f, r, eps` with `eps = 1` and the stops `lower`, `upper` (restitution
/// `r` at both, or `upper_r` at the upper one).
fn scene(a: f64, r: f64, lower: Option<f64>, upper: Option<f64>, upper_r: Option<f64>) -> Params {
    Params::new(a, 0.2, 1.0, 1.0, r, 1.0)
        .unwrap()
        .with_stops(lower, upper, upper_r)
        .unwrap()
}

/// The geometries of the checks: offset, preloaded, a clearance below, an upper stop
/// alone, two stops, no stop; a double well free, with a stop at its barrier top, with
/// end stops.
fn geometries() -> Vec<(&'static str, f64, Option<f64>, Option<f64>)> {
    vec![
        (
            "stop below the equilibrium (clearance)",
            1.0,
            Some(-0.5),
            None,
        ),
        ("preloaded stop above the equilibrium", 1.0, Some(0.8), None),
        ("upper stop alone", 1.0, None, Some(0.4)),
        ("two stops", 1.0, Some(-0.4), Some(0.3)),
        ("no stop", 1.0, None, None),
        ("double well, no stop", -1.0, None, None),
        (
            "double well, stop at the barrier top",
            -1.0,
            Some(0.0),
            None,
        ),
        ("double well with end stops", -1.0, Some(-1.3), Some(1.1)),
    ]
}

/// The Gibbs law of `p` (all stops elastic): `E[H]`, `E[x]`, `E[x^2]`, `E[v^2]` and the
/// total impact rate.
fn gibbs(p: &Params) -> [f64; 5] {
    let beta = 2.0 * p.b_eff() / (p.f_eff() * p.f_eff());
    let floor = p.energy_floor();
    // Where the weight has fallen by exp(-40): far below every tolerance here.
    let reach = p.displacement_range(floor + 40.0 / beta);
    let weight = |x: f64| (-beta * (p.potential(x) - floor)).exp();
    let mut cuts = vec![reach.0, reach.1];
    if p.a() < 0.0 {
        let bottom = (-p.a() / p.c_eff()).sqrt();
        cuts.extend(
            [-bottom, 0.0, bottom]
                .iter()
                .filter(|&&x| x > reach.0 && x < reach.1),
        );
    }
    cuts.sort_by(f64::total_cmp);
    // Absolute to 1e-13 of the scale of the integrals too: E[x] of a symmetric scene
    // is 0, where a relative tolerance cannot be met.
    let z_scale = integrate_split(
        &GK21,
        |x| Ok(weight(x)),
        &cuts,
        Tolerance::relative(1e-13),
        "Z",
    )
    .unwrap()
    .value;
    let mean = |g: &dyn Fn(f64) -> f64| {
        let tol = Tolerance {
            abs: 1e-13 * z_scale,
            rel: 1e-13,
        };
        integrate_split(
            &GK21,
            |x| Ok(g(x) * weight(x)),
            &cuts,
            tol,
            "a Gibbs moment",
        )
        .unwrap()
        .value
    };
    let z = mean(&|_| 1.0);
    let v2 = 1.0 / beta;
    let flux = p.f_eff() / (4.0 * core::f64::consts::PI * p.b_eff()).sqrt();
    let rate: f64 = p
        .stops()
        .iter()
        .map(|s| weight(s.position()) / z * flux)
        .sum();
    [
        mean(&|x| p.potential(x)) / z + 0.5 * v2,
        mean(&|x| x) / z,
        mean(&|x| x * x) / z,
        v2,
        rate,
    ]
}

/// A seeded splitting run of `p`: `(dt, paths, time)`, a tenth of the time as burn-in.
fn monte_carlo(p: Params, (dt, paths, time): (f64, u64, f64), seed: u64) -> engine::Ensemble {
    let spec = EnsembleSpec::builder(p)
        .dt(dt)
        .paths(paths)
        .time(time)
        .burn(0.1 * time)
        .seed(seed);
    engine::run(&spec.build().unwrap(), 2).unwrap()
}

const GIBBS_STATISTICS: [Statistic; 5] = [
    Statistic::MeanEnergy,
    Statistic::MeanDisplacement,
    Statistic::MeanSquareDisplacement,
    Statistic::VelocityVariance,
    Statistic::ImpactRate,
];

#[test]
fn the_exact_law_is_the_gibbs_law_at_r_1_for_every_geometry() {
    for (name, a, lower, upper) in geometries() {
        let p = scene(a, 1.0, lower, upper, None);
        let reference = gibbs(&p);
        let exact = Exact::solve(&p, &Target::default()).unwrap();
        for (statistic, want) in GIBBS_STATISTICS.into_iter().zip(reference) {
            let got = exact.moments()[statistic];
            // E[x] of a symmetric scene is 0 exactly; elsewhere relative.
            let scale = if statistic == Statistic::MeanDisplacement {
                reference[2].sqrt()
            } else {
                want.abs().max(f64::MIN_POSITIVE)
            };
            let error = (got - want).abs() / scale;
            assert!(
                error < 1e-6,
                "{name}: {} = {got}, Gibbs {want} (error {error:.1e})",
                statistic.key()
            );
        }
    }
}

#[test]
fn the_monte_carlo_is_the_gibbs_law_at_r_1_within_3_se() {
    for (k, (name, a, lower, upper)) in geometries().into_iter().enumerate() {
        let p = scene(a, 1.0, lower, upper, None);
        let reference = gibbs(&p);
        let run = monte_carlo(p, (0.005, 200, 400.0), 20 + k as u64);
        for (statistic, want) in GIBBS_STATISTICS.into_iter().zip(reference) {
            let mc = run.estimate(statistic).unwrap();
            let se = mc.stderr.unwrap();
            if se == 0.0 {
                // No stop: no impact, exactly.
                assert_eq!((mc.value, want), (0.0, 0.0), "{name}: {}", statistic.key());
                continue;
            }
            let z = (mc.value - want) / se;
            assert!(
                z.abs() < 3.0,
                "{name}: {} = {} +- {se}, Gibbs {want} ({z:+.2} se)",
                statistic.key(),
                mc.value
            );
        }
    }
}

#[test]
fn mirroring_a_scene_flips_the_mean_displacement_alone() {
    // Unequal restitutions: the mirror exchanges them with the stops.
    let left = scene(1.0, 0.6, Some(-0.3), Some(0.7), Some(0.9));
    let right = Params::new(1.0, 0.2, 1.0, 1.0, 0.9, 1.0)
        .unwrap()
        .with_stops(Some(-0.7), Some(0.3), Some(0.6))
        .unwrap();
    let target = Target {
        tol: 1e-4,
        ..Target::default()
    };
    let (a, b) = (
        Exact::solve(&left, &target).unwrap(),
        Exact::solve(&right, &target).unwrap(),
    );
    for statistic in Target::FIVE {
        let sign = if statistic == Statistic::MeanDisplacement {
            -1.0
        } else {
            1.0
        };
        let (x, y) = (a.moments()[statistic], sign * b.moments()[statistic]);
        assert!(
            (x - y).abs() < 2e-4 * x.abs(),
            "{}: {x} against the mirror's {y}",
            statistic.key()
        );
    }
}

#[test]
fn far_stops_are_no_stops() {
    // An upper stop far away gives the one-stop law; both far away, the free oscillator
    // (whose E[x] is 0): to the solver's tolerance, 1e-4 (a far stop changes the
    // solver's length unit through its loss term, so its grids, not its law).
    let target = Target {
        tol: 1e-4,
        ..Target::default()
    };
    let solve = |p: Params| Exact::solve(&p, &target).unwrap();
    for (near, far) in [
        (
            scene(1.0, 0.7, Some(0.0), None, None),
            scene(1.0, 0.7, Some(0.0), Some(30.0), None),
        ),
        (
            scene(1.0, 0.7, None, None, None),
            scene(1.0, 0.7, Some(-30.0), Some(30.0), None),
        ),
    ] {
        let (a, b) = (solve(near), solve(far));
        for statistic in [Statistic::MeanEnergy, Statistic::MeanSquareDisplacement] {
            let (x, y) = (a.moments()[statistic], b.moments()[statistic]);
            assert!(
                (x - y).abs() < 2e-4 * x.abs(),
                "{}: {x} vs {y}",
                statistic.key()
            );
        }
        // The far stop makes no impact (beyond the domain's reach it is no wall at all).
        let (x, y) = (
            a.moments()[Statistic::ImpactRate],
            b.moments()[Statistic::ImpactRate],
        );
        assert!((x - y).abs() <= 2e-4 * x, "impact rate {x} vs {y}");
    }
}

/// Hard scenes below `r = 1`: the Monte Carlo against the exact law within 3 se.
#[test]
fn hard_scenes_agree_exact_and_monte_carlo() {
    // The displacement scale of these models, sqrt(E[x^2]) of the free oscillator.
    let scale = gibbs(&scene(1.0, 1.0, None, None, None))[2].sqrt();
    for (k, (name, p)) in [
        ("preloaded stop", scene(1.0, 0.7, Some(0.8), None, None)),
        (
            "two stops 0.05 apart",
            scene(1.0, 0.8, Some(-0.025 * scale), Some(0.025 * scale), None),
        ),
        (
            "double well, stop at the barrier top",
            scene(-1.0, 0.6, Some(0.0), None, None),
        ),
        (
            "unequal restitutions",
            scene(1.0, 0.5, Some(-0.4), Some(0.6), Some(0.9)),
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let target = Target {
            tol: 1e-4,
            required: vec![
                Statistic::MeanEnergy,
                Statistic::MeanDisplacement,
                Statistic::VelocityVariance,
            ],
            ..Target::default()
        };
        let exact = Exact::solve(&p, &target).unwrap();
        let run = monte_carlo(p, (0.002, 100, 300.0), 40 + k as u64);
        for statistic in [
            Statistic::MeanEnergy,
            Statistic::MeanDisplacement,
            Statistic::MeanSquareDisplacement,
            Statistic::VelocityVariance,
        ] {
            let mc = run.estimate(statistic).unwrap();
            let want = exact.moments()[statistic];
            let z = (mc.value - want) / mc.stderr.unwrap();
            eprintln!("{name}: {} z = {z:+.2}", statistic.key());
            assert!(
                z.abs() < 3.0,
                "{name}: {} = {} +- {:?}, exact {want} ({z:+.2} se)",
                statistic.key(),
                mc.value,
                mc.stderr
            );
        }
    }
}
