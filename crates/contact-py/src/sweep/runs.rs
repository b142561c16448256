//! Validating and running the rows of a grid on worker threads (GIL released, cancellable).

use super::grid::Grid;
use super::pool::drive;
use crate::budget;
use crate::metrics::{metrics, Metric};
use crate::trace::Trace;
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, Simulation};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

/// A run in progress checks for cancellation every this many control periods (well under a
/// millisecond of CPU).
const CANCEL_EVERY_TICKS: u32 = 256;
/// Validates every row of `rows` on worker threads; the first invalid row's error (the lowest
/// index, whatever the scheduling) is raised with the GIL. With `traced`, the traces of all
/// rows must also fit the memory bound of one call ([`budget::check_traces`]).
pub(super) fn check_rows(
    py: Python<'_>,
    grid: &Grid,
    rows: Range<usize>,
    pool: Option<&rayon::ThreadPool>,
    traced: bool,
) -> PyResult<()> {
    let cancel = AtomicBool::new(false);
    let first_bad = AtomicUsize::new(usize::MAX);
    // Trace bytes in KiB (rounded up), so a u64 sum cannot overflow.
    let kib = AtomicU64::new(0);
    let runs = rows.len();
    drive(py, pool, &cancel, None, || {
        rows.into_par_iter().for_each(|i| {
            if cancel.load(Ordering::Relaxed) || i > first_bad.load(Ordering::Relaxed) {
                return;
            }
            match grid.sim(i) {
                None => {
                    first_bad.fetch_min(i, Ordering::Relaxed);
                }
                Some(sim) if traced => {
                    let k = (budget::trace_bytes(&sim) / 1024.0).ceil() as u64;
                    kib.fetch_add(k.min(1 << 50), Ordering::Relaxed);
                }
                Some(_) => {}
            }
        })
    })?;
    match first_bad.into_inner() {
        usize::MAX if traced => {
            let bytes = kib.into_inner() as f64 * 1024.0;
            budget::check_traces(py, &grid.base, bytes, runs)
        }
        usize::MAX => Ok(()),
        i => Err(grid.row_error(py, i)),
    }
}

/// What one run keeps.
pub(super) enum Out {
    Metrics(Box<[Metric; 19]>),
    Traced(Box<(Trace, Report<f64>)>),
}

impl Out {
    /// Metric `j` (in [`METRICS`] order).
    pub(super) fn metric(&self, j: usize) -> Metric {
        match self {
            Out::Metrics(m) => m[j],
            Out::Traced(b) => metrics(&b.1)[j],
        }
    }
}

/// One run, checking `cancel` every [`CANCEL_EVERY_TICKS`] periods; `None` if cancelled.
pub(super) fn run_one(sim: &SimConfig<f64>, traced: bool, cancel: &AtomicBool) -> Option<Out> {
    let mut s = Simulation::new(sim).expect("validated configuration");
    let mut trace = traced.then(|| Trace::with_capacity(s.ticks() as usize));
    loop {
        for _ in 0..CANCEL_EVERY_TICKS {
            let Some(r) = s.step() else {
                let report = s.report();
                return Some(match trace {
                    Some(t) => Out::Traced(Box::new((t, report))),
                    None => Out::Metrics(Box::new(metrics(&report))),
                });
            };
            if let Some(t) = trace.as_mut() {
                t.push(&r);
            }
        }
        if cancel.load(Ordering::Relaxed) {
            return None;
        }
    }
}

/// Runs the rows of `rows` (already checked) in grid order; Ctrl-C or an error from
/// `progress` cancels the runs in progress and those not started.
pub(super) fn run_rows(
    py: Python<'_>,
    grid: &Grid,
    rows: Range<usize>,
    traced: bool,
    pool: Option<&rayon::ThreadPool>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Out>> {
    let total = rows.len();
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let outs: Vec<Option<Out>> = drive(
        py,
        pool,
        &cancel,
        progress.map(|p| (p, &done, total)),
        || {
            rows.into_par_iter()
                .map(|i| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let sim = grid.sim(i).expect("rows are checked before they run");
                    let out = run_one(&sim, traced, &cancel)?;
                    done.fetch_add(1, Ordering::Relaxed);
                    Some(out)
                })
                .collect()
        },
    )?;
    if let Some(cb) = progress {
        cb.call1((total, total))?;
    }
    outs.into_iter()
        .map(|o| o.ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("run cancelled")))
        .collect()
}
