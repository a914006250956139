//! The random increments of a group of paths: normal, three-point, and replayed
//! normals (the bench's measure of the step without its variates).

use vibro_core::sim::{IncrementLanes, ThreePointLanes, XoshiroLanes, Ziggurat};

/// A kind of random increments, with the source of any group of `L` paths from
/// `(seed, first path)`.
pub(super) trait SourceKind {
    /// The increments of `L` paths in lockstep.
    type Lanes<const L: usize>: IncrementLanes<L>;
    /// Paths `first .. first + L`.
    fn group<const L: usize>(seed: u64, first: u64) -> Self::Lanes<L>;
}

/// Normal variates (Xoshiro256++ and the ziggurat).
pub(super) struct Normal;

impl SourceKind for Normal {
    type Lanes<const L: usize> = XoshiroLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> XoshiroLanes<L> {
        XoshiroLanes::new(seed, first)
    }
}

/// Three-point increments.
pub(super) struct ThreePoint;

impl SourceKind for ThreePoint {
    type Lanes<const L: usize> = ThreePointLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> ThreePointLanes<L> {
        ThreePointLanes::new(seed, first)
    }
}

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
/// Steps of variates a [`ReplayedLanes`] holds before it starts over: 51 time units
/// at the bench's `dt = 0.05`, over ten relaxation times of its model, so the cycled
/// forcing drives the paths much as fresh noise would: at the bench's single-core
/// setting, 0.366 impacts per unit time against 0.367 with fresh variates, mean
/// energy 0.515 +- 0.019 against 0.511 +- 0.004.
pub(super) const REPLAY_STEPS: usize = 1024;

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
/// Normal variates drawn in advance from the paths' own streams and then replayed
/// in a cycle: the increments of a timing-only run that measures what a path-step
/// costs beyond drawing its variate (`vibro bench`). Its statistics are not those of
/// the model and are never printed.
pub(crate) struct ReplayedLanes<const L: usize> {
    table: Vec<[f64; L]>,
    next: usize,
}

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
impl<const L: usize> ReplayedLanes<L> {
    /// [`REPLAY_STEPS`] steps of the variates of paths `first .. first + L`.
    fn new(seed: u64, first: u64) -> Self {
        let gauss = Ziggurat::new();
        let mut rngs = XoshiroLanes::<L>::new(seed, first);
        let table = (0..REPLAY_STEPS)
            .map(|_| {
                let mut row = [0.0; L];
                rngs.fill(&gauss, &mut row);
                row
            })
            .collect();
        ReplayedLanes { table, next: 0 }
    }
}

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
impl<const L: usize> IncrementLanes<L> for ReplayedLanes<L> {
    #[inline(always)]
    fn fill(&mut self, _gauss: &Ziggurat, out: &mut [f64; L]) {
        // A copy from the table (256 KiB at 32 lanes: in the L2 cache), read in order.
        *out = self.table[self.next];
        self.next = (self.next + 1) % REPLAY_STEPS;
    }
}

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
/// Replayed variates (timing only).
pub(super) struct Replayed;

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
impl SourceKind for Replayed {
    type Lanes<const L: usize> = ReplayedLanes<L>;
    fn group<const L: usize>(seed: u64, first: u64) -> ReplayedLanes<L> {
        ReplayedLanes::new(seed, first)
    }
}

#[cfg_attr(not(feature = "probes"), allow(dead_code))]
/// The per-lane sum of `rounds` fills of `source`: the loop of the floor, shared by
/// every build of it.
#[inline(always)]
pub(crate) fn sum_fills<R: IncrementLanes<L>, const L: usize>(
    gauss: &Ziggurat,
    source: &mut R,
    rounds: u64,
) -> [f64; L] {
    let mut xi = [0.0; L];
    let mut sum = [0.0; L];
    for _ in 0..rounds {
        source.fill(gauss, &mut xi);
        for (s, z) in sum.iter_mut().zip(xi) {
            *s += z;
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::{ReplayedLanes, REPLAY_STEPS};
    use vibro_core::sim::{IncrementLanes, XoshiroLanes, Ziggurat};

    #[test]
    fn replayed_variates_are_the_streams_own_in_a_cycle() {
        let gauss = Ziggurat::new();
        let mut fresh = XoshiroLanes::<8>::new(7, 40);
        let mut replayed = ReplayedLanes::<8>::new(7, 40);
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        let mut first = [0.0; 8];
        for step in 0..REPLAY_STEPS {
            fresh.fill(&gauss, &mut a);
            replayed.fill(&gauss, &mut b);
            assert_eq!(a, b, "step {step}");
            if step == 0 {
                first = b;
            }
        }
        // Then it starts over, where fresh draws go on.
        replayed.fill(&gauss, &mut b);
        fresh.fill(&gauss, &mut a);
        assert_eq!(b, first);
        assert_ne!(a, first);
    }
}
