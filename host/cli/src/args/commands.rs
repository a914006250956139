//! The flags of each command.

use super::groups::{ExactArgs, LawArgs, ModelArgs, OutArgs, SimArgs};
use super::values::{choice, count, numbers, points, Numbers, Points, StopAt};
use clap::{Args, ValueEnum};
use vibro::law::PdfKind;
use vibro_reports::figure::FigureName;

/// Flags of `vibro completions`.
#[derive(Debug, Clone, Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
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
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["grid", "max"], value_parser = points)]
    pub at: Option<Points>,
    /// Number of grid points (joint: N by N). Default 101 when --at is not given.
    #[arg(long, value_parser = count::<usize>)]
    pub grid: Option<usize>,
    /// Grid end: [start, X] for energy and displacement (start: the scene's least energy, its lower stop or turning point; 0 in the paper's scene), [-X, X] for velocity, both for joint.
    /// Default: a range holding all but a negligible part of the mass.
    #[arg(long, allow_hyphen_values = true)]
    pub max: Option<f64>,
    #[command(flatten)]
    pub exact: ExactArgs,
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
    #[command(flatten)]
    pub exact: ExactArgs,
    /// The rates of impacts faster than each of these speeds (model units, increasing,
    /// at most 32). Default: 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2 times the velocity
    /// scale, the square root of f_e^2 / (2 b_e + 4 sqrt(a)(1-r)/pi).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub impact_speeds: Option<Numbers>,
    #[command(flatten)]
    pub output: OutArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = StatsFormat::Text)]
    pub format: StatsFormat,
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
    /// Target relative error of the exact solver (--theory exact only; default 1e-4).
    /// `--tol` is the Monte Carlo's.
    #[arg(long = "exact-tol", value_name = "TOL")]
    pub exact_tol: Option<f64>,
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
    /// Merge slices that cover only part of the study's paths (refused without it); the
    /// result then says `"partial": true` and a warning names the paths covered.
    #[arg(long)]
    pub partial: bool,
    #[command(flatten)]
    pub output: OutArgs,
}

/// `vibro figure`.
#[derive(Debug, Args)]
pub struct FigureArgs {
    /// The panel, or all of them.
    #[arg(value_parser = choice::<FigureName>())]
    pub name: FigureName,
    /// Output directory.
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "figures"
    )]
    pub out_dir: std::path::PathBuf,
    /// A smoke run: a tenth of the Monte Carlo budget (error bars about three times wider).
    #[arg(long)]
    pub quick: bool,
    /// Run each setting's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it), the step and time chosen from a short coupled
    /// pilot of that setting (as `vibro simulate --tol`); each curve's JSON says what
    /// was chosen and reached under `accuracy`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
    /// The restitutions of the map, across (default 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub r_values: Option<Numbers>,
    /// The small-parameter scales of the map, down (default 0.001, 0.01, 0.1, 0.3).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub eps_values: Option<Numbers>,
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
    /// The lower stop's position.
    Stop,
    /// The upper stop's position.
    UpperStop,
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
            VaryParam::Stop => Param::Stop,
            VaryParam::UpperStop => Param::UpperStop,
        }
    }

    /// The flag's name without dashes.
    pub fn name(self) -> &'static str {
        self.param().name()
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
            VaryParam::Stop => m.stop = StopAt(Some(value)),
            VaryParam::UpperStop => m.upper_stop = StopAt(Some(value)),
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
    #[arg(long, allow_hyphen_values = true, value_parser = numbers)]
    pub values: Numbers,
    /// Output directory for energy, displacement and velocity (.svg, .json) and summary.md.
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "plot"
    )]
    pub out_dir: std::path::PathBuf,
    /// A smoke run: a tenth of the Monte Carlo budget (error bars about three times wider).
    #[arg(long)]
    pub quick: bool,
    /// Run each setting's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it), the step and time chosen from a short coupled
    /// pilot of that setting (as `vibro simulate --tol`); each curve's JSON says what
    /// was chosen and reached under `accuracy`.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
    /// The restitutions of the map, across (default 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub r_values: Option<Numbers>,
    /// The small-parameter scales of the map, down (default 0.001, 0.01, 0.1, 0.3).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub eps_values: Option<Numbers>,
}

/// `vibro bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Output directory for bench.md, bench.json, the three work-precision SVGs, exact.md,
    /// exact.json.
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "bench"
    )]
    pub out_dir: std::path::PathBuf,
    /// A tenth of the budget and three steps per scheme.
    #[arg(long, conflicts_with = "smoke")]
    pub quick: bool,
    /// Seconds: every section and file, on ensembles too small to resolve anything (a
    /// check that the bench runs, not a measurement).
    #[arg(long)]
    pub smoke: bool,
}

/// Flags of `vibro validity`.
#[derive(Debug, Clone, Args)]
pub struct ValidityArgs {
    /// Output directory for map.md, map.json and the heat maps.
    #[arg(
        long = "out-dir",
        alias = "out",
        value_name = "DIR",
        default_value = "validity"
    )]
    pub out_dir: std::path::PathBuf,
    /// A smoke run: the exact law to 1e-3 instead of 1e-4 and ten times the Monte Carlo's
    /// statistical error (a hundredth of its work).
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: all cores); results do not depend on it.
    #[arg(long, value_parser = count::<usize>)]
    pub threads: Option<usize>,
    /// Run each cell's Monte Carlo to a relative total error of its mean energy
    /// (|bias| + 2 se <= TOL times it): the fine run's step and time chosen from a short
    /// coupled pilot of the cell's model (as `vibro simulate --tol`), the coarse run at
    /// twice that step; each cell's JSON says what was chosen and reached.
    #[arg(long, allow_hyphen_values = true, conflicts_with = "quick")]
    pub tol: Option<f64>,
    /// The restitutions of the map, across (default 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub r_values: Option<Numbers>,
    /// The small-parameter scales of the map, down (default 0.001, 0.01, 0.1, 0.3).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub eps_values: Option<Numbers>,
}
