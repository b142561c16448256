//! The writer thread: drains the queue, encodes, writes chunks, flushes on a timer.

use super::schema::{self, CONFIG_METADATA, RUN_METADATA};
use super::{Msg, RecordError, RecorderOptions, Shared};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Compression, WriteOptions, Writer};
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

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
    options: RecorderOptions,
) -> Result<Open<W>, RecordError> {
    let mut writer = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(options.zstd_level)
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
        *slot = Some(e.to_string());
    }
    shared.failed.store(true, Ordering::Release);
}

/// The thread body: runs until the sender hangs up or a write fails.
pub(super) fn run<W: Write + Seek>(
    mut open: Open<W>,
    rx: Receiver<Msg>,
    shared: &Shared,
    flush_every: Duration,
) {
    let mut buf = String::with_capacity(1024);
    let mut seq = [0u32; 3];
    let mut written = 0u64;
    let mut last_flush = Instant::now();
    let result: Result<(), RecordError> = loop {
        let wait = flush_every.saturating_sub(last_flush.elapsed());
        let msg = match rx.recv_timeout(wait) {
            Ok(m) => Some(m),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => break Ok(()),
        };
        if let Some(m) = msg {
            let (ch, log_time) = schema::encode(&mut buf, &m);
            let header = MessageHeader {
                channel_id: open.channels[ch],
                sequence: seq[ch],
                log_time,
                publish_time: log_time,
            };
            seq[ch] = seq[ch].wrapping_add(1);
            if let Err(e) = open.writer.write_to_known_channel(&header, buf.as_bytes()) {
                break Err(e.into());
            }
            written += 1;
            shared.written.store(written, Ordering::Release);
        }
        if last_flush.elapsed() >= flush_every {
            if let Err(e) = open.writer.flush() {
                break Err(e.into());
            }
            shared.flushed.store(written, Ordering::Release);
            last_flush = Instant::now();
        }
    };
    match result {
        Ok(()) => match open.writer.finish() {
            Ok(_) => shared.flushed.store(written, Ordering::Release),
            Err(e) => fail(shared, e.into()),
        },
        // Stop taking records: the loop sees `failed` and ends the run. What was flushed
        // stays a readable (unfinished) MCAP file.
        Err(e) => {
            drop(rx);
            fail(shared, e);
        }
    }
}
