//! Standard normal variates by the ziggurat method (Marsaglia and Tsang 2000, with
//! Doornik's 2005 use of independent bits for the layer and the abscissa), 256 layers.
//!
//! The fast path (about 99 % of draws) is one 64-bit word, a table look-up and one
//! compare; the wedges and the tail are sampled exactly, so the variates are exact
//! normals up to the 53-bit resolution of the uniforms.

use rand_core::Rng;

#[cfg(test)]
use super::ziggurat_tables::CHORD_SLACK;
use super::ziggurat_tables::{CHORD_BAND, CHORD_SLOPE, F, RATIO, X};

/// Layers of the ziggurat.
pub(super) const LAYERS: usize = 256;
/// Right edge of the base layer for 256 layers, where the tail begins (`X[1]`).
const R: f64 = 3.654_152_885_361_009;

/// The ziggurat: its tables are generated offline (`sim/ziggurat_tables.rs`, by
/// `examples/gen_ziggurat_tables.rs` from `R = 3.654152885361009` and
/// `V = 4.92867323399e-3` through the layer recursion) and live in read-only memory,
/// shared by every path; the handle is empty.
#[derive(Debug, Clone, Copy, Default)]
pub struct Ziggurat;

/// `u = n 2^-52` for the signed top 53 bits `n = (bits as i64) >> 11` of `bits`, in
/// `[-1, 1)`, and `|u|`; independent of the low 8 bits (the layer).
///
/// `|n| <= 2^52`, so `1 + |n| 2^-52` is exact in binary64 and is built by adding `|n|`
/// to the bits of 1.0 (`|n| = 2^52` carries into the exponent and gives 2.0); the sign
/// is then set by its bit. Every step is exact, so `u` equals the converted integer.
#[inline(always)]
fn signed_unit(bits: u64) -> (f64, f64) {
    const ONE: u64 = 0x3FF0_0000_0000_0000;
    let sign = bits >> 63;
    let low = (bits >> 11) & ((1 << 52) - 1);
    // Two's complement: n = low for sign 0, low - 2^52 for sign 1, so |n| = 2^52 - low.
    let negative = sign.wrapping_neg();
    let abs_n = ((low ^ negative).wrapping_sub(negative)).wrapping_add(negative & (1 << 52));
    let magnitude = f64::from_bits(ONE.wrapping_add(abs_n)) - 1.0;
    (
        f64::from_bits(magnitude.to_bits() | (sign << 63)),
        magnitude,
    )
}

/// A uniform in `[0, 1)` from the top 53 bits of `bits`.
#[inline]
fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

impl Ziggurat {
    /// The ziggurat (its tables are static).
    pub const fn new() -> Self {
        Ziggurat
    }

    /// The layer edges `x[0..=256]` and the inner ratios `x[i+1] / x[i]` that
    /// [`Ziggurat::fast_path`] looks up: for explicit-SIMD builds of the fast path,
    /// which must give the same variates.
    #[doc(hidden)]
    pub fn tables(&self) -> (&'static [f64; LAYERS + 1], &'static [f64; LAYERS]) {
        (&X, &RATIO)
    }

    /// One standard normal variate.
    #[inline]
    pub fn sample<G: Rng + ?Sized>(&self, rng: &mut G) -> f64 {
        let bits = rng.next_u64();
        match self.fast_path(bits) {
            (z, true) => z,
            _ => self.slow_path(bits, rng),
        }
    }

    /// The fast path on one word: the candidate `u x[layer]` and whether it lies in
    /// its layer's rectangle (then it is the variate). Written with integer and bit
    /// operations only, so that lanes of it vectorise (AVX2 has no 64-bit integer to
    /// float conversion): `u` is exactly `((bits as i64) >> 11) as f64 * 2^-52`, as a
    /// test checks.
    #[inline(always)]
    pub fn fast_path(&self, bits: u64) -> (f64, bool) {
        let layer = (bits & 0xff) as usize;
        let (u, magnitude) = signed_unit(bits);
        (u * X[layer], magnitude < RATIO[layer])
    }

