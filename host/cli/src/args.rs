//! The command line: one place turns flags into core parameters.

use crate::error::CliError;
use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::{Args, Parser, Subcommand, ValueEnum};
use vibro::engine::SchemeKind;
use vibro::law::{PdfKind, Theory};
use vibro::named::Named;
use vibro_core::Params;
use vibro_reports::figure::FigureName;

/// Random vibration of a Duffing oscillator against a one-sided rigid stop.
#[derive(Debug, Parser)]
#[command(
    name = "vibro",
    version,
    arg_required_else_help = true,
    about = "Stationary response of the noisy vibro-impact Duffing oscillator: averaged theory (PDFs, moments) and Monte Carlo",
    after_help = "Examples:\n  vibro stats\n  vibro stats --r 0.7 --f 2 --format json\n  vibro stats --r 0.7 --theory corrected\n  vibro simulate --r 0.7 --paths 400\n  vibro compare --r 0.9\n  vibro validity --quick --out /tmp/map\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5\n  vibro pdf joint --at 0.5:-0.2,1:0.3\n\nThe model is x'' + a x + eps b x' + eps c x^3 = sqrt(eps) f xi(t) for x > 0,\nwith x' -> -r x' at the stop x = 0 (the seed paper's eqs. 1-4 and Section 4 scaling)."
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Stationary densities of a theory (averaged, or --theory exact) at points or on a grid.
    #[command(
        after_help = "Examples:\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5 --r 0.7\n  vibro pdf joint --grid 50 --max 2 --format csv\n  vibro pdf joint --at 0.5:-0.2,1:0.3"
    )]
    Pdf(PdfArgs),
    /// Moments of a theory: mean energy, mean displacement, velocity variance, impact rate.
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
        after_help = "Examples:\n  vibro figure all\n  vibro figure fig2a --out figures\n  vibro figure all --quick --out /tmp/figs\n  vibro figure fig2a --tol 1e-2 --out /tmp/figs\n\nall also writes summary.md: per curve the L1 and Hellinger distances and the mean-energy difference in standard errors."
    )]
    Figure(FigureArgs),
    /// The paper's kind of figure for any model: p(H), p_X1, p_X2 for several values of one
    /// parameter, theory lines, exact dashes, Monte Carlo markers with error bars.
    #[command(
        after_help = "Examples:\n  vibro plot --vary r --values 0.5,0.7,0.9 --out /tmp/plot\n  vibro plot --a 4 --b 0.3 --c 2 --f 0.8 --eps 1 --vary r --values 0.4,0.6,0.8 --quick\n\nWrites energy.svg, displacement.svg, velocity.svg, a .json of each and summary.md into --out."
    )]
    Plot(PlotArgs),
    /// Speed against error: every scheme on a ladder of steps, the Gaussian floor, the analytic path.
    #[command(
        after_help = "Examples:\n  vibro bench\n  vibro bench --quick --out /tmp/bench\n\nWrites bench.md, bench.json, the work-precision figures bench.svg (E[H]),\nbench_impact_rate.svg and bench_l1_displacement.svg, exact.md and exact.json into --out."
    )]
    Bench(BenchArgs),
    /// Where the averaged theory holds: every loss model against the exact law over r and eps (the exact law checked against the Monte Carlo), as heat maps.
    #[command(
        after_help = "Examples:\n  vibro validity --quick --out /tmp/map\n  vibro validity --out docs/fidelity --threads 2\n  vibro validity --tol 2e-2 --out /tmp/map\n\nThe grid: r in {0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99}, eps in {0.001, 0.01, 0.1, 0.3},\na = b = c = f = 1 (the setting of Figs 1-3). Writes map.md, map.json and one SVG heat map\nper quantity (mean energy, impact rate, L1 of p(H), p_X1, p_X2) into --out.\nThe full map takes about 5 minutes on two cores; --quick about 1 minute (the exact\nlaw to 1e-3 and a hundredth of the Monte Carlo)."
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

