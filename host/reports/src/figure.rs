//! `vibro figure`: the paper's Figures 1-4, theory as lines and Monte Carlo as markers
//! with error bars, written as SVG (plotters) with a JSON data file per panel.
//!
//! Settings (docs/theory.md, section 1): Figs 1-3 `a = b = c = 1`, `eps = 0.01`;
//! Fig. 4 `a = 1`, `eps = 0.1`, `b = c = 1`, `f = 0.5 / sqrt(0.1)` (so `b_e = c_e = 0.1`,
//! `f_e = 0.5`). The paper does not list its curves' `r` and `f`; the values below
//! show the trends its text describes, and every output records them.

use crate::drawing::plot_error;
use crate::Budget;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use vibro::compare::{
    bin_probabilities, distances, exact_bin_probabilities, EXACT_PANELS_ENERGY,
    EXACT_PANELS_MARGINAL,
};
use vibro::engine::accuracy;
use vibro::engine::grouped::{run_grouped, share_stderr, Grouped};
use vibro::engine::threads_default;
use vibro::engine::{self, Ensemble, EnsembleSpec, JointHistogram, Ranges};
use vibro::exact::{Exact, Target};
use vibro::io::{draw_tmp, write_atomic};
use vibro::named::Named;
use vibro::Error;
use vibro_core::sim::Histogram;
use vibro_core::Statistic;
use vibro_core::{Averaged, LossModel, Params};

/// Values on the joint histogram's bins, `[x bin][v bin]`.
type Grid2 = Vec<Vec<f64>>;

/// Restitution coefficients of the `r` families (Figs 1, 2(a), 3(a)).
pub const R_FAMILY: [f64; 4] = [0.6, 0.8, 0.9, 0.99];
/// Noise intensities of the `f` families at `r = 0.99` (Figs 1, 2(b), 3(b)).
pub const F_FAMILY: [f64; 3] = [0.5, 1.0, 2.0];
/// Restitution coefficients of Fig. 4 (small `r`, `eps = 0.1`).
pub const R_FIG4: [f64; 3] = [0.3, 0.5, 0.7];
/// The `r` of the joint density in Fig. 4(b).
pub const R_FIG4_JOINT: f64 = 0.5;
/// Tolerance of the exact curves (relative, bulk moments).
const FIGURE_TOL: f64 = 1e-3;
/// Seed of every figure run.
pub const SEED: u64 = 2024;
/// Path groups whose spread gives each bin's standard error.
const GROUPS: u64 = 16;
/// Histogram bins of the one-dimensional panels.
const BINS: usize = 40;
/// Bins per axis of the joint histogram of Fig. 4(b).
const JOINT_BINS: usize = 40;
/// Independent samples per curve (relaxation times sampled in all): the error bars of
/// the peak bins well below what a figure shows. A quick figure uses a tenth.
const SAMPLES: f64 = 2e5;

/// One parameter setting: a Monte Carlo run, its averaged theory and its exact law.
pub(crate) struct Setting {
    params: Params,
    label: String,
    theory: Averaged,
    /// The exact stationary law (bulk moments to [`FIGURE_TOL`]), or why there is none.
    exact: Result<Exact, String>,
    run: Ensemble,
    /// Per-bin standard errors of the energy, displacement and velocity densities.
    errors: [Vec<f64>; 3],
    /// The same for the joint histogram, if any.
    joint_errors: Option<Vec<Vec<f64>>>,
    /// What `--tol` chose, if given.
    plan: Option<accuracy::Plan>,
}

impl Setting {
    /// The setting's label (`r = 0.5`).
    pub(crate) fn label(&self) -> &str {
        &self.label
    }

    /// The exact law of the setting, or why there is none.
    pub(crate) fn exact(&self) -> Result<&Exact, &str> {
        self.exact.as_ref().map_err(String::as_str)
    }
}

fn params_for(fig4: bool, r: f64, f: f64) -> Result<Params, Error> {
    Ok(if fig4 {
        Params::new(1.0, 1.0, 1.0, 0.5 / 0.1f64.sqrt(), r, 0.1)?
    } else {
        Params::new(1.0, 1.0, 1.0, f, r, 0.01)?
    })
}

/// Runs one setting: the budget is chosen from the statistical error wanted.
pub(crate) fn run_setting(
    params: Params,
    label: String,
    loss: LossModel,
    budget: Budget,
    joint: bool,
    threads: usize,
) -> Result<Setting, Error> {
    let theory = Averaged::new(params, loss)?;
    let spec = setting_spec(params, theory.mean_energy()?, budget, joint)?;
    let (spec, plan) = match budget {
        Budget::Tol(tol) => {
            let (chosen, plan) = accuracy::plan(&spec, tol, threads)?;
            (chosen, Some(plan))
        }
        _ => (spec, None),
    };
    // Run in GROUPS slices (merged exactly as one run) to get per-bin errors.
    let grouped = run_grouped(&spec, GROUPS, threads, engine::Observing::Everything)?;
    let errors = [
        grouped.bin_stderr(|e: &Ensemble| &e.histograms.energy),
        grouped.bin_stderr(|e: &Ensemble| &e.histograms.displacement),
        grouped.bin_stderr(|e: &Ensemble| &e.histograms.velocity),
    ];
    let joint_errors = joint_bin_stderr(&grouped);
    // 1e-3 in the bulk moments: ten times below what a figure can show (the Monte
    // Carlo's L1 floor is about 2e-3 here) at a fraction of the default's cost.
    let target = Target {
        tol: FIGURE_TOL,
        required: Target::BULK.to_vec(),
        ..Target::default()
    };
    let exact = Exact::solve(&params, &target).map_err(|e| e.to_string());
    Ok(Setting {
        params,
        label,
        theory,
        exact,
        run: grouped.run,
        errors,
        joint_errors,
        plan,
    })
}

