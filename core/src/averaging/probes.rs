//! The averaged theory's quadratures at a chosen tolerance, counting their integrand
//! evaluations: for studies of error against cost (`vibro bench`, the tests of those
//! tolerances). Only with the `probes` feature: no user of the theory needs them.

use super::Averaged;
use crate::error::Error;
use crate::special::quadrature::Estimate;

/// [`Averaged::orbit_by_quadrature`] to the relative tolerance `rel_tol`, adding the
/// integrand evaluations it took to `evaluations`.
///
/// # Errors
/// As [`Averaged::orbit_by_quadrature`]; [`Error::OutOfRange`] for a tolerance outside
/// `[1e-15, 0.1]`.
pub fn orbit_by_quadrature_to(
    model: &Averaged,
    h: f64,
    rel_tol: f64,
    evaluations: &mut u64,
) -> Result<(Estimate, Estimate), Error> {
    model.orbit_by_quadrature_to(h, rel_tol, evaluations)
}

/// [`Averaged::lambda_by_quadrature`] with the inner integral to the relative tolerance
/// `rel_tol`, adding its integrand evaluations to `evaluations` (none where the integral
/// has a closed form).
///
/// # Errors
/// As [`Averaged::lambda_at`]; [`Error::OutOfRange`] for a tolerance outside
/// `[1e-15, 0.1]`.
pub fn lambda_by_quadrature_to(
    model: &Averaged,
    h: f64,
    rel_tol: f64,
    evaluations: &mut u64,
) -> Result<f64, Error> {
    model.lambda_by_quadrature_to(h, rel_tol, evaluations)
}

/// [`Averaged::pdf_displacement`] with its integral to the relative tolerance `rel_tol`,
/// adding the integrand evaluations to `evaluations`.
///
/// # Errors
/// As [`Averaged::pdf_displacement`]; [`Error::OutOfRange`] for a tolerance outside
/// `[1e-15, 0.1]`.
pub fn pdf_displacement_to(
    model: &Averaged,
    x1: f64,
    rel_tol: f64,
    evaluations: &mut u64,
) -> Result<f64, Error> {
    model.pdf_displacement_to(x1, rel_tol, evaluations)
}
