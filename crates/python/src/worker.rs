//! Long calls on a worker thread, the caller detached from the interpreter: other Python
//! threads run, and a signal (Ctrl-C) is noticed within 50 ms. Calls that can be cancelled
//! (the descriptors) are stopped, so an interrupted call gives its cores back.

use std::sync::mpsc;
use std::time::Duration;

use asmw_descriptor::Cancel;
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
    run(py, None, f)
}

/// [`run_detached`] for work that watches `cancel`: on a signal the flag is raised and the call
/// waits (still detached) until the worker has stopped, then raises the signal's exception. A
/// second signal while it waits returns at once, leaving the worker to stop on its own.
pub fn run_cancellable<T, F>(py: Python<'_>, cancel: Cancel, f: F) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    run(py, Some(cancel), f)
}

fn run<T, F>(py: Python<'_>, cancel: Option<Cancel>, f: F) -> PyResult<T>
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
    let wait = || {
        py.detach(|| {
            rx.lock()
                .unwrap_or_else(|poisoned| poisoned.into_inner())
                .recv_timeout(Duration::from_millis(50))
        })
    };
    let panicked =
        || AsmwError::new_err("internal error: the computation panicked (please report it)");
    loop {
        match wait() {
            Ok(v) => return Ok(v),
            Err(mpsc::RecvTimeoutError::Disconnected) => return Err(panicked()),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let Err(interrupt) = py.check_signals() else {
                    continue;
                };
                let Some(cancel) = &cancel else {
                    return Err(interrupt);
                };
                cancel.cancel();
                // The worker stops at its next check; its result (Cancelled) is dropped.
                loop {
                    match wait() {
                        Ok(_) | Err(mpsc::RecvTimeoutError::Disconnected) => return Err(interrupt),
                        // A second signal: return now, the worker stops on its own.
                        Err(mpsc::RecvTimeoutError::Timeout) => py.check_signals()?,
                    }
                }
            }
        }
    }
}
