//! Reads a recording back into the per-tick records the run produced, bit for bit (see the
//! number convention in [`crate::recorder::schema`]).
//!
//! Nothing is taken on trust: every chunk's CRC is checked before any of its messages is used,
//! and the data and summary section CRCs when the file has them. Reading stops at the first
//! record that is cut short or damaged, so what comes back is always a prefix of the recorded
//! run: every complete chunk before the damage, never a message of a damaged chunk.
//! A file whose CRCs all check must still agree with itself (see [`checks`]: consecutive
//! ticks whose times are their ticks', one channel per topic, each metadata record once and
//! agreeing, the summary's statistics, the diagnostics' counts); where it does not, the ticks
//! read stop before the first inconsistent one. [`RecordedRun::complete`] is true only for a
//! whole, undamaged, consistent file, and [`RecordedRun::damage`] says what is wrong and where
//! otherwise. A file that is not an MCAP recording of this crate (no header, no configuration,
//! not a regular file, a message that does not follow the schema, a chunk compressed in a way
//! MCAP does not define) is an error. Chunks compressed with zstd or lz4, or not at all, read
//! alike.

use crate::diagnostics::{Quantiles, Timing};
use crate::recorder::schema::{
    metadata_crc, parse_number, CONFIG_METADATA, DIAGNOSTICS_TOPIC, EVENTS_TOPIC, METADATA_CRC,
    MODE, MODE_NAME, RUN_METADATA, SATURATED, STATE_NUMBERS, STATE_TOPIC, TICK, TRUTH_IN_CONTACT,
    TRUTH_NUMBERS,
};
use contact_core::controller::Measurement;
use contact_core::controller::{Cause, Mode, ModeEvent, Output, Terms};
use contact_core::sim::{TickRecord, Truth};
use mcap::records::Record;
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

mod checks;

/// Why a recording could not be read.
#[derive(Debug)]
#[non_exhaustive]
pub enum ReadError {
    /// The file could not be opened or read.
    Io {
        /// The path.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not a regular file (a FIFO, a device such as `/dev/zero`, a directory): a recording is
    /// a file, and reading anything else could block or never end.
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is instead.
        kind: &'static str,
    },
    /// Not an MCAP file, or damaged before its first record.
    Mcap(String),
    /// An MCAP file, but not a recording of this crate (no `contact_rs.config` metadata).
    NotARecording(String),
    /// A message that does not follow this crate's schema.
    Schema {
        /// The topic.
        topic: String,
        /// What is wrong.
        detail: String,
    },
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ReadError::Io { path, source } => write!(f, "cannot read {}: {source}", path.display()),
            ReadError::NotAFile { path, kind } => write!(
                f,
                "cannot read {}: it is {kind}, not a regular file",
                path.display()
            ),
            ReadError::Mcap(e) => write!(f, "not a readable MCAP file: {e}"),
            ReadError::NotARecording(e) => write!(f, "not a contact_rs recording: {e}"),
            ReadError::Schema { topic, detail } => write!(f, "bad message on {topic}: {detail}"),
        }
    }
}

impl std::error::Error for ReadError {}

/// A mode event as recorded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedEvent {
    /// Time, s.
    pub t: f64,
    /// The event.
    pub event: ModeEvent,
}

/// A diagnostics message as recorded.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedDiagnostics {
    /// Tick.
    pub tick: u64,
    /// Time, s.
    pub t: f64,
    /// `periodic`, `fault` or `final`.
    pub kind: String,
    /// Timing figures.
    pub timing: Timing,
    /// Records dropped so far.
    pub dropped: u64,
    /// How the run ended (fault and final messages).
    pub end_reason: Option<String>,
    /// The end reason in words.
    pub end_detail: Option<String>,
}

/// A recorded run.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordedRun {
    /// One record per tick (mode events merged back in; truth NaN when it was not recorded).
    pub ticks: Vec<TickRecord<f64>>,
    /// Was ground truth recorded?
    pub has_truth: bool,
    /// The mode events.
    pub events: Vec<RecordedEvent>,
    /// The diagnostics messages.
    pub diagnostics: Vec<RecordedDiagnostics>,
    /// The configuration JSON (`contact_rs.config` metadata).
    pub config_json: Option<String>,
    /// The run metadata (`contact_rs.run`: crate version, dt, start time); empty when it was
    /// damaged.
    pub metadata: BTreeMap<String, String>,
    /// True for a whole file whose every CRC checked, that agrees with itself and that lost
    /// no record; false when it was cut short (a killed process, a full disk), damaged,
    /// inconsistent, or when the run dropped records (see `dropped_records`).
    pub complete: bool,
    /// Records the run dropped before they reached the file (a clock-paced run whose
    /// recorder ring was full), from the last diagnostics message.
    pub dropped_records: u64,
    /// What is wrong with the file (`None` for a whole, undamaged, consistent file): it ends
    /// inside a record, the first damaged record and its byte offset (a chunk, or a metadata
    /// record failing its CRC, which is then not used), or the first inconsistency and the
    /// message it is in.
    pub damage: Option<String>,
}

