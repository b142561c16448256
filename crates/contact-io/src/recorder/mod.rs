//! The recorder: every run to an MCAP file, written off the control thread.
//!
//! The loop hands each record to a wait-free single-producer ring ([`rtrb`], preallocated and
//! pre-faulted): a push is one copy of the record into its slot and one atomic store, no lock,
//! no system call, no wake-up. The counters the loop reads on every tick (`failed`) and writes
//! (`dropped`) sit on cache lines of their own, apart from the ones the writer updates, so a
//! tick does not pull a line back from the writer's CPU. The writer thread
//! drains the ring on its own period ([`RecorderOptions::drain_every`]), encodes JSON, writes
//! zstd chunks and flushes every [`RecorderOptions::flush_every`], ending the chunk, so a killed
//! process leaves a file readable up to the last flush. A loop paced by a clock never waits: a
//! full ring counts the record as dropped, reported in the diagnostics, in the run summary and
//! in the file. A loop not paced by a clock waits for room instead, and drops nothing.
//!
//! Log times are wall-clock: the Unix time of the run's start plus the tick time, so Foxglove
//! shows the real date; the run time stays the `t` field.

pub mod schema;
mod writer;

use crate::diagnostics::Diagnostics;
use contact_core::controller::ModeEvent;
use contact_core::sim::TickRecord;
use std::collections::BTreeMap;
use std::fmt;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

/// One tick for `/contact/state`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateMsg {
    /// The tick.
    pub record: TickRecord<f64>,
    /// Is `record.truth` real (simulation) or a placeholder?
    pub has_truth: bool,
}

/// What crosses the ring: plain `Copy` data, no allocation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Msg {
    State(StateMsg),
    Event { t: f64, event: ModeEvent },
    Diagnostics(Diagnostics),
}

/// Recorder settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecorderOptions {
    /// Ring length, records (default 16384: 16 s at 1 kHz of writer stall).
    pub queue: usize,
    /// The writer drains the ring this often (default 5 ms).
    pub drain_every: Duration,
    /// Flush period (ends the current chunk; default 200 ms).
    pub flush_every: Duration,
    /// zstd level (default 3).
    pub zstd_level: u32,
    /// Pin the writer thread to this CPU (`None`: any CPU). A real-time loop pinned to one CPU
    /// puts its writer on another, so the writer's system calls and page faults (it encodes,
    /// compresses and writes files) never hold the control CPU.
    pub writer_cpu: Option<usize>,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        Self {
            queue: 16384,
            drain_every: Duration::from_millis(5),
            flush_every: Duration::from_millis(200),
            zstd_level: 3,
            writer_cpu: None,
        }
    }
}

/// A recording error.
#[derive(Debug)]
#[non_exhaustive]
pub enum RecordError {
    /// The file could not be created.
    Create {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Writing failed (disk full, device gone, ...).
    Write(String),
    /// The writer thread could not be pinned to [`RecorderOptions::writer_cpu`].
    WriterCpu {
        /// The CPU asked for.
        cpu: usize,
        /// The OS error (`None`: no such CPU).
        source: Option<std::io::Error>,
    },
}

impl fmt::Display for RecordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordError::Create { path, source } => {
                write!(f, "cannot create recording {}: {source}", path.display())
            }
            RecordError::Write(e) => write!(f, "recording failed: {e}"),
            RecordError::WriterCpu { cpu, source } => match source {
                Some(e) => write!(
                    f,
                    "cannot pin the recorder's writer thread to CPU {cpu}: {e}"
                ),
                None => write!(
                    f,
                    "cannot pin the recorder's writer thread to CPU {cpu}: no such CPU"
                ),
            },
        }
    }
}

impl std::error::Error for RecordError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            RecordError::Create { source, .. } => Some(source),
            RecordError::WriterCpu {
                source: Some(e), ..
            } => Some(e),
            RecordError::Write(_) | RecordError::WriterCpu { .. } => None,
        }
    }
}

