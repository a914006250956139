//! The progress bar and log lines of a long run (`--progress`).

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// When a run reports its progress on stderr.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar on a terminal, for runs over a second; nothing in logs.
    Auto,
    /// A bar on a terminal from the start; in logs, a line every ten seconds.
    Always,
    /// Nothing.
    Never,
}

impl crate::named::Named for ProgressMode {
    const ALL: &'static [Self] = &[
        ProgressMode::Auto,
        ProgressMode::Always,
        ProgressMode::Never,
    ];

    fn name(self) -> &'static str {
        match self {
            ProgressMode::Auto => "auto",
            ProgressMode::Always => "always",
            ProgressMode::Never => "never",
        }
    }

    fn help(self) -> &'static str {
        match self {
            ProgressMode::Auto => "A bar on a terminal, for runs over a second; nothing in logs",
            ProgressMode::Always => {
                "A bar on a terminal from the start; in logs, a line every ten seconds"
            }
            ProgressMode::Never => "Nothing",
        }
    }
}

/// The mode of every later run of this process (the commands set it from `--progress`).
pub(super) static PROGRESS_MODE: AtomicU8 = AtomicU8::new(0);

/// Sets how later runs report their progress.
pub fn set_progress(mode: ProgressMode) {
    PROGRESS_MODE.store(mode as u8, Ordering::Relaxed);
}

pub(super) fn progress_mode() -> ProgressMode {
    match PROGRESS_MODE.load(Ordering::Relaxed) {
        1 => ProgressMode::Always,
        2 => ProgressMode::Never,
        _ => ProgressMode::Auto,
    }
}

/// Seconds left at the rate measured since the start (`done` of `total` in `elapsed`):
/// paths cost alike, so the whole run's average rate is the honest predictor.
pub(super) fn eta_seconds(done: u64, total: u64, elapsed: f64) -> Option<f64> {
    (done > 0).then(|| elapsed * (total.saturating_sub(done)) as f64 / done as f64)
}

/// The progress of a run on stderr: a bar on a terminal, lines in a log.
pub(super) struct Progress {
    bar: ProgressBar,
    began: Instant,
    mode: ProgressMode,
    terminal: bool,
    /// When the last log line was printed.
    last_line: Mutex<Instant>,
}

/// Between two log lines of [`ProgressMode::Always`].
pub(super) const LOG_EVERY: Duration = Duration::from_secs(10);

impl Progress {
    pub(super) fn new(total: u64) -> Self {
        let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:40}] {pos}/{len} paths, eta {rate_eta}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .with_key(
                "rate_eta",
                |state: &ProgressState, w: &mut dyn std::fmt::Write| {
                    let eta = eta_seconds(
                        state.pos(),
                        state.len().unwrap_or(0),
                        state.elapsed().as_secs_f64(),
                    );
                    let _ = write!(w, "{}", eta.map_or("?".into(), |s| format!("{s:.0} s")));
                },
            )
            .progress_chars("=> "),
        );
        let mode = progress_mode();
        let terminal = std::io::stderr().is_terminal();
        if mode == ProgressMode::Always && terminal {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
        Progress {
            bar,
            began: Instant::now(),
            mode,
            terminal,
            last_line: Mutex::new(Instant::now()),
        }
    }

    pub(super) fn advance(&self, paths: u64) {
        self.bar.inc(paths);
        match (self.mode, self.terminal) {
            (ProgressMode::Auto, true)
                if self.bar.is_hidden() && self.began.elapsed() > Duration::from_secs(1) =>
            {
                self.bar.set_draw_target(ProgressDrawTarget::stderr());
            }
            (ProgressMode::Always, false) => self.log_line(),
            _ => {}
        }
    }

    /// One line for a log, at most every [`LOG_EVERY`].
    fn log_line(&self) {
        let Ok(mut last) = self.last_line.lock() else {
            return;
        };
        if last.elapsed() < LOG_EVERY {
            return;
        }
        *last = Instant::now();
        let (done, total) = (self.bar.position(), self.bar.length().unwrap_or(0));
        let elapsed = self.began.elapsed().as_secs_f64();
        let eta = eta_seconds(done, total, elapsed).map_or("?".into(), |s| format!("{s:.0} s"));
        eprintln!("progress: {done}/{total} paths, {elapsed:.0} s elapsed, eta {eta}");
    }

    pub(super) fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

#[cfg(test)]
mod tests {
    /// The ETA extrapolates the rate of the whole run so far: a quarter done in 10 s
    /// leaves 30 s; nothing done, no estimate.
    #[test]
    fn eta_is_the_remaining_paths_at_the_measured_rate() {
        assert_eq!(super::eta_seconds(25, 100, 10.0), Some(30.0));
        assert_eq!(super::eta_seconds(100, 100, 10.0), Some(0.0));
        assert_eq!(super::eta_seconds(0, 100, 10.0), None);
    }
}
