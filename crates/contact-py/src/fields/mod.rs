//! The field table of a Python `Scenario`, from contact-io's one description of every field
//! (`contact_io::config::FIELDS`): attribute access, `to_dict` / `from_dict`, sweep grids, the
//! error names, the recorded configuration and the generated stubs and docs all read it. This
//! module only re-exports it.

pub use contact_io::config::{
    field, field_of_error, preset, robust_preset, Config, Field, Kind, Model, SetError, Value,
    FEEDBACKS, FIELDS,
};