    /// The rest of [`Ziggurat::sample`] after `bits` missed its rectangle: the tail or
    /// the wedge, then fresh draws from `rng` until one is accepted.
    #[cold]
    pub fn slow_path<G: Rng + ?Sized>(&self, mut bits: u64, rng: &mut G) -> f64 {
        loop {
            let layer = (bits & 0xff) as usize;
            let (u, magnitude) = signed_unit(bits);
            if magnitude < RATIO[layer] {
                return u * X[layer];
            }
            if layer == 0 {
                loop {
                    let (b1, b2) = (rng.next_u64(), rng.next_u64());
                    if let Some(e) = tail_excess(b1, b2) {
                        return if u < 0.0 { -(R + e) } else { R + e };
                    }
                }
            }
            let z = u * X[layer];
            if self.wedge_accepts(layer, z, rng.next_u64()) {
                return z;
            }
            bits = rng.next_u64();
        }
    }

    /// Whether the point at abscissa `z` and a uniform height in layer `layer`'s
    /// wedge lies under the density: `y < exp(-z^2/2)`. Decided by the layer's chord
    /// for points outside its band (most: the band is about 0.1 % of a middle
    /// layer's height), then by [`exp_close`] for all but the points within `1e-9`
    /// of the curve, and by `libm::exp` for those; so the decision is the same as
    /// with `libm::exp` alone (see [`EXP_CLOSE_MARGIN`], [`CHORD_SLACK`]) at a
    /// fraction of its cost.
    #[cold]
    fn wedge_accepts(&self, layer: usize, z: f64, bits: u64) -> bool {
        let f_top = F[layer + 1];
        let f_bottom = F[layer];
        let y = f_bottom + unit(bits) * (f_top - f_bottom);
        // Most points lie well away from the curve: the chord decides them.
        let chord = f_top + (libm::fabs(z) - X[layer + 1]) * CHORD_SLOPE[layer];
        let band = CHORD_BAND[layer];
        if y < chord - band {
            return true;
        }
        if y > chord + band {
            return false;
        }
        let t = -0.5 * z * z;
        let close = exp_close(t);
        if y < close * (1.0 - EXP_CLOSE_MARGIN) {
            return true;
        }
        if y > close * (1.0 + EXP_CLOSE_MARGIN) {
            return false;
        }
        y < libm::exp(t)
    }
}

/// Relative band around [`exp_close`] inside which `libm::exp` decides the wedge
/// test. `exp_close` is within `1e-12` of `exp` on the wedges' range (a test checks
/// it on a dense grid) and `libm::exp` within one ulp, so outside the band both
/// place `y` on the same side of the curve.
const EXP_CLOSE_MARGIN: f64 = 1e-9;

/// `exp(t)` for `t` in `(-R^2/2, 0]` (where the wedges lie: `|z| < x[1] = R`) to
/// within `1e-12` relative: `t = k ln 2 + r` with `|r| <= ln(2)/2` and `k` in
/// `[-10, 0]`, `e^r` by its Taylor polynomial of degree 10 (truncation under `3e-13`,
/// rounding a few ulp) in Estrin's form, whose short dependency chain matters more
/// here than its operation count, times `2^k` built from its bits.
#[inline]
fn exp_close(t: f64) -> f64 {
    // 1/n! for n = 0 ..= 10.
    const C: [f64; 11] = {
        let mut c = [1.0; 11];
        let mut n = 1;
        while n < 11 {
            c[n] = c[n - 1] / n as f64;
            n += 1;
        }
        c
    };
    // Adding and subtracting it rounds to the nearest integer for |x| < 2^51.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let k = (t * core::f64::consts::LOG2_E + ROUND) - ROUND;
    let r = t - k * core::f64::consts::LN_2;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let low = (C[0] + C[1] * r) + (C[2] + C[3] * r) * r2;
    let middle = (C[4] + C[5] * r) + (C[6] + C[7] * r) * r2;
    let high = (C[8] + C[9] * r) + C[10] * r2;
    let p = (low + middle * r4) + high * r8;
    p * f64::from_bits(((1023 + k as i64) as u64) << 52)
}

/// One attempt at the excess over `R` of a tail variate, from two uniforms.
#[cold]
fn tail_excess(b1: u64, b2: u64) -> Option<f64> {
    let e = -libm::log(1.0 - unit(b1)) / R;
    let y = -libm::log(1.0 - unit(b2));
    (2.0 * y > e * e).then_some(e)
}

#[cfg(test)]
mod tests {
    use super::{exp_close, signed_unit, Ziggurat, EXP_CLOSE_MARGIN, R};
    use super::{CHORD_BAND, CHORD_SLACK, CHORD_SLOPE, F, X};