/// Flags of `vibro completions`.
#[derive(Debug, Clone, Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// The model flags shared by every command. Defaults: the paper's Figs 2(a)/3(a).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Linear stiffness a (> 0; not scaled by eps).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub a: f64,
    /// Viscous damping b (>= 0); the effective value is eps*b.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub b: f64,
    /// Cubic stiffness c (>= 0); the effective value is eps*c.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub c: f64,
    /// Noise intensity f (> 0); the effective value is sqrt(eps)*f.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub f: f64,
    /// Restitution coefficient r in (0, 1].
    #[arg(long, default_value_t = 0.9, allow_hyphen_values = true)]
    pub r: f64,
    /// The paper's small-parameter scale eps (> 0).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub eps: f64,
}

/// The theory flag of the commands that evaluate one (`pdf`, `stats`, `compare`).
#[derive(Debug, Clone, Args)]
pub struct LawArgs {
    /// Which theory. Default `corrected`: the averaged theory closest to the exact law on
    /// the validity map (mean energy within 0.01 % for r >= 0.7, eps <= 0.01, and within
    /// 0.1 % on the whole map, r >= 0.3, eps <= 0.3; docs/fidelity.md). `paper`
    /// reproduces the paper (eq. 20 loss factor 1 - r: up to 14 % high); `exact` solves
    /// the impacting system's Fokker-Planck equation. `--loss` is an alias.
    #[arg(long, alias = "loss", value_parser = choice::<Theory>(), default_value = "corrected")]
    pub theory: Theory,
}

/// Where a command's result goes.
#[derive(Debug, Clone, Args)]
pub struct OutArgs {
    /// Write the result to FILE instead of stdout, through a temporary name: a failed or
    /// interrupted run leaves an earlier FILE as it was.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
}

impl ModelArgs {
    /// Validates the flags into core parameters.
    pub fn params(&self) -> Result<Params, CliError> {
        Ok(Params::new(
            self.a, self.b, self.c, self.f, self.r, self.eps,
        )?)
    }
}

/// Output formats of `vibro pdf`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    /// Comma-separated, with a header line.
    Csv,
    /// One JSON object.
    Json,
}

/// Output formats of `vibro stats`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum StatsFormat {
    /// A short aligned table.
    Text,
    /// One JSON object.
    Json,
}

/// `vibro pdf`.
#[derive(Debug, Args)]
pub struct PdfArgs {
    /// The density to evaluate.
    #[arg(value_parser = choice::<PdfKind>())]
    pub kind: PdfKind,
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// Comma-separated points (joint: x1:x2 pairs), e.g. --at -1.5,0,1.5.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["grid", "max"])]
    pub at: Option<String>,
    /// Number of grid points (joint: N by N). Default 101 when --at is not given.
    #[arg(long, value_parser = parse_count::<usize>)]
    pub grid: Option<usize>,
    /// Grid end: [0, X] for energy and displacement, [-X, X] for velocity, both for joint.
    /// Default: a range holding all but a negligible part of the mass.
    #[arg(long, allow_hyphen_values = true)]
    pub max: Option<f64>,
    /// Target relative error of the exact solver (--theory exact only; default 1e-4).
    #[arg(long)]
    pub tol: Option<f64>,
    #[command(flatten)]
    pub output: OutArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
    pub format: TableFormat,
}

/// `vibro stats`.
#[derive(Debug, Args)]
pub struct StatsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// Target relative error of the five outputs of the exact solver (--theory exact
    /// only; default 1e-4). It refines its grids until its estimate meets this, or
    /// exits with status 2 naming the output that could not; the impact statistics
    /// that miss it are printed as not converged (null in JSON).
    #[arg(long)]
    pub tol: Option<f64>,
    /// The rates of impacts faster than each of these speeds (model units, increasing,
    /// at most 32). Default: 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2 times the velocity
    /// scale, the square root of f_e^2 / (2 b_e + 4 sqrt(a)(1-r)/pi).
    #[arg(long, value_name = "LIST")]
    pub impact_speeds: Option<String>,
    #[command(flatten)]
    pub output: OutArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = StatsFormat::Text)]
    pub format: StatsFormat,
}

/// A value parser for a library choice: its names, each with its help line.
fn choice<T: Named + Send + Sync>() -> impl TypedValueParser<Value = T> {
    let values = T::ALL
        .iter()
        .map(|v| PossibleValue::new(v.name()).help(v.help()));
    PossibleValuesParser::new(values)
        .map(|name| T::from_name(&name).expect("clap checked the name against the list"))
}

