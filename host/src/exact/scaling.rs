//! The exact scalings that reduce the model to three numbers, and the domain they fix
//! (docs/theory.md, "The exact stationary law").
//!
//! With `tau = w t`, `w = sqrt(a)`, and `x = s X`, the free flight
//! `x'' + a x + b_e x' + c_e x^3 = f_e xi(t)` becomes
//!
//! ```text
//! X'' + beta X' + X + gamma X^3 = sigma xi(tau),
//! beta = b_e / w,   gamma = c_e s^2 / a,   sigma = f_e a^(-3/4) / s,
//! ```
//!
//! and the impact law `X' -> -r X'` is unchanged. `s` is chosen so that the energy
//! scale `sigma^2 / (2 beta + 4 (1 - r) / pi)` is 1: the mean energy of the linear
//! oscillator with the paper's loss factor (eq. 20), an over-estimate of the exact one
//! for `r < 1`, so a domain sized on it is safe. Energies scale by `s^2 a`, times by
//! `1 / w`, velocities by `w s`.

use vibro_core::Params;

/// Energies beyond which the solver's domain ends, in units of the energy scale: the
/// Gibbs weight there is `exp(-22) ~ 3e-10`, below every tolerance the solver accepts.
pub(crate) const ENERGY_SPAN: f64 = 22.0;

/// The reduced model and its units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Scaling {
    /// Displacement unit `s`.
    pub length: f64,
    /// Time rate `w = sqrt(a)`.
    pub rate: f64,
    /// Energy unit `s^2 a`.
    pub energy: f64,
    /// Reduced damping `beta`.
    pub beta: f64,
    /// Reduced cubic stiffness `gamma`.
    pub gamma: f64,
    /// Reduced noise intensity `sigma`.
    pub sigma: f64,
    /// Restitution `r`.
    pub r: f64,
}

impl Scaling {
    /// The reduction of `params`.
    pub fn new(params: &Params) -> Self {
        let a = params.a();
        let rate = a.sqrt();
        let beta = params.b_eff() / rate;
        let loss = 2.0 * beta + 4.0 * (1.0 - params.r()) / core::f64::consts::PI;
        let sigma_unscaled = params.f_eff() * a.powf(-0.75);
        let length = sigma_unscaled / loss.sqrt();
        Scaling {
            length,
            rate,
            energy: length * length * a,
            beta,
            gamma: params.c_eff() * length * length / a,
            sigma: sigma_unscaled / length,
            r: params.r(),
        }
    }

    /// The reduced potential `X^2 / 2 + gamma X^4 / 4`.
    pub fn potential(&self, x: f64) -> f64 {
        let x2 = x * x;
        x2 * (0.5 + 0.25 * self.gamma * x2)
    }

    /// The amplitude of the reduced energy `h`: the root of `potential(A) = h`, in the
    /// form without cancellation for small `gamma h`.
    pub fn amplitude(&self, h: f64) -> f64 {
        (4.0 * h / (1.0 + (1.0 + 4.0 * self.gamma * h).sqrt())).sqrt()
    }

    /// The domain `[0, x_max] x [-v_max, v_max]`: every state of reduced energy up to
    /// [`ENERGY_SPAN`].
    pub fn domain(&self) -> (f64, f64) {
        (self.amplitude(ENERGY_SPAN), (2.0 * ENERGY_SPAN).sqrt())
    }
}
