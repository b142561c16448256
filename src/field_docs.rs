//! The generated field blocks: the table of every `Scenario` field in docs/python.md and the
//! field annotations of the type stubs (`python/contact_rs/_contact_rs.pyi`), both rendered from
//! contact-io's field table (`contact_io::config::FIELDS`), so a new field reaches them by
//! regenerating (`tests/docs_current.rs` checks both).
use contact_io::config::{Kind, Range, FIELDS};
use std::fmt::Write as _;

/// The field table of docs/python.md, in the order the fields are applied.
pub fn table() -> String {
    let mut t = String::from(
        "| field | type | unit | range | Rust (`SimConfig<f64>`) | meaning |\n\
         |---|---|---|---|---|---|\n",
    );
    for f in FIELDS {
        let cell = |s: &str| {
            if s.is_empty() {
                "-".to_string()
            } else {
                s.replace('|', "\\|")
            }
        };
        let range = if f.range == Range::Any {
            "-".to_string()
        } else {
            cell(f.range.text())
        };
        let _ = writeln!(
            t,
            "| `{}` | `{}` | {} | {} | `{}` | {} |",
            f.name,
            f.kind.annotation().replace('|', "\\|"),
            cell(f.unit),
            range,
            f.path,
            cell(f.doc)
        );
    }
    t
}

/// The field annotations of class `Scenario` in the stubs (`_TF` is the stubs' alias of a
/// transfer function's type).
pub fn stubs() -> String {
    let mut t = String::new();
    for f in FIELDS {
        let ty = match f.kind {
            Kind::Tf => "_TF",
            k => k.annotation(),
        };
        let _ = writeln!(t, "    {}: {ty}\n    \"\"\"{}\"\"\"", f.name, f.describe());
    }
    t
}