    #[test]
    fn exp_close_is_within_its_bound_on_the_wedges() {
        // A dense grid of (-R^2/2, 0] and both ends; the bound the wedge test relies
        // on is 1e-12, a thousandth of its margin.
        const { assert!(EXP_CLOSE_MARGIN >= 1000.0 * 1e-12) };
        let worst = (0..=2_000_000)
            .map(|i| -0.5 * R * R * f64::from(i) / 2e6)
            .chain([0.0, -0.0, -1e-300, (-0.5 * R * R).next_up()])
            .map(|t| (exp_close(t) / libm::exp(t) - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-12, "worst relative error {worst:e}");
        assert!(worst > 0.0, "the check compares two different computations");
    }

    #[test]
    fn wedge_decisions_are_those_of_libm_exp() {
        // Points on, next to, and spread around the curve in every layer.
        let zig = Ziggurat::new();
        let mut state = 0x0123_4567_89AB_CDEFu64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut close_calls = 0;
        for _ in 0..400_000 {
            let layer = 1 + (next() % 255) as usize;
            let z = (next() >> 11) as f64 / (1u64 << 53) as f64 * X[layer];
            let bits = next();
            let y = F[layer] + super::unit(bits) * (F[layer + 1] - F[layer]);
            let exact = libm::exp(-0.5 * z * z);
            assert_eq!(
                zig.wedge_accepts(layer, z, bits),
                y < exact,
                "layer {layer} z {z}"
            );
            // The same layer and z with heights at the curve itself.
            for target in [exact, exact.next_up(), exact.next_down()] {
                let span = F[layer + 1] - F[layer];
                let u = ((target - F[layer]) / span).clamp(0.0, 1.0);
                let bits = ((u * (1u64 << 53) as f64) as u64).min((1 << 53) - 1) << 11;
                let y = F[layer] + super::unit(bits) * span;
                close_calls += usize::from((y / exact - 1.0).abs() < EXP_CLOSE_MARGIN);
                assert_eq!(zig.wedge_accepts(layer, z, bits), y < exact);
            }
        }
        assert!(close_calls > 0, "the libm fallback was exercised");
    }

    #[test]
    fn chord_bands_hold_the_density_and_leave_it_few_points() {
        let (mut inside_band, mut points) = (0usize, 0usize);
        for layer in 1..256 {
            let (inner, outer) = (X[layer + 1], X[layer]);
            let (top, bottom) = (F[layer + 1], F[layer]);
            let band = CHORD_BAND[layer];
            let mut worst = 0.0f64;
            for j in 0..=1000 {
                let z = inner + (outer - inner) * f64::from(j) / 1000.0;
                let chord = top + (z - inner) * CHORD_SLOPE[layer];
                let miss = (libm::exp(-0.5 * z * z) - chord).abs();
                worst = worst.max(miss);
                // The share of the wedge's heights, at this z, that the chord leaves
                // to the exponential: the band's, where it lies inside the wedge.
                let low = (chord - band).max(bottom);
                let high = (chord + band).min(top);
                inside_band += (1e6 * (high - low).max(0.0) / (top - bottom)) as usize;
                points += 1_000_000;
            }
            assert!(
                worst <= band - CHORD_SLACK,
                "layer {layer}: {worst:e} > {band:e}"
            );
            // Not so loose as to be useless: within a factor 8 of the true distance
            // (width^2/8 max|g''| against the sampled worst) in the middle layers.
            if (10..250).contains(&layer) {
                assert!(band - CHORD_SLACK < 8.0 * worst, "layer {layer}");
            }
        }
        // Over layers chosen alike, the exponential is left 0.81 % of wedge points.
        let share = inside_band as f64 / points as f64;
        assert!(share > 0.006 && share < 0.011, "share {share}");
    }

    #[test]
    fn signed_unit_is_the_converted_integer_exactly() {
        let reference = |bits: u64| ((bits as i64) >> 11) as f64 * (1.0 / (1u64 << 52) as f64);
        let mut x = 0x1234_5678_9ABC_DEF0u64;
        let edges = [
            0,
            1,
            0x7FF,
            0x800,
            1 << 63,
            u64::MAX,
            (1 << 63) | 0x7FF,
            (1 << 63) - 1,
            (1 << 63) + (1 << 11),
        ];
        for bits in edges.into_iter().chain((0..1_000_000).map(|_| {
            // xorshift64: a spread of words, both signs.
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        })) {
            let (u, magnitude) = signed_unit(bits);
            assert_eq!(u.to_bits(), reference(bits).to_bits(), "bits {bits:#x}");
            assert_eq!(
                magnitude.to_bits(),
                reference(bits).abs().to_bits(),
                "bits {bits:#x}"
            );
        }
    }
}
