//! The writer thread: drains the ring on its own period, encodes, writes chunks, flushes on a
//! timer. Log times are the run's Unix start time plus the tick time. A recording to a path
//! takes the path's place when its first message is written (or when it is finished empty).

use super::file::Target;
use super::schema::{self, CONFIG_METADATA, RUN_METADATA};
use super::{Msg, RecordError, Settings, Shared, Tap};
use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// An open file with its three channels.
pub(super) struct Open<W: Write + Seek> {
    writer: Writer<W>,
    channels: [u16; 3],
}

/// Header, schemas, channels and metadata, written (and flushed) before the run starts.
pub(super) fn open<W: Write + Seek>(
    w: W,
    config_json: &str,
    run: &BTreeMap<String, String>,
    settings: &Settings,
) -> Result<Open<W>, RecordError> {
    let mut writer = WriteOptions::new()
        .compression(settings.compression)
        .compression_level(settings.compression_level)
        .chunk_size(settings.chunk_size)
        .profile("")
        .library(concat!("contact-io ", env!("CARGO_PKG_VERSION")))
        .create(w)?;
    let state = schema::state_schema();
    let schemas = [
        ("contact_rs.State", state.as_str(), schema::STATE_TOPIC),
        (
            "contact_rs.ModeEvent",
            schema::events_schema(),
            schema::EVENTS_TOPIC,
        ),
        (
            "contact_rs.Diagnostics",
            schema::diagnostics_schema(),
            schema::DIAGNOSTICS_TOPIC,
        ),
    ];
    let mut channels = [0u16; 3];
    for (i, (name, text, topic)) in schemas.into_iter().enumerate() {
        let id = writer.add_schema(name, "jsonschema", text.as_bytes())?;
        channels[i] = writer.add_channel(id, topic, "json", &BTreeMap::new())?;
    }
    let mut config = BTreeMap::new();
    config.insert("json".to_string(), config_json.to_string());
    writer.write_metadata(&Metadata {
        name: CONFIG_METADATA.into(),
        metadata: schema::with_crc(config),
    })?;
    writer.write_metadata(&Metadata {
        name: RUN_METADATA.into(),
        metadata: schema::with_crc(run.clone()),
    })?;
    writer.flush()?;
    Ok(Open { writer, channels })
}

fn fail(shared: &Shared, e: RecordError) {
    let mut slot = shared.error.lock().unwrap_or_else(|e| e.into_inner());
    if slot.is_none() {
        // The cause alone: the summary's account says that the recording failed, and where.
        *slot = Some(match e {
            RecordError::Write(text) => text,
            other => other.to_string(),
        });
    }
    shared.failed.store(true, Ordering::Release);
}

/// Write one message; its log time is `epoch_ns` plus its run time.
fn write_one<W: Write + Seek>(
    open: &mut Open<W>,
    buf: &mut String,
    seq: &mut [u32; 3],
    epoch_ns: u64,
    msg: &Msg,
    tap: &mut Option<Tap>,
) -> Result<(), RecordError> {
    let (ch, run_ns) = schema::encode(buf, msg);
    let log_time = epoch_ns.saturating_add(run_ns);
    let header = MessageHeader {
        channel_id: open.channels[ch],
        sequence: seq[ch],
        log_time,
        publish_time: log_time,
    };
    seq[ch] = seq[ch].wrapping_add(1);
    open.writer
        .write_to_known_channel(&header, buf.as_bytes())
        .map_err(RecordError::from)?;
    if let Some(tap) = tap {
        tap(TOPICS[ch], buf.as_bytes(), log_time);
    }
    Ok(())
}

/// The topics by channel index, as [`schema::encode`] numbers them.
const TOPICS: [&str; 3] = [
    schema::STATE_TOPIC,
    schema::EVENTS_TOPIC,
    schema::DIAGNOSTICS_TOPIC,
];

/// The thread body: drains the ring every `drain_every` until the producer hangs up (and the
/// ring is empty) or a write fails. `target` is the path's file, put in place before the first
/// message is written; a recorder dropped before any leaves the path as it was.
pub(super) fn run<W: Write + Seek>(
    mut open: Open<W>,
    mut target: Option<Target>,
    mut rx: rtrb::Consumer<Msg>,
    shared: &Shared,
    options: &Settings,
    mut tap: Option<Tap>,
) {
    let mut buf = String::with_capacity(1024);
    let mut seq = [0u32; 3];
    let mut written = 0u64;
    let mut last_flush = Instant::now();
    let result: Result<(), RecordError> = 'run: loop {
        // Read before draining: a hang-up seen here comes after every push.
        let hung_up = rx.is_abandoned();
        let epoch_ns = shared.epoch_ns.load(Ordering::Acquire);
        let mut drained = Ok(());
        while let Ok(m) = rx.pop() {
            if written == 0 {
                if let Some(t) = target.as_mut() {
                    drained = t.commit();
                    if drained.is_err() {
                        break;
                    }
                }
            }
            drained = write_one(&mut open, &mut buf, &mut seq, epoch_ns, &m, &mut tap);
            if drained.is_err() {
                break;
            }
            written += 1;
        }
        // Once per drain, not per message: fewer stores to a line a monitor may read.
        shared.written.store(written, Ordering::Release);
        if let Err(e) = drained {
            break 'run Err(e);
        }
        if hung_up {
            break Ok(());
        }
        if last_flush.elapsed() >= options.flush_every {
            if let Err(e) = open.writer.flush() {
                break Err(e.into());
            }
            shared.flushed.store(written, Ordering::Release);
            last_flush = Instant::now();
        }
        std::thread::sleep(options.drain_every);
    };
    match result {
        // Dropped before any message: nothing to put in place.
        Ok(()) if written == 0 && !shared.keep.load(Ordering::Acquire) => drop(target),
        Ok(()) => match finish(open, target.as_mut()) {
            Ok(()) => shared.flushed.store(written, Ordering::Release),
            Err(e) => fail(shared, e),
        },
        // Stop taking records: the loop sees `failed` and ends the run. What was flushed
        // stays a readable (unfinished) MCAP file.
        Err(e) => {
            fail(shared, e);
            drop(rx);
        }
    }
}

/// The footer and summary written, flushed (the MCAP writer leaves the last bytes in the
/// buffer) and on disk (`sync_data`: a file system that took the bytes and fails to store them
/// says so here), then the file put in place.
fn finish<W: Write + Seek>(open: Open<W>, target: Option<&mut Target>) -> Result<(), RecordError> {
    let mut writer = open.writer;
    writer.finish()?;
    let io = |e: std::io::Error| RecordError::Write(e.to_string());
    writer.into_inner().flush().map_err(io)?;
    if let Some(t) = target {
        t.sync().map_err(io)?;
        t.commit()?;
    }
    Ok(())
}
