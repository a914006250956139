//! `vibro bench`, speed against error: the total error of `E[H]` against wall seconds
//! on one core, for each Monte Carlo scheme at each step (a curve over run length),
//! the exact solver over its tolerance, and the averaged theories (one point each).
//!
//! A Monte Carlo run of sampled path-time `T` at step `h` has total error
//! `|bias(h)| + 2 se(T)`, the bias taken as its size plus two of its own standard
//! errors: from the coupled ladder (splitting) or from
//! independent runs against the exact law (the others, whose biases are large), and
//! `se(T) = s / sqrt(T)` with `s` measured on the bench's independent run at that step.
//! Its cost is `(T + P burn) / h` path-steps at the scheme's measured single-core rate,
//! with the burn-in of one lockstep group of `P = 32` paths.

use crate::error::CliError;
use plotters::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::time::Instant;
use vibro_core::{Averaged, LossModel, Params};

/// Sampled path-times of each curve's points.
const PATH_TIMES: [f64; 7] = [1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9];
/// The total errors whose least times the report gives.
const TARGETS: [f64; 2] = [1e-3, 1e-4];
/// Paths whose burn-in every run pays (one lockstep group) and the burn-in per path.
const BURN_PATHS: f64 = 32.0;
const BURN: f64 = 40.0;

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

/// A scheme at one step, as measured: its relative bias (with standard error), the
/// relative standard error of one unit of sampled path-time, its single-core rate.
#[derive(Debug, Clone, Copy)]
pub struct Measured {
    pub h: f64,
    pub bias: f64,
    pub bias_se: f64,
    pub unit_se: f64,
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
        self.bias_bound() + 2.0 * self.unit_se / path_time.sqrt()
    }

    /// The least single-core seconds to a total error of `target`, if the bias leaves
    /// room for it.
    pub fn seconds_to(&self, target: f64) -> Option<f64> {
        let room = target - self.bias_bound();
        (room > 0.0).then(|| self.seconds((2.0 * self.unit_se / room).powi(2)))
    }
}

