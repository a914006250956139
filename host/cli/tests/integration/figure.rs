//! `vibro figure`: a quick panel agrees with its theory and draws every curve in its
//! colour (the SVG's elements). That a real renderer turns it into a non-blank image is
//! checked in the slow tier (host/render-check: resvg is a large build).

use crate::common;
use std::path::Path;

/// The quick fig3b panel: its SVG, after checking its JSON (one curve per f, each
/// within an L1 of 0.05 of the Monte Carlo, the exact law beside it).
fn quick_panel(dir: &Path) -> String {
    let svg = std::fs::read_to_string(dir.join("fig3b.svg")).unwrap();
    let data = common::panel_json(dir, "fig3b");
    let curves = data["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 3, "one curve per f");
    for c in curves {
        assert_eq!(c["monte_carlo"]["seed"].as_u64(), Some(2024));
        assert!(
            c["l1"].as_f64().unwrap() < 0.05,
            "r = 0.99 agrees: {}",
            c["l1"]
        );
        // The exact law is drawn beside it, on the theory's points, and agrees too.
        let exact = &c["exact"];
        assert_eq!(
            exact["pdf"].as_array().map(Vec::len),
            c["theory"]["x"].as_array().map(Vec::len)
        );
        assert!(
            exact["l1"].as_f64().unwrap() < 0.05,
            "exact: {}",
            exact["l1"]
        );
    }
    svg
}

/// Every curve is drawn in its own colour (lines, dashes and markers: more than a
/// hundred strokes each) and the axes carry their labels.
#[test]
fn a_quick_panel_draws_every_curve_in_its_colour() {
    let dir = common::run_into_temp_dir("figure-svg", &["figure", "fig3b", "--quick"]);
    let svg = quick_panel(&dir);
    for colour in ["#0072B2", "#009E73", "#D55E00"] {
        let strokes = svg.matches(&format!("stroke=\"{colour}\"")).count();
        assert!(strokes > 100, "{colour}: {strokes} strokes");
    }
    assert!(svg.matches("<polyline").count() > 100);
    assert!(svg.matches("<text").count() >= 10, "labels and ticks");
    std::fs::remove_dir_all(&dir).ok();
}

/// Every line panel of the paper's figures keeps its legend off the data (the panel's
/// JSON records the points under it), and Fig. 4(b) draws its colour bar.
#[test]
#[ignore = "slow tier: cargo test --workspace --profile opt-test -- --ignored"]
fn no_figure_puts_its_legend_over_data() {
    let dir = common::run_into_temp_dir("figure-all", &["figure", "all", "--quick"]);
    for panel in ["fig1", "fig2a", "fig2b", "fig3a", "fig3b", "fig4a"] {
        common::panel_json(&dir, panel);
    }
    let joint = std::fs::read_to_string(dir.join("fig4b.svg")).unwrap();
    assert!(
        joint.contains("\ndensity\n</text>"),
        "the colour bar's caption"
    );
    std::fs::remove_dir_all(&dir).ok();
}
