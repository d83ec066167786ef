//! A reset or controller change that waits for its LQR gain, computed on a
//! thread of its own so that the physics thread keeps answering (pause,
//! another change, quit) and publishing while a long chain's Riccati
//! equation is solved (issue: a 200-link flexible chain hung in silence).

use super::messages::{Command, Computing};
use crate::physics::lqr::Progress;
use crate::physics::scenario::Scenario;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The command waiting, and the solve under way for it.
pub struct LqrJob {
    /// Taken when the solve ends.
    command: Option<Command>,
    links: usize,
    started: Instant,
    progress: Arc<Mutex<Option<Progress>>>,
    cancel: Arc<AtomicBool>,
    done: Receiver<Result<(), String>>,
}

impl LqrJob {
    /// Starts solving for `sc` (what `command` would build, `links` long).
    pub fn start(command: Command, sc: Scenario, links: usize) -> std::io::Result<Self> {
        let progress = Arc::new(Mutex::new(None));
        let cancel = Arc::new(AtomicBool::new(false));
        let (tx, rx) = mpsc::channel();
        let (p, stop) = (progress.clone(), cancel.clone());
        std::thread::Builder::new()
            .name("lqr".into())
            .spawn(move || {
                let r = crate::physics::run::prepare_lqr(&sc, &mut |pr| {
                    if let Ok(mut slot) = p.lock() {
                        *slot = Some(pr);
                    }
                    !stop.load(Ordering::Relaxed)
                });
                let _ = tx.send(r.map_err(|e| e.to_string()));
            })?;
        Ok(Self {
            command: Some(command),
            links,
            started: Instant::now(),
            progress,
            cancel,
            done: rx,
        })
    }

    /// Once the solve has ended: the command, and whether its gain is ready
    /// (then the command builds from the cache at once) or why not.
    pub fn poll(&mut self) -> Option<(Command, Result<(), String>)> {
        let outcome = match self.done.try_recv() {
            Ok(r) => r,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => Err("the LQR computation stopped".into()),
        };
        Some((self.command.take()?, outcome))
    }

    /// For the status line.
    pub fn status(&self) -> Computing {
        Computing {
            links: self.links,
            elapsed: self.started.elapsed().as_secs_f64(),
            progress: self.progress.lock().ok().and_then(|g| *g),
        }
    }
}

impl Drop for LqrJob {
    /// A superseded or abandoned solve stops at its next iteration.
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}
