//! `sweep`: the cartesian product of a grid of field values, run in parallel in Rust (rayon,
//! GIL released), with columnar results. Every run is independent and fully determined by its
//! configuration, so the results do not depend on the number of threads, on scheduling, or on
//! which rows a call runs (`rows=`, the unit of a chunked sweep on an executor).
//!
//! A sweep is four named steps: [`Grid::parse`] reads the axes from Python (sizes checked
//! before any value is read), [`check_rows`] validates every row's configuration and
//! [`run_rows`] runs them (both on worker threads, GIL released, cancellable), and
//! [`collect`] builds the numpy columns. Rows are built on demand from their index, so a grid
//! of millions of runs never holds millions of configurations.

use crate::budget;
use crate::errors::{self, Exc};
use crate::fields::{Config, Field, Kind, Value, FIELDS};
use crate::run::{metrics, metrics_dict, Metric, PyRun, Trace, METRICS, VERDICTS};
use crate::scenario::{config_error, field_named, from_py, set_value, to_py, validate, PyScenario};
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, Simulation};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyBool, PyDict, PyList, PyRange, PyString, PyTuple};
use rayon::prelude::*;
use std::ops::Range;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The most runs one `sweep` call accepts: a call holds about 600 bytes a run at its peak
/// (the runs' metrics, then the columns, about 250 bytes a run), 6 GB at the limit. A larger
/// study is cut into several calls (`rows=`), each written out (`to_parquet`) before the next.
pub const MAX_RUNS: usize = 10_000_000;

/// The most threads a sweep may ask for; the pool never has more threads than runs.
pub const MAX_THREADS: usize = 1024;

/// How often the calling thread checks for Ctrl-C (and reports progress at most every
/// [`PROGRESS_EVERY`]) while the worker threads run.
const POLL: Duration = Duration::from_millis(10);

/// The shortest interval between two progress reports.
const PROGRESS_EVERY: Duration = Duration::from_millis(100);

/// A run in progress checks for cancellation every this many control periods (well under a
/// millisecond of CPU).
const CANCEL_EVERY_TICKS: u32 = 256;

/// One swept field and its values.
struct Axis {
    field: &'static Field,
    values: Values,
}

/// The values of an axis: converted from Python, or an integer range kept as its bounds (so
/// `range(10**7)` of seeds takes no memory).
#[derive(PartialEq)]
enum Values {
    List(Vec<Value>),
    Range { start: u64, step: i64, len: usize },
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::List(v) => v.len(),
            Values::Range { len, .. } => *len,
        }
    }

    fn get(&self, j: usize) -> Value {
        match self {
            Values::List(v) => v[j].clone(),
            Values::Range { start, step, .. } => {
                Value::U((i128::from(*start) + i128::from(*step) * j as i128) as u64)
            }
        }
    }

    fn same(&self, other: &Self) -> bool {
        self == other
            || (self.len() == other.len() && (0..self.len()).all(|j| self.get(j) == other.get(j)))
    }
}

/// A sweep grid: the base configuration and the swept axes; any row is built from its index.
pub struct Grid {
    base: Config,
    axes: Vec<Axis>,
    /// Axis indices in field-table order (`environment` before `k_e`, whatever the grid's order).
    order: Vec<usize>,
    runs: usize,
}

impl Grid {
    /// Reads the axes of `grid` (field name -> sized sequence of values). The run count is
    /// checked against [`MAX_RUNS`] from the axes' lengths before any value is converted.
    fn parse(py: Python<'_>, base: &Config, grid: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut sized = Vec::with_capacity(grid.len());
        for (k, vs) in grid.iter() {
            let name: String = k.extract().map_err(|_| {
                errors::raise(
                    py,
                    Exc::FieldType,
                    format!("grid keys must be field names (str), got {}", type_name(&k)),
                    None,
                    Some(k.clone().unbind()),
                )
            })?;
            let field = field_named(py, &name)?;
            let len = axis_len(py, field, &vs)?;
            sized.push((field, vs, len));
        }
        let runs = sized.iter().try_fold(1usize, |n, (_, _, len)| {
            n.checked_mul(*len).filter(|&n| n <= MAX_RUNS)
        });
        let Some(runs) = runs else {
            let shape: Vec<String> = sized
                .iter()
                .map(|(f, _, len)| format!("{}: {len}", f.name))
                .collect();
            return Err(errors::raise(
                py,
                Exc::OutOfRange,
                format!(
                    "grid = {{{}}}: more than {MAX_RUNS} runs in one sweep; split the grid into \
                     several sweeps",
                    shape.join(", ")
                ),
                Some("grid"),
                None,
            ));
        };
        let mut axes = Vec::with_capacity(sized.len());
        for (field, vs, len) in sized {
            axes.push(Axis {
                field,
                values: axis_values(py, field, &vs, len)?,
            });
        }
        let mut order: Vec<usize> = (0..axes.len()).collect();
        order.sort_by_key(|&k| FIELDS.iter().position(|f| f.name == axes[k].field.name));
        Ok(Self {
            base: *base,
            axes,
            order,
            runs,
        })
    }

