//! Ctrl+C while a run goes on in native code with the GIL released.
//!
//! Python only sets a flag in its C-level signal handler; the
//! `KeyboardInterrupt` is raised when the main thread next runs Python's
//! handlers, which a run without the GIL never does: Ctrl+C on a long
//! `simulate` waited for the whole run, and then surfaced in whatever
//! Python call came next (once a panic in numpy's first import). Here the
//! thread that released the GIL asks Python every few milliseconds
//! ([`Interrupt::check`]), and the runs ask [`Interrupt::stopped`] every
//! [`tetherquad::physics::run::STOP_EVERY`] steps: the handler's exception
//! stops them and is what the call raises.

use pyo3::prelude::*;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

#[derive(Default)]
pub(crate) struct Interrupt {
    stopped: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl Interrupt {
    /// Whether the runs should stop (any thread).
    pub(crate) fn stopped(&self) -> bool {
        self.stopped.load(Ordering::Relaxed)
    }

    /// Runs Python's signal handlers (they run only on the main thread:
    /// elsewhere this does nothing, as Python's own check does); an
    /// exception of theirs is kept, and the runs are told to stop. For the
    /// thread that released the GIL.
    pub(crate) fn check(&self) {
        if self.stopped() {
            return;
        }
        if let Err(e) = Python::attach(|py| py.check_signals()) {
            *self.error.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
            self.stopped.store(true, Ordering::Relaxed);
        }
    }

    /// [`Interrupt::check`], then whether to stop: the `stop` of a run on
    /// the thread that released the GIL.
    pub(crate) fn check_stopped(&self) -> bool {
        self.check();
        self.stopped()
    }

    /// `r`, or the exception a signal handler raised while it was made.
    pub(crate) fn result<R>(self, r: R) -> PyResult<R> {
        match self.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            Some(e) => Err(e),
            None => Ok(r),
        }
    }
}
