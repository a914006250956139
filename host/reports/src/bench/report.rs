//! `vibro bench`, the report: bench.json is [`Report`] serialised, bench.md its
//! sections in order.

use super::analytic::{self, AnalyticAccuracy, AnalyticCosts};
use super::coupled_ladder::{self, FittedOrder, Ladder, LadderRow};
use super::ensemble_sizes::{self, EnsembleSizes};
use super::runs::{self, RunRow};
use super::throughput::{self, GaussianFloor, OutputsSpeed, ParallelScaling, SingleCore};
use super::work_precision::{self, Point, Reach};
use serde::Serialize;
use std::fmt::Write as _;
use vibro::Error;

/// Everything the bench measured.
#[derive(Debug, Serialize)]
pub struct Report {
    /// Command, commit, CPU, cores, rustc and date.
    pub provenance: String,
    pub machine: String,
    /// Any budget below the full one (the key of the first reports).
    pub quick: bool,
    /// The budget: `full`, `quick` or `smoke`.
    pub size: &'static str,
    pub setting: &'static str,
    pub gaussian_floor: GaussianFloor,
    pub single_core: SingleCore,
    pub parallel_scaling: ParallelScaling,
    /// `E[H]` alone against every output.
    pub outputs: OutputsSpeed,
    /// Runs of 1 to 8 paths against one of 32.
    pub ensemble_sizes: EnsembleSizes,
    /// The independent runs.
    pub runs: Vec<RunRow>,
    /// The coupled ladders' rows, every `r` together.
    pub ladder: Vec<LadderRow>,
    pub ladders: Vec<Ladder>,
    pub weak_orders: Vec<FittedOrder>,
    pub work_precision: Vec<Point>,
    pub time_to_error: Vec<Reach>,
    pub analytic: AnalyticCosts,
    pub analytic_accuracy: AnalyticAccuracy,
    pub total_wall_seconds: f64,
    pub version: &'static str,
}

impl Report {
    /// bench.json's text.
    pub fn json(&self) -> Result<String, Error> {
        let text = serde_json::to_string(self)
            .map_err(|e| Error::internal(format!("cannot write bench.json: {e}")))?;
        Ok(text + "\n")
    }

    /// bench.md, with the chain's check against the independent runs (which needs the
    /// runs themselves) given.
    pub fn markdown(&self, chain_checks: &str) -> String {
        let mut s = format!(
            "# vibro bench: speed against error\n\n{}\n\nvibro {}{}. {}.\n\n",
            self.provenance,
            self.version,
            match self.size {
                "quick" => ", quick run (a tenth of the budget)",
                "smoke" => ", smoke run (ensembles too small to resolve anything: a check that every section runs)",
                _ => "",
            },
            self.setting
        );
        s.push_str(&throughput::markdown(
            &self.gaussian_floor,
            &self.single_core,
        ));
        s.push_str(&throughput::scaling_markdown(&self.parallel_scaling));
        s.push_str(&throughput::outputs_markdown(&self.outputs));
        s.push_str(&ensemble_sizes::markdown(&self.ensemble_sizes));
        s.push_str(&runs::markdown(&self.runs));
        s.push_str(&coupled_ladder::markdown(&self.ladders));
        s.push_str(chain_checks);
        s.push_str(&coupled_ladder::orders_markdown(&self.weak_orders));
        s.push_str(&work_precision::reach_markdown(&self.time_to_error));
        s.push_str(FIGURES_TEXT);
        s.push_str(&analytic::costs_markdown(&self.analytic));
        s.push_str(&analytic::accuracy_markdown(&self.analytic_accuracy));
        let _ = writeln!(s, "\nTotal: {:.1} s.", self.total_wall_seconds);
        s
    }
}

/// The work-precision figures, as the report links them.
const FIGURES_TEXT: &str = "## Work-precision diagrams\n\n\
    Total error against single-core wall seconds at r = 1, 0.9, 0.5: each Monte Carlo \
    scheme at each step as a thin curve over run length, its frontier thick, the exact \
    solver over its tolerance, the averaged theories as triangles. For the L1 distance of \
    p_X1 a run's bias part is what of its measured distance the noise does not explain, \
    and the noise falls as one over the root of the run's length.\n\n\
    ![E[H]](bench.svg)\n\n![impact rate](bench_impact_rate.svg)\n\n\
    ![L1 p_X1](bench_l1_displacement.svg)\n";

/// A number as the report prints it.
pub fn fmt(x: f64) -> String {
    if !x.is_finite() {
        "-".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e5 {
        format!("{x:.4}")
    } else {
        format!("{x:.2e}")
    }
}
