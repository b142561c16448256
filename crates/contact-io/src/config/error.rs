//! Why a recorded configuration could not be read back.

use std::fmt;

/// Why a recorded configuration could not be read back. Names every offending field by its
/// path in [`SimConfig`] (`plant.link.inertia`, `controller.laws.g_a.den`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ConfigError {
    /// Not JSON at all (the parser's message).
    pub syntax: Option<String>,
    /// Fields the configuration lacks.
    pub missing: Vec<String>,
    /// Fields this version of contact-io does not know.
    pub unknown: Vec<String>,
    /// Fields present with a value of the wrong kind, and what was expected.
    pub invalid: Vec<(String, String)>,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(e) = &self.syntax {
            return write!(f, "recorded configuration is not JSON: {e}");
        }
        let mut parts = Vec::new();
        if !self.missing.is_empty() {
            parts.push(format!("missing fields: {}", self.missing.join(", ")));
        }
        if !self.unknown.is_empty() {
            parts.push(format!("unknown fields: {}", self.unknown.join(", ")));
        }
        for (path, want) in &self.invalid {
            parts.push(format!("`{path}` must be {want}"));
        }
        write!(f, "recorded configuration: {}", parts.join("; "))
    }
}

impl std::error::Error for ConfigError {}
