//! Per-path random streams: one Xoshiro256++ stream per `(seed, path)`, and the
//! streams of `L` paths laid out so that the compiler can advance them together.
//!
//! [`XoshiroLanes`] holds the Xoshiro256++ states of `L` paths as four arrays (one per
//! state word) and advances all of them together; each lane's stream is exactly that
//! of [`path_rng`] for its path (a test checks it against `rand_xoshiro`).

use core::convert::Infallible;
use rand_core::{utils, SeedableRng, TryRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// The random stream of path `path` of a run seeded with `seed`: a function of the
/// pair alone, so any slice of paths on any thread reproduces the same numbers.
pub fn path_rng(seed: u64, path: u64) -> Xoshiro256PlusPlus {
    // splitmix64 is a bijection: distinct paths of one seed get distinct states.
    Xoshiro256PlusPlus::seed_from_u64(splitmix64(splitmix64(seed) ^ path))
}

/// SplitMix64's output function at `x` (the mix of `x` plus the golden increment).
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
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
    splitmix64(old)
}

impl<const L: usize> XoshiroLanes<L> {
    /// The streams of paths `first .. first + L` of `seed`: lane `k` is
    /// `path_rng(seed, first + k)`.
    pub fn new(seed: u64, first: u64) -> Self {
        let mut s = [[0u64; L]; 4];
        for k in 0..L {
            // path_rng: Xoshiro256PlusPlus::seed_from_u64(splitmix64(splitmix64(seed) ^ path)),
            // and seed_from_u64 fills the four words from SplitMix64 started at its seed.
            let mut x = splitmix64(splitmix64(seed) ^ (first + k as u64));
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

/// One lane of [`XoshiroLanes`] as an [`Rng`](rand_core::Rng).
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
