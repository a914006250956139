//! The paper's averaged theory (eqs. 18-34), with the misprints of eqs. 29, 33 and 34
//! fixed as in docs/theory.md, section 2.
//!
//! After the Zhuravlev transformation `x = |y|` the energy `H` is a slow diffusion
//! with averaged drift and diffusion (eqs. 18-19)
//!
//! ```text
//! m(H)      = ( -S(H) - b R(H) + f^2 T4(H)/2 ) / T4(H),   sigma2(H) = f^2 R(H) / T4(H)
//! ```
//!
//! whose stationary density is `p(H) = exp(-lambda(H)) / Z` (eqs. 27, 29) with
//!
//! ```text
//! lambda(H) = 2 b H / f^2 + (2 / f^2) int_0^H S(u)/R(u) du - ln( T4(H) / T4(0) ).
//! ```
//!
//! Everything is evaluated in log space relative to the point at hand, so densities
//! far in the tails underflow to 0 and never become NaN.

mod cubic_table;
mod kernel;
mod linear_table;
mod loss;
#[cfg(feature = "probes")]
pub mod probes;

pub use loss::LossModel;

use kernel::{kernel_m, LossKernel};

use crate::error::{finite, Error};
use crate::model::Params;
use crate::param::Param;
use crate::special::elliptic::{agm, quarter_area_integral, Agm};
use crate::special::quadrature::{integrate, integrate_split, Estimate, Tolerance, GK15, GK21};
use crate::statistic::{Statistic, Statistics};
use core::f64::consts::{FRAC_PI_2, PI, SQRT_2};

/// How far `lambda` must rise above its value at the start of an integral before the
/// rest is negligible: `exp(-50) ~ 2e-22` of the integrand's scale.
const LAMBDA_DROP: f64 = 50.0;
/// Relative tolerance of the inner integral `int S/R` (it enters `lambda` absolutely;
/// the panel error floor is `50 eps ~ 1.1e-14`).
const TOL_LOSS: f64 = 2e-14;
/// Relative tolerance of the normalisation and the moments.
const TOL_MOMENT: f64 = 1e-13;
/// Relative tolerance of the marginal densities.
const TOL_MARGINAL: f64 = Averaged::MARGINAL_TOLERANCE;
/// A relative tolerance a caller asks of the analytic path's quadratures: between the
/// panels' round-off floor and a tenth.
fn check_tolerance(rel_tol: f64) -> Result<Tolerance, Error> {
    finite(Param::RelTol, rel_tol)?;
    if !(1e-15..=0.1).contains(&rel_tol) {
        return Err(Error::OutOfRange {
            param: Param::RelTol,
            allowed: "[1e-15, 0.1]",
        });
    }
    Ok(Tolerance::relative(rel_tol))
}

/// `ln` of the smallest positive binary64: below it a density is 0.
const LN_UNDERFLOW: f64 = -745.2;

/// The shape of one orbit `H = const` of the conservative system: algebraic in `H`,
/// no elliptic integral needed.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// `A^2`, squared amplitude (eq. 23).
    amp_sq: f64,
    /// `a + c A^2`, the squared frequency scale of eq. 22.
    stiffness: f64,
    /// Parameter `m = k^2 = c A^2 / (2a + 2c A^2)` of eq. 25 (`m <= 1/2`).
    m: f64,
    /// `m1 = 1 - m`, formed without subtraction.
    m1: f64,
    /// `w = 1 - 2m = a / (a + c A^2)`.
    w: f64,
}

impl Shape {
    fn new(params: &Params, h: f64) -> Self {
        let a = params.a();
        let c = params.c_eff();
        let amp_sq = params.amplitude_sq(h);
        // Forms that stay finite (or 0.5, 0) when H is so large that A^2 overflows.
        let ca2 = if c == 0.0 { 0.0 } else { c * amp_sq };
        let stiffness = a + ca2;
        let w = a / stiffness;
        Shape {
            amp_sq,
            stiffness,
            m: if stiffness.is_finite() {
                0.5 * (ca2 / stiffness)
            } else {
                0.5
            },
            m1: 0.5 * (1.0 + w),
            w,
        }
    }
}