    /// The value index of axis `k` for row `i` (the last axis varies fastest, as in
    /// `itertools.product`).
    fn index(&self, i: usize, k: usize) -> usize {
        let stride: usize = self.axes[k + 1..].iter().map(|a| a.values.len()).product();
        (i / stride) % self.axes[k].values.len()
    }

    /// The value index of every axis for row `i`.
    fn indices(&self, i: usize) -> Vec<usize> {
        (0..self.axes.len()).map(|k| self.index(i, k)).collect()
    }

    /// The configuration of row `i`, or `None` if a value is refused (see [`Grid::row_py`]
    /// for the error). Needs no Python.
    fn row(&self, i: usize) -> Option<Config> {
        let idx = self.indices(i);
        let mut c = self.base;
        for &k in &self.order {
            let a = &self.axes[k];
            (a.field.set)(&mut c, a.values.get(idx[k])).ok()?;
        }
        Some(c)
    }

    /// Row `i` validated, ready to run, or `None` if it is not valid.
    fn sim(&self, i: usize) -> Option<SimConfig<f64>> {
        self.row(i).and_then(|c| validate(&c).ok())
    }

    /// The error of an invalid row `i`, as `Scenario` would raise it, with the row's values.
    fn row_error(&self, py: Python<'_>, i: usize) -> PyErr {
        let idx = self.indices(i);
        let mut c = self.base;
        for &k in &self.order {
            let a = &self.axes[k];
            if let Err(e) = set_value(py, &mut c, a.field, a.values.get(idx[k])) {
                return self.with_row(py, e, i);
            }
        }
        match validate(&c) {
            Err(e) => self.with_row(py, config_error(py, &c, &e), i),
            Ok(_) => pyo3::exceptions::PyRuntimeError::new_err(format!(
                "sweep row {i} was refused once and accepted on a second look"
            )),
        }
    }

    /// Adds the row and its grid values to an error's message.
    fn with_row(&self, py: Python<'_>, err: PyErr, i: usize) -> PyErr {
        let values: Vec<String> = self
            .axes
            .iter()
            .zip(self.indices(i))
            .map(|(a, j)| {
                let r = to_py(py, &a.values.get(j))
                    .ok()
                    .and_then(|o| o.bind(py).repr().ok().map(|r| r.to_string()))
                    .unwrap_or_default();
                format!("{}={r}", a.field.name)
            })
            .collect();
        let value = err.value(py);
        if let Ok(msg) = value.str() {
            let new = format!("{msg} (sweep row {i}: {})", values.join(", "));
            let _ = value.setattr("args", (new,));
        }
        err
    }

    /// The grid as a dict of lists and ranges (what `pickle` sends).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for a in &self.axes {
            match &a.values {
                Values::Range { start, step, len } => {
                    let stop = i128::from(*start) + i128::from(*step) * *len as i128;
                    let range = py
                        .import("builtins")?
                        .getattr("range")?
                        .call1((*start, stop, *step))?;
                    d.set_item(a.field.name, range)?;
                }
                Values::List(vs) => {
                    let vs = vs
                        .iter()
                        .map(|v| to_py(py, v))
                        .collect::<PyResult<Vec<_>>>()?;
                    d.set_item(a.field.name, PyList::new(py, vs)?)?;
                }
            }
        }
        Ok(d)
    }

    fn same(&self, other: &Self) -> bool {
        self.base == other.base
            && self.axes.len() == other.axes.len()
            && self
                .axes
                .iter()
                .zip(&other.axes)
                .all(|(a, b)| a.field.name == b.field.name && a.values.same(&b.values))
    }
}

