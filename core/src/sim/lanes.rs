//! Normal variates for `L` paths at once, laid out so the compiler can vectorise them.
//!
//! [`XoshiroLanes`] holds the Xoshiro256++ states of `L` paths as four arrays (one per
//! state word) and advances all of them together; each lane's stream is exactly that
//! of [`path_rng`](super::path_rng) for its path (a test checks it against
//! `rand_xoshiro`). The ziggurat's fast path then runs on all lanes at once, and only a
//! lane that falls outside its rectangle (about 1 % of draws) takes the scalar slow
//! path, drawing from its own stream. So every path's numbers are those of the scalar
//! code, bit for bit, whatever `L`.

use super::gauss::Ziggurat;
use core::convert::Infallible;
use rand_core::{utils, Rng, TryRng};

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

/// The Xoshiro256++ states of `L` paths, word by word.
#[derive(Debug, Clone)]
pub struct XoshiroLanes<const L: usize> {
    s: [[u64; L]; 4],
}

/// SplitMix64 as a generator, as `rand_xoshiro` uses it to expand a `u64` seed: the
/// state advances by the golden increment and each output is the mix of the old state
/// (so `splitmix_next` from `x` returns `splitmix64(x)`).
#[inline]
fn splitmix_next(x: &mut u64) -> u64 {
    let old = *x;
    *x = old.wrapping_add(0x9E37_79B9_7F4A_7C15);
    super::splitmix64(old)
}

impl<const L: usize> XoshiroLanes<L> {
    /// The streams of paths `first .. first + L` of `seed`: lane `k` is
    /// `path_rng(seed, first + k)`.
    pub fn new(seed: u64, first: u64) -> Self {
        let mut s = [[0u64; L]; 4];
        for k in 0..L {
            // path_rng: Xoshiro256PlusPlus::seed_from_u64(splitmix64(splitmix64(seed) ^ path)),
            // and seed_from_u64 fills the four words from SplitMix64 started at its seed.
            let mut x = super::splitmix64(super::splitmix64(seed) ^ (first + k as u64));
            for word in s.iter_mut() {
                word[k] = splitmix_next(&mut x);
            }
        }
        XoshiroLanes { s }
    }

    /// The next output of every lane.
    #[inline(always)]
    pub fn next_u64s(&mut self) -> [u64; L] {
        let mut out = [0u64; L];
        for (k, word) in out.iter_mut().enumerate() {
            *word = self.next_of(k);
        }
        out
    }

    /// The next output of lane `k` alone: one Xoshiro256++ step on its column.
    #[inline(always)]
    fn next_of(&mut self, k: usize) -> u64 {
        let [s0, s1, s2, s3] = &mut self.s;
        let out = s0[k]
            .wrapping_add(s3[k])
            .rotate_left(23)
            .wrapping_add(s0[k]);
        let t = s1[k] << 17;
        s2[k] ^= s0[k];
        s3[k] ^= s1[k];
        s1[k] ^= s2[k];
        s0[k] ^= s3[k];
        s2[k] ^= t;
        s3[k] = s3[k].rotate_left(45);
        out
    }

    /// The four state words of every lane (`words[w][k]`: word `w` of lane `k`), for
    /// explicit-SIMD builds of [`XoshiroLanes::next_u64s`], which must advance them
    /// exactly as it does.
    #[doc(hidden)]
    pub fn words_mut(&mut self) -> &mut [[u64; L]; 4] {
        &mut self.s
    }

    /// Lane `k` as a scalar generator (for the ziggurat's slow path and for tests).
    pub fn lane(&mut self, k: usize) -> Lane<'_, L> {
        Lane {
            lanes: self,
            k: k % L,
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
            // About 1.5 % of lanes miss (11 % of calls for eight lanes, 38 % for 32):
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

/// One lane of [`XoshiroLanes`] as an [`Rng`].
#[derive(Debug)]
pub struct Lane<'a, const L: usize> {
    lanes: &'a mut XoshiroLanes<L>,
    k: usize,
}

impl<const L: usize> TryRng for Lane<'_, L> {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        // As rand_xoshiro: the upper half of the 64-bit output.
        Ok((self.lanes.next_of(self.k) >> 32) as u32)
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.lanes.next_of(self.k))
    }

    fn try_fill_bytes(&mut self, dest: &mut [u8]) -> Result<(), Infallible> {
        utils::fill_bytes_via_next_word(dest, || self.try_next_u64())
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
