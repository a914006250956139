//! Fixed-capacity histograms with integer counts (one- and two-dimensional), so that
//! merging parts in any order gives the same counts. No allocation; capacities are
//! const generics.

use crate::error::Error;
use crate::param::Param;

/// A histogram of at most `N` equal bins on `[lo, hi)`, with under- and overflow counts.
#[derive(Debug, Clone)]
pub struct Histogram<const N: usize> {
    lo: f64,
    hi: f64,
    bins: usize,
    scale: f64,
    /// Each bin's count kept in [`SPREAD`] parts, lane `k` of a push adding to part
    /// `k % SPREAD`: neighbouring lanes often land in the same bin, and one increment
    /// of a count right after another would wait for the other's store
    /// (docs/performance.md). A bin's count is the sum of its parts.
    counts: [[u64; SPREAD]; N],
    below: u64,
    above: u64,
}

/// Parts per bin count of a [`Histogram`].
const SPREAD: usize = 4;

/// Equal when the bins and every count are (however the counts are split into parts).
impl<const N: usize> PartialEq for Histogram<N> {
    fn eq(&self, other: &Self) -> bool {
        (
            self.lo, self.hi, self.bins, self.scale, self.below, self.above,
        ) == (
            other.lo,
            other.hi,
            other.bins,
            other.scale,
            other.below,
            other.above,
        ) && self.counts().eq(other.counts())
    }
}

fn check_range(lo: f64, hi: f64, bins: usize, capacity: usize, param: Param) -> Result<(), Error> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::NonFinite { param });
    }
    if hi <= lo {
        return Err(Error::OutOfRange {
            param,
            allowed: "a range with hi > lo",
        });
    }
    if bins == 0 || bins > capacity {
        return Err(Error::OutOfRange {
            param: Param::Bins,
            allowed: "1 to the histogram's capacity",
        });
    }
    Ok(())
}

impl<const N: usize> Histogram<N> {
    /// `bins` bins (at most `N`) on `[lo, hi)`.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for an empty range or a bin count of 0 or above `N`.
    pub fn new(lo: f64, hi: f64, bins: usize) -> Result<Self, Error> {
        check_range(lo, hi, bins, N, Param::Range)?;
        Ok(Histogram {
            lo,
            hi,
            bins,
            scale: bins as f64 / (hi - lo),
            counts: [[0; SPREAD]; N],
            below: 0,
            above: 0,
        })
    }

    /// A histogram with given counts (for merging results read back from files).
    ///
    /// # Errors
    /// As [`Histogram::new`], with `counts.len()` as the bin count.
    pub fn from_counts(
        lo: f64,
        hi: f64,
        counts: &[u64],
        below: u64,
        above: u64,
    ) -> Result<Self, Error> {
        let mut h = Self::new(lo, hi, counts.len())?;
        for (parts, &count) in h.counts.iter_mut().zip(counts) {
            parts[0] = count;
        }
        h.below = below;
        h.above = above;
        Ok(h)
    }

    /// Counts every value of `xs` (the one binning rule; [`Histogram::push`] is its
    /// one-lane case): the bin indices of all lanes first, in a form that vectorises,
    /// then the counts. Values below `lo` count as underflow, at or above `hi` (and
    /// NaN) as overflow.
    #[inline(always)]
    pub fn push_lanes<const L: usize>(&mut self, xs: &[f64; L]) {
        // 2^52: adding it rounds a value in [0, 2^51) to an integer, exactly.
        const MAGIC: f64 = 4_503_599_627_370_496.0;
        let last = self.bins as u64 - 1;
        let mut bins = [0u64; L];
        let mut inside = [0u64; L];
        let (mut below, mut above) = (0, 0);
        for k in 0..L {
            // Masks rather than `&&` and `if`, and the floor by exact float operations
            // rather than a (saturating, scalar) `as` conversion, so that the lanes
            // vectorise. NaN: neither test holds, so it counts as overflow.
            let x = xs[k];
            let in_range = (x >= self.lo) & (x < self.hi);
            let mask = u64::from(in_range).wrapping_neg();
            // In [0, bins] inside the range (0 outside, where it is not used).
            let t = f64::from_bits(((x - self.lo) * self.scale).to_bits() & mask);
            let nearest = (t + MAGIC) - MAGIC;
            let above_t = u64::from(nearest > t).wrapping_neg();
            let floor = nearest - f64::from_bits(1.0f64.to_bits() & above_t);
            bins[k] = ((floor + MAGIC).to_bits() - MAGIC.to_bits()).min(last);
            inside[k] = u64::from(in_range);
            let under = x < self.lo;
            below += u64::from(under);
            above += u64::from(!in_range & !under);
        }
        // Without branches: a lane outside the range adds 0 to bin 0.
        for k in 0..L {
            self.counts[bins[k] as usize][k % SPREAD] += inside[k];
        }
        self.below += below;
        self.above += above;
    }

