//! A run configuration written as JSON from the field table: every recorded field at its path
//! (the optional groups, a pulse, `null` when unset). `tests` check that every leaf of
//! `SimConfig` is written, so a field missing from the table cannot go unrecorded.

use super::field::Recorded;
use super::flat::Config;
use super::table::FIELDS;
use contact_core::sim::SimConfig;
use serde_json::{Map, Value};

/// The object at `path` in `root` (created, or made an object from a `null` group, on the way).
fn object_at<'a>(root: &'a mut Map<String, Value>, path: &str) -> &'a mut Map<String, Value> {
    let mut here = root;
    for key in path.split('.').filter(|k| !k.is_empty()) {
        let slot = here
            .entry(key.to_string())
            .or_insert_with(|| Value::Object(Map::new()));
        if !slot.is_object() {
            *slot = Value::Object(Map::new());
        }
        here = slot.as_object_mut().expect("made an object above");
    }
    here
}

/// `path` split into its parent object's path and its own key.
fn split(path: &str) -> (&str, &str) {
    path.rsplit_once('.').unwrap_or(("", path))
}

/// The whole run configuration as a JSON value.
pub fn config_value(config: &SimConfig<f64>) -> Value {
    let c = Config::from_sim(*config);
    let mut root = Map::new();
    for f in FIELDS {
        if f.is_recorded(&c) {
            let (parent, key) = split(f.json_path());
            object_at(&mut root, parent).insert(key.to_string(), f.to_json(&c));
        } else if let Recorded::InGroup(group) = f.recorded {
            let (parent, key) = split(group);
            object_at(&mut root, parent)
                .entry(key.to_string())
                .or_insert(Value::Null);
        }
    }
    Value::Object(root)
}

/// The whole run configuration as a JSON string (the recording's `contact_rs.config` metadata).
pub fn config_json(config: &SimConfig<f64>) -> String {
    config_value(config).to_string()
}
