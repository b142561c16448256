//! The exception hierarchy, one class per `contact_core::Error` variant (polars' pattern):
//!
//! ```text
//! ContactError(Exception)
//! ├── ConfigError(ContactError, ValueError)
//! │   ├── NonFiniteError, NegativeError, NotPositiveError, ImproperError, OrderTooHighError,
//! │   │   AboveNyquistError, UnorderedError, OutOfRangeError, SingularError
//! │   ├── UnknownNameError                       unknown environment / feedback / loop name
//! │   │   └── UnknownFieldError(.., AttributeError)   unknown Scenario field
//! │   ├── FieldTypeError(.., TypeError)          a value of the wrong Python type
//! │   └── ArrayError                             ├── DtypeError, └── ShapeError
//! └── RecordingError(ContactError, OSError)      MCAP I/O
//! ```
//!
//! Classes with two bases cannot come from `create_exception!`, so they are made with `type()`
//! when the module is initialised and kept in a [`PyOnceLock`].

use contact_core::Error;
use pyo3::exceptions::{PyAttributeError, PyException, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The exception classes: (name, bases by index into this table or a builtin, docstring).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Exc {
    Contact,
    Config,
    NonFinite,
    Negative,
    NotPositive,
    Improper,
    OrderTooHigh,
    AboveNyquist,
    Unordered,
    OutOfRange,
    Singular,
    UnknownName,
    UnknownField,
    FieldType,
    Array,
    Dtype,
    Shape,
    Recording,
}

enum Base {
    Own(Exc),
    Exception,
    Value,
    Attribute,
    Type,
    Os,
}

const TABLE: &[(Exc, &str, &[Base], &str)] = &[
    (Exc::Contact, "ContactError", &[Base::Exception], "Base class of every contact_rs error."),
    (Exc::Config, "ConfigError", &[Base::Own(Exc::Contact), Base::Value], "An invalid configuration or argument; `field` names it and `value` is the bad value."),
    (Exc::NonFinite, "NonFiniteError", &[Base::Own(Exc::Config)], "A value is NaN or infinite."),
    (Exc::Negative, "NegativeError", &[Base::Own(Exc::Config)], "A value must not be negative."),
    (Exc::NotPositive, "NotPositiveError", &[Base::Own(Exc::Config)], "A value must be positive (a period, a mass, a threshold)."),
    (Exc::Improper, "ImproperError", &[Base::Own(Exc::Config)], "A transfer function is not proper (numerator order above the denominator's, or a zero denominator)."),
    (Exc::OrderTooHigh, "OrderTooHighError", &[Base::Own(Exc::Config)], "A transfer function has more coefficients than allowed."),
    (Exc::AboveNyquist, "AboveNyquistError", &[Base::Own(Exc::Config)], "A frequency at or above the Nyquist frequency 1/(2 dt)."),
    (Exc::Unordered, "UnorderedError", &[Base::Own(Exc::Config)], "A pair of limits is not ordered (need low < high)."),
    (Exc::OutOfRange, "OutOfRangeError", &[Base::Own(Exc::Config)], "A value outside its admissible range."),
    (Exc::Singular, "SingularError", &[Base::Own(Exc::Config)], "The bilinear transform is singular at this sample period."),
    (Exc::UnknownName, "UnknownNameError", &[Base::Own(Exc::Config)], "An unknown environment, feedback, topology, contact-model, loop or field name."),
    (Exc::UnknownField, "UnknownFieldError", &[Base::Own(Exc::UnknownName), Base::Attribute], "An unknown Scenario field (also an AttributeError, so getattr(s, name, default) works)."),
    (Exc::FieldType, "FieldTypeError", &[Base::Own(Exc::Config), Base::Type], "A value of the wrong Python type for its field."),
    (Exc::Array, "ArrayError", &[Base::Own(Exc::Config)], "An array argument of the wrong dtype or shape."),
    (Exc::Dtype, "DtypeError", &[Base::Own(Exc::Array)], "An array argument of the wrong dtype (need real numbers)."),
    (Exc::Shape, "ShapeError", &[Base::Own(Exc::Array)], "An array argument of the wrong shape (need one dimension)."),
    (Exc::Recording, "RecordingError", &[Base::Own(Exc::Contact), Base::Os], "An MCAP recording could not be written or read."),
];

static CLASSES: PyOnceLock<Vec<Py<PyType>>> = PyOnceLock::new();

fn index(e: Exc) -> usize {
    TABLE.iter().position(|t| t.0 == e).unwrap_or(0)
}

/// Creates the classes and adds them to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let classes = CLASSES.get_or_try_init(py, || -> PyResult<Vec<Py<PyType>>> {
        let type_ = py.get_type::<PyType>();
        let mut made: Vec<Py<PyType>> = Vec::with_capacity(TABLE.len());
        for (_, name, bases, doc) in TABLE {
            let bases: Vec<Bound<'_, PyType>> = bases
                .iter()
                .map(|b| match b {
                    Base::Own(e) => made[index(*e)].bind(py).clone(),
                    Base::Exception => py.get_type::<PyException>(),
                    Base::Value => py.get_type::<PyValueError>(),
                    Base::Attribute => py.get_type::<PyAttributeError>(),
                    Base::Type => py.get_type::<PyTypeError>(),
                    Base::Os => py.get_type::<PyOSError>(),
                })
                .collect();
            let ns = PyDict::new(py);
            ns.set_item("__module__", "contact_rs._contact_rs")?;
            ns.set_item("__doc__", *doc)?;
            let cls = type_.call1((*name, PyTuple::new(py, bases)?, ns))?;
            made.push(cls.cast_into::<PyType>()?.unbind());
        }
        Ok(made)
    })?;
    for ((_, name, _, _), cls) in TABLE.iter().zip(classes) {
        m.add(*name, cls.bind(py))?;
    }
    Ok(())
}