/// One orbit with its AGM: everything the averaged coefficients need.
#[derive(Debug, Clone, Copy)]
struct Orbit {
    shape: Shape,
    run: Agm,
}

impl Orbit {
    fn new(params: &Params, h: f64) -> Self {
        let shape = Shape::new(params, h);
        Orbit {
            shape,
            run: agm(shape.m, shape.m1),
        }
    }

    /// Quarter period `T4 = K(k) / sqrt(a + c A^2)` (eq. 22).
    fn quarter_period(&self) -> f64 {
        self.run.k / libm::sqrt(self.shape.stiffness)
    }

    /// `R(H) = int_0^A sqrt(2H - 2U) dy = A^2 sqrt(a + c A^2) J(m)` (eq. 21), with
    /// `J(m) = int_0^{pi/2} sin^2 t sqrt(1 - m sin^2 t) dt` in cancellation-free form.
    fn quarter_area(&self) -> f64 {
        let shape = &self.shape;
        shape.amp_sq
            * libm::sqrt(shape.stiffness)
            * quarter_area_integral(&self.run, shape.m, shape.w)
    }

    /// The orbit's time average of `y^2`: with `y = A cos t` the square root of
    /// `2H - 2U = A^2 sin^2 t (a + c A^2 - (c A^2 / 2) sin^2 t)` cancels and
    /// `(1/T4) int_0^A y^2 dy / sqrt(2H - 2U) = A^2 int cos^2 t / sqrt(1 - m sin^2 t) dt / K
    /// = A^2 (E - m1 K) / (m K) = A^2 (1/2 - T)`, where the AGM's tail
    /// `T = sum_{n >= 1} 2^(n-1) c_n^2 / m` gives `E = K (1 - m (1/2 + T))` without
    /// cancellation (`A^2 / 2` for the linear spring).
    fn mean_square(&self) -> f64 {
        self.shape.amp_sq * (0.5 - self.run.tail_over_m)
    }
}

/// The kernel after `y = w^{-5/2}`, `w = 1 - 2m`: `g(m) dm = (2/5) k(w) dy` with
/// `k(w) = (1 + w) / (4 J((1 - w)/2))`, bounded as `w -> 0`.
fn kernel_y(y: f64) -> f64 {
    let w = libm::pow(y, -0.4);
    let m = 0.5 * (1.0 - w);
    let m1 = 0.5 * (1.0 + w);
    let j = quarter_area_integral(&agm(m, m1), m, w);
    (1.0 + w) / (4.0 * j)
}

/// The averaged theory's stationary statistics, by name: `None` where the theory has
/// none (the mean impact speed).
pub type Moments = Statistics<Option<f64>>;

/// The averaged stationary response for one parameter set and loss model.
///
/// Construction computes the normalisation `Z` once; every density and moment after
/// that is evaluated on demand, at the points asked for and nowhere else.
#[derive(Debug, Clone, Copy)]
pub struct Averaged {
    params: Params,
    loss: LossModel,
    /// `kappa` in `S(H) = kappa H`.
    kappa: f64,
    /// `2 / f_e^2`.
    two_over_f2: f64,
    /// `T4(0) = pi / (2 sqrt a)`.
    quarter_period_zero: f64,
    /// The tabulated loss kernel `G(m)`.
    kernel: LossKernel,
    /// `ln Z`, `Z = int_0^inf exp(-lambda(H)) dH`.
    ln_norm: f64,
}

impl Averaged {
    /// The relative tolerance of [`Averaged::pdf_displacement`] and
    /// [`Averaged::pdf_velocity`] (what `pdf_displacement_to` reproduces).
    pub const MARGINAL_TOLERANCE: f64 = 1e-11;

