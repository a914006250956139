//! The exact solver (vibro::exact) against exact results: the Gibbs law at r = 1
//! (tests/reference/gibbs.txt, mpmath), the linear impact oscillator's finite-volume
//! references (tests/reference/linear_fpk.txt), the model's exact scalings, and the
//! properties every density has (docs/theory.md, "The exact stationary law").

use vibro::exact::{Exact, Target};
use vibro_core::special::GK15;
use vibro_core::{Params, Statistic};
use vibro_suite::{assert_rel, read_table, rel_error};

const GIBBS: &str = include_str!("../reference/gibbs.txt");
const LINEAR_FPK: &str = include_str!("../reference/linear_fpk.txt");

fn params(a: f64, b: f64, c: f64, f: f64, r: f64, eps: f64) -> Params {
    Params::new(a, b, c, f, r, eps).unwrap()
}

fn solve(p: &Params, tol: f64, required: &[Statistic]) -> Exact {
    let target = Target {
        tol,
        required: required.to_vec(),
        ..Target::default()
    };
    Exact::solve(p, &target).unwrap_or_else(|e| panic!("{p:?}: {e}"))
}

const ALL: &[Statistic] = &Target::FIVE;
const BULK: &[Statistic] = &Target::BULK;
const ENERGY: &[Statistic] = &[Statistic::MeanEnergy];

/// Asserts every output of [`Target::FIVE`] within `tol` of the reference (in that
/// order) and the estimate honest (the actual error at most 3 times the estimate).
fn assert_matches(what: &str, exact: &Exact, reference: [f64; 5], tol: f64) {
    for (statistic, want) in Target::FIVE.into_iter().zip(reference) {
        let (name, got) = (statistic.key(), exact.moments()[statistic]);
        assert_rel(&format!("{what} {name}"), got, want, tol);
        let (actual, estimate) = (rel_error(got, want), exact.error_estimate()[statistic]);
        assert!(
            actual <= 3.0 * estimate,
            "{what} {name}: actual error {actual:e} > 3 x estimate {estimate:e}"
        );
    }
}

/// The Gibbs law at r = 1: mpmath's moments, and the mean incoming speed of the
/// Gaussian velocity, `sqrt(pi T / 2)` with `T = f_e^2 / (2 b_e)`.
fn gibbs_rows() -> Vec<(Params, [f64; 5])> {
    read_table(GIBBS)
        .into_iter()
        .map(|row| {
            let temperature = row[3] * row[3] / (2.0 * row[1]);
            let speed = (core::f64::consts::PI * temperature / 2.0).sqrt();
            let p = params(row[0], row[1], row[2], row[3], 1.0, 1.0);
            (p, [row[5], row[6], row[7], row[8], speed])
        })
        .collect()
}

/// The Gibbs law's `E[x^2]`: `int x^2 exp(-beta U) / int exp(-beta U)` on `x >= 0`, by
/// the core's quadrature (independent of the solver).
fn gibbs_mean_square(p: &Params) -> f64 {
    use vibro_core::special::{integrate, Tolerance, GK21};
    let beta = 2.0 * p.b_eff() / (p.f_eff() * p.f_eff());
    let end = p.amplitude_sq(800.0 / beta).sqrt();
    let integral = |f: &dyn Fn(f64) -> f64| {
        let tol = Tolerance::relative(1e-13);
        (integrate(&GK21, |x| Ok(f(x)), 0.0, end, tol, "test").unwrap()).value
    };
    let weight = |x: f64| (-beta * p.potential(x)).exp();
    integral(&|x| x * x * weight(x)) / integral(&weight)
}

