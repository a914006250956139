//! The loss factor `kappa` in the averaged impact loss `S(H) = kappa H` (eq. 20).

use crate::model::Params;
use core::f64::consts::PI;

/// Which factor multiplies `H` in `S(H)`. All agree to first order in `1 - r`
/// (docs/theory.md, section 4); which is closest to the real system is measured, not assumed.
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
    /// that model's exact mean energy (docs/fidelity.md, section 3):
    ///
    /// ```text
    /// kappa = (1 - r^2) phi1(beta) / (2 [ (1 - r^2) phi2(beta) + r^2 phi1(beta) ]),
    /// beta = 2 b T4(0),  phi1 = (1 - e^-beta) / beta,  phi2 = (e^-beta - 1 + beta) / beta^2,
    /// ```
    ///
    /// the sawtooth factor at `b = 0`.
    Jump,
    /// The factor with which the averaged theory has the exact mean energy of the
    /// *linear* impact oscillator (`c = 0`) with the same `r` and `b_e / sqrt(a)`: the
    /// periodic-jump model corrected for the random return time to the stop, which a
    /// fixed half period misses. The exact linear mean energy comes from the stationary
    /// Fokker-Planck equation on `(x, v)`, solved by the host's exact solver
    /// (`cargo run --release -p vibro --example fpk_tables -- linear`) and tabulated as
    /// `G = 1 + (1 - r)^2 q(r, b_e / sqrt(a))`, the ratio to the jump model's
    /// (docs/fidelity.md, section 3). The nonlinear `p(H)` then uses the same factor.
    LinearExact,
    /// [`LossModel::LinearExact`] with a correction for the cubic stiffness: the factor
    /// moved so that the mean energy changes by `N`, the ratio of the exact mean energy of
    /// the impact oscillator with its cubic term (the same exact solver, `fpk_tables --
    /// cubic`) to the linear-exact theory's. `ln N` is fitted
    /// as `n1 c / (1 + n2 c)` in `c = c_e f_e^2 / a^(5/2)` through the solutions at
    /// `c = 0.01` and `0.1`, held beyond `c = 1`, and tapered linearly to zero from
    /// `r = 0.9` to `r = 1` (docs/fidelity.md, section 3).
    Calibrated,
}

impl LossModel {
    /// The model `--theory corrected` selects: the one the validity map
    /// (`vibro validity`, docs/fidelity.md) shows closest to the exact stationary law of
    /// the impacting system. It accounts for the energy jump `H -> r^2 H` at each impact,
    /// the damping between jumps, and the random return time to the stop, exactly for
    /// the linear oscillator, and corrects the averaging of the cubic stiffness.
    pub const CORRECTED: LossModel = LossModel::Calibrated;

    /// Every model, in the order the CLI lists them.
    pub const ALL: [LossModel; 7] = [
        LossModel::Paper,
        LossModel::Ivanov,
        LossModel::EnergyJump,
        LossModel::Sawtooth,
        LossModel::Jump,
        LossModel::LinearExact,
        LossModel::Calibrated,
    ];

    /// The factor `kappa`, written in products of `1 - r` so that `r -> 1` keeps
    /// its digits. [`LossModel::Jump`] and [`LossModel::LinearExact`] depend on more than
    /// `r` (on `b_e / sqrt(a)`), [`LossModel::Calibrated`] also on `c_e f_e^2 / a^(5/2)`.
    pub fn factor(self, params: &Params) -> f64 {
        let r = params.r();
        let loss = 1.0 - r;
        match self {
            LossModel::Paper => loss,
            LossModel::Ivanov => 2.0 * loss / (1.0 + r),
            LossModel::EnergyJump => 0.5 * loss * (1.0 + r),
            LossModel::Sawtooth => loss * (1.0 + r) / (1.0 + r * r),
            // Damping over the half period pi / sqrt(a) between impacts.
            LossModel::Jump => jump_factor(r, params.b_eff() * PI / libm::sqrt(params.a())),
            LossModel::LinearExact => linear_exact_factor(params),
            LossModel::Calibrated => calibrated_factor(params),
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
            LossModel::LinearExact => "linear-exact",
            LossModel::Calibrated => "calibrated",
        }
    }

    /// The model with this [`name`](Self::name), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|model| model.name() == name)
    }
}

/// The periodic-jump factor with damping `beta = b_e pi / sqrt(a)` over the half period.
fn jump_factor(r: f64, beta: f64) -> f64 {
    let (phi1, phi2) = phi_functions(beta);
    let loss_sq = (1.0 - r) * (1.0 + r);
    loss_sq * phi1 / (2.0 * (loss_sq * phi2 + r * r * phi1))
}

/// `q(d, damping)` of [`LossModel::LinearExact`] from its table, `d = 1 - r`. Outside
/// the table `q` is held at its edge: for `r > 0.9` (where `(1 - r)^2 q < 0.002` and `q`
/// is flat), for `r < 0.2` (near inelastic collapse, `r < 0.163`, where the linear
/// problem needs the chatter rule) and for `b_e / sqrt(a) > 10` (where damping, not
/// impacts, sets the energy).
fn linear_table_q(d: f64, damping: f64) -> f64 {
    use super::linear_table::{B_NODES, D_NODES, Q};
    interpolate(&D_NODES, &B_NODES, &Q, d, damping)
}

