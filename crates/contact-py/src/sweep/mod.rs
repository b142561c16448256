//! `sweep`: the cartesian product of a grid of field values, run in parallel in Rust (rayon,
//! GIL released), with columnar results. Every run is independent and fully determined by its
//! configuration, so the results do not depend on the number of threads, on scheduling, or on
//! which rows a call runs (`rows=`, the unit of a chunked sweep on an executor).
//!
//! A sweep is four named steps: [`Grid::parse`] reads the axes from Python (sizes checked
//! before any value is read), [`runs::check_rows`] validates every row's configuration and
//! [`runs::run_rows`] runs them (both on worker threads, GIL released, cancellable), and
//! [`columns::collect`] builds the numpy columns. Rows are built on demand from their index,
//! so a grid of millions of runs never holds millions of configurations.
//!
//! The submodules: [`grid`] (axes and rows), [`pool`] (threads, Ctrl-C and progress),
//! [`runs`] (validating and running rows), [`columns`] (numpy columns and traces),
//! [`result`] (`SweepResult`) and [`tables`] (its Arrow, polars and Parquet forms).

mod columns;
mod design;
mod grid;
mod part;
mod pool;
mod result;
mod runs;
mod tables;

pub use grid::Grid;
pub use result::PySweepResult;

use crate::scenario::PyScenario;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The most runs one `sweep` call accepts: a call holds about 600 bytes a run at its peak
/// (the runs' metrics, then the columns, about 250 bytes a run), 6 GB at the limit. A larger
/// study is cut into several calls (`rows=`), each written out (`to_parquet`) before the next.
pub const MAX_RUNS: usize = 10_000_000;

/// The most threads a sweep may ask for; the pool never has more threads than runs.
pub const MAX_THREADS: usize = 1024;

/// Runs `scenario` over the cartesian product of `grid` (field name -> sequence of values).
#[pyfunction]
#[pyo3(signature = (scenario, grid, *, traces=false, threads=None, progress=None, rows=None))]
pub fn sweep(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    grid: &Bound<'_, PyDict>,
    traces: bool,
    threads: Option<Bound<'_, PyAny>>,
    progress: Option<Bound<'_, PyAny>>,
    rows: Option<Bound<'_, PyAny>>,
) -> PyResult<PySweepResult> {
    // A copy, not a borrow: the grid's values and `progress` run Python code.
    let base = PyScenario::config_of(scenario)?;
    let grid = Grid::parse(py, &base, grid)?;
    let rows = grid::row_range(py, rows.as_ref(), grid.runs)?;
    let threads = pool::thread_count(py, threads.as_ref(), rows.len())?;
    let progress = progress.filter(|p| !p.is_none());
    let pool = pool::pool(threads, rows.len())?;
    runs::check_rows(py, &grid, rows.clone(), pool.as_ref(), traces)?;
    let outcomes = runs::run_rows(
        py,
        &grid,
        rows.clone(),
        traces,
        pool.as_ref(),
        progress.as_ref(),
    )?;
    let columns = columns::collect(py, &grid, rows.clone(), &outcomes)?.unbind();
    let traces = if traces {
        Some(columns::trace_list(py, &grid, rows.clone(), outcomes)?.unbind())
    } else {
        None
    };
    Ok(PySweepResult {
        columns,
        traces,
        grid: Arc::new(grid),
        rows,
    })
}

/// The number of runs of a sweep grid, after checking every row's configuration (raising the
/// error `sweep` would raise) on worker threads with the GIL released.
#[pyfunction]
#[pyo3(signature = (scenario, grid, *, threads=None))]
pub fn check_grid(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    grid: &Bound<'_, PyDict>,
    threads: Option<Bound<'_, PyAny>>,
) -> PyResult<usize> {
    // A copy, not a borrow: the grid's values and `progress` run Python code.
    let base = PyScenario::config_of(scenario)?;
    let grid = Grid::parse(py, &base, grid)?;
    let threads = pool::thread_count(py, threads.as_ref(), grid.runs)?;
    let pool = pool::pool(threads, grid.runs)?;
    runs::check_rows(py, &grid, 0..grid.runs, pool.as_ref(), false)?;
    Ok(grid.runs)
}
