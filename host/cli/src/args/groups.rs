//! The flag groups several commands share: the model, the law, the exact solver's
//! tolerance, the output file, the Monte Carlo.

use super::values::{choice, count, numbers, output_names, path_range, sample_every, stop_at};
use super::values::{Numbers, OutputNames, SampleEvery, StopAt};
use crate::error::CliError;
use clap::Args;
use vibro::engine::{EnsembleSpec, ProgressMode, SchemeKind};
use vibro::law::Theory;
use vibro::Params;

/// The model flags shared by every command. Defaults: the paper's Figs 2(a)/3(a), one
/// stop at x = 0.
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Linear stiffness a (not scaled by eps): > 0 a single well, <= 0 (with c > 0) the
    /// double well a x^2/2 + c x^4/4 with minima at +-sqrt(-a/c).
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
    /// Restitution coefficient r in (0, 1] (of the lower stop, and of the upper unless
    /// --upper-r is given).
    #[arg(long, default_value_t = 0.9, allow_hyphen_values = true)]
    pub r: f64,
    /// The lower stop's position (the mass lives above it), or `none` for no lower stop.
    #[arg(long, value_name = "X|none", default_value = "0", value_parser = stop_at, allow_hyphen_values = true)]
    pub stop: StopAt,
    /// The upper stop's position (above the lower one), or `none` (the default).
    #[arg(long, value_name = "X|none", default_value = "none", value_parser = stop_at, allow_hyphen_values = true)]
    pub upper_stop: StopAt,
    /// The upper stop's restitution in (0, 1] (default: --r).
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub upper_r: Option<f64>,
    /// The paper's small-parameter scale eps (> 0).
    #[arg(long, default_value_t = 0.01, allow_hyphen_values = true)]
    pub eps: f64,
}

impl ModelArgs {
    /// Validates the flags into core parameters.
    pub fn params(&self) -> Result<Params, CliError> {
        let params = Params::new(self.a, self.b, self.c, self.f, self.r, self.eps)?;
        Ok(params.with_stops(self.stop.0, self.upper_stop.0, self.upper_r)?)
    }
}

/// The theory flag of the commands that evaluate one (`pdf`, `stats`, `compare`).
#[derive(Debug, Clone, Args)]
pub struct LawArgs {
    /// Which theory. Default (pdf, stats): `exact`, the impacting system's Fokker-Planck
    /// equation solved to --tol, where it converges within the default cell budget, else
    /// `corrected` with a warning; (compare, plot): `corrected` (for a scene other than the
    /// paper's, compare: `exact`), the averaged theory
    /// closest to the exact law's mean energy on the validity map (its other statistics
    /// and its densities are not as close; docs/fidelity.md). `paper` reproduces the
    /// paper (eq. 20 loss factor 1 - r). `--loss` is an alias.
    #[arg(long, alias = "loss", value_parser = choice::<Theory>())]
    pub theory: Option<Theory>,
}

impl LawArgs {
    /// The theory named, or the default of `compare` and `plot`: `corrected` where the
    /// averaged theories treat the scene of `params`, else the exact law.
    pub fn averaged_by_default(&self, params: &Params) -> Theory {
        let averaged = vibro_core::Averaged::supports(params).is_ok();
        (self.theory).unwrap_or(if averaged {
            Theory::Corrected
        } else {
            Theory::Exact
        })
    }
}

/// The exact solver's tolerance, for `pdf` and `stats` (where no Monte Carlo runs,
/// `--tol` is an alias; `compare` takes `--exact-tol` alone).
#[derive(Debug, Clone, Args)]
pub struct ExactArgs {
    /// Target relative error of the exact solver's outputs (the exact law only; default
    /// 1e-3). It refines its grids until its estimate meets this, or (with --theory
    /// exact) exits with status 2 naming the output that could not. `--tol` is an alias.
    #[arg(long = "exact-tol", alias = "tol", value_name = "TOL")]
    pub exact_tol: Option<f64>,
}