fn type_name(o: &Bound<'_, PyAny>) -> String {
    o.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default()
}

/// The length of an axis: a sized sequence (list, tuple, range, numpy array); strings and
/// iterators without a length (generators, `itertools.count()`) are refused.
fn axis_len(py: Python<'_>, field: &'static Field, vs: &Bound<'_, PyAny>) -> PyResult<usize> {
    let refuse = |why: String| {
        errors::raise(
            py,
            Exc::FieldType,
            format!(
                "grid[{:?}] must be a sized sequence of values {why}",
                field.name
            ),
            Some(field.name),
            Some(vs.clone().unbind()),
        )
    };
    if vs.is_instance_of::<PyString>() {
        return Err(refuse(
            "(a list, tuple, range or numpy array), got a string".into(),
        ));
    }
    vs.len().map_err(|_| {
        refuse(format!(
            "(a list, tuple, range or numpy array), got a {} object, which has no length; pass \
             list(...) of a finite iterator",
            type_name(vs)
        ))
    })
}

/// Converts an axis' values; a `range` of integers is kept as its bounds (its end values are
/// converted, so their errors are those of any other value).
fn axis_values(
    py: Python<'_>,
    field: &'static Field,
    vs: &Bound<'_, PyAny>,
    len: usize,
) -> PyResult<Values> {
    if let (Kind::Int, Ok(r)) = (&field.kind, vs.cast::<PyRange>()) {
        if len > 0 {
            let first = from_py(field, &r.get_item(0)?)?;
            let last = from_py(field, &r.get_item(len - 1)?)?;
            if let (Ok(step), Value::U(start), Value::U(_)) =
                (r.getattr("step")?.extract::<i64>(), first, last)
            {
                return Ok(Values::Range { start, step, len });
            }
        }
    }
    let mut values = Vec::with_capacity(len);
    for (j, v) in vs.try_iter()?.enumerate() {
        if j % 65_536 == 65_535 {
            py.check_signals()?;
        }
        values.push(from_py(field, &v?)?);
    }
    if values.len() != len {
        return Err(errors::raise(
            py,
            Exc::FieldType,
            format!(
                "grid[{:?}] gave {} values but its length is {len}",
                field.name,
                values.len()
            ),
            Some(field.name),
            Some(vs.clone().unbind()),
        ));
    }
    Ok(Values::List(values))
}

/// The thread count: `None` uses every core; `1..=MAX_THREADS` (never more than the runs).
fn thread_count(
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
        .map_err(|_| {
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

/// A thread pool of `threads` threads, or `None` for rayon's global pool.
fn pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    threads
        .map(|n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))
        })
        .transpose()
}

