//! Generated blocks in the repository's documents and stubs, so that what a document quotes
//! comes from the code and a change that moves it cannot leave the document stale.
//!
//! A block is delimited by two marker lines, each inside the host format's comment (an HTML
//! comment in Markdown, invisible when rendered; `#` in Python):
//!
//! ```text
//! <!-- BEGIN GENERATED runs: cargo run --release --example reproduce -- --write-docs -->
//! | ... the table ... |
//! <!-- END GENERATED runs -->
//! ```
//!
//! The program named in the opening comment rewrites the body ([`replace`]); a test compares the
//! committed body with what the code produces now ([`body`]).
use std::fmt;

/// A block that is missing, unterminated or present twice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BlockError {
    /// The block's name.
    pub name: String,
    /// What is wrong with it.
    pub problem: &'static str,
}

impl fmt::Display for BlockError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "generated block `{}`: {}", self.name, self.problem)
    }
}

impl std::error::Error for BlockError {}

/// The byte range of the body of block `name` in `doc` (between the end of the opening marker's
/// line and the start of the closing marker's line).
fn span(doc: &str, name: &str) -> Result<(usize, usize), BlockError> {
    let err = |problem| BlockError {
        name: name.to_string(),
        problem,
    };
    let open = format!("BEGIN GENERATED {name}:");
    let close = format!("END GENERATED {name}");
    let start = doc.find(&open).ok_or_else(|| err("no opening comment"))?;
    if doc[start + open.len()..].contains(&open) {
        return Err(err("opened twice"));
    }
    let body = doc[start..]
        .find('\n')
        .map(|i| start + i + 1)
        .ok_or_else(|| err("opening comment without a line end"))?;
    // The closing marker, not one of a block whose name `name` begins.
    let mut from = body;
    let end = loop {
        let i = doc[from..]
            .find(&close)
            .map(|i| from + i)
            .ok_or_else(|| err("no closing comment"))?;
        let next = doc[i + close.len()..].chars().next();
        if !next.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '-') {
            break i;
        }
        from = i + close.len();
    };
    let line = doc[..end].rfind('\n').map_or(0, |i| i + 1);
    Ok((body, line.max(body)))
}

/// The committed body of block `name`.
pub fn body<'a>(doc: &'a str, name: &str) -> Result<&'a str, BlockError> {
    span(doc, name).map(|(a, b)| &doc[a..b])
}

/// `doc` with the body of block `name` replaced by `content` (a trailing newline is added when
/// missing).
pub fn replace(doc: &str, name: &str, content: &str) -> Result<String, BlockError> {
    let (a, b) = span(doc, name)?;
    let mut out = String::with_capacity(doc.len() + content.len());
    out.push_str(&doc[..a]);
    out.push_str(content);
    if !content.ends_with('\n') {
        out.push('\n');
    }
    out.push_str(&doc[b..]);
    Ok(out)
}

/// The names of the blocks in `doc` whose bodies differ from `blocks` (name, expected body).
pub fn stale(doc: &str, blocks: &[(&str, String)]) -> Result<Vec<String>, BlockError> {
    let mut out = Vec::new();
    for (name, content) in blocks {
        let want = if content.ends_with('\n') {
            content.clone()
        } else {
            format!("{content}\n")
        };
        if body(doc, name)? != want {
            out.push((*name).to_string());
        }
    }
    Ok(out)
}

/// Rewrites every block of `path` (read, replaced, written back); returns how many changed.
pub fn write_blocks(path: &std::path::Path, blocks: &[(&str, String)]) -> std::io::Result<usize> {
    let mut doc = std::fs::read_to_string(path)?;
    let changed = stale(&doc, blocks)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))?
        .len();
    for (name, content) in blocks {
        doc = replace(&doc, name, content)
            .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))?;
    }
    std::fs::write(path, doc)?;
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "# t\n<!-- BEGIN GENERATED a: cmd -->\nold\n<!-- END GENERATED a -->\nrest\n";

    #[test]
    fn replaces_the_body_only() {
        let d = replace(DOC, "a", "new").unwrap();
        assert_eq!(
            d,
            "# t\n<!-- BEGIN GENERATED a: cmd -->\nnew\n<!-- END GENERATED a -->\nrest\n"
        );
        assert_eq!(body(&d, "a").unwrap(), "new\n");
        assert_eq!(
            stale(&d, &[("a", "new".into())]).unwrap(),
            Vec::<String>::new()
        );
        assert_eq!(
            stale(DOC, &[("a", "new".into())]).unwrap(),
            vec!["a".to_string()]
        );
    }

    #[test]
    fn missing_or_broken_blocks_are_errors() {
        assert_eq!(body(DOC, "b").unwrap_err().problem, "no opening comment");
        let open_only = "<!-- BEGIN GENERATED a: x -->\nbody\n";
        assert_eq!(
            body(open_only, "a").unwrap_err().problem,
            "no closing comment"
        );
        let twice = format!("{DOC}{DOC}");
        assert_eq!(body(&twice, "a").unwrap_err().problem, "opened twice");
    }

    #[test]
    fn python_comments_mark_blocks_too_and_names_are_whole() {
        let py = "x = 1\n    # BEGIN GENERATED a: cmd\n    old\n    # END GENERATED a\n";
        assert_eq!(body(py, "a").unwrap(), "    old\n");
        let d = replace(py, "a", "    new").unwrap();
        assert!(d.ends_with("    new\n    # END GENERATED a\n"), "{d}");
        let longer = "# BEGIN GENERATED a: c\nx\n# END GENERATED ab\ny\n# END GENERATED a\n";
        assert_eq!(body(longer, "a").unwrap(), "x\n# END GENERATED ab\ny\n");
    }
}
