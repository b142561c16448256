//! A field of the table: its name, Rust path, Python kind, doc, and a getter and setter on
//! plain Rust [`Value`]s (no Python needed, so a sweep applies grid values without the GIL).

use super::config::Config;
use contact_core::Error;

/// A field value in plain Rust, converted from / to Python by [`Kind`].
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A float.
    F(f64),
    /// No value (an optional field that is unset).
    None,
    /// An unsigned integer.
    U(u64),
    /// A boolean.
    B(bool),
    /// A name.
    S(String),
    /// A transfer function `(num, den)`, descending powers of s.
    Tf(Vec<f64>, Vec<f64>),
}

/// The Python type of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `float`.
    Float,
    /// `float | None`.
    OptFloat,
    /// `int` (non-negative).
    Int,
    /// `bool`.
    Bool,
    /// One of the given names.
    Name(&'static [&'static str]),
    /// `(num, den)` tuples of floats.
    Tf,
}

impl Kind {
    /// The Python annotation of the kind.
    pub fn annotation(self) -> &'static str {
        match self {
            Kind::Float => "float",
            Kind::OptFloat => "float | None",
            Kind::Int => "int",
            Kind::Bool => "bool",
            Kind::Name(_) => "str",
            Kind::Tf => "tuple[tuple[float, ...], tuple[float, ...]]",
        }
    }
}

/// Why a setter refused a value.
#[derive(Clone, Debug, PartialEq)]
pub enum SetError {
    /// A contact-core validation error.
    Core(Error),
    /// An integer above the field's bound.
    AboveLimit {
        /// The largest accepted value.
        max: u64,
    },
    /// A name not among the choices.
    UnknownName {
        /// The rejected name.
        name: String,
        /// The accepted names.
        choices: &'static [&'static str],
    },
}

impl From<Error> for SetError {
    fn from(e: Error) -> Self {
        SetError::Core(e)
    }
}

type Get = fn(&Config) -> Value;
type Set = fn(&mut Config, Value) -> Result<(), SetError>;

/// One flat attribute of a `Scenario`.
pub struct Field {
    /// Flat Python name.
    pub name: &'static str,
    /// The Rust path it maps to (also the `param` of contact-core errors about it).
    pub rust: &'static str,
    /// Python type.
    pub kind: Kind,
    /// One-line description with units.
    pub doc: &'static str,
    /// Getter.
    pub get: Get,
    /// Setter (the value already has the field's kind).
    pub set: Set,
}