/// The Monte Carlo of one setting at the default or `--quick` budget: histogram ranges
/// to six times the theory's mean energy, 50 relaxation times per path.
fn setting_spec(
    params: Params,
    mean_h: f64,
    budget: Budget,
    joint: bool,
) -> Result<EnsembleSpec, Error> {
    let ranges = Ranges::up_to_energy(&params, 6.0 * mean_h);
    let tau = engine::relaxation_time(&params);
    let samples = if budget == Budget::Quick {
        SAMPLES / 10.0
    } else {
        SAMPLES
    };
    let time = 50.0 * tau;
    let per_group = ((samples * tau / time) / GROUPS as f64).ceil().max(1.0) as u64;
    let paths = per_group * GROUPS;
    Ok(EnsembleSpec::builder(params)
        .dt(if params.eps() >= 0.1 { 0.01 } else { 0.02 })
        .burn(5.0 * tau)
        .time(time)
        .sample_every(5)
        .paths(paths)
        .seed(SEED)
        .bins(BINS)
        .joint_bins(if joint { JOINT_BINS } else { 0 })
        .ranges(ranges)
        .build()?)
}

/// The standard error of each joint-histogram bin's density, from the spread of its
/// share over the run's slices (`None` without a joint histogram).
fn joint_bin_stderr(grouped: &Grouped) -> Option<Vec<Vec<f64>>> {
    let j = grouped.run.histograms.joint.as_ref()?;
    let (bx, by) = j.shape();
    let joints: Vec<_> = (grouped.slices.iter())
        .filter_map(|g| g.histograms.joint.as_ref())
        .collect();
    let bin = |i: usize, k: usize| {
        let parts: Vec<(f64, f64)> = (joints.iter())
            .map(|h| (h.count(i, k) as f64, h.total() as f64))
            .collect();
        let (x0, v0) = j.edges(i, k);
        let (x1, v1) = j.edges(i + 1, k + 1);
        share_stderr(&parts).map_or(f64::NAN, |se| se / ((x1 - x0) * (v1 - v0)))
    };
    Some(
        (0..bx)
            .map(|i| (0..by).map(|k| bin(i, k)).collect())
            .collect(),
    )
}

/// Which density a panel shows.
#[derive(Clone, Copy, PartialEq)]
pub(crate) enum Quantity {
    Energy,
    Displacement,
    Velocity,
}

impl Quantity {
    fn index(self) -> usize {
        self as usize
    }
    fn axis(self) -> (&'static str, &'static str) {
        match self {
            Quantity::Energy => ("energy H (dimensionless model units)", "p(H)"),
            Quantity::Displacement => ("displacement x1 (dimensionless model units)", "p_X1(x1)"),
            Quantity::Velocity => ("velocity x2 (dimensionless model units)", "p_X2(x2)"),
        }
    }
    fn histogram(self, run: &Ensemble) -> &Histogram<{ engine::MAX_BINS }> {
        match self {
            Quantity::Energy => &run.histograms.energy,
            Quantity::Displacement => &run.histograms.displacement,
            Quantity::Velocity => &run.histograms.velocity,
        }
    }
    fn pdf(self, theory: &Averaged, x: f64) -> Result<f64, vibro_core::Error> {
        match self {
            Quantity::Energy => theory.pdf_energy(x),
            Quantity::Displacement => theory.pdf_displacement(x),
            Quantity::Velocity => theory.pdf_velocity(x),
        }
    }
    fn exact_pdf(self, exact: &Exact, x: f64) -> f64 {
        match self {
            Quantity::Energy => exact.pdf_energy(x),
            Quantity::Displacement => exact.pdf_displacement(x),
            Quantity::Velocity => exact.pdf_velocity(x),
        }
    }
}

/// One curve of a panel, with everything the data file and the summary need.
pub(crate) struct Curve {
    label: String,
    /// The theory's loss model.
    loss: &'static str,
    params: Params,
    theory_x: Vec<f64>,
    theory_y: Vec<f64>,
    centers: Vec<f64>,
    density: Vec<f64>,
    stderr: Vec<f64>,
    l1: f64,
    hellinger: f64,
    mean_energy_theory: f64,
    mean_energy_mc: f64,
    mean_energy_se: f64,
    /// The exact law on the theory's points, its L1 distance to the Monte Carlo and its
    /// mean energy; or why there is none.
    exact: Result<ExactCurve, String>,
    scheme: &'static str,
    dt: f64,
    paths: u64,
    time: f64,
    /// What `--tol` chose and what the run reached, as `vibro simulate` records it.
    accuracy: Option<Value>,
}

/// The exact law's part of a curve.
struct ExactCurve {
    y: Vec<f64>,
    l1: f64,
    mean_energy: f64,
}