    /// Builds the averaged model and its normalisation.
    ///
    /// # Errors
    /// [`Error::NotNormalisable`] when there is no dissipation at all (`b_e = 0` and a
    /// zero loss factor, e.g. `r = 1`); [`Error::QuadratureNotConverged`] should a
    /// quadrature fail (not seen on any valid input; the hard-case tests probe it).
    pub fn new(params: Params, loss: LossModel) -> Result<Self, Error> {
        Self::supports(&params)?;
        let f = params.f_eff();
        let kappa = loss.factor(&params);
        let two_over_f2 = 2.0 / (f * f);
        // d lambda / dH >= rate everywhere (see decay_rate_from).
        let rate = two_over_f2 * (params.b_eff() + kappa * 2.0 * libm::sqrt(params.a()) / PI);
        if rate.is_nan() || rate <= 0.0 {
            return Err(Error::NotNormalisable {
                reason: "with b*eps = 0 and no impact loss (r = 1) the energy is not confined",
            });
        }
        // Tabulate G as far as any density above binary64's underflow can reach:
        // lambda >= rate H, and -ln Z <= ln lambda'(0) + 1 is far below 200.
        let h_need = (1000.0 + 200.0) / rate;
        let mut model = Averaged {
            params,
            loss,
            kappa,
            two_over_f2,
            quarter_period_zero: FRAC_PI_2 / libm::sqrt(params.a()),
            kernel: LossKernel::new(Shape::new(&params, h_need).w)?,
            ln_norm: 0.0,
        };
        let span = model.energy_span(0.0, 0.0);
        let z = integrate(
            &GK21,
            |h| Ok(libm::exp(-model.lambda(h)?)),
            0.0,
            span,
            Tolerance::relative(TOL_MOMENT),
            "the normalisation of p(H)",
        )?;
        model.ln_norm = libm::log(z.value);
        Ok(model)
    }

    /// Whether the averaged theory treats the scene of `params`: the paper's, one stop
    /// at the minimum `x = 0` of a single well (`a > 0`), where the Zhuravlev
    /// transformation `x = |y|` (eq. 5) turns the impacts into a smooth oscillator.
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming the stop (or `a`) for any other scene, whose
    /// answer is the exact law.
    pub fn supports(params: &Params) -> Result<(), Error> {
        if params.a() <= 0.0 {
            return Err(Error::Unsupported {
                param: Param::A,
                reason: "the averaged theories need a single well (a > 0); the exact law (theory exact) treats this scene",
            });
        }
        if !params.is_paper_scene() {
            return Err(Error::Unsupported {
                param: Param::Stop,
                reason: "the averaged theories need one stop at the spring's equilibrium (x = 0); the exact law (theory exact) treats this scene",
            });
        }
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The loss model.
    pub fn loss_model(&self) -> LossModel {
        self.loss
    }

    /// The loss factor `kappa` of `S(H) = kappa H`.
    pub fn loss_factor(&self) -> f64 {
        self.kappa
    }

    /// `ln Z`, the logarithm of the normalisation of `exp(-lambda)`.
    pub fn ln_normalisation(&self) -> f64 {
        self.ln_norm
    }

    fn check_energy(h: f64) -> Result<f64, Error> {
        finite(Param::Energy, h)?;
        if h < 0.0 {
            return Err(Error::OutOfRange {
                param: Param::Energy,
                allowed: "[0, inf)",
            });
        }
        Ok(h)
    }

    /// Squared amplitude `A^2(H)` (eq. 23).
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] unless `H` is finite and `>= 0`.
    pub fn amplitude(&self, h: f64) -> Result<f64, Error> {
        Ok(libm::sqrt(self.params.amplitude_sq(Self::check_energy(h)?)))
    }

    /// Quarter period `T4(H)` (eq. 22).
    ///
    /// # Errors
    /// As [`Averaged::amplitude`].
    pub fn quarter_period(&self, h: f64) -> Result<f64, Error> {
        Ok(Orbit::new(&self.params, Self::check_energy(h)?).quarter_period())
    }

