//! `sweep`: the cartesian product of a grid of field values, run in parallel in Rust (rayon,
//! GIL released), with columnar results. Every run is independent and fully determined by its
//! configuration, so the results do not depend on the number of threads or on scheduling.

use crate::errors::{self, Exc};
use crate::fields::{Config, Field, Kind, Value, FIELDS};
use crate::run::{metrics, run_metrics, run_traced, Metric, PyRun, Trace, METRICS, VERDICTS};
use crate::scenario::{config_error, field_named, from_py, set_value, to_py, validate, PyScenario};
use contact_core::metrics::Report;
use contact_core::sim::SimConfig;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Swept axes in grid order, with the field and the values.
struct Axis {
    field: &'static Field,
    values: Vec<Value>,
}

/// The value index of every axis for row `i` (the last axis varies fastest, as in
/// `itertools.product`).
fn indices(axes: &[Axis], mut i: usize) -> Vec<usize> {
    let mut out = vec![0; axes.len()];
    for (k, a) in axes.iter().enumerate().rev() {
        out[k] = i % a.values.len();
        i /= a.values.len();
    }
    out
}

/// The configuration of row `i`: values applied in field-table order (`environment` before
/// `k_e`), whatever the grid's order.
fn row_config(py: Python<'_>, base: &Config, axes: &[Axis], i: usize) -> PyResult<Config> {
    let idx = indices(axes, i);
    let mut order: Vec<usize> = (0..axes.len()).collect();
    order.sort_by_key(|&k| FIELDS.iter().position(|f| f.name == axes[k].field.name));
    let mut c = *base;
    for k in order {
        set_value(py, &mut c, axes[k].field, axes[k].values[idx[k]].clone())?;
    }
    Ok(c)
}

// One value per run, moved once into its row: boxing the report would cost an allocation per run.
#[allow(clippy::large_enum_variant)]
enum Out {
    Metrics(Report<f64>),
    Traced(Box<(Trace, Report<f64>)>),
}

impl Out {
    fn report(&self) -> &Report<f64> {
        match self {
            Out::Metrics(r) => r,
            Out::Traced(b) => &b.1,
        }
    }
}

