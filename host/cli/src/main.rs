use clap::{CommandFactory, FromArgMatches};
use std::io::Write;
use std::process::ExitCode;
use vibro_cli::args::Cli;
use vibro_cli::CliError;

/// Exit status after Ctrl-C: 128 + SIGINT, as shells report it.
const INTERRUPTED: i32 = 130;

/// The command line parsed, with `--version` naming the build of the lockstep loop that
/// runs here (the numbers are the same at every level; which one ran is for the record).
fn parse() -> Result<Cli, clap::Error> {
    let (level, best) = (
        vibro::engine::simd_level(),
        vibro::engine::best_simd_level(),
    );
    let long_version = format!(
        "{}\nSIMD: {} (this processor's best: {}; VIBRO_SIMD=none|avx2|avx512 caps it)",
        env!("CARGO_PKG_VERSION"),
        level.name(),
        best.name()
    );
    // Built once per process; clap keeps a `&'static str` (its "string" feature aside).
    let long_version: &'static str = Box::leak(long_version.into_boxed_str());
    let matches = Cli::command()
        .long_version(long_version)
        .try_get_matches()?;
    Cli::from_arg_matches(&matches)
}

fn main() -> ExitCode {
    let cli = match parse() {
        Ok(cli) => cli,
        Err(err) if !err.use_stderr() => {
            // --help and --version: print as clap formats them, exit 0.
            let _ = err.print();
            return ExitCode::SUCCESS;
        }
        Err(err) => {
            // clap's whole message: the problem, suggestions for typos, the possible
            // values, the usage line. Exit status 2 for bad input, as everywhere.
            let _ = err.print();
            return ExitCode::from(2);
        }
    };
    vibro::warnings::set_spelling(vibro_cli::error::with_flags);
    let out_file = cli.command.out_file().map(|p| p.display().to_string());
    // Results are written only at the end, so an interrupted run has written nothing.
    let _ = ctrlc::set_handler(move || {
        let kept = out_file
            .as_ref()
            .map_or(String::new(), |f| format!("; an earlier {f} is unchanged"));
        eprintln!("vibro: interrupted; nothing was written{kept}");
        std::process::exit(INTERRUPTED);
    });
    match vibro_cli::run(&cli) {
        Ok(output) => {
            let delivered = deliver(&cli, &output.text);
            match output.missed {
                Some(why) if delivered == ExitCode::SUCCESS => {
                    eprintln!("error: {}", vibro_cli::error::with_flags(&why));
                    ExitCode::from(vibro_cli::MISSED_TOLERANCE)
                }
                _ => delivered,
            }
        }
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(err.status as u8)
        }
    }
}

/// Writes the result to `--out` (through a temporary name) or to stdout.
fn deliver(cli: &Cli, text: &str) -> ExitCode {
    if let Some(path) = cli.command.out_file() {
        return match vibro::write_atomic(path, text).map_err(CliError::from) {
            Ok(()) => ExitCode::SUCCESS,
            Err(err) => {
                eprintln!("error: --out: {err}");
                ExitCode::from(err.status as u8)
            }
        };
    }
    let mut stdout = std::io::stdout().lock();
    if stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .is_err()
    {
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}