/// `E[x^2]`, computed beside the required outputs (not required itself): within 3
/// times its estimate of the Gibbs law's, and within 1e-5.
#[test]
fn elastic_impacts_give_the_gibbs_mean_square_displacement() {
    for (p, _) in gibbs_rows() {
        let exact = solve(&p, 1e-4, ALL);
        let s = Statistic::MeanSquareDisplacement;
        let (got, estimate) = (exact.moments()[s], exact.error_estimate()[s]);
        let want = gibbs_mean_square(&p);
        let error = rel_error(got, want);
        assert!(
            error <= 1e-5 && error <= 3.0 * estimate,
            "{p:?}: E[x^2] {got} vs {want}: error {error:e}, estimate {estimate:e}"
        );
    }
}

/// The claim (README, docs/theory.md): at r = 1 the solver gives the Gibbs law to 3e-9
/// on any grid, every output of every checked model: here at the default tolerance and
/// on the coarse grids of 1e-2.
#[test]
fn elastic_impacts_give_the_gibbs_law_to_3e_minus_9_on_any_grid() {
    let rows = gibbs_rows();
    assert_eq!(rows.len(), 5);
    for (p, reference) in &rows {
        for tol in [1e-2, 1e-4] {
            assert_matches(
                &format!("{p:?} at {tol:e}"),
                &solve(p, tol, ALL),
                *reference,
                3e-9,
            );
        }
    }
}

/// Each reference carries its own estimated error (about 1.5e-4 relative); the two
/// solvers must agree within the sum of both estimates, on the rows `take` keeps.
fn check_linear_references(take: impl Fn(f64, f64) -> bool) {
    let rows = read_table(LINEAR_FPK);
    assert_eq!(rows.len(), 6);
    for row in rows.into_iter().filter(|row| take(row[0], row[1])) {
        let (r, b, g, g_err) = (row[0], row[1], row[2], row[3]);
        let exact = solve(&params(1.0, b, 0.0, 1.0, r, 1.0), 1e-4, ENERGY);
        let ours = exact.moments()[Statistic::MeanEnergy];
        let allowed = g_err + exact.error_estimate()[Statistic::MeanEnergy] * g;
        assert!(
            (ours - g).abs() <= allowed,
            "r = {r}, b = {b}: {ours} against {g} +- {g_err}"
        );
    }
}

#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn the_linear_oscillator_matches_the_independent_finite_volume_references() {
    check_linear_references(|_, _| true);
}

/// All but the row at r = 0.33, b = 0.005 (light damping at small r: eight levels, most
/// of the full test's time).
#[test]
fn the_linear_oscillator_matches_the_references_away_from_light_damping_at_small_r() {
    check_linear_references(|r, b| !(r < 0.4 && b < 0.01));
}

/// `x -> s x` (f -> s f, c -> c / s^2) and `t -> t / w` (a -> w^2 a, b -> w b,
/// c -> w^2 c, f -> w^(3/2) f) map solutions onto solutions: the reduced problem is the
/// same, so the outputs follow the units to rounding.
#[test]
fn the_exact_scalings_hold_to_rounding() {
    let base = solve(&params(1.0, 0.5, 1.0, 1.0, 0.7, 1.0), 1e-4, ALL).moments();
    let s: f64 = 2.0;
    let space = solve(&params(1.0, 0.5, 1.0 / (s * s), s, 0.7, 1.0), 1e-4, ALL).moments();
    let w: f64 = 3.0;
    let time = solve(
        &params(w * w, w * 0.5, w * w, w.powf(1.5), 0.7, 1.0),
        1e-4,
        ALL,
    )
    .moments();
    let checks = [
        (
            "x: E[H]",
            space[Statistic::MeanEnergy],
            s * s * base[Statistic::MeanEnergy],
        ),
        (
            "x: E[x]",
            space[Statistic::MeanDisplacement],
            s * base[Statistic::MeanDisplacement],
        ),
        (
            "x: E[v^2]",
            space[Statistic::VelocityVariance],
            s * s * base[Statistic::VelocityVariance],
        ),
        (
            "x: rate",
            space[Statistic::ImpactRate],
            base[Statistic::ImpactRate],
        ),
        (
            "x: speed",
            space[Statistic::MeanImpactSpeed],
            s * base[Statistic::MeanImpactSpeed],
        ),
        (
            "t: E[H]",
            time[Statistic::MeanEnergy],
            w * w * base[Statistic::MeanEnergy],
        ),
        (
            "t: E[x]",
            time[Statistic::MeanDisplacement],
            base[Statistic::MeanDisplacement],
        ),
        (
            "t: E[v^2]",
            time[Statistic::VelocityVariance],
            w * w * base[Statistic::VelocityVariance],
        ),
        (
            "t: rate",
            time[Statistic::ImpactRate],
            w * base[Statistic::ImpactRate],
        ),
        (
            "t: speed",
            time[Statistic::MeanImpactSpeed],
            w * base[Statistic::MeanImpactSpeed],
        ),
    ];
    for (what, got, want) in checks {
        assert_rel(what, got, want, 1e-9);
    }
}

