//! `vibro`: the host side of vibro. The command line, and (from the core) the
//! analytical stationary response of the noisy vibro-impact Duffing oscillator.

pub mod analytic;
pub mod bench;
mod bench_exact;
pub mod cli;
pub mod compare;
pub mod ensemble;
pub mod error;
pub mod exact;
pub mod figure;
pub mod law;
pub mod output;
#[cfg(target_arch = "x86_64")]
pub mod simd;
pub mod simulate;
pub mod validity;

pub use error::CliError;

use cli::{Cli, Command};

/// Runs a parsed command line and returns what goes to stdout.
///
/// # Errors
/// A [`CliError`] with a one-line message and the exit status.
pub fn run(cli: &Cli) -> Result<String, CliError> {
    match &cli.command {
        Command::Pdf(args) => analytic::pdf(args),
        Command::Stats(args) => analytic::stats(args),
        Command::Simulate(args) => simulate::simulate(args),
        Command::Compare(args) => compare::compare(args),
        Command::Merge(args) => simulate::merge(args),
        Command::Figure(args) => figure::figure(args),
        Command::Bench(args) => bench::bench(args),
        Command::Validity(args) => validity::validity(args),
    }
}