impl RecordedRun {
    /// The configuration the run was made with, read back from the recording (see
    /// [`crate::config::from_json`]): running it again replays the recorded ticks bit for bit.
    pub fn config(&self) -> Result<contact_core::sim::SimConfig<f64>, crate::config::ConfigError> {
        match &self.config_json {
            Some(json) => crate::config::from_json(json),
            None => Err(crate::config::ConfigError {
                missing: vec!["contact_rs.config".into()],
                ..Default::default()
            }),
        }
    }
}

fn schema_err(topic: &str, detail: impl Into<String>) -> ReadError {
    ReadError::Schema {
        topic: topic.into(),
        detail: detail.into(),
    }
}

/// A recorded number. Recordings made before the number convention wrote `null` for any
/// non-finite value; that reads as NaN.
fn f(v: &Value, key: &str, topic: &str) -> Result<f64, ReadError> {
    match v.get(key) {
        Some(Value::Null) => Ok(f64::NAN),
        Some(x) => parse_number(x)
            .ok_or_else(|| schema_err(topic, format!("`{key}` is not a number: {x}"))),
        None => Err(schema_err(topic, format!("missing number `{key}`"))),
    }
}

fn u(v: &Value, key: &str, topic: &str) -> Result<u64, ReadError> {
    v.get(key)
        .and_then(Value::as_u64)
        .ok_or_else(|| schema_err(topic, format!("missing integer `{key}`")))
}

fn mode(code: u64, topic: &str) -> Result<Mode, ReadError> {
    u8::try_from(code)
        .ok()
        .and_then(Mode::from_code)
        .ok_or_else(|| schema_err(topic, format!("unknown mode code {code}")))
}

/// The mode under `key`; its name under `name_key`, when present, must be the same mode's.
fn named_mode(v: &Value, key: &str, name_key: &str, topic: &str) -> Result<Mode, ReadError> {
    let m = mode(u(v, key, topic)?, topic)?;
    match v.get(name_key) {
        None => Ok(m),
        Some(Value::String(n)) if n == m.name() => Ok(m),
        Some(x) => Err(schema_err(
            topic,
            format!(
                "`{name_key}` {x} contradicts `{key}` {} ({})",
                m.code(),
                m.name()
            ),
        )),
    }
}

fn cause(name: &str) -> Option<Cause> {
    Cause::from_name(name)
}

/// A record with every number NaN, to be filled from the tables.
fn blank(tick: u64, mode: Mode, saturated: bool, in_contact: bool) -> TickRecord<f64> {
    let nan = f64::NAN;
    TickRecord {
        tick,
        t: nan,
        measurement: Measurement {
            position: nan,
            velocity: nan,
            acceleration: nan,
            force: nan,
        },
        force_desired: nan,
        disturbance: nan,
        output: Output {
            command: nan,
            mode,
            event: None,
            terms: Terms {
                u_f: nan,
                u_p: nan,
                u_v: nan,
                u_a: nan,
                theta_ref: nan,
                unsaturated: nan,
                saturated,
            },
        },
        truth: Truth {
            theta: nan,
            omega: nan,
            alpha: nan,
            x: nan,
            f_e: nan,
            tau_a: nan,
            in_contact,
        },
    }
}

fn state(v: &Value) -> Result<(TickRecord<f64>, bool), ReadError> {
    let t = STATE_TOPIC;
    let flag = |key: &str| match v.get(key) {
        None => Ok(None),
        Some(Value::Bool(b)) => Ok(Some(*b)),
        Some(x) => Err(schema_err(t, format!("`{key}` is not a boolean: {x}"))),
    };
    let in_contact = flag(TRUTH_IN_CONTACT)?;
    let saturated = flag(SATURATED)?.unwrap_or(false);
    let mut record = blank(
        u(v, TICK, t)?,
        named_mode(v, MODE, MODE_NAME, t)?,
        saturated,
        in_contact.unwrap_or(false),
    );
    for field in &STATE_NUMBERS {
        (field.set)(&mut record, f(v, field.name, t)?);
    }
    // Truth is written whole or not at all (a real rig has none: it stays NaN).
    if in_contact.is_some() {
        for field in &TRUTH_NUMBERS {
            (field.set)(&mut record, f(v, field.name, t)?);
        }
    }
    Ok((record, in_contact.is_some()))
}

