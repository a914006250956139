//! One SVG heat map per quantity: a panel per loss model, `r` across, `eps` down.

use super::report::percent;
use super::{theory_label, Cell, Quantity, EPS_GRID, R_GRID};
use crate::error::CliError;
use crate::io::plot_error;
use plotters::prelude::*;
use vibro_core::LossModel;

/// A colour for `|value|` on a log scale from 1e-4 (or 1e-3 for L1) to 1.
fn colour(value: f64, relative: bool) -> RGBColor {
    let lo: f64 = if relative { 1e-4 } else { 1e-3 };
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
pub(super) fn draw(path: &std::path::Path, q: Quantity, cells: &[Cell]) -> Result<(), CliError> {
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
        "{}{} against the exact law (a = b = c = f = 1)",
        q.title(),
        if q.is_relative() { " in %" } else { "" }
    );
    root.draw(&Text::new(title, (20, 12), ("sans-serif", 20).into_font()))
        .map_err(plot_error)?;
    let scale = if q.is_relative() {
        "colour: |value| on a log scale, white at 0.01 % or less, red at 100 %"
    } else {
        "colour: L1 on a log scale, white at 0.001 or less, red at 1"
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
                    format!("{v:.4}")
                };
                root.draw(&text(label, x0 + 14, y0 + 14, 14))
                    .map_err(plot_error)?;
            }
        }
    }
    root.present().map_err(plot_error)
}