fn exact_curve(
    exact: &Exact,
    q: Quantity,
    hist: &Histogram<{ engine::MAX_BINS }>,
    x: &[f64],
) -> ExactCurve {
    let panels = match q {
        Quantity::Energy => EXACT_PANELS_ENERGY,
        _ => EXACT_PANELS_MARGINAL,
    };
    let probs = exact_bin_probabilities(hist, panels, |t| q.exact_pdf(exact, t));
    ExactCurve {
        y: x.iter().map(|&t| q.exact_pdf(exact, t)).collect(),
        l1: distances(hist, &probs).l1,
        mean_energy: exact.moments()[Statistic::MeanEnergy],
    }
}

pub(crate) fn curve(s: &Setting, q: Quantity, points: usize) -> Result<Curve, Error> {
    let hist = q.histogram(&s.run);
    let (lo, hi) = (hist.edge(0), hist.edge(hist.bins()));
    let theory_x: Vec<f64> = (0..points)
        .map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64)
        .collect();
    let theory_y = theory_x
        .iter()
        .map(|&x| q.pdf(&s.theory, x))
        .collect::<Result<Vec<_>, _>>()?;
    let probs = bin_probabilities(hist, |x| q.pdf(&s.theory, x))?;
    let d = distances(hist, &probs);
    let me = s.run.mean_energy();
    let exact = s
        .exact
        .as_ref()
        .map(|e| exact_curve(e, q, hist, &theory_x))
        .map_err(Clone::clone);
    Ok(Curve {
        label: s.label.clone(),
        loss: s.theory.loss_model().name(),
        params: s.params,
        theory_x,
        theory_y,
        centers: (0..hist.bins())
            .map(|i| 0.5 * (hist.edge(i) + hist.edge(i + 1)))
            .collect(),
        density: (0..hist.bins()).map(|i| hist.density(i)).collect(),
        stderr: s.errors[q.index()].clone(),
        l1: d.l1,
        hellinger: d.hellinger,
        mean_energy_theory: s.theory.mean_energy()?,
        mean_energy_mc: me.value,
        mean_energy_se: me.stderr.unwrap_or(f64::NAN),
        exact,
        scheme: s.run.spec.scheme().name(),
        dt: s.run.spec.dt(),
        paths: s.run.spec.paths(),
        time: s.run.spec.time(),
        accuracy: (s.plan.as_ref()).map(|plan| accuracy::outcome(plan, me)),
    })
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
];

/// Where a line panel's frame ends and where its legend sits.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    x: (f64, f64),
    y_max: f64,
    log_y: bool,
    corner: SeriesLabelPosition,
    /// Points of the curves under the legend's box (0 unless no corner is free).
    under_legend: usize,
}

impl Layout {
    /// The frame of `curves` (theory lines and Monte Carlo markers, 8 % above the
    /// highest) and the emptiest corner for the legend, with headroom above the data
    /// where every corner has some.
    fn of(curves: &[Curve], log_y: bool) -> Self {
        let xs = || curves.iter().flat_map(|c| c.theory_x.iter().copied());
        let x = (xs().fold(f64::MAX, f64::min), xs().fold(f64::MIN, f64::max));
        let y_top = (curves.iter())
            .flat_map(|c| c.theory_y.iter().chain(&c.density).copied())
            .fold(0.0, f64::max)
            * 1.08;
        let points = curve_points(curves);
        let first = emptiest_corner(&points, x, y_top, log_y);
        let (y_max, (corner, under_legend)) = if first.1 == 0 {
            (y_top, first)
        } else {
            let raised = headroom(y_top, log_y);
            (raised, emptiest_corner(&points, x, raised, log_y))
        };
        Layout {
            x,
            y_max,
            log_y,
            corner,
            under_legend,
        }
    }

    /// The record of the panel's JSON.
    fn json(&self) -> Value {
        let corner = match self.corner {
            SeriesLabelPosition::UpperLeft => "upper left",
            SeriesLabelPosition::LowerRight => "lower right",
            SeriesLabelPosition::LowerLeft => "lower left",
            _ => "upper right",
        };
        json!({ "corner": corner, "points_under": self.under_legend })
    }
}

