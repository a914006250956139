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

/// Exit status of a run that missed its `--tol`: its output is written all the same.
pub const MISSED_TOLERANCE: u8 = 3;

/// What a command produced: the text for stdout (or `--out`), and, for a Monte Carlo
/// run that missed its `--tol`, the sentence saying by how much.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Finished {
    /// What goes to stdout or `--out`.
    pub text: String,
    /// Why the run did not reach its tolerance (exit status [`MISSED_TOLERANCE`]).
    pub missed: Option<String>,
}

impl From<String> for Finished {
    fn from(text: String) -> Self {
        Finished { text, missed: None }
    }
}

/// Runs a parsed command line and returns what goes to stdout.
///
/// # Errors
/// A [`CliError`] with a one-line message and the exit status.
pub fn run(cli: &Cli) -> Result<Finished, CliError> {
    Ok(match &cli.command {
        Command::Pdf(args) => analytic::pdf(args)?.into(),
        Command::Stats(args) => analytic::stats(args)?.into(),
        Command::Simulate(args) => simulate::simulate(args)?,
        Command::Compare(args) => compare::compare(args)?,
        Command::Merge(args) => simulate::merge(args)?.into(),
        Command::Figure(args) => reports::figure(args)?.into(),
        Command::Plot(args) => reports::plot(args)?.into(),
        Command::Bench(args) => reports::bench(args)?.into(),
        Command::Validity(args) => reports::validity(args)?.into(),
        Command::Completions(args) => completions(args.shell).into(),
        Command::Man => man()?.into(),
    })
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
