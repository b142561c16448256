//! A sweep's results as an Arrow table, a polars frame and a Parquet file (pyarrow and polars
//! are imported only when asked for).
//!
//! Columns keep their numpy values bit for bit (undefined figures stay NaN, not null). A
//! transfer-function axis (`g_f`, ...) becomes a struct of `num` and `den` float lists. The
//! schema metadata holds `contact_rs.axes` (JSON list of the swept fields, in grid order),
//! `contact_rs.rows` (`[start, stop]`) and `contact_rs.scenario` (`SweepResult.base`, the
//! scenario the grid's values are applied to, as JSON: tuples as lists, non-finite floats as
//! the strings `inf`, `-inf`, `nan` that `float()` reads back).

use super::result::PySweepResult;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyList, PyTuple};

/// pyarrow, or a `ModuleNotFoundError` saying how to install it.
fn pyarrow(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("pyarrow").map_err(|_| {
        pyo3::exceptions::PyModuleNotFoundError::new_err(
            "to_arrow / to_parquet need pyarrow: pip install 'contact_rs[arrow]'",
        )
    })
}

/// JSON for a field value: tuples as lists, non-finite floats as their Python repr.
fn json_value<'py>(v: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = v.py();
    if let Ok(t) = v.cast::<PyTuple>() {
        let items = t
            .iter()
            .map(|x| json_value(&x))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(PyList::new(py, items)?.into_any());
    }
    if let Ok(x) = v.cast::<PyFloat>() {
        if !x.value().is_finite() {
            return Ok(x.repr()?.into_any());
        }
    }
    Ok(v.clone())
}

/// The columns of `result` as a `pyarrow.Table`.
pub(super) fn to_arrow<'py>(result: &Bound<'py, PySweepResult>) -> PyResult<Bound<'py, PyAny>> {
    let py = result.py();
    let pa = pyarrow(py)?;
    let np = py.import("numpy")?;
    let json = py.import("json")?;
    let this = result.get();
    let floats = pa.call_method1("list_", (pa.call_method0("float64")?,))?;
    let tf = pa.call_method1("struct", (vec![("num", floats.clone()), ("den", floats)],))?;
    let arrays = PyDict::new(py);
    for (name, col) in this.columns.bind(py).iter() {
        let kind: String = col.getattr("dtype")?.getattr("kind")?.extract()?;
        let array = match kind.as_str() {
            // Transfer functions: (num, den) tuples.
            "O" => {
                let rows = PyList::empty(py);
                for row in col.try_iter()? {
                    let (n, d): (Bound<'_, PyAny>, Bound<'_, PyAny>) = row?.extract()?;
                    let item = PyDict::new(py);
                    item.set_item(
                        "num",
                        PyList::new(py, n.try_iter()?.collect::<PyResult<Vec<_>>>()?)?,
                    )?;
                    item.set_item(
                        "den",
                        PyList::new(py, d.try_iter()?.collect::<PyResult<Vec<_>>>()?)?,
                    )?;
                    rows.append(item)?;
                }
                let kw = PyDict::new(py);
                kw.set_item("type", &tf)?;
                pa.call_method("array", (rows,), Some(&kw))?
            }
            "U" => {
                let kw = PyDict::new(py);
                kw.set_item("type", pa.call_method0("string")?)?;
                pa.call_method("array", (col.call_method0("tolist")?,), Some(&kw))?
            }
            _ => pa.call_method1("array", (np.call_method1("ascontiguousarray", (col,))?,))?,
        };
        arrays.set_item(name, array)?;
    }
    let base = PyDict::new(py);
    let scenario = result.getattr("base")?.call_method0("to_dict")?;
    for (k, v) in scenario.cast::<PyDict>()?.iter() {
        base.set_item(k, json_value(&v)?)?;
    }
    let dumps = |o: Bound<'py, PyAny>| json.call_method1("dumps", (o,));
    let meta = PyDict::new(py);
    meta.set_item("contact_rs.axes", dumps(axes_list(py, this)?)?)?;
    meta.set_item(
        "contact_rs.rows",
        dumps(PyList::new(py, [this.rows.start, this.rows.end])?.into_any())?,
    )?;
    meta.set_item("contact_rs.scenario", dumps(base.into_any())?)?;
    let kw = PyDict::new(py);
    kw.set_item("metadata", meta)?;
    pa.call_method("table", (arrays,), Some(&kw))
}

/// The swept field names as a Python list.
fn axes_list<'py>(py: Python<'py>, r: &PySweepResult) -> PyResult<Bound<'py, PyAny>> {
    let names: Vec<&str> = r.grid.axes.iter().map(|a| a.field.name).collect();
    Ok(PyList::new(py, names)?.into_any())
}

/// The columns of `result` as a `polars.DataFrame` (through Arrow, no copy of the numeric
/// columns).
pub(super) fn to_polars<'py>(result: &Bound<'py, PySweepResult>) -> PyResult<Bound<'py, PyAny>> {
    let polars = result.py().import("polars").map_err(|_| {
        pyo3::exceptions::PyModuleNotFoundError::new_err(
            "to_polars needs polars: pip install 'contact_rs[polars]'",
        )
    })?;
    polars.call_method1("from_arrow", (to_arrow(result)?,))
}

/// Writes `to_arrow(result)` to the Parquet file `path`.
pub(super) fn to_parquet(
    result: &Bound<'_, PySweepResult>,
    path: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let py = result.py();
    pyarrow(py)?;
    let pq = py.import("pyarrow.parquet")?;
    let path = py.import("os")?.call_method1("fspath", (path,))?;
    pq.call_method1("write_table", (to_arrow(result)?, path))?;
    Ok(())
}
