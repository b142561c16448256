//! Validating and running the rows of a grid on worker threads (GIL released, cancellable).

use super::design;
use super::grid::Grid;
use super::pool::drive;
use crate::budget;
use crate::fields::FIELDS;
use crate::metrics::{metrics, Metric, N_METRICS};
use crate::scenario::validate;
use crate::trace::Trace;
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, Simulation};
use pyo3::prelude::*;
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, AtomicUsize, Ordering};

/// A run in progress checks for cancellation every this many control periods (well under a
/// millisecond of CPU).
const CANCEL_EVERY_TICKS: u32 = 256;
/// Validates every row of `rows` on worker threads; the first invalid row's error (the lowest
/// index, whatever the scheduling) is raised with the GIL. With `traced`, the traces of all
/// rows must also fit the memory bound of one call ([`budget::check_traces`]).
///
/// Rows that differ only in design-free fields (seed, duration, noise: see [`design`]) share
/// one validation of their design: the grid's designs are validated once each, the values of
/// its design-free axes once each, and a row is valid when both are.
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
    let designs = Designs::new(grid);
    drive(py, pool, &cancel, None, || {
        rows.into_par_iter().for_each(|i| {
            if cancel.load(Ordering::Relaxed) || i > first_bad.load(Ordering::Relaxed) {
                return;
            }
            if !designs.valid(grid, i) {
                first_bad.fetch_min(i, Ordering::Relaxed);
            } else if traced {
                let sim = grid.row(i).expect("a valid row").sim();
                let k = (budget::trace_bytes(&sim) / 1024.0).ceil() as u64;
                kib.fetch_add(k.min(1 << 50), Ordering::Relaxed);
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

/// The validity of a grid's designs, each found once (see [`check_rows`]).
struct Designs {
    /// The axes that change a design, with their strides in the row index and in `known`.
    design_axes: Vec<(usize, usize, usize)>,
    /// The design-free axes, with their strides and each value's validity.
    free_axes: Vec<(usize, usize, Vec<bool>)>,
    /// The base's design-free fields that no axis sets are valid.
    base_free_ok: bool,
    /// Per design (mixed-radix index over `design_axes`): 0 unknown, 1 valid, 2 invalid.
    known: Vec<AtomicU8>,
}

impl Designs {
    fn new(grid: &Grid) -> Self {
        let stride =
            |k: usize| -> usize { grid.axes[k + 1..].iter().map(|a| a.values.len()).product() };
        let mut design_axes = Vec::new();
        let mut free_axes = Vec::new();
        let mut designs = 1usize;
        for (k, a) in grid.axes.iter().enumerate() {
            let len = a.values.len();
            if design::is_free(a.field.name) {
                let ok = (0..len)
                    .map(|j| design::free_value_ok(a.field.name, &a.values.get(j)))
                    .collect();
                free_axes.push((stride(k), len, ok));
            } else {
                design_axes.push((stride(k), len, designs));
                designs *= len;
            }
        }
        let swept = |name: &str| grid.axes.iter().any(|a| a.field.name == name);
        let base_free_ok = FIELDS
            .iter()
            .filter(|f| design::is_free(f.name) && !swept(f.name))
            .all(|f| design::free_value_ok(f.name, &(f.get)(&grid.base)));
        // Without a design-free axis every row is its own design: no table is needed.
        let known = if free_axes.is_empty() { 0 } else { designs };
        Self {
            design_axes,
            free_axes,
            base_free_ok,
            known: (0..known).map(|_| 0.into()).collect(),
        }
    }

    /// Whether row `i` of `grid` is valid (as [`Grid::sim`] finds it).
    fn valid(&self, grid: &Grid, i: usize) -> bool {
        if self.known.is_empty() {
            return grid.sim(i).is_some();
        }
        if !self.base_free_ok {
            return false;
        }
        for (stride, len, ok) in &self.free_axes {
            if !ok[(i / stride) % len] {
                return false;
            }
        }
        let d: usize = self
            .design_axes
            .iter()
            .map(|(stride, len, place)| (i / stride) % len * place)
            .sum();
        match self.known[d].load(Ordering::Relaxed) {
            1 => true,
            2 => false,
            _ => {
                // Two threads may both find it first; they find the same.
                let ok = grid
                    .row(i)
                    .is_some_and(|c| validate(&design::design_key(&c)).is_ok());
                self.known[d].store(if ok { 1 } else { 2 }, Ordering::Relaxed);
                ok
            }
        }
    }
}

/// What the run of one grid point keeps: its figures of merit, or its trace and report.
pub(super) enum Outcome {
    Metrics(Box<[Metric; N_METRICS]>),
    Traced(Box<(Trace, Report<f64>)>),
}

impl Outcome {
    /// Metric `j` (in [`METRICS`] order).
    pub(super) fn metric(&self, j: usize) -> Metric {
        match self {
            Outcome::Metrics(m) => m[j],
            Outcome::Traced(b) => metrics(&b.1)[j],
        }
    }
}

/// One run, checking `cancel` every [`CANCEL_EVERY_TICKS`] periods; `None` if cancelled.
pub(super) fn run_point(
    sim: &SimConfig<f64>,
    traced: bool,
    cancel: &AtomicBool,
) -> Option<Outcome> {
    let mut s = Simulation::new(sim).expect("validated configuration");
    let mut trace = traced.then(|| Trace::with_capacity(s.ticks() as usize));
    loop {
        for _ in 0..CANCEL_EVERY_TICKS {
            let Some(r) = s.step() else {
                let report = s.report();
                return Some(match trace {
                    Some(t) => Outcome::Traced(Box::new((t, report))),
                    None => Outcome::Metrics(Box::new(metrics(&report))),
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
) -> PyResult<Vec<Outcome>> {
    let total = rows.len();
    let cancel = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let outcomes: Vec<Option<Outcome>> = drive(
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
                    let out = run_point(&sim, traced, &cancel)?;
                    done.fetch_add(1, Ordering::Relaxed);
                    Some(out)
                })
                .collect()
        },
    )?;
    if let Some(cb) = progress {
        cb.call1((total, total))?;
    }
    outcomes
        .into_iter()
        .map(|o| o.ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("run cancelled")))
        .collect()
}
