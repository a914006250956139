//! AVX-512 builds of the two hot loops of the Monte Carlo, eight lanes to a register:
//! the normal variates of [`XoshiroLanes`] and the splitting step (and the variates of
//! a group of four in one 256-bit register).
//!
//! The core's lockstep code is written to vectorise, and LLVM does vectorise most of
//! it, but not well enough: it leaves Xoshiro256++'s 64-bit rotation scalar, spreads
//! eight lanes over 128- and 256-bit registers and spills between them
//! (docs/performance.md). Here the same operations run in the same order on
//! the same values, with the ziggurat's table look-ups as gathers and the impact
//! selection under mask registers, so every lane's numbers are the core's bit for
//! bit (a test runs both and compares the printed JSON). The code has no multiply-add
//! that could fuse: IEEE multiplication and addition round alike in any register.
//!
//! Everything unsafe about it is that the processor must have AVX-512 F, DQ and VL:
//! the [`Avx512`] token exists only where it does, and every entry point takes one.

use super::spec::HALF_LANES;
use std::arch::x86_64::*;
use vibro_core::sim::{
    run_lanes, ImpactTally, IncrementLanes, KernelTally, KickCache, Observer, PathSummary,
    Schedule, Scheme, Splitting, SplittingConstants, State, Step, XoshiroLanes, Ziggurat,
};
use vibro_core::{Error, Params};

/// Proof that this processor has AVX-512 F, DQ and VL (and POPCNT); only
/// [`Avx512::detect`] makes one.
#[derive(Debug, Clone, Copy)]
pub struct Avx512(());

impl Avx512 {
    /// The token, if the processor has the instructions.
    pub fn detect() -> Option<Self> {
        (is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512dq")
            && is_x86_feature_detected!("avx512vl")
            && is_x86_feature_detected!("popcnt"))
        .then_some(Avx512(()))
    }
}

/// Lanes per register.
const WIDTH: usize = 8;
/// Registers in a group of 64 lanes, the most a group has.
const REGISTERS: usize = 64 / WIDTH;

// The speed packing stores a whole register at the fill: the core's slack must hold it.
const _: () = assert!(WIDTH <= vibro_core::sim::TALLY_SLACK);