/// Draws a one-dimensional panel in `layout`: theory lines, exact dashes, Monte Carlo
/// markers with 2-sigma bars.
fn draw_lines(
    path: &Path,
    title: &str,
    q: Quantity,
    curves: &[Curve],
    layout: &Layout,
) -> Result<(), Error> {
    let root = SVGBackend::new(path, (760, 540)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let (x_min, x_max) = layout.x;
    let (y_max, corner) = (layout.y_max, &layout.corner);
    let (xl, yl) = q.axis();
    let loss = curves.first().map_or("theory", |c| c.loss);
    let caption =
        format!("{title} - {loss}: lines, exact law: dashes, Monte Carlo: markers (2 se bars)");
    let mut builder = ChartBuilder::on(&root);
    builder
        .caption(&caption, ("sans-serif", 15))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(70);
    if layout.log_y {
        let y_min = (y_max * 1e-4).max(1e-300);
        let mut chart = builder
            .build_cartesian_2d(x_min..x_max, (y_min..y_max).log_scale())
            .map_err(plot_error)?;
        mesh(&mut chart, xl, yl)?;
        for (k, c) in curves.iter().enumerate() {
            series(&mut chart, k, c, (y_min, y_max))?;
        }
        legend(&mut chart, corner.clone())?;
    } else {
        let mut chart = builder
            .build_cartesian_2d(x_min..x_max, 0.0..y_max)
            .map_err(plot_error)?;
        mesh(&mut chart, xl, yl)?;
        for (k, c) in curves.iter().enumerate() {
            series(&mut chart, k, c, (0.0, y_max))?;
        }
        legend(&mut chart, corner.clone())?;
    }
    root.present().map_err(plot_error)
}

type Chart<'a, Y> =
    ChartContext<'a, SVGBackend<'a>, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>;

fn mesh<Y>(chart: &mut Chart<'_, Y>, xl: &str, yl: &str) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(plot_error)
}

/// The share of the plot's width and height a legend takes, for choosing its corner.
const LEGEND_SHARE: (f64, f64) = (0.3, 0.3);

/// The top of a frame whose upper [`LEGEND_SHARE`] band holds no data below `y_max`.
fn headroom(y_max: f64, log_y: bool) -> f64 {
    let h = LEGEND_SHARE.1 * 1.1;
    if log_y {
        // The frame spans four decades below its top: the data keep the lower 1 - h.
        y_max * 1e4f64.powf(h)
    } else {
        y_max / (1.0 - h)
    }
}

/// Every point the curves draw: theory lines, exact dashes, Monte Carlo markers.
fn curve_points(curves: &[Curve]) -> Vec<(f64, f64)> {
    (curves.iter())
        .flat_map(|c| {
            let lines = c.theory_x.iter().zip(&c.theory_y);
            let dashes = (c.exact.as_ref().ok())
                .into_iter()
                .flat_map(|e| c.theory_x.iter().zip(&e.y));
            lines.chain(dashes).chain(c.centers.iter().zip(&c.density))
        })
        .map(|(&x, &y)| (x, y))
        .collect()
}

/// The corner of the frame where the fewest of `points` (in the frame's own
/// coordinates; those above it count at its top) fall under a legend's box, and how many.
fn emptiest_corner(
    points: &[(f64, f64)],
    (x_min, x_max): (f64, f64),
    y_max: f64,
    log_y: bool,
) -> (SeriesLabelPosition, usize) {
    let y_min = if log_y {
        (y_max * 1e-4).max(1e-300)
    } else {
        0.0
    };
    let unit_y = |y: f64| {
        let u = if log_y {
            (y.max(y_min) / y_min).ln() / (y_max / y_min).ln()
        } else {
            y / y_max
        };
        u.min(1.0)
    };
    let points: Vec<(f64, f64)> = (points.iter())
        .map(|&(x, y)| ((x - x_min) / (x_max - x_min), unit_y(y)))
        .collect();
    let (w, h) = LEGEND_SHARE;
    let covered = |left: bool, upper: bool| {
        (points.iter())
            .filter(|&&(x, y)| {
                let in_x = if left { x <= w } else { x >= 1.0 - w };
                let in_y = if upper { y >= 1.0 - h } else { y <= h };
                in_x && in_y
            })
            .count()
    };
    let corners = [
        (SeriesLabelPosition::UpperRight, covered(false, true)),
        (SeriesLabelPosition::UpperLeft, covered(true, true)),
        (SeriesLabelPosition::LowerRight, covered(false, false)),
        (SeriesLabelPosition::LowerLeft, covered(true, false)),
    ];
    let best = corners.iter().min_by_key(|c| c.1).map_or(0, |c| c.1);
    (corners.into_iter())
        .find(|c| c.1 == best)
        .unwrap_or((SeriesLabelPosition::UpperRight, 0))
}

/// A curve's points above `floor` (a log axis ends there), those above the frame held at
/// its top, and where they leave it (a density singular at the stop runs to infinity:
/// it is clipped, with a mark).
fn clipped(xs: &[f64], ys: &[f64], (floor, top): (f64, f64)) -> (Vec<(f64, f64)>, Vec<f64>) {
    let points = (xs.iter().zip(ys))
        .filter(|(_, &y)| y > floor)
        .map(|(&x, &y)| (x, y.min(top)))
        .collect();
    let exits = (xs.iter().zip(ys))
        .filter(|(_, &y)| y > top)
        .map(|(&x, _)| x)
        .take(1)
        .collect();
    (points, exits)
}

fn series<Y>(
    chart: &mut Chart<'_, Y>,
    k: usize,
    c: &Curve,
    (floor, top): (f64, f64),
) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let color = PALETTE[k % PALETTE.len()];
    // On a log axis a line stops where it falls below the axis (the frame's top is
    // above every theory point: nothing of the line is clipped there).
    let (line, _) = clipped(&c.theory_x, &c.theory_y, (floor, top));
    chart
        .draw_series(LineSeries::new(line, color.stroke_width(2)))
        .map_err(plot_error)?
        .label(format!(
            "{}{}",
            c.label,
            if c.exact.is_err() {
                " (no exact law)"
            } else {
                ""
            }
        ))
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2)));
    if let Ok(exact) = &c.exact {
        // In the curve's own colour, dashed; clipped at the frame's top with a mark.
        let (points, exits) = clipped(&c.theory_x, &exact.y, (floor, top));
        chart
            .draw_series(DashedLineSeries::new(points, 6, 4, color.stroke_width(2)))
            .map_err(plot_error)?;
        chart
            .draw_series(
                exits
                    .iter()
                    .map(|&x| TriangleMarker::new((x, top), 6, color.filled())),
            )
            .map_err(plot_error)?;
    }
    let keep = |&(_, &y): &(&f64, &f64)| y > floor;
    chart
        .draw_series(
            c.centers
                .iter()
                .zip(&c.density)
                .filter(keep)
                .map(|(&x, &y)| Circle::new((x, y), 3, color.filled())),
        )
        .map_err(plot_error)?;
    chart
        .draw_series(
            c.centers
                .iter()
                .zip(&c.density)
                .zip(&c.stderr)
                .filter(|((_, &y), _)| y > floor)
                .map(|((&x, &y), &se)| {
                    ErrorBar::new_vertical(
                        x,
                        (y - 2.0 * se).max(floor * 1.0001).max(f64::MIN_POSITIVE),
                        y,
                        y + 2.0 * se,
                        color.stroke_width(1),
                        4,
                    )
                }),
        )
        .map_err(plot_error)?;
    Ok(())
}

