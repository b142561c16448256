//! Python values to field values and back, checked against the field's [`Kind`]: the only
//! place that runs Python code (`__float__`, `__index__`, iterators) on a value.

use crate::bounded;
use crate::errors::{self, Exc};
use crate::fields::{Field, Kind, Value};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyComplex, PyFloat, PyInt, PyString, PyTuple};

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
/// endless iterator is refused instead of filling memory; a set or mapping is refused (its
/// order is not the order of the powers). `Ok(None)`: not coefficients; an exception that must
/// pass through ([`bounded::passes_through`]) propagates as it is.
fn coefficients(obj: &Bound<'_, PyAny>) -> PyResult<Option<Vec<f64>>> {
    let py = obj.py();
    if obj.is_instance_of::<PyString>() || bounded::is_unordered(obj)? {
        return Ok(None);
    }
    let through = |e: PyErr| {
        if bounded::passes_through(py, &e) {
            Err(e)
        } else {
            Ok(None)
        }
    };
    let iter = match obj.try_iter() {
        Ok(it) => it,
        Err(e) => return through(e),
    };
    let mut out = Vec::new();
    for item in iter {
        let item = match item {
            Ok(item) => item,
            Err(e) => return through(e),
        };
        if out.len() == MAX_COEFFICIENTS || is_bool(&item) {
            return Ok(None);
        }
        match number(&item)? {
            Some(x) => out.push(x),
            None => return Ok(None),
        }
    }
    Ok(Some(out))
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

/// A complex number of any kind: Python's `complex`, a numpy complex scalar (whose
/// `__float__` would give its real part) or a complex 0-d array.
fn is_complex(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.is_instance_of::<PyComplex>() {
        return Ok(true);
    }
    let py = obj.py();
    let numbers = py.import("numbers")?;
    if obj.is_instance(&numbers.getattr("Complex")?)?
        && !obj.is_instance(&numbers.getattr("Real")?)?
    {
        return Ok(true);
    }
    let np = py.import("numpy")?;
    if obj.is_instance(&np.getattr("ndarray")?)? || obj.is_instance(&np.getattr("generic")?)? {
        let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
        return Ok(kind == "c");
    }
    Ok(false)
}

/// A real number (`float`, `int`, `numpy.float64`, anything with `__float__` or
/// `__index__`), refusing `bool`, `str` and complex numbers (`Ok(None)`); an exception that
/// must pass through ([`bounded::passes_through`]) propagates as it is.
pub fn number(obj: &Bound<'_, PyAny>) -> PyResult<Option<f64>> {
    // Floats (numpy's too) and ints first: no module lookups per value of a long axis.
    let plain = obj.is_instance_of::<PyFloat>() || (obj.is_instance_of::<PyInt>() && !is_bool(obj));
    if !plain && (is_bool(obj) || obj.is_instance_of::<PyString>() || is_complex(obj)?) {
        return Ok(None);
    }
    match obj.extract::<f64>() {
        Ok(x) => Ok(Some(x)),
        Err(e) if bounded::passes_through(obj.py(), &e) => Err(e),
        Err(_) => Ok(None),
    }
}

/// An integer field with `operator.index` semantics: `int` and its subclasses, or an object
/// whose `__index__` returns an `int` (numpy integers); `bool` is refused, as it is for floats.
fn integer(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let py = obj.py();
    // A plain int first: no type-name lookup per value of a long axis.
    if obj.is_exact_instance_of::<PyInt>() {
        if let Ok(x) = obj.extract::<u64>() {
            return Ok(x);
        }
    }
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
                if bounded::passes_through(py, &e) {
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
        number(o)?.ok_or_else(|| {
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
            if obj.is_instance_of::<PyString>() || bounded::is_unordered(obj)? {
                return Err(bad());
            }
            let through = |e: PyErr| {
                if bounded::passes_through(py, &e) {
                    e
                } else {
                    bad()
                }
            };
            // (num, den): draw at most three items, so an endless iterator is refused.
            let mut parts: Vec<Bound<'_, PyAny>> = Vec::with_capacity(2);
            for item in obj.try_iter().map_err(through)? {
                parts.push(item.map_err(through)?);
                if parts.len() > 2 {
                    break;
                }
            }
            if parts.len() != 2 {
                return Err(bad());
            }
            let num = coefficients(&parts[0])?.ok_or_else(bad)?;
            let den = coefficients(&parts[1])?.ok_or_else(bad)?;
            Value::Tf(num, den)
        }
    })
}