fn event(v: &Value) -> Result<RecordedEvent, ReadError> {
    let t = EVENTS_TOPIC;
    let c = v.get("cause").and_then(Value::as_str).unwrap_or("");
    Ok(RecordedEvent {
        t: f(v, "t", t)?,
        event: ModeEvent {
            tick: u(v, "tick", t)?,
            from: named_mode(v, "from", "from_name", t)?,
            to: named_mode(v, "to", "to_name", t)?,
            cause: cause(c).ok_or_else(|| schema_err(t, format!("unknown cause `{c}`")))?,
        },
    })
}

/// An optional count: 0 when absent, refused when present as anything but a non-negative
/// integer (a negative, fractional or quoted count is not read as another number).
fn count(v: &Value, key: &str, topic: &str) -> Result<u64, ReadError> {
    match v.get(key) {
        None => Ok(0),
        Some(x) => x.as_u64().ok_or_else(|| {
            schema_err(topic, format!("`{key}` is not a non-negative integer: {x}"))
        }),
    }
}

fn count32(v: &Value, key: &str, topic: &str) -> Result<u32, ReadError> {
    u32::try_from(count(v, key, topic)?)
        .map_err(|_| schema_err(topic, format!("`{key}` is out of range: {}", v[key])))
}

fn quantiles(v: &Value, key: &str) -> Result<Quantiles, ReadError> {
    let t = DIAGNOSTICS_TOPIC;
    let q = match v.get(key) {
        None => return Ok(Quantiles::default()),
        Some(q) if q.is_object() => q,
        Some(x) => return Err(schema_err(t, format!("`{key}` is not an object: {x}"))),
    };
    Ok(Quantiles {
        count: count(q, "count", t)?,
        p50_ns: count(q, "p50_ns", t)?,
        p99_ns: count(q, "p99_ns", t)?,
        max_ns: count(q, "max_ns", t)?,
    })
}

/// An optional string: `None` when absent or null, refused when anything else.
fn text(v: &Value, key: &str, topic: &str) -> Result<Option<String>, ReadError> {
    match v.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(Value::String(s)) => Ok(Some(s.clone())),
        Some(x) => Err(schema_err(topic, format!("`{key}` is not a string: {x}"))),
    }
}

fn diagnostics(v: &Value) -> Result<RecordedDiagnostics, ReadError> {
    let t = DIAGNOSTICS_TOPIC;
    Ok(RecordedDiagnostics {
        tick: u(v, "tick", t)?,
        t: f(v, "t", t)?,
        kind: text(v, "kind", t)?.ok_or_else(|| schema_err(t, "missing `kind`"))?,
        timing: Timing {
            ticks: count(v, "ticks", t)?,
            deadline_misses: count(v, "deadline_misses", t)?,
            consecutive_misses: count32(v, "consecutive_misses", t)?,
            max_consecutive_misses: count32(v, "max_consecutive_misses", t)?,
            lost_periods: count(v, "lost_periods", t)?,
            late_commands: count(v, "late_commands", t)?,
            period_jitter: quantiles(v, "period_jitter")?,
            compute: quantiles(v, "compute")?,
        },
        // Required: a run that says nothing of its losses is not read as having none.
        dropped: v
            .get("dropped_records")
            .ok_or_else(|| schema_err(t, "missing integer `dropped_records`"))
            .and_then(|_| count(v, "dropped_records", t))?,
        end_reason: text(v, "end_reason", t)?,
        end_detail: text(v, "end_detail", t)?,
    })
}

/// What a path is when it is not a regular file.
fn file_kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Read a recording made by this crate (see the module docs for what is checked).
pub fn read_run(path: impl AsRef<Path>) -> Result<RecordedRun, ReadError> {
    let path = path.as_ref();
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    // Checked before opening: opening a FIFO blocks until a writer comes, and a device such as
    // /dev/zero never ends.
    let kind = std::fs::metadata(path).map_err(io)?.file_type();
    if !kind.is_file() {
        return Err(ReadError::NotAFile {
            path: path.to_path_buf(),
            kind: file_kind(kind),
        });
    }
    let bytes = std::fs::read(path).map_err(io)?;
    read_bytes(&bytes)
}

