//! `vibro bench`, the work-precision diagrams: one figure per measure, one panel per
//! `r`, error against single-core seconds.

use super::work_precision::{Measure, Point};
use plotters::prelude::*;
use vibro::Error;

/// The work-precision diagram of one measure: one panel per `r`, error against
/// single-core seconds, each Monte Carlo step a thin curve over run length, each
/// scheme's frontier (the least time to each error over its steps) thick, the exact
/// solver's tolerances joined by a line, the averaged theories as triangles.
pub fn plot(path: &std::path::Path, points: &[Point], measure: Measure) -> Result<(), Error> {
    let err =
        |e: &dyn std::fmt::Display| Error::internal(format!("cannot draw {}: {e}", path.display()));
    let root = SVGBackend::new(path, (1200, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let (heading, body) = root.split_vertically(34);
    heading
        .titled(
            &format!("{} against wall seconds on one core", title(measure)),
            ("sans-serif", 18),
        )
        .map_err(|e| err(&e))?;
    for (panel, r) in body.split_evenly((1, 3)).iter().zip([1.0, 0.9, 0.5]) {
        let of_r: Vec<&Point> = (points.iter())
            .filter(|p| p.r == r && p.quantity == measure.name())
            .collect();
        panel_plot(panel, r, measure, &of_r).map_err(|e| err(&e))?;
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

/// The figure's title.
fn title(measure: Measure) -> &'static str {
    match measure {
        Measure::MeanEnergy => "Total error of E[H] (|bias| + 2 se)",
        Measure::ImpactRate => "Total error of the impact rate (|bias| + 2 se)",
        Measure::L1Displacement => "Total L1 error of p_X1 (its bias part + 2 se, and its noise)",
    }
}

fn panel_plot(panel: &Panel, r: f64, measure: Measure, points: &[&Point]) -> DrawResult {
    let mut chart = ChartBuilder::on(panel)
        .caption(format!("r = {r}"), ("sans-serif", 15))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(58)
        .build_cartesian_2d((1e-5..1e4f64).log_scale(), (FLOOR..1.0f64).log_scale())?;
    chart
        .configure_mesh()
        .x_desc("seconds, one core")
        .y_desc(measure.axis())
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
    chart.draw_series(exact.iter().map(|&p| Circle::new(p, 4, BLACK.filled())))?;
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
/// its own range of times, and held at its last error beyond it).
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

/// A curve `(seconds, error)` at `seconds`, log-log interpolated between its points,
/// and its last error beyond them (a longer run is never worse); `None` before it.
fn error_at(curve: &[(f64, f64)], seconds: f64) -> Option<f64> {
    match curve.last() {
        Some(&(last, error)) if seconds >= last => return Some(error),
        _ => {}
    }
    curve.windows(2).find_map(|w| {
        let ((s0, e0), (s1, e1)) = (w[0], w[1]);
        (s0 <= seconds && seconds <= s1).then(|| {
            let t = (seconds / s0).ln() / (s1 / s0).ln();
            (e0.ln() + t * (e1 / e0).ln()).exp()
        })
    })
}