/// Runs `work` on `pool` while the calling thread, GIL released, polls for Ctrl-C (and calls
/// `progress(done, total)` about every 0.1 s, with the GIL). On Ctrl-C or an error from the
/// callback, `cancel` is set (the work stops within a few hundred control periods) and the
/// error is returned once the work has stopped.
fn drive<R: Send>(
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

/// Validates every row of `rows` on worker threads; the first invalid row's error (the lowest
/// index, whatever the scheduling) is raised with the GIL. With `traced`, the traces of all
/// rows must also fit the memory bound of one call ([`budget::check_traces`]).
fn check_rows(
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
enum Out {
    Metrics(Box<[Metric; 19]>),
    Traced(Box<(Trace, Report<f64>)>),
}

impl Out {
    /// Metric `j` (in [`METRICS`] order).
    fn metric(&self, j: usize) -> Metric {
        match self {
            Out::Metrics(m) => m[j],
            Out::Traced(b) => metrics(&b.1)[j],
        }
    }
}

/// One run, checking `cancel` every [`CANCEL_EVERY_TICKS`] periods; `None` if cancelled.
fn run_one(sim: &SimConfig<f64>, traced: bool, cancel: &AtomicBool) -> Option<Out> {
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
fn run_rows(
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

/// A numpy column of field values.
fn field_column<'py>(
    py: Python<'py>,
    field: &Field,
    values: impl ExactSizeIterator<Item = Value>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    Ok(match field.kind {
        Kind::Float | Kind::OptFloat => values
            .map(|v| if let Value::F(x) = v { x } else { f64::NAN })
            .collect::<Vec<f64>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Int => values
            .map(|v| if let Value::U(x) = v { x } else { 0 })
            .collect::<Vec<u64>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Bool => values
            .map(|v| matches!(v, Value::B(true)))
            .collect::<Vec<bool>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Name(_) => {
            let names: Vec<String> = values
                .map(|v| {
                    if let Value::S(s) = v {
                        s
                    } else {
                        String::new()
                    }
                })
                .collect();
            np.call_method1("asarray", (names,))?
        }
        Kind::Tf => {
            let objs = values
                .map(|v| to_py(py, &v))
                .collect::<PyResult<Vec<_>>>()?;
            let kwargs = [("dtype", "object")].into_py_dict(py)?;
            let arr = np.call_method("empty", (objs.len(),), Some(&kwargs))?;
            for (i, o) in objs.into_iter().enumerate() {
                arr.set_item(i, o)?;
            }
            arr
        }
    })
}

/// The columns of rows `rows`: the swept fields in grid order, then every metric.
fn collect<'py>(
    py: Python<'py>,
    grid: &'py Grid,
    rows: Range<usize>,
    outs: &[Out],
) -> PyResult<Bound<'py, PyDict>> {
    let columns = PyDict::new(py);
    for (k, a) in grid.axes.iter().enumerate() {
        let vals = rows.clone().map(|i| a.values.get(grid.index(i, k)));
        columns.set_item(a.field.name, field_column(py, a.field, vals)?)?;
    }
    // Column by column straight from the runs' results (no second copy of every row).
    let np = py.import("numpy")?;
    for (j, name) in METRICS.iter().enumerate() {
        match outs.first().map(|o| o.metric(j)) {
            Some(Metric::U(_)) => {
                let v: Vec<u64> = outs
                    .iter()
                    .map(|o| if let Metric::U(x) = o.metric(j) { x } else { 0 })
                    .collect();
                columns.set_item(name, v.into_pyarray(py))?;
            }
            Some(Metric::V(_)) => {
                let codes = outs
                    .iter()
                    .map(|o| match o.metric(j) {
                        Metric::V(v) => crate::run::verdict_code(v),
                        _ => 0,
                    })
                    .collect::<Vec<u8>>()
                    .into_pyarray(py);
                // The names by numpy indexing: no Python string per row.
                let names = np.call_method1("asarray", (VERDICTS.to_vec(),))?;
                columns.set_item(name, names.call_method1("take", (&codes,))?)?;
                columns.set_item("verdict_code", codes)?;
            }
            _ => {
                let v: Vec<f64> = outs
                    .iter()
                    .map(|o| match o.metric(j) {
                        Metric::F(x) => x.unwrap_or(f64::NAN),
                        _ => f64::NAN,
                    })
                    .collect();
                columns.set_item(name, v.into_pyarray(py))?;
            }
        }
    }
    if outs.is_empty() {
        // Keep every metric column present (empty, with its dtype) for an empty sweep.
        for name in METRICS {
            if !columns.contains(name)? {
                let empty = match name {
                    "bounces" | "samples" => Vec::<u64>::new().into_pyarray(py).into_any(),
                    "verdict" => np
                        .call_method1("asarray", (VERDICTS.to_vec(),))?
                        .call_method1("take", (Vec::<u8>::new().into_pyarray(py),))?,
                    _ => Vec::<f64>::new().into_pyarray(py).into_any(),
                };
                columns.set_item(name, empty)?;
            }
        }
        columns.set_item("verdict_code", Vec::<u8>::new().into_pyarray(py))?;
    }
    Ok(columns)
}

/// One `Run` per row, for `traces=True`.
fn trace_list<'py>(
    py: Python<'py>,
    grid: &Grid,
    rows: Range<usize>,
    outs: Vec<Out>,
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for (i, o) in rows.zip(outs) {
        if let Out::Traced(b) = o {
            let (trace, report) = *b;
            let m = metrics_dict(py, &report)?;
            let config = grid.row(i).expect("rows are checked before they run");
            list.append(Py::new(
                py,
                PyRun::new(py, trace, m, Some(PyScenario { config }))?,
            )?)?;
        }
    }
    Ok(list)
}

