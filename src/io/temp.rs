//! The temporary files of unfinished outputs, registered so that an
//! interrupt (Ctrl-C, SIGTERM: the handler is the command line's) removes
//! them before the process exits.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The registered files, and whether an interrupt has removed them (then
/// no new temporary file may be created: the process is about to exit).
static TEMPS: Mutex<(Vec<PathBuf>, bool)> = Mutex::new((Vec::new(), false));

/// Creates `p` and registers it in one step under the registry's lock, so
/// that an interrupt either removes it or comes before it is created (and
/// then it is not): without this, a file created between the handler's
/// sweep and the exit stayed behind (`.frame_00008.png.tmp-…`).
pub fn create_registered(p: &Path) -> std::io::Result<std::fs::File> {
    let mut t = TEMPS
        .lock()
        .map_err(|_| std::io::Error::other("the temporary-file registry is poisoned"))?;
    if t.1 {
        return Err(std::io::Error::new(
            std::io::ErrorKind::Interrupted,
            "interrupted: no new file is written",
        ));
    }
    let f = std::fs::File::create(p)?;
    t.0.push(p.to_path_buf());
    Ok(f)
}

/// Marks `p` as unfinished: removed if the process is interrupted.
pub fn register_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.0.push(p.to_path_buf());
    }
}

/// `p` is finished (renamed) or already removed.
pub fn unregister_temp(p: &Path) {
    if let Ok(mut t) = TEMPS.lock() {
        t.0.retain(|x| x != p);
    }
}

/// Removes every registered file or directory (from the interrupt handler).
pub fn remove_all() {
    if let Ok(mut t) = TEMPS.lock() {
        t.1 = true;
        for p in t.0.iter() {
            let _ = std::fs::remove_file(p);
            let _ = std::fs::remove_dir_all(p);
        }
    }
}
