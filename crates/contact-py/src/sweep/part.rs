//! What a part of a sweep's results must hold, given its grid: checked before a chunk from an
//! executor is joined (`SweepResult._part`) and when a pickled `SweepResult` is rebuilt
//! (`_from_state`), so a part that is not the result of its rows (other rows, lengths, dtypes
//! or column names, verdict codes out of range, another scenario's runs) is refused instead of
//! joined silently.
//!
//! Every run is determined by its row's configuration, so the swept fields' columns and the
//! traces' scenarios are known from the grid alone; the metric columns are checked for their
//! names, lengths and dtypes and, for the verdict, their codes and names.

use super::columns::{axis_columns, collect};
use super::grid::Grid;
use crate::errors::{self, Exc};
use crate::metrics::VERDICTS;
use crate::result::PyRun;
use crate::scenario::PyScenario;
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList};
use std::ops::Range;

/// Why `columns` and `traces` are not the results of `rows` of `grid`, as a `ConfigError`
/// naming `columns` or `traces`.
pub(super) fn check(
    py: Python<'_>,
    grid: &Grid,
    rows: Range<usize>,
    columns: &Bound<'_, PyDict>,
    traces: Option<&Bound<'_, PyList>>,
) -> PyResult<()> {
    let refuse = |what: &str, why: String| errors::raise(py, Exc::Config, why, Some(what), None);
    match why_columns(py, grid, rows.clone(), columns)? {
        Some(why) => Err(refuse("columns", why)),
        None => match why_traces(py, grid, rows, columns, traces)? {
            Some(why) => Err(refuse("traces", why)),
            None => Ok(()),
        },
    }
}

fn why_columns(
    py: Python<'_>,
    grid: &Grid,
    rows: Range<usize>,
    columns: &Bound<'_, PyDict>,
) -> PyResult<Option<String>> {
    let np = py.import("numpy")?;
    // An empty part of the same grid: every column name and dtype.
    let empty = collect(py, grid, 0..0, &[])?;
    let names = |d: &Bound<'_, PyDict>| -> Vec<String> {
        d.keys()
            .iter()
            .map(|k| k.str().map(|s| s.to_string()).unwrap_or_default())
            .collect()
    };
    if !columns.is_exact_instance_of::<PyDict>() || names(columns) != names(&empty) {
        return Ok(Some(format!(
            "columns {:?} instead of {:?}",
            names(columns),
            names(&empty)
        )));
    }
    let n = rows.len();
    let expected = axis_columns(py, grid, rows)?;
    let ndarray = np.getattr("ndarray")?;
    for (name, want) in empty.iter() {
        let col = columns.get_item(&name)?.expect("the names are equal");
        let shape: Option<Vec<usize>> = col.getattr("shape").ok().and_then(|s| s.extract().ok());
        if !col.get_type().is(&ndarray) || shape.as_deref() != Some(&[n][..]) {
            return Ok(Some(format!(
                "column {name} is a {} of shape {shape:?}, not {n} rows",
                col.get_type().name()?
            )));
        }
        let reference = expected.get_item(&name)?.unwrap_or(want);
        let (dtype, ref_dtype) = (col.getattr("dtype")?, reference.getattr("dtype")?);
        let kind: String = ref_dtype.getattr("kind")?.extract()?;
        // String columns are as wide as their longest value: only their kind is fixed.
        let same = if kind == "U" {
            dtype.getattr("kind")?.extract::<String>()? == kind
        } else {
            dtype.eq(&ref_dtype)?
        };
        if !same {
            return Ok(Some(format!(
                "column {name} has dtype {dtype}, not {ref_dtype}"
            )));
        }
        if expected.contains(&name)? {
            let equal = match kind.as_str() {
                "f" => np.getattr("array_equal")?.call(
                    (&col, &reference),
                    Some(&[("equal_nan", true)].into_py_dict(py)?),
                )?,
                "O" => pyo3::types::PyBool::new(
                    py,
                    col.call_method0("tolist")?
                        .eq(reference.call_method0("tolist")?)?,
                )
                .to_owned()
                .into_any(),
                _ => np.call_method1("array_equal", (&col, &reference))?,
            };
            if !equal.is_truthy()? {
                return Ok(Some(format!(
                    "column {name} does not hold these rows' grid values"
                )));
            }
        }
    }
    let codes = columns
        .get_item("verdict_code")?
        .expect("a column of every sweep");
    if n > 0 {
        let top: usize = codes.call_method0("max")?.extract()?;
        if top >= VERDICTS.len() {
            return Ok(Some(format!(
                "verdict code {top} (there are {})",
                VERDICTS.len()
            )));
        }
    }
    let names = np
        .call_method1("asarray", (VERDICTS.to_vec(),))?
        .call_method1("take", (&codes,))?;
    let verdicts = columns
        .get_item("verdict")?
        .expect("a column of every sweep");
    if !np
        .call_method1("array_equal", (&verdicts, names))?
        .is_truthy()?
    {
        return Ok(Some("verdict names that disagree with their codes".into()));
    }
    Ok(None)
}

fn why_traces(
    py: Python<'_>,
    grid: &Grid,
    rows: Range<usize>,
    columns: &Bound<'_, PyDict>,
    traces: Option<&Bound<'_, PyList>>,
) -> PyResult<Option<String>> {
    let Some(traces) = traces else {
        return Ok(None);
    };
    if !traces.is_exact_instance_of::<PyList>() || traces.len() != rows.len() {
        return Ok(Some(format!(
            "{} traces for {} rows",
            traces.len(),
            rows.len()
        )));
    }
    let verdicts = columns.get_item("verdict")?.expect("checked");
    for (j, (i, run)) in rows.zip(traces.iter()).enumerate() {
        let not_its = || Some(format!("the trace of row {i} is not the run of that row"));
        let Ok(run) = run.cast_exact::<PyRun>() else {
            return Ok(not_its());
        };
        let want = grid.row(i).map(|config| PyScenario { config });
        let same = match (run.get().scenario(), want) {
            (Some(s), Some(w)) => *s.bind(py).borrow() == w,
            _ => false,
        };
        if !same {
            return Ok(not_its());
        }
        let verdict = run.get().metrics().bind(py).get_item("verdict")?;
        let agrees = match verdict {
            Some(v) => v.eq(verdicts.get_item(j)?)?,
            None => false,
        };
        if !agrees {
            return Ok(Some(format!(
                "the trace of row {i} disagrees with its verdict"
            )));
        }
    }
    Ok(None)
}
