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

mod file;
pub mod schema;
mod writer;

pub use mcap::Compression;

use crate::diagnostics::Diagnostics;
use contact_core::controller::ModeEvent;
use contact_core::sim::TickRecord;
use file::Counted;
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

/// How the writer thread writes: the plain settings of [`RecorderOptions`], copied into the
/// thread.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Settings {
    pub(crate) queue: usize,
    pub(crate) drain_every: Duration,
    pub(crate) flush_every: Duration,
    pub(crate) compression: Option<Compression>,
    pub(crate) compression_level: u32,
    pub(crate) chunk_size: Option<u64>,
    pub(crate) writer_cpu: Option<usize>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            queue: 16384,
            drain_every: Duration::from_millis(5),
            flush_every: Duration::from_secs(1),
            compression: Some(Compression::Zstd),
            compression_level: 3,
            chunk_size: Some(DEFAULT_CHUNK_SIZE),
            writer_cpu: None,
        }
    }
}

/// The largest chunk before the writer starts a new one, bytes (default of
/// [`RecorderOptions::chunk_size`]); a flush ends the chunk sooner.
pub const DEFAULT_CHUNK_SIZE: u64 = 768 * 1024;

/// Heap bytes the MCAP writer keeps for each chunk until the file is finished: the chunk's
/// entry of the summary's chunk index (`mcap::records::ChunkIndex`, 104 bytes in a vector),
/// its map of message index offsets (one 128-byte node) and its compression name (4 bytes).
/// The summary written at the end needs them, so a recording's heap grows by this much per
/// chunk, whatever the chunk holds, and by nothing else; a chunk ends at every flush
/// ([`RecorderOptions::flush_every`]) or at [`RecorderOptions::chunk_size`], whichever comes
/// first. The allocator adds its own rounding and headers to the resident figure (with glibc,
/// 280 bytes), and the vector grows by doubling. Checked by the writer's tests.
pub const INDEX_HEAP_BYTES_PER_CHUNK: u64 = 236;

/// How a recording is made, built as `mcap`'s `WriteOptions` is: start from
/// [`RecorderOptions::new`] with the run's configuration, change what differs from the
/// defaults, and end with [`RecorderOptions::create`] (a file) or
/// [`RecorderOptions::create_writer`] (any seekable writer).
///
/// ```no_run
/// use contact_io::recorder::{run_metadata, Compression, RecorderOptions};
/// let config = contact_core::scenario::paper::<f64>(
///     contact_core::scenario::Surface::Steel,
///     contact_core::controller::Feedback::AccelVelocity,
/// );
/// let recorder = RecorderOptions::new(contact_io::config_json(&config))
///     .run_metadata(run_metadata(config.dt, &[]))
///     .compression(Some(Compression::Lz4))
///     .writer_cpu(Some(1))
///     .create("run.mcap")?;
/// # Ok::<(), contact_io::recorder::RecordError>(())
/// ```
pub struct RecorderOptions {
    settings: Settings,
    config_json: String,
    run: BTreeMap<String, String>,
    tap: Option<Tap>,
}

impl fmt::Debug for RecorderOptions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RecorderOptions")
            .field("settings", &self.settings)
            .field("config_json", &self.config_json.len())
            .field("run", &self.run)
            .field("tap", &self.tap.is_some())
            .finish()
    }
}

impl RecorderOptions {
    /// Options for a recording of the run configured by `config_json` (see
    /// [`crate::config_json`]), written as metadata before any message; every other setting at
    /// its default.
    pub fn new(config_json: impl Into<String>) -> Self {
        Self {
            settings: Settings::default(),
            config_json: config_json.into(),
            run: BTreeMap::new(),
            tap: None,
        }
    }

    /// The run metadata (see [`run_metadata`]), written before any message (default: none).
    pub fn run_metadata(mut self, run: BTreeMap<String, String>) -> Self {
        self.run = run;
        self
    }

    /// Hand every message written to `tap` as well (default: none).
    pub fn tap(mut self, tap: Option<Tap>) -> Self {
        self.tap = tap;
        self
    }

    /// Ring length, records (default 16384: 16 s at 1 kHz of writer stall).
    pub fn queue(mut self, records: usize) -> Self {
        self.settings.queue = records;
        self
    }

    /// The writer drains the ring this often (default 5 ms).
    pub fn drain_every(mut self, period: Duration) -> Self {
        self.settings.drain_every = period;
        self
    }

