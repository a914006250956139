//! The loss factor `kappa` in the averaged impact loss `S(H) = kappa H` (eq. 20).

use crate::model::Params;
use core::f64::consts::PI;

/// Which factor multiplies `H` in `S(H)`. All agree to first order in `1 - r`
/// (physics notes, section 4); which is closest to the real system is measured, not assumed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LossModel {
    /// The paper's eq. 20: `kappa = 1 - r`.
    Paper,
    /// Ivanov-type transformations: `kappa = 2 (1 - r) / (1 + r)`.
    Ivanov,
    /// The exact energy lost per impact spread over a half period: `kappa = (1 - r^2) / 2`.
    EnergyJump,
    /// Sawtooth time average of the energy between impacts: `kappa = (1 - r^2) / (1 + r^2)`.
    Sawtooth,
    /// The periodic-jump model: the energy jumps `H -> r^2 H` at impacts one half period
    /// `2 T4(0)` apart and relaxes between them under damping and noise,
    /// `dH/dt = f^2/2 - b H`. `kappa` is the factor with which the averaged equation has
    /// that model's exact mean energy (docs/fidelity.md, section 2):
    ///
    /// ```text
    /// kappa = (1 - r^2) phi1(beta) / (2 [ (1 - r^2) phi2(beta) + r^2 phi1(beta) ]),
    /// beta = 2 b T4(0),  phi1 = (1 - e^-beta) / beta,  phi2 = (e^-beta - 1 + beta) / beta^2,
    /// ```
    ///
    /// the sawtooth factor at `b = 0`.
    Jump,
}

impl LossModel {
    /// The model `--theory corrected` selects: the one the validity map
    /// (`vibro validity`, docs/fidelity.md) shows closest to the Monte Carlo of the
    /// impacting system. It accounts for the energy jump `H -> r^2 H` at each impact
    /// instead of spreading the loss over the period, and for the damping between jumps.
    pub const CORRECTED: LossModel = LossModel::Jump;

    /// Every model, in the order the CLI lists them.
    pub const ALL: [LossModel; 5] = [
        LossModel::Paper,
        LossModel::Ivanov,
        LossModel::EnergyJump,
        LossModel::Sawtooth,
        LossModel::Jump,
    ];

    /// The factor `kappa`, written in products of `1 - r` so that `r -> 1` keeps
    /// its digits. Only [`LossModel::Jump`] depends on more than `r` (on `b_e` and `a`).
    pub fn factor(self, params: &Params) -> f64 {
        let r = params.r();
        let loss = 1.0 - r;
        match self {
            LossModel::Paper => loss,
            LossModel::Ivanov => 2.0 * loss / (1.0 + r),
            LossModel::EnergyJump => 0.5 * loss * (1.0 + r),
            LossModel::Sawtooth => loss * (1.0 + r) / (1.0 + r * r),
            LossModel::Jump => {
                // Damping over the half period between impacts.
                let beta = params.b_eff() * PI / libm::sqrt(params.a());
                let (phi1, phi2) = phi_functions(beta);
                let loss_sq = loss * (1.0 + r);
                loss_sq * phi1 / (2.0 * (loss_sq * phi2 + r * r * phi1))
            }
        }
    }

    /// The name used on the command line and in output.
    pub fn name(self) -> &'static str {
        match self {
            LossModel::Paper => "paper",
            LossModel::Ivanov => "ivanov",
            LossModel::EnergyJump => "energy",
            LossModel::Sawtooth => "sawtooth",
            LossModel::Jump => "jump",
        }
    }

    /// The model with this [`name`](Self::name), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|model| model.name() == name)
    }
}

/// `phi1(x) = (1 - e^-x) / x` and `phi2(x) = (e^-x - 1 + x) / x^2` (the functions of
/// exponential integrators), by their Taylor series where the direct forms cancel.
fn phi_functions(x: f64) -> (f64, f64) {
    if x < 0.05 {
        // phi1 = sum (-x)^k / (k+1)!, phi2 = sum (-x)^k / (k+2)!, k <= 10: the first
        // omitted term is below 1e-22. (The direct phi2 loses ~2e-16 / x to cancellation.)
        let (mut phi1, mut phi2) = (0.0, 0.0);
        for k in (0..=10).rev() {
            phi1 = 1.0 - x * phi1 / (k as f64 + 2.0);
            phi2 = 1.0 - x * phi2 / (k as f64 + 3.0);
        }
        (phi1, 0.5 * phi2)
    } else if x > 700.0 {
        // e^-x underflows: phi1 = 1/x, phi2 = (x - 1)/x^2 to binary64 precision.
        (1.0 / x, (x - 1.0) / (x * x))
    } else {
        let em1 = libm::expm1(-x);
        (-em1 / x, (em1 + x) / (x * x))
    }
}