/// Runs every configuration on `threads` threads (all cores when `None`), polling for Ctrl-C and
/// reporting progress from the calling thread, which holds the GIL only while it does so.
fn run_all(
    py: Python<'_>,
    sims: &[SimConfig<f64>],
    traces: bool,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<Out>> {
    let pool = match threads {
        Some(0) => {
            return Err(errors::raise(
                py,
                Exc::NotPositive,
                "threads = 0: must be positive (or None for all cores)".into(),
                Some("threads"),
                Some(0u64.into_pyobject(py)?.into_any().unbind()),
            ))
        }
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?,
        ),
        None => None,
    };
    let n = sims.len();
    let cancel = AtomicBool::new(false);
    let finished = AtomicBool::new(false);
    let done = AtomicUsize::new(0);
    let work = || -> Vec<Option<Out>> {
        let job = || {
            sims.par_iter()
                .map(|sim| {
                    if cancel.load(Ordering::Relaxed) {
                        return None;
                    }
                    let out = if traces {
                        Out::Traced(Box::new(run_traced(sim)))
                    } else {
                        Out::Metrics(run_metrics(sim))
                    };
                    done.fetch_add(1, Ordering::Relaxed);
                    Some(out)
                })
                .collect()
        };
        let out = match &pool {
            Some(p) => p.install(job),
            None => job(),
        };
        finished.store(true, Ordering::Release);
        out
    };
    let results = std::thread::scope(|scope| -> PyResult<Vec<Option<Out>>> {
        let handle = scope.spawn(work);
        let mut last_report = Instant::now();
        let mut reported = usize::MAX;
        let mut outcome = Ok(());
        while !finished.load(Ordering::Acquire) {
            py.detach(|| {
                let until = Instant::now() + Duration::from_millis(50);
                while !finished.load(Ordering::Acquire) && Instant::now() < until {
                    std::thread::sleep(Duration::from_millis(2));
                }
            });
            if let Err(e) = py.check_signals() {
                outcome = Err(e);
                break;
            }
            if let Some(cb) = progress {
                let d = done.load(Ordering::Relaxed);
                if d != reported && last_report.elapsed() >= Duration::from_millis(100) {
                    reported = d;
                    last_report = Instant::now();
                    if let Err(e) = cb.call1((d, n)) {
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
    })?;
    if let Some(cb) = progress {
        cb.call1((n, n))?;
    }
    results
        .into_iter()
        .map(|o| o.ok_or_else(|| pyo3::exceptions::PyRuntimeError::new_err("run cancelled")))
        .collect()
}

fn column<'py>(py: Python<'py>, field: &Field, values: Vec<Value>) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    Ok(match field.kind {
        Kind::Float | Kind::OptFloat => values
            .iter()
            .map(|v| if let Value::F(x) = v { *x } else { f64::NAN })
            .collect::<Vec<f64>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Int => values
            .iter()
            .map(|v| if let Value::U(x) = v { *x } else { 0 })
            .collect::<Vec<u64>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Bool => values
            .iter()
            .map(|v| matches!(v, Value::B(true)))
            .collect::<Vec<bool>>()
            .into_pyarray(py)
            .into_any(),
        Kind::Name(_) => {
            let names: Vec<String> = values
                .into_iter()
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
                .iter()
                .map(|v| to_py(py, v))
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

/// The results of a sweep: one row per run, in the order of the cartesian product of the grid
/// (last axis fastest).
#[pyclass(module = "contact_rs._contact_rs", name = "SweepResult", frozen)]
pub struct PySweepResult {
    /// `{name: numpy array}`: the swept fields, then every metric (`verdict` as strings,
    /// `verdict_code` as uint8; undefined figures are NaN).
    #[pyo3(get)]
    columns: Py<PyDict>,
    /// The swept field names, in grid order.
    #[pyo3(get)]
    axes: Vec<&'static str>,
    /// One `Run` per row when `traces=True`, else None.
    #[pyo3(get)]
    traces: Option<Py<PyList>>,
    configs: Vec<Config>,
}

#[pymethods]
impl PySweepResult {
    fn __len__(&self) -> usize {
        self.configs.len()
    }

    /// The scenario of row `i`.
    fn scenario(&self, i: isize) -> PyResult<PyScenario> {
        let n = self.configs.len() as isize;
        let j = if i < 0 { i + n } else { i };
        if j < 0 || j >= n {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "row {i} out of range for {n} runs"
            )));
        }
        Ok(PyScenario {
            config: self.configs[j as usize],
        })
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

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "SweepResult(runs={}, axes={:?}, columns={}, traces={})",
            self.configs.len(),
            self.axes,
            self.columns.bind(py).len(),
            self.traces.is_some()
        )
    }
}

/// Runs `scenario` over the cartesian product of `grid` (field name -> sequence of values).
#[pyfunction]
#[pyo3(signature = (scenario, grid, *, traces=false, threads=None, progress=None))]
pub fn sweep(
    py: Python<'_>,
    scenario: &PyScenario,
    grid: &Bound<'_, PyDict>,
    traces: bool,
    threads: Option<usize>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<PySweepResult> {
    let mut axes = Vec::new();
    for (k, vs) in grid.iter() {
        let name: String = k.extract()?;
        let field = field_named(py, &name)?;
        if vs.is_instance_of::<pyo3::types::PyString>() {
            return Err(errors::raise(
                py,
                Exc::FieldType,
                format!("grid[{name:?}] must be a sequence of values, got a string"),
                Some(field.name),
                Some(vs.clone().unbind()),
            ));
        }
        let values = vs
            .try_iter()
            .map_err(|_| {
                errors::raise(
                    py,
                    Exc::FieldType,
                    format!("grid[{name:?}] must be a sequence of values"),
                    Some(field.name),
                    Some(vs.clone().unbind()),
                )
            })?
            .map(|v| from_py(field, &v?))
            .collect::<PyResult<Vec<Value>>>()?;
        axes.push(Axis { field, values });
    }
    let progress = progress.filter(|p| !p.is_none());
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    let mut configs = Vec::with_capacity(n);
    let mut sims = Vec::with_capacity(n);
    for i in 0..n {
        let c =
            row_config(py, &scenario.config, &axes, i).map_err(|e| with_row(py, e, &axes, i))?;
        let sim = validate(&c).map_err(|e| with_row(py, config_error(py, &c, &e), &axes, i))?;
        configs.push(c);
        sims.push(sim);
    }
    let outs = run_all(py, &sims, traces, threads, progress.as_ref())?;

    let columns = PyDict::new(py);
    for (k, a) in axes.iter().enumerate() {
        let vals = (0..n)
            .map(|i| a.values[indices(&axes, i)[k]].clone())
            .collect();
        columns.set_item(a.field.name, column(py, a.field, vals)?)?;
    }
    let table: Vec<[Metric; 19]> = outs.iter().map(|o| metrics(o.report())).collect();
    for (j, name) in METRICS.iter().enumerate() {
        match table.first().map(|m| m[j]) {
            Some(Metric::U(_)) => {
                let v: Vec<u64> = table
                    .iter()
                    .map(|m| if let Metric::U(x) = m[j] { x } else { 0 })
                    .collect();
                columns.set_item(name, v.into_pyarray(py))?;
            }
            Some(Metric::V(_)) => {
                let codes: Vec<u8> = table
                    .iter()
                    .map(|m| {
                        if let Metric::V(v) = m[j] {
                            crate::run::verdict_code(v)
                        } else {
                            0
                        }
                    })
                    .collect();
                let names: Vec<&str> = codes.iter().map(|&c| VERDICTS[c as usize]).collect();
                columns.set_item(name, py.import("numpy")?.call_method1("asarray", (names,))?)?;
                columns.set_item("verdict_code", codes.into_pyarray(py))?;
            }
            _ => {
                let v: Vec<f64> = table
                    .iter()
                    .map(|m| {
                        if let Metric::F(x) = m[j] {
                            x.unwrap_or(f64::NAN)
                        } else {
                            f64::NAN
                        }
                    })
                    .collect();
                columns.set_item(name, v.into_pyarray(py))?;
            }
        }
    }
    if n == 0 {
        // Keep every metric column present (empty) for a grid with an empty axis.
        for name in METRICS {
            if !columns.contains(name)? {
                columns.set_item(name, Vec::<f64>::new().into_pyarray(py))?;
            }
        }
        columns.set_item("verdict_code", Vec::<u8>::new().into_pyarray(py))?;
    }
    let traces = if traces {
        let list = PyList::empty(py);
        for (o, c) in outs.into_iter().zip(&configs) {
            if let Out::Traced(b) = o {
                let (trace, report) = *b;
                let m = crate::run::metrics_dict(py, &report)?;
                list.append(Py::new(
                    py,
                    PyRun::new(py, trace, m, Some(PyScenario { config: *c }))?,
                )?)?;
            }
        }
        Some(list.unbind())
    } else {
        None
    };
    Ok(PySweepResult {
        columns: columns.unbind(),
        axes: axes.iter().map(|a| a.field.name).collect(),
        traces,
        configs,
    })
}

/// Adds the row and its grid values to a configuration error's message.
fn with_row(py: Python<'_>, err: PyErr, axes: &[Axis], i: usize) -> PyErr {
    let idx = indices(axes, i);
    let values: Vec<String> = axes
        .iter()
        .zip(&idx)
        .map(|(a, &j)| {
            let r = to_py(py, &a.values[j])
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