/// One message as the scan found it.
struct Message {
    channel: u16,
    topic: String,
    log_time: u64,
    data: Vec<u8>,
}

/// What the linear scan of a file found, up to its end or its first damage.
struct Scan {
    header: bool,
    footer: bool,
    damage: Option<String>,
    channels: BTreeMap<u16, String>,
    messages: Vec<Message>,
    config_json: Option<String>,
    metadata: BTreeMap<String, String>,
    /// Metadata records of the data section.
    metadata_records: u32,
    schemas: BTreeMap<u16, String>,
    statistics: Option<mcap::records::Statistics>,
}

impl Scan {
    /// Note damage (the first one found is the one reported).
    fn damage(&mut self, what: impl FnOnce() -> String) {
        self.damage.get_or_insert_with(what);
    }
}

/// The largest record (or decompressed chunk) read, bytes. The recorder's chunks are under
/// 1 MiB; a larger length is a damaged one, refused before anything is allocated for it.
pub const MAX_RECORD: usize = 256 << 20;

/// Walks every record with all CRC checks on, stopping at the first problem. A chunk whose
/// compression MCAP does not define cannot be read at all: an error, not damage.
fn scan(bytes: &[u8]) -> Result<Scan, ReadError> {
    let options = LinearReaderOptions::default()
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_check_finishes_after_end_magic(true)
        .with_record_length_limit(MAX_RECORD);
    let mut reader = LinearReader::new_with_options(options);
    let mut out = Scan {
        header: false,
        footer: false,
        damage: None,
        channels: BTreeMap::new(),
        messages: Vec::new(),
        config_json: None,
        metadata: BTreeMap::new(),
        metadata_records: 0,
        schemas: BTreeMap::new(),
        statistics: None,
    };
    let mut fed = 0usize;
    let at = |fed: usize| format!("at or before byte {fed} of {}", bytes.len());
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(bytes.len() - fed);
                reader.insert(n).copy_from_slice(&bytes[fed..fed + n]);
                reader.notify_read(n);
                fed += n;
                continue;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => (opcode, data),
            Err(mcap::McapError::UnexpectedEof) => {
                out.damage(|| format!("the file ends inside a record ({} bytes)", bytes.len()));
                break;
            }
            Err(mcap::McapError::UnsupportedCompression(name)) => {
                return Err(ReadError::Mcap(format!(
                    "a chunk is compressed with `{name}`, which MCAP does not define (it \
                     defines zstd and lz4, both read) ({})",
                    at(fed)
                )));
            }
            Err(e) => {
                out.damage(|| format!("{e} ({})", at(fed)));
                break;
            }
        };
        let record = match mcap::parse_record(opcode, data) {
            Ok(r) => r,
            Err(e) => {
                out.damage(|| format!("bad record, opcode 0x{opcode:02x}: {e} ({})", at(fed)));
                break;
            }
        };
        match record {
            Record::Header(_) => out.header = true,
            Record::Schema { header, .. } => {
                if let Some(old) = out.schemas.insert(header.id, header.name.clone()) {
                    if old != header.name {
                        out.damage(|| {
                            format!(
                                "schema {} is declared as `{old}` and as `{}` ({})",
                                header.id,
                                header.name,
                                at(fed)
                            )
                        });
                    }
                }
            }
            Record::Channel(c) => {
                let id = c.id;
                match out.channels.get(&id) {
                    Some(topic) if *topic != c.topic => {
                        let old = topic.clone();
                        out.damage(|| {
                            format!(
                                "channel {id} is declared on `{old}` and on `{}` ({})",
                                c.topic,
                                at(fed)
                            )
                        });
                    }
                    Some(_) => {}
                    None => {
                        let other = out
                            .channels
                            .iter()
                            .find(|(_, t)| **t == c.topic && OURS.contains(&t.as_str()))
                            .map(|(other, _)| *other);
                        if let Some(other) = other {
                            out.damage(|| {
                                format!(
                                    "a second channel on `{}` (channels {other} and {id}) ({})",
                                    c.topic,
                                    at(fed)
                                )
                            });
                        }
                        out.channels.insert(id, c.topic);
                    }
                }
            }
            Record::Message { header, data } => match out.channels.get(&header.channel_id) {
                Some(topic) => out.messages.push(Message {
                    channel: header.channel_id,
                    topic: topic.clone(),
                    log_time: header.log_time,
                    data: data.into_owned(),
                }),
                None => {
                    out.damage(|| {
                        format!(
                            "a message on undeclared channel {} ({})",
                            header.channel_id,
                            at(fed)
                        )
                    });
                    break;
                }
            },
            Record::Metadata(mut m) => {
                out.metadata_records += 1;
                if m.name != CONFIG_METADATA && m.name != RUN_METADATA {
                    continue;
                }
                // Files written before the metadata CRC have none to check.
                if let Some(saved) = m.metadata.remove(METADATA_CRC) {
                    if saved != metadata_crc(&m.metadata) {
                        // Not part of the trace: the messages are still read, but the file is
                        // not whole, and a damaged configuration is not used.
                        out.damage(|| format!("metadata `{}` fails its CRC ({})", m.name, at(fed)));
                        continue;
                    }
                }
                let repeated = if m.name == CONFIG_METADATA {
                    out.config_json.is_some()
                } else {
                    !out.metadata.is_empty()
                };
                if repeated {
                    // The first one stays the one used; a file holds each once.
                    out.damage(|| format!("metadata `{}` is repeated ({})", m.name, at(fed)));
                    continue;
                }
                if m.name == CONFIG_METADATA {
                    out.config_json = m.metadata.get("json").cloned();
                } else {
                    out.metadata = m.metadata;
                }
            }
            Record::Statistics(s) => {
                if out.statistics.is_some() {
                    out.damage(|| format!("a second statistics record ({})", at(fed)));
                }
                out.statistics = Some(s);
            }
            Record::Footer(_) => out.footer = true,
            Record::Unknown { opcode, .. } => {
                // This crate writes none: a damaged opcode (it would otherwise be skipped).
                out.damage(|| format!("unknown record opcode 0x{opcode:02x} ({})", at(fed)));
                break;
            }
            _ => {}
        }
    }
    if out.damage.is_none() && !out.footer {
        out.damage = Some("the file ends before its footer".into());
    }
    Ok(out)
}