/// Parses `--at` for one-variable densities.
pub fn parse_points(text: &str) -> Result<Vec<f64>, CliError> {
    parse_numbers("--at", text)
}

/// Parses a comma-separated list of finite numbers given to `flag`.
pub fn parse_numbers(flag: &str, text: &str) -> Result<Vec<f64>, CliError> {
    let items = split_list(flag, text)?;
    items.iter().map(|item| parse_number(flag, item)).collect()
}

/// Parses `--at` for the joint density: `x1:x2` pairs.
pub fn parse_pairs(text: &str) -> Result<Vec<(f64, f64)>, CliError> {
    split_list("--at", text)?
        .iter()
        .map(|item| {
            let (x1, x2) = item.split_once(':').ok_or_else(|| {
                CliError::usage(format!(
                    "--at: '{item}' is not an x1:x2 pair (joint points look like 0.5:-0.2)"
                ))
            })?;
            Ok((parse_number("--at", x1)?, parse_number("--at", x2)?))
        })
        .collect()
}

fn split_list<'a>(flag: &str, text: &'a str) -> Result<Vec<&'a str>, CliError> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().all(|item| item.is_empty()) {
        return Err(CliError::usage(format!(
            "{flag}: the list is empty; give comma-separated values such as {flag} 0,0.5,1"
        )));
    }
    if let Some(pos) = items.iter().position(|item| item.is_empty()) {
        return Err(CliError::usage(format!(
            "{flag}: item {} of the list is empty",
            pos + 1
        )));
    }
    Ok(items)
}

fn parse_number(flag: &str, item: &str) -> Result<f64, CliError> {
    let value: f64 = item
        .trim()
        .parse()
        .map_err(|_| CliError::usage(format!("{flag}: '{item}' is not a number")))?;
    if !value.is_finite() {
        return Err(CliError::usage(format!(
            "{flag}: '{item}' is not a finite number"
        )));
    }
    Ok(value)
}

/// Output formats of `vibro simulate` and `vibro compare`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SimFormat {
    /// One JSON object.
    Json,
    /// CSV with each bin's standard error (simulate: section,lo,hi,value,stderr;
    /// compare: quantity,theory,monte_carlo,stderr,diff_in_stderr,l1,hellinger,l1_floor,lo,hi).
    Csv,
    /// A short table of the scalars with their standard errors.
    Text,
}

/// How often a run samples its state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SampleEvery {
    /// Eight samples per impact cycle ([`vibro::engine::auto_sample_every`]).
    Auto,
    /// Every this many steps (at least 1).
    Steps(u64),
}

/// A count: a whole number, also in exponent form (`1e6`), as counts are often typed.
fn parse_count<T: TryFrom<u64>>(text: &str) -> Result<T, String> {
    let bad = || format!("expected a whole number such as 200 or 1e6, got `{text}`");
    let n = match text.trim().parse::<u64>() {
        Ok(n) => n,
        Err(_) => {
            let x: f64 = text.trim().parse().map_err(|_| bad())?;
            // Up to 2^53, where every whole f64 is exact.
            if !(x >= 0.0 && x.fract() == 0.0 && x <= 9_007_199_254_740_992.0) {
                return Err(bad());
            }
            x as u64
        }
    };
    T::try_from(n).map_err(|_| bad())
}

/// `auto` or a positive step count.
fn parse_sample_every(text: &str) -> Result<SampleEvery, String> {
    if text == "auto" {
        return Ok(SampleEvery::Auto);
    }
    match parse_count::<u64>(text) {
        Ok(n) if n >= 1 => Ok(SampleEvery::Steps(n)),
        _ => Err(format!(
            "expected `auto` or a whole number of steps >= 1, got `{text}`"
        )),
    }
}

