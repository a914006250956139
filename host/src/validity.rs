//! `vibro validity`: where the averaged theory holds. For the Figs 1-3 setting
//! (`a = b = c = 1`, `f = 1`) over a grid of `r` and `eps`, every loss model is judged
//! against a Monte Carlo of the impacting system in mean energy, impact rate, and the
//! L1 distances of `p(H)`, `p_X1`, `p_X2`. Writes `map.md`, `map.json` and one heat map
//! (SVG) per quantity.
//!
//! Each cell runs the splitting scheme at two steps, `DT` and `DT / 2`. The finer run is
//! the estimate; the difference between the two is printed as the step effect, so a
//! reader sees where the step bias is negligible. The impact rate converges only at
//! first order in the step (chatter at the stop), so it is extrapolated as
//! `2 nu(DT/2) - nu(DT)`, with the same difference shown.

use crate::cli::ValidityArgs;
use crate::compare::{bin_shares, compare_run, distances};
use crate::ensemble::{self, Ensemble, EnsembleSpec, Ranges, SchemeKind};
use crate::error::CliError;
use crate::figure::{draw_tmp, write_atomic};
use crate::law::Law;
use crate::output::{format_number, prepare_out_dir, register_font};
use crate::simulate::threads_default;
use plotters::prelude::*;
use serde_json::{json, Value};
use std::fmt::Write as _;
use vibro_core::sim::{Chatter, Histogram};
use vibro_core::{Averaged, LossModel, Params};

/// Restitution coefficients of the map.
pub const R_GRID: [f64; 7] = [0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99];
/// Small-parameter scales of the map.
pub const EPS_GRID: [f64; 4] = [0.001, 0.01, 0.1, 0.3];
/// Seed of every run of the map.
pub const SEED: u64 = 2026;
/// The coarse step; the fine step is half of it.
const DT: f64 = 0.05;
/// Paths per run (the standard errors come from their spread).
const PATHS: u64 = 256;
/// Histogram bins.
const BINS: usize = 40;
/// Relative standard error of the mean energy wanted per run (`--quick`: ten times
/// larger, a hundredth of the work).
const TARGET_SE: f64 = 0.001;

/// The quantities judged, in the order of the tables.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    MeanEnergy,
    ImpactRate,
    L1Energy,
    L1Displacement,
    L1Velocity,
}

impl Quantity {
    const ALL: [Quantity; 5] = [
        Quantity::MeanEnergy,
        Quantity::ImpactRate,
        Quantity::L1Energy,
        Quantity::L1Displacement,
        Quantity::L1Velocity,
    ];

    fn key(self) -> &'static str {
        match self {
            Quantity::MeanEnergy => "mean_energy",
            Quantity::ImpactRate => "impact_rate",
            Quantity::L1Energy => "l1_energy",
            Quantity::L1Displacement => "l1_displacement",
            Quantity::L1Velocity => "l1_velocity",
        }
    }

    fn title(self) -> &'static str {
        match self {
            Quantity::MeanEnergy => "relative error of the mean energy E[H]",
            Quantity::ImpactRate => "relative error of the impact rate",
            Quantity::L1Energy => "L1 distance of p(H)",
            Quantity::L1Displacement => "L1 distance of p_X1",
            Quantity::L1Velocity => "L1 distance of p_X2",
        }
    }

    /// Signed relative errors for the moments, distances for the densities.
    fn is_relative(self) -> bool {
        matches!(self, Quantity::MeanEnergy | Quantity::ImpactRate)
    }
}

/// The Monte Carlo side of one cell.
struct McCell {
    mean_energy: f64,
    mean_energy_se: f64,
    /// Fine minus coarse mean energy.
    mean_energy_step: f64,
    impact_rate: f64,
    impact_rate_se: f64,
    /// Fine minus coarse impact rate.
    impact_rate_step: f64,
    /// L1 distance between the fine and the coarse histograms of `H`, `x`, `v`: the
    /// floor below which no theory's L1 can be told apart (noise and step together).
    l1_floor: [f64; 3],
    path_steps: u64,
    wall_seconds: f64,
    dt_fine: f64,
    sampled_time: f64,
}

/// One theory in one cell.
struct TheoryCell {
    values: [f64; 5],
    mean_energy: f64,
    impact_rate: f64,
}

