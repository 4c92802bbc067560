//! Long calls on a worker thread, the caller detached from the interpreter: other Python
//! threads run, and a signal (Ctrl-C) is noticed within 50 ms.

use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::error::AsmwError;

/// Runs `f` on a new thread and waits for it without holding the GIL, checking for signals
/// every 50 ms. On a signal (KeyboardInterrupt) the call returns at once; the worker finishes
/// its work in the background and its result is dropped.
pub fn run_detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("asmw-worker".into())
        .spawn(move || {
            let _ = tx.send(f());
        })
        .map_err(|e| AsmwError::new_err(format!("cannot start a worker thread: {e}")))?;
    // A Receiver is Send but not Sync; the detached closure borrows it through a lock.
    let rx = std::sync::Mutex::new(rx);
    loop {
        let got = py.detach(|| {
            rx.lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
                .recv_timeout(Duration::from_millis(50))
        });
        match got {
            Ok(v) => return Ok(v),
            Err(mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(AsmwError::new_err(
                    "internal error: the computation panicked (please report it)".to_string(),
                ))
            }
        }
    }
}
