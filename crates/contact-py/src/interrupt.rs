//! Ctrl-C while Rust runs: the work runs on a worker thread with the GIL released, and the
//! calling thread wakes every [`POLL`] to let Python handle its signals. When a handler raises
//! (`KeyboardInterrupt`), the worker is told to stop through a flag it checks every tick, is
//! joined, and the exception propagates.

use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// How often the calling thread checks for signals while the work runs.
pub const POLL: Duration = Duration::from_millis(10);

/// Runs `work` on a worker thread, the GIL released, checking for Python signals every
/// [`POLL`]; when a signal handler raises, sets `stop`. `work` must return soon after `stop`
/// is set; its result is then dropped and the handler's exception is returned.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    stop: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let caller = std::thread::current();
        let worker = scope.spawn(move || {
            let out = work();
            // Wake the caller now rather than at its next poll.
            caller.unpark();
            out
        });
        let interrupted = loop {
            // A wake-up that comes before the park is kept, so none is lost.
            py.detach(|| std::thread::park_timeout(POLL));
            if worker.is_finished() {
                break None;
            }
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::Relaxed);
                break Some(e);
            }
        };
        let out = py.detach(|| worker.join());
        match (interrupted, out) {
            (Some(e), _) => Err(e),
            (None, Ok(out)) => Ok(out),
            (None, Err(panic)) => std::panic::resume_unwind(panic),
        }
    })
}
