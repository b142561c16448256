//! Shared helpers of the contact-io runner/recorder tests.
#![allow(dead_code)]

use contact_core::sim::TickRecord;
use std::io::{self, Cursor, Seek, SeekFrom, Write};
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering::SeqCst};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Every f64 of a tick record with its name, for bit-for-bit comparison.
pub fn fields(r: &TickRecord<f64>) -> [(&'static str, f64); 21] {
    let m = &r.measurement;
    let o = &r.output;
    let s = &r.truth;
    [
        ("t", r.t),
        ("position", m.position),
        ("velocity", m.velocity),
        ("acceleration", m.acceleration),
        ("force", m.force),
        ("force_desired", r.force_desired),
        ("disturbance", r.disturbance),
        ("command", o.command),
        ("u_f", o.terms.u_f),
        ("u_p", o.terms.u_p),
        ("u_v", o.terms.u_v),
        ("u_a", o.terms.u_a),
        ("theta_ref", o.terms.theta_ref),
        ("unsaturated", o.terms.unsaturated),
        ("theta", s.theta),
        ("omega", s.omega),
        ("alpha", s.alpha),
        ("x", s.x),
        ("f_e", s.f_e),
        ("tau_a", s.tau_a),
        ("in_contact", if s.in_contact { 1.0 } else { 0.0 }),
    ]
}

/// Assert two records are equal bit for bit (every f64 by its bits, the rest by value).
pub fn assert_bits_eq(a: &TickRecord<f64>, b: &TickRecord<f64>, what: &str) {
    assert_eq!(a.tick, b.tick, "{what}: tick");
    for ((name, x), (_, y)) in fields(a).into_iter().zip(fields(b)) {
        assert_eq!(
            x.to_bits(),
            y.to_bits(),
            "{what}: `{name}` at tick {}: {x:e} vs {y:e}",
            a.tick
        );
    }
    assert_eq!(
        a.output.mode, b.output.mode,
        "{what}: mode at tick {}",
        a.tick
    );
    assert_eq!(
        a.output.event, b.output.event,
        "{what}: event at tick {}",
        a.tick
    );
    assert_eq!(
        a.output.terms.saturated, b.output.terms.saturated,
        "{what}: saturated at tick {}",
        a.tick
    );
}

/// An in-memory disk that fills up after `limit` bytes (every write then fails with
/// `StorageFull`, "disk full"), and that can be slow: once past the first 4 KiB, its first
/// five write calls sleep `slow` each. Clones share the bytes.
#[derive(Clone)]
pub struct Disk {
    data: Arc<Mutex<Cursor<Vec<u8>>>>,
    limit: u64,
    /// Sleep per write call once past the header (a slow disk), for the first few calls.
    slow: Duration,
    slow_calls: Arc<AtomicU32>,
}

impl Disk {
    /// An empty disk of `limit` bytes whose first slow writes take `slow` each.
    pub fn new(limit: u64, slow: Duration) -> Self {
        Self {
            data: Arc::default(),
            limit,
            slow,
            slow_calls: Arc::new(5.into()),
        }
    }

    /// The bytes written so far.
    pub fn bytes(&self) -> Vec<u8> {
        self.data.lock().unwrap().get_ref().clone()
    }
}

impl Write for Disk {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let mut d = self.data.lock().unwrap();
        let pos = d.position();
        if pos > 4096 && self.slow_calls.load(SeqCst) > 0 {
            self.slow_calls.fetch_sub(1, SeqCst);
            std::thread::sleep(self.slow);
        }
        let room = self.limit.saturating_sub(pos) as usize;
        if room == 0 {
            return Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"));
        }
        d.write(&buf[..buf.len().min(room)])
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for Disk {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.data.lock().unwrap().seek(pos)
    }
}

/// A fresh temporary directory for this test.
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("contact-io-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The Python interpreter with the `mcap` package: `CONTACT_PYTHON` or `python3`.
///
/// When `CONTACT_PYTHON` is set (the test command sets it), that interpreter must have `mcap`:
/// a missing interpreter or package fails the test, so the Python half can never pass unrun.
/// Without it, a local run with no `mcap` skips the Python half (`None`) and says why.
pub fn python_with_mcap() -> Option<String> {
    python_for(std::env::var("CONTACT_PYTHON").ok())
}

/// [`python_with_mcap`] with `configured` standing for `CONTACT_PYTHON`.
pub fn python_for(configured: Option<String>) -> Option<String> {
    let py = configured.clone().unwrap_or_else(|| "python3".into());
    let why = match Command::new(&py).args(["-c", "import mcap"]).output() {
        Ok(o) if o.status.success() => return Some(py),
        Ok(o) => format!(
            "`{py} -c 'import mcap'` failed ({})",
            String::from_utf8_lossy(&o.stderr).trim()
        ),
        Err(e) => format!("cannot run `{py}` ({e})"),
    };
    assert!(
        configured.is_none(),
        "CONTACT_PYTHON is set but {why}: install the mcap package into it"
    );
    eprintln!("SKIPPED: {why}; set CONTACT_PYTHON to a python with the mcap package");
    None
}

/// Python (mcap package + json only, no project code) that reads a recording and prints a JSON
/// summary: per-topic counts, the decoded messages of every topic, schema encodings, metadata.
/// A file cut short (no footer) is streamed with `NonSeekingReader` up to its last complete
/// chunk; `indexed` says which reader was used and `error` where streaming stopped.
pub const PY_READ: &str = r#"
import json, sys
from mcap.reader import make_reader, NonSeekingReader
out = {"counts": {}, "messages": {}, "schemas": {}, "metadata": {}, "error": None, "indexed": True}
def open_reader(f):
    try:
        reader = make_reader(f)
        reader.get_summary()  # raises on a file cut short (no footer)
        return reader
    except Exception as e:
        # A killed or failed recording has no summary: stream it from the start.
        out["indexed"] = False
        out["fallback_reason"] = type(e).__name__
        f.seek(0)
        return NonSeekingReader(f)
with open(sys.argv[1], "rb") as f:
    try:
        for schema, channel, message in open_reader(f).iter_messages(log_time_order=False):
            t = channel.topic
            out["counts"][t] = out["counts"].get(t, 0) + 1
            out["schemas"][t] = [schema.encoding, channel.message_encoding, json.loads(schema.data)["title"]]
            out["messages"].setdefault(t, []).append(json.loads(message.data))
    except Exception as e:
        out["error"] = type(e).__name__ + ": " + str(e)
    try:
        f.seek(0)
        for m in open_reader(f).iter_metadata():
            out["metadata"][m.name] = dict(m.metadata)
    except Exception as e:
        out["metadata_error"] = type(e).__name__ + ": " + str(e)
print(json.dumps(out))
"#;

/// Run [`PY_READ`] on `path` with `py`; the parsed summary.
pub fn python_read(py: &str, path: &std::path::Path) -> serde_json::Value {
    let o = Command::new(py)
        .args(["-c", PY_READ])
        .arg(path)
        .output()
        .expect("run python");
    assert!(
        o.status.success(),
        "python failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).expect("python printed JSON")
}

/// The Python recovery recipe of `docs/foxglove.md` (the block after `<!-- recovery-recipe -->`),
/// as the reader pastes it.
pub fn recovery_recipe() -> String {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/foxglove.md"
    ))
    .unwrap();
    let after = doc
        .split_once("<!-- recovery-recipe -->")
        .expect("docs/foxglove.md has the recovery recipe")
        .1;
    let code = after.split_once("```python\n").unwrap().1;
    code.split_once("```").unwrap().0.to_string()
}

/// Run the recovery recipe in `dir` (where it opens `killed.mcap`); the ticks it recovered.
pub fn run_recovery_recipe(py: &str, dir: &std::path::Path) -> u64 {
    let o = Command::new(py)
        .args(["-c", &recovery_recipe()])
        .current_dir(dir)
        .output()
        .expect("run python");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "recipe failed: {out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let line = out.lines().last().unwrap_or_default();
    line.strip_suffix(" ticks recovered")
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("recipe printed {out:?}"))
}