/// The curve of one scheme at one step.
pub fn curve(method: &str, r: f64, m: &Measured) -> Vec<Point> {
    PATH_TIMES
        .iter()
        .map(|&t| Point {
            method: method.to_string(),
            quantity: "mean_energy",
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
pub fn reach(method: &str, r: f64, steps: &[Measured]) -> Vec<Reach> {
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
pub fn exact_reach(r: f64, points: &[Point]) -> Vec<Reach> {
    TARGETS
        .iter()
        .map(|&target| Reach {
            method: "exact".into(),
            r,
            target,
            h: None,
            seconds: (points.iter())
                .filter(|q| q.error <= target)
                .map(|q| q.seconds)
                .min_by(f64::total_cmp),
        })
        .collect()
}

/// The exact solver at each tolerance: its wall time and its error against
/// `reference` (a solve to a tighter tolerance).
pub fn exact_points(params: &Params, tols: &[f64], reference: f64) -> Result<Vec<Point>, CliError> {
    tols.iter()
        .map(|&tol| {
            let began = Instant::now();
            let value = super::exact::mean_energy(params, tol)?;
            Ok(Point {
                method: "exact".into(),
                quantity: "mean_energy",
                r: params.r(),
                h: None,
                seconds: began.elapsed().as_secs_f64(),
                error: ((value - reference) / reference).abs(),
                error_se: None,
            })
        })
        .collect()
}

/// Each averaged theory: its error against `reference` and the time to build it and
/// evaluate its mean energy (best of five).
pub fn theory_points(params: &Params, reference: f64) -> Result<Vec<Point>, CliError> {
    [
        ("paper", LossModel::Paper),
        ("corrected", LossModel::CORRECTED),
    ]
    .into_iter()
    .map(|(name, loss)| {
        let mut best = f64::INFINITY;
        let mut value = 0.0;
        for _ in 0..5 {
            let began = Instant::now();
            value = Averaged::new(*params, loss)?.moments()?.mean_energy;
            best = best.min(began.elapsed().as_secs_f64());
        }
        Ok(Point {
            method: format!("theory {name}"),
            quantity: "mean_energy",
            r: params.r(),
            h: None,
            seconds: best,
            error: ((value - reference) / reference).abs(),
            error_se: None,
        })
    })
    .collect()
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

/// The work-precision diagram of `E[H]`: one panel per `r`, error against single-core
/// seconds, each Monte Carlo step a thin curve over run length, each scheme's frontier
/// (the least time to each error over its steps) thick, the exact solver's tolerances
/// joined by a line, the averaged theories as triangles.
pub fn plot(path: &std::path::Path, points: &[Point]) -> Result<(), CliError> {
    let err = |e: &dyn std::fmt::Display| CliError::internal(format!("cannot draw bench.svg: {e}"));
    let root = SVGBackend::new(path, (1200, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (title, body) = root.split_vertically(34);
    title
        .titled(
            "Total error of E[H] (|bias| + 2 se) against wall seconds on one core",
            ("sans-serif", 18),
        )
        .map_err(|e| err(&e))?;
    for (panel, r) in body.split_evenly((1, 3)).iter().zip([1.0, 0.9, 0.5]) {
        let of_r: Vec<&Point> = points.iter().filter(|p| p.r == r).collect();
        panel_plot(panel, r, &of_r).map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))
}

type Panel<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;
type DrawResult = Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// The lowest error drawn: smaller ones (the exact solver's, the exact theory's at
/// r = 1) sit on the axis.
const FLOOR: f64 = 1e-10;

const COLOURS: [(&str, RGBColor); 3] = [
    ("splitting", RGBColor(0, 114, 178)),
    ("splitting-3pt", RGBColor(0, 158, 115)),
    ("euler", RGBColor(213, 94, 0)),
];

fn panel_plot(panel: &Panel, r: f64, points: &[&Point]) -> DrawResult {
    let mut chart = ChartBuilder::on(panel)
        .caption(format!("r = {r}"), ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(58)
        .build_cartesian_2d((1e-5..1e4f64).log_scale(), (FLOOR..1.0f64).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("seconds, one core")
        .y_desc("relative error of E[H]")
        .x_label_formatter(&|x| format!("{x:.0e}"))
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .axis_desc_style(("sans-serif", 13))
        .label_style(("sans-serif", 11))
        .draw()?;
    for (scheme, colour) in COLOURS {
        let curves = curves_of(points, scheme);
        for curve in &curves {
            let thin = colour.mix(0.35).stroke_width(1);
            chart.draw_series(LineSeries::new(curve.iter().copied(), thin))?;
        }
        let frontier = frontier(&curves);
        chart
            .draw_series(LineSeries::new(frontier, colour.stroke_width(3)))?
            .label(format!("{scheme} (thin: one step each)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(3))
            });
    }
    let exact: Vec<(f64, f64)> = (points.iter())
        .filter(|p| p.method == "exact")
        .map(|p| (p.seconds, p.error.max(FLOOR)))
        .collect();
    chart
        .draw_series(LineSeries::new(exact.clone(), BLACK.stroke_width(2)))?
        .label("exact solver over --tol")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.stroke_width(2)));
    chart.draw_series(
        exact
            .iter()
            .map(|&p| Rectangle::new([p, p], BLACK.stroke_width(6))),
    )?;
    let theories = (points.iter())
        .filter(|p| p.method.starts_with("theory"))
        .map(|p| {
            TriangleMarker::new(
                (p.seconds, p.error.max(FLOOR)),
                6,
                RGBColor(120, 60, 160).filled(),
            )
        });
    chart
        .draw_series(theories)?
        .label("averaged theories (paper, corrected)")
        .legend(|(x, y)| TriangleMarker::new((x + 9, y), 5, RGBColor(120, 60, 160).filled()));
    if r == 0.5 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.4))
            .label_font(("sans-serif", 11))
            .draw()?;
    }
    Ok(())
}

/// One scheme's curves, one per step: `(seconds, error)` over run length.
fn curves_of(points: &[&Point], method: &str) -> Vec<Vec<(f64, f64)>> {
    let ours: Vec<&&Point> = points.iter().filter(|p| p.method == method).collect();
    let mut steps: Vec<f64> = ours.iter().filter_map(|p| p.h).collect();
    steps.dedup();
    (steps.iter())
        .map(|h| {
            (ours.iter())
                .filter(|p| p.h == Some(*h))
                .map(|p| (p.seconds, p.error))
                .collect()
        })
        .collect()
}

/// The lower envelope of one scheme's curves: at each time on a log grid, the least
/// error any of its curves reaches by then (each curve interpolated in log-log within
/// its own range of times).
fn frontier(curves: &[Vec<(f64, f64)>]) -> Vec<(f64, f64)> {
    (0..=90)
        .filter_map(|k| {
            let seconds = 10f64.powf(-5.0 + 9.0 * k as f64 / 90.0);
            let best = curves
                .iter()
                .filter_map(|c| error_at(c, seconds))
                .min_by(f64::total_cmp)?;
            Some((seconds, best))
        })
        .collect()
}

/// A curve `(seconds, error)` at `seconds`, log-log interpolated between its points;
/// `None` outside its range.
fn error_at(curve: &[(f64, f64)], seconds: f64) -> Option<f64> {
    curve.windows(2).find_map(|w| {
        let ((s0, e0), (s1, e1)) = (w[0], w[1]);
        (s0 <= seconds && seconds <= s1).then(|| {
            let t = (seconds / s0).ln() / (s1 / s0).ln();
            (e0.ln() + t * (e1 / e0).ln()).exp()
        })
    })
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
            unit_se: 1.0,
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
