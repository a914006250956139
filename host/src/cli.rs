//! The command line: one place turns flags into core parameters.

use crate::error::CliError;
use clap::{Args, Parser, Subcommand, ValueEnum};
use vibro_core::{LossModel, Params};

/// Random vibration of a Duffing oscillator against a one-sided rigid stop.
#[derive(Debug, Parser)]
#[command(
    name = "vibro",
    version,
    about = "Stationary response of the noisy vibro-impact Duffing oscillator: averaged theory (PDFs, moments)",
    after_help = "Examples:\n  vibro stats\n  vibro stats --r 0.7 --f 2 --format json\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5\n  vibro pdf joint --at 0.5:-0.2,1:0.3\n\nThe model is x'' + a x + eps b x' + eps c x^3 = sqrt(eps) f xi(t) for x > 0,\nwith x' -> -r x' at the stop x = 0 (the seed paper's eqs. 1-4 and Section 4 scaling)."
)]
pub struct Cli {
    /// What to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Stationary densities of the averaged theory at points or on a grid.
    #[command(
        after_help = "Examples:\n  vibro pdf energy --grid 200 --max 2\n  vibro pdf displacement --at 0,0.5,1.5 --format json\n  vibro pdf velocity --at -1.5,0,1.5 --r 0.7\n  vibro pdf joint --grid 50 --max 2 --format csv\n  vibro pdf joint --at 0.5:-0.2,1:0.3"
    )]
    Pdf(PdfArgs),
    /// Moments of the averaged theory: mean energy, mean displacement, velocity variance, impact rate.
    #[command(
        after_help = "Examples:\n  vibro stats\n  vibro stats --r 0.5 --loss sawtooth --format json"
    )]
    Stats(StatsArgs),
}

/// The model flags shared by every command. Defaults: the paper's Figs 2(a)/3(a).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Linear stiffness a (> 0; not scaled by eps).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub a: f64,
    /// Viscous damping b (>= 0); the effective value is eps*b.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub b: f64,
    /// Cubic stiffness c (>= 0); the effective value is eps*c.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub c: f64,
    /// Noise intensity f (> 0); the effective value is sqrt(eps)*f.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub f: f64,
    /// Restitution coefficient r in (0, 1].
    #[arg(long, default_value_t = 0.9, allow_negative_numbers = true)]
    pub r: f64,
    /// The paper's small-parameter scale eps (> 0).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    pub eps: f64,
    /// Loss factor kappa in S(H) = kappa H: paper = 1-r (eq. 20), ivanov = 2(1-r)/(1+r),
    /// energy = (1-r^2)/2, sawtooth = (1-r^2)/(1+r^2).
    #[arg(long, value_enum, default_value_t = Loss::Paper)]
    pub loss: Loss,
}

impl ModelArgs {
    /// Validates the flags into core parameters.
    pub fn params(&self) -> Result<Params, CliError> {
        Ok(Params::new(
            self.a, self.b, self.c, self.f, self.r, self.eps,
        )?)
    }
}

/// The loss factor on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Loss {
    /// 1 - r, the paper's eq. 20.
    Paper,
    /// 2 (1 - r) / (1 + r).
    Ivanov,
    /// (1 - r^2) / 2.
    Energy,
    /// (1 - r^2) / (1 + r^2).
    Sawtooth,
}

impl From<Loss> for LossModel {
    fn from(loss: Loss) -> Self {
        match loss {
            Loss::Paper => LossModel::Paper,
            Loss::Ivanov => LossModel::Ivanov,
            Loss::Energy => LossModel::EnergyJump,
            Loss::Sawtooth => LossModel::Sawtooth,
        }
    }
}

/// Which density `vibro pdf` evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PdfKind {
    /// p(H), eqs. 27-29; points are energies H >= 0.
    Energy,
    /// p_X1(x1), eq. 33; points are displacements x1 >= 0.
    Displacement,
    /// p_X2(x2), eq. 34; points are velocities.
    Velocity,
    /// pbar(x1, x2), eq. 32; points are x1:x2 pairs.
    Joint,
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
    #[arg(value_enum)]
    pub kind: PdfKind,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Comma-separated points (joint: x1:x2 pairs), e.g. --at -1.5,0,1.5.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["grid", "max"])]
    pub at: Option<String>,
    /// Number of grid points (joint: N by N). Default 101 when --at is not given.
    #[arg(long)]
    pub grid: Option<usize>,
    /// Grid end: [0, X] for energy and displacement, [-X, X] for velocity, both for joint.
    /// Default: a range holding all but a negligible part of the mass.
    #[arg(long, allow_negative_numbers = true)]
    pub max: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
    pub format: TableFormat,
}

/// `vibro stats`.
#[derive(Debug, Args)]
pub struct StatsArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output format.
    #[arg(long, value_enum, default_value_t = StatsFormat::Text)]
    pub format: StatsFormat,
}

/// Parses `--at` for one-variable densities.
pub fn parse_points(text: &str) -> Result<Vec<f64>, CliError> {
    let items = split_list(text)?;
    items.iter().map(|item| parse_number(item)).collect()
}

/// Parses `--at` for the joint density: `x1:x2` pairs.
pub fn parse_pairs(text: &str) -> Result<Vec<(f64, f64)>, CliError> {
    split_list(text)?
        .iter()
        .map(|item| {
            let (x1, x2) = item.split_once(':').ok_or_else(|| {
                CliError::usage(format!(
                    "--at: '{item}' is not an x1:x2 pair (joint points look like 0.5:-0.2)"
                ))
            })?;
            Ok((parse_number(x1)?, parse_number(x2)?))
        })
        .collect()
}

fn split_list(text: &str) -> Result<Vec<&str>, CliError> {
    let items: Vec<&str> = text.split(',').map(str::trim).collect();
    if items.iter().all(|item| item.is_empty()) {
        return Err(CliError::usage(
            "--at: the list is empty; give comma-separated values such as --at 0,0.5,1",
        ));
    }
    if let Some(pos) = items.iter().position(|item| item.is_empty()) {
        return Err(CliError::usage(format!(
            "--at: item {} of the list is empty",
            pos + 1
        )));
    }
    Ok(items)
}

fn parse_number(item: &str) -> Result<f64, CliError> {
    let value: f64 = item
        .trim()
        .parse()
        .map_err(|_| CliError::usage(format!("--at: '{item}' is not a number")))?;
    if !value.is_finite() {
        return Err(CliError::usage(format!(
            "--at: '{item}' is not a finite number"
        )));
    }
    Ok(value)
}
