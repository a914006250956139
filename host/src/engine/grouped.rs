//! A run made of consecutive path slices, merged into exactly the whole run (as `vibro
//! merge` does), with each histogram bin's standard error from the spread of the slices:
//! the per-bin error bars of `vibro figure`, of `vibro simulate --format csv` and the
//! Monte Carlo's L1 floor in `vibro compare`.

use crate::engine::EngineError;
use crate::engine::{self, Ensemble, EnsembleSpec, MAX_BINS};
use vibro_core::sim::Histogram;

/// Slices of the runs whose bins get standard errors (7 degrees of freedom: each error
/// is known to about 27 %).
pub const GROUPS: u64 = 8;

/// Selects one histogram of a run.
pub type Pick = fn(&Ensemble) -> &Histogram<MAX_BINS>;

/// The whole run and its slices.
pub struct Grouped {
    /// The merged run: bit for bit the run of the whole path range.
    pub run: Ensemble,
    /// The slices, in path order.
    pub slices: Vec<Ensemble>,
}

/// Runs `spec` as `groups` contiguous slices of nearly equal size (fewer when there are
/// fewer paths) and merges them.
///
/// # Errors
/// As [`engine::run`].
pub fn run_grouped(
    spec: &EnsembleSpec,
    groups: u64,
    threads: usize,
    observing: engine::Observing,
) -> Result<Grouped, EngineError> {
    let (start, end) = spec.path_range;
    let count = groups.clamp(1, (end - start).max(1));
    let bound = |g: u64| start + (end - start) * g / count;
    let mut slices = Vec::new();
    for g in 0..count {
        let mut slice = spec.clone();
        slice.path_range = (bound(g), bound(g + 1));
        slices.push(engine::run_observing(&slice, threads, observing)?);
    }
    let mut run = slices[0].clone();
    for s in &slices[1..] {
        run.append(s)?;
    }
    Ok(Grouped { run, slices })
}

/// The standard error of a pooled share `sum c_g / sum n_g` from groups of counts `c_g`
/// out of `n_g` (the ratio estimator: for equal `n_g` the plain standard error of the
/// mean of the groups' shares). `None` with fewer than two groups.
pub fn share_stderr(parts: &[(f64, f64)]) -> Option<f64> {
    let g = parts.len() as f64;
    let (c, n): (f64, f64) = parts
        .iter()
        .fold((0.0, 0.0), |(c, n), p| (c + p.0, n + p.1));
    if parts.len() < 2 || n <= 0.0 {
        return None;
    }
    let share = c / n;
    let spread: f64 = parts
        .iter()
        .map(|&(ci, ni)| (ci - share * ni).powi(2))
        .sum();
    Some((g / (g - 1.0) * spread).sqrt() / n)
}

impl Grouped {
    /// A run without slices: its bins have no standard errors.
    pub fn whole(run: Ensemble) -> Self {
        Grouped {
            run,
            slices: Vec::new(),
        }
    }

    /// The standard error of each bin's density of the histogram `pick` selects.
    pub fn bin_stderr(&self, pick: impl Fn(&Ensemble) -> &Histogram<MAX_BINS>) -> Vec<f64> {
        let whole = pick(&self.run);
        (0..whole.bins())
            .map(|i| {
                let parts: Vec<(f64, f64)> = self
                    .slices
                    .iter()
                    .map(|s| (pick(s).count(i) as f64, pick(s).total() as f64))
                    .collect();
                let width = whole.edge(i + 1) - whole.edge(i);
                share_stderr(&parts).map_or(f64::NAN, |se| se / width)
            })
            .collect()
    }
}

/// The L1 distance that noise alone puts between `hist` and the law it samples:
/// `sum_i sqrt(2 / pi) se_i`, the mean absolute value of each bin's normal error (`se_i`:
/// the standard error of its share, `stderr` times the bin width, from
/// [`Grouped::bin_stderr`]). `None` where a bin has no standard error.
pub fn l1_floor(hist: &Histogram<MAX_BINS>, stderr: &[f64]) -> Option<f64> {
    let mut floor = 0.0;
    for (i, &se) in stderr.iter().enumerate() {
        if !se.is_finite() {
            return None;
        }
        floor += (2.0 / core::f64::consts::PI).sqrt() * se * (hist.edge(i + 1) - hist.edge(i));
    }
    Some(floor)
}

#[cfg(test)]
mod tests {
    use super::share_stderr;

    /// Equal groups: the plain standard error of the mean of the shares. Shares 0.1,
    /// 0.2, 0.3 of 10 each: mean 0.2, sample variance 0.01, se sqrt(0.01 / 3).
    #[test]
    fn the_ratio_estimator_is_the_plain_one_for_equal_groups() {
        let se = share_stderr(&[(1.0, 10.0), (2.0, 10.0), (3.0, 10.0)]).unwrap();
        assert!((se - (0.01f64 / 3.0).sqrt()).abs() < 1e-15, "{se}");
        assert_eq!(share_stderr(&[(1.0, 10.0)]), None);
        // Unequal groups with one share: no spread at all.
        assert_eq!(share_stderr(&[(1.0, 10.0), (3.0, 30.0)]), Some(0.0));
    }
}