fn legend<Y>(chart: &mut Chart<'_, Y>, corner: SeriesLabelPosition) -> Result<(), Error>
where
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_series_labels()
        .position(corner)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(("sans-serif", 13))
        .draw()
        .map_err(plot_error)
}

/// Fig. 4(b): the joint density as heat maps, theory beside Monte Carlo, one colour scale.
fn draw_joint(path: &Path, s: &Setting) -> Result<Value, Error> {
    let j =
        (s.run.histograms.joint.as_ref()).ok_or_else(|| Error::internal("no joint histogram"))?;
    let (bx, by) = j.shape();
    let (theory, mc) = joint_grids(j, &s.theory)?;
    let peak = theory
        .iter()
        .chain(&mc)
        .flatten()
        .fold(0.0f64, |m, &d| m.max(d));
    let root = SVGBackend::new(path, (1190, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let title = format!(
        "Fig. 4(b): joint density pbar(x1, x2), {} (eps = 0.1)",
        s.label
    );
    let root = root
        .titled(&title, ("sans-serif", 20))
        .map_err(plot_error)?;
    let (panels, bar) = root.split_horizontally(1060);
    let (left, right) = panels.split_horizontally(520);
    draw_joint_panel(&left, "averaged theory", j, &theory, peak)?;
    draw_joint_panel(&right, "Monte Carlo (splitting)", j, &mc, peak)?;
    draw_colour_bar(&bar, peak)?;
    root.present().map_err(plot_error)?;
    let (x_hi, v_lo, v_hi) = joint_extent(j);
    let l1: f64 = theory
        .iter()
        .flatten()
        .zip(mc.iter().flatten())
        .map(|(t, m)| (t - m).abs())
        .sum::<f64>()
        * (x_hi / bx as f64)
        * ((v_hi - v_lo) / by as f64);
    Ok(json!({
        "label": s.label,
        "x_edges": (0..=bx).map(|i| j.edges(i, 0).0).collect::<Vec<_>>(),
        "v_edges": (0..=by).map(|k| j.edges(0, k).1).collect::<Vec<_>>(),
        "theory_at_centres": theory,
        "monte_carlo": mc,
        "monte_carlo_stderr": s.joint_errors,
        "l1_on_grid": l1,
        "colour_scale": "viridis, 0 to the larger peak of the two",
    }))
}

/// The joint histogram's range: its largest displacement and its velocity interval.
fn joint_extent(j: &JointHistogram) -> (f64, f64, f64) {
    let (bx, by) = j.shape();
    (j.edges(bx, 0).0, j.edges(0, 0).1, j.edges(0, by).1)
}

/// The joint density on the histogram's bins: the theory at each bin's centre and the
/// Monte Carlo's bin density.
fn joint_grids(j: &JointHistogram, theory: &Averaged) -> Result<(Grid2, Grid2), Error> {
    let (bx, by) = j.shape();
    let mut at_centres = vec![vec![0.0; by]; bx];
    let mut mc = vec![vec![0.0; by]; bx];
    for i in 0..bx {
        for k in 0..by {
            let (x0, v0) = j.edges(i, k);
            let (x1, v1) = j.edges(i + 1, k + 1);
            at_centres[i][k] = theory.pdf_joint(0.5 * (x0 + x1), 0.5 * (v0 + v1))?;
            mc[i][k] = j.density(i, k);
        }
    }
    Ok((at_centres, mc))
}

/// One heat map of Fig. 4(b): `grid` on the bins of `j`, viridis from 0 to `peak`.
fn draw_joint_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    j: &JointHistogram,
    grid: &Grid2,
    peak: f64,
) -> Result<(), Error> {
    let (bx, by) = j.shape();
    let (x_hi, v_lo, v_hi) = joint_extent(j);
    let mut chart = ChartBuilder::on(area)
        .caption(name, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x_hi, v_lo..v_hi)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("displacement x1 (model units)")
        .y_desc("velocity x2 (model units)")
        .axis_desc_style(("sans-serif", 14))
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(plot_error)?;
    let cells = (0..bx).flat_map(|i| (0..by).map(move |k| (i, k)));
    chart
        .draw_series(cells.map(|(i, k)| {
            let (x0, v0) = j.edges(i, k);
            let (x1, v1) = j.edges(i + 1, k + 1);
            let color = ViridisRGB::get_color_normalized(grid[i][k], 0.0, peak);
            Rectangle::new([(x0, v0), (x1, v1)], color.filled())
        }))
        .map_err(plot_error)?;
    Ok(())
}

/// The colour bar of the heat maps: viridis from 0 to `peak`, labelled in density units.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    peak: f64,
) -> Result<(), Error> {
    const STEPS: usize = 64;
    let mut chart = ChartBuilder::on(area)
        .caption("density", ("sans-serif", 14))
        .margin_top(12)
        .margin_bottom(56)
        .margin_right(8)
        .y_label_area_size(62)
        .build_cartesian_2d(0.0..1.0, 0.0..peak)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(plot_error)?;
    chart
        .draw_series((0..STEPS).map(|k| {
            let (lo, hi) = (k as f64 / STEPS as f64, (k + 1) as f64 / STEPS as f64);
            let color = ViridisRGB::get_color_normalized(0.5 * (lo + hi), 0.0, 1.0);
            Rectangle::new([(0.0, lo * peak), (1.0, hi * peak)], color.filled())
        }))
        .map_err(plot_error)?;
    Ok(())
}