/// `int f` over `[lo, hi]` by GK15 on `panels` equal panels (the densities are
/// interpolated between cells: piecewise smooth, so no adaptive error estimate).
fn integral(f: impl Fn(f64) -> f64, lo: f64, hi: f64, panels: usize) -> f64 {
    let width = (hi - lo) / panels as f64;
    (0..panels)
        .map(|k| {
            let a = lo + k as f64 * width;
            GK15.panel(&mut |x| Ok(f(x)), a, a + width).unwrap().value
        })
        .sum()
}

/// The densities at r = 0.9 and 0.5 integrate to 1 (p_X1, p_X2 to 1e-4, p(H) to 1e-3),
/// their first and second moments are the solver's, and the joint density is finite and
/// non-negative on a 41 x 41 grid; the integrals of p(H) on `energy_panels` panels (its
/// points cost a quadrature along the orbit each, the others a few interpolations).
fn check_densities(energy_panels: usize) {
    for r in [0.9, 0.5] {
        let p = params(1.0, 1.0, 1.0, 1.0, r, 0.01);
        let exact = solve(&p, 1e-4, BULK);
        let m = exact.moments();
        let x_max = 12.0 * m[Statistic::MeanDisplacement];
        let v_max = 8.0 * m[Statistic::VelocityVariance].sqrt();
        let h_max = 25.0 * m[Statistic::MeanEnergy];
        let what = format!("r = {r}");
        let n = 2000;
        assert_rel(
            &format!("{what} int p_X1"),
            integral(|x| exact.pdf_displacement(x), 0.0, x_max, n),
            1.0,
            1e-4,
        );
        assert_rel(
            &format!("{what} int p_X2"),
            integral(|v| exact.pdf_velocity(v), -v_max, v_max, n),
            1.0,
            1e-4,
        );
        assert_rel(
            &format!("{what} int p(H)"),
            integral(|h| exact.pdf_energy(h), 0.0, h_max, energy_panels),
            1.0,
            1e-3,
        );
        let first = integral(|x| x * exact.pdf_displacement(x), 0.0, x_max, n);
        assert_rel(
            &format!("{what} E[x] from p_X1"),
            first,
            m[Statistic::MeanDisplacement],
            1e-4,
        );
        let second = integral(|v| v * v * exact.pdf_velocity(v), -v_max, v_max, n);
        assert_rel(
            &format!("{what} E[v^2] from p_X2"),
            second,
            m[Statistic::VelocityVariance],
            1e-4,
        );
        for i in 0..=40 {
            for j in 0..=40 {
                let (x, v) = (
                    x_max * f64::from(i) / 40.0,
                    v_max * (f64::from(j) / 20.0 - 1.0),
                );
                let density = exact.pdf_joint(x, v);
                assert!(
                    density >= 0.0 && density.is_finite(),
                    "{what}: p({x}, {v}) = {density}"
                );
            }
        }
    }
}

#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn densities_are_normalised_nonnegative_and_consistent_with_the_moments() {
    check_densities(2000);
}

/// The same with p(H) on 100 panels (its integral then within 3.1e-4 of 1 at r = 0.5).
#[test]
fn densities_are_normalised_with_a_coarse_energy_quadrature() {
    check_densities(100);
}

