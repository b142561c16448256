//! Reading Python containers whose length may lie: a `__len__` that says 2 over an iterator
//! that never ends would fill memory (or hang) if read to its end, one that says 10**7 over
//! two items would be read as 10**7 values. At most the stated length plus one item is drawn,
//! and any other count is refused naming the argument; unordered containers (sets, mappings)
//! are refused where the order of the items matters.

use crate::errors::{self, Exc};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFrozenSet, PyList, PySet, PyTuple};

/// True for an exception a conversion must let through as it is rather than report as a bad
/// value: Ctrl-C (`KeyboardInterrupt`), `SystemExit`, `MemoryError` and anything else that is
/// not an `Exception`.
pub fn passes_through(py: Python<'_>, err: &PyErr) -> bool {
    !err.is_instance_of::<pyo3::exceptions::PyException>(py)
        || err.is_instance_of::<pyo3::exceptions::PyMemoryError>(py)
}

/// True for a set, a frozenset, a dict or any other `collections.abc.Set` or `Mapping`.
pub fn is_unordered(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.is_instance_of::<PySet>()
        || obj.is_instance_of::<PyFrozenSet>()
        || obj.is_instance_of::<PyDict>()
    {
        return Ok(true);
    }
    let abc = obj.py().import("collections.abc")?;
    Ok(obj.is_instance(&abc.getattr("Set")?)? || obj.is_instance(&abc.getattr("Mapping")?)?)
}

/// The length `obj` states, or `None` if it has none; a negative or oversized `__len__` is
/// refused naming `what` (a `FieldTypeError` with `field`), and an exception that must pass
/// through ([`passes_through`]) propagates as it is.
pub fn stated_len(obj: &Bound<'_, PyAny>, what: &str, field: &str) -> PyResult<Option<usize>> {
    let py = obj.py();
    match obj.len() {
        Ok(n) => Ok(Some(n)),
        Err(e) if passes_through(py, &e) => Err(e),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py) => Ok(None),
        Err(e) => Err(errors::raise(
            py,
            Exc::FieldType,
            format!("{what} has no valid length: {e}"),
            Some(field),
            Some(obj.clone().unbind()),
        )),
    }
}

/// The items of `obj`, which states its length `len`: drawn through its iterator, at most
/// `len + 1` of them, and refused naming `what` (`field`) unless there are exactly `len`.
/// Exact lists and tuples are read directly (their length cannot lie).
pub fn items<'py>(
    obj: &Bound<'py, PyAny>,
    len: usize,
    what: &str,
    field: &str,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let py = obj.py();
    if obj.is_exact_instance_of::<PyList>() {
        return Ok(obj.cast::<PyList>()?.iter().collect());
    }
    if obj.is_exact_instance_of::<PyTuple>() {
        return Ok(obj.cast::<PyTuple>()?.iter().collect());
    }
    // The stated length is not trusted for the allocation either.
    let mut out = Vec::with_capacity(len.min(1 << 16));
    for (j, item) in obj.try_iter()?.enumerate() {
        if j == len {
            return Err(mismatch(obj, len, "more than", what, field));
        }
        if j % 65_536 == 65_535 {
            py.check_signals()?;
        }
        out.push(item?);
    }
    if out.len() != len {
        let only = format!("only {} of", out.len());
        return Err(mismatch(obj, len, &only, what, field));
    }
    Ok(out)
}

fn mismatch(obj: &Bound<'_, PyAny>, len: usize, said: &str, what: &str, field: &str) -> PyErr {
    errors::raise(
        obj.py(),
        Exc::FieldType,
        format!("{what} says its length is {len} but it gave {said} {len} values"),
        Some(field),
        Some(obj.clone().unbind()),
    )
}

/// `obj` as a list of its items when its length could lie (anything but an exact list,
/// tuple or numpy array), so numpy's conversion reads no more than [`items`] allows; sets and
/// mappings are refused (their order is not an order of values).
pub fn ordered<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    if obj.is_exact_instance_of::<PyList>() || obj.is_exact_instance_of::<PyTuple>() {
        return Ok(obj.clone());
    }
    let ndarray = py.import("numpy")?.getattr("ndarray")?;
    if obj.get_type().is(&ndarray) {
        return Ok(obj.clone());
    }
    if is_unordered(obj)? {
        return Err(errors::raise(
            py,
            Exc::FieldType,
            format!(
                "{what} must be an ordered sequence of values, got a {}: its order is not the \
                 order of the values",
                obj.get_type().name()?
            ),
            Some(what),
            Some(obj.clone().unbind()),
        ));
    }
    match stated_len(obj, what, what)? {
        Some(n) => Ok(PyList::new(py, items(obj, n, what, what)?)?.into_any()),
        None => Ok(obj.clone()),
    }
}
