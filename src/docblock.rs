//! Generated blocks in the repository's documents and stubs, written and checked through the
//! repository's one block tool (`scripts/docblocks.py`), so that the Rust programs and the
//! scripts share one marker grammar and one implementation of it. The tool is standard-library
//! Python, run with `$CONTACT_PYTHON` or else `python3`; a block reads
//!
//! ```text
//! <!-- generated runs by `cargo run --release --example reproduce -- --write-docs docs/reproduction.md`: begin -->
//! | ... the table ... |
//! <!-- generated runs: end -->
//! ```
//!
//! The command named in the opening marker rewrites the body ([`write_blocks`]); a test
//! compares the committed body with what the code produces now ([`stale`]).
use std::io::{self, Write};
use std::path::Path;
use std::process::{Command, Stdio};

/// Runs `scripts/docblocks.py ARGS` with `input` on its standard input; the exit status and what
/// it printed (standard output, then standard error).
fn tool(args: &[&std::ffi::OsStr], input: &str) -> io::Result<(bool, String, String)> {
    let python = std::env::var_os("CONTACT_PYTHON").unwrap_or_else(|| "python3".into());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/docblocks.py");
    let mut child = Command::new(&python)
        .arg(&script)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            io::Error::new(
                e.kind(),
                format!("{} {}: {e}", python.to_string_lossy(), script.display()),
            )
        })?;
    child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(input.as_bytes())?;
    let out = child.wait_with_output()?;
    let text = |b: Vec<u8>| String::from_utf8_lossy(&b).into_owned();
    Ok((out.status.success(), text(out.stdout), text(out.stderr)))
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, message.trim().to_string())
}

/// The committed body of block `name` of the file `path`.
pub fn body(path: &Path, name: &str) -> io::Result<String> {
    match tool(&["show".as_ref(), path.as_os_str(), name.as_ref()], "")? {
        (true, out, _) => Ok(out),
        (false, _, err) => Err(invalid(err)),
    }
}

/// The blocks of `path` whose bodies differ from `blocks` (name, expected body), each as the
/// tool's message: the file, the line, the block and the command that rewrites it.
pub fn stale(path: &Path, blocks: &[(&str, String)]) -> io::Result<Vec<String>> {
    let mut out = Vec::new();
    for (name, content) in blocks {
        match tool(
            &["check".as_ref(), path.as_os_str(), name.as_ref()],
            content,
        )? {
            (true, _, _) => {}
            (false, _, err) if err.contains("is stale") => out.push(err.trim().to_string()),
            (false, _, err) => return Err(invalid(err)),
        }
    }
    Ok(out)
}

/// Rewrites every block of `path` with `blocks` (name, body); returns how many changed.
pub fn write_blocks(path: &Path, blocks: &[(&str, String)]) -> io::Result<usize> {
    let mut changed = 0;
    for (name, content) in blocks {
        match tool(
            &["write".as_ref(), path.as_os_str(), name.as_ref()],
            content,
        )? {
            (true, out, _) => changed += usize::from(out.trim_end().ends_with(" rewritten")),
            (false, _, err) => return Err(invalid(err)),
        }
    }
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str =
        "# t\n<!-- generated a by `make a`: begin -->\nold\n<!-- generated a: end -->\nrest\n";

    /// A copy of `DOC` in a file of its own under the temporary directory.
    fn doc(tag: &str) -> std::path::PathBuf {
        let path = std::env::temp_dir().join(format!("docblock-{}-{tag}.md", std::process::id()));
        std::fs::write(&path, DOC).unwrap();
        path
    }

    #[test]
    fn writes_and_checks_through_the_tool() {
        let path = doc("write");
        let stale_now = stale(&path, &[("a", "new".into())]).unwrap();
        assert_eq!(stale_now.len(), 1);
        assert!(stale_now[0].contains("run `make a`"), "{stale_now:?}");
        assert_eq!(write_blocks(&path, &[("a", "new".into())]).unwrap(), 1);
        assert_eq!(write_blocks(&path, &[("a", "new".into())]).unwrap(), 0);
        assert_eq!(body(&path, "a").unwrap(), "new\n");
        assert!(stale(&path, &[("a", "new\n".into())]).unwrap().is_empty());
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(text, DOC.replace("\nold\n", "\nnew\n"));
    }

    #[test]
    fn a_missing_block_is_an_error_naming_the_file() {
        let path = doc("missing");
        let e = stale(&path, &[("b", "x".into())]).unwrap_err();
        std::fs::remove_file(&path).unwrap();
        assert!(e.to_string().contains("no generated block `b`"), "{e}");
        assert!(e.to_string().contains(".md"), "{e}");
    }
}
