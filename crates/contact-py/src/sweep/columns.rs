//! A sweep's results as numpy columns (the swept fields, then every metric) and, with
//! `traces=True`, one `Run` per row.

use super::grid::Grid;
use super::runs::Outcome;
use crate::fields::{Field, Kind, Value};
use crate::metrics::{metrics_dict, Metric, METRICS, VERDICTS};
use crate::result::PyRun;
use crate::scenario::{to_py, PyScenario};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList};
use std::ops::Range;

/// A numpy column of field values.
pub(super) fn field_column<'py>(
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
        Kind::Int { .. } | Kind::Wide => values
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

/// The swept fields' columns of rows `rows`, in grid order.
pub(super) fn axis_columns<'py>(
    py: Python<'py>,
    grid: &Grid,
    rows: Range<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let columns = PyDict::new(py);
    for (k, a) in grid.axes.iter().enumerate() {
        let vals = rows.clone().map(|i| a.values.get(grid.index(i, k)));
        columns.set_item(a.field.name, field_column(py, a.field, vals)?)?;
    }
    Ok(columns)
}

/// The columns of rows `rows`: the swept fields in grid order, then every metric.
pub(super) fn collect<'py>(
    py: Python<'py>,
    grid: &'py Grid,
    rows: Range<usize>,
    outcomes: &[Outcome],
) -> PyResult<Bound<'py, PyDict>> {
    let columns = axis_columns(py, grid, rows)?;
    // Column by column straight from the runs' results (no second copy of every row).
    let np = py.import("numpy")?;
    for (j, name) in METRICS.iter().enumerate() {
        // By name, not from a run: an empty sweep has none, and its columns keep their dtypes.
        match *name {
            // Counts. A sweep simulates every row, so the plant's own count is always known.
            "bounces" | "truth_bounces" | "samples" => {
                let v: Vec<u64> = outcomes
                    .iter()
                    .map(|o| match o.metric(j) {
                        Metric::U(x) | Metric::N(Some(x)) => x,
                        _ => 0,
                    })
                    .collect();
                columns.set_item(name, v.into_pyarray(py))?;
            }
            "verdict" => {
                let codes = outcomes
                    .iter()
                    .map(|o| match o.metric(j) {
                        Metric::V(v) => crate::metrics::verdict_code(v),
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
                let v: Vec<f64> = outcomes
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
    Ok(columns)
}

/// One `Run` per row, for `traces=True`.
pub(super) fn trace_list<'py>(
    py: Python<'py>,
    grid: &Grid,
    rows: Range<usize>,
    outcomes: Vec<Outcome>,
) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for (i, o) in rows.zip(outcomes) {
        if let Outcome::Traced(b) = o {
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
