//! The impacts of a lockstep step, kept without branches on the lanes hit.

use super::impact::MAX_STEP_IMPACTS;

/// Room for the incoming speeds of a [`LaneTally`]: enough for the
/// `MAX_STEP_IMPACTS L <= 256` impacts one step of 64 lanes can add above the drain
/// threshold, and for an explicit-SIMD step's full-register stores past the last speed.
pub const TALLY_SPEEDS: usize = 512;
/// The slack past the buffered speeds that an explicit-SIMD step may write into
/// (one register of eight).
#[doc(hidden)]
pub const TALLY_SLACK: usize = 8;

/// Where a lockstep step puts its impacts: a [`LaneTally`] keeps them, a [`NoTally`]
/// (for runs that output no impact statistic) drops them, so that such a run does no
/// impact bookkeeping at all (its impact physics is unchanged). Chosen at compile time
/// by the run's observer ([`Observer::Tally`](super::Observer::Tally)).
pub trait ImpactTally<const L: usize>: Default {
    /// Whether it keeps anything: a step skips its impact bookkeeping where not.
    const KEEPS: bool;
    /// Records an impact of lane `k` with incoming speed `speed`.
    fn record(&mut self, k: usize, speed: f64, stuck: bool);
    /// True when the next step might not find room for its speeds: drain first.
    fn needs_drain(&self) -> bool;
    /// Hands every buffered `(lane, speed)` to `f` and empties the buffer.
    fn drain(&mut self, f: impl FnMut(usize, f64));
    /// Forgets every impact (counts and speeds): for the end of the burn-in.
    fn reset(&mut self);
    /// Impacts of each lane since the counts were last reset (zero for a
    /// [`NoTally`]).
    fn impacts(&self) -> [u64; L];
    /// Of those, impacts that left the lane at rest (the [`Chatter`](super::Chatter)
    /// rule).
    fn sticks(&self) -> [u64; L];
    /// Every part of the tally, for an explicit-SIMD build of the splitting step (the
    /// host's AVX-512 kernel), which must keep them exactly as `Splitting::step_lanes`
    /// does; `None` where nothing is kept. Not an API for anything else.
    #[doc(hidden)]
    fn kernel_view(&mut self) -> Option<KernelTally<'_, L>>;
}

/// Keeps no impacts: every record is dropped and the counts read zero.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NoTally;

impl<const L: usize> ImpactTally<L> for NoTally {
    const KEEPS: bool = false;
    #[inline(always)]
    fn record(&mut self, _: usize, _: f64, _: bool) {}
    #[inline(always)]
    fn needs_drain(&self) -> bool {
        false
    }
    #[inline(always)]
    fn drain(&mut self, _: impl FnMut(usize, f64)) {}
    #[inline(always)]
    fn reset(&mut self) {}
    fn impacts(&self) -> [u64; L] {
        [0; L]
    }
    fn sticks(&self) -> [u64; L] {
        [0; L]
    }
    #[inline(always)]
    fn kernel_view(&mut self) -> Option<KernelTally<'_, L>> {
        None
    }
}

/// The impacts of `L` lanes, kept by [`Scheme::step_lanes`](super::Scheme::step_lanes)
/// without branches on the lanes hit: counts per lane and a buffer of incoming speeds, each with its lane (of
/// all lanes, in no particular order), that the caller empties into its observer
/// every so often
/// ([`ImpactTally::needs_drain`]). A branch per hit lane, taken at random, would throw
/// away the work the processor has in flight on the other lanes.
#[derive(Debug, Clone, PartialEq)]
pub struct LaneTally<const L: usize> {
    /// Impacts of each lane since the counts were last reset.
    impacts: [u64; L],
    /// Of those, impacts that left the lane at rest (the [`Chatter`](super::Chatter) rule).
    sticks: [u64; L],
    speeds: [f64; TALLY_SPEEDS],
    /// The lane of each buffered speed (per-path impact statistics need it).
    lanes: [u64; TALLY_SPEEDS],
    len: usize,
}

impl<const L: usize> Default for LaneTally<L> {
    fn default() -> Self {
        LaneTally {
            impacts: [0; L],
            sticks: [0; L],
            speeds: [0.0; TALLY_SPEEDS],
            lanes: [0; TALLY_SPEEDS],
            len: 0,
        }
    }
}

impl<const L: usize> ImpactTally<L> for LaneTally<L> {
    const KEEPS: bool = true;
    #[inline]
    fn record(&mut self, k: usize, speed: f64, stuck: bool) {
        self.impacts[k % L] += 1;
        self.sticks[k % L] += u64::from(stuck);
        // The caller drains before the buffer can fill; a full one keeps the count
        // and drops the speed rather than panic.
        if let (Some(slot), Some(lane)) =
            (self.speeds.get_mut(self.len), self.lanes.get_mut(self.len))
        {
            *slot = speed;
            *lane = (k % L) as u64;
            self.len += 1;
        }
    }

