//! The threads a sweep runs on, and the calling thread's part while they run: Ctrl-C and
//! progress reports, with the GIL released between polls.
//!
//! The pool is safe across `os.fork()`: rayon's global pool is built once per process, and
//! `fork` copies only the calling thread, so in a child forked after a sweep (an `os.fork()`, a
//! `multiprocessing` fork pool) the global pool's threads do not exist and work handed to it
//! would wait forever. The global pool is used only by the process that first used it (its pid
//! is kept); any other process, a forked child, builds a pool of its own for each call.

use super::MAX_THREADS;
use crate::bounded;
use crate::errors::{self, Exc};
use pyo3::prelude::*;
use pyo3::types::PyBool;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How often the calling thread checks for Ctrl-C (and reports progress at most every
/// [`PROGRESS_EVERY`]) while the worker threads run.
const POLL: Duration = Duration::from_millis(10);

/// The shortest interval between two progress reports.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// The thread count: `None` uses every core; `1..=MAX_THREADS` (never more than the runs).
pub(super) fn thread_count(
    py: Python<'_>,
    threads: Option<&Bound<'_, PyAny>>,
    runs: usize,
) -> PyResult<Option<usize>> {
    let Some(t) = threads.filter(|t| !t.is_none()) else {
        return Ok(None);
    };
    let value = || Some(t.clone().unbind());
    let shown = t.repr().map(|r| r.to_string()).unwrap_or_default();
    if t.is_instance_of::<PyBool>() {
        return Err(errors::raise(
            py,
            Exc::FieldType,
            format!("threads = {shown}: must be an integer or None, not a bool"),
            Some("threads"),
            value(),
        ));
    }
    let index = py
        .import("operator")?
        .call_method1("index", (t,))
        .map_err(|e| {
            if bounded::passes_through(py, &e) {
                return e;
            }
            errors::raise(
                py,
                Exc::FieldType,
                format!("threads = {shown}: must be an integer or None"),
                Some("threads"),
                value(),
            )
        })?;
    if index.le(0)? {
        return Err(errors::raise(
            py,
            Exc::NotPositive,
            format!("threads = {shown}: must be positive (or None for all cores)"),
            Some("threads"),
            value(),
        ));
    }
    // An integer beyond u64 is out of range like any other above the limit.
    let n: u64 = index.extract().unwrap_or(u64::MAX);
    if n > MAX_THREADS as u64 {
        return Err(errors::raise(
            py,
            Exc::OutOfRange,
            format!("threads = {shown}: at most {MAX_THREADS} (or None for all cores)"),
            Some("threads"),
            value(),
        ));
    }
    Ok(Some((n as usize).min(runs.max(1))))
}

/// The pid of the process whose rayon global pool sweeps use (0: none has used it yet).
static GLOBAL_POOL_OWNER: AtomicU32 = AtomicU32::new(0);

/// True if this process may run work on rayon's global pool: it is the process that first
/// did (or no process has yet), not a child forked after it.
fn global_pool_usable() -> bool {
    let pid = std::process::id();
    match GLOBAL_POOL_OWNER.compare_exchange(0, pid, Ordering::AcqRel, Ordering::Acquire) {
        Ok(_) => true,
        Err(owner) => owner == pid,
    }
}

/// A thread pool of `threads` threads, or `None` for rayon's global pool (all cores) when
/// `threads` is `None` and this process may use it; in a forked child, a pool of its own with
/// one thread per core (at most `runs`).
pub(super) fn pool(threads: Option<usize>, runs: usize) -> PyResult<Option<rayon::ThreadPool>> {
    let n = match threads {
        Some(n) => n,
        None if global_pool_usable() => return Ok(None),
        None => std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(runs.max(1)),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map(Some)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
}

/// Runs `work` on `pool` while the calling thread, GIL released, polls for Ctrl-C (and calls
/// `progress(done, total)` about every 0.1 s, with the GIL). On Ctrl-C or an error from the
/// callback, `cancel` is set (the work stops within a few hundred control periods) and the
/// error is returned once the work has stopped.
pub(super) fn drive<R: Send>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    cancel: &AtomicBool,
    progress: Option<(&Bound<'_, PyAny>, &AtomicUsize, usize)>,
    work: impl FnOnce() -> R + Send,
) -> PyResult<R> {
    let finished = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let caller = std::thread::current();
        let finished_flag = &finished;
        let handle = scope.spawn(move || {
            let out = match pool {
                Some(p) => p.install(work),
                None => work(),
            };
            finished_flag.store(true, Ordering::Release);
            // Wake the caller now rather than at its next poll.
            caller.unpark();
            out
        });
        let mut last_report = Instant::now();
        let mut reported = usize::MAX;
        let mut outcome = Ok(());
        while !finished.load(Ordering::Acquire) {
            // A wake-up that comes before the park is kept, so none is lost.
            py.detach(|| std::thread::park_timeout(POLL));
            if let Err(e) = py.check_signals() {
                outcome = Err(e);
                break;
            }
            if let Some((cb, done, total)) = progress {
                let d = done.load(Ordering::Relaxed);
                if d != reported && last_report.elapsed() >= PROGRESS_EVERY {
                    reported = d;
                    last_report = Instant::now();
                    if let Err(e) = cb.call1((d, total)) {
                        outcome = Err(e);
                        break;
                    }
                }
            }
        }
        if outcome.is_err() {
            cancel.store(true, Ordering::Relaxed);
        }
        let out = py.detach(|| handle.join());
        outcome?;
        out.map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("a sweep worker panicked"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // One test: the owner is process-wide state.
    #[test]
    fn the_first_process_keeps_the_global_pool_and_a_forked_child_builds_its_own() {
        assert!(global_pool_usable());
        assert!(global_pool_usable(), "the same process, again");
        assert_eq!(
            GLOBAL_POOL_OWNER.load(Ordering::Relaxed),
            std::process::id()
        );
        assert!(pool(None, 10).unwrap().is_none());
        assert_eq!(pool(Some(3), 10).unwrap().unwrap().current_num_threads(), 3);
        // As a forked child sees it: the owner is another pid.
        let me = std::process::id();
        GLOBAL_POOL_OWNER.store(me.wrapping_add(1), Ordering::Relaxed);
        let own = pool(None, 1).unwrap();
        GLOBAL_POOL_OWNER.store(me, Ordering::Relaxed);
        assert_eq!(own.expect("a pool of its own").current_num_threads(), 1);
    }
}