impl From<mcap::McapError> for RecordError {
    fn from(e: mcap::McapError) -> Self {
        // Keep the cause chain ("...: disk full"): mcap's own message names only the stage.
        let mut text = e.to_string();
        let mut source = std::error::Error::source(&e);
        while let Some(s) = source {
            text.push_str(": ");
            text.push_str(&s.to_string());
            source = s.source();
        }
        RecordError::Write(text)
    }
}

/// A value on cache lines of its own (128 bytes: x86 prefetches lines in pairs).
#[derive(Debug, Default)]
#[repr(align(128))]
pub(crate) struct Padded<T>(T);

impl<T> std::ops::Deref for Padded<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

/// Counters shared between the loop, the writer thread and any monitor. The loop reads
/// `failed` every tick and writes `dropped` only on a drop; the writer writes `written` and
/// `flushed` every drain: on separate lines, the writer's stores never invalidate the line
/// the loop reads.
#[derive(Debug, Default)]
pub(crate) struct Shared {
    dropped: Padded<AtomicU64>,
    failed: Padded<AtomicBool>,
    written: Padded<AtomicU64>,
    flushed: AtomicU64,
    /// Unix time of the run's start, ns: the log times' origin.
    epoch_ns: AtomicU64,
    error: Mutex<Option<String>>,
}

fn unix_now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

/// A live view of a recorder's progress (for monitors and tests).
#[derive(Clone, Debug)]
pub struct RecorderMonitor(Arc<Shared>);

impl RecorderMonitor {
    /// Messages written so far (all channels).
    pub fn written(&self) -> u64 {
        self.0.written.load(Ordering::Acquire)
    }
    /// Messages on disk as of the last flush.
    pub fn flushed(&self) -> u64 {
        self.0.flushed.load(Ordering::Acquire)
    }
    /// Records dropped because the ring was full.
    pub fn dropped(&self) -> u64 {
        self.0.dropped.load(Ordering::Acquire)
    }
    /// Has writing failed?
    pub fn failed(&self) -> bool {
        self.0.failed.load(Ordering::Acquire)
    }
}

/// What the recorder did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecorderSummary {
    /// The file, when recording to a path.
    pub path: Option<PathBuf>,
    /// Messages written (all channels).
    pub written: u64,
    /// Records dropped because the ring was full.(or writing had failed).
    pub dropped: u64,
    /// The write error, if writing failed.
    pub error: Option<String>,
}

/// Receives every message the writer thread writes: its topic, JSON payload and log time (Unix
/// ns). Runs on the writer thread, never on the control thread (the live view is one).
pub type Tap = Box<dyn FnMut(&str, &[u8], u64) + Send>;

/// An MCAP recording in progress.
pub struct Recorder {
    tx: Option<rtrb::Producer<Msg>>,
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    path: Option<PathBuf>,
}

impl fmt::Debug for Recorder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .finish()
    }
}

/// A message as large as a slot (its largest variant), written into slots that are then
/// popped at once ([`prefault`]) or never committed ([`Recorder::prepare`]): every line of the
/// slot is touched, and the writer never encodes it.
#[inline]
fn filler() -> Msg {
    Msg::Diagnostics(Diagnostics {
        tick: 0,
        t: 0.0,
        kind: crate::diagnostics::DiagnosticsKind::Periodic,
        timing: Default::default(),
        dropped: 0,
        dropped_events: 0,
        realtime: Default::default(),
        end: None,
        stop_error: None,
    })
}

/// Write every slot of the ring once (popped again at once, before the writer starts), so its
/// pages are mapped before the first tick: a tick's push never takes a page fault, locked
/// memory or not.
fn prefault(tx: &mut rtrb::Producer<Msg>, rx: &mut rtrb::Consumer<Msg>) {
    while tx.push(filler()).is_ok() {}
    while rx.pop().is_ok() {}
}

