//! How a refused field value or configuration is raised: the Python exception class of the
//! cause, naming the flat field (or the field the user changed that causes it) and its value.

use super::convert::to_py;
use super::validate::validate;
use crate::errors::{self, Exc};
use crate::fields::{self, Config, Field, SetError, Value, FIELDS};
use contact_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyString;

/// Applies a checked value, mapping a refusal to the Python hierarchy.
pub fn set_value(py: Python<'_>, c: &mut Config, field: &Field, v: Value) -> PyResult<()> {
    let shown = to_py(py, &v)?;
    (field.set)(c, v).map_err(|e| match e {
        SetError::Core(e) => field_error(py, field, shown, &e),
        SetError::UnknownName { name, choices } => unknown_name(py, field.name, &name, choices),
        SetError::AboveLimit { max } => {
            let r = errors::shown(shown.bind(py));
            errors::raise(
                py,
                Exc::OutOfRange,
                format!("{} = {r}: must be at most {max}", field.name),
                Some(field.name),
                Some(shown.clone_ref(py)),
            )
        }
    })
}

/// An `UnknownNameError` listing the accepted names.
pub fn unknown_name(py: Python<'_>, what: &str, name: &str, choices: &[&str]) -> PyErr {
    errors::raise(
        py,
        Exc::UnknownName,
        format!("unknown {what} {name:?}; expected one of {choices:?}"),
        Some(what),
        Some(PyString::new(py, name).into_any().unbind()),
    )
}

fn field_error(py: Python<'_>, field: &Field, value: Py<PyAny>, e: &Error) -> PyErr {
    let r = errors::shown(value.bind(py));
    errors::raise(
        py,
        errors::class_of(e),
        format!("{} = {r}: {e}", field.name),
        Some(field.name),
        Some(value),
    )
}

/// The fields the user set that cause `e`, when contact-core names another one that still has
/// its preset value: e.g. a vanishing `inertia` makes the plant too stiff for RK4 and core
/// reports `substeps`, which the user never touched. The culprits are the changed fields whose
/// preset value alone makes this error go away, or else those that alone on the preset are
/// refused, in table order (empty when none is).
fn culprits(c: &Config, e: &Error, named: &Field) -> Vec<&'static Field> {
    let base = c.preset_base();
    if (named.get)(c) != (named.get)(&base) {
        return Vec::new();
    }
    // `environment` only echoes k_e / b_e, which are candidates themselves.
    let changed: Vec<&'static Field> = FIELDS
        .iter()
        .filter(|f| f.name != "environment" && (f.get)(c) != (f.get)(&base))
        .collect();
    let fixes: Vec<&'static Field> = changed
        .iter()
        .copied()
        .filter(|f| {
            let mut t = *c;
            (f.set)(&mut t, (f.get)(&base)).is_ok() && validate(&t).err().as_ref() != Some(e)
        })
        .collect();
    if !fixes.is_empty() {
        return fixes;
    }
    // Several changes cause it together: those that alone on the preset are refused.
    changed
        .into_iter()
        .filter(|f| {
            let mut t = base;
            (f.set)(&mut t, (f.get)(c)).is_ok() && validate(&t).is_err()
        })
        .collect()
}

/// A contact-core error raised while building `c`, naming the flat field and its value.
pub fn config_error(py: Python<'_>, c: &Config, e: &Error) -> PyErr {
    match fields::field_of_error(c, e) {
        Some(named) => match culprits(c, e, named).as_slice() {
            [field, others @ ..] => {
                let value = to_py(py, &(field.get)(c)).unwrap_or_else(|_| py.None());
                let also = others.iter().map(|f| f.name).collect::<Vec<_>>();
                let also = if also.is_empty() {
                    String::new()
                } else {
                    format!("; so would {}'s", also.join(" or "))
                };
                errors::raise(
                    py,
                    errors::class_of(e),
                    format!(
                        "{} = {}: {e} with this value (the preset value works{also})",
                        field.name,
                        errors::shown(value.bind(py))
                    ),
                    Some(field.name),
                    Some(value),
                )
            }
            [] => {
                let value = to_py(py, &(named.get)(c)).unwrap_or_else(|_| py.None());
                field_error(py, named, value, e)
            }
        },
        None => errors::raise(
            py,
            errors::class_of(e),
            e.to_string(),
            Some(e.param()),
            None,
        ),
    }
}

/// The field of a name, or an `UnknownFieldError` with a suggestion.
pub fn field_named(py: Python<'_>, name: &str) -> PyResult<&'static Field> {
    fields::field(name).ok_or_else(|| {
        let close = FIELDS
            .iter()
            .filter(|f| similar(f.name, name))
            .map(|f| f.name)
            .collect::<Vec<_>>();
        let hint = if close.is_empty() {
            String::from("; see Scenario.fields()")
        } else {
            format!("; did you mean {}?", close.join(" or "))
        };
        let err = errors::raise(
            py,
            Exc::UnknownField,
            format!("Scenario has no field {name:?}{hint}"),
            Some(name),
            None,
        );
        // AttributeError's own `name` attribute, used by Python's suggestions.
        let _ = err.value(py).setattr("name", name);
        err
    })
}

fn similar(a: &str, b: &str) -> bool {
    a.contains(b) && b.len() >= 3 || b.contains(a) || edit_distance(a, b) <= 2
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = cur;
        }
    }
    row[b.len()]
}
