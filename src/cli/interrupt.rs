//! Ctrl-C / SIGTERM: the temporary files of unfinished outputs are removed
//! before the process exits, so an interrupted run leaves nothing behind.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

static TEMPS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

pub fn register_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.push(p.to_path_buf());
    }
}

pub fn unregister_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.retain(|x| x != p);
    }
}

/// Installs the handler (once, at start-up of a command that writes files).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if let Ok(t) = TEMPS.lock() {
            for p in t.iter() {
                let _ = std::fs::remove_file(p);
                let _ = std::fs::remove_dir_all(p);
            }
        }
        eprintln!(
            "tetherquad: interrupted; unfinished files were removed (files completed before, such as earlier frames, are kept)"
        );
        std::process::exit(130);
    });
}
