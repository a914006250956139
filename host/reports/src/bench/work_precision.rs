//! `vibro bench`, speed against error: the total error of `E[H]`, of the total impact
//! rate and of the displacement histogram (its L1 distance) against wall seconds on
//! one core, for each Monte Carlo scheme at each step (a curve over run length), the
//! exact solver over its tolerance, and the averaged theories (one point each).
//!
//! A Monte Carlo run of sampled path-time `T` at step `h` has total error
//! `bias bound + noise(T)`. For the means (`E[H]`, the impact rate) the bias bound is
//! `|bias| + 2 sd(bias)`, the bias from the coupled ladder (splitting) or from
//! independent runs against the exact law (the others, whose biases are large), and
//! `noise(T) = 2 se(T) = 2 s / sqrt(T)` with `s` measured on the bench's independent
//! run at that step. For the L1 distance of `p_X1` the bias bound is the part of the
//! measured distance its noise does not explain plus two of the distance's standard
//! errors, and `noise(T)` the noise's expected L1 norm, scaled as `1 / sqrt(T)` from
//! the run's two halves (see [`super::runs::HistogramError`]). A run's cost is
//! `(T + P burn) / h` path-steps at the scheme's measured single-core rate, with the
//! burn-in of one lockstep group of `P = 32` paths.

use super::reference::{displacement_bins, finest_cells, l1_between, Reference};
use super::runs::Rung;
use super::{Bench, SCHEMES};
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;
use vibro::compare::bin_probabilities;
use vibro::named::Named;
use vibro::Error;
use vibro_core::Statistic;
use vibro_core::{Averaged, LossModel};

/// Sampled path-times of each curve's points.
const PATH_TIMES: [f64; 7] = [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
/// The total errors whose least times the report gives.
const TARGETS: [f64; 2] = [1e-3, 1e-4];
/// Paths whose burn-in every run pays (one lockstep group) and the burn-in per path.
const BURN_PATHS: f64 = 32.0;
const BURN: f64 = 40.0;

/// What a work-precision diagram measures the error of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// `E[H]`, relative.
    MeanEnergy,
    /// The total impact rate, relative.
    ImpactRate,
    /// The L1 distance of the displacement histogram from the exact bin probabilities.
    L1Displacement,
}

impl Measure {
    pub const ALL: [Measure; 3] = [
        Measure::MeanEnergy,
        Measure::ImpactRate,
        Measure::L1Displacement,
    ];

    /// The `quantity` key of bench.json.
    pub fn name(self) -> &'static str {
        match self {
            Measure::MeanEnergy => "mean_energy",
            Measure::ImpactRate => "impact_rate",
            Measure::L1Displacement => "l1_displacement",
        }
    }

    /// What the diagram's y axis shows.
    pub fn axis(self) -> &'static str {
        match self {
            Measure::MeanEnergy => "relative error of E[H]",
            Measure::ImpactRate => "relative error of the impact rate",
            Measure::L1Displacement => "L1 distance of p_X1",
        }
    }

    /// The mean it measures, for the means.
    fn quantity(self) -> Option<Statistic> {
        match self {
            Measure::MeanEnergy => Some(Statistic::MeanEnergy),
            Measure::ImpactRate => Some(Statistic::ImpactRate),
            Measure::L1Displacement => None,
        }
    }
}

/// The least single-core wall time of a method to a total error of `E[H]`.
#[derive(Debug, Clone, Serialize)]
pub struct Reach {
    pub method: String,
    pub r: f64,
    pub target: f64,
    /// The step that reaches it soonest (Monte Carlo).
    pub h: Option<f64>,
    /// `None` where no step (or tolerance) reaches it.
    pub seconds: Option<f64>,
}

/// One plotted point.
#[derive(Debug, Clone, Serialize)]
pub struct Point {
    pub method: String,
    pub quantity: &'static str,
    pub r: f64,
    pub h: Option<f64>,
    pub seconds: f64,
    pub error: f64,
    pub error_se: Option<f64>,
}

