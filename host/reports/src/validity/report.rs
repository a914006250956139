//! The map's tables (`map.md`) and numbers (`map.json`).

use super::{axes, theory_label, Cell, Quantity, DT, EXACT_TOL, PATHS, SEED};
use crate::provenance::provenance;
use serde_json::{json, Value};
use std::fmt::Write as _;
use vibro::engine::impact_speeds;
use vibro_core::LossModel;

pub(super) fn map_json(cells: &[Cell], quick: bool) -> Value {
    let cells: Vec<Value> = cells.iter().map(cell_json).collect();
    json!({
        "setting": { "a": 1.0, "b": 1.0, "c": 1.0, "f": 1.0, "scheme": "splitting", "seed": SEED, "quick": quick },
        "reference": "exact",
        "corrected": LossModel::CORRECTED.name(),
        "cells": cells,
    })
}

fn cell_json(c: &Cell) -> Value {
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
    let (e, mc) = (&c.exact, &c.mc);
    let mut value = json!({
        "r": c.r,
        "eps": c.eps,
        "exact": {
            "mean_energy": { "value": e.mean_energy, "error_estimate": e.mean_energy_estimate },
            "impact_rate": { "value": e.impact_rate, "error_estimate": e.impact_rate_estimate },
            "rate_above_half_scale": { "value": e.rate_above.0, "error_estimate": e.rate_above.1 },
            "velocity_asymmetry_l1": e.velocity_asymmetry,
            "cells": e.cells,
            "seconds": e.seconds,
        },
        "monte_carlo": {
            "mean_energy": { "value": mc.mean_energy, "stderr": mc.mean_energy_se, "step_effect": mc.mean_energy_step },
            "impact_rate": { "value": mc.impact_rate, "stderr": mc.impact_rate_se, "step_effect": mc.impact_rate_step },
            "rate_above_half_scale": { "value": mc.rate_above.0, "stderr": mc.rate_above.1 },
            "l1_floor": { "energy": mc.l1_floor[0], "displacement": mc.l1_floor[1], "velocity": mc.l1_floor[2] },
            "against_exact": {
                "mean_energy_diff_in_stderr": c.mean_energy_z(),
                "impact_rate_rel_diff": c.impact_rate_gap(),
                "rate_above_half_scale_rel_diff": c.rate_above_gap(),
                "l1_energy": mc.l1_exact[0],
                "l1_displacement": mc.l1_exact[1],
                "l1_velocity": mc.l1_exact[2],
            },
            "dt": [mc.dt_coarse, mc.dt_fine],
            "paths": PATHS,
            "sampled_time_all_paths": mc.sampled_time,
            "path_steps": mc.path_steps,
            "wall_seconds": mc.wall_seconds,
        },
        "theories": theories,
    });
    if let Some(accuracy) = &c.mc.accuracy {
        value["monte_carlo"]["tol"] = accuracy["tol"].clone();
        value["monte_carlo"]["accuracy"] = accuracy.clone();
    }
    value
}

/// Four significant digits, for tables.
fn sig4(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let digits = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}

pub(super) fn percent(x: f64) -> String {
    format!("{:+.3}", 100.0 * x)
}

/// A markdown table with one row per `eps` and one column per `r`.
struct Tables<'a> {
    md: String,
    cells: &'a [Cell],
    /// The values of `r` across and of `eps` down.
    rs: Vec<f64>,
    epss: Vec<f64>,
}

impl Tables<'_> {
    fn header(&mut self, first: &str) {
        let _ = write!(self.md, "| {first} |");
        for r in &self.rs {
            let _ = write!(self.md, " r = {r} |");
        }
        let _ = write!(self.md, "\n|---|");
        for _ in &self.rs {
            let _ = write!(self.md, "---|");
        }
        self.md.push('\n');
    }

    fn cell_at(&self, eps: f64, r: f64) -> Option<&Cell> {
        self.cells.iter().find(|c| c.eps == eps && c.r == r)
    }

    /// Row `label` at `eps`: each cell formatted by `entry`.
    fn row(&mut self, label: &str, eps: f64, entry: &dyn Fn(&Cell) -> String) {
        let mut line = format!("| {label} |");
        for &r in &self.rs {
            if let Some(c) = self.cell_at(eps, r) {
                let _ = write!(line, " {} |", entry(c));
            }
        }
        self.md.push_str(&line);
        self.md.push('\n');
    }

    /// A section of one row per `eps`.
    fn grid(&mut self, title: &str, entry: &dyn Fn(&Cell) -> String) {
        let _ = writeln!(self.md, "## {title}\n");
        self.header("eps");
        for eps in self.epss.clone() {
            self.row(&eps.to_string(), eps, entry);
        }
        self.md.push('\n');
    }

    /// A section of one row per `eps` and theory.
    fn theory_grid(&mut self, q: Quantity) {
        let unit = if q.is_relative() { " (%)" } else { "" };
        let _ = writeln!(self.md, "## {} against the exact law{unit}\n", q.title());
        self.header("eps, theory");
        for eps in self.epss.clone() {
            for (k, model) in LossModel::ALL.iter().enumerate() {
                let entry = |c: &Cell| q.format(c.theories[k].values[q.index()]);
                self.row(&format!("{eps}, {}", theory_label(*model)), eps, &entry);
            }
        }
        self.md.push('\n');
    }
}

