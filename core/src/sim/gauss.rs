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
        loop {
            let bits = rng.next_u64();
            let layer = (bits & 0xff) as usize;
            // u uniform in [-1, 1): the top 53 bits read as a signed integer,
            // independent of the layer bits.
            let u = ((bits as i64) >> 11) as f64 * (1.0 / (1u64 << 52) as f64);
            if u.abs() < self.ratio[layer] {
                return u * self.x[layer];
            }
            // The rare paths draw their extra uniforms here, inline: a call that took
            // the generator by reference would keep its state out of registers in
            // every caller's loop (measured: 6 ns instead of 3 ns per variate).
            if layer == 0 {
                // The tail beyond R (Marsaglia 1964), exact: repeat until accepted.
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