/// Pin the calling thread to `cpu`.
fn pin_to(cpu: usize) -> Result<(), RecordError> {
    use rustix::thread::{sched_setaffinity, CpuSet};
    if cpu >= CpuSet::MAX_CPU {
        return Err(RecordError::WriterCpu { cpu, source: None });
    }
    let mut set = CpuSet::new();
    set.set(cpu);
    sched_setaffinity(None, &set).map_err(|e| RecordError::WriterCpu {
        cpu,
        source: Some(e.into()),
    })
}

/// The run-level metadata every recording carries, plus caller-supplied entries.
pub fn run_metadata(dt: f64, extra: &[(&str, String)]) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("crate".into(), "contact-io".into());
    m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    m.insert("dt".into(), format!("{dt:?}"));
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    m.insert("started_unix_ns".into(), now.to_string());
    for (k, v) in extra {
        m.insert((*k).into(), v.clone());
    }
    m
}

impl Recorder {
    /// Create `path` and start recording. `config_json` (see [`crate::config_json`]) and `run`
    /// (see [`run_metadata`]) are written as metadata before any message. Fails before the run
    /// if the file cannot be created.
    pub fn create(
        path: &Path,
        config_json: &str,
        run: &BTreeMap<String, String>,
        options: RecorderOptions,
    ) -> Result<Self, RecordError> {
        Self::create_with_tap(path, config_json, run, options, None)
    }

    /// [`Recorder::create`], handing every message written to `tap` as well.
    pub fn create_with_tap(
        path: &Path,
        config_json: &str,
        run: &BTreeMap<String, String>,
        options: RecorderOptions,
        tap: Option<Tap>,
    ) -> Result<Self, RecordError> {
        let file = std::fs::File::create(path).map_err(|source| RecordError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        let mut r = Self::from_writer_with_tap(
            std::io::BufWriter::new(file),
            config_json,
            run,
            options,
            tap,
        )?;
        r.path = Some(path.to_path_buf());
        Ok(r)
    }

    /// Record into any seekable writer (tests inject failing writers here).
    pub fn from_writer<W: Write + Seek + Send + 'static>(
        w: W,
        config_json: &str,
        run: &BTreeMap<String, String>,
        options: RecorderOptions,
    ) -> Result<Self, RecordError> {
        Self::from_writer_with_tap(w, config_json, run, options, None)
    }