struct Cell {
    params: Params,
    r: f64,
    eps: f64,
    mc: McCell,
    theories: Vec<TheoryCell>,
}

fn run_cell(r: f64, eps: f64, quick: bool, threads: usize) -> Result<Cell, CliError> {
    let params = Params::new(1.0, 1.0, 1.0, 1.0, r, eps)?;
    let theories: Vec<Law> = LossModel::ALL
        .iter()
        .map(|&m| Ok(Law::Averaged(Box::new(Averaged::new(params, m)?))))
        .collect::<Result<_, CliError>>()?;
    let highest_mean = theories
        .iter()
        .map(|t| t.mean_energy())
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .fold(0.0, f64::max);
    let h_max = 8.0 * highest_mean;
    let tau = ensemble::relaxation_time(&params);
    let se = if quick { 10.0 * TARGET_SE } else { TARGET_SE };
    // Integrated autocorrelation of H ~ 1/tau and a coefficient of variation ~ 1 give
    // se^2 ~ 2 tau / T for T path-time units sampled in all.
    let total_time = 2.0 * tau / (se * se);
    let spec = |dt: f64| EnsembleSpec {
        params,
        scheme: SchemeKind::Splitting,
        dt,
        chatter: Chatter::default(),
        burn: 10.0 * tau,
        time: total_time / PATHS as f64,
        sample_every: 4,
        paths: PATHS,
        path_range: (0, PATHS),
        seed: SEED,
        bins: BINS,
        joint_bins: 0,
        ranges: Ranges {
            energy_max: h_max,
            x_max: params.amplitude_sq(h_max).sqrt(),
            v_max: (2.0 * h_max).sqrt(),
        },
    };
    let coarse = ensemble::run(&spec(DT), threads)?;
    let fine = ensemble::run(&spec(0.5 * DT), threads)?;
    let mc = mc_cell(&coarse, &fine);
    let theories = theories
        .iter()
        .map(|t| theory_cell(t, &fine, &mc))
        .collect::<Result<_, _>>()?;
    Ok(Cell {
        params,
        r,
        eps,
        mc,
        theories,
    })
}

fn mc_cell(coarse: &Ensemble, fine: &Ensemble) -> McCell {
    let (e_c, e_f) = (coarse.mean_energy(), fine.mean_energy());
    let (n_c, n_f) = (coarse.impact_rate(), fine.impact_rate());
    let floor = |pick: fn(&Ensemble) -> &Histogram<{ ensemble::MAX_BINS }>| {
        distances(pick(fine), &bin_shares(pick(coarse))).l1
    };
    McCell {
        mean_energy: e_f.value,
        mean_energy_se: e_f.stderr.unwrap_or(f64::NAN),
        mean_energy_step: e_f.value - e_c.value,
        // First-order Richardson extrapolation of the rate (see the module docs).
        impact_rate: 2.0 * n_f.value - n_c.value,
        impact_rate_se: (4.0 * n_f.stderr.unwrap_or(f64::NAN).powi(2)
            + n_c.stderr.unwrap_or(f64::NAN).powi(2))
        .sqrt(),
        impact_rate_step: n_f.value - n_c.value,
        l1_floor: [
            floor(|e| &e.histograms.energy),
            floor(|e| &e.histograms.displacement),
            floor(|e| &e.histograms.velocity),
        ],
        path_steps: coarse.path_steps + fine.path_steps,
        wall_seconds: coarse.wall_seconds + fine.wall_seconds,
        dt_fine: fine.spec.dt,
        sampled_time: fine.sampled_time() * PATHS as f64,
    }
}

fn theory_cell(theory: &Law, fine: &Ensemble, mc: &McCell) -> Result<TheoryCell, CliError> {
    let cmp = compare_run(fine, theory)?;
    Ok(TheoryCell {
        values: [
            cmp.theory_mean_energy / mc.mean_energy - 1.0,
            cmp.theory_impact_rate / mc.impact_rate - 1.0,
            cmp.pdfs[0].1.l1,
            cmp.pdfs[1].1.l1,
            cmp.pdfs[2].1.l1,
        ],
        mean_energy: cmp.theory_mean_energy,
        impact_rate: cmp.theory_impact_rate,
    })
}

