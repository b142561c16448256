//! Python values to field values and back, checked against the field's [`Kind`]: the only
//! place that runs Python code (`__float__`, `__index__`, iterators) on a value.

use crate::errors::{self, Exc};
use crate::fields::{Field, Kind, Value};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyString, PyTuple};

/// Python value of a field value.
pub fn to_py(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::F(x) => PyFloat::new(py, *x).into_any().unbind(),
        Value::None => py.None(),
        Value::U(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::B(x) => PyBool::new(py, *x).to_owned().into_any().unbind(),
        Value::S(x) => PyString::new(py, x).into_any().unbind(),
        Value::Tf(n, d) => {
            let n = PyTuple::new(py, n)?;
            let d = PyTuple::new(py, d)?;
            PyTuple::new(py, [n, d])?.into_any().unbind()
        }
    })
}

fn type_error(py: Python<'_>, field: &Field, obj: &Bound<'_, PyAny>) -> PyErr {
    let r = errors::shown(obj);
    errors::raise(
        py,
        Exc::FieldType,
        format!(
            "{} must be {}, got {r}",
            field.name,
            field.kind.annotation()
        ),
        Some(field.name),
        Some(obj.clone().unbind()),
    )
}

/// Coefficients read from an iterable: at most [`MAX_COEFFICIENTS`] of them are drawn, so an
/// endless iterator is refused instead of filling memory.
fn coefficients(obj: &Bound<'_, PyAny>) -> Option<Vec<f64>> {
    if obj.is_instance_of::<PyString>() {
        return None;
    }
    let mut out = Vec::new();
    for item in obj.try_iter().ok()? {
        let item = item.ok()?;
        if out.len() == MAX_COEFFICIENTS || is_bool(&item) {
            return None;
        }
        out.push(number(&item)?);
    }
    Some(out)
}

/// More coefficients than any law can hold (order 8, the bound of `tustin`), so a longer
/// iterable is surely wrong.
const MAX_COEFFICIENTS: usize = 9;

/// `bool` or `numpy.bool_` (which is not a `bool` subclass).
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>()
        || obj
            .get_type()
            .name()
            .is_ok_and(|n| n.to_str().is_ok_and(|n| n == "bool_" || n == "bool"))
}

/// A real number (`float`, `int`, `numpy.float64`, anything with `__float__` or
/// `__index__`), refusing `bool` and `str`.
fn number(obj: &Bound<'_, PyAny>) -> Option<f64> {
    if is_bool(obj) || obj.is_instance_of::<PyString>() {
        None
    } else {
        obj.extract::<f64>().ok()
    }
}

/// An exception to show as "the value of `field` is of the wrong type", or `None` when the
/// conversion failed on something the caller must see as it is (Ctrl-C, `MemoryError`).
fn passes_through(py: Python<'_>, err: &PyErr) -> bool {
    !err.is_instance_of::<pyo3::exceptions::PyException>(py)
        || err.is_instance_of::<pyo3::exceptions::PyMemoryError>(py)
}

/// An integer field with `operator.index` semantics: `int` and its subclasses, or an object
/// whose `__index__` returns an `int` (numpy integers); `bool` is refused, as it is for floats.
fn integer(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let py = obj.py();
    if is_bool(obj) {
        return Err(type_error(py, field, obj));
    }
    // `operator.index` calls `__index__` once and insists on an `int` result, so an
    // `__index__` returning itself (or another non-int) is a TypeError, never a recursion.
    let index = if obj.is_instance_of::<PyInt>() {
        obj.clone()
    } else {
        py.import("operator")
            .and_then(|m| m.getattr("index"))
            .and_then(|index| index.call1((obj,)))
            .map_err(|e| {
                if passes_through(py, &e) {
                    e
                } else {
                    let err = type_error(py, field, obj);
                    err.set_cause(py, Some(e));
                    err
                }
            })?
    };
    index.extract::<u64>().map_err(|_| {
        let r = errors::shown(&index);
        errors::raise(
            py,
            Exc::OutOfRange,
            format!("{} = {r}: must be an integer in [0, 2**64)", field.name),
            Some(field.name),
            Some(index.clone().unbind()),
        )
    })
}

/// The field value of a Python object, checked against the field's kind. Only this runs
/// Python code (`__float__`, `__index__`, iterators), so callers convert before they borrow.
pub fn from_py(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let py = obj.py();
    let bad = || type_error(py, field, obj);
    let float = |o: &Bound<'_, PyAny>| -> PyResult<f64> {
        number(o).ok_or_else(|| {
            if o.is_instance_of::<PyInt>() && !is_bool(o) {
                let r = errors::shown(o);
                errors::raise(
                    py,
                    Exc::OutOfRange,
                    format!("{} = {r}: too large for a float", field.name),
                    Some(field.name),
                    Some(o.clone().unbind()),
                )
            } else {
                bad()
            }
        })
    };
    Ok(match field.kind {
        Kind::Float => Value::F(float(obj)?),
        Kind::OptFloat if obj.is_none() => Value::None,
        Kind::OptFloat => Value::F(float(obj)?),
        Kind::Int { .. } | Kind::Wide => Value::U(integer(field, obj)?),
        Kind::Bool => {
            if is_bool(obj) {
                Value::B(obj.is_truthy()?)
            } else {
                return Err(bad());
            }
        }
        Kind::Name(_) => Value::S(
            obj.cast::<PyString>()
                .map_err(|_| bad())?
                .to_str()?
                .to_owned(),
        ),
        Kind::Tf => {
            if obj.is_instance_of::<PyString>() {
                return Err(bad());
            }
            // (num, den): draw at most three items, so an endless iterator is refused.
            let mut parts: Vec<Bound<'_, PyAny>> = Vec::with_capacity(2);
            for item in obj.try_iter().map_err(|_| bad())? {
                parts.push(item.map_err(|_| bad())?);
                if parts.len() > 2 {
                    break;
                }
            }
            if parts.len() != 2 {
                return Err(bad());
            }
            let num = coefficients(&parts[0]).ok_or_else(bad)?;
            let den = coefficients(&parts[1]).ok_or_else(bad)?;
            Value::Tf(num, den)
        }
    })
}