    /// [`Recorder::from_writer`] with a [`Tap`].
    pub fn from_writer_with_tap<W: Write + Seek + Send + 'static>(
        w: W,
        config_json: &str,
        run: &BTreeMap<String, String>,
        options: RecorderOptions,
        tap: Option<Tap>,
    ) -> Result<Self, RecordError> {
        let mcap = writer::open(w, config_json, run, options)?;
        let (mut tx, mut rx) = rtrb::RingBuffer::new(options.queue.max(1));
        prefault(&mut tx, &mut rx);
        let shared = Arc::new(Shared::default());
        shared.epoch_ns.store(unix_now_ns(), Ordering::Release);
        let s = Arc::clone(&shared);
        let (pinned_tx, pinned) = std::sync::mpsc::sync_channel(1);
        let thread = std::thread::Builder::new()
            .name("contact-recorder".into())
            .spawn(move || {
                let pin = options.writer_cpu.map_or(Ok(()), pin_to);
                let ok = pin.is_ok();
                let _ = pinned_tx.send(pin);
                if ok {
                    writer::run(mcap, rx, &s, &options, tap);
                }
            })
            .map_err(|e| RecordError::Write(e.to_string()))?;
        if let Ok(Err(e)) = pinned.recv() {
            let _ = thread.join();
            return Err(e);
        }
        Ok(Self {
            tx: Some(tx),
            shared,
            thread: Some(thread),
            path: None,
        })
    }

    /// A handle on the progress counters.
    pub fn monitor(&self) -> RecorderMonitor {
        RecorderMonitor(Arc::clone(&self.shared))
    }

    /// Set the log times' origin to now (the runner calls it just before the first tick).
    pub fn mark_start(&self) {
        self.shared.epoch_ns.store(unix_now_ns(), Ordering::Release);
    }

    /// Unix time of the log times' origin, ns.
    pub fn epoch_ns(&self) -> u64 {
        self.shared.epoch_ns.load(Ordering::Acquire)
    }

    /// Push a record without waiting (wait-free); a full ring (or a failed writer) counts it as
    /// dropped.
    #[inline]
    pub(crate) fn try_record(&mut self, msg: Msg) -> bool {
        let sent = !self.failed() && self.tx.as_mut().is_some_and(|tx| tx.push(msg).is_ok());
        if !sent {
            self.shared.dropped.fetch_add(1, Ordering::Relaxed);
        }
        sent
    }

    /// Push a record, waiting for room while the ring is full (a loop not paced by a clock
    /// must lose nothing); only a failed writer drops it.
    pub(crate) fn record_waiting(&mut self, mut msg: Msg) -> bool {
        loop {
            if self.failed() {
                break;
            }
            let Some(tx) = self.tx.as_mut() else { break };
            match tx.push(msg) {
                Ok(()) => return true,
                Err(rtrb::PushError::Full(m)) => {
                    msg = m;
                    std::thread::sleep(Duration::from_micros(200));
                }
            }
        }
        self.shared.dropped.fetch_add(1, Ordering::Relaxed);
        false
    }

    /// Touch what the next push writes (its slot in the ring, the ring's write index, the
    /// `failed` flag), without pushing anything: call it off the deadline (the runner does, in
    /// the pacing spin before each release), so the push in the tick finds its cache lines and
    /// page mappings warm instead of refetching them after the pacing sleep. Wait-free, no
    /// system call.
    #[inline]
    pub fn prepare(&mut self) {
        std::hint::black_box(self.failed());
        if let Some(Ok(mut chunk)) = self.tx.as_mut().map(|tx| tx.write_chunk_uninit(1)) {
            let (slot, _) = chunk.as_mut_slices();
            if let Some(slot) = slot.first_mut() {
                // Overwritten by the next push; never committed, so never read.
                slot.write(filler());
            }
            // Committing nothing stores the ring's write index unchanged: its cache line comes
            // to this CPU now (the writer reads it every drain), not in the push.
            chunk.fill_from_iter(std::iter::empty());
        }
    }

    /// Push one `/contact/state` record without waiting, as a clock-paced runner does every
    /// tick; `false` when it was dropped (full ring or failed writer). For loops other than
    /// [`crate::Runner`] and for the benches.
    #[inline]
    pub fn record_state(&mut self, state: StateMsg) -> bool {
        self.try_record(Msg::State(state))
    }

    /// Records dropped so far.
    #[inline]
    pub fn dropped(&self) -> u64 {
        self.shared.dropped.load(Ordering::Relaxed)
    }

    /// Has writing failed?
    #[inline]
    pub fn failed(&self) -> bool {
        self.shared.failed.load(Ordering::Acquire)
    }

    /// Push `last` (waiting for room: the loop is over), then finish the file (summary,
    /// footer) and join the writer thread.
    pub(crate) fn finish_with(mut self, last: Option<Msg>) -> RecorderSummary {
        if let Some(m) = last {
            self.record_waiting(m);
        }
        self.close()
    }

    /// Finish the file and join the writer thread.
    pub fn finish(self) -> RecorderSummary {
        self.finish_with(None)
    }

    fn close(&mut self) -> RecorderSummary {
        self.tx = None; // hang up: the writer drains the ring, then finishes
        if let Some(t) = self.thread.take() {
            if t.join().is_err() {
                self.shared.failed.store(true, Ordering::Release);
                *self.shared.error.lock().unwrap_or_else(|e| e.into_inner()) =
                    Some("recorder thread panicked".into());
            }
        }
        RecorderSummary {
            path: self.path.clone(),
            written: self.shared.written.load(Ordering::Acquire),
            dropped: self.shared.dropped.load(Ordering::Acquire),
            error: self
                .shared
                .error
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .clone(),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.thread.is_some() {
            self.close();
        }
    }
}