/// The Monte Carlo flags shared by `simulate` and `compare`.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Scheme.
    #[arg(long, value_parser = choice::<SchemeKind>(), default_value = "splitting")]
    pub scheme: SchemeKind,
    /// Step size h in model time.
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub dt: f64,
    /// Run to a relative total error of the mean energy (|bias| + 2 se <= TOL times it):
    /// choose --dt and --time from a short coupled pilot of this model (splitting scheme
    /// only; --paths is kept). The JSON's `accuracy` says what was chosen and reached.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["dt", "time"])]
    pub tol: Option<f64>,
    /// Number of paths of the study.
    #[arg(long, value_parser = parse_count::<u64>, default_value_t = 200)]
    pub paths: u64,
    /// Burn-in time of each path (model time units).
    #[arg(long, default_value_t = 300.0, allow_hyphen_values = true)]
    pub burn: f64,
    /// Sampled time of each path (model time units).
    #[arg(long, default_value_t = 2000.0, allow_hyphen_values = true)]
    pub time: f64,
    /// Seed of the study; path i draws from a stream derived from (seed, i) alone.
    #[arg(long, value_parser = parse_count::<u64>, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = parse_count::<usize>)]
    pub threads: Option<usize>,
    /// Bins of the energy, displacement, velocity and impact-speed histograms.
    #[arg(long, value_parser = parse_count::<usize>, default_value_t = 100)]
    pub bins: usize,
    /// Bins per axis of the joint (x, v) histogram; 0 leaves it out.
    #[arg(long, value_parser = parse_count::<usize>, default_value_t = 0)]
    pub joint_bins: usize,
    /// Run only paths START..END of the study (for batch systems; see `vibro merge`).
    #[arg(long)]
    pub path_range: Option<String>,
    /// Sample the state every N steps, or `auto`: about eight samples per impact cycle,
    /// every pi/(8 omega) in time with omega the frequency at the energy scale (denser
    /// sampling moved no measured standard error by more than 0.3 % and costs up to a
    /// third of the run). Impacts are counted at every step either way.
    #[arg(long, default_value = "auto", value_parser = parse_sample_every)]
    pub sample_every: SampleEvery,
    /// Chatter rule: an impact leaving slower than STICK * f_e * sqrt(dt) rests at the stop.
    #[arg(long, default_value_t = 0.1, allow_hyphen_values = true)]
    pub stick: f64,
    /// What the run computes and writes, comma-separated: mean_energy, impact_rate (with
    /// the stick rate and the rates above each speed), moments (mean displacement,
    /// velocity variance), histograms (or one of energy, displacement, velocity,
    /// impact_speed), joint (with --joint-bins), paths (per-path values, which vibro
    /// merge needs). Default: all of them. What is not asked for is not computed: a
    /// mean_energy-only run observes no sample and no impact beyond the core's sums;
    /// compare compares only what is listed.
    #[arg(long)]
    pub outputs: Option<String>,
    /// Progress on stderr: `auto` (a bar on a terminal, for runs over a second), `always`
    /// (a bar on a terminal; in a log, a line every ten seconds), `never`.
    #[arg(long, value_parser = choice::<vibro::engine::ProgressMode>(), default_value = "auto")]
    pub progress: vibro::engine::ProgressMode,
    /// Histograms extend to this many energy scales f_e^2 / (2 b_e + 4 sqrt(a)(1-r)/pi).
    #[arg(long, default_value_t = 8.0, allow_hyphen_values = true)]
    pub range: f64,
    /// Count the impacts faster than each of these speeds (model units, increasing, at
    /// most 32): rates that converge as dt shrinks, unlike the total count at small r.
    /// Default: 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2 times the velocity scale, the
    /// square root of the energy scale (see --range).
    #[arg(long, value_name = "LIST")]
    pub impact_speeds: Option<String>,
}

/// `vibro simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub output: OutArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SimFormat::Json)]
    pub format: SimFormat,
}

/// `vibro compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    #[command(flatten)]
    pub sim: SimArgs,
    #[command(flatten)]
    pub law: LawArgs,
    #[command(flatten)]
    pub output: OutArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = SimFormat::Text)]
    pub format: SimFormat,
}

/// `vibro merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// JSON outputs of `vibro simulate --format json --path-range ...`, any order.
    #[arg(required = true)]
    pub files: Vec<std::path::PathBuf>,
    #[command(flatten)]
    pub output: OutArgs,
}