/// The loss model of each theory column, with `corrected` marked.
fn theory_label(model: LossModel) -> String {
    if model == LossModel::CORRECTED {
        format!("{} (= corrected)", model.name())
    } else {
        model.name().to_string()
    }
}

/// Runs `vibro validity`.
pub fn validity(args: &ValidityArgs) -> Result<String, CliError> {
    register_font()?;
    prepare_out_dir(&args.out)?;
    let threads = args.threads.unwrap_or_else(threads_default);
    if threads == 0 {
        return Err(CliError::usage("--threads must be at least 1"));
    }
    let mut cells = Vec::new();
    let mut log = String::new();
    for &eps in &EPS_GRID {
        for &r in &R_GRID {
            let cell = run_cell(r, eps, args.quick, threads)?;
            let _ = writeln!(
                log,
                "eps = {eps}, r = {r}: {:.1} s, E[H] = {} +- {}",
                cell.mc.wall_seconds,
                format_number(cell.mc.mean_energy),
                format_number(cell.mc.mean_energy_se)
            );
            eprintln!("{}", log.lines().last().unwrap_or_default());
            cells.push(cell);
        }
    }
    let json_text = format!("{:#}\n", map_json(&cells, args.quick));
    let md = map_md(&cells, args.quick);
    for q in Quantity::ALL {
        let path = args.out.join(format!("{}.svg", q.key()));
        draw_tmp(&path, |tmp| draw_heat_map(tmp, q, &cells))?;
    }
    write_atomic(&args.out.join("map.json"), &json_text)?;
    write_atomic(&args.out.join("map.md"), &md)?;
    let best = summary(&cells);
    Ok(format!(
        "{best}wrote map.md, map.json and {} heat maps to {}\n",
        Quantity::ALL.len(),
        args.out.display()
    ))
}

/// The worst mean-energy error of each theory where `r >= 0.7` and `eps <= 0.01`, and
/// over the whole map.
fn summary(cells: &[Cell]) -> String {
    let mut out = String::from("worst |mean-energy error|: r >= 0.7 and eps <= 0.01 / whole map\n");
    for (k, model) in LossModel::ALL.iter().enumerate() {
        let worst = |keep: &dyn Fn(&Cell) -> bool| {
            cells
                .iter()
                .filter(|c| keep(c))
                .map(|c| c.theories[k].values[0].abs())
                .fold(0.0, f64::max)
        };
        let target = worst(&|c: &Cell| c.r >= 0.7 && c.eps <= 0.01);
        let all = worst(&|_| true);
        let _ = writeln!(
            out,
            "  {:<22} {:>6.2} % / {:>6.2} %",
            theory_label(*model),
            100.0 * target,
            100.0 * all
        );
    }
    out
}

fn map_json(cells: &[Cell], quick: bool) -> Value {
    let cells: Vec<Value> = cells
        .iter()
        .map(|c| {
            let mut theories = json!({});
            for (model, t) in LossModel::ALL.iter().zip(&c.theories) {
                let mut v = json!({
                    "loss_factor": model.factor(&c.params),
                    "mean_energy": t.mean_energy,
                    "impact_rate": t.impact_rate,
                });
                for (q, value) in Quantity::ALL.iter().zip(t.values) {
                    v[if q.is_relative() {
                        format!("{}_rel_error", q.key())
                    } else {
                        q.key().to_string()
                    }] = json!(value);
                }
                theories[model.name()] = v;
            }
            json!({
                "r": c.r,
                "eps": c.eps,
                "monte_carlo": {
                    "mean_energy": { "value": c.mc.mean_energy, "stderr": c.mc.mean_energy_se, "step_effect": c.mc.mean_energy_step },
                    "impact_rate": { "value": c.mc.impact_rate, "stderr": c.mc.impact_rate_se, "step_effect": c.mc.impact_rate_step },
                    "l1_floor": { "energy": c.mc.l1_floor[0], "displacement": c.mc.l1_floor[1], "velocity": c.mc.l1_floor[2] },
                    "dt": [DT, c.mc.dt_fine],
                    "paths": PATHS,
                    "sampled_time_all_paths": c.mc.sampled_time,
                    "path_steps": c.mc.path_steps,
                    "wall_seconds": c.mc.wall_seconds,
                },
                "theories": theories,
            })
        })
        .collect();
    json!({
        "setting": { "a": 1.0, "b": 1.0, "c": 1.0, "f": 1.0, "scheme": "splitting", "seed": SEED, "quick": quick },
        "corrected": LossModel::CORRECTED.name(),
        "cells": cells,
    })
}

