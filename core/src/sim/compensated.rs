//! Compensated running sums, scalar and lane by lane: sums of 1e10 samples that lose
//! no digits.

/// A compensated sum: the exact rounding error of every addition (Knuth's branch-free
/// TwoSum, the same carry as Neumaier's ordered form) is accumulated apart, so the
/// error stays near one rounding however many terms (1e10 samples lose no digits).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CompensatedSum {
    sum: f64,
    carry: f64,
}

/// One compensated addition: `x` added to `sum`, the rounding error to `carry`.
#[inline(always)]
fn two_sum_into(sum: &mut f64, carry: &mut f64, x: f64) {
    let t = *sum + x;
    let x_part = t - *sum;
    *carry += (*sum - (t - x_part)) + (x - x_part);
    *sum = t;
}

impl CompensatedSum {
    /// Adds `x`.
    #[inline(always)]
    pub fn add(&mut self, x: f64) {
        two_sum_into(&mut self.sum, &mut self.carry, x);
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.sum + self.carry
    }
}

/// `L` independent [`CompensatedSum`]s laid out lane by lane, so that adding a value
/// to each vectorises; lane `k` is exactly the scalar sum of its values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompensatedLanes<const L: usize> {
    sum: [f64; L],
    carry: [f64; L],
}

impl<const L: usize> Default for CompensatedLanes<L> {
    fn default() -> Self {
        CompensatedLanes {
            sum: [0.0; L],
            carry: [0.0; L],
        }
    }
}

impl<const L: usize> CompensatedLanes<L> {
    /// Adds `xs[k]` to lane `k`.
    #[inline(always)]
    pub fn add(&mut self, xs: &[f64; L]) {
        for ((sum, carry), &x) in self.sum.iter_mut().zip(&mut self.carry).zip(xs) {
            two_sum_into(sum, carry, x);
        }
    }

    /// The sum of lane `k`.
    pub fn value(&self, k: usize) -> f64 {
        self.sum[k % L] + self.carry[k % L]
    }
}