/// A scheme at one step, as measured: its bias (with standard error), the noise term
/// of its total error at one unit of sampled path-time, its single-core rate.
#[derive(Debug, Clone, Copy)]
pub struct Measured {
    pub h: f64,
    pub bias: f64,
    pub bias_se: f64,
    pub unit_noise: f64,
    pub path_steps_per_second: f64,
}

impl Measured {
    fn seconds(&self, path_time: f64) -> f64 {
        (path_time + BURN_PATHS * BURN) / self.h / self.path_steps_per_second
    }

    /// The bias as far as it is known: its size plus two of its standard errors (an
    /// unresolved bias is not taken for zero).
    fn bias_bound(&self) -> f64 {
        self.bias.abs() + 2.0 * self.bias_se
    }

    fn error(&self, path_time: f64) -> f64 {
        self.bias_bound() + self.unit_noise / path_time.sqrt()
    }

    /// The least single-core seconds to a total error of `target`, if the bias leaves
    /// room for it.
    pub fn seconds_to(&self, target: f64) -> Option<f64> {
        let room = target - self.bias_bound();
        (room > 0.0).then(|| self.seconds((self.unit_noise / room).powi(2)))
    }

    /// One scheme's rung as `measure` sees it: `None` where it was unstable.
    fn of(rung: &Rung, measure: Measure, bench: &Bench, rate: f64) -> Option<Self> {
        let m = rung.run.as_ref().ok()?;
        // The root of the run's sampled path-time in all: its noise scales as its inverse.
        let root_time = (m.run.paths.len() as f64 * m.run.sampled_time()).sqrt();
        let (bias, bias_se, unit_noise) = match measure.quantity() {
            Some(q) => {
                let plain = rung.bias(q, bench.reference(rung.r)?)?;
                let se = plain.stderr?;
                let (bias, bias_se) = bench.ladder_bias(rung, q).unwrap_or((plain.value, se));
                (bias, bias_se, 2.0 * se * root_time)
            }
            None => (m.l1.bias(), m.l1.l1_se, m.l1.noise * root_time),
        };
        Some(Measured {
            h: rung.dt,
            bias,
            bias_se,
            unit_noise,
            path_steps_per_second: rate,
        })
    }
}

/// The curve of one scheme at one step.
fn curve(method: &str, r: f64, measure: Measure, m: &Measured) -> Vec<Point> {
    PATH_TIMES
        .iter()
        .map(|&t| Point {
            method: method.to_string(),
            quantity: measure.name(),
            r,
            h: Some(m.h),
            seconds: m.seconds(t),
            error: m.error(t),
            error_se: Some(m.bias_se),
        })
        .collect()
}

