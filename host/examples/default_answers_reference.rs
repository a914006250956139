//! Regenerates tests/reference/default_answers.txt: the exact law of nine models across
//! the command line's range, solved on every level up to 840 000 cells (two levels
//! beyond what `vibro stats` needs at its default tolerance), the judge of the default
//! answers of `vibro stats` and `vibro pdf` (tests/suite/default_answers.rs).
//!
//! ```sh
//! cargo run --release -p vibro --example default_answers_reference
//! ```
//!
//! About ten minutes and 4 GB. Rows: `model a b c f r eps`, then `stat KEY VALUE
//! ESTIMATE` (the totals over all impacts as `vibro stats` gives them), `rate SPEED VALUE
//! ESTIMATE` for the default ladder, and `pdf KIND X VALUE` at 20 points per density.

use std::fmt::Write;
use vibro::engine::impact_speeds::default_speeds;
use vibro::exact::Exact;
use vibro::law::PdfKind;
use vibro::named::Named;
use vibro::stats::exact_outputs;
use vibro_core::{Params, Statistic};

const MAX_CELLS: usize = 840_000;

/// The nine models `(a, b, c, f, r, eps)`; the last is below the exact solver's range
/// (the default answers fall back to `corrected` there, with a warning).
const MODELS: [[f64; 6]; 9] = [
    [1.0, 1.0, 1.0, 1.0, 0.9, 0.01],
    [3.0, 0.4, 1.5, 1.2, 0.45, 0.3],
    [1.0, 1.0, 1.0, 1.0, 0.3, 0.1],
    [1.0, 1.0, 1.0, 1.0, 1.0, 0.1],
    [1.0, 1.0, 100.0, 1.0, 0.7, 1.0],
    [0.01, 1.0, 1.0, 1.0, 0.7, 0.1],
    [1.0, 1.0, 1.0, 1.0, 0.9, 1e6],
    [2.0, 0.1, 0.5, 2.0, 0.6, 0.001],
    [1.0, 1.0, 1.0, 1.0, 0.15, 0.1],
];

/// Twenty points across the bulk of each density: the energy on `(0, 4 E[H])`, the
/// displacement on `(0, 3 sqrt(E[x^2]))`, the velocity on `(-3, 3) sqrt(E[v^2])`, cell
/// midpoints (none at the stop, where the density is singular).
fn points(kind: PdfKind, mean_energy: f64, mean_square: f64, velocity_variance: f64) -> Vec<f64> {
    let mid = |k: usize| (k as f64 + 0.5) / 20.0;
    (0..20)
        .map(|k| match kind {
            PdfKind::Energy => 4.0 * mean_energy * mid(k),
            PdfKind::Displacement => 3.0 * mean_square.sqrt() * mid(k),
            _ => 3.0 * velocity_variance.sqrt() * (2.0 * mid(k) - 1.0),
        })
        .collect()
}

fn main() {
    let mut out = String::from("# The exact law on every level up to 840 000 cells: host/examples/default_answers_reference.rs\n");
    for m in MODELS {
        let p = Params::new(m[0], m[1], m[2], m[3], m[4], m[5]).expect("a model");
        let _ = writeln!(
            out,
            "model {} {} {} {} {} {}",
            m[0], m[1], m[2], m[3], m[4], m[5]
        );
        let Ok(exact) = Exact::solve_to_budget(&p, MAX_CELLS) else {
            eprintln!("{m:?}: no exact law");
            continue;
        };
        let (values, estimates) = exact_outputs(&exact);
        for q in Statistic::ALL {
            let _ = writeln!(out, "stat {} {:e} {:e}", q.key(), values[q], estimates[q]);
        }
        let speeds = default_speeds(&p).expect("a ladder");
        for (u, (v, e)) in speeds.iter().zip(exact.rates_above(&speeds)) {
            let _ = writeln!(out, "rate {u:e} {v:e} {e:e}");
        }
        let (h, x2, v2) = (
            values[Statistic::MeanEnergy],
            values[Statistic::MeanSquareDisplacement],
            values[Statistic::VelocityVariance],
        );
        for kind in [PdfKind::Energy, PdfKind::Displacement, PdfKind::Velocity] {
            for x in points(kind, h, x2, v2) {
                let (value, _) = exact.pdf_with_error(kind, &[x]);
                let _ = writeln!(out, "pdf {} {x:e} {value:e}", kind.name());
            }
        }
        eprintln!("{m:?}: {} levels", exact.levels().len());
    }
    vibro::write_atomic(
        std::path::Path::new("tests/reference/default_answers.txt"),
        &out,
    )
    .expect("the table written");
}
