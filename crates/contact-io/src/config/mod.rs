//! The configuration of a run, field by field: one table ([`FIELDS`]) describes every field
//! (flat name, path in `SimConfig`, kind, unit, range, doc), and from it come the JSON of the
//! recording's metadata and its strict reading back ([`from_json`]: a recording replays as the
//! run it was), the Python `Scenario`'s attributes, the names errors give, and the generated
//! stubs and field docs. Numbers follow the crate's one convention (see
//! [`crate::recorder::schema`]): non-finite ones, e.g. an unlimited command, are the strings
//! `"inf"`, `"-inf"`, `"nan"`, and every value reads back bit for bit.
//!
//! The submodules: [`table`] (the fields), [`field`] (what a field is), [`flat`] (the
//! configuration the fields read and write), [`lookup`] (fields by name and by error),
//! [`write`] and [`read`] (the JSON) and [`error`] (what reading back refuses).

mod error;
mod field;
mod flat;
mod lookup;
mod read;
mod table;
mod write;

pub use error::ConfigError;
pub use field::{Field, Get, Kind, Range, Recorded, Set, SetError, Value};
pub use flat::{preset, robust_preset, Config, Model};
pub use lookup::{field, field_of_error, field_of_param};
pub use read::from_json;
pub use table::{ENVIRONMENTS, FEEDBACKS, FIELDS, MAX_SUBSTEPS, MODELS, TOPOLOGIES};
pub use write::{config_json, config_value};

#[cfg(test)]
mod tests;