/// Four significant digits, for tables.
fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

fn percent(x: f64) -> String {
    format!("{:+.2}", 100.0 * x)
}

fn map_md(cells: &[Cell], quick: bool) -> String {
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Validity map of the averaged theory\n\nGenerated by `vibro validity{}` (vibro {}). Setting of Figs 1-3: a = b = c = 1, f = 1, so b_e = c_e = eps, f_e = sqrt(eps). Monte Carlo: splitting scheme, {PATHS} paths, seed {SEED}, steps {DT} and {}; the finer run is the estimate, the impact rate is extrapolated to step 0 at first order. Relative errors are (theory - MC) / MC in %.\n",
        if quick { " --quick" } else { "" },
        env!("CARGO_PKG_VERSION"),
        0.5 * DT
    );
    let header = |md: &mut String, first: &str| {
        let _ = write!(md, "| {first} |");
        for r in R_GRID {
            let _ = write!(md, " r = {r} |");
        }
        let _ = write!(md, "\n|---|");
        for _ in R_GRID {
            let _ = write!(md, "---|");
        }
        md.push('\n');
    };
    let cell_at = |eps: f64, r: f64| cells.iter().find(|c| c.eps == eps && c.r == r);
    // One row per eps, one column per r, each cell formatted by `entry`.
    let grid = |md: &mut String, title: &str, entry: &dyn Fn(&Cell) -> String| {
        let _ = writeln!(md, "## {title}\n");
        header(md, "eps");
        for eps in EPS_GRID {
            let _ = write!(md, "| {eps} |");
            for r in R_GRID {
                if let Some(c) = cell_at(eps, r) {
                    let _ = write!(md, " {} |", entry(c));
                }
            }
            md.push('\n');
        }
        md.push('\n');
    };
    let with_error = |value: f64, se: f64, step: f64| {
        format!(
            "{} ({:.2}, {})",
            sig4(value),
            100.0 * se / value,
            percent(step / value)
        )
    };
    grid(
        &mut md,
        "Monte Carlo: mean energy (relative standard error, step effect fine - coarse, both in %)",
        &|c| with_error(c.mc.mean_energy, c.mc.mean_energy_se, c.mc.mean_energy_step),
    );
    grid(
        &mut md,
        "Monte Carlo: impact rate (relative standard error, step effect, both in %)",
        &|c| with_error(c.mc.impact_rate, c.mc.impact_rate_se, c.mc.impact_rate_step),
    );
    grid(
        &mut md,
        "Monte Carlo floor of the L1 distances (fine against coarse histogram: p(H) / p_X1 / p_X2)",
        &|c| {
            let f = c.mc.l1_floor;
            format!("{:.3} / {:.3} / {:.3}", f[0], f[1], f[2])
        },
    );
    for (qi, q) in Quantity::ALL.iter().enumerate() {
        let _ = writeln!(
            md,
            "## {}{}\n",
            q.title(),
            if q.is_relative() { " (%)" } else { "" }
        );
        header(&mut md, "eps, theory");
        for eps in EPS_GRID {
            for (k, model) in LossModel::ALL.iter().enumerate() {
                let _ = write!(md, "| {eps}, {} |", theory_label(*model));
                for r in R_GRID {
                    if let Some(c) = cell_at(eps, r) {
                        let v = c.theories[k].values[qi];
                        if q.is_relative() {
                            let _ = write!(md, " {} |", percent(v));
                        } else {
                            let _ = write!(md, " {v:.3} |");
                        }
                    }
                }
                md.push('\n');
            }
        }
    }
    let _ = writeln!(
        md,
        "\n## Worst |mean-energy error| (%)\n\n{}",
        summary(cells)
            .lines()
            .skip(1)
            .map(|l| format!("    {}\n", l.trim()))
            .collect::<String>()
    );
    md
}

fn plot_error(e: impl std::fmt::Display) -> CliError {
    CliError::internal(format!("cannot draw the heat map: {e}"))
}

