//! Impacts counted by speed: the rate of impacts faster than each of a ladder of
//! speeds, kept per path, and the impact-speed density between the rungs
//! (docs/theory.md, section 7, "Slow impacts"). At small `r` most impacts are very slow
//! (the density of incoming speeds grows like `u^(theta - 2)` toward 0), so the total
//! count depends on the step and on the chatter threshold; the rate of impacts faster
//! than a fixed speed converges.

use crate::engine::EngineError;
use crate::engine::{Ensemble, PathTable, WithError};
use vibro_core::sim::energy_scale;
use vibro_core::Params;

/// Most speeds of one ladder.
pub const MAX_IMPACT_SPEEDS: usize = 32;

/// Lanes of the widest lockstep group a ladder counts for.
const MAX_LANES: usize = 64;

/// The default ladder, in units of the velocity scale [`velocity_scale`]: from the
/// slow impacts that only a fine step resolves to the fastest few.
pub const DEFAULT_FRACTIONS: [f64; 8] = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0];

/// The velocity scale of the default ladder: `sqrt(f_e^2 / (2 b_e + 4 sqrt(a) (1 - r) /
/// pi))`, the square root of the energy scale of the linear oscillator with the same
/// `a, b, f, r` (the r.m.s. velocity of the Gibbs law at `r = 1`).
pub fn velocity_scale(params: &Params) -> Result<f64, EngineError> {
    Ok(energy_scale(params)?.sqrt())
}

/// The default ladder of `params`, [`DEFAULT_FRACTIONS`] of its velocity scale
/// rounded to three significant digits (so that the JSON reads as typed); none for a
/// scene without a stop.
pub fn default_speeds(params: &Params) -> Result<Vec<f64>, EngineError> {
    let scale = velocity_scale(params)?;
    if params.stops().shape() == vibro_core::model::Shape::Free {
        return Ok(Vec::new());
    }
    Ok(DEFAULT_FRACTIONS
        .iter()
        .map(|&f| round3(f * scale))
        .collect())
}

/// Half the velocity scale as it stands in the default ladder: the speed above which
/// the validity map compares rates.
pub fn half_scale_speed(params: &Params) -> Result<f64, EngineError> {
    Ok(round3(0.5 * velocity_scale(params)?))
}

fn round3(x: f64) -> f64 {
    super::round_significant(x, 3)
}

/// Checks a ladder: at most [`MAX_IMPACT_SPEEDS`] finite positive speeds, strictly
/// increasing (none: a run that counts no rate above a speed).
pub fn check_speeds(speeds: &[f64]) -> Result<(), EngineError> {
    let bad = |why: &str| EngineError::invalid(vibro_core::Param::ImpactSpeeds, why);
    if speeds.len() > MAX_IMPACT_SPEEDS {
        return Err(bad(&format!(
            "needs at most {MAX_IMPACT_SPEEDS} speeds, got {}",
            speeds.len()
        )));
    }
    if let Some(s) = speeds.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
        return Err(bad(&format!("must be finite and positive, got {s}")));
    }
    if speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad("must be strictly increasing"));
    }
    Ok(())
}

/// The speed a step of `dt` cannot resolve below: `f_e sqrt(dt)`, what the noise
/// changes the velocity by in one step. An impact much slower than this is a bounce
/// the scheme sees or misses by chance of where its steps fall.
pub fn resolved_speed(params: &Params, dt: f64) -> f64 {
    params.f_eff() * dt.sqrt()
}

/// How many times [`resolved_speed`] a speed must be for the rate above it to be
/// resolved: below it the splitting scheme's rate above `u` is biased high by the
/// bounces a step merges, from it on within its standard error (measured against the
/// exact law: docs/theory.md, section 7).
pub const RESOLVED_MULTIPLE: f64 = 4.0;

/// True when a run at step `dt` resolves the impacts faster than `speed`.
pub fn is_resolved(speed: f64, params: &Params, dt: f64) -> bool {
    speed >= RESOLVED_MULTIPLE * resolved_speed(params, dt)
}

/// The mark of a speed the step does not resolve in the text outputs: `*`, else nothing.
pub fn unresolved_mark(speed: f64, params: &Params, dt: f64) -> &'static str {
    if is_resolved(speed, params, dt) {
        ""
    } else {
        "*"
    }
}

/// Per-lane counts of impacts faster than each speed of a ladder, for one lockstep
/// group at a time: [`SpeedLadder::take`] hands them to the group's paths.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedLadder {
    speeds: Vec<f64>,
    lanes: Vec<[u64; MAX_IMPACT_SPEEDS]>,
}

impl SpeedLadder {
    /// Counters for the ladder `speeds` (checked by [`check_speeds`]).
    pub fn new(speeds: &[f64]) -> Self {
        SpeedLadder {
            speeds: speeds.to_vec(),
            lanes: vec![[0; MAX_IMPACT_SPEEDS]; MAX_LANES],
        }
    }

