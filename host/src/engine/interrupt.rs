//! Stopping runs early: for callers that catch Ctrl-C themselves (the Python package)
//! rather than letting it end the process (the command line).

use std::sync::atomic::{AtomicU64, Ordering};

/// How many times [`interrupt`] was called: a run stops when it changes, so a run
/// started after an interrupt is not stopped by it.
static INTERRUPTS: AtomicU64 = AtomicU64::new(0);

/// Asks every ensemble and exact solve running now to stop: an ensemble finishes the
/// path group it is in and returns
/// [`EngineError::Interrupted`](super::EngineError::Interrupted), an exact solve the
/// grid it is on and returns
/// [`ExactError::Interrupted`](crate::exact::ExactError::Interrupted).
pub fn interrupt() {
    INTERRUPTS.fetch_add(1, Ordering::Relaxed);
}

/// What a run checks between path groups (and the exact solver between grids).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Watch {
    counter: &'static AtomicU64,
    at: u64,
}

impl Watch {
    /// Watches for calls of [`interrupt`] from now on.
    pub(crate) fn start() -> Self {
        Self::on(&INTERRUPTS)
    }

    /// Watches `counter` (tests give each run a counter of its own).
    pub(crate) fn on(counter: &'static AtomicU64) -> Self {
        Watch {
            counter,
            at: counter.load(Ordering::Relaxed),
        }
    }

    /// Whether an interrupt came since the watch started.
    pub(crate) fn stopped(self) -> bool {
        self.counter.load(Ordering::Relaxed) != self.at
    }
}

#[cfg(test)]
mod tests {
    use super::Watch;
    use std::sync::atomic::{AtomicU64, Ordering};

    /// On a counter of its own: the global one would stop the other tests' runs.
    #[test]
    fn a_watch_sees_only_later_interrupts() {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let before = Watch::on(&COUNTER);
        assert!(!before.stopped());
        COUNTER.fetch_add(1, Ordering::Relaxed);
        assert!(before.stopped());
        assert!(!Watch::on(&COUNTER).stopped());
    }
}