/// The least time to `target` over the steps of one scheme: `(h, seconds)`.
pub fn best_to(steps: &[Measured], target: f64) -> Option<(f64, f64)> {
    steps
        .iter()
        .filter_map(|m| Some((m.h, m.seconds_to(target)?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
}

/// The least time of one scheme to 1e-3 and 1e-4 over its steps.
fn reach(method: &str, r: f64, steps: &[Measured]) -> Vec<Reach> {
    TARGETS
        .iter()
        .map(|&target| {
            let best = best_to(steps, target);
            Reach {
                method: method.to_string(),
                r,
                target,
                h: best.map(|b| b.0),
                seconds: best.map(|b| b.1),
            }
        })
        .collect()
}

/// The least time of the exact solver to 1e-3 and 1e-4 over its tolerances.
fn exact_reach(r: f64, points: &[Point]) -> Vec<Reach> {
    TARGETS
        .iter()
        .map(|&target| Reach {
            method: "exact".into(),
            r,
            target,
            h: None,
            seconds: (points.iter())
                .filter(|q| q.quantity == Measure::MeanEnergy.name() && q.error <= target)
                .map(|q| q.seconds)
                .min_by(f64::total_cmp),
        })
        .collect()
}

/// A point of a method that has no step.
fn point(method: &str, reference: &Reference, measure: Measure, seconds: f64, error: f64) -> Point {
    Point {
        method: method.into(),
        quantity: measure.name(),
        r: reference.r,
        h: None,
        seconds,
        error,
        error_se: None,
    }
}

/// The exact solver at each tolerance: its wall time and its errors against the
/// reference (a solve to a tighter tolerance), for every measure (the L1 distance's
/// time includes integrating its bins). A solve that ends on the reference's own grid
/// equals it: its means' errors are then the reference's estimated ones, and its L1
/// distance, which has no estimate, is left out (except against the closed form).
fn exact_points(reference: &Reference, tols: &[f64]) -> Result<Vec<Point>, Error> {
    let mut points = Vec::new();
    for &tol in tols {
        let began = Instant::now();
        let exact = super::reference::solve(&reference.params, tol)?;
        let solved = began.elapsed().as_secs_f64();
        let bins = displacement_bins(&exact, &reference.bins);
        let binned = began.elapsed().as_secs_f64();
        let own_grid = finest_cells(&exact) == reference.cells;
        let relative = |value: f64, exact: f64, estimate: f64| {
            let error = relative_error(value, exact);
            if own_grid {
                error.max(estimate)
            } else {
                error
            }
        };
        let [e_est, rate_est] = reference.errors;
        let moments = [
            (
                Measure::MeanEnergy,
                relative(
                    exact.moments()[Statistic::MeanEnergy],
                    reference.mean_energy,
                    e_est,
                ),
            ),
            (
                Measure::ImpactRate,
                relative(exact.total_impact_rate().0, reference.impact_rate, rate_est),
            ),
        ];
        points.extend(moments.map(|(m, e)| point("exact", reference, m, solved, e)));
        // Against the closed form (r = 1) the distance is measured on any grid.
        if !own_grid || reference.energy.is_some() {
            let l1 = l1_between(&bins, &reference.displacement);
            points.push(point(
                "exact",
                reference,
                Measure::L1Displacement,
                binned,
                l1,
            ));
        }
    }
    Ok(points)
}

/// Each averaged theory: its errors against the reference and the time to build it
/// and evaluate what each measure needs (best of five).
fn theory_points(reference: &Reference) -> Result<Vec<Point>, Error> {
    let mut points = Vec::new();
    for (name, loss) in [
        ("paper", LossModel::Paper),
        ("corrected", LossModel::CORRECTED),
    ] {
        let method = format!("theory {name}");
        let build = || Averaged::new(reference.params, loss);
        let (seconds, moments) = best_of_five(|| Ok(build()?.moments()?))?;
        let (binned, bins) = best_of_five(|| {
            let theory = build()?;
            bin_probabilities(&reference.bins, |x| theory.pdf_displacement(x))
        })?;
        points.extend([
            point(
                &method,
                reference,
                Measure::MeanEnergy,
                seconds,
                relative_error(
                    value(&moments, Statistic::MeanEnergy)?,
                    reference.mean_energy,
                ),
            ),
            point(
                &method,
                reference,
                Measure::ImpactRate,
                seconds,
                relative_error(
                    value(&moments, Statistic::ImpactRate)?,
                    reference.impact_rate,
                ),
            ),
            point(
                &method,
                reference,
                Measure::L1Displacement,
                binned,
                l1_between(&bins, &reference.displacement),
            ),
        ]);
    }
    Ok(points)
}

/// `|value - exact| / |exact|`.
fn relative_error(value: f64, exact: f64) -> f64 {
    ((value - exact) / exact).abs()
}

/// The least wall time of five calls of `f`, with its value.
fn best_of_five<T>(mut f: impl FnMut() -> Result<T, Error>) -> Result<(f64, T), Error> {
    let mut best = f64::INFINITY;
    let mut value = None;
    for _ in 0..5 {
        let began = Instant::now();
        value = Some(f()?);
        best = best.min(began.elapsed().as_secs_f64());
    }
    Ok((best, value.expect("five calls")))
}

/// Speed against error on one core, every measure: every scheme at every step, the
/// exact solver over its tolerances, the averaged theories; and the least time to
/// 1e-3 and 1e-4 of `E[H]` for each.
pub fn speed_against_error(
    bench: &Bench,
    rate: impl Fn(vibro::engine::SchemeKind) -> f64,
    tols: &[f64],
) -> Result<(Vec<Point>, Vec<Reach>), Error> {
    let (mut work, mut reaches) = (Vec::new(), Vec::new());
    for reference in bench.references {
        let r = reference.r;
        for scheme in SCHEMES {
            for measure in Measure::ALL {
                let steps: Vec<Measured> = (bench.rungs_of(r, scheme))
                    .filter_map(|g| Measured::of(g, measure, bench, rate(scheme)))
                    .collect();
                for m in &steps {
                    work.extend(curve(scheme.name(), r, measure, m));
                }
                if measure == Measure::MeanEnergy {
                    reaches.extend(reach(scheme.name(), r, &steps));
                }
            }
        }
        let exact = exact_points(reference, tols)?;
        reaches.extend(exact_reach(r, &exact));
        work.extend(exact);
        work.extend(theory_points(reference)?);
    }
    Ok((work, reaches))
}

/// The least times to each target, as a markdown table with one row per `r` and target.
pub fn reach_markdown(reach: &[Reach]) -> String {
    let mut s = String::from(
        "## Least wall time on one core to a total error of E[H]\n\n\
         Total error `|bias| + 2 se`: the bias measured and taken as its size plus two of its own standard errors (the coupled ladder for splitting, \
         independent runs against the exact law for the others), the standard error of a \
         run of the needed length from the measured spread of the paths, the cost from the \
         measured single-core speed with one group of 32 paths burnt in; the exact solver \
         timed at each tolerance, its error against the tighter reference.\n\n\
         | r | target | method | step | seconds |\n|---|---|---|---|---|\n",
    );
    for t in reach {
        let _ = writeln!(
            s,
            "| {} | {:e} | {} | {} | {} |",
            t.r,
            t.target,
            t.method,
            t.h.map_or("-".into(), |h| format!("{h}")),
            t.seconds
                .map_or("not reached".into(), |w| format!("{w:.3}")),
        );
    }
    s.push('\n');
    s
}

/// A statistic the averaged theory gives.
fn value(moments: &vibro_core::Moments, statistic: Statistic) -> Result<f64, Error> {
    moments[statistic]
        .ok_or_else(|| Error::internal(format!("the theory gives no {}", statistic.key())))
}

#[cfg(test)]
mod tests {
    use super::{best_to, Measured};

    #[test]
    fn the_time_to_a_target_spends_what_the_bias_leaves_on_the_noise() {
        let m = Measured {
            h: 0.1,
            bias: 4.8e-4,
            bias_se: 1e-5,
            unit_noise: 2.0,
            path_steps_per_second: 1e8,
        };
        // 2 / sqrt(T) = 1e-3 - (4.8e-4 + 2e-5): T = 1.6e7, plus 32 x 40 of burn-in, at 10 steps
        // per unit time and 1e8 steps/s.
        let s = m.seconds_to(1e-3).unwrap();
        assert!((s - (1.6e7 + 1280.0) * 10.0 / 1e8).abs() < 1e-9);
        assert!(m.seconds_to(4e-4).is_none());
        let finer = Measured {
            h: 0.05,
            bias: 1e-4,
            ..m
        };
        assert_eq!(best_to(&[m, finer], 1e-3).unwrap().0, 0.05);
    }
}