/// The topics this crate writes.
const OURS: [&str; 3] = [STATE_TOPIC, EVENTS_TOPIC, DIAGNOSTICS_TOPIC];

/// Read a recording from memory (see the module docs for what is checked).
pub fn read_bytes(bytes: &[u8]) -> Result<RecordedRun, ReadError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(ReadError::Mcap(format!(
            "no MCAP magic at the start ({} bytes)",
            bytes.len()
        )));
    }
    let mut scan = scan(bytes)?;
    if !scan.header {
        return Err(ReadError::Mcap(format!(
            "no header record: {}",
            scan.damage.as_deref().unwrap_or("empty")
        )));
    }
    if scan.config_json.is_none() {
        return Err(ReadError::NotARecording(match &scan.damage {
            Some(d) => format!("no usable contact_rs.config metadata ({d})"),
            None => "no contact_rs.config metadata".into(),
        }));
    }
    checks::statistics(&mut scan);
    let mut run = RecordedRun {
        ticks: Vec::new(),
        has_truth: false,
        events: Vec::new(),
        diagnostics: Vec::new(),
        config_json: scan.config_json.take(),
        metadata: std::mem::take(&mut scan.metadata),
        complete: false,
        dropped_records: 0,
        damage: scan.damage.take(),
    };
    // The first channel of each of this crate's topics is the one read (a second is damage).
    let mut first = BTreeMap::new();
    for (id, topic) in &scan.channels {
        first.entry(topic.as_str()).or_insert(*id);
    }
    let mut truth = Vec::new();
    for m in &scan.messages {
        if first.get(m.topic.as_str()) != Some(&m.channel) {
            continue;
        }
        // Other topics are someone else's: not ours to parse.
        let topic = m.topic.as_str();
        let parse = || {
            serde_json::from_slice::<Value>(&m.data).map_err(|e| schema_err(topic, e.to_string()))
        };
        match topic {
            STATE_TOPIC => {
                let (r, has) = state(&parse()?)?;
                truth.push(has);
                run.ticks.push(r);
            }
            EVENTS_TOPIC => run.events.push(event(&parse()?)?),
            DIAGNOSTICS_TOPIC => run.diagnostics.push(diagnostics(&parse()?)?),
            _ => {}
        }
    }
    run.dropped_records = run.diagnostics.iter().map(|d| d.dropped).max().unwrap_or(0);
    checks::run(&mut run, &truth);
    // A run that dropped records is not a complete recording of it.
    run.complete = run.damage.is_none() && run.dropped_records == 0;
    // Merge events back into the records of their ticks (ticks are in order, so search).
    for e in &run.events {
        if let Ok(i) = run.ticks.binary_search_by_key(&e.event.tick, |r| r.tick) {
            run.ticks[i].output.event = Some(e.event);
        }
    }
    Ok(run)
}
