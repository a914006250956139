//! Which build of the lockstep loop runs a group: the AVX-512 kernels, the core's loop
//! compiled for AVX2, or as is. Every level prints the same numbers, bit for bit.

#[cfg(target_arch = "x86_64")]
use super::simd;
#[cfg(feature = "probes")]
use super::sources::sum_fills;
use super::sources::{Normal, Replayed, ReplayedLanes, SourceKind, ThreePoint};
#[cfg(feature = "probes")]
use super::spec::LANES;
use super::spec::{HALF_LANES, SHORT_LANES};
use vibro_core::sim::impact::Walls;
use vibro_core::sim::{
    run_lanes, Euler, IncrementLanes, Observer, PathSummary, Schedule, Scheme, Splitting,
    XoshiroLanes, Ziggurat,
};
use vibro_core::Params;

/// The instruction sets the lockstep loop may use, best first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum SimdLevel {
    /// The baseline build for the target.
    None,
    /// The core's loop compiled for AVX2 (x86-64).
    Avx2,
    /// The AVX-512 kernels (`engine/simd.rs`, x86-64).
    Avx512,
}

impl SimdLevel {
    /// The name used by `VIBRO_SIMD` and in output.
    pub fn name(self) -> &'static str {
        match self {
            SimdLevel::None => "none",
            SimdLevel::Avx2 => "avx2",
            SimdLevel::Avx512 => "avx512",
        }
    }
}

/// The level in use: the best this processor has, capped by the environment variable
/// `VIBRO_SIMD` (`none`, `avx2` or `avx512`; `VIBRO_NO_SIMD` set means `none`). Every
/// level prints the same numbers, bit for bit (the code has no multiply-add that a
/// wider build could fuse); the variable is there to compare them.
pub fn simd_level() -> SimdLevel {
    static LEVEL: std::sync::OnceLock<SimdLevel> = std::sync::OnceLock::new();
    *LEVEL.get_or_init(|| {
        let cap = match std::env::var("VIBRO_SIMD").ok().as_deref() {
            _ if std::env::var_os("VIBRO_NO_SIMD").is_some() => SimdLevel::None,
            Some("none") => SimdLevel::None,
            Some("avx2") => SimdLevel::Avx2,
            Some("avx512") | None => SimdLevel::Avx512,
            Some(other) => {
                eprintln!("vibro: ignoring VIBRO_SIMD={other:?} (expected none, avx2 or avx512)");
                SimdLevel::Avx512
            }
        };
        cap.min(best_simd_level())
    })
}

/// The best level this processor has (what runs unless `VIBRO_SIMD` caps it).
pub fn best_simd_level() -> SimdLevel {
    #[cfg(target_arch = "x86_64")]
    {
        if simd::Avx512::detect().is_some() {
            return SimdLevel::Avx512;
        }
        if std::is_x86_feature_detected!("avx2") {
            return SimdLevel::Avx2;
        }
    }
    SimdLevel::None
}

/// The AVX-512 token when that level is in use.
#[cfg(target_arch = "x86_64")]
pub(super) fn avx512() -> Option<simd::Avx512> {
    (simd_level() == SimdLevel::Avx512)
        .then(simd::Avx512::detect)
        .flatten()
}

/// What a group's loop returns: each path's sums, or the first error.
type Summaries<const L: usize> = Result<[PathSummary; L], vibro_core::Error>;

/// A scheme the engine runs. Which build of the loop a group takes is chosen by the
/// types of the scheme and of its increments, at compile time: the splitting scheme
/// has an AVX-512 step of its own, every scheme has the AVX-512 normal variates.
pub(super) trait EngineScheme: Scheme + Sync + Sized {
    /// One group of `L` paths driven by the increments of `K`.
    fn run_block<K: Blocks, O: Observer, const L: usize>(
        &self,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut K::Lanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        K::any_scheme(self, params, gauss, rngs, schedule, observer)
    }
}

impl<W: Walls> EngineScheme for Euler<W> {}

impl<W: Walls + 'static> EngineScheme for Splitting<W> {
    fn run_block<K: Blocks, O: Observer, const L: usize>(
        &self,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut K::Lanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        K::splitting(self, params, gauss, rngs, schedule, observer)
    }
}

/// The builds of the loop that a kind of increments has: by default the core's loop
/// (compiled for AVX2 where the processor has it); the AVX-512 kernels are written
/// for the normal variates (and the bench's replayed ones) in whole registers.
pub(super) trait Blocks: SourceKind {
    /// A group of any scheme.
    fn any_scheme<S: Scheme, O: Observer, const L: usize>(
        scheme: &S,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut Self::Lanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        portable(scheme, params, gauss, rngs, schedule, observer)
    }

    /// A group of the splitting scheme.
    fn splitting<W: Walls + 'static, O: Observer, const L: usize>(
        scheme: &Splitting<W>,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut Self::Lanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        portable(scheme, params, gauss, rngs, schedule, observer)
    }
}