#[test]
fn the_velocity_density_is_symmetric_only_for_elastic_impacts() {
    let asymmetry = |r: f64| {
        let exact = solve(&params(1.0, 1.0, 1.0, 1.0, r, 0.01), 1e-4, BULK);
        let v = 0.5 * exact.moments()[Statistic::VelocityVariance].sqrt();
        (exact.pdf_velocity(v) - exact.pdf_velocity(-v)) / exact.pdf_velocity(-v)
    };
    assert!(asymmetry(1.0).abs() < 1e-8, "r = 1: {}", asymmetry(1.0));
    // Outgoing speeds are reduced by r: more slow positive velocities near the stop.
    let a = asymmetry(0.5);
    assert!(a > 0.01, "r = 0.5: p(v) / p(-v) - 1 = {a}");
}

#[test]
fn refinement_converges_at_second_order() {
    // The defaults to 1e-6: the differences of E[H] between successive levels
    // (sqrt(2) apart in cells per axis) shrink by 1/2 per level at second order.
    let exact = solve(&params(1.0, 1.0, 1.0, 1.0, 0.9, 0.01), 1e-6, ENERGY);
    let energies: Vec<f64> = exact
        .levels()
        .iter()
        .map(|l| l.moments[Statistic::MeanEnergy])
        .collect();
    let d: Vec<f64> = energies.windows(2).map(|w| w[1] - w[0]).collect();
    let ratios: Vec<f64> = d.windows(2).map(|w| w[1] / w[0]).collect();
    let last = &ratios[ratios.len() - 2..];
    for &rho in last {
        assert!((0.35..0.6).contains(&rho), "ratios {ratios:?}");
    }
}

/// The exact bulk moments of the hard cases (b = 0: impacts alone remove energy; stiff,
/// c_e = 100; r = 0.3 and 0.2, whose impact counts are dominated by slow impacts,
/// docs/theory.md) against a seeded Monte Carlo of the splitting scheme (100 paths of
/// 500 after 50 of burn-in, the step of the bench's agreement table), within 4 of its
/// standard errors (0.6-1 %); the bench's full-size table holds them to 2.2 with 400
/// paths of 1000 (vibro-reports, slow tier).
#[test]
fn hard_cases_converge_to_what_the_monte_carlo_measures() {
    use vibro::engine::{self, EnsembleSpec};
    for (p, tol, dt) in [
        (params(1.0, 0.0, 1.0, 1.0, 0.5, 1.0), 1e-4, 0.005),
        (params(1.0, 0.1, 100.0, 1.0, 0.5, 1.0), 1e-4, 0.002),
        (params(1.0, 0.3, 1.0, 1.0, 0.3, 1.0), 1e-4, 0.005),
        (params(1.0, 0.3, 1.0, 1.0, 0.2, 1.0), 3e-3, 0.005),
    ] {
        let exact = solve(&p, tol, BULK);
        let spec = EnsembleSpec::builder(p)
            .dt(dt)
            .paths(100)
            .time(500.0)
            .burn(50.0)
            .seed(11);
        let run = engine::run(&spec.build().unwrap(), 2).unwrap();
        for &statistic in BULK {
            let mc = run.estimate(statistic).unwrap();
            let z = (mc.value - exact.moments()[statistic]) / mc.stderr.unwrap();
            eprintln!(
                "r = {}, b = {}: {} z = {z:+.2}",
                p.r(),
                p.b_eff(),
                statistic.key()
            );
            assert!(
                z.abs() < 4.0,
                "{p:?}: {} off by {z} se ({mc:?})",
                statistic.key()
            );
        }
    }
}

