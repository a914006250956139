//! The loss factor `kappa` in the averaged impact loss `S(H) = kappa H` (eq. 20).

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
}

impl LossModel {
    /// Every model, in the order the CLI lists them.
    pub const ALL: [LossModel; 4] = [
        LossModel::Paper,
        LossModel::Ivanov,
        LossModel::EnergyJump,
        LossModel::Sawtooth,
    ];

    /// The factor `kappa(r)`, written in products of `1 - r` so that `r -> 1` keeps
    /// its digits.
    pub fn factor(self, r: f64) -> f64 {
        let loss = 1.0 - r;
        match self {
            LossModel::Paper => loss,
            LossModel::Ivanov => 2.0 * loss / (1.0 + r),
            LossModel::EnergyJump => 0.5 * loss * (1.0 + r),
            LossModel::Sawtooth => loss * (1.0 + r) / (1.0 + r * r),
        }
    }

    /// The name used on the command line and in output.
    pub fn name(self) -> &'static str {
        match self {
            LossModel::Paper => "paper",
            LossModel::Ivanov => "ivanov",
            LossModel::EnergyJump => "energy",
            LossModel::Sawtooth => "sawtooth",
        }
    }

    /// The model with this [`name`](Self::name), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|model| model.name() == name)
    }
}
