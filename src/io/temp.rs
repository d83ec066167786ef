//! The temporary files of unfinished outputs, registered so that an
//! interrupt (Ctrl-C, SIGTERM: the handler is the command line's) removes
//! them before the process exits.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Marks `p` as unfinished: removed if the process is interrupted.
pub fn register_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.push(p.to_path_buf());
    }
}

/// `p` is finished (renamed) or already removed.
pub fn unregister_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.retain(|x| x != p);
    }
}

/// Removes every registered file or directory (from the interrupt handler).
pub fn remove_all() {
    if let Ok(t) = TEMPS.lock() {
        for p in t.iter() {
            let _ = std::fs::remove_file(p);
            let _ = std::fs::remove_dir_all(p);
        }
    }
}