    /// `R(H)` of eq. 21 in closed form (`K` and `E` from one AGM).
    ///
    /// # Errors
    /// As [`Averaged::amplitude`].
    pub fn quarter_area(&self, h: f64) -> Result<f64, Error> {
        Ok(Orbit::new(&self.params, Self::check_energy(h)?).quarter_area())
    }

    /// `T4(H)` and `R(H)` by Gauss-Kronrod quadrature after `y = A sin(theta)`, which
    /// removes the endpoint square roots: the cross-check of the closed forms.
    ///
    /// # Errors
    /// As [`Averaged::amplitude`], and [`Error::QuadratureNotConverged`].
    pub fn orbit_by_quadrature(&self, h: f64) -> Result<(Estimate, Estimate), Error> {
        self.orbit_by_quadrature_to(h, 2e-14, &mut 0)
    }

    /// [`Averaged::orbit_by_quadrature`] to the relative tolerance `rel_tol`, counting
    /// its evaluations (see `probes`).
    pub(crate) fn orbit_by_quadrature_to(
        &self,
        h: f64,
        rel_tol: f64,
        evaluations: &mut u64,
    ) -> Result<(Estimate, Estimate), Error> {
        let h = Self::check_energy(h)?;
        let tol = check_tolerance(rel_tol)?;
        let a = self.params.a();
        let amp_sq = self.params.amplitude_sq(h);
        let half_c_a2 = 0.5 * self.params.c_eff() * amp_sq;
        let root = |theta: f64| {
            let s = libm::sin(theta);
            libm::sqrt(a + half_c_a2 * (1.0 + s * s))
        };
        let t4 = integrate(
            &GK15,
            |t| {
                *evaluations += 1;
                Ok(1.0 / root(t))
            },
            0.0,
            FRAC_PI_2,
            tol,
            "T4",
        )?;
        let area = integrate(
            &GK15,
            |t| {
                *evaluations += 1;
                let c = libm::cos(t);
                Ok(amp_sq * c * c * root(t))
            },
            0.0,
            FRAC_PI_2,
            tol,
            "R",
        )?;
        Ok((t4, area))
    }

    /// `S(H) = kappa H` (eq. 20, or the chosen loss model).
    pub fn impact_loss(&self, h: f64) -> f64 {
        self.kappa * h
    }

    /// `I(H) = int_0^H u / R(u) du`, the integral in `lambda` (eq. 29) without `kappa`.
    ///
    /// In the variable `m` of eq. 25, `u = a^2 m (1-m) / (c (1-2m)^2)`,
    /// `du = a^2 dm / (c (1-2m)^3)` and `u / R(u) = sqrt(a) (1-m) / (2 sqrt(1-2m) J(m))`,
    /// so `I = (a^{5/2} / (2c)) G(m(H))` with the universal `G` of [`kernel`], read
    /// from its Chebyshev table (quadrature beyond the table).
    fn loss_integral(&self, h: f64, orbit: &Shape) -> Result<f64, Error> {
        let a = self.params.a();
        let c = self.params.c_eff();
        if c == 0.0 || orbit.m == 0.0 {
            return Ok(2.0 * libm::sqrt(a) * h / PI);
        }
        let a52 = a * a * libm::sqrt(a);
        if orbit.m <= 0.25 {
            // m(H) / (2c) = A^2 / (4 (a + c A^2)), formed without dividing by c.
            return Ok(
                a52 * orbit.amp_sq / (4.0 * orbit.stiffness) * self.kernel.mean_near(orbit.m)
            );
        }
        match self.kernel.far(orbit.w) {
            Some(g) => Ok(a52 / (2.0 * c) * g),
            None => self.loss_integral_by_quadrature(h, orbit),
        }
    }

    /// [`Self::loss_integral`] by adaptive quadrature instead of the table: the
    /// reference for the table, and the fallback beyond it.
    fn loss_integral_by_quadrature(&self, h: f64, orbit: &Shape) -> Result<f64, Error> {
        self.loss_integral_to(h, orbit, Tolerance::relative(TOL_LOSS), &mut 0)
    }

