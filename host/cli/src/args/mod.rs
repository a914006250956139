//! The command line: its commands and flags (clap), every value typed at parse time
//! ([`values`]). The commands turn these into the library's requests.

mod commands;
mod groups;
pub mod values;

pub use commands::*;
pub use groups::*;

use clap::{Parser, Subcommand};

/// Random vibration of a Duffing oscillator against a one-sided rigid stop.
#[derive(Debug, Parser)]
#[command(
    name = "vibro",
    version,
    arg_required_else_help = true,
    about = "Stationary response of the noisy vibro-impact Duffing oscillator: the exact stationary law, averaged theories and Monte Carlo",
    after_help = "Examples:\n  vibro stats\n  vibro stats --r 0.7 --f 2 --format json\n  vibro stats --r 0.7 --theory corrected\n  vibro simulate --r 0.7 --paths 400\n  vibro compare --r 0.9\n  vibro validity --quick --out-dir /tmp/map\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5\n  vibro pdf joint --at 0.5:-0.2,1:0.3\n\nThe model is x'' + a x + eps b x' + eps c x^3 = sqrt(eps) f xi(t) for x > 0,\nwith x' -> -r x' at the stop x = 0 (the seed paper's eqs. 1-4 and Section 4 scaling)."
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Stationary densities at points or on a grid: the exact law with its pointwise errors, or an averaged theory by name.
    #[command(
        after_help = "Examples:\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5 --r 0.7\n  vibro pdf joint --grid 50 --max 2 --format csv\n  vibro pdf joint --at 0.5:-0.2,1:0.3"
    )]
    Pdf(PdfArgs),
    /// Moments and impact rates: the exact law with its error bounds, or an averaged theory by name with its error against it.
    #[command(
        after_help = "Examples:\n  vibro stats\n  vibro stats --r 0.5 --theory corrected --format json\n  vibro pdf energy --theory ivanov --grid 50"
    )]
    Stats(StatsArgs),
    /// Monte Carlo of the impacting system: mean energy, impact rate, histograms.
    #[command(
        after_help = "Examples:\n  vibro simulate\n  vibro simulate --r 0.5 --paths 1000 --time 500 --seed 7\n  vibro simulate --scheme euler --dt 0.002 --format csv\n  vibro simulate --paths 1000 --path-range 0..500 > a.json   # then: vibro merge a.json b.json"
    )]
    Simulate(SimulateArgs),
    /// Monte Carlo beside a theory (averaged, or --theory exact) on the same bins: L1 and Hellinger distances.
    #[command(
        after_help = "Examples:\n  vibro compare\n  vibro compare --r 0.7 --paths 400 --format json"
    )]
    Compare(CompareArgs),
    /// Combine the JSON of path slices into exactly the result of the whole run.
    #[command(
        after_help = "Examples:\n  vibro simulate --paths 1000 --path-range 0..500 > a.json\n  vibro simulate --paths 1000 --path-range 500..1000 > b.json\n  vibro merge a.json b.json > all.json"
    )]
    Merge(MergeArgs),
    /// The paper's Figures 1-4: theory lines, Monte Carlo markers with error bars, as SVG and JSON.
    #[command(
        after_help = "Examples:\n  vibro figure all\n  vibro figure fig2a --out-dir figures\n  vibro figure all --quick --out-dir /tmp/figs\n  vibro figure fig2a --tol 1e-2 --out-dir /tmp/figs\n\nall also writes summary.md: per curve the L1 and Hellinger distances and the mean-energy difference in standard errors."
    )]
    Figure(FigureArgs),
    /// The paper's kind of figure for any model: p(H), p_X1, p_X2 for several values of one
    /// parameter, theory lines, exact dashes, Monte Carlo markers with error bars.
    #[command(
        after_help = "Examples:\n  vibro plot --vary r --values 0.5,0.7,0.9 --out-dir /tmp/plot\n  vibro plot --a 4 --b 0.3 --c 2 --f 0.8 --eps 1 --vary r --values 0.4,0.6,0.8 --quick\n\nWrites energy.svg, displacement.svg, velocity.svg, a .json of each and summary.md into --out-dir."
    )]
    Plot(PlotArgs),
    /// Speed against error: every scheme on a ladder of steps, the Gaussian floor, the analytic path.
    #[command(
        after_help = "Examples:\n  vibro bench\n  vibro bench --quick --out-dir /tmp/bench\n\nWrites bench.md, bench.json, the work-precision figures bench.svg (E[H]),\nbench_impact_rate.svg and bench_l1_displacement.svg, exact.md and exact.json into --out-dir."
    )]
    Bench(BenchArgs),
    /// Where the averaged theory holds: every loss model against the exact law over r and eps (the exact law checked against the Monte Carlo), as heat maps.
    #[command(
        after_help = "Examples:\n  vibro validity --quick --out-dir /tmp/map\n  vibro validity --out-dir docs/fidelity --threads 2\n  vibro validity --tol 2e-2 --out-dir /tmp/map\n  vibro validity --quick --r-values 0.5,0.99 --eps-values 0.01 --out-dir /tmp/map\n\nThe grid (--r-values, --eps-values): r in {0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99}, eps in\n{0.001, 0.01, 0.1, 0.3}, a = b = c = f = 1 (the setting of Figs 1-3). Writes map.md,\nmap.json and one SVG heat map per quantity (mean energy, impact rate, L1 of p(H), p_X1,\np_X2) into --out-dir. --quick: the exact law ten times looser and a hundredth of the\nMonte Carlo."
    )]
    Validity(ValidityArgs),
    /// Shell completions for bash, zsh, fish, elvish or PowerShell, on stdout.
    #[command(
        after_help = "Examples:\n  vibro completions bash > ~/.local/share/bash-completion/completions/vibro\n  vibro completions zsh > ~/.zfunc/_vibro"
    )]
    Completions(CompletionsArgs),
    /// The manual page (roff), on stdout.
    #[command(after_help = "Examples:\n  vibro man > vibro.1 && man ./vibro.1")]
    Man,
}

impl Command {
    /// The file `--out` names for a command whose result would go to stdout.
    pub fn out_file(&self) -> Option<&std::path::Path> {
        match self {
            Command::Pdf(a) => a.output.out.as_deref(),
            Command::Stats(a) => a.output.out.as_deref(),
            Command::Simulate(a) => a.output.out.as_deref(),
            Command::Compare(a) => a.output.out.as_deref(),
            Command::Merge(a) => a.output.out.as_deref(),
            _ => None,
        }
    }
}