fn curve_json(c: &Curve) -> Value {
    let mut value = json!({
        "label": c.label,
        "params": vibro::io::params_json_of(&c.params),
        "theory": { "x": c.theory_x, "pdf": c.theory_y, "loss": c.loss },
        "monte_carlo": {
            "bin_centres": c.centers, "density": c.density, "stderr": c.stderr,
            "scheme": c.scheme, "dt": c.dt, "paths": c.paths, "time_per_path": c.time, "seed": SEED,
        },
        "l1": c.l1,
        "hellinger": c.hellinger,
        "mean_energy": { "theory": c.mean_energy_theory, "monte_carlo": c.mean_energy_mc, "stderr": c.mean_energy_se },
        "exact": match &c.exact {
            Ok(e) => json!({ "x": c.theory_x, "pdf": e.y, "l1": e.l1, "mean_energy": e.mean_energy }),
            Err(reason) => json!({ "unavailable": reason }),
        },
    });
    if let Some(accuracy) = &c.accuracy {
        value["monte_carlo"]["tol"] = accuracy["tol"].clone();
        value["accuracy"] = accuracy.clone();
    }
    value
}

/// A panel's description: name, title, quantity, which settings, log axis.
struct PanelSpec {
    name: &'static str,
    title: &'static str,
    quantity: Quantity,
    settings: Vec<(bool, f64, f64)>,
    log_y: bool,
}

fn panels() -> Vec<PanelSpec> {
    let r_family: Vec<_> = R_FAMILY.iter().map(|&r| (false, r, 1.0)).collect();
    let f_family: Vec<_> = F_FAMILY.iter().map(|&f| (false, 0.99, f)).collect();
    let mut fig1 = r_family.clone();
    fig1.extend(f_family.iter().filter(|&&(_, _, f)| f != 1.0));
    vec![
        PanelSpec {
            name: "fig1",
            title: "Fig. 1: energy PDF p(H), several r (f = 1) and f (r = 0.99)",
            quantity: Quantity::Energy,
            settings: fig1,
            log_y: true,
        },
        PanelSpec {
            name: "fig2a",
            title: "Fig. 2(a): displacement PDF, f = 1",
            quantity: Quantity::Displacement,
            settings: r_family.clone(),
            log_y: false,
        },
        PanelSpec {
            name: "fig2b",
            title: "Fig. 2(b): displacement PDF, r = 0.99",
            quantity: Quantity::Displacement,
            settings: f_family.clone(),
            log_y: false,
        },
        PanelSpec {
            name: "fig3a",
            title: "Fig. 3(a): velocity PDF, f = 1",
            quantity: Quantity::Velocity,
            settings: r_family,
            log_y: false,
        },
        PanelSpec {
            name: "fig3b",
            title: "Fig. 3(b): velocity PDF, r = 0.99",
            quantity: Quantity::Velocity,
            settings: f_family,
            log_y: false,
        },
        PanelSpec {
            name: "fig4a",
            title: "Fig. 4(a): energy PDF p(H), eps = 0.1, small r",
            quantity: Quantity::Energy,
            settings: R_FIG4.iter().map(|&r| (true, r, 0.0)).collect(),
            log_y: true,
        },
    ]
}

fn label(fig4: bool, r: f64, f: f64) -> String {
    if fig4 {
        format!("r = {r}")
    } else {
        format!("r = {r}, f = {f}")
    }
}

/// Which of the paper's panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FigureName {
    /// p(H) for several r and f.
    Fig1,
    /// p_X1, f = 1, several r.
    Fig2a,
    /// p_X1, r = 0.99, several f.
    Fig2b,
    /// p_X2, f = 1, several r.
    Fig3a,
    /// p_X2, r = 0.99, several f.
    Fig3b,
    /// p(H) at eps = 0.1, small r.
    Fig4a,
    /// The joint density at eps = 0.1, theory beside Monte Carlo.
    Fig4b,
    /// Every panel and summary.md.
    All,
}

