//! Ctrl+C while a run goes on in native code with the GIL released.
//!
//! Python only sets a flag in its C-level signal handler; the
//! `KeyboardInterrupt` is raised when the main thread next runs Python's
//! handlers, which a run without the GIL never does: Ctrl+C on a long
//! `simulate` waited for the whole run, and then surfaced in whatever
//! Python call came next (once a panic in numpy's first import). Here,
//! for a call of more than [`LONG`] steps on Python's main thread, the
//! runs go on worker threads and the calling thread asks Python every
//! 20 ms ([`Interrupt::check`]), while the runs ask
//! [`Interrupt::stopped`] every [`tetherquad::physics::run::STOP_EVERY`]
//! steps: the handler's exception stops them and is what the call raises.
//! (`Simulation.step` goes in slices instead, its Simulation free between
//! them for a handler to read.)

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

    /// `r`, or the exception a signal handler raised while it was made.
    pub(crate) fn result<R>(self, r: R) -> PyResult<R> {
        match self.error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            Some(e) => Err(e),
            None => Ok(r),
        }
    }
}

/// A call of more steps than this asks for Ctrl+C while it runs; a
/// shorter one (a few milliseconds) is not worth a thread or a slice.
pub(crate) const LONG: u64 = 4096;

/// How long a slice of `Simulation.step` runs before Python's signal
/// handlers get their turn.
pub(crate) const SLICE: std::time::Duration = std::time::Duration::from_millis(20);

/// Whether this is Python's main thread, the only one that runs signal
/// handlers.
pub(crate) fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    let main = threading.call_method0("main_thread")?;
    Ok(main.is(&threading.call_method0("current_thread")?))
}

/// `work(stop)` on a scoped thread of its own while the calling thread
/// runs Python's signal handlers every 20 ms ([`Interrupt::check`]), the
/// GIL released meanwhile: `stop` says yes once a handler raised, whose
/// exception is then the result. The physics thread never waits for the
/// GIL (a check on the calling thread would, up to Python's 5 ms switch
/// interval, whenever another Python thread holds it).
///
/// A run of no more than [`LONG`] `steps`, or one called from another
/// thread than Python's main one (where no handler runs), is `work` with
/// the GIL released and a `stop` that never says yes, on this thread.
pub(crate) fn detached<R: Send>(
    py: Python<'_>,
    steps: u64,
    work: impl FnOnce(&dyn Fn() -> bool) -> R + Send,
) -> PyResult<R> {
    if steps <= LONG || !on_main_thread(py)? {
        return Ok(py.detach(|| work(&|| false)));
    }
    let interrupt = Interrupt::default();
    let r = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = std::sync::mpsc::channel::<()>();
            let interrupt = &interrupt;
            let worker = scope.spawn(move || {
                let r = work(&|| interrupt.stopped());
                let _ = tx.send(());
                r
            });
            wait(&rx, 1, interrupt);
            worker.join()
        })
    });
    match r {
        Ok(r) => interrupt.result(r),
        // The work's own panics are caught in it; this is a bug.
        Err(_) => Err(pyo3::exceptions::PyRuntimeError::new_err(
            "internal error: a worker thread died",
        )),
    }
}

/// Waits for `workers` messages on `rx` (a worker's end; a dropped sender
/// ends the wait too), running [`Interrupt::check`] every 20 ms and once
/// at the end (a signal of the last milliseconds is the call's too).
pub(crate) fn wait(rx: &std::sync::mpsc::Receiver<()>, workers: usize, interrupt: &Interrupt) {
    use std::sync::mpsc::RecvTimeoutError;
    let mut ended = 0;
    while ended < workers {
        match rx.recv_timeout(std::time::Duration::from_millis(20)) {
            Ok(()) => ended += 1,
            Err(RecvTimeoutError::Timeout) => interrupt.check(),
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    interrupt.check();
}