/// Runs a group of paths as [`run_lanes`] does with `scheme` and the variates of
/// `rngs`, drawing the variates in AVX-512 registers.
pub fn run_with_normals<S: Scheme, O: Observer, const L: usize>(
    cpu: Avx512,
    scheme: &S,
    params: &Params,
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<L>,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<[PathSummary; L], Error> {
    let mut normals = Normals { lanes: rngs, cpu };
    // SAFETY: the token proves that the processor has AVX-512 F and DQ.
    unsafe { run_lanes_avx512(cpu, scheme, params, gauss, &mut normals, schedule, observer) }
}

/// Runs a group of paths as [`run_lanes`] does with the splitting scheme and the
/// variates of `rngs`, both the variates and the step in AVX-512 registers.
pub fn run_splitting<O: Observer, const L: usize>(
    cpu: Avx512,
    scheme: &Splitting,
    params: &Params,
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<L>,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<[PathSummary; L], Error> {
    let mut normals = Normals { lanes: rngs, cpu };
    run_splitting_from(cpu, scheme, params, gauss, &mut normals, schedule, observer)
}

/// Runs a group of paths as [`run_lanes`] does with the splitting scheme's step in
/// AVX-512 registers and the increments of any `source` (the bench's replayed
/// variates: the step's cost without the draws).
pub fn run_splitting_from<R: IncrementLanes<L>, O: Observer, const L: usize>(
    cpu: Avx512,
    scheme: &Splitting,
    params: &Params,
    gauss: &Ziggurat,
    source: &mut R,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<[PathSummary; L], Error> {
    // The kernel knows the paper's stop at x = 0 alone; a stop elsewhere takes the
    // core's step (compiled for AVX-512 all the same).
    let Some(constants) = scheme.constants() else {
        // SAFETY: the token proves that the processor has AVX-512 F and DQ.
        return unsafe { run_lanes_avx512(cpu, scheme, params, gauss, source, schedule, observer) };
    };
    let fast = FastSplitting {
        scheme,
        constants,
        cpu,
    };
    // SAFETY: the token proves that the processor has AVX-512 F and DQ.
    unsafe { run_lanes_avx512(cpu, &fast, params, gauss, source, schedule, observer) }
}

/// [`run_lanes`] compiled for AVX-512, so that the kernels below inline into it.
#[target_feature(enable = "avx512f,avx512dq,popcnt")]
fn run_lanes_avx512<S: Scheme, R: IncrementLanes<L>, O: Observer, const L: usize>(
    _cpu: Avx512,
    scheme: &S,
    params: &Params,
    gauss: &Ziggurat,
    source: &mut R,
    schedule: &Schedule,
    observer: &mut O,
) -> Result<[PathSummary; L], Error> {
    run_lanes(scheme, params, gauss, source, schedule, observer)
}

#[cfg(feature = "probes")]
/// Fills `out` with the next variates of `rngs` `rounds` times and returns their sum
/// per lane: the Gaussian-only floor of [`run_with_normals`], for `vibro bench`.
pub fn sum_normals<const L: usize>(
    cpu: Avx512,
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<L>,
    rounds: u64,
) -> [f64; L] {
    // SAFETY: the token proves that the processor has AVX-512 F and DQ.
    unsafe { sum_normals_avx512(cpu, gauss, rngs, rounds) }
}

#[cfg(feature = "probes")]
#[target_feature(enable = "avx512f,avx512dq,popcnt")]
fn sum_normals_avx512<const L: usize>(
    cpu: Avx512,
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<L>,
    rounds: u64,
) -> [f64; L] {
    crate::engine::sources::sum_fills(gauss, &mut Normals { lanes: rngs, cpu }, rounds)
}

/// The normal variates of an [`XoshiroLanes`], eight lanes per register.
struct Normals<'a, const L: usize> {
    lanes: &'a mut XoshiroLanes<L>,
    cpu: Avx512,
}

impl<const L: usize> IncrementLanes<L> for Normals<'_, L> {
    #[inline(always)]
    fn fill(&mut self, gauss: &Ziggurat, out: &mut [f64; L]) {
        let _ = self.cpu;
        // SAFETY: `self.cpu` proves that the processor has AVX-512 F and DQ.
        unsafe { fill_normals(self.lanes, gauss, out) }
    }
}

/// The splitting scheme with its lockstep step in AVX-512 registers.
struct FastSplitting<'a> {
    scheme: &'a Splitting,
    constants: SplittingConstants,
    cpu: Avx512,
}

impl Scheme for FastSplitting<'_> {
    const NAME: &'static str = <Splitting>::NAME;
    type LaneState<const L: usize> = KickCache<L>;

    fn step(&self, state: &mut State, xi: f64) -> Step {
        self.scheme.step(state, xi)
    }

    fn dt(&self) -> f64 {
        self.scheme.dt()
    }

    #[inline(always)]
    fn step_lanes<T: ImpactTally<L>, const L: usize>(
        &self,
        x: &mut [f64; L],
        v: &mut [f64; L],
        xi: &[f64; L],
        cache: &mut KickCache<L>,
        tally: &mut T,
    ) {
        if !L.is_multiple_of(WIDTH) || L > 64 {
            return self.scheme.step_lanes(x, v, xi, cache, tally);
        }
        let _ = self.cpu;
        // SAFETY: `self.cpu` proves that the processor has AVX-512 F and DQ.
        unsafe { splitting_lanes(&self.constants, x, v, xi, cache, tally) }
    }
}

/// Lanes `WIDTH c ..` of `a` as one register's worth.
#[inline(always)]
fn chunk<T, const L: usize>(a: &[T; L], c: usize) -> &[T; WIDTH] {
    &a.as_chunks::<WIDTH>().0[c]
}