/// The loss factor of [`LossModel::LinearExact`]: the one with which the averaged
/// linear theory has the exact linear mean energy, `G` times the jump model's.
fn linear_exact_factor(params: &Params) -> f64 {
    let r = params.r();
    let damping = scaled_damping(params);
    let beta = params.b_eff() * PI / libm::sqrt(params.a());
    // The linear mean energy is (f^2 / sqrt(a)) / (2 (damping + 2 kappa / pi))
    // (docs/theory.md, section 3.2); the exact one is G times the jump model's.
    let jump_loss = damping + 2.0 * jump_factor(r, beta) / PI;
    let loss = 1.0 - r;
    let ratio = 1.0 + loss * loss * linear_table_q(loss, damping);
    // Never negative: where G > 1 the impacts still remove energy (the table keeps
    // kappa > 0 on its nodes; the clamp guards interpolation only).
    (0.5 * PI * (jump_loss / ratio - damping)).max(0.0)
}

/// `b_e / sqrt(a)`: the damping in the time unit `1 / sqrt(a)` in which the linear
/// problem behind both tables is universal.
fn scaled_damping(params: &Params) -> f64 {
    params.b_eff() / libm::sqrt(params.a())
}

/// Beyond this cubic strength `c_e f_e^2 / a^(5/2)`, ten times the larger of the two
/// it is fitted at (0.01 and 0.1), the correction of [`LossModel::Calibrated`] is held.
const CUBIC_HOLD: f64 = 10.0 * super::cubic_table::FIT_POINTS[1];

/// The loss factor of [`LossModel::Calibrated`]: [`linear_exact_factor`], moved so that
/// the mean energy changes by the fitted ratio `N` of the exact to the linear-exact mean
/// energy, `ln N = n1 c / (1 + n2 c)`. The move uses the linear sensitivity
/// `d ln <H> / d kappa = -(2 / pi) / (b~ + 2 kappa / pi)`.
fn calibrated_factor(params: &Params) -> f64 {
    use super::cubic_table::{B_NODES, D_NODES, N1, N2};
    let kappa = linear_exact_factor(params);
    let a = params.a();
    let cubic = params.c_eff() * params.f_eff() * params.f_eff() / (a * a * libm::sqrt(a));
    // NaN only for inf / inf (a and c_e f_e^2 both beyond binary64): no correction then.
    if cubic.is_nan() || cubic <= 0.0 {
        return kappa;
    }
    let cubic = cubic.min(CUBIC_HOLD);
    let (d, damping) = (1.0 - params.r(), scaled_damping(params));
    // Above the table's last r (d < 0.1) the correction falls linearly to zero at r = 1,
    // where the averaged theory is exact for any cubic stiffness (the Gibbs law); held
    // at its r = 0.9 value it would miss that limit (docs/fidelity.md).
    let taper = (d / D_NODES[0]).min(1.0);
    let n1 = taper * interpolate(&D_NODES, &B_NODES, &N1, d, damping);
    // The fit has n2 >= 0 at its nodes; interpolation must not bring a pole.
    let n2 = interpolate(&D_NODES, &B_NODES, &N2, d, damping).max(0.0);
    let log_ratio = n1 * cubic / (1.0 + n2 * cubic);
    (kappa - log_ratio * (0.5 * PI * damping + kappa)).max(0.0)
}

/// A table over `(d, damping)` nodes interpolated by cubic Lagrange polynomials on four
/// nodes in `d` and in `ln(1 + damping / 0.001)` (which spaces the damping nodes about
/// evenly), held at its edges outside.
fn interpolate<const ND: usize, const NB: usize>(
    d_nodes: &[f64; ND],
    b_nodes: &[f64; NB],
    values: &[[f64; NB]; ND],
    d: f64,
    damping: f64,
) -> f64 {
    let damping_coordinate = |b: f64| libm::log1p(b / 0.001);
    let d = d.clamp(d_nodes[0], d_nodes[ND - 1]);
    let s = damping_coordinate(damping.clamp(b_nodes[0], b_nodes[NB - 1]));
    let (d_first, d_weights) = lagrange4(d_nodes, |x| x, d);
    let (b_first, b_weights) = lagrange4(b_nodes, damping_coordinate, s);
    let mut value = 0.0;
    for (i, wd) in d_weights.iter().enumerate() {
        for (j, wb) in b_weights.iter().enumerate() {
            value += wd * wb * values[d_first + i][b_first + j];
        }
    }
    value
}

/// The first of four consecutive nodes around `at` (nodes mapped through `coordinate`,
/// increasing) and their cubic Lagrange weights.
fn lagrange4<const N: usize>(
    nodes: &[f64; N],
    coordinate: impl Fn(f64) -> f64,
    at: f64,
) -> (usize, [f64; 4]) {
    const { assert!(N >= 4, "four nodes for a cubic") };
    let interval = nodes
        .iter()
        .filter(|&&node| coordinate(node) <= at)
        .count()
        .saturating_sub(1);
    let first = interval.saturating_sub(1).min(N - 4);
    let t: [f64; 4] = core::array::from_fn(|k| coordinate(nodes[first + k]));
    let weights = core::array::from_fn(|k| {
        (0..4)
            .filter(|&m| m != k)
            .map(|m| (at - t[m]) / (t[k] - t[m]))
            .product()
    });
    (first, weights)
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
        // e^-x underflows: phi1 = 1/x, phi2 = (x - 1)/x^2 to binary64 precision, written
        // as (1 - 1/x)/x so that x^2 cannot overflow.
        (1.0 / x, (1.0 - 1.0 / x) / x)
    } else {
        let em1 = libm::expm1(-x);
        (-em1 / x, (em1 + x) / (x * x))
    }
}