    /// Flush period: ends the current chunk, so a killed process leaves a file readable up to
    /// the last flush (default 1 s). Every chunk costs [`INDEX_HEAP_BYTES_PER_CHUNK`] of memory
    /// until the file is finished, so this period sets how fast a long recording's memory
    /// grows: at the default, 60 chunks a minute, about 20 KiB (a 200 ms flush would be five
    /// times that).
    pub fn flush_every(mut self, period: Duration) -> Self {
        self.settings.flush_every = period;
        self
    }

    /// Chunk compression (default zstd; `None`: uncompressed). Every compression the MCAP
    /// specification names (zstd, lz4) is written and read.
    pub fn compression(mut self, compression: Option<Compression>) -> Self {
        self.settings.compression = compression;
        self
    }

    /// Compression level (default 3; 0 is the compressor's own default).
    pub fn compression_level(mut self, level: u32) -> Self {
        self.settings.compression_level = level;
        self
    }

    /// The largest chunk, bytes, before a new one starts (default [`DEFAULT_CHUNK_SIZE`];
    /// `None`: a chunk ends only at a flush).
    pub fn chunk_size(mut self, bytes: Option<u64>) -> Self {
        self.settings.chunk_size = bytes;
        self
    }

    /// Pin the writer thread to this CPU (default `None`: any CPU). A real-time loop pinned to
    /// one CPU puts its writer on another, so the writer's system calls and page faults (it
    /// encodes, compresses and writes files) never hold the control CPU.
    pub fn writer_cpu(mut self, cpu: Option<usize>) -> Self {
        self.settings.writer_cpu = cpu;
        self
    }

    /// Start recording to `path` (see [`Recorder`] for when the file takes the path's place).
    /// Fails before the run, leaving `path` as it was, if the file cannot be created, another
    /// recorder is writing `path`, or the writer thread cannot start where asked.
    pub fn create(self, path: impl AsRef<Path>) -> Result<Recorder, RecordError> {
        let path = path.as_ref();
        let (target, file) = file::Target::open(path)?;
        let bytes = Arc::new(AtomicU64::new(0));
        let w = std::io::BufWriter::new(Counted::new(file, Arc::clone(&bytes)));
        let mut r = self.start(w, Some(target), bytes)?;
        r.path = Some(path.to_path_buf());
        Ok(r)
    }