/// As [`chunk`], mutable.
#[inline(always)]
fn chunk_mut<T, const L: usize>(a: &mut [T; L], c: usize) -> &mut [T; WIDTH] {
    &mut a.as_chunks_mut::<WIDTH>().0[c]
}

#[target_feature(enable = "avx512f")]
#[inline]
fn load_pd(a: &[f64; WIDTH]) -> __m512d {
    // SAFETY: `a` holds the eight values read.
    unsafe { _mm512_loadu_pd(a.as_ptr()) }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn store_pd(a: &mut [f64; WIDTH], value: __m512d) {
    // SAFETY: `a` holds the eight values written.
    unsafe { _mm512_storeu_pd(a.as_mut_ptr(), value) }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn load_u64(a: &[u64; WIDTH]) -> __m512i {
    // SAFETY: `a` holds the eight words read.
    unsafe { _mm512_loadu_si512(a.as_ptr().cast()) }
}

#[target_feature(enable = "avx512f")]
#[inline]
fn store_u64(a: &mut [u64; WIDTH], value: __m512i) {
    // SAFETY: `a` holds the eight words written.
    unsafe { _mm512_storeu_si512(a.as_mut_ptr().cast(), value) }
}

/// One Xoshiro256++ step (`XoshiroLanes::next_u64s`) on the state words `s0 .. s3`
/// of a register of lanes, with the register width's add, xor, shift and rotate:
/// updates them and gives the outputs.
macro_rules! xoshiro_step {
    ([$s0:ident, $s1:ident, $s2:ident, $s3:ident], $add:ident, $xor:ident, $shl:ident, $rol:ident) => {{
        let out = $add($rol::<23>($add($s0, $s3)), $s0);
        let t = $shl::<17>($s1);
        $s2 = $xor($s2, $s0);
        $s3 = $xor($s3, $s1);
        $s1 = $xor($s1, $s2);
        $s0 = $xor($s0, $s3);
        $s2 = $xor($s2, t);
        $s3 = $rol::<45>($s3);
        out
    }};
}

/// One Xoshiro256++ step on lanes `WIDTH c ..` of `words` (as
/// `XoshiroLanes::next_u64s`): the outputs.
#[target_feature(enable = "avx512f")]
#[inline]
fn next_words<const L: usize>(words: &mut [[u64; L]; 4], c: usize) -> __m512i {
    let [w0, w1, w2, w3] = words;
    let (mut s0, mut s1, mut s2, mut s3) = (
        load_u64(chunk(w0, c)),
        load_u64(chunk(w1, c)),
        load_u64(chunk(w2, c)),
        load_u64(chunk(w3, c)),
    );
    let out = xoshiro_step!(
        [s0, s1, s2, s3],
        _mm512_add_epi64,
        _mm512_xor_si512,
        _mm512_slli_epi64,
        _mm512_rol_epi64
    );
    store_u64(chunk_mut(w0, c), s0);
    store_u64(chunk_mut(w1, c), s1);
    store_u64(chunk_mut(w2, c), s2);
    store_u64(chunk_mut(w3, c), s3);
    out
}

/// `XoshiroLanes::fill`: the ziggurat's fast path on all lanes (`u` is
/// `((bits as i64) >> 11) 2^-52`, exact in both forms), the slow path lane by lane
/// for the few that miss their rectangle, from their own streams.
#[target_feature(enable = "avx512f,avx512dq,popcnt")]
#[inline]
fn fill_normals<const L: usize>(lanes: &mut XoshiroLanes<L>, gauss: &Ziggurat, out: &mut [f64; L]) {
    if L == HALF_LANES as usize {
        // SAFETY: the caller's token proves AVX-512 VL too (`Avx512::detect`). A call,
        // not inlined: VL enabled in the loops themselves makes the groups of 32 slower
        // (docs/performance.md).
        return unsafe { fill_quarter(lanes, gauss, out) };
    }
    if !L.is_multiple_of(WIDTH) || L > 64 {
        // Not whole registers (or more lanes than the rejection mask has bits).
        return lanes.fill(gauss, out);
    }
    let (edges, ratios) = gauss.tables();
    let unit = _mm512_set1_pd(1.0 / (1u64 << 52) as f64);
    let mut bits = [0u64; L];
    let mut missed = 0u64;
    for c in 0..L / WIDTH {
        let word = next_words(lanes.words_mut(), c);
        store_u64(chunk_mut(&mut bits, c), word);
        let layer = _mm512_and_si512(word, _mm512_set1_epi64(0xff));
        let u = _mm512_mul_pd(_mm512_cvtepi64_pd(_mm512_srai_epi64::<11>(word)), unit);
        // SAFETY: every index is below 256, and both tables have at least 256 entries.
        let (edge, ratio) = unsafe {
            (
                _mm512_i64gather_pd::<8>(layer, edges.as_ptr()),
                _mm512_i64gather_pd::<8>(layer, ratios.as_ptr()),
            )
        };
        let inside = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(_mm512_abs_pd(u), ratio);
        store_pd(chunk_mut(out, c), _mm512_mul_pd(u, edge));
        missed |= u64::from(!inside) << (WIDTH * c);
    }
    redraw_missed(lanes, gauss, &bits, missed, out);
}

/// [`fill_normals`] for a group of four lanes in one 256-bit register (AVX-512 VL):
/// the same Xoshiro256++ step, fast path and slow path, so the same variates bit for
/// bit. Drawn lane by lane instead, four paths spent more on their variates than on
/// their steps.
#[target_feature(enable = "avx512f,avx512dq,avx512vl")]
fn fill_quarter<const L: usize>(lanes: &mut XoshiroLanes<L>, gauss: &Ziggurat, out: &mut [f64; L]) {
    assert!(L == HALF_LANES as usize, "four lanes, one register");
    let (edges, ratios) = gauss.tables();
    let words = lanes.words_mut();
    // SAFETY: each array holds the four words (32 bytes) read or written.
    let load = |w: &[u64; L]| unsafe { _mm256_loadu_si256(w.as_ptr().cast()) };
    let (mut s0, mut s1, mut s2, mut s3) = (
        load(&words[0]),
        load(&words[1]),
        load(&words[2]),
        load(&words[3]),
    );
    let word = xoshiro_step!(
        [s0, s1, s2, s3],
        _mm256_add_epi64,
        _mm256_xor_si256,
        _mm256_slli_epi64,
        _mm256_rol_epi64
    );
    for (w, s) in words.iter_mut().zip([s0, s1, s2, s3]) {
        // SAFETY: as `load`.
        unsafe { _mm256_storeu_si256(w.as_mut_ptr().cast(), s) };
    }
    let mut bits = [0u64; L];
    // SAFETY: `bits` holds the four words written.
    unsafe { _mm256_storeu_si256(bits.as_mut_ptr().cast(), word) };
    let layer = _mm256_and_si256(word, _mm256_set1_epi64x(0xff));
    let unit = _mm256_set1_pd(1.0 / (1u64 << 52) as f64);
    let u = _mm256_mul_pd(_mm256_cvtepi64_pd(_mm256_srai_epi64::<11>(word)), unit);
    // SAFETY: every index is below 256, and both tables have at least 256 entries.
    let (edge, ratio) = unsafe {
        (
            _mm256_i64gather_pd::<8>(edges.as_ptr(), layer),
            _mm256_i64gather_pd::<8>(ratios.as_ptr(), layer),
        )
    };
    let magnitude = _mm256_andnot_pd(_mm256_set1_pd(-0.0), u);
    let inside = _mm256_cmp_pd_mask::<_CMP_LT_OQ>(magnitude, ratio);
    // SAFETY: `out` holds the four values written.
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), _mm256_mul_pd(u, edge)) };
    redraw_missed(lanes, gauss, &bits, u64::from(!inside & 0x0f), out);
}

