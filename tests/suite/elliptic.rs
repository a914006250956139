//! K and E from one AGM against mpmath (tests/reference/elliptic.txt, dps 50).

use vibro_core::special::{
    complete_elliptic, complete_elliptic_steps, integrate, Tolerance, GK15, GK21,
};
use vibro_core::Error;
use vibro_core::Param;
use vibro_suite::{read_table, ulp_distance};

const TABLE: &str = include_str!("../reference/elliptic.txt");

#[test]
fn k_within_3_ulp_and_e_within_1_ulp_of_mpmath() {
    let rows = read_table(TABLE);
    assert!(rows.len() > 150, "reference table is complete");
    let mut worst = [0u64; 4];
    for row in rows {
        let (m, m1, k_ref, e_ref) = (row[0], row[1], row[2], row[3]);
        let got = complete_elliptic(m, m1).unwrap();
        let (dk, de) = (ulp_distance(got.k, k_ref), ulp_distance(got.e, e_ref));
        // The claim (README, docs/performance.md): K within 3 ulp and E within 1 ulp on
        // the whole table, m up to 1 - 1e-15.
        assert!(dk <= 3, "K({m}) = {} vs {k_ref}: {dk} ulp", got.k);
        assert!(de <= 1, "E({m}) = {} vs {e_ref}: {de} ulp", got.e);
        let slot = if m <= 0.9 { 0 } else { 2 };
        worst[slot] = worst[slot].max(dk);
        worst[slot + 1] = worst[slot + 1].max(de);
    }
    println!(
        "worst ulp: K, E on [0, 0.9]: {:?}; beyond: {:?}",
        &worst[..2],
        &worst[2..]
    );
}

#[test]
fn each_agm_step_buys_what_quadratic_convergence_promises() {
    // The AGM's error squares with each step: on [0, 0.9] K is off by over 1e-3 after
    // one step, by about 1e-6 after two, within 1e-12 of mpmath after three and within
    // a few ulp from four on. m = 0 is exact.
    let rows = read_table(TABLE);
    let mut worst_k = [0.0f64; 7];
    for row in rows.iter().filter(|r| r[0] <= 0.9) {
        let (m, m1, k_ref, e_ref) = (row[0], row[1], row[2], row[3]);
        let mut last = f64::INFINITY;
        for (steps, worst) in worst_k.iter_mut().enumerate().skip(1) {
            let got = complete_elliptic_steps(m, m1, steps).unwrap();
            let err = ((got.k - k_ref) / k_ref).abs();
            // Never worse with one more step (to within round-off).
            assert!(
                err <= last.max(4e-16),
                "K({m}) step {steps}: {err:e} after {last:e}"
            );
            last = err;
            *worst = worst.max(err);
            if steps == 6 {
                assert!(ulp_distance(got.k, k_ref) <= 8, "K({m}) after 6 steps");
                assert!(ulp_distance(got.e, e_ref) <= 8, "E({m}) after 6 steps");
            }
        }
    }
    let [_, one, two, three, four, ..] = worst_k;
    assert!(one > 1e-3 && (1e-7..1e-5).contains(&two), "{worst_k:?}");
    assert!(three < 1e-12 && four < 1e-15, "{worst_k:?}");
    assert_eq!(
        complete_elliptic_steps(0.0, 1.0, 1).unwrap().k,
        core::f64::consts::FRAC_PI_2
    );
    for bad in [0, 17] {
        assert_eq!(
            complete_elliptic_steps(0.3, 0.7, bad),
            Err(Error::OutOfRange {
                param: Param::Steps,
                allowed: "[1, 16]"
            })
        );
    }
    assert_eq!(
        complete_elliptic_steps(f64::NAN, 1.0, 4),
        Err(Error::NonFinite {
            param: Param::EllipticM
        })
    );
}

#[test]
fn elliptic_rejects_bad_arguments() {
    assert_eq!(
        complete_elliptic(f64::NAN, 1.0),
        Err(Error::NonFinite {
            param: Param::EllipticM
        })
    );
    assert!(matches!(
        complete_elliptic(-0.1, 1.1),
        Err(Error::OutOfRange {
            param: Param::EllipticM,
            ..
        })
    ));
    assert!(matches!(
        complete_elliptic(1.0, 0.0),
        Err(Error::OutOfRange {
            param: Param::EllipticM,
            ..
        })
    ));
    assert!(matches!(
        complete_elliptic(0.5, 0.6),
        Err(Error::OutOfRange {
            param: Param::EllipticM1,
            ..
        })
    ));
}

#[test]
fn gauss_kronrod_integrates_polynomials_exactly_and_reports_error() {
    // GK15 is exact to degree 22, GK21 to degree 31: one panel gives x^k to round-off.
    // The error estimate compares with the embedded Gauss rule (exact to degree 13, 19):
    // it must bound the true error, and be tiny where the Gauss rule is exact too.
    for (rule, kronrod_degree, gauss_degree) in [(&GK15, 22, 13), (&GK21, 31, 19)] {
        for degree in [gauss_degree, kronrod_degree] {
            let mut f = |x: f64| Ok(x.powi(degree));
            let est = rule.panel(&mut f, 0.0, 2.0).unwrap();
            let exact = 2f64.powi(degree + 1) / f64::from(degree + 1);
            let err = (est.value - exact).abs();
            assert!(err < 4e-15 * exact, "degree {degree}: error {err:e}");
            assert!(est.abs_error >= err, "estimate bounds the error");
            if degree == gauss_degree {
                assert!(
                    est.abs_error < 1e-13 * exact,
                    "degree {degree}: {:e}",
                    est.abs_error
                );
            }
        }
    }
    // An integrand with an endpoint singularity: adaptive refinement, honest estimate.
    let est = integrate(
        &GK21,
        |x: f64| Ok(1.0 / x.sqrt()),
        0.0,
        1.0,
        Tolerance::relative(1e-12),
        "x^-1/2",
    )
    .unwrap();
    assert!((est.value - 2.0).abs() < 1e-11 && est.abs_error < 2e-12);
    // Non-convergence is an error, not a number.
    let bad = integrate(
        &GK15,
        |x: f64| Ok((1.0 / x).sin() / x),
        1e-300,
        1.0,
        Tolerance::relative(1e-14),
        "wild",
    );
    assert_eq!(bad, Err(Error::QuadratureNotConverged { what: "wild" }));
}