    /// [`Self::loss_integral_by_quadrature`] to the tolerance `tol`, counting the
    /// integrand's evaluations.
    fn loss_integral_to(
        &self,
        h: f64,
        orbit: &Shape,
        tol: Tolerance,
        evaluations: &mut u64,
    ) -> Result<f64, Error> {
        let a = self.params.a();
        let c = self.params.c_eff();
        if c == 0.0 || orbit.m == 0.0 {
            return Ok(2.0 * libm::sqrt(a) * h / PI);
        }
        let a52 = a * a * libm::sqrt(a);
        if orbit.m <= 0.25 {
            let m_h = orbit.m;
            let integrand = |t: f64| {
                *evaluations += 1;
                Ok(kernel_m(m_h * t))
            };
            let est = integrate(&GK21, integrand, 0.0, 1.0, tol, "int S/R")?;
            Ok(a52 * orbit.amp_sq / (4.0 * orbit.stiffness) * est.value)
        } else {
            let w = orbit.w;
            let y_h = 1.0 / (w * w * libm::sqrt(w));
            if !y_h.is_finite() {
                // G ~ w^{-5/2} itself overflows: so does lambda, and p(H) is exactly 0.
                return Ok(f64::INFINITY);
            }
            let y_quarter = 4.0 * SQRT_2;
            let integrand = |y: f64| {
                *evaluations += 1;
                Ok(kernel_y(y))
            };
            let est = integrate(&GK21, integrand, y_quarter, y_h, tol, "int S/R")?;
            Ok(a52 / (2.0 * c) * (self.kernel.quarter() + 0.4 * est.value))
        }
    }

    /// `lambda(H)` with the inner integral by adaptive quadrature rather than the
    /// tabulated kernel: the cross-check of [`Averaged::lambda_at`].
    ///
    /// # Errors
    /// As [`Averaged::lambda_at`].
    pub fn lambda_by_quadrature(&self, h: f64) -> Result<f64, Error> {
        self.lambda_by_quadrature_to(h, TOL_LOSS, &mut 0)
    }

    /// [`Averaged::lambda_by_quadrature`] with the inner integral to `rel_tol`,
    /// counting its evaluations (see `probes`).
    pub(crate) fn lambda_by_quadrature_to(
        &self,
        h: f64,
        rel_tol: f64,
        evaluations: &mut u64,
    ) -> Result<f64, Error> {
        let h = Self::check_energy(h)?;
        let tol = check_tolerance(rel_tol)?;
        let orbit = Orbit::new(&self.params, h);
        let integral = self.loss_integral_to(h, &orbit.shape, tol, evaluations)?;
        let log_period = libm::log(orbit.quarter_period() / self.quarter_period_zero);
        Ok(self.two_over_f2 * (self.params.b_eff() * h + self.kappa * integral) - log_period)
    }

    /// The part of `lambda(H)` without the period term:
    /// `(2 / f^2) (b H + kappa I(H))`, so that `p(H) / T4(H) = exp(-exponent) / (Z T4(0))`.
    /// The joint and marginal densities need only this, and no elliptic integral.
    fn exponent(&self, h: f64, shape: &Shape) -> Result<f64, Error> {
        let integral = self.loss_integral(h, shape)?;
        Ok(self.two_over_f2 * (self.params.b_eff() * h + self.kappa * integral))
    }

    /// `lambda(H)` of eq. 29 (with `21/f^2` read as `2/f^2`); `H >= 0` is the caller's.
    fn lambda_on(&self, h: f64, orbit: &Orbit) -> Result<f64, Error> {
        let log_period = libm::log(orbit.quarter_period() / self.quarter_period_zero);
        Ok(self.exponent(h, &orbit.shape)? - log_period)
    }

    fn lambda(&self, h: f64) -> Result<f64, Error> {
        self.lambda_on(h, &Orbit::new(&self.params, h))
    }