/// The results of a sweep: one row per run, in the order of the cartesian product of the grid
/// (last axis fastest). Pickles; `SweepResult.concat` joins the results of consecutive row
/// ranges of one grid (the chunks of a sweep on an executor).
#[pyclass(module = "contact_rs._contact_rs", name = "SweepResult", frozen)]
pub struct PySweepResult {
    /// `{name: numpy array}`: the swept fields, then every metric (`verdict` as strings,
    /// `verdict_code` as uint8; undefined figures are NaN).
    #[pyo3(get)]
    columns: Py<PyDict>,
    /// One `Run` per row when `traces=True`, else None.
    #[pyo3(get)]
    traces: Option<Py<PyList>>,
    grid: Arc<Grid>,
    rows: Range<usize>,
}

#[pymethods]
impl PySweepResult {
    fn __len__(&self) -> usize {
        self.rows.len()
    }

    /// The swept field names, in grid order.
    #[getter]
    fn axes(&self) -> Vec<&'static str> {
        self.grid.axes.iter().map(|a| a.field.name).collect()
    }

    /// The scenario the grid's values are applied to (row `i` is `base` with the values of row
    /// `i`, applied in the field table's order).
    #[getter]
    fn base(&self) -> PyScenario {
        PyScenario {
            config: self.grid.base,
        }
    }

    /// The rows of the grid these results hold, `range(start, stop)` (the whole grid unless
    /// the sweep ran with `rows=`).
    #[getter]
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyRange>> {
        PyRange::new(py, self.rows.start as isize, self.rows.end as isize)
    }

    /// The scenario of row `i` (counted from the first row these results hold).
    fn scenario(&self, i: isize) -> PyResult<PyScenario> {
        let n = self.rows.len() as isize;
        let j = if i < 0 { i + n } else { i };
        if j < 0 || j >= n {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "row {i} out of range for {n} runs"
            )));
        }
        let config = self
            .grid
            .row(self.rows.start + j as usize)
            .expect("rows are checked before they run");
        Ok(PyScenario { config })
    }

    /// The columns as a pandas DataFrame (needs pandas).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyModuleNotFoundError::new_err(
                "to_pandas needs pandas: pip install 'contact_rs[pandas]'",
            )
        })?;
        pd.call_method1("DataFrame", (self.columns.bind(py),))
    }

    /// The columns as a pyarrow Table (needs pyarrow): transfer-function axes become structs
    /// of `num` and `den` lists, and the schema metadata holds the axes and the base scenario.
    fn to_arrow<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        tables(slf.py())?.call_method1("to_arrow", (slf,))
    }

    /// The columns as a polars DataFrame (needs polars and pyarrow).
    fn to_polars<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        tables(slf.py())?.call_method1("to_polars", (slf,))
    }

    /// Writes the columns to a Parquet file (needs pyarrow), as `to_arrow` gives them.
    fn to_parquet(slf: &Bound<'_, Self>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        tables(slf.py())?.call_method1("to_parquet", (slf, path))?;
        Ok(())
    }

    /// The results of consecutive row ranges of one sweep, joined in order.
    #[staticmethod]
    fn concat(py: Python<'_>, parts: Vec<Bound<'_, PySweepResult>>) -> PyResult<Self> {
        let Some(first) = parts.first().map(|p| p.get()) else {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "concat needs at least one SweepResult",
            ));
        };
        let mut end = first.rows.start;
        for p in &parts {
            let p = p.get();
            if !(Arc::ptr_eq(&p.grid, &first.grid) || p.grid.same(&first.grid)) {
                return Err(pyo3::exceptions::PyValueError::new_err(
                    "concat joins results of one sweep: these come from different grids or scenarios",
                ));
            }
            if p.rows.start != end {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "concat joins consecutive rows: rows {}..{} follow row {end}",
                    p.rows.start, p.rows.end
                )));
            }
            if p.traces.is_some() != first.traces.is_some() {
                return Err(pyo3::exceptions::PyValueError::new_err(
                    "concat: some parts have traces and some do not",
                ));
            }
            end = p.rows.end;
        }
        let np = py.import("numpy")?;
        let columns = PyDict::new(py);
        for (name, _) in first.columns.bind(py).iter() {
            let cols = parts
                .iter()
                .map(|p| {
                    p.get().columns.bind(py).get_item(&name)?.ok_or_else(|| {
                        pyo3::exceptions::PyValueError::new_err(format!(
                            "concat: a part has no column {name}"
                        ))
                    })
                })
                .collect::<PyResult<Vec<_>>>()?;
            columns.set_item(&name, np.call_method1("concatenate", (cols,))?)?;
        }
        let traces = match first.traces {
            Some(_) => {
                let list = PyList::empty(py);
                for p in &parts {
                    if let Some(t) = &p.get().traces {
                        for r in t.bind(py).iter() {
                            list.append(r)?;
                        }
                    }
                }
                Some(list.unbind())
            }
            None => None,
        };
        Ok(Self {
            columns: columns.unbind(),
            traces,
            grid: first.grid.clone(),
            rows: first.rows.start..end,
        })
    }

    /// Results for `rows` of this result's grid from their columns and traces (what a worker
    /// of a chunked sweep sends back), checked against this result's column names.
    fn _part(
        &self,
        py: Python<'_>,
        rows: &Bound<'_, PyAny>,
        columns: Bound<'_, PyDict>,
        traces: Option<Bound<'_, PyList>>,
    ) -> PyResult<Self> {
        let rows = row_range(py, Some(rows), self.grid.runs)?;
        let own = self.columns.bind(py);
        if own.len() != columns.len() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "a part has {} columns, the sweep {}",
                columns.len(),
                own.len()
            )));
        }
        for (name, _) in own.iter() {
            let col = columns.get_item(&name)?.ok_or_else(|| {
                pyo3::exceptions::PyValueError::new_err(format!("a part has no column {name}"))
            })?;
            if col.len()? != rows.len() {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "column {name} of rows {}..{} has {} values",
                    rows.start,
                    rows.end,
                    col.len()?
                )));
            }
        }
        if let Some(t) = &traces {
            if t.len() != rows.len() {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "{} traces for rows {}..{}",
                    t.len(),
                    rows.start,
                    rows.end
                )));
            }
        }
        Ok(Self {
            columns: columns.unbind(),
            traces: traces.map(Bound::unbind),
            grid: self.grid.clone(),
            rows,
        })
    }

    /// Rebuilds a pickled result (see `__reduce__`).
    #[staticmethod]
    fn _from_state(
        py: Python<'_>,
        scenario: &Bound<'_, PyScenario>,
        grid: &Bound<'_, PyDict>,
        rows: (usize, usize),
        columns: Bound<'_, PyDict>,
        traces: Option<Bound<'_, PyList>>,
    ) -> PyResult<Self> {
        // A copy, not a borrow: the grid's values and `progress` run Python code.
        let base = PyScenario::config_of(scenario)?;
        let grid = Grid::parse(py, &base, grid)?;
        let rows = rows.0..rows.1;
        if rows.end > grid.runs || rows.start > rows.end {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "rows {}..{} out of range for {} runs",
                rows.start, rows.end, grid.runs
            )));
        }
        Ok(Self {
            columns: columns.unbind(),
            traces: traces.map(Bound::unbind),
            grid: Arc::new(grid),
            rows,
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let ctor = py.get_type::<PySweepResult>().getattr("_from_state")?;
        let base = Py::new(
            py,
            PyScenario {
                config: this.grid.base,
            },
        )?;
        let args = (
            base,
            this.grid.to_dict(py)?,
            (this.rows.start, this.rows.end),
            this.columns.clone_ref(py),
            this.traces.as_ref().map(|t| t.clone_ref(py)),
        );
        PyTuple::new(py, [ctor.into_any(), args.into_pyobject(py)?.into_any()])
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "SweepResult(runs={}, axes={:?}, columns={}, traces={})",
            self.rows.len(),
            self.axes(),
            self.columns.bind(py).len(),
            self.traces.is_some()
        )
    }
}

