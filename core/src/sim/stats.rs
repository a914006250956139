//! Fixed-capacity streaming statistics: histograms with integer counts and a
//! compensated running sum. No allocation; capacities are const generics.

use crate::error::Error;

/// A histogram of at most `N` equal bins on `[lo, hi)`, with under- and overflow counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Histogram<const N: usize> {
    lo: f64,
    hi: f64,
    bins: usize,
    scale: f64,
    counts: [u64; N],
    below: u64,
    above: u64,
}

fn check_range(
    lo: f64,
    hi: f64,
    bins: usize,
    capacity: usize,
    param: &'static str,
) -> Result<(), Error> {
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
            param: "bins",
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
        check_range(lo, hi, bins, N, "histogram range")?;
        Ok(Histogram {
            lo,
            hi,
            bins,
            scale: bins as f64 / (hi - lo),
            counts: [0; N],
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
        h.counts[..counts.len()].copy_from_slice(counts);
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
        const BELOW: u32 = u32::MAX;
        const ABOVE: u32 = u32::MAX - 1;
        let last = self.bins as u32 - 1;
        let mut index = [0u32; L];
        for (i, &x) in index.iter_mut().zip(xs) {
            // `as` saturates; inside the range the value is in [0, bins]. Masks rather
            // than `&&` and `if`, so that no lane branches (NaN: neither test holds,
            // so it counts as overflow, as in `push`).
            let bin = (((x - self.lo) * self.scale) as i32 as u32).min(last);
            let inside = u32::from((x >= self.lo) & (x < self.hi)).wrapping_neg();
            let below = u32::from(x < self.lo).wrapping_neg();
            let outside = (BELOW & below) | (ABOVE & !below);
            *i = (bin & inside) | (outside & !inside);
        }
        for i in index {
            match i {
                BELOW => self.below += 1,
                ABOVE => self.above += 1,
                bin => self.counts[bin as usize] += 1,
            }
        }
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
                param: "histogram range",
                allowed: "the same bins in both histograms",
            });
        }
        for (a, b) in self.counts[..self.bins]
            .iter_mut()
            .zip(&other.counts[..other.bins])
        {
            *a += b;
        }
        self.below += other.below;
        self.above += other.above;
        Ok(())
    }

    /// The counts of the bins in use.
    pub fn counts(&self) -> &[u64] {
        &self.counts[..self.bins]
    }

    /// Counts below `lo` and at or above `hi`.
    pub fn outside(&self) -> (u64, u64) {
        (self.below, self.above)
    }

    /// Every sample counted, inside or outside the range.
    pub fn total(&self) -> u64 {
        self.counts().iter().sum::<u64>() + self.below + self.above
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
        self.counts[i] as f64 * self.scale / total as f64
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
        check_range(x0, x1, bx, NX, "joint histogram range")?;
        check_range(y0, y1, by, NY, "joint histogram range")?;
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
                    param: "joint histogram range",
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
                param: "joint histogram range",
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

/// A compensated sum: the exact rounding error of every addition (Knuth's branch-free
/// TwoSum, the same carry as Neumaier's ordered form) is accumulated apart, so the
/// error stays near one rounding however many terms (1e10 samples lose no digits).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CompensatedSum {
    sum: f64,
    carry: f64,
}

impl CompensatedSum {
    /// Adds `x`.
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        let x_part = t - self.sum;
        self.carry += (self.sum - (t - x_part)) + (x - x_part);
        self.sum = t;
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.sum + self.carry
    }
}