/// Where a command's result goes.
#[derive(Debug, Clone, Args)]
pub struct OutArgs {
    /// Write the result to FILE instead of stdout, through a temporary name: a failed or
    /// interrupted run leaves an earlier FILE as it was.
    #[arg(long, value_name = "FILE")]
    pub out: Option<std::path::PathBuf>,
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
    #[arg(long, default_value_t = EnsembleSpec::DEFAULT_DT, allow_hyphen_values = true)]
    pub dt: f64,
    /// Run to a relative total error of the mean energy (|bias| + 2 se <= TOL times it):
    /// choose --dt and --time from a short coupled pilot of this model (splitting scheme
    /// only; --paths is kept). The JSON's `accuracy` says what was chosen and reached.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["dt", "time"])]
    pub tol: Option<f64>,
    /// Number of paths of the study.
    #[arg(long, value_parser = count::<u64>, default_value_t = EnsembleSpec::DEFAULT_PATHS)]
    pub paths: u64,
    /// Burn-in time of each path (model time units).
    #[arg(long, default_value_t = EnsembleSpec::DEFAULT_BURN, allow_hyphen_values = true)]
    pub burn: f64,
    /// Sampled time of each path (model time units).
    #[arg(long, default_value_t = EnsembleSpec::DEFAULT_TIME, allow_hyphen_values = true)]
    pub time: f64,
    /// Seed of the study; path i draws from a stream derived from (seed, i) alone.
    #[arg(long, value_parser = count::<u64>, default_value_t = EnsembleSpec::DEFAULT_SEED)]
    pub seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_parser = count::<usize>)]
    pub threads: Option<usize>,
    /// Bins of the energy, displacement, velocity and impact-speed histograms.
    #[arg(long, value_parser = count::<usize>, default_value_t = EnsembleSpec::DEFAULT_BINS)]
    pub bins: usize,
    /// Bins per axis of the joint (x, v) histogram; 0 leaves it out.
    #[arg(long, value_parser = count::<usize>, default_value_t = 0)]
    pub joint_bins: usize,
    /// Run only paths START..END of the study (for batch systems; see `vibro merge`).
    #[arg(long, value_parser = path_range)]
    pub path_range: Option<(u64, u64)>,
    /// Sample the state every N steps, or `auto`: about eight samples per impact cycle,
    /// every pi/(8 omega) in time with omega the frequency at the energy scale (denser
    /// sampling repeats nearly the same states: the standard errors do not move, the run
    /// costs more; docs/cli.md). Impacts are counted at every step either way.
    #[arg(long, default_value = "auto", value_parser = sample_every)]
    pub sample_every: SampleEvery,
    /// Chatter rule: an impact leaving slower than STICK * f_e * sqrt(dt) rests at the stop.
    #[arg(long, default_value_t = vibro_core::sim::Chatter::DEFAULT_FACTOR, allow_hyphen_values = true)]
    pub stick: f64,
    /// What the run computes and writes, comma-separated: mean_energy, impact_rate (with
    /// the stick rate and the rates above each speed), moments (mean displacement,
    /// velocity variance), histograms (or one of energy, displacement, velocity,
    /// impact_speed), joint (with --joint-bins), paths (per-path values, which vibro
    /// merge needs). Default: all of them. What is not asked for is not computed: a
    /// mean_energy-only run observes no sample and no impact beyond the core's sums;
    /// compare compares only what is listed.
    #[arg(long, value_parser = output_names)]
    pub outputs: Option<OutputNames>,
    /// Progress on stderr: `auto` (a bar on a terminal, for runs over a second), `always`
    /// (a bar on a terminal; in a log, a line every ten seconds), `never`.
    #[arg(long, value_parser = choice::<ProgressMode>(), default_value = "auto")]
    pub progress: ProgressMode,
    /// Histograms extend to this many energy scales f_e^2 / (2 b_e + 4 sqrt(a)(1-r)/pi).
    #[arg(long, default_value_t = EnsembleSpec::DEFAULT_RANGE, allow_hyphen_values = true)]
    pub range: f64,
    /// Count the impacts faster than each of these speeds (model units, increasing, at
    /// most 32): rates that converge as dt shrinks, unlike the total count at small r.
    /// Default: 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2 times the velocity scale, the
    /// square root of the energy scale (see --range).
    #[arg(long, value_name = "LIST", value_parser = numbers)]
    pub impact_speeds: Option<Numbers>,
}
