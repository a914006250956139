//! `vibro`: the host side of vibro. The command line, and (from the core) the
//! analytical stationary response of the noisy vibro-impact Duffing oscillator.

pub mod cli;
mod commands;
pub mod engine;
pub mod error;
pub mod exact;
mod io;
pub mod law;
pub mod named;

pub use error::{CliError, ErrorKind};
pub use io::write_atomic;
pub use vibro_core::{Param, Params};

use cli::{Cli, Command};
use commands::{analytic, bench, compare, figure, plot, simulate, validity};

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
        Command::Plot(args) => plot::plot(args),
        Command::Bench(args) => bench::bench(args),
        Command::Validity(args) => validity::validity(args),
        Command::Completions(args) => Ok(completions(args.shell)),
        Command::Man => man(),
    }
}

/// [`run`], with the warnings it gives returned instead of printed on stderr (notes are
/// dropped: what they say is in the output).
pub fn run_capturing(cli: &Cli) -> (Result<String, CliError>, Vec<String>) {
    capturing_warnings(|| run(cli))
}

/// Runs `f`, returning the warnings vibro gives on this thread meanwhile instead of
/// printing them.
pub fn capturing_warnings<T>(f: impl FnOnce() -> T) -> (T, Vec<String>) {
    commands::guards::capturing(f)
}

/// The warnings `vibro pdf` gives about `law`: an averaged theory far from the corrected
/// one here, or a model outside the range the corrected theory was measured on.
pub fn density_warnings(law: &law::Law) -> Vec<String> {
    commands::guards::law_warnings(law, false)
}

/// The shell completion script for `shell`, from the clap definitions.
fn completions(shell: clap_complete::Shell) -> String {
    let mut out = Vec::new();
    clap_complete::generate(
        shell,
        &mut <Cli as clap::CommandFactory>::command(),
        "vibro",
        &mut out,
    );
    String::from_utf8_lossy(&out).into_owned()
}

/// The roff manual page, from the clap definitions.
fn man() -> Result<String, CliError> {
    let mut out = Vec::new();
    clap_mangen::Man::new(<Cli as clap::CommandFactory>::command())
        .render(&mut out)
        .map_err(|e| CliError::internal(format!("cannot render the manual page: {e}")))?;
    Ok(String::from_utf8_lossy(&out).into_owned())
}