    /// Counts `x` (NaN counts as overflow, so it is never lost silently).
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.push_lanes(&[x]);
    }

    /// Adds another histogram with the same bins.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] when the bins differ.
    pub fn merge(&mut self, other: &Self) -> Result<(), Error> {
        if (self.lo, self.hi, self.bins) != (other.lo, other.hi, other.bins) {
            return Err(Error::OutOfRange {
                param: Param::Range,
                allowed: "the same bins in both histograms",
            });
        }
        for (a, b) in self.counts[..self.bins]
            .iter_mut()
            .zip(&other.counts[..other.bins])
        {
            for (part, other_part) in a.iter_mut().zip(b) {
                *part += other_part;
            }
        }
        self.below += other.below;
        self.above += other.above;
        Ok(())
    }

    /// The counts of the bins in use, in order.
    pub fn counts(&self) -> impl ExactSizeIterator<Item = u64> + '_ {
        self.counts[..self.bins]
            .iter()
            .map(|parts| parts.iter().sum())
    }

    /// The count of bin `i` (0 past the bins in use).
    pub fn count(&self, i: usize) -> u64 {
        if i < self.bins {
            self.counts[i].iter().sum()
        } else {
            0
        }
    }

    /// Counts below `lo` and at or above `hi`.
    pub fn outside(&self) -> (u64, u64) {
        (self.below, self.above)
    }

    /// Every sample counted, inside or outside the range.
    pub fn total(&self) -> u64 {
        self.counts().sum::<u64>() + self.below + self.above
    }

    /// Bin edges: `bins + 1` values.
    pub fn edge(&self, i: usize) -> f64 {
        self.lo + (self.hi - self.lo) * i as f64 / self.bins as f64
    }

    /// Number of bins in use.
    pub fn bins(&self) -> usize {
        self.bins
    }

    /// Density estimate of bin `i`: its share of *all* samples over its width.
    pub fn density(&self, i: usize) -> f64 {
        let total = self.total();
        if total == 0 {
            return 0.0;
        }
        self.count(i) as f64 * self.scale / total as f64
    }
}

/// A two-dimensional histogram of at most `NX` by `NY` bins.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram2<const NX: usize, const NY: usize> {
    x: (f64, f64, usize, f64),
    y: (f64, f64, usize, f64),
    counts: [[u64; NY]; NX],
    outside: u64,
}

impl<const NX: usize, const NY: usize> Histogram2<NX, NY> {
    /// `bx` by `by` bins on `[x0, x1) x [y0, y1)`.
    ///
    /// # Errors
    /// As [`Histogram::new`].
    pub fn new(x0: f64, x1: f64, bx: usize, y0: f64, y1: f64, by: usize) -> Result<Self, Error> {
        check_range(x0, x1, bx, NX, Param::Range)?;
        check_range(y0, y1, by, NY, Param::Range)?;
        Ok(Histogram2 {
            x: (x0, x1, bx, bx as f64 / (x1 - x0)),
            y: (y0, y1, by, by as f64 / (y1 - y0)),
            counts: [[0; NY]; NX],
            outside: 0,
        })
    }

