//! A progress line on a terminal's stderr for a long `simulate`: without
//! it the take-off scenario (1.9 M steps) sat silent for a minute.
//! Nothing is printed when stderr is not a terminal (pipes, logs, the
//! tests), or for runs that end within [`Progress::QUIET`].

use std::cell::Cell;
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// What a long run has done, said at most once a [`Progress::EVERY`].
pub struct Progress {
    total: u64,
    dt: f64,
    start: Instant,
    /// When a line was last written (`None`: none yet).
    last: Cell<Option<Duration>>,
    tty: bool,
}

impl Progress {
    /// No line before this: most runs end sooner, and say nothing.
    pub const QUIET: Duration = Duration::from_secs(2);
    /// Between two lines.
    pub const EVERY: Duration = Duration::from_millis(500);

    /// For a run of `total` steps of `dt`, on stderr if it is a terminal.
    pub fn new(total: u64, dt: f64) -> Self {
        Self::with_terminal(total, dt, std::io::stderr().is_terminal(), Instant::now())
    }

    fn with_terminal(total: u64, dt: f64, tty: bool, start: Instant) -> Self {
        Self {
            total,
            dt,
            start,
            last: Cell::new(None),
            tty,
        }
    }

    /// The line for `done` steps at `elapsed`, if one is due: the simulated
    /// time, the share done, the wall time and what is left at this pace.
    pub fn line(&self, done: u64, elapsed: Duration) -> Option<String> {
        if elapsed < Self::QUIET || self.total == 0 {
            return None;
        }
        if let Some(last) = self.last.get()
            && elapsed < last + Self::EVERY
        {
            return None;
        }
        self.last.set(Some(elapsed));
        let share = done as f64 / self.total as f64;
        let secs = elapsed.as_secs_f64();
        let left = if done > 0 {
            secs * (self.total - done.min(self.total)) as f64 / done as f64
        } else {
            f64::NAN
        };
        Some(format!(
            "simulating: t = {:.2} of {:.2} s ({:.0} %), {:.0} s so far, about {:.0} s left",
            done as f64 * self.dt,
            self.total as f64 * self.dt,
            100.0 * share,
            secs,
            left
        ))
    }

    /// Writes the due line for `done` steps over the last one (a
    /// terminal's carriage return), if stderr is a terminal.
    pub fn tick(&self, done: u64) {
        if !self.tty {
            return;
        }
        if let Some(l) = self.line(done, self.start.elapsed()) {
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[K{l}");
            let _ = e.flush();
        }
    }

    /// Clears the line, if one was written: what follows (an error, the
    /// prompt) starts on a clean line.
    pub fn finish(&self) {
        if self.tty && self.last.get().is_some() {
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[K");
            let _ = e.flush();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(ms: u64) -> Duration {
        Duration::from_millis(ms)
    }

    #[test]
    fn quiet_at_first_then_at_most_twice_a_second_with_the_pace_so_far() {
        let p = Progress::with_terminal(48_000, 1e-3, false, Instant::now());
        assert_eq!(p.line(1000, at(1999)), None, "within the first 2 s");
        // 12 000 of 48 000 steps in 3 s: a quarter, 9 s left at this pace.
        assert_eq!(
            p.line(12_000, at(3000)).as_deref(),
            Some("simulating: t = 12.00 of 48.00 s (25 %), 3 s so far, about 9 s left")
        );
        assert_eq!(p.line(12_100, at(3499)), None, "0.499 s after a line");
        let l = p.line(36_000, at(3500)).unwrap();
        assert!(
            l.contains("t = 36.00 of 48.00 s (75 %)") && l.ends_with("about 1 s left"),
            "{l}"
        );
    }

    #[test]
    fn nothing_is_written_without_a_terminal() {
        // A run 5 s along, whose line would be due on a terminal.
        let start = Instant::now() - Duration::from_secs(5);
        let p = Progress::with_terminal(10, 1e-3, false, start);
        p.tick(5);
        p.finish();
        assert!(p.last.get().is_none(), "a line was made for no terminal");
        assert!(p.line(5, start.elapsed()).is_some(), "one was due");
    }
}