impl Named for FigureName {
    const ALL: &'static [Self] = &[
        FigureName::Fig1,
        FigureName::Fig2a,
        FigureName::Fig2b,
        FigureName::Fig3a,
        FigureName::Fig3b,
        FigureName::Fig4a,
        FigureName::Fig4b,
        FigureName::All,
    ];

    /// The file stem of the panel (`all`: every panel).
    fn name(self) -> &'static str {
        match self {
            FigureName::Fig1 => "fig1",
            FigureName::Fig2a => "fig2a",
            FigureName::Fig2b => "fig2b",
            FigureName::Fig3a => "fig3a",
            FigureName::Fig3b => "fig3b",
            FigureName::Fig4a => "fig4a",
            FigureName::Fig4b => "fig4b",
            FigureName::All => "all",
        }
    }

    fn help(self) -> &'static str {
        match self {
            FigureName::Fig1 => "p(H) for several r and f",
            FigureName::Fig2a => "p_X1, f = 1, several r",
            FigureName::Fig2b => "p_X1, r = 0.99, several f",
            FigureName::Fig3a => "p_X2, f = 1, several r",
            FigureName::Fig3b => "p_X2, r = 0.99, several f",
            FigureName::Fig4a => "p(H) at eps = 0.1, small r",
            FigureName::Fig4b => "The joint density at eps = 0.1, theory beside Monte Carlo",
            FigureName::All => "Every panel and summary.md",
        }
    }
}

/// A figure to draw: the panel (or all of them), the folder, the Monte Carlo's budget.
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRequest {
    /// The panel, or all of them.
    pub name: FigureName,
    /// The folder the SVG and JSON files go into.
    pub out_dir: std::path::PathBuf,
    /// The Monte Carlo's budget.
    pub budget: Budget,
}

/// Draws the panels of `request` into its folder; returns what it wrote, a line each.
///
/// # Errors
/// An unwritable folder, a setting the engine refuses, a failed drawing.
pub fn figure(request: &FigureRequest) -> Result<String, Error> {
    crate::drawing::register_font()?;
    let out = request.out_dir.clone();
    crate::folder::prepare_out_dir(&out)?;
    let wanted: Vec<&str> = match request.name {
        FigureName::All => vec!["fig1", "fig2a", "fig2b", "fig3a", "fig3b", "fig4a", "fig4b"],
        other => vec![other.name()],
    };
    let threads = threads_default();
    let points = if request.budget == Budget::Quick {
        80
    } else {
        200
    };
    let mut cache: BTreeMap<String, Setting> = BTreeMap::new();
    let mut report = String::new();
    let mut summary_rows = Vec::new();
    let ensure = |cache: &mut BTreeMap<String, Setting>,
                  fig4: bool,
                  r: f64,
                  f: f64,
                  joint: bool|
     -> Result<String, Error> {
        let key = format!("{fig4}-{r}-{f}-{joint}");
        if !cache.contains_key(&key) {
            let params = params_for(fig4, r, f)?;
            cache.insert(
                key.clone(),
                run_setting(
                    params,
                    label(fig4, r, f),
                    LossModel::Paper,
                    request.budget,
                    joint,
                    threads,
                )?,
            );
        }
        Ok(key)
    };
    for spec in panels().into_iter().filter(|p| wanted.contains(&p.name)) {
        let mut curves = Vec::new();
        for &(fig4, r, f) in &spec.settings {
            let key = ensure(&mut cache, fig4, r, f, fig4 && r == R_FIG4_JOINT)?;
            curves.push(curve(&cache[&key], spec.quantity, points)?);
        }
        let panel = Panel {
            name: spec.name.to_string(),
            title: spec.title.to_string(),
            quantity: spec.quantity,
            log_y: spec.log_y,
        };
        write_panel(&out, &panel, &curves, &mut summary_rows, &mut report)?;
    }
    if wanted.contains(&"fig4b") {
        let key = ensure(&mut cache, true, R_FIG4_JOINT, 0.0, true)?;
        let svg = out.join("fig4b.svg");
        let mut data = Value::Null;
        draw_tmp(&svg, |tmp| {
            data = draw_joint(tmp, &cache[&key])?;
            Ok(())
        })?;
        let data = json!({ "panel": "fig4b", "version": env!("CARGO_PKG_VERSION"), "seed": SEED, "scheme": "splitting", "joint": data });
        write_atomic(&out.join("fig4b.json"), &format!("{data}\n"))?;
        let _ = writeln!(report, "wrote {}", svg.display());
    }
    if request.name == FigureName::All {
        let generated = format!(
            "Generated by `vibro figure all{}` (vibro {})",
            match request.budget {
                Budget::Full => String::new(),
                Budget::Quick => " --quick".into(),
                Budget::Tol(t) => format!(" --tol {t}"),
            },
            env!("CARGO_PKG_VERSION")
        );
        let summary = summary_md(&summary_rows, &generated);
        write_atomic(&out.join("summary.md"), &summary)?;
        let _ = writeln!(report, "wrote {}", out.join("summary.md").display());
    }
    Ok(report)
}

/// A panel to draw: its file stem, title, density and axis.
pub(crate) struct Panel {
    pub name: String,
    pub title: String,
    pub quantity: Quantity,
    pub log_y: bool,
}

