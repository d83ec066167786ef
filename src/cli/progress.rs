//! A progress bar on a terminal's stderr for a long `simulate` (indicatif,
//! as `sweep`'s): without it the take-off scenario (1.9 M steps) sat
//! silent for a minute. Nothing is drawn when stderr is not a terminal
//! (pipes, logs, the tests), or for runs that end within
//! [`Progress::QUIET`].

use indicatif::{ProgressBar, ProgressStyle};
use std::cell::OnceCell;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// The bar of a run of `total` steps of `dt`, made once it is due.
pub struct Progress {
    total: u64,
    dt: f64,
    start: Instant,
    tty: bool,
    bar: OnceCell<ProgressBar>,
}

impl Progress {
    /// No bar before this: most runs end sooner, and say nothing.
    pub const QUIET: Duration = Duration::from_secs(2);

    /// For a run of `total` steps of `dt`, on stderr if it is a terminal.
    pub fn new(total: u64, dt: f64) -> Self {
        Self::with_terminal(total, dt, std::io::stderr().is_terminal(), Instant::now())
    }

    fn with_terminal(total: u64, dt: f64, tty: bool, start: Instant) -> Self {
        Self {
            total,
            dt,
            start,
            tty,
            bar: OnceCell::new(),
        }
    }

    /// Whether a bar is due for a run `elapsed` along.
    fn due(&self, elapsed: Duration) -> bool {
        self.tty && self.total > 0 && elapsed >= Self::QUIET
    }

    /// The bar's message after `done` steps: the simulated time.
    fn message(&self, done: u64) -> String {
        format!(
            "t = {:.2} of {:.2} s",
            done.min(self.total) as f64 * self.dt,
            self.total as f64 * self.dt
        )
    }

    /// Moves the bar to `done` steps (indicatif draws it at most 20 times
    /// a second), making it once the run is [`Progress::QUIET`] along.
    pub fn tick(&self, done: u64) {
        if self.bar.get().is_none() && !self.due(self.start.elapsed()) {
            return;
        }
        let bar = self.bar.get_or_init(|| {
            let style = ProgressStyle::with_template(
                "simulating {msg} [{bar:30}] {percent:>3} % {elapsed} so far, {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            ProgressBar::new(self.total).with_style(style)
        });
        bar.set_position(done.min(self.total));
        bar.set_message(self.message(done));
    }

    /// Clears the bar, if one was drawn: what follows starts on a clean line.
    pub fn finish(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bar_is_due_after_two_seconds_on_a_terminal_only() {
        let on = Progress::with_terminal(48_000, 1e-3, true, Instant::now());
        assert!(!on.due(Duration::from_millis(1999)) && on.due(Duration::from_secs(2)));
        let off = Progress::with_terminal(48_000, 1e-3, false, Instant::now());
        assert!(!off.due(Duration::from_secs(60)));
        // A run 5 s along without a terminal makes no bar.
        let off = Progress::with_terminal(10, 1e-3, false, Instant::now() - Duration::from_secs(5));
        off.tick(5);
        off.finish();
        assert!(off.bar.get().is_none());
        assert_eq!(on.message(12_000), "t = 12.00 of 48.00 s");
        assert_eq!(on.message(60_000), "t = 48.00 of 48.00 s");
    }
}