    /// A lower bound on `d lambda / dH` over `[h, inf)`: `(2/f^2)(b + kappa h / R(h))`.
    /// It holds because `u / R(u)` increases with `u` and `-ln T4` does not decrease.
    fn decay_rate_from(&self, h: f64, area: f64) -> f64 {
        let ratio = if h == 0.0 || area == 0.0 {
            2.0 * libm::sqrt(self.params.a()) / PI
        } else {
            h / area
        };
        self.two_over_f2 * (self.params.b_eff() + self.kappa * ratio)
    }

    /// An energy span beyond `h` after which `exp(-lambda)` has fallen by at least
    /// `exp(-LAMBDA_DROP)`.
    fn energy_span(&self, h: f64, area: f64) -> f64 {
        LAMBDA_DROP / self.decay_rate_from(h, area)
    }

    /// `lambda(H)` (eq. 29), `p(H) = exp(-lambda(H)) / Z`.
    ///
    /// # Errors
    /// As [`Averaged::amplitude`], and [`Error::QuadratureNotConverged`].
    pub fn lambda_at(&self, h: f64) -> Result<f64, Error> {
        self.lambda(Self::check_energy(h)?)
    }

    /// `ln p(H)`: finite wherever binary64 can hold it; `-inf` only for energies so
    /// large that `lambda(H)` itself exceeds `f64::MAX` (never NaN).
    ///
    /// # Errors
    /// As [`Averaged::lambda_at`].
    pub fn ln_pdf_energy(&self, h: f64) -> Result<f64, Error> {
        Ok(-self.ln_norm - self.lambda_at(h)?)
    }

    /// The stationary energy density `p(H)` (eqs. 27-29).
    ///
    /// # Errors
    /// As [`Averaged::lambda_at`].
    pub fn pdf_energy(&self, h: f64) -> Result<f64, Error> {
        Ok(libm::exp(self.ln_pdf_energy(h)?))
    }

    /// The joint density `pbar(x1, x2) = p(H) / (2 T4(H))` on `x1 >= 0` (eqs. 30-32).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for non-finite arguments, [`Error::OutOfRange`] for `x1 < 0`
    /// (the stop is at `x = 0`).
    pub fn pdf_joint(&self, x1: f64, x2: f64) -> Result<f64, Error> {
        check_displacement(x1)?;
        finite(Param::Velocity, x2)?;
        let h = self.params.energy(x1, x2);
        if !h.is_finite() {
            return Ok(0.0);
        }
        let exponent = self.exponent(h, &Shape::new(&self.params, h))?;
        Ok(libm::exp(-self.ln_norm - exponent) / (2.0 * self.quarter_period_zero))
    }

    /// The displacement density `p_X1(x1) = int pbar(x1, s) ds` (eq. 33).
    ///
    /// With `H = U(x1) + q^2` this is `sqrt(2) int_0^inf p(H) / T4(H) dq`, free of the
    /// endpoint square root of the `H` form.
    ///
    /// # Errors
    /// As [`Averaged::pdf_joint`].
    pub fn pdf_displacement(&self, x1: f64) -> Result<f64, Error> {
        check_displacement(x1)?;
        self.marginal(
            Marginal::Displacement,
            self.params.potential(x1),
            TOL_MARGINAL,
            &mut 0,
        )
    }

    /// [`Averaged::pdf_displacement`] with its integral to `rel_tol`, counting its
    /// evaluations (see `probes`).
    #[cfg_attr(not(feature = "probes"), allow(dead_code))]
    pub(crate) fn pdf_displacement_to(
        &self,
        x1: f64,
        rel_tol: f64,
        evaluations: &mut u64,
    ) -> Result<f64, Error> {
        check_displacement(x1)?;
        let rel_tol = check_tolerance(rel_tol)?.rel;
        self.marginal(
            Marginal::Displacement,
            self.params.potential(x1),
            rel_tol,
            evaluations,
        )
    }