/// A colour for `|value|` on a log scale from 1e-3 (or 1e-2 for L1) to 1.
fn colour(value: f64, relative: bool) -> RGBColor {
    let lo: f64 = if relative { 1e-3 } else { 1e-2 };
    let t = ((value.abs().max(lo).ln() - lo.ln()) / (1.0f64.ln() - lo.ln())).clamp(0.0, 1.0);
    // White-yellow-red: readable with black text at every level.
    let (r, g, b) = if t < 0.5 {
        (255.0, 255.0, 255.0 * (1.0 - 2.0 * t))
    } else {
        (255.0, 255.0 * (1.0 - 1.6 * (t - 0.5)), 0.0)
    };
    RGBColor(r as u8, g as u8, b as u8)
}

/// One heat map: a panel per loss model, `r` across, `eps` down, the value in each cell.
fn draw_heat_map(path: &std::path::Path, q: Quantity, cells: &[Cell]) -> Result<(), CliError> {
    let qi = Quantity::ALL.iter().position(|&x| x == q).unwrap_or(0);
    let (cell_w, cell_h) = (78i32, 44i32);
    let (left, top) = (70i32, 70i32);
    let panel_w = left + cell_w * R_GRID.len() as i32 + 20;
    let panel_h = top + cell_h * EPS_GRID.len() as i32 + 50;
    let panels = LossModel::ALL.len() as i32;
    let root = SVGBackend::new(
        path,
        (
            (panel_w * 2) as u32,
            (panel_h * ((panels + 1) / 2) + 70) as u32,
        ),
    )
    .into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let title = format!(
        "{}{} against the Monte Carlo (a = b = c = f = 1)",
        q.title(),
        if q.is_relative() { " in %" } else { "" }
    );
    root.draw(&Text::new(title, (20, 12), ("sans-serif", 20).into_font()))
        .map_err(plot_error)?;
    let scale = if q.is_relative() {
        "colour: |value| on a log scale, white at 0.1 % or less, red at 100 %"
    } else {
        "colour: L1 on a log scale, white at 0.01 or less, red at 1; compare with the Monte Carlo floor in map.md"
    };
    root.draw(&Text::new(
        scale,
        (20, panel_h * ((panels + 1) / 2) + 45),
        ("sans-serif", 14).into_font(),
    ))
    .map_err(plot_error)?;
    let text = |s: String, x: i32, y: i32, size: u32| {
        Text::new(s, (x, y), ("sans-serif", size).into_font())
    };
    for (k, model) in LossModel::ALL.iter().enumerate() {
        let ox = (k as i32 % 2) * panel_w;
        let oy = 40 + (k as i32 / 2) * panel_h;
        root.draw(&text(
            format!("theory: {}", theory_label(*model)),
            ox + left,
            oy + 10,
            16,
        ))
        .map_err(plot_error)?;
        for (i, r) in R_GRID.iter().enumerate() {
            root.draw(&text(
                format!("r = {r}"),
                ox + left + cell_w * i as i32 + 14,
                oy + top - 22,
                13,
            ))
            .map_err(plot_error)?;
        }
        for (j, eps) in EPS_GRID.iter().enumerate() {
            let y0 = oy + top + cell_h * j as i32;
            root.draw(&text(format!("eps = {eps}"), ox + 4, y0 + 15, 12))
                .map_err(plot_error)?;
            for (i, r) in R_GRID.iter().enumerate() {
                let Some(c) = cells.iter().find(|c| c.eps == *eps && c.r == *r) else {
                    continue;
                };
                let v = c.theories[k].values[qi];
                let x0 = ox + left + cell_w * i as i32;
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + cell_w, y0 + cell_h)],
                    colour(v, q.is_relative()).filled(),
                ))
                .map_err(plot_error)?;
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + cell_w, y0 + cell_h)],
                    BLACK.mix(0.3).stroke_width(1),
                ))
                .map_err(plot_error)?;
                let label = if q.is_relative() {
                    percent(v)
                } else {
                    format!("{v:.3}")
                };
                root.draw(&text(label, x0 + 14, y0 + 14, 14))
                    .map_err(plot_error)?;
            }
        }
    }
    root.present().map_err(plot_error)
}