/// An exception of class `e` with `message`, and `field` / `value` attributes.
pub fn raise(
    py: Python<'_>,
    e: Exc,
    message: String,
    field: Option<&str>,
    value: Option<Py<PyAny>>,
) -> PyErr {
    let Some(classes) = CLASSES.get(py) else {
        return PyValueError::new_err(message);
    };
    let cls = classes[index(e)].bind(py);
    match cls.call1((message.clone(),)) {
        Ok(obj) => {
            let _ = obj.setattr("field", field);
            let _ = obj.setattr("value", value);
            PyErr::from_value(obj)
        }
        Err(err) => err,
    }
}

/// The class of a contact-core error.
pub fn class_of(e: &Error) -> Exc {
    match e {
        Error::NonFinite { .. } => Exc::NonFinite,
        Error::Negative { .. } => Exc::Negative,
        Error::NotPositive { .. } => Exc::NotPositive,
        Error::Improper { .. } => Exc::Improper,
        Error::OrderTooHigh { .. } => Exc::OrderTooHigh,
        Error::AboveNyquist { .. } => Exc::AboveNyquist,
        Error::Unordered { .. } => Exc::Unordered,
        Error::OutOfRange { .. } => Exc::OutOfRange,
        Error::Singular { .. } => Exc::Singular,
        _ => Exc::Config,
    }
}

/// The `repr` of a value for an error message, cut to 80 characters (a huge integer or a long
/// list stays readable); empty when `repr` itself fails.
pub fn shown(obj: &Bound<'_, PyAny>) -> String {
    const MAX: usize = 80;
    let r = obj.repr().map(|r| r.to_string()).unwrap_or_default();
    match r.char_indices().nth(MAX) {
        Some((cut, _)) => format!("{}...", &r[..cut]),
        None => r,
    }
}

/// A contact-core error about a named argument (not a Scenario field), e.g. `tustin`'s `dt`.
pub fn core(py: Python<'_>, e: &Error, value: Option<Py<PyAny>>) -> PyErr {
    let shown = value
        .as_ref()
        .map(|v| format!(" (got {})", shown(v.bind(py))))
        .unwrap_or_default();
    raise(
        py,
        class_of(e),
        format!("{e}{shown}"),
        Some(e.param()),
        value,
    )
}
