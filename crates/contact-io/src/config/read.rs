//! A recorded configuration read back through the field table as the [`SimConfig`] that was
//! run, equal field for field and bit for bit.

use super::error::ConfigError;
use super::field::{Recorded, Value as FieldValue};
use super::flat::{preset, Config};
use super::table::FIELDS;
use contact_core::controller::Feedback;
use contact_core::scenario::Surface;
use contact_core::sim::SimConfig;
use serde_json::Value;
use std::collections::BTreeSet;

/// What is at a path of the recorded document.
enum Found<'a> {
    /// The value.
    Value(&'a Value),
    /// The optional group on the way is `null` (no pulse).
    NullGroup,
    /// This prefix of the path is absent.
    Missing(String),
    /// This prefix of the path is not an object.
    NotObject(String),
}

fn find<'a>(root: &'a Value, path: &str, group: Option<&str>) -> Found<'a> {
    let mut here = root;
    let mut at = String::new();
    for key in path.split('.') {
        let Some(m) = here.as_object() else {
            return Found::NotObject(at);
        };
        if !at.is_empty() {
            at.push('.');
        }
        at.push_str(key);
        match m.get(key) {
            None => return Found::Missing(at),
            Some(v) => here = v,
        }
        if here.is_null() && group == Some(at.as_str()) {
            return Found::NullGroup;
        }
    }
    Found::Value(here)
}

/// Adds every key of `v` (at `at`) that no field read to `err.unknown`.
fn unknown(v: &Value, at: &str, read: &BTreeSet<String>, err: &mut ConfigError) {
    let Some(m) = v.as_object() else {
        return;
    };
    for (k, x) in m {
        let path = if at.is_empty() {
            k.clone()
        } else {
            format!("{at}.{k}")
        };
        if read.contains(&path) {
            continue;
        }
        let inner = format!("{path}.");
        if read.iter().any(|r| r.starts_with(&inner)) {
            unknown(x, &path, read, err);
        } else {
            err.unknown.push(path);
        }
    }
}

fn push_once<T: PartialEq>(v: &mut Vec<T>, x: T) {
    if !v.contains(&x) {
        v.push(x);
    }
}

/// The configuration of a recording ([`super::config_json`]'s output) back as the
/// [`SimConfig`] that was run, equal field for field and bit for bit. Strict: a missing field,
/// a field this version does not know, or a value of the wrong kind is an error naming every
/// such field (sorted by path). The result is not validated (contact-core does that when it is
/// run).
pub fn from_json(text: &str) -> Result<SimConfig<f64>, ConfigError> {
    let v: Value = serde_json::from_str(text).map_err(|e| ConfigError {
        syntax: Some(e.to_string()),
        ..ConfigError::default()
    })?;
    let mut err = ConfigError::default();
    // Every recorded field overwrites its part of this start.
    let mut c: Config = preset(Surface::Steel, Feedback::AccelVelocity, false);
    // The paths read (or refused as a whole), which are not unknown.
    let mut read: BTreeSet<String> = BTreeSet::new();
    for f in FIELDS {
        let group = match f.recorded {
            Recorded::Never => continue,
            Recorded::WithModel(m) if c.model != m => continue,
            Recorded::InGroup(g) => Some(g),
            Recorded::Always | Recorded::WithModel(_) => None,
        };
        match find(&v, f.json_path(), group) {
            Found::Value(x) => {
                read.insert(f.json_path().to_string());
                f.read_json(&mut c, x, &mut err);
            }
            Found::NullGroup => {
                if let Some(g) = group {
                    read.insert(g.to_string());
                }
                // Removing an optional value cannot be refused.
                let _ = (f.set)(&mut c, FieldValue::None);
            }
            Found::Missing(p) => push_once(&mut err.missing, p),
            Found::NotObject(p) => {
                read.insert(p.clone());
                push_once(&mut err.invalid, (p, "an object".to_string()));
            }
        }
    }
    unknown(&v, "", &read, &mut err);
    err.missing.sort();
    err.unknown.sort();
    err.invalid.sort();
    if err == ConfigError::default() {
        Ok(c.sim())
    } else {
        Err(err)
    }
}