fn tables(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("contact_rs._tables")
}

/// The rows a call runs: all of them, or `rows` (a `range` with step 1, or a `(start, stop)`
/// pair) within the grid.
fn row_range(
    py: Python<'_>,
    rows: Option<&Bound<'_, PyAny>>,
    runs: usize,
) -> PyResult<Range<usize>> {
    let Some(r) = rows.filter(|r| !r.is_none()) else {
        return Ok(0..runs);
    };
    let bad = |msg: String| {
        errors::raise(
            py,
            Exc::OutOfRange,
            msg,
            Some("rows"),
            Some(r.clone().unbind()),
        )
    };
    let (start, stop): (i128, i128) = if let Ok(range) = r.cast::<PyRange>() {
        let step: i128 = range.getattr("step")?.extract()?;
        if step != 1 {
            return Err(bad(format!("rows = {r}: the step must be 1")));
        }
        (
            range.getattr("start")?.extract()?,
            range.getattr("stop")?.extract()?,
        )
    } else {
        r.extract().map_err(|_| {
            errors::raise(
                py,
                Exc::FieldType,
                format!(
                    "rows must be a range or a (start, stop) pair, got {}",
                    type_name(r)
                ),
                Some("rows"),
                Some(r.clone().unbind()),
            )
        })?
    };
    if start < 0 || stop < start || stop > runs as i128 {
        return Err(bad(format!(
            "rows = {}..{}: must lie within the grid's {runs} runs, start <= stop",
            start, stop
        )));
    }
    Ok(start as usize..stop as usize)
}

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
    let rows = row_range(py, rows.as_ref(), grid.runs)?;
    let threads = thread_count(py, threads.as_ref(), rows.len())?;
    let progress = progress.filter(|p| !p.is_none());
    let pool = pool(threads)?;
    check_rows(py, &grid, rows.clone(), pool.as_ref(), traces)?;
    let outs = run_rows(
        py,
        &grid,
        rows.clone(),
        traces,
        pool.as_ref(),
        progress.as_ref(),
    )?;
    let columns = collect(py, &grid, rows.clone(), &outs)?.unbind();
    let traces = if traces {
        Some(trace_list(py, &grid, rows.clone(), outs)?.unbind())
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
    let threads = thread_count(py, threads.as_ref(), grid.runs)?;
    let pool = pool(threads)?;
    check_rows(py, &grid, 0..grid.runs, pool.as_ref(), false)?;
    Ok(grid.runs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{field, preset};
    use contact_core::controller::Feedback;
    use contact_core::scenario::Surface;

    fn grid(axes: Vec<(&str, Values)>) -> Grid {
        let axes: Vec<Axis> = axes
            .into_iter()
            .map(|(name, values)| Axis {
                field: field(name).expect("a field"),
                values,
            })
            .collect();
        let mut order: Vec<usize> = (0..axes.len()).collect();
        order.sort_by_key(|&k| FIELDS.iter().position(|f| f.name == axes[k].field.name));
        let runs = axes.iter().map(|a| a.values.len()).product();
        Grid {
            base: preset(Surface::Steel, Feedback::AccelVelocity, false),
            axes,
            order,
            runs,
        }
    }

    #[test]
    fn rows_follow_itertools_product_order() {
        let g = grid(vec![
            ("k_e", Values::List(vec![Value::F(1e5), Value::F(2e5)])),
            (
                "seed",
                Values::Range {
                    start: 10,
                    step: 5,
                    len: 3,
                },
            ),
        ]);
        assert_eq!(g.runs, 6);
        let rows: Vec<Vec<usize>> = (0..6).map(|i| g.indices(i)).collect();
        assert_eq!(
            rows,
            [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]].map(|r| r.to_vec())
        );
        let c = g.row(5).expect("a valid row");
        assert_eq!(c.kv.0, 2e5);
        assert_eq!(c.sim.plant.seed, 20);
    }

    #[test]
    fn an_explicit_field_is_applied_after_the_environment_whatever_the_axis_order() {
        let g = grid(vec![
            ("k_e", Values::List(vec![Value::F(3e5)])),
            ("environment", Values::List(vec![Value::S("sponge".into())])),
        ]);
        assert_eq!(g.row(0).expect("a valid row").kv.0, 3e5);
    }

    #[test]
    fn a_range_equals_its_list() {
        let range = Values::Range {
            start: 7,
            step: -2,
            len: 4,
        };
        let list = Values::List([7, 5, 3, 1].map(Value::U).to_vec());
        assert!(range.same(&list) && list.same(&range));
        assert!(!range.same(&Values::List([7, 5, 3].map(Value::U).to_vec())));
    }

    #[test]
    fn a_refused_value_makes_the_row_invalid_without_python() {
        let g = grid(vec![(
            "k_e",
            Values::List(vec![Value::F(1e5), Value::F(-1.0)]),
        )]);
        assert!(g.sim(0).is_some());
        assert!(g.sim(1).is_none());
    }
}
