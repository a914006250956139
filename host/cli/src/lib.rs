//! `vibro-cli`: the `vibro` command. It turns flags into the library's typed requests
//! at parse time ([`args`]), runs them through the library (`vibro`) and the reports
//! (`vibro-reports`), and prints the records as text, CSV or JSON. It is the only place
//! that spells a parameter as a flag ([`error`]).

pub mod args;
mod commands;
pub mod error;

pub use error::{CliError, ErrorKind};

use args::{Cli, Command};
use commands::{analytic, compare, reports, simulate};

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
        Command::Figure(args) => reports::figure(args),
        Command::Plot(args) => reports::plot(args),
        Command::Bench(args) => reports::bench(args),
        Command::Validity(args) => reports::validity(args),
        Command::Completions(args) => Ok(completions(args.shell)),
        Command::Man => man(),
    }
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
