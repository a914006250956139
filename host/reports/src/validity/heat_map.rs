//! One SVG heat map per quantity: a panel per loss model, `r` across, `eps` down.

use super::{axes, theory_label, Cell, Quantity};
use crate::drawing::plot_error;
use plotters::prelude::*;
use vibro::Error;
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

/// Pixel sizes of the heat map: one cell, the margins of a panel, a whole panel.
struct Layout {
    cell_w: i32,
    cell_h: i32,
    left: i32,
    top: i32,
    panel_w: i32,
    panel_h: i32,
}

impl Layout {
    /// The layout of `across` cells by `down` per panel.
    fn new(across: usize, down: usize) -> Self {
        let (cell_w, cell_h, left, top) = (78, 44, 70, 70);
        Layout {
            cell_w,
            cell_h,
            left,
            top,
            panel_w: left + cell_w * across as i32 + 20,
            panel_h: top + cell_h * down as i32 + 50,
        }
    }

    /// The height of the panels, two across.
    fn panels_height(&self) -> i32 {
        self.panel_h * ((LossModel::ALL.len() as i32 + 1) / 2)
    }
}

type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

fn text(s: String, x: i32, y: i32, size: u32) -> Text<'static, (i32, i32), String> {
    Text::new(s, (x, y), ("sans-serif", size).into_font())
}

/// One heat map: a panel per loss model, `r` across, `eps` down, the value in each cell.
pub(super) fn draw(path: &std::path::Path, q: Quantity, cells: &[Cell]) -> Result<(), Error> {
    let (rs, epss) = axes(cells);
    let layout = Layout::new(rs.len(), epss.len());
    let size = (layout.panel_w * 2, layout.panels_height() + 70);
    let root = SVGBackend::new(path, (size.0 as u32, size.1 as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let title = format!(
        "{}{} against the exact law (a = b = c = f = 1)",
        q.title(),
        if q.is_relative() { " in %" } else { "" }
    );
    root.draw(&text(title, 20, 12, 20)).map_err(plot_error)?;
    let scale = if q.is_relative() {
        "colour: |value| on a log scale, white at 0.01 % or less, red at 100 %"
    } else {
        "colour: L1 on a log scale, white at 0.001 or less, red at 1"
    };
    root.draw(&text(scale.into(), 20, layout.panels_height() + 45, 14))
        .map_err(plot_error)?;
    for k in 0..LossModel::ALL.len() {
        draw_panel(&root, &layout, k, q, cells, (&rs, &epss))?;
    }
    root.present().map_err(plot_error)
}

/// The panel of loss model `k`: its title, the `r` and `eps` labels and the cells.
fn draw_panel(
    root: &Area,
    layout: &Layout,
    k: usize,
    q: Quantity,
    cells: &[Cell],
    (rs, epss): (&[f64], &[f64]),
) -> Result<(), Error> {
    let ox = (k as i32 % 2) * layout.panel_w;
    let oy = 40 + (k as i32 / 2) * layout.panel_h;
    let label = format!("theory: {}", theory_label(LossModel::ALL[k]));
    root.draw(&text(label, ox + layout.left, oy + 10, 16))
        .map_err(plot_error)?;
    for (i, r) in rs.iter().enumerate() {
        let x = ox + layout.left + layout.cell_w * i as i32 + 14;
        root.draw(&text(format!("r = {r}"), x, oy + layout.top - 22, 13))
            .map_err(plot_error)?;
    }
    for (j, eps) in epss.iter().enumerate() {
        let y0 = oy + layout.top + layout.cell_h * j as i32;
        root.draw(&text(format!("eps = {eps}"), ox + 4, y0 + 15, 12))
            .map_err(plot_error)?;
        for (i, r) in rs.iter().enumerate() {
            let Some(c) = cells.iter().find(|c| c.eps == *eps && c.r == *r) else {
                continue;
            };
            let x0 = ox + layout.left + layout.cell_w * i as i32;
            draw_cell(root, layout, (x0, y0), c.theories[k].values[q.index()], q)?;
        }
    }
    Ok(())
}

/// One cell at `corner`: its colour, a frame and the value written in it.
fn draw_cell(
    root: &Area,
    layout: &Layout,
    (x0, y0): (i32, i32),
    v: f64,
    q: Quantity,
) -> Result<(), Error> {
    let corners = [(x0, y0), (x0 + layout.cell_w, y0 + layout.cell_h)];
    root.draw(&Rectangle::new(
        corners,
        colour(v, q.is_relative()).filled(),
    ))
    .map_err(plot_error)?;
    root.draw(&Rectangle::new(corners, BLACK.mix(0.3).stroke_width(1)))
        .map_err(plot_error)?;
    root.draw(&text(q.format(v), x0 + 14, y0 + 14, 14))
        .map_err(plot_error)
}