/// Draws `curves` into `NAME.svg`, writes their data to `NAME.json`, and adds their rows
/// to the summary.
pub(crate) fn write_panel(
    out: &Path,
    panel: &Panel,
    curves: &[Curve],
    summary: &mut Vec<SummaryRow>,
    report: &mut String,
) -> Result<(), Error> {
    let svg = out.join(format!("{}.svg", panel.name));
    let layout = Layout::of(curves, panel.log_y);
    draw_tmp(&svg, |tmp| {
        draw_lines(tmp, &panel.title, panel.quantity, curves, &layout)
    })?;
    let data = json!({
        "panel": panel.name,
        "title": panel.title,
        "legend": layout.json(),
        "version": env!("CARGO_PKG_VERSION"),
        "curves": curves.iter().map(curve_json).collect::<Vec<_>>(),
    });
    write_atomic(
        &out.join(format!("{}.json", panel.name)),
        &format!("{data}\n"),
    )?;
    for c in curves {
        summary.push(SummaryRow {
            panel: panel.name.clone(),
            label: c.label.clone(),
            l1: c.l1,
            hellinger: c.hellinger,
            theory: c.mean_energy_theory,
            monte_carlo: c.mean_energy_mc,
            stderr: c.mean_energy_se,
            exact: c.exact.as_ref().ok().map(|e| (e.l1, e.mean_energy)),
        });
    }
    let _ = writeln!(report, "wrote {}", svg.display());
    Ok(())
}

/// One curve's line of summary.md.
pub(crate) struct SummaryRow {
    panel: String,
    label: String,
    l1: f64,
    hellinger: f64,
    theory: f64,
    monte_carlo: f64,
    stderr: f64,
    /// The exact law's L1 distance to the Monte Carlo and its mean energy.
    exact: Option<(f64, f64)>,
}

pub(crate) fn summary_md(rows: &[SummaryRow], generated: &str) -> String {
    let mut s = String::from("# Averaged theory against Monte Carlo, per curve\n\n");
    let _ = writeln!(
        s,
        "{generated}, seed {SEED}, scheme splitting. L1 and Hellinger distances between the Monte Carlo histogram and the theory's bin probabilities (0 = identical; L1 at most 2, Hellinger at most 1). `diff/se`: Monte Carlo mean energy minus theory, in standard errors of the Monte Carlo.\n",
    );
    s.push_str("The exact columns: the exact stationary law (docs/theory.md, section 6) against the same Monte Carlo; its L1 distance is the Monte Carlo's own noise floor plus the exact solver's error.\n\n");
    s.push_str("`theory - MC`: the theory's mean energy against the Monte Carlo's (relative, within its noise); `theory - exact`: against the exact law's (its error proper).\n\n");
    s.push_str("| panel | curve | L1 | Hellinger | E[H] theory | E[H] Monte Carlo | diff/se | theory - MC | theory - exact | L1 exact | E[H] exact | exact diff/se |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for row in rows {
        let (th, mc, se) = (row.theory, row.monte_carlo, row.stderr);
        let exact = row
            .exact
            .map_or("| n/a | n/a | n/a | n/a".to_string(), |(l1, e)| {
                format!(
                    "| {:+.3} % | {l1:.4} | {e:.5} | {:+.1}",
                    100.0 * (th - e) / e,
                    (mc - e) / se
                )
            });
        let _ = writeln!(
            s,
            "| {} | {} | {:.4} | {:.4} | {th:.5} | {mc:.5} +- {se:.5} | {:+.1} | {:+.1} % {exact} |",
            row.panel,
            row.label,
            row.l1,
            row.hellinger,
            (mc - th) / se,
            100.0 * (th - mc) / mc
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::{emptiest_corner, headroom, SeriesLabelPosition};

    /// A density falling from the stop leaves the upper right free; a wide peak above a
    /// flat curve leaves no corner free until headroom is added, and then the upper band
    /// is free.
    #[test]
    fn the_legend_goes_where_no_data_lie() {
        let falling: Vec<(f64, f64)> = (0..100)
            .map(|k| (k as f64 / 99.0, (-6.0 * k as f64 / 99.0).exp()))
            .collect();
        let (corner, under) = emptiest_corner(&falling, (0.0, 1.0), 1.08, false);
        assert_eq!((corner, under), (SeriesLabelPosition::UpperRight, 0));
        // A wide peak above a curve that stays near zero across the frame.
        let wide = |x: f64| 0.25 + (-4.0 * (x - 0.5) * (x - 0.5)).exp();
        let peak: Vec<(f64, f64)> = (0..201)
            .map(|k| k as f64 / 200.0)
            .flat_map(|x| [(x, wide(x)), (x, 0.05)])
            .collect();
        let (_, under) = emptiest_corner(&peak, (0.0, 1.0), 1.35, false);
        assert!(under > 0);
        let (_, under) = emptiest_corner(&peak, (0.0, 1.0), headroom(1.35, false), false);
        assert_eq!(under, 0);
        // On a log axis the same: four decades below the top, headroom above it.
        let (_, under) = emptiest_corner(&peak, (0.0, 1.0), headroom(1.35, true), true);
        assert_eq!(under, 0);
    }
}