impl Blocks for ThreePoint {}

impl Blocks for Normal {
    fn any_scheme<S: Scheme, O: Observer, const L: usize>(
        scheme: &S,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut XoshiroLanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        #[cfg(target_arch = "x86_64")]
        if let Some(cpu) = avx512_for::<L>() {
            return simd::run_with_normals(cpu, scheme, params, gauss, rngs, schedule, observer);
        }
        portable(scheme, params, gauss, rngs, schedule, observer)
    }

    fn splitting<W: Walls + 'static, O: Observer, const L: usize>(
        scheme: &Splitting<W>,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut XoshiroLanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        #[cfg(target_arch = "x86_64")]
        if let Some(cpu) = avx512_for::<L>() {
            let Some(paper) = one_stop_below(scheme) else {
                return simd::run_with_normals(
                    cpu, scheme, params, gauss, rngs, schedule, observer,
                );
            };
            return simd::run_splitting(cpu, paper, params, gauss, rngs, schedule, observer);
        }
        portable(scheme, params, gauss, rngs, schedule, observer)
    }
}

impl Blocks for Replayed {
    fn splitting<W: Walls + 'static, O: Observer, const L: usize>(
        scheme: &Splitting<W>,
        params: &Params,
        gauss: &Ziggurat,
        rngs: &mut ReplayedLanes<L>,
        schedule: &Schedule,
        observer: &mut O,
    ) -> Summaries<L> {
        #[cfg(target_arch = "x86_64")]
        if let (Some(cpu), Some(paper)) = (avx512_for::<L>(), one_stop_below(scheme)) {
            return simd::run_splitting_from(cpu, paper, params, gauss, rngs, schedule, observer);
        }
        portable(scheme, params, gauss, rngs, schedule, observer)
    }
}

/// The scheme as the one-stop-below splitting the AVX-512 step is written for, if it
/// is that (the kernel then checks that the stop is at `x = 0`).
fn one_stop_below<W: Walls + 'static>(scheme: &Splitting<W>) -> Option<&Splitting> {
    (scheme as &dyn std::any::Any).downcast_ref::<Splitting>()
}

/// The AVX-512 token for a group of `L` paths: when that level is in use and the
/// group fills whole registers of eight, or is a group of four (whose variates are
/// drawn in one 256-bit register; its step is the core's).
#[cfg(target_arch = "x86_64")]
fn avx512_for<const L: usize>() -> Option<simd::Avx512> {
    avx512().filter(|_| L.is_multiple_of(SHORT_LANES as usize) || L == HALF_LANES as usize)
}

/// [`run_lanes`] compiled for AVX2 where the processor has it, else as is.
fn portable<S: Scheme, R: IncrementLanes<L>, O: Observer, const L: usize>(
    scheme: &S,
    params: &Params,
    gauss: &Ziggurat,
    rngs: &mut R,
    schedule: &Schedule,
    observer: &mut O,
) -> Summaries<L> {
    #[cfg(target_arch = "x86_64")]
    if simd_level() >= SimdLevel::Avx2 {
        // SAFETY: run_block_avx2 is compiled for AVX2, and simd_level() found it
        // on this processor; nothing else about the call is unsafe.
        return unsafe { run_block_avx2(scheme, params, gauss, rngs, schedule, observer) };
    }
    run_lanes(scheme, params, gauss, rngs, schedule, observer)
}

#[cfg(feature = "probes")]
/// The sum of `rounds` fills of LANES normal variates from `rngs`, by the same
/// code the ensembles use at the level in use: the floor of `vibro bench`.
pub fn sum_normals(
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<{ LANES as usize }>,
    rounds: u64,
) -> [f64; LANES as usize] {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(cpu) = avx512() {
            return simd::sum_normals(cpu, gauss, rngs, rounds);
        }
        if simd_level() >= SimdLevel::Avx2 {
            // SAFETY: as in run_block.
            return unsafe { sum_normals_avx2(gauss, rngs, rounds) };
        }
    }
    sum_fills(gauss, rngs, rounds)
}

#[cfg(feature = "probes")]
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn sum_normals_avx2(
    gauss: &Ziggurat,
    rngs: &mut XoshiroLanes<{ LANES as usize }>,
    rounds: u64,
) -> [f64; LANES as usize] {
    sum_fills(gauss, rngs, rounds)
}

/// [`run_lanes`] (inlined with everything it calls) in AVX2 registers.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) fn run_block_avx2<S: Scheme, R: IncrementLanes<L>, O: Observer, const L: usize>(
    scheme: &S,
    params: &vibro_core::Params,
    gauss: &Ziggurat,
    rngs: &mut R,
    schedule: &Schedule,
    hist: &mut O,
) -> Result<[PathSummary; L], vibro_core::Error> {
    run_lanes(scheme, params, gauss, rngs, schedule, hist)
}
