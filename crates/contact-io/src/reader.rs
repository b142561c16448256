//! Reads a recording back into the per-tick records the run produced (bit for bit: numbers are
//! written in shortest round-trip form). A file cut short (killed process, full disk) is read up
//! to its last complete chunk and reported as incomplete.

use crate::recorder::schema::{
    CONFIG_METADATA, DIAGNOSTICS_TOPIC, EVENTS_TOPIC, RUN_METADATA, STATE_TOPIC,
};
use crate::runner::stats::{Quantiles, Timing};
use contact_core::controller::{Cause, Mode, ModeEvent, Output, Terms};
use contact_core::controller::Measurement;
use contact_core::sim::{TickRecord, Truth};
use mcap::read::{LinearReader, MessageStream, Options};
use mcap::records::Record;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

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
    /// Not an MCAP file, or damaged before the first message.
    Mcap(String),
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
            ReadError::Mcap(e) => write!(f, "not a readable MCAP file: {e}"),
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
    /// The run metadata (`contact_rs.run`: crate version, dt, start time).
    pub metadata: BTreeMap<String, String>,
    /// False when the file was cut short (no summary and footer).
    pub complete: bool,
}

fn schema_err(topic: &str, detail: impl Into<String>) -> ReadError {
    ReadError::Schema {
        topic: topic.into(),
        detail: detail.into(),
    }
}

fn f(v: &Value, key: &str) -> f64 {
    v.get(key).and_then(Value::as_f64).unwrap_or(f64::NAN)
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

fn cause(name: &str) -> Option<Cause> {
    [
        Cause::Contact,
        Cause::Settled,
        Cause::ContactLost,
        Cause::NonFiniteSensor,
    ]
    .into_iter()
    .find(|c| c.name() == name)
}

fn state(v: &Value) -> Result<(TickRecord<f64>, bool), ReadError> {
    let has_truth = v.get("truth_in_contact").is_some();
    let record = TickRecord {
        tick: u(v, "tick", STATE_TOPIC)?,
        t: f(v, "t"),
        measurement: Measurement {
            position: f(v, "position"),
            velocity: f(v, "velocity"),
            acceleration: f(v, "acceleration"),
            force: f(v, "force"),
        },
        force_desired: f(v, "force_desired"),
        disturbance: f(v, "disturbance"),
        output: Output {
            command: f(v, "command"),
            mode: mode(u(v, "mode", STATE_TOPIC)?, STATE_TOPIC)?,
            event: None,
            terms: Terms {
                u_f: f(v, "u_f"),
                u_p: f(v, "u_p"),
                u_v: f(v, "u_v"),
                u_a: f(v, "u_a"),
                theta_ref: f(v, "theta_ref"),
                unsaturated: f(v, "unsaturated"),
                saturated: v.get("saturated").and_then(Value::as_bool).unwrap_or(false),
            },
        },
        truth: Truth {
            theta: f(v, "truth_theta"),
            omega: f(v, "truth_omega"),
            alpha: f(v, "truth_alpha"),
            x: f(v, "truth_x"),
            f_e: f(v, "truth_f_e"),
            tau_a: f(v, "truth_tau_a"),
            in_contact: v
                .get("truth_in_contact")
                .and_then(Value::as_bool)
                .unwrap_or(false),
        },
    };
    Ok((record, has_truth))
}

fn event(v: &Value) -> Result<RecordedEvent, ReadError> {
    let t = EVENTS_TOPIC;
    let c = v.get("cause").and_then(Value::as_str).unwrap_or("");
    Ok(RecordedEvent {
        t: f(v, "t"),
        event: ModeEvent {
            tick: u(v, "tick", t)?,
            from: mode(u(v, "from", t)?, t)?,
            to: mode(u(v, "to", t)?, t)?,
            cause: cause(c).ok_or_else(|| schema_err(t, format!("unknown cause `{c}`")))?,
        },
    })
}

fn quantiles(v: &Value) -> Quantiles {
    let g = |k: &str| v.get(k).and_then(Value::as_u64).unwrap_or(0);
    Quantiles {
        count: g("count"),
        p50_ns: g("p50_ns"),
        p99_ns: g("p99_ns"),
        max_ns: g("max_ns"),
    }
}

fn diagnostics(v: &Value) -> Result<RecordedDiagnostics, ReadError> {
    let t = DIAGNOSTICS_TOPIC;
    let g = |k: &str| v.get(k).and_then(Value::as_u64).unwrap_or(0);
    let s = |k: &str| v.get(k).and_then(Value::as_str).map(str::to_owned);
    Ok(RecordedDiagnostics {
        tick: u(v, "tick", t)?,
        t: f(v, "t"),
        kind: s("kind").ok_or_else(|| schema_err(t, "missing `kind`"))?,
        timing: Timing {
            ticks: g("ticks"),
            deadline_misses: g("deadline_misses"),
            consecutive_misses: g("consecutive_misses") as u32,
            max_consecutive_misses: g("max_consecutive_misses") as u32,
            period_jitter: quantiles(&v["period_jitter"]),
            compute: quantiles(&v["compute"]),
        },
        dropped: g("dropped_records"),
        end_reason: s("end_reason"),
        end_detail: s("end_detail"),
    })
}

/// Read a recording made by this crate.
pub fn read_run(path: impl AsRef<Path>) -> Result<RecordedRun, ReadError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_bytes(&bytes)
}

/// Read a recording from memory.
pub fn read_bytes(bytes: &[u8]) -> Result<RecordedRun, ReadError> {
    let complete = LinearReader::new(bytes).is_ok() && bytes.ends_with(mcap::MAGIC);
    let mut run = RecordedRun {
        ticks: Vec::new(),
        has_truth: false,
        events: Vec::new(),
        diagnostics: Vec::new(),
        config_json: None,
        metadata: BTreeMap::new(),
        complete,
    };
    let lenient = Options::IgnoreEndMagic.into();
    let records = LinearReader::new_with_options(bytes, lenient)
        .map_err(|e| ReadError::Mcap(e.to_string()))?;
    for rec in records {
        // A cut-short file ends in a partial record: keep what came before it.
        let Ok(rec) = rec else { break };
        if let Record::Metadata(m) = rec {
            if m.name == CONFIG_METADATA {
                run.config_json = m.metadata.get("json").cloned();
            } else if m.name == RUN_METADATA {
                run.metadata = m.metadata;
            }
        }
    }
    let messages = MessageStream::new_with_options(bytes, lenient)
        .map_err(|e| ReadError::Mcap(e.to_string()))?;
    let mut has_truth = true;
    for msg in messages {
        let Ok(msg) = msg else {
            run.complete = false;
            break;
        };
        let topic = msg.channel.topic.as_str();
        let v: Value =
            serde_json::from_slice(&msg.data).map_err(|e| schema_err(topic, e.to_string()))?;
        match topic {
            STATE_TOPIC => {
                let (r, truth) = state(&v)?;
                has_truth &= truth;
                run.ticks.push(r);
            }
            EVENTS_TOPIC => run.events.push(event(&v)?),
            DIAGNOSTICS_TOPIC => run.diagnostics.push(diagnostics(&v)?),
            _ => {}
        }
    }
    run.has_truth = has_truth && !run.ticks.is_empty();
    // Merge events back into the records of their ticks (ticks are in order, so search).
    for e in &run.events {
        if let Ok(i) = run.ticks.binary_search_by_key(&e.event.tick, |r| r.tick) {
            run.ticks[i].output.event = Some(e.event);
        }
    }
    Ok(run)
}