pub(super) fn map_md(cells: &[Cell], quick: bool) -> String {
    let tol = if quick { 10.0 * EXACT_TOL } else { EXACT_TOL };
    let steps = match cells.first().and_then(|c| c.mc.accuracy.as_ref()) {
        Some(accuracy) => format!(
            "the fine run's step and time chosen per cell by --tol {} (each cell's in map.json), the coarse run at twice the step",
            accuracy["tol"]
        ),
        None => format!("steps {DT} and {}", 0.5 * DT),
    };
    let (rs, epss) = axes(cells);
    let mut t = Tables {
        md: String::new(),
        cells,
        rs,
        epss,
    };
    let _ = writeln!(
        t.md,
        "# Validity map of the averaged theory\n\n{}\n\nSetting of Figs 1-3: a = b = c = 1, f = 1, so b_e = c_e = eps, f_e = sqrt(eps). Reference: the exact stationary law (Fokker-Planck, bulk moments to --tol {tol:e}). Relative errors are (theory - exact) / exact in %; L1 distances are between densities, with no histogram. Check of the reference: Monte Carlo, splitting scheme, {PATHS} paths, seed {SEED}, {steps}; the finer run is the estimate, the impact rate is extrapolated to step 0 at first order. The exact impact rate is the total over all impacts, a limit in the depth of velocity resolved (docs/theory.md, section 7).\n",
        provenance(),
    );
    t.grid("Exact law: mean energy (estimated relative error)", &|c| {
        format!(
            "{} ({:.0e})",
            sig4(c.exact.mean_energy),
            c.exact.mean_energy_estimate
        )
    });
    t.grid("Exact law: impact rate (estimated relative error)", &|c| {
        format!(
            "{} ({:.0e})",
            sig4(c.exact.impact_rate),
            c.exact.impact_rate_estimate
        )
    });
    t.grid(
        "Exact law: rate of impacts faster than half the velocity scale (estimated relative error)",
        &|c| {
            format!(
                "{} ({:.0e})",
                sig4(c.exact.rate_above.0),
                c.exact.rate_above.1
            )
        },
    );
    t.grid(
        "Exact law: asymmetry of p_X2 (L1 distance to its mirror image; half of it bounds every symmetric theory's L1 of p_X2 from below)",
        &|c| format!("{:.4}", c.exact.velocity_asymmetry),
    );
    monte_carlo_tables(&mut t);
    for q in Quantity::ALL {
        t.theory_grid(q);
    }
    let _ = writeln!(
        t.md,
        "## Worst cases\n\n{}",
        super::summary(cells)
            .lines()
            .map(|l| format!("    {}\n", l.trim()))
            .collect::<String>()
    );
    t.md
}

fn monte_carlo_tables(t: &mut Tables) {
    let with_error = |value: f64, se: f64, step: f64| {
        format!(
            "{} ({:.2}, {})",
            sig4(value),
            100.0 * se / value,
            percent(step / value)
        )
    };
    t.grid(
        "Monte Carlo: mean energy (relative standard error, step effect fine - coarse, both in %)",
        &|c| with_error(c.mc.mean_energy, c.mc.mean_energy_se, c.mc.mean_energy_step),
    );
    t.grid(
        "Monte Carlo against the exact law: mean energy, difference in standard errors",
        &|c| format!("{:+.2}", c.mean_energy_z()),
    );
    t.grid(
        "Monte Carlo: impact rate (relative standard error, step effect, both in %)",
        &|c| with_error(c.mc.impact_rate, c.mc.impact_rate_se, c.mc.impact_rate_step),
    );
    t.grid(
        "Monte Carlo against the exact law: impact rate, relative difference in % (the Monte Carlo misses slow impacts at small r; docs/theory.md, section 7)",
        &|c| percent(c.impact_rate_gap()),
    );
    t.grid(
        "Monte Carlo against the exact law: rate of impacts faster than half the velocity scale, difference in standard errors (* where that speed is below 4 f_e sqrt(dt) of the finer step, not resolved: docs/theory.md, section 7)",
        &|c| {
            let speed = impact_speeds::half_scale_speed(&c.params).unwrap_or(f64::NAN);
            format!(
                "{:+.2}{}",
                (c.mc.rate_above.0 - c.exact.rate_above.0) / c.mc.rate_above.1,
                impact_speeds::unresolved_mark(speed, &c.params, c.mc.dt_fine)
            )
        },
    );
    t.grid(
        "Monte Carlo against the exact law: L1 on the histograms' bins, p(H) / p_X1 / p_X2 (floor: fine against coarse histogram)",
        &|c| {
            let (e, f) = (c.mc.l1_exact, c.mc.l1_floor);
            format!(
                "{:.3} / {:.3} / {:.3} ({:.3} / {:.3} / {:.3})",
                e[0], e[1], e[2], f[0], f[1], f[2]
            )
        },
    );
}