    /// Start recording into any seekable writer (tests inject failing writers here).
    pub fn create_writer<W: Write + Seek + Send + 'static>(
        self,
        w: W,
    ) -> Result<Recorder, RecordError> {
        let bytes = Arc::new(AtomicU64::new(0));
        self.start(Counted::new(w, Arc::clone(&bytes)), None, bytes)
    }

    fn start<W: Write + Seek + Send + 'static>(
        self,
        w: W,
        target: Option<file::Target>,
        bytes: Arc<AtomicU64>,
    ) -> Result<Recorder, RecordError> {
        let Self {
            settings,
            config_json,
            run,
            tap,
        } = self;
        let mcap = writer::open(w, &config_json, &run, &settings)?;
        let shared = Arc::new(Shared {
            bytes,
            ..Shared::default()
        });
        let (mut tx, mut rx) = rtrb::RingBuffer::new(settings.queue.max(1));
        prefault(&mut tx, &mut rx);
        shared.epoch_ns.store(unix_now_ns(), Ordering::Release);
        let s = Arc::clone(&shared);
        let (pinned_tx, pinned) = std::sync::mpsc::sync_channel(1);
        let thread = std::thread::Builder::new()
            .name("contact-recorder".into())
            .spawn(move || {
                let pin = settings.writer_cpu.map_or(Ok(()), pin_to);
                let ok = pin.is_ok();
                let _ = pinned_tx.send(pin);
                if ok {
                    writer::run(mcap, target, rx, &s, &settings, tap);
                }
            })
            .map_err(|e| RecordError::Write(e.to_string()))?;
        if let Ok(Err(e)) = pinned.recv() {
            let _ = thread.join();
            return Err(e);
        }
        Ok(Recorder {
            tx: Some(tx),
            shared,
            thread: Some(thread),
            path: None,
        })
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
    /// Another recorder (this process or another) is writing the path.
    Busy {
        /// The path.
        path: PathBuf,
    },
    /// The recording failed while the run went on: what reached the file is a readable prefix
    /// of the run, not all of it (see [`RecorderSummary::check`]).
    Incomplete {
        /// The file (`None`: recording into a writer).
        path: Option<PathBuf>,
        /// The write error.
        error: String,
        /// Messages in the file as of its last flush.
        flushed: u64,
        /// Messages handed to the writer (all channels).
        written: u64,
        /// Bytes the file (or writer) accepted.
        bytes: u64,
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
            RecordError::Busy { path } => write!(
                f,
                "cannot record to {}: another recorder is writing it",
                path.display()
            ),
            RecordError::Incomplete {
                path,
                error,
                flushed,
                written,
                bytes,
            } => {
                let file = path
                    .as_ref()
                    .map_or_else(|| "the writer".into(), |p| p.display().to_string());
                write!(
                    f,
                    "recording to {file} failed: {error}; {flushed} of {written} messages \
                     ({bytes} bytes) reached it"
                )
            }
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
            RecordError::Write(_)
            | RecordError::WriterCpu { .. }
            | RecordError::Busy { .. }
            | RecordError::Incomplete { .. } => None,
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
    /// Chunks in the file, set when it is finished.
    chunks: AtomicU64,
    /// Bytes the file (or writer) accepted.
    bytes: Arc<AtomicU64>,
    /// Finished, not dropped: an empty recording is kept too.
    keep: AtomicBool,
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
    /// Bytes the file (or writer) accepted so far.
    pub fn bytes(&self) -> u64 {
        self.0.bytes.load(Ordering::Acquire)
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
    /// Records dropped because the ring was full (or writing had failed).
    pub dropped: u64,
    /// Messages in the file as of its last flush (all of `written` when it finished).
    pub flushed: u64,
    /// Bytes the file (or writer) accepted.
    pub bytes: u64,
    /// Chunks in the finished file (0 when it was not finished): the writer kept
    /// [`INDEX_HEAP_BYTES_PER_CHUNK`] bytes for each until the end.
    pub chunks: u64,
    /// The write error, if writing failed.
    pub error: Option<String>,
}

impl RecorderSummary {
    /// `Err` when writing failed, naming the file, the error and how much reached the file: a
    /// program that records ends with it, so a failed recording is never reported as made.
    pub fn check(&self) -> Result<(), RecordError> {
        match &self.error {
            None => Ok(()),
            Some(error) => Err(RecordError::Incomplete {
                path: self.path.clone(),
                error: error.clone(),
                flushed: self.flushed,
                written: self.written,
                bytes: self.bytes,
            }),
        }
    }
}

/// Receives every message the writer thread writes: its topic, JSON payload and log time (Unix
/// ns). Runs on the writer thread, never on the control thread (the live view is one).
pub type Tap = Box<dyn FnMut(&str, &[u8], u64) + Send>;

/// An MCAP recording in progress, made by [`RecorderOptions`].
///
/// A recording to a path is written under a temporary sibling name and takes the path's
/// place when its first message is written (or when it is finished with none), so a run that
/// fails to start ([`Recorder::abandon`], or a drop) leaves the path's file untouched. While it
/// runs, the path is locked: a second recorder on it gets [`RecordError::Busy`].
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

/// A periodic diagnostics message at `tick`, time `t` (s), with nothing to report: a message as
/// large as a slot (its largest variant). At tick 0 it is written into slots that are then
/// popped at once ([`prefault`]) or never committed ([`Recorder::prepare`]), so every line of
/// the slot is touched and the writer never encodes it; the writer's tests encode it as a
/// chunk's diagnostics.
#[inline]
fn filler(tick: u64, t: f64) -> Msg {
    Msg::Diagnostics(Diagnostics {
        tick,
        t,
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
    while tx.push(filler(0, 0.0)).is_ok() {}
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
                slot.write(filler(0, 0.0));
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
        self.shared.keep.store(true, Ordering::Release);
        self.close()
    }

    /// Finish the file (in the path's place, even with no message) and join the writer
    /// thread. See [`RecorderSummary::check`] for whether it all reached the file.
    pub fn finish(self) -> RecorderSummary {
        self.finish_with(None)
    }

    /// End a recording whose run never started: with no message written, the path keeps what
    /// it had (dropping the recorder does the same).
    pub fn abandon(mut self) {
        self.close();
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
            flushed: self.shared.flushed.load(Ordering::Acquire),
            bytes: self.shared.bytes.load(Ordering::Acquire),
            chunks: self.shared.chunks.load(Ordering::Acquire),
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