#[test]
fn tiny_or_huge_noise_only_rescales() {
    // Linear: the reduced problem does not depend on f, so E[H] is proportional to f^2.
    let unit = solve(&params(1.0, 0.2, 0.0, 1.0, 0.6, 1.0), 1e-4, ALL).moments();
    for f in [1e-4, 1e3] {
        let m = solve(&params(1.0, 0.2, 0.0, f, 0.6, 1.0), 1e-4, ALL).moments();
        assert_rel(
            &format!("f = {f}: E[H]"),
            m[Statistic::MeanEnergy],
            f * f * unit[Statistic::MeanEnergy],
            1e-9,
        );
        assert_rel(
            &format!("f = {f}: rate"),
            m[Statistic::ImpactRate],
            unit[Statistic::ImpactRate],
            1e-9,
        );
    }
}

/// A spring so stiff (c_e = 1e4) that the displacement domain is a fortieth of the
/// linear one: the pinned cell must stay inside the bulk (pinned at the far edge, where
/// the Gibbs weight is exp(-22), the LU gave no finite density for c_e >= 1e4). The
/// bulk moments against a seeded splitting Monte Carlo (400 paths of 1000 time units,
/// dt = 0.001, omega dt <= 0.02 over the bulk; standard errors 0.04-0.12 %), each
/// within 3.5 standard errors.
#[test]
fn a_very_stiff_spring_solves_and_agrees_with_the_monte_carlo() {
    use vibro::engine;
    let p = params(1.0, 0.1, 1e4, 1.0, 0.5, 1.0);
    let exact = solve(&p, 1e-4, BULK).moments();
    let spec = vibro_suite::ensemble(p, 400)
        .dt(0.001)
        .burn(50.0)
        .seed(11)
        .build()
        .unwrap();
    let run = engine::run(&spec, 2).unwrap();
    for (name, mc, value) in [
        ("E[H]", run.mean_energy(), exact[Statistic::MeanEnergy]),
        (
            "E[x]",
            run.mean_displacement(),
            exact[Statistic::MeanDisplacement],
        ),
        (
            "E[v^2]",
            run.velocity_variance(),
            exact[Statistic::VelocityVariance],
        ),
    ] {
        let se = mc.stderr.unwrap();
        let z = (mc.value - value) / se;
        assert!(
            z.abs() < 3.5,
            "{name}: exact {value}, Monte Carlo {} +- {se} (z = {z:.2})",
            mc.value
        );
        assert!(se < 2e-3 * value, "{name}: the run resolves 0.2 %");
    }
}

#[test]
fn a_budget_too_small_is_reported_not_hidden() {
    let target = Target {
        tol: 1e-4,
        required: Target::FIVE.to_vec(),
        max_cells: 20_000,
        impact_speeds: Vec::new(),
        impact_totals: false,
    };
    let err = Exact::solve(&params(1.0, 0.3, 1.0, 1.0, 0.2, 1.0), &target).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("did not reach its tolerance 1e-4") && text.contains("cells"),
        "{text}"
    );
}

/// Above its tables' last restitution (r > 0.9) the corrected theory's cubic correction
/// tapers to zero at r = 1, where averaging is exact (the Gibbs law). Against the exact
/// law at the validity map's strongest cubic term (`eps = 0.3`: `c_e f_e^2 = 0.09`),
/// where holding the r = 0.9 correction was 0.056 % (r = 0.95) and 0.087 % (r = 0.99)
/// low, the taper leaves -1.1e-4 and -4e-5 (the paper's: +1.8e-3 and +1.2e-4).
#[test]
fn the_corrected_theory_tapers_to_the_gibbs_law_above_its_tables() {
    for r in [0.95, 0.99] {
        let p = params(1.0, 1.0, 1.0, 1.0, r, 0.3);
        let exact = solve(&p, 1e-5, BULK).moments()[Statistic::MeanEnergy];
        let corrected = vibro_core::Averaged::new(p, vibro_core::LossModel::Calibrated)
            .unwrap()
            .mean_energy()
            .unwrap();
        assert_rel(
            &format!("corrected E[H] at r = {r}"),
            corrected,
            exact,
            2e-4,
        );
    }
}
