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
            Ok(chunks) => {
                shared.chunks.store(chunks, Ordering::Release);
                shared.flushed.store(written, Ordering::Release);
            }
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
/// says so here), then the file put in place. Returns the chunks in the file.
fn finish<W: Write + Seek>(open: Open<W>, target: Option<&mut Target>) -> Result<u64, RecordError> {
    let mut writer = open.writer;
    let chunks = writer.finish()?.chunk_indexes.len() as u64;
    let io = |e: std::io::Error| RecordError::Write(e.to_string());
    writer.into_inner().flush().map_err(io)?;
    if let Some(t) = target {
        t.sync().map_err(io)?;
        t.commit()?;
    }
    Ok(chunks)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recorder::{StateMsg, INDEX_HEAP_BYTES_PER_CHUNK};
    use contact_core::controller::Feedback;
    use contact_core::scenario::{paper, Surface};
    use contact_core::sim::Simulation;
    use std::io::{self, SeekFrom};

    /// A file that keeps no byte, only its position and length: the heap the test sees is the
    /// writer's alone.
    #[derive(Default)]
    struct Discard {
        pos: u64,
        len: u64,
    }

    impl Write for Discard {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            self.pos += b.len() as u64;
            self.len = self.len.max(self.pos);
            Ok(b.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    impl Seek for Discard {
        fn seek(&mut self, to: SeekFrom) -> io::Result<u64> {
            let from = |base: u64, d: i64| {
                base.checked_add_signed(d)
                    .ok_or(io::ErrorKind::InvalidInput)
            };
            self.pos = match to {
                SeekFrom::Start(p) => p,
                SeekFrom::End(d) => from(self.len, d)?,
                SeekFrom::Current(d) => from(self.pos, d)?,
            };
            Ok(self.pos)
        }
    }

    /// The recorder's writer (its `open`, its settings) on this thread, writing chunks of
    /// `per_chunk` messages: a run's state messages, a diagnostics message in every chunk.
    struct Chunks {
        open: Open<Discard>,
        buf: String,
        seq: [u32; 3],
        states: Vec<Msg>,
        next: usize,
        chunks: u64,
    }

    impl Chunks {
        fn new() -> Self {
            let cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
            let mut sim = Simulation::new(&cfg).unwrap();
            let mut states = Vec::new();
            while let Some(record) = sim.step() {
                states.push(Msg::State(StateMsg {
                    record,
                    has_truth: true,
                }));
            }
            let config = crate::config_json(&cfg);
            let run = crate::recorder::run_metadata(cfg.dt, &[]);
            let open = open(Discard::default(), &config, &run, &Settings::default()).unwrap();
            Self {
                open,
                buf: String::with_capacity(1024),
                seq: [0; 3],
                states,
                next: 0,
                chunks: 0,
            }
        }

        /// Write chunks until there are `total`, each of `per_chunk` state messages and one
        /// diagnostics message, ended by a flush as the writer thread's timer ends them.
        fn write_until(&mut self, total: u64, per_chunk: usize) {
            while self.chunks < total {
                for _ in 0..per_chunk {
                    let m = self.states[self.next % self.states.len()];
                    self.next += 1;
                    write_one(
                        &mut self.open,
                        &mut self.buf,
                        &mut self.seq,
                        0,
                        &m,
                        &mut None,
                    )
                    .unwrap();
                }
                let d = crate::recorder::filler(self.next as u64, self.next as f64 * 1e-3);
                write_one(
                    &mut self.open,
                    &mut self.buf,
                    &mut self.seq,
                    0,
                    &d,
                    &mut None,
                )
                .unwrap();
                self.open.writer.flush().unwrap();
                self.chunks += 1;
            }
        }

        /// Heap bytes the writer keeps per chunk from `2^k - 1` chunks to `2^(k+1) - 1`. With
        /// the chunk [`open`] ends (schemas, channels, metadata), the summary's vector of chunk
        /// index entries is exactly full at both ends, so its spare capacity does not count.
        fn kept_per_chunk(&mut self, k: u32, per_chunk: usize) -> i64 {
            let (from, to) = ((1 << k) - 1, (2 << k) - 1);
            self.write_until(from, per_chunk);
            let info = allocation_counter::measure(|| self.write_until(to, per_chunk));
            info.bytes_current / (to - from) as i64
        }
    }

    #[test]
    fn the_writer_keeps_a_fixed_number_of_bytes_per_chunk_whatever_the_chunk_holds() {
        // One message a chunk, then 200 (a 200 ms flush at 1 kHz): the message index entries
        // of a chunk are written after it and freed; only its summary entry stays.
        let small = Chunks::new().kept_per_chunk(9, 1);
        let full = Chunks::new().kept_per_chunk(8, 200);
        assert_eq!(
            small, full,
            "bytes kept per chunk depend on the messages in it"
        );
        assert_eq!(
            small, INDEX_HEAP_BYTES_PER_CHUNK as i64,
            "the MCAP writer keeps {small} bytes per chunk until the file is finished, \
             not INDEX_HEAP_BYTES_PER_CHUNK (scripts/soak.py subtracts it from the growth)"
        );
    }

    #[test]
    fn what_the_writer_keeps_grows_with_the_chunks_only() {
        // Twice the chunks, twice the bytes; nothing else grows with the run.
        let mut w = Chunks::new();
        w.write_until(255, 20);
        let a = allocation_counter::measure(|| w.write_until(511, 20));
        let b = allocation_counter::measure(|| w.write_until(1023, 20));
        assert_eq!(b.bytes_current, 2 * a.bytes_current);
        assert_eq!(b.count_current, 2 * a.count_current);
        // An index entry, its map of message index offsets and its compression name: two
        // allocations per chunk beside the vector.
        assert_eq!(a.count_current, 2 * 256);
    }
}