    /// A histogram with given counts, row `i` holding the counts along y at x bin `i`.
    ///
    /// # Errors
    /// As [`Histogram2::new`]; ragged rows are out of range.
    pub fn from_counts<'a, I>(
        x0: f64,
        x1: f64,
        y0: f64,
        y1: f64,
        rows: I,
        by: usize,
        outside: u64,
    ) -> Result<Self, Error>
    where
        I: ExactSizeIterator<Item = &'a [u64]>,
    {
        let mut h = Self::new(x0, x1, rows.len(), y0, y1, by)?;
        for (i, row) in rows.enumerate() {
            if row.len() != by {
                return Err(Error::OutOfRange {
                    param: Param::Range,
                    allowed: "rows of equal length",
                });
            }
            h.counts[i][..by].copy_from_slice(row);
        }
        h.outside = outside;
        Ok(h)
    }

    /// Counts the point `(x, y)`.
    #[inline]
    pub fn push(&mut self, x: f64, y: f64) {
        let (x0, x1, bx, sx) = self.x;
        let (y0, y1, by, sy) = self.y;
        if x >= x0 && x < x1 && y >= y0 && y < y1 {
            let i = (((x - x0) * sx) as usize).min(bx - 1);
            let j = (((y - y0) * sy) as usize).min(by - 1);
            self.counts[i][j] += 1;
        } else {
            self.outside += 1;
        }
    }

    /// Adds another histogram with the same bins.
    ///
    /// # Errors
    /// [`Error::OutOfRange`] when the bins differ.
    pub fn merge(&mut self, other: &Self) -> Result<(), Error> {
        if self.x != other.x || self.y != other.y {
            return Err(Error::OutOfRange {
                param: Param::Range,
                allowed: "the same bins in both histograms",
            });
        }
        for (row, other_row) in self.counts.iter_mut().zip(&other.counts) {
            for (a, b) in row.iter_mut().zip(other_row) {
                *a += b;
            }
        }
        self.outside += other.outside;
        Ok(())
    }

    /// Bins in use along x and y.
    pub fn shape(&self) -> (usize, usize) {
        (self.x.2, self.y.2)
    }

    /// Count of bin `(i, j)`.
    pub fn count(&self, i: usize, j: usize) -> u64 {
        self.counts[i][j]
    }

    /// Samples outside the range.
    pub fn outside(&self) -> u64 {
        self.outside
    }

    /// Every sample counted.
    pub fn total(&self) -> u64 {
        let (bx, by) = self.shape();
        self.counts[..bx]
            .iter()
            .map(|r| r[..by].iter().sum::<u64>())
            .sum::<u64>()
            + self.outside
    }

    /// Density of bin `(i, j)` over all samples.
    pub fn density(&self, i: usize, j: usize) -> f64 {
        let total = self.total();
        if total == 0 {
            return 0.0;
        }
        self.counts[i][j] as f64 * self.x.3 * self.y.3 / total as f64
    }

    /// Edge `i` along x (`0..=bx`) and along y.
    pub fn edges(&self, i: usize, j: usize) -> (f64, f64) {
        let (x0, x1, bx, _) = self.x;
        let (y0, y1, by, _) = self.y;
        (
            x0 + (x1 - x0) * i as f64 / bx as f64,
            y0 + (y1 - y0) * j as f64 / by as f64,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::Histogram;

    #[test]
    fn counts_split_into_parts_read_and_compare_as_one() {
        // 32 lanes in three bins (and one lane outside): the parts of a bin add up.
        let mut lanes = [0.05; 32];
        for (k, lane) in lanes.iter_mut().enumerate() {
            *lane = match k % 5 {
                0 | 1 => 0.05,
                2 | 3 => 0.55,
                _ => 0.95,
            };
        }
        lanes[31] = 2.0;
        let mut h = Histogram::<10>::new(0.0, 1.0, 10).unwrap();
        h.push_lanes(&lanes);
        let mut counts = [0u64; 10];
        for &x in &lanes[..31] {
            counts[(x * 10.0) as usize] += 1;
        }
        assert!(h.counts().eq(counts.iter().copied()));
        assert_eq!(
            (h.count(0), h.count(5), h.count(9), h.count(10)),
            (13, 12, 6, 0)
        );
        assert_eq!((h.outside(), h.total()), ((0, 1), 32));
        // The same counts pushed one lane at a time, or read back from a file, land in
        // other parts, and still compare equal; merging adds bin by bin.
        let mut one_by_one = Histogram::<10>::new(0.0, 1.0, 10).unwrap();
        for &x in &lanes {
            one_by_one.push(x);
        }
        let from_file = Histogram::<10>::from_counts(0.0, 1.0, &counts, 0, 1).unwrap();
        assert_eq!(h, one_by_one);
        assert_eq!(h, from_file);
        let mut twice = h.clone();
        twice.merge(&from_file).unwrap();
        assert!(twice.counts().eq(counts.iter().map(|c| 2 * c)));
        assert_ne!(twice, h);
    }

    /// The binning rule as first written, with a saturating `as` conversion: the lane
    /// form's exact floor must count every value in the same place.
    fn reference_bin(h: &Histogram<1000>, x: f64) -> Option<usize> {
        if x >= h.lo && x < h.hi {
            Some(((((x - h.lo) * h.scale) as i32) as usize).min(h.bins - 1))
        } else {
            None
        }
    }

    #[test]
    fn lane_binning_matches_the_truncating_rule() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for (lo, hi, bins) in [
            (0.0, 1.0, 10),
            (-3.5, 2.25, 1000),
            (0.0, 8.0e-3, 7),
            (1e6, 1e6 + 1.0, 999),
        ] {
            let mut h = Histogram::<1000>::new(lo, hi, bins).unwrap();
            let mut expected = [0u64; 1000];
            let (mut below, mut above) = (0, 0);
            let width = (hi - lo) / bins as f64;
            let edges = (0..=bins).flat_map(|i| {
                let e = lo + i as f64 * width;
                [e, e.next_down(), e.next_up()]
            });
            let specials = [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                lo,
                hi,
                -0.0,
                f64::MAX,
            ];
            let spread = (0..20_000).map(|_| lo - width + uniform() * (hi - lo + 2.0 * width));
            let mut values = edges.chain(specials).chain(spread).peekable();
            while values.peek().is_some() {
                let mut lanes = [f64::NAN; 8];
                for (lane, x) in lanes.iter_mut().zip(&mut values) {
                    *lane = x;
                }
                h.push_lanes(&lanes);
                for &x in &lanes {
                    match reference_bin(&h, x) {
                        Some(bin) => expected[bin] += 1,
                        None if x < lo => below += 1,
                        None => above += 1,
                    }
                }
            }
            assert!(
                h.counts().eq(expected[..bins].iter().copied()),
                "[{lo}, {hi}) in {bins} bins"
            );
            assert_eq!(h.outside(), (below, above));
        }
    }
}
