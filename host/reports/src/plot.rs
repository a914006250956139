//! `vibro plot`: the paper's kind of figure for any model. One parameter takes a list of
//! values; for each, a Monte Carlo (markers with error bars from path slices), the chosen
//! averaged theory (lines) and the exact law (dashes), in three panels: `p(H)`, `p_X1`,
//! `p_X2`. Writes `energy`, `displacement`, `velocity` (`.svg`, `.json`) and `summary.md`.

use crate::drawing::register_font;
use crate::figure::{curve, run_setting, summary_md, write_panel, Panel, Quantity, Setting};
use crate::folder::prepare_out_dir;
use crate::provenance::provenance;
use crate::Budget;
use vibro::engine::threads_default;
use vibro::io::write_atomic;
use vibro::law::Theory;
use vibro::Error;
use vibro::{Param, Params};

/// One colour per curve.
const MAX_CURVES: usize = 6;

/// A plot to draw: the parameter varied and its values with the model at each, the
/// averaged theory drawn as lines, the folder, the Monte Carlo's budget.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotRequest {
    /// The parameter the curves vary.
    pub vary: Param,
    /// Its values, each with the model it gives (at most six).
    pub settings: Vec<(f64, Params)>,
    /// The averaged theory of the lines.
    pub theory: Theory,
    /// The folder the files go into.
    pub out_dir: std::path::PathBuf,
    /// The Monte Carlo's budget.
    pub budget: Budget,
}

/// Draws the three panels of `request` and its summary; returns what it wrote.
///
/// # Errors
/// The exact law as the lines' theory (it is drawn as dashes anyway), more than six
/// curves, an unwritable folder, a setting the engine refuses.
pub fn plot(request: &PlotRequest) -> Result<String, Error> {
    // The figures' lines are an averaged theory's, defined for the paper's scene alone.
    if let Some((_, p)) = (request.settings.iter()).find(|(_, p)| !p.is_paper_scene()) {
        let param = if p.a() <= 0.0 {
            vibro_core::Param::A
        } else {
            vibro_core::Param::Stop
        };
        return Err(Error::invalid(
            param,
            "takes the model off the paper's scene (one stop at x = 0 of a single well), the only one vibro plot draws (its lines are an averaged theory's); for this scene vibro compare --theory exact puts the exact law beside the Monte Carlo, and vibro pdf gives the exact densities",
        ));
    }
    let Some(loss) = request.theory.loss_model() else {
        return Err(Error::invalid(
            vibro_core::Param::Theory,
            "exact: vibro plot draws the exact law as dashes beside every theory; choose an averaged theory for the lines",
        ));
    };
    if request.settings.len() > MAX_CURVES {
        return Err(Error::invalid(
            vibro_core::Param::Values,
            format!(
                "lists {} values, at most {MAX_CURVES} (one colour each)",
                request.settings.len()
            ),
        ));
    }
    let name = request.vary.name();
    register_font()?;
    prepare_out_dir(&request.out_dir)?;
    let threads = threads_default();
    let budget = request.budget;
    let settings = (request.settings.iter())
        .map(|&(v, p)| run_setting(p, format!("{name} = {v}"), loss, budget, false, threads))
        .collect::<Result<Vec<Setting>, _>>()?;
    let points = if budget == Budget::Quick { 80 } else { 200 };
    for s in settings.iter() {
        if let Err(why) = s.exact() {
            vibro::warnings::emit(&[format!(
                "{}: no exact law to draw ({why}); its curves have no dashes",
                s.label()
            )]);
        }
    }
    let (mut rows, mut report) = (Vec::new(), String::new());
    for (file, quantity, log_y, what) in [
        ("energy", Quantity::Energy, true, "energy PDF p(H)"),
        (
            "displacement",
            Quantity::Displacement,
            false,
            "displacement PDF",
        ),
        ("velocity", Quantity::Velocity, false, "velocity PDF"),
    ] {
        let curves = settings
            .iter()
            .map(|s| curve(s, quantity, points))
            .collect::<Result<Vec<_>, _>>()?;
        let panel = Panel {
            name: file.to_string(),
            // The loss model's name, as the legend has it.
            title: format!("{what}, several {name} (theory '{}')", loss.name()),
            quantity,
            log_y,
        };
        write_panel(&request.out_dir, &panel, &curves, &mut rows, &mut report)?;
    }
    let summary = request.out_dir.join("summary.md");
    write_atomic(
        &summary,
        &summary_md(&rows, provenance().trim_end_matches('.')),
    )?;
    report.push_str(&format!("wrote {}\n", summary.display()));
    Ok(report)
}