/// Parses `START..END`.
pub fn parse_range(text: &str, paths: u64) -> Result<(u64, u64), CliError> {
    let bad = || {
        CliError::usage(format!(
            "--path-range: '{text}' is not START..END with 0 <= START < END <= --paths ({paths})"
        ))
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let start: u64 = a.trim().parse().map_err(|_| bad())?;
    let end: u64 = b.trim().parse().map_err(|_| bad())?;
    if start >= end || end > paths {
        return Err(bad());
    }
    Ok((start, end))
}

/// `vibro figure`.
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// The panel, or all of them.
    #[arg(value_parser = choice::<FigureName>())]
    pub name: FigureName,
    /// Output directory.
    #[arg(long, default_value = "figures")]
    pub out: std::path::PathBuf,
    /// A tenth of the Monte Carlo budget (about 3 % error in the peak bins instead of 1 %).
    #[arg(long)]
    pub quick: bool,
    /// Run each setting's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it), the step and time chosen from a short coupled
    /// pilot of that setting (as `vibro simulate --tol`); each curve's JSON says what
    /// was chosen and reached under `accuracy`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
}

/// The model parameter a `vibro plot` varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum VaryParam {
    /// Linear stiffness a.
    A,
    /// Damping b.
    B,
    /// Cubic stiffness c.
    C,
    /// Noise intensity f.
    F,
    /// Restitution r.
    R,
    /// Small-parameter scale eps.
    Eps,
}

impl VaryParam {
    /// The parameter it is.
    pub fn param(self) -> vibro::Param {
        use vibro::Param;
        match self {
            VaryParam::A => Param::A,
            VaryParam::B => Param::B,
            VaryParam::C => Param::C,
            VaryParam::F => Param::F,
            VaryParam::R => Param::R,
            VaryParam::Eps => Param::Eps,
        }
    }

    /// The flag's name without dashes.
    pub fn name(self) -> &'static str {
        match self {
            VaryParam::A => "a",
            VaryParam::B => "b",
            VaryParam::C => "c",
            VaryParam::F => "f",
            VaryParam::R => "r",
            VaryParam::Eps => "eps",
        }
    }

    /// `model` with this parameter set to `value`.
    pub fn set(self, model: &ModelArgs, value: f64) -> ModelArgs {
        let mut m = model.clone();
        match self {
            VaryParam::A => m.a = value,
            VaryParam::B => m.b = value,
            VaryParam::C => m.c = value,
            VaryParam::F => m.f = value,
            VaryParam::R => m.r = value,
            VaryParam::Eps => m.eps = value,
        }
        m
    }
}

/// `vibro plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub law: LawArgs,
    /// The parameter the curves vary.
    #[arg(long, value_enum)]
    pub vary: VaryParam,
    /// Its values, comma-separated (at most six), e.g. --values 0.5,0.7,0.9.
    #[arg(long, allow_hyphen_values = true)]
    pub values: String,
    /// Output directory for energy, displacement and velocity (.svg, .json) and summary.md.
    #[arg(long, default_value = "plot")]
    pub out: std::path::PathBuf,
    /// A tenth of the Monte Carlo budget (about 3 % error in the peak bins instead of 1 %).
    #[arg(long)]
    pub quick: bool,
    /// Run each setting's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it), the step and time chosen from a short coupled
    /// pilot of that setting (as `vibro simulate --tol`); each curve's JSON says what
    /// was chosen and reached under `accuracy`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
}

/// `vibro bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Output directory for bench.md, bench.json, the three work-precision SVGs, exact.md,
    /// exact.json.
    #[arg(long, default_value = "bench")]
    pub out: std::path::PathBuf,
    /// A tenth of the budget and three steps per scheme (about 10 s).
    #[arg(long)]
    pub quick: bool,
}

/// Flags of `vibro validity`.
#[derive(Debug, Clone, Args)]
pub struct ValidityArgs {
    /// Output directory for map.md, map.json and the heat maps.
    #[arg(long, default_value = "validity")]
    pub out: std::path::PathBuf,
    /// A smoke run: the exact law to 1e-3 instead of 1e-4 and ten times the Monte Carlo's
    /// statistical error (a hundredth of its work).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_parser = parse_count::<usize>)]
    pub threads: Option<usize>,
    /// Run each cell's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it): the fine run's step and time chosen from a short
    /// coupled pilot of the cell's model (as `vibro simulate --tol`), the coarse run at
    /// twice that step; each cell's JSON says what was chosen and reached.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
}