    /// The velocity density `p_X2(x2) = int_0^inf pbar(s, x2) ds` (eq. 34).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a non-finite `x2`.
    pub fn pdf_velocity(&self, x2: f64) -> Result<f64, Error> {
        finite(Param::Velocity, x2)?;
        self.marginal(Marginal::Velocity, 0.5 * x2 * x2, TOL_MARGINAL, &mut 0)
    }

    /// A marginal as `weight * int_0^end p(H(s)) / T4(H(s)) ds` along the line
    /// `H(s) = h0 + rise(s)` of the other variable. `p / T4` is `exp(-exponent)` up to
    /// constants, and the integrand is scaled by its value at `h0` so that far tails
    /// keep their digits and then underflow cleanly to 0.
    fn marginal(
        &self,
        kind: Marginal,
        h0: f64,
        rel_tol: f64,
        evaluations: &mut u64,
    ) -> Result<f64, Error> {
        if !h0.is_finite() {
            return Ok(0.0);
        }
        let orbit0 = Orbit::new(&self.params, h0);
        let exponent0 = self.exponent(h0, &orbit0.shape)?;
        let ln_scale = -self.ln_norm - exponent0;
        if ln_scale < LN_UNDERFLOW - LAMBDA_DROP {
            return Ok(0.0);
        }
        let span = self.energy_span(h0, orbit0.quarter_area());
        let (weight, end) = match kind {
            // rise = q^2
            Marginal::Displacement => (SQRT_2, libm::sqrt(span)),
            // rise = U(s); pbar = p / (2 T4)
            Marginal::Velocity => (0.5, libm::sqrt(self.params.amplitude_sq(span))),
        };
        // The integrand falls roughly like exp(-LAMBDA_DROP (s / end)^2): start from
        // panels that resolve that shape instead of bisecting towards it.
        let split = [0.0, 0.25 * end, 0.5 * end, end];
        let est = integrate_split(
            &GK21,
            |s| {
                *evaluations += 1;
                let rise = match kind {
                    Marginal::Displacement => s * s,
                    Marginal::Velocity => self.params.potential(s),
                };
                let h = h0 + rise;
                let exponent = self.exponent(h, &Shape::new(&self.params, h))?;
                Ok(libm::exp(exponent0 - exponent))
            },
            &split,
            Tolerance::relative(rel_tol),
            "a marginal density",
        )?;
        if est.value <= 0.0 {
            return Ok(0.0);
        }
        Ok(libm::exp(
            ln_scale + libm::log(weight * est.value / self.quarter_period_zero),
        ))
    }

