//! Distances between two stationary laws with no histogram between them: the exact law
//! tabulated once at the nodes of a composite Gauss-Kronrod rule over its domain, each
//! theory evaluated at the same nodes. No Monte Carlo noise and no binning: what is left
//! is the exact solver's own error (its tolerance) and the rule's.

use vibro::exact::Exact;
use vibro_core::special::GK15;
use vibro_core::Averaged;

/// Panels of the composite rule on each marginal's domain. The exact marginals are
/// piecewise smooth (the cell model jumps by O(cell width) at faces), so the rule's error
/// is far below the 1e-3 that the map resolves.
const PANELS_ENERGY: usize = 100;
const PANELS_DISPLACEMENT: usize = 200;
const PANELS_VELOCITY: usize = 400;

/// A reference density at the nodes and weights of a composite G7K15 rule on `[lo, hi]`.
pub struct Tabulated {
    nodes: Vec<f64>,
    weights: Vec<f64>,
    reference: Vec<f64>,
}

impl Tabulated {
    /// `reference` at the Kronrod nodes of `panels` equal panels of `[lo, hi]`.
    pub fn new(lo: f64, hi: f64, panels: usize, reference: impl Fn(f64) -> f64) -> Self {
        let half = 0.5 * (hi - lo) / panels as f64;
        let (mut nodes, mut weights) = (Vec::new(), Vec::new());
        for k in 0..panels {
            let centre = lo + (2 * k + 1) as f64 * half;
            for (&t, &w) in GK15.nodes.iter().zip(GK15.kronrod) {
                nodes.push(centre + half * t);
                weights.push(half * w);
                if t != 0.0 {
                    nodes.push(centre - half * t);
                    weights.push(half * w);
                }
            }
        }
        let reference = nodes.iter().map(|&x| reference(x)).collect();
        Tabulated {
            nodes,
            weights,
            reference,
        }
    }

    /// The L1 distance `int |p - reference|` on the whole line: the integral over the
    /// table's interval plus `p`'s mass outside it, where the reference has none.
    pub fn l1<E>(&self, pdf: impl Fn(f64) -> Result<f64, E>) -> Result<f64, E> {
        let (mut inside, mut distance) = (0.0, 0.0);
        for ((&x, &w), &q) in self.nodes.iter().zip(&self.weights).zip(&self.reference) {
            let p = pdf(x)?;
            inside += w * p;
            distance += w * (p - q).abs();
        }
        Ok(distance + (1.0 - inside).max(0.0))
    }
}

/// The exact law's three marginals, tabulated for judging the theories.
pub struct Reference {
    energy: Tabulated,
    displacement: Tabulated,
    velocity: Tabulated,
    /// `int |p_X2(v) - p_X2(-v)| dv` of the exact law.
    velocity_asymmetry: f64,
}

impl Reference {
    /// Tabulates `exact` on its domain.
    pub fn of(exact: &Exact) -> Self {
        let (x_max, v_max, h_max) = exact.domain();
        let velocity = Tabulated::new(-v_max, v_max, PANELS_VELOCITY, |v| exact.pdf_velocity(v));
        let velocity_asymmetry = velocity
            .l1(|v| Ok::<_, core::convert::Infallible>(exact.pdf_velocity(-v)))
            .unwrap_or_else(|never| match never {});
        Reference {
            energy: Tabulated::new(0.0, h_max, PANELS_ENERGY, |h| exact.pdf_energy(h)),
            displacement: Tabulated::new(0.0, x_max, PANELS_DISPLACEMENT, |x| {
                exact.pdf_displacement(x)
            }),
            velocity,
            velocity_asymmetry,
        }
    }

    /// The L1 distances of `theory`'s `p(H)`, `p_X1` and `p_X2` from the exact ones.
    ///
    /// # Errors
    /// When a density of the theory cannot be evaluated.
    pub fn distances(&self, theory: &Averaged) -> Result<[f64; 3], vibro_core::Error> {
        Ok([
            self.energy.l1(|h| theory.pdf_energy(h))?,
            self.displacement.l1(|x| theory.pdf_displacement(x))?,
            self.velocity.l1(|v| theory.pdf_velocity(v))?,
        ])
    }

    /// The L1 distance between the exact velocity density and its mirror image. Half of
    /// it bounds from below the L1 error of any symmetric velocity density (such as
    /// every averaged theory's): `|p - s| + |s - p(-.)| >= |p - p(-.)|` pointwise and
    /// the two terms integrate alike when `s` is even.
    pub fn velocity_asymmetry(&self) -> f64 {
        self.velocity_asymmetry
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rule integrates a smooth density to rounding, so the L1 distance between a
    /// normal density and a shifted one is the closed form `2 erf(d / (2 sqrt 2))`
    /// where the densities' crossing (the kink of `|p - q|`) falls on a panel edge; a
    /// kink inside a panel costs the rule O(width^2) of the slope's jump (here 5e-7, far
    /// below the 1e-4 the map resolves). The mass of a wider density outside the table
    /// is counted.
    #[test]
    fn l1_of_shifted_normals_is_the_closed_form() {
        let normal = |x: f64, m: f64| {
            (-(x - m) * (x - m) / 2.0).exp() / (2.0 * core::f64::consts::PI).sqrt()
        };
        // Panels of width 0.12 from -12: the crossing at 0.24 is an edge, 0.25 is not.
        let table = Tabulated::new(-12.0, 12.0, 200, |x| normal(x, 0.0));
        let distance = |shift: f64| table.l1(|x| Ok::<_, ()>(normal(x, shift))).unwrap();
        // 2 erf(0.24 / sqrt 2) and 2 erf(0.25 / sqrt 2) (Python's math.erf).
        let (on_edge, inside) = (0.379_339_486_791_183_34, 0.394_825_302_731_694_86);
        assert!(
            (distance(0.48) - on_edge).abs() < 1e-13,
            "{}",
            distance(0.48)
        );
        assert!((distance(0.5) - inside).abs() < 1e-6, "{}", distance(0.5));
        // Against itself the distance is the quadrature's zero.
        let zero = table.l1(|x| Ok::<_, ()>(normal(x, 0.0))).unwrap();
        assert!(zero.abs() < 1e-14, "{zero}");
        // A half-normal reference on x >= 0 against the full normal: 1/2 between them
        // inside, and the normal's other half outside the table.
        let half = Tabulated::new(0.0, 12.0, 100, |x| 2.0 * normal(x, 0.0));
        let l1 = half.l1(|x| Ok::<_, ()>(normal(x, 0.0))).unwrap();
        assert!((l1 - 1.0).abs() < 1e-13, "{l1}");
    }
}