/// The ziggurat's slow path, lane by lane, for the lanes set in `missed` (those whose
/// fast-path draw `bits[k]` missed its rectangle), from their own streams.
#[inline]
fn redraw_missed<const L: usize>(
    lanes: &mut XoshiroLanes<L>,
    gauss: &Ziggurat,
    bits: &[u64; L],
    mut missed: u64,
    out: &mut [f64; L],
) {
    while missed != 0 {
        let k = missed.trailing_zeros() as usize;
        out[k] = gauss.slow_path(bits[k], &mut lanes.lane(k));
        missed &= missed - 1;
    }
}

/// Adds one to `counts[k]` for each mask of `masks` with bit `k` set.
#[target_feature(enable = "avx512f")]
#[inline]
fn count_lanes(counts: &mut [u64; WIDTH], masks: [u8; 2]) {
    let one = _mm512_set1_epi64(1);
    let mut count = load_u64(counts);
    for mask in masks {
        count = _mm512_mask_add_epi64(count, mask, count, one);
    }
    store_u64(counts, count);
}

/// `Splitting::step_lanes` on lanes in registers of eight: the same operations in
/// the same order, the impact outcome chosen under masks, and the impacts tallied
/// without a branch on which lanes were hit.
#[target_feature(enable = "avx512f,avx512dq,popcnt")]
#[inline]
// Each stage indexes several per-chunk arrays (and the lane arrays) by chunk number.
#[allow(clippy::needless_range_loop)]
fn splitting_lanes<T: ImpactTally<L>, const L: usize>(
    k: &SplittingConstants,
    x: &mut [f64; L],
    v: &mut [f64; L],
    xi: &[f64; L],
    cache: &mut KickCache<L>,
    tally: &mut T,
) {
    // Whole registers only (the caller checks).
    debug_assert!(L.is_multiple_of(WIDTH) && L <= 64);
    let (kicks, kicked_at) = cache.kernel_view();
    let half_dt = _mm512_set1_pd(k.half_dt);
    let a = _mm512_set1_pd(k.a);
    let c = _mm512_set1_pd(k.c);
    let minus_r = _mm512_set1_pd(-k.r);
    let damping = _mm512_set1_pd(k.damping);
    let noise = _mm512_set1_pd(k.noise);
    let stick_speed = _mm512_set1_pd(k.stick_speed);
    let zero = _mm512_setzero_pd();
    // B's decrement (h/2) x (a + c x x).
    let kick = |x: __m512d| {
        let force = _mm512_add_pd(a, _mm512_mul_pd(_mm512_mul_pd(c, x), x));
        _mm512_mul_pd(_mm512_mul_pd(half_dt, x), force)
    };
    // A: free flight, or the exact flight through the stop (x -> -r x, v -> -r v), or
    // rest at the stop; returns the crossing and resting masks. Where it crosses,
    // v < 0 (x >= 0 before), so -r v is the scalar step's r |v| exactly.
    let drift = |x: &mut __m512d, v: &mut __m512d| {
        let flown = _mm512_add_pd(*x, _mm512_mul_pd(half_dt, *v));
        // !(flown >= 0), true for NaN, as the scalar test.
        let crossed = _mm512_cmp_pd_mask::<_CMP_NGE_UQ>(flown, zero);
        // Most flights of a register cross nothing (one branch, predicted): then
        // nothing is selected under masks, whose latency would otherwise lie on the
        // step's chain of dependent operations (the whole cost of a register of eight
        // paths, which has no other chain to overlap with).
        if crossed == 0 {
            *x = flown;
            return (0, 0);
        }
        let bounced_x = _mm512_mask_mul_pd(flown, crossed, minus_r, flown);
        let bounced_v = _mm512_mask_mul_pd(*v, crossed, minus_r, *v);
        let rests = _mm512_mask_cmp_pd_mask::<_CMP_LT_OQ>(crossed, bounced_v, stick_speed);
        *x = _mm512_mask_mov_pd(bounced_x, rests, zero);
        *v = _mm512_mask_mov_pd(bounced_v, rests, zero);
        (crossed, rests)
    };
    // All chunks stage by stage in one block (no branch on which lanes were hit), so
    // that their independent chains interleave in the instruction stream.
    let n = L / WIDTH;
    let mut xs = [zero; REGISTERS];
    let mut vs = [zero; REGISTERS];
    let mut cached = true;
    for i in 0..n {
        xs[i] = load_pd(chunk(x, i));
        vs[i] = load_pd(chunk(v, i));
        let at = load_u64(chunk(kicked_at, i));
        cached &= _mm512_cmpeq_epi64_mask(_mm512_castpd_si512(xs[i]), at) == 0xff;
    }
    // The opening kick is the last step's closing one where x is unchanged.
    for i in 0..n {
        let opening = if cached {
            load_pd(chunk(kicks, i))
        } else {
            kick(xs[i])
        };
        vs[i] = _mm512_sub_pd(vs[i], opening);
    }
    let mut incoming = [[zero; REGISTERS]; 2];
    let mut hit = [[0u8; REGISTERS]; 2];
    let mut stuck = [[0u8; REGISTERS]; 2];
    for i in 0..n {
        incoming[0][i] = vs[i];
        (hit[0][i], stuck[0][i]) = drift(&mut xs[i], &mut vs[i]);
    }
    for i in 0..n {
        // O: the exact Ornstein-Uhlenbeck step.
        let z = load_pd(chunk(xi, i));
        vs[i] = _mm512_add_pd(_mm512_mul_pd(damping, vs[i]), _mm512_mul_pd(noise, z));
    }
    for i in 0..n {
        incoming[1][i] = vs[i];
        (hit[1][i], stuck[1][i]) = drift(&mut xs[i], &mut vs[i]);
    }
    for i in 0..n {
        let closing = kick(xs[i]);
        vs[i] = _mm512_sub_pd(vs[i], closing);
        store_pd(chunk_mut(x, i), xs[i]);
        store_pd(chunk_mut(v, i), vs[i]);
        store_pd(chunk_mut(kicks, i), closing);
        store_u64(chunk_mut(kicked_at, i), _mm512_castpd_si512(xs[i]));
    }
    // A tally that keeps nothing (a run without impact statistics) skips it all.
    if let Some(t) = tally.kernel_view() {
        tally_hits(t, &incoming, &hit, &stuck, n);
    }
}