    /// `E_H[g(H)]` for an orbit functional `g`.
    fn expectation<G>(&self, g: G, what: &'static str) -> Result<f64, Error>
    where
        G: Fn(f64, &Orbit) -> f64,
    {
        self.expectation_above(0.0, g, what)
    }

    /// `E_H[g(H) 1{H > h_min}]`, integrating from `h_min` (so that the cut is an end
    /// of the range, not a step inside it).
    fn expectation_above<G>(&self, h_min: f64, g: G, what: &'static str) -> Result<f64, Error>
    where
        G: Fn(f64, &Orbit) -> f64,
    {
        let span = self.energy_span(0.0, 0.0);
        if h_min >= span {
            return Ok(0.0);
        }
        let est = integrate(
            &GK21,
            |h| {
                let orbit = Orbit::new(&self.params, h);
                let ln_p = -self.ln_norm - self.lambda_on(h, &orbit)?;
                Ok(libm::exp(ln_p) * g(h, &orbit))
            },
            h_min,
            span,
            Tolerance::relative(TOL_MOMENT),
            what,
        )?;
        Ok(est.value)
    }

    /// Impacts per unit time faster than `speed`: the orbits of energy `H` reach the
    /// stop at speed `sqrt(2 H)` once per period, so this is the impact rate of
    /// [`Averaged::moments`] restricted to `H > speed^2 / 2`. Like it, the averaged
    /// crossing rate of the conservative orbit: it has no slow impacts at all
    /// (docs/theory.md, section 7).
    ///
    /// # Errors
    /// [`Error::NonFinite`] / [`Error::OutOfRange`] for a speed that is not finite and
    /// non-negative; [`Error::QuadratureNotConverged`] should the quadrature fail.
    pub fn impact_rate_above(&self, speed: f64) -> Result<f64, Error> {
        if !speed.is_finite() {
            return Err(Error::NonFinite {
                param: Param::ImpactSpeeds,
            });
        }
        if speed < 0.0 {
            return Err(Error::OutOfRange {
                param: Param::ImpactSpeeds,
                allowed: "[0, inf)",
            });
        }
        self.expectation_above(
            0.5 * speed * speed,
            |_, orbit| 0.5 / orbit.quarter_period(),
            "the impact rate above a speed",
        )
    }

    /// `E[H]` alone (one quadrature).
    ///
    /// # Errors
    /// [`Error::QuadratureNotConverged`] should the quadrature fail.
    pub fn mean_energy(&self) -> Result<f64, Error> {
        self.expectation(|h, _| h, "the mean energy")
    }

    /// Every statistic of the theory ([`Averaged::statistic`]).
    ///
    /// # Errors
    /// [`Error::QuadratureNotConverged`] should a quadrature fail.
    pub fn moments(&self) -> Result<Moments, Error> {
        let mut moments = Statistics::from_fn(|_| None);
        for statistic in Statistic::ALL {
            moments[statistic] = self.statistic(statistic)?;
        }
        Ok(moments)
    }

    /// The stationary `statistic` of the theory: an expectation over `H` of its orbit
    /// average, each exact: `E[x1 | H] = (1/T4) int_0^A y dy / sqrt(2H - 2U)
    /// = sqrt(2H) atan(t) / (a t T4)` with `t = 2 sqrt(c H) / a`, `E[x1^2 | H]` as
    /// `A^2 (1/2 - T)` (`T` from the AGM of `K` and `E`), `E[x2^2 | H] = R / T4`, and the impact rate `1 / (2 T4)`
    /// (two crossings of `y = 0` per period `4 T4`). `None` for the mean impact speed,
    /// which the theory does not give.
    ///
    /// # Errors
    /// [`Error::QuadratureNotConverged`] should a quadrature fail.
    pub fn statistic(&self, statistic: Statistic) -> Result<Option<f64>, Error> {
        let a = self.params.a();
        let c = self.params.c_eff();
        Ok(Some(match statistic {
            Statistic::MeanEnergy => self.mean_energy()?,
            Statistic::MeanDisplacement => self.expectation(
                |h, orbit| {
                    let t = 2.0 * libm::sqrt(c * h) / a;
                    let atan_ratio = if t < 1e-8 {
                        1.0 - t * t / 3.0
                    } else {
                        libm::atan(t) / t
                    };
                    libm::sqrt(2.0 * h) * atan_ratio / (a * orbit.quarter_period())
                },
                "the mean displacement",
            )?,
            Statistic::MeanSquareDisplacement => self.expectation(
                |_, orbit| orbit.mean_square(),
                "the mean square displacement",
            )?,
            Statistic::VelocityVariance => self.expectation(
                |_, orbit| orbit.quarter_area() / orbit.quarter_period(),
                "the velocity variance",
            )?,
            Statistic::ImpactRate => self.impact_rate_above(0.0)?,
            Statistic::MeanImpactSpeed => return Ok(None),
        }))
    }
}

/// Which marginal [`Averaged::marginal`] integrates.
#[derive(Debug, Clone, Copy)]
enum Marginal {
    Displacement,
    Velocity,
}

fn check_displacement(x1: f64) -> Result<f64, Error> {
    finite(Param::Displacement, x1)?;
    if x1 < 0.0 {
        return Err(Error::OutOfRange {
            param: Param::Displacement,
            allowed: "[0, inf) (the stop is at x = 0)",
        });
    }
    Ok(x1)
}
