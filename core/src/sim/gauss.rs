//! Standard normal variates by the ziggurat method (Marsaglia and Tsang 2000, with
//! Doornik's 2005 use of independent bits for the layer and the abscissa), 256 layers.
//!
//! The fast path (about 99 % of draws) is one 64-bit word, a table look-up and one
//! compare; the wedges and the tail are sampled exactly, so the variates are exact
//! normals up to the 53-bit resolution of the uniforms.

use rand_core::RngCore;

const LAYERS: usize = 256;
/// Right edge of the base layer for 256 layers.
const R: f64 = 3.654_152_885_361_009;
/// Area of each layer (and of the base strip with its tail) under `exp(-x^2/2)`.
const V: f64 = 4.928_673_233_99e-3;

/// The ziggurat tables. Built once (`Ziggurat::new`, a few microseconds) and shared
/// by every path; about 4 KiB.
#[derive(Debug, Clone)]
pub struct Ziggurat {
    /// Layer right edges `x[0] = V / f(R) > x[1] = R > ... > x[256] = 0`.
    x: [f64; LAYERS + 1],
    /// `x[i+1] / x[i]`: below it a draw is inside the rectangle and accepted at once.
    ratio: [f64; LAYERS],
}

#[inline]
fn density(x: f64) -> f64 {
    libm::exp(-0.5 * x * x)
}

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

impl Default for Ziggurat {
    fn default() -> Self {
        Self::new()
    }
}

impl Ziggurat {
    /// Builds the tables from `R` and `V` by the layer recursion.
    pub fn new() -> Self {
        let mut x = [0.0; LAYERS + 1];
        x[0] = V / density(R);
        x[1] = R;
        for i in 2..LAYERS {
            x[i] = libm::sqrt(-2.0 * libm::log(V / x[i - 1] + density(x[i - 1])));
        }
        x[LAYERS] = 0.0;
        let mut ratio = [0.0; LAYERS];
        for i in 0..LAYERS {
            ratio[i] = x[i + 1] / x[i];
        }
        Ziggurat { x, ratio }
    }

    /// One standard normal variate.
    #[inline]
    pub fn sample<G: RngCore + ?Sized>(&self, rng: &mut G) -> f64 {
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
    pub(crate) fn fast_path(&self, bits: u64) -> (f64, bool) {
        let layer = (bits & 0xff) as usize;
        let (u, magnitude) = signed_unit(bits);
        (u * self.x[layer], magnitude < self.ratio[layer])
    }

    /// The rest of [`Ziggurat::sample`] after `bits` missed its rectangle: the tail or
    /// the wedge, then fresh draws from `rng` until one is accepted.
    #[cold]
    pub(crate) fn slow_path<G: RngCore + ?Sized>(&self, mut bits: u64, rng: &mut G) -> f64 {
        loop {
            let layer = (bits & 0xff) as usize;
            let (u, magnitude) = signed_unit(bits);
            if magnitude < self.ratio[layer] {
                return u * self.x[layer];
            }
            if layer == 0 {
                loop {
                    let (b1, b2) = (rng.next_u64(), rng.next_u64());
                    if let Some(e) = tail_excess(b1, b2) {
                        return if u < 0.0 { -(R + e) } else { R + e };
                    }
                }
            }
            let z = u * self.x[layer];
            if self.wedge_accepts(layer, z, rng.next_u64()) {
                return z;
            }
            bits = rng.next_u64();
        }
    }

    /// Whether the point at abscissa `z` and a uniform height in layer `layer`'s
    /// wedge lies under the density.
    #[cold]
    fn wedge_accepts(&self, layer: usize, z: f64, bits: u64) -> bool {
        let f_top = density(self.x[layer + 1]);
        let f_bottom = density(self.x[layer]);
        f_bottom + unit(bits) * (f_top - f_bottom) < density(z)
    }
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
    use super::signed_unit;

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
