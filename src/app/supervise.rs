//! A thread whose panic is caught and kept for the UI to show (the physics
//! thread: a bug in it must reach the panel, not end the window).

use std::sync::{Arc, Mutex};

/// The text of a panic's payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Where a thread leaves the message of its panic.
pub type FailureSlot = Arc<Mutex<Option<String>>>;

/// Runs `body` on a thread named `name`; a panic in it is caught and its
/// message left in the returned slot (the UI shows it).
pub fn supervised(
    name: &str,
    body: impl FnOnce() + Send + 'static,
) -> std::io::Result<(std::thread::JoinHandle<()>, FailureSlot)> {
    let failure = Arc::new(Mutex::new(None));
    let slot = failure.clone();
    let handle = std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            if let Err(payload) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(body))
                && let Ok(mut f) = slot.lock()
            {
                *f = Some(panic_message(payload.as_ref()));
            }
        })?;
    Ok((handle, failure))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_of_the_thread_is_reported() {
        let (handle, failure) = supervised("test", || panic!("boom at t = 1.5")).unwrap();
        let _ = handle.join();
        assert_eq!(failure.lock().unwrap().as_deref(), Some("boom at t = 1.5"));
        let (handle, failure) = supervised("test", || {}).unwrap();
        let _ = handle.join();
        assert_eq!(*failure.lock().unwrap(), None);
    }
}
