//! What a field of the table is: its flat name, where it lives in the core configuration (also
//! its path in the recorded JSON), its kind, unit, range and doc, and a getter and setter on
//! plain Rust [`Value`]s (no Python needed, so a sweep applies grid values on worker threads).
//! How a value is recorded follows from its kind ([`Field::to_json`], [`Field::read_json`]).

use super::error::ConfigError;
use super::flat::{Config, Model};
use crate::recorder::schema::{number_value, parse_number};
use contact_core::Error;

/// A field value in plain Rust.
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

/// The type of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A float.
    Float,
    /// A float or none.
    OptFloat,
    /// A non-negative integer up to `max`, recorded as a JSON number.
    Int {
        /// The largest accepted value.
        max: u64,
    },
    /// Any 64-bit unsigned integer, recorded as a decimal string (JSON readers may hold numbers
    /// in doubles).
    Wide,
    /// A boolean.
    Bool,
    /// One of the given names.
    Name(&'static [&'static str]),
    /// A transfer function: `(num, den)` coefficients, recorded as arrays of the law length.
    Tf,
}

impl Kind {
    /// The Python annotation of the kind (the type stubs and `Scenario.field_docs()`).
    pub fn annotation(self) -> &'static str {
        match self {
            Kind::Float => "float",
            Kind::OptFloat => "float | None",
            Kind::Int { .. } | Kind::Wide => "int",
            Kind::Bool => "bool",
            Kind::Name(_) => "str",
            Kind::Tf => "tuple[tuple[float, ...], tuple[float, ...]]",
        }
    }
}

/// The values a field admits, as contact-core checks them when the configuration is built
/// (a setter only checks the kind; `tests` check each range against contact-core).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Range {
    /// Any value of the kind.
    Any,
    /// A finite number.
    Finite,
    /// A finite number above zero.
    Positive,
    /// A finite number, zero or above.
    NonNegative,
    /// A rule that involves other fields, in words.
    Rule(&'static str),
}

impl Range {
    /// The range as the field table shows it.
    pub fn text(self) -> &'static str {
        match self {
            Range::Any => "any",
            Range::Finite => "finite",
            Range::Positive => "> 0",
            Range::NonNegative => ">= 0",
            Range::Rule(r) => r,
        }
    }
}