/// Adds the impacts of one step to the tally `t`: for each free-flight sub-step (`slot`) and
/// register `i` of the `n`, the lanes hit (`hit[slot][i]`), those left at rest
/// (`stuck`), and the incoming velocities (`incoming`), as `Splitting::step_lanes`
/// records them.
#[target_feature(enable = "avx512f,avx512dq,popcnt")]
#[inline]
#[allow(clippy::needless_range_loop)]
fn tally_hits<const L: usize>(
    t: KernelTally<'_, L>,
    incoming: &[[__m512d; REGISTERS]; 2],
    hit: &[[u8; REGISTERS]; 2],
    stuck: &[[u8; REGISTERS]; 2],
    n: usize,
) {
    let mut any_stuck = 0u8;
    for i in 0..n {
        count_lanes(chunk_mut(t.impacts, i), [hit[0][i], hit[1][i]]);
        any_stuck |= stuck[0][i] | stuck[1][i];
    }
    // The incoming velocities of the lanes hit, packed onto the end of the buffer
    // (a full register each; the slack past the fill takes what is beyond it).
    // The fill is kept in a register: through memory, each append would wait for the
    // last one's store (a chain of eight per step).
    // Each speed's lane goes beside it, packed by the same mask. A step with no hit
    // at all (most steps: one branch, predicted) has nothing to pack, and no lane at
    // rest (a rest is a hit).
    if hit.iter().flatten().all(|&h| h == 0) {
        return;
    }
    let mut fill = *t.len;
    let first_lanes = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
    for slot in 0..2 {
        for i in 0..n {
            let packed = _mm512_maskz_compress_pd(hit[slot][i], incoming[slot][i]);
            let ids = _mm512_add_epi64(first_lanes, _mm512_set1_epi64((WIDTH * i) as i64));
            let packed_ids = _mm512_maskz_compress_epi64(hit[slot][i], ids);
            let window = t.speeds.get_mut(fill..fill + WIDTH);
            if let Some(window) = window.and_then(|w| <&mut [f64; WIDTH]>::try_from(w).ok()) {
                store_pd(window, packed);
            }
            let window = t.lanes.get_mut(fill..fill + WIDTH);
            if let Some(window) = window.and_then(|w| <&mut [u64; WIDTH]>::try_from(w).ok()) {
                store_u64(window, packed_ids);
            }
            fill += hit[slot][i].count_ones() as usize;
        }
    }
    *t.len = fill;
    // Resting at the stop is rare (and predictable) except at small r.
    if any_stuck != 0 {
        for i in 0..n {
            count_lanes(chunk_mut(t.sticks, i), [stuck[0][i], stuck[1][i]]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Avx512, FastSplitting};
    use vibro_core::sim::{Chatter, ImpactTally, KickCache, LaneTally, NoTally, Scheme, Splitting};
    use vibro_core::Params;

    /// A reproducible number in [0, 1) for lane `k` at step `n` (SplitMix64's mix).
    fn uniform(n: u64, k: usize, salt: u64) -> f64 {
        let mut z = (n * 64 + k as u64) ^ (salt << 40);
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The buffered impacts as sorted `(lane, speed bits)`: the buffer's order is not
    /// part of the contract, its contents are.
    fn drained<const L: usize>(tally: &mut LaneTally<L>) -> Vec<(usize, u64)> {
        let mut out = Vec::new();
        tally.drain(|lane, speed| out.push((lane, speed.to_bits())));
        out.sort_unstable();
        out
    }

    /// The AVX-512 splitting step against the portable one, lane by lane and bit for
    /// bit: positions, velocities, impact and stick counts, the buffered incoming
    /// speeds with their lanes, and the kick cache (and, without a tally, the same
    /// positions and velocities), over steps from random states
    /// (lanes at rest on the stop, lanes flying into it fast and slow) with noise
    /// large enough that every step has impacts and sticks.
    fn kernel_matches_portable<const L: usize>(cpu: Avx512) {
        let params = Params::new(1.0, 0.3, 2.0, 4.0, 0.3, 1.0).unwrap();
        let scheme = Splitting::new(&params, 0.05, Chatter { factor: 0.5 }).unwrap();
        let fast = FastSplitting {
            scheme: &scheme,
            constants: scheme.constants().expect("the stop is at x = 0"),
            cpu,
        };
        let mut x: [f64; L] = std::array::from_fn(|k| match k % 4 {
            0 => 0.0,
            1 => 1e-3 * uniform(0, k, 1),
            _ => uniform(0, k, 1),
        });
        let mut v: [f64; L] = std::array::from_fn(|k| 6.0 * uniform(0, k, 2) - 3.0);
        let (mut x2, mut v2) = (x, v);
        // The kernel again with a tally that keeps nothing: the states are the same.
        let (mut x3, mut v3) = (x, v);
        let (mut portable, mut kernel) = (LaneTally::<L>::default(), LaneTally::<L>::default());
        let (mut cache, mut cache2) = (KickCache::<L>::default(), KickCache::<L>::default());
        let mut cache3 = KickCache::<L>::default();
        for n in 1..=400 {
            let xi: [f64; L] = std::array::from_fn(|k| 4.0 * uniform(n, k, 3) - 2.0);
            scheme.step_lanes(&mut x, &mut v, &xi, &mut cache, &mut portable);
            fast.step_lanes(&mut x2, &mut v2, &xi, &mut cache2, &mut kernel);
            fast.step_lanes(&mut x3, &mut v3, &xi, &mut cache3, &mut NoTally);
            for k in 0..L {
                assert_eq!(x[k].to_bits(), x2[k].to_bits(), "x, step {n}, lane {k}");
                assert_eq!(v[k].to_bits(), v2[k].to_bits(), "v, step {n}, lane {k}");
                assert_eq!(x[k].to_bits(), x3[k].to_bits(), "x, no tally, step {n}");
                assert_eq!(v[k].to_bits(), v3[k].to_bits(), "v, no tally, step {n}");
            }
            assert_eq!(portable.impacts(), kernel.impacts(), "impacts, step {n}");
            assert_eq!(portable.sticks(), kernel.sticks(), "sticks, step {n}");
            let ((kick, at), (kick2, at2)) = (cache.kernel_view(), cache2.kernel_view());
            assert_eq!(at, at2, "kick cache, step {n}");
            let bits = |k: &[f64; L]| k.map(f64::to_bits);
            assert_eq!(bits(kick), bits(kick2), "kick cache, step {n}");
            assert_eq!(
                drained(&mut portable),
                drained(&mut kernel),
                "speeds, step {n}"
            );
        }
        // The states did reach every branch of the step: bounces and rests.
        let impacts: u64 = portable.impacts().iter().sum();
        let sticks: u64 = portable.sticks().iter().sum();
        eprintln!("{L} lanes: {impacts} impacts, {sticks} sticks");
        assert!(impacts - sticks > 10 * L as u64 && sticks > 4 * L as u64);
    }

    /// The AVX-512 token, or `None` with a note that `what` is not run here; a failure
    /// instead when `VIBRO_REQUIRE_SIMD=avx512` asks for the level.
    fn avx512_or_not_run(what: &str) -> Option<Avx512> {
        let cpu = Avx512::detect();
        if cpu.is_none() {
            let required = std::env::var("VIBRO_REQUIRE_SIMD").is_ok_and(|l| l == "avx512");
            assert!(
                !required,
                "VIBRO_REQUIRE_SIMD=avx512 on a processor without AVX-512"
            );
            eprintln!("not run here: the AVX-512 {what} (no AVX-512 on this processor)");
        }
        cpu
    }

    /// Four lanes drawn in one 256-bit register are the core's draws bit for bit, slow
    /// paths (wedges and tail, about 1.5 % of draws) included.
    #[test]
    fn four_lanes_draw_the_cores_variates_bit_for_bit() {
        let Some(cpu) = avx512_or_not_run("draws") else {
            return;
        };
        let gauss = vibro_core::sim::Ziggurat::new();
        let mut fast = vibro_core::sim::XoshiroLanes::<4>::new(7, 12);
        let mut core = fast.clone();
        let _ = cpu;
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        let mut slow = 0;
        for _ in 0..50_000 {
            // SAFETY: the token proves AVX-512 F, DQ and VL.
            unsafe { super::fill_quarter(&mut fast, &gauss, &mut a) };
            vibro_core::sim::IncrementLanes::fill(&mut core, &gauss, &mut b);
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits));
            // Beyond the base layer's edge: only the slow path draws these.
            slow += b.iter().filter(|z| z.abs() > 3.654_152_885_361_009).count();
        }
        // 2e5 draws, 2.6e-4 of them in the tail: about 52 expected.
        assert!(slow > 20, "the tail was drawn ({slow} variates)");
    }

    #[test]
    fn avx512_splitting_step_is_the_portable_step_bit_for_bit() {
        let Some(cpu) = avx512_or_not_run("splitting kernel") else {
            return;
        };
        kernel_matches_portable::<8>(cpu);
        kernel_matches_portable::<32>(cpu);
        kernel_matches_portable::<64>(cpu);
    }
}
