//! Ctrl-C / SIGTERM: the temporary files of unfinished outputs (registered
//! in [`crate::io::temp`]) are removed before the process exits, so an
//! interrupted run leaves nothing behind.

/// Installs the handler (once, at start-up of a command that writes files).
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        crate::io::temp::remove_all();
        // Over a progress line, if one is there.
        if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
            eprint!("\r\x1b[K");
        }
        eprintln!(
            "tetherquad: interrupted; unfinished files were removed (files completed before, such as earlier frames, are kept)"
        );
        std::process::exit(130);
    });
}
