//! The standardised increments of `L` paths at once (normal or three-point), laid out
//! so the compiler can vectorise them.
//!
//! The ziggurat's fast path runs on all lanes at once, and only a lane that falls
//! outside its rectangle (about 1 % of draws) takes the scalar slow path, drawing from
//! its own stream. So every path's numbers are those of the scalar code, bit for bit,
//! whatever `L`.

use super::rng::XoshiroLanes;
use super::ziggurat::Ziggurat;
use rand_core::Rng;

/// A source of one standardised random increment (mean 0, variance 1) per lane per
/// call: standard normal variates, or the three-point law of [`ThreePointLanes`].
pub trait IncrementLanes<const L: usize> {
    /// Fills `out[k]` with the next increment of lane `k`.
    fn fill(&mut self, gauss: &Ziggurat, out: &mut [f64; L]);
}

/// Any `L` scalar generators, one per lane: the portable (and reference) source.
impl<G: Rng, const L: usize> IncrementLanes<L> for [G; L] {
    #[inline]
    fn fill(&mut self, gauss: &Ziggurat, out: &mut [f64; L]) {
        for (x, rng) in out.iter_mut().zip(self.iter_mut()) {
            *x = gauss.sample(rng);
        }
    }
}

impl<const L: usize> IncrementLanes<L> for XoshiroLanes<L> {
    #[inline(always)]
    fn fill(&mut self, gauss: &Ziggurat, out: &mut [f64; L]) {
        let bits = self.next_u64s();
        let mut rejected = false;
        for k in 0..L {
            let (z, inside) = gauss.fast_path(bits[k]);
            out[k] = z;
            rejected |= !inside;
        }
        if rejected {
            // Few lanes miss, and a call with a miss is rare for small groups:
            // re-deriving which ones costs less than a flag per lane on the common path.
            for k in 0..L {
                let (_, inside) = gauss.fast_path(bits[k]);
                if !inside {
                    out[k] = gauss.slow_path(bits[k], &mut self.lane(k));
                }
            }
        }
    }
}

/// Three-point increments for `L` paths: `-sqrt(3)`, `0`, `+sqrt(3)` with probabilities
/// 1/6, 2/3, 1/6, one 64-bit word each. Their first five moments are those of N(0, 1)
/// (0, 1, 0, 3, 0), which is what a weak second-order scheme needs of its increments
/// (Milstein and Tretyakov, *Stochastic Numerics for Mathematical Physics*, ch. 2), at a
/// fraction of a normal variate's cost. The streams are those of [`XoshiroLanes`].
#[derive(Debug, Clone)]
pub struct ThreePointLanes<const L: usize> {
    words: XoshiroLanes<L>,
}

impl<const L: usize> ThreePointLanes<L> {
    /// The streams of paths `first .. first + L` of `seed`, as [`XoshiroLanes::new`].
    pub fn new(seed: u64, first: u64) -> Self {
        ThreePointLanes {
            words: XoshiroLanes::new(seed, first),
        }
    }
}

/// `2^64 / 6`, rounded: a word below it has probability `1/6` to within `2e-20`.
const SIXTH: u64 = 3_074_457_345_618_258_603;
/// `sqrt(3)`, correctly rounded.
const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// The three-point increment of one word: `-sqrt 3` on the lowest sixth of the words,
/// `+sqrt 3` on the next sixth, `0` otherwise (masks, so that lanes vectorise).
#[inline(always)]
pub fn three_point(bits: u64) -> f64 {
    let low = u64::from(bits < SIXTH).wrapping_neg();
    let next = u64::from(bits.wrapping_sub(SIXTH) < SIXTH).wrapping_neg();
    f64::from_bits(((-SQRT_3).to_bits() & low) | (SQRT_3.to_bits() & next))
}

impl<const L: usize> IncrementLanes<L> for ThreePointLanes<L> {
    #[inline(always)]
    fn fill(&mut self, _gauss: &Ziggurat, out: &mut [f64; L]) {
        let bits = self.words.next_u64s();
        for (z, word) in out.iter_mut().zip(bits) {
            *z = three_point(word);
        }
    }
}
