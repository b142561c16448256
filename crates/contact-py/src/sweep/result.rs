//! `contact_rs.SweepResult`: the columns (and traces) of a sweep's rows, with the grid they
//! came from, so results pickle, join (`concat`) and convert (see [`super::tables`]).

use super::grid::{row_range, Grid};
use super::part;
use super::tables;
use crate::bounded;
use crate::errors::{self, Exc};
use crate::scenario::PyScenario;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyRange, PyTuple};
use std::ops::Range;
use std::sync::Arc;

/// The results of a sweep: one row per run, in the order of the cartesian product of the grid
/// (last axis fastest). Pickles; `SweepResult.concat` joins the results of consecutive row
/// ranges of one grid (the chunks of a sweep on an executor).
#[pyclass(module = "contact_rs._contact_rs", name = "SweepResult", frozen)]
pub struct PySweepResult {
    /// `{name: numpy array}`: the swept fields, then every metric (`verdict` as strings,
    /// `verdict_code` as uint8; undefined figures are NaN).
    #[pyo3(get)]
    pub(super) columns: Py<PyDict>,
    /// One `Run` per row when `traces=True`, else None.
    #[pyo3(get)]
    pub(super) traces: Option<Py<PyList>>,
    pub(super) grid: Arc<Grid>,
    pub(super) rows: Range<usize>,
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

    /// The digest of the base scenario and the grid (what a chunk's worker ran; see
    /// `contact_rs._executor`).
    fn _digest(&self) -> String {
        self.grid.digest()
    }

    /// The swept fields' columns of grid rows `start..stop` (whatever rows these results
    /// hold), as the sweep of those rows gives them.
    fn _axis_columns<'py>(
        &self,
        py: Python<'py>,
        start: usize,
        stop: usize,
    ) -> PyResult<Bound<'py, PyDict>> {
        let rows = row_range(
            py,
            Some(&(start, stop).into_pyobject(py)?.into_any()),
            self.grid.runs,
        )?;
        super::columns::axis_columns(py, &self.grid, rows)
    }

    /// The scenario of grid row `i` (whatever rows these results hold).
    fn _row_scenario(&self, i: usize) -> PyResult<PyScenario> {
        if i >= self.grid.runs {
            return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                "row {i} out of range for {} runs",
                self.grid.runs
            )));
        }
        let config = self.grid.row(i).ok_or_else(|| {
            pyo3::exceptions::PyValueError::new_err(format!("row {i} is invalid"))
        })?;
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
        tables::to_arrow(slf)
    }

    /// The columns as a polars DataFrame (needs polars and pyarrow).
    fn to_polars<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        tables::to_polars(slf)
    }

    /// Writes the columns to a Parquet file (needs pyarrow), as `to_arrow` gives them.
    fn to_parquet(slf: &Bound<'_, Self>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        tables::to_parquet(slf, path)
    }

    /// The results of consecutive row ranges of one sweep, joined in order.
    #[staticmethod]
    fn concat(py: Python<'_>, parts: &Bound<'_, PyAny>) -> PyResult<Self> {
        let len = bounded::stated_len(parts, "parts", "parts")?.ok_or_else(|| {
            errors::raise(
                py,
                Exc::FieldType,
                "concat needs a sequence of SweepResult".into(),
                Some("parts"),
                None,
            )
        })?;
        let parts = bounded::items(parts, len, "parts", "parts")?
            .into_iter()
            .map(|p| p.cast_into::<PySweepResult>().map_err(PyErr::from))
            .collect::<PyResult<Vec<_>>>()?;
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
    /// of a chunked sweep sends back), checked against what those rows of the grid give (see
    /// [`part::check`]): a `ConfigError` naming `columns` or `traces` if they are not.
    fn _part(
        &self,
        py: Python<'_>,
        rows: &Bound<'_, PyAny>,
        columns: Bound<'_, PyDict>,
        traces: Option<Bound<'_, PyList>>,
    ) -> PyResult<Self> {
        let rows = row_range(py, Some(rows), self.grid.runs)?;
        if traces.is_some() != self.traces.is_some() {
            let why = if traces.is_some() {
                "traces that were not asked for"
            } else {
                "no traces"
            };
            return Err(errors::raise(
                py,
                Exc::Config,
                why.into(),
                Some("traces"),
                None,
            ));
        }
        part::check(py, &self.grid, rows.clone(), &columns, traces.as_ref())?;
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
            return Err(errors::raise(
                py,
                Exc::OutOfRange,
                format!(
                    "rows {}..{} out of range for {} runs",
                    rows.start, rows.end, grid.runs
                ),
                Some("rows"),
                None,
            ));
        }
        // A state is checked as a chunk's result is: it must be what its grid's rows give.
        part::check(py, &grid, rows.clone(), &columns, traces.as_ref())?;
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