    #[inline(always)]
    fn needs_drain(&self) -> bool {
        self.len + MAX_STEP_IMPACTS * L + TALLY_SLACK > TALLY_SPEEDS
    }

    fn drain(&mut self, mut f: impl FnMut(usize, f64)) {
        let len = self.len.min(TALLY_SPEEDS);
        // Explicit-SIMD steps buffer the incoming velocities (negative); |v| is the speed.
        // A lane index out of range (never written by a correct step) is folded in
        // rather than trusted.
        for (&s, &lane) in self.speeds[..len].iter().zip(&self.lanes[..len]) {
            f(lane as usize % L, libm::fabs(s));
        }
        self.len = 0;
    }

    fn reset(&mut self) {
        self.impacts = [0; L];
        self.sticks = [0; L];
        self.len = 0;
    }

    fn impacts(&self) -> [u64; L] {
        self.impacts
    }

    fn sticks(&self) -> [u64; L] {
        self.sticks
    }

    #[inline(always)]
    fn kernel_view(&mut self) -> Option<KernelTally<'_, L>> {
        Some(KernelTally {
            impacts: &mut self.impacts,
            sticks: &mut self.sticks,
            speeds: &mut self.speeds,
            lanes: &mut self.lanes,
            len: &mut self.len,
        })
    }
}

/// A [`LaneTally`] opened for an explicit-SIMD step ([`ImpactTally::kernel_view`]). The
/// step may append incoming speeds or velocities (the sign is dropped on draining)
/// with their lanes, and may write up to [`TALLY_SLACK`] values past the fill, which
/// the next append overwrites.
#[doc(hidden)]
pub struct KernelTally<'a, const L: usize> {
    pub impacts: &'a mut [u64; L],
    pub sticks: &'a mut [u64; L],
    pub speeds: &'a mut [f64; TALLY_SPEEDS],
    pub lanes: &'a mut [u64; TALLY_SPEEDS],
    pub len: &'a mut usize,
}

#[cfg(test)]
mod tests {
    use super::{ImpactTally, LaneTally, NoTally, MAX_STEP_IMPACTS, TALLY_SLACK, TALLY_SPEEDS};

    #[test]
    fn tally_counts_drains_and_never_overflows() {
        let mut tally = LaneTally::<32>::default();
        assert!(!tally.needs_drain());
        tally.record(3, -1.5, false);
        tally.record(3, 0.25, true);
        tally.record(31, 2.0, false);
        assert_eq!(
            (tally.impacts[3], tally.sticks[3], tally.impacts[31]),
            (2, 1, 1)
        );
        let mut seen = [(0, 0.0); 3];
        let mut n = 0;
        tally.drain(|lane, s| {
            seen[n] = (lane, s);
            n += 1;
        });
        // Drained as speeds (the sign of a buffered velocity dropped) with their
        // lanes, in order.
        assert_eq!((n, seen), (3, [(3, 1.5), (3, 0.25), (31, 2.0)]));
        tally.drain(|_, _| panic!("drained twice"));
        // The drain threshold leaves room for a whole step of 32 lanes and the slack:
        // a step may start with up to `room` speeds buffered.
        let room = TALLY_SPEEDS - MAX_STEP_IMPACTS * 32 - TALLY_SLACK + 1;
        for k in 0..room {
            assert!(!tally.needs_drain(), "at {k}");
            tally.record(k, 1.0, false);
        }
        assert!(tally.needs_drain());
        // Recording past the buffer keeps counting and drops speeds, without a panic.
        for k in 0..2 * TALLY_SPEEDS {
            tally.record(k, 1.0, false);
        }
        let mut drained = 0;
        tally.drain(|_, _| drained += 1);
        assert_eq!(drained, TALLY_SPEEDS);
        assert_eq!(
            tally.impacts.iter().sum::<u64>(),
            (3 + room + 2 * TALLY_SPEEDS) as u64
        );
        tally.reset();
        assert_eq!(tally.impacts, [0; 32]);
        assert!(!tally.needs_drain());
    }

    #[test]
    fn no_tally_keeps_nothing() {
        let mut tally = NoTally;
        ImpactTally::<4>::record(&mut tally, 1, 2.0, true);
        assert_eq!(ImpactTally::<4>::impacts(&tally), [0; 4]);
        assert_eq!(ImpactTally::<4>::sticks(&tally), [0; 4]);
        assert!(!ImpactTally::<4>::needs_drain(&tally));
        ImpactTally::<4>::drain(&mut tally, |_, _| panic!("nothing to drain"));
        assert!(ImpactTally::<4>::kernel_view(&mut tally).is_none());
    }
}