    /// Counts an impact of `lane` with incoming speed `speed` on every rung below it.
    #[inline]
    pub fn count(&mut self, lane: usize, speed: f64) {
        let counts = &mut self.lanes[lane % MAX_LANES];
        for (count, &u) in counts.iter_mut().zip(&self.speeds) {
            *count += u64::from(speed > u);
        }
    }

    /// The counts of the first `lanes` lanes, one row per lane with one count per
    /// speed, and every counter back to zero.
    pub fn take(&mut self, lanes: usize) -> Vec<Vec<u64>> {
        let k = self.speeds.len();
        let rows = self.lanes[..lanes]
            .iter()
            .map(|c| c[..k].to_vec())
            .collect();
        self.lanes
            .iter_mut()
            .for_each(|c| *c = [0; MAX_IMPACT_SPEEDS]);
        rows
    }
}

/// The impact-speed density between successive `speeds` (impacts per unit time and unit
/// speed) from the rates above them; `None` where either rate is missing (an exact rate
/// that did not converge).
pub fn density_between(speeds: &[f64], rates: &[Option<f64>]) -> Vec<Option<f64>> {
    (1..speeds.len().min(rates.len()))
        .map(|k| Some((rates[k - 1]? - rates[k]?) / (speeds[k] - speeds[k - 1])))
        .collect()
}

/// One bin of the impact-speed density: impacts per unit time and unit speed with
/// incoming speeds in `[lo, hi)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateBin {
    /// Lower edge.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Impacts per unit time per unit speed, with its standard error over paths.
    pub density: WithError,
}

impl Ensemble {
    /// Impacts per unit time faster than each speed of the ladder, with standard errors
    /// from the spread of the paths.
    pub fn rates_above(&self) -> Vec<WithError> {
        let t = self.sampled_time();
        (0..self.spec.impact_speeds.len())
            .map(|k| per_path(&self.paths, |row| row[k] as f64 / t))
            .collect()
    }

    /// The impact-speed density between successive speeds of the ladder (impacts per
    /// unit time per unit speed); the rate above the last speed is the open top bin,
    /// [`Ensemble::rates_above`]'s last entry.
    pub fn speed_density(&self) -> Vec<RateBin> {
        let t = self.sampled_time();
        let speeds = &self.spec.impact_speeds;
        (1..speeds.len())
            .map(|k| {
                let (lo, hi) = (speeds[k - 1], speeds[k]);
                let width = hi - lo;
                RateBin {
                    lo,
                    hi,
                    density: per_path(&self.paths, |row| {
                        (row[k - 1] - row[k]) as f64 / (t * width)
                    }),
                }
            })
            .collect()
    }
}

fn per_path(paths: &PathTable, value: impl Fn(&[u64]) -> f64 + Clone) -> WithError {
    PathTable::estimate(paths.impacts_above.iter().map(move |row| value(row)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ladder_counts_each_lane_on_the_rungs_below_its_speed() {
        let mut ladder = SpeedLadder::new(&[0.1, 0.5]);
        ladder.count(0, 0.05);
        ladder.count(0, 0.3);
        ladder.count(2, 0.7);
        assert_eq!(ladder.take(3), vec![vec![1, 0], vec![0, 0], vec![1, 1]]);
        assert_eq!(ladder.take(1), vec![vec![0, 0]]);
    }

    /// Rates 1.0 above 0.1 and 0.75 above 0.2: 2.5 impacts per unit time and speed
    /// between them; none beyond a missing rate.
    #[test]
    fn the_density_between_speeds_is_the_rate_difference_over_the_width() {
        let d = density_between(&[0.1, 0.2, 0.4], &[Some(1.0), Some(0.75), None]);
        assert_eq!(d.len(), 2);
        assert!((d[0].unwrap() - 2.5).abs() < 1e-12, "{d:?}");
        assert_eq!(d[1], None);
    }

    #[test]
    fn bad_ladders_are_refused_by_name() {
        assert!(check_speeds(&[0.1, 0.2]).is_ok() && check_speeds(&[]).is_ok());
        for bad in [vec![0.2, 0.1], vec![0.0], vec![f64::NAN]] {
            let e = check_speeds(&bad).unwrap_err();
            assert!(
                matches!(
                    e,
                    EngineError::Invalid {
                        param: vibro_core::Param::ImpactSpeeds,
                        ..
                    }
                ),
                "{e}"
            );
        }
        assert!(check_speeds(&[1.0; 33]).is_err());
    }

    #[test]
    fn default_speeds_read_as_typed() {
        assert_eq!(round3(0.0070710678), 0.00707);
        assert_eq!(round3(123.456), 123.0);
    }
}