/// When a field is recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Recorded {
    /// Always, at its path.
    Always,
    /// Never: a view of other fields (`environment` names the surface of `k_e`, `b_e`).
    Never,
    /// As a member of the optional object `group` (`force.pulse`), which is `null` when the
    /// field is unset.
    InGroup(&'static str),
    /// Only when the configuration's contact model is this one (its parameters).
    WithModel(Model),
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

/// A field's getter.
pub type Get = fn(&Config) -> Value;
/// A field's setter (the value already has the field's kind).
pub type Set = fn(&mut Config, Value) -> Result<(), SetError>;
/// A transfer function's recorded `(num, den)` arrays, read or written in place (bit for bit,
/// leading zeros included).
pub type Law = fn(&mut Config) -> &mut contact_core::controller::ContinuousLaw;

/// One field of a run's configuration.
pub struct Field {
    /// Flat name (the Python attribute).
    pub name: &'static str,
    /// Where it lives in `SimConfig`, dot-separated; also its path in the recorded JSON.
    pub path: &'static str,
    /// Its type.
    pub kind: Kind,
    /// Its unit (empty when it has none).
    pub unit: &'static str,
    /// The values contact-core admits.
    pub range: Range,
    /// One-line description.
    pub doc: &'static str,
    /// Where the recorded JSON has it, if not at `path`.
    pub json: Option<&'static str>,
    /// When it is recorded.
    pub recorded: Recorded,
    /// Getter.
    pub get: Get,
    /// Setter.
    pub set: Set,
    /// The law of a [`Kind::Tf`] field.
    pub law: Option<Law>,
}

impl Field {
    /// The field's path in the recorded JSON.
    pub fn json_path(&self) -> &'static str {
        self.json.unwrap_or(self.path)
    }

    /// The description for people: the doc, then the unit and range (`Length of the run.
    /// Unit: s. Range: > 0.`).
    pub fn describe(&self) -> String {
        let mut d = self.doc.to_string();
        if !self.unit.is_empty() {
            d.push_str(&format!(" Unit: {}.", self.unit));
        }
        if self.range != Range::Any {
            d.push_str(&format!(" Range: {}.", self.range.text()));
        }
        d
    }

    /// Whether `c` records this field.
    pub fn is_recorded(&self, c: &Config) -> bool {
        match self.recorded {
            Recorded::Always => true,
            Recorded::Never => false,
            Recorded::InGroup(_) => (self.get)(c) != Value::None,
            Recorded::WithModel(m) => c.model == m,
        }
    }

    /// The recorded JSON of the field's value in `c`.
    pub fn to_json(&self, c: &Config) -> serde_json::Value {
        use serde_json::Value as J;
        if let Some(law) = self.law {
            let mut c = *c;
            let tf = law(&mut c);
            let arr = |a: &[f64]| J::Array(a.iter().map(|v| number_value(*v)).collect());
            return serde_json::json!({"num": arr(&tf.num), "den": arr(&tf.den)});
        }
        match ((self.get)(c), self.kind) {
            (Value::F(x), _) => number_value(x),
            (Value::U(n), Kind::Wide) => J::String(n.to_string()),
            (Value::U(n), _) => J::from(n),
            (Value::B(b), _) => J::Bool(b),
            (Value::S(s), _) => J::String(s),
            (Value::None, _) | (Value::Tf(..), _) => J::Null,
        }
    }

    /// Reads the recorded JSON `v` of the field (at `path` in the document) into `c`; a value
    /// of the wrong kind is added to `err`.
    pub fn read_json(&self, c: &mut Config, v: &serde_json::Value, err: &mut ConfigError) {
        let path = self.json_path();
        if let Some(law) = self.law {
            read_law(law(c), v, path, err);
            return;
        }
        let value = match self.kind {
            Kind::Float => parse_number(v).map(Value::F),
            Kind::OptFloat if v.is_null() => Some(Value::None),
            Kind::OptFloat => parse_number(v).map(Value::F),
            Kind::Int { .. } => v.as_u64().map(Value::U),
            Kind::Wide => v.as_str().and_then(|s| s.parse().ok()).map(Value::U),
            Kind::Bool => v.as_bool().map(Value::B),
            Kind::Name(_) => v.as_str().map(|s| Value::S(s.into())),
            Kind::Tf => None,
        };
        let accepted = match value {
            Some(x) => (self.set)(c, x).is_ok(),
            None => false,
        };
        if !accepted {
            err.invalid.push((path.to_string(), wanted(self.kind)));
        }
    }
}

/// What a recorded value of `kind` must be, for an error message.
fn wanted(kind: Kind) -> String {
    match kind {
        Kind::Float | Kind::OptFloat => "a number or \"inf\", \"-inf\", \"nan\"".into(),
        Kind::Int { max } => format!("an integer in [0, {max}]"),
        Kind::Wide => "an integer in [0, 2**64) as a string".into(),
        Kind::Bool => "true or false".into(),
        Kind::Name(names) => {
            let names: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
            format!("one of {}", names.join(", "))
        }
        Kind::Tf => "an object of num and den arrays".into(),
    }
}

/// Reads a recorded `{"num": [..], "den": [..]}` into `tf` as it was written, naming every
/// array and coefficient of the wrong kind, and every key a law does not have.
fn read_law(
    tf: &mut contact_core::controller::ContinuousLaw,
    v: &serde_json::Value,
    path: &str,
    err: &mut ConfigError,
) {
    let Some(m) = v.as_object() else {
        err.invalid.push((path.to_string(), "an object".into()));
        return;
    };
    for (key, out) in [("num", &mut tf.num), ("den", &mut tf.den)] {
        let at = format!("{path}.{key}");
        match m.get(key).map(|a| a.as_array()) {
            None => err.missing.push(at),
            Some(Some(a)) if a.len() == out.len() => {
                for (i, (o, x)) in out.iter_mut().zip(a).enumerate() {
                    match parse_number(x) {
                        Some(x) => *o = x,
                        None => err.invalid.push((format!("{at}[{i}]"), "a number".into())),
                    }
                }
            }
            Some(_) => err
                .invalid
                .push((at, format!("an array of {} numbers", out.len()))),
        }
    }
    for k in m.keys().filter(|k| *k != "num" && *k != "den") {
        err.unknown.push(format!("{path}.{k}"));
    }
}
