//! Damaged, cut-short and hostile files: `read_run` errors clearly, or returns a prefix of the
//! recorded run marked incomplete with the reason. Never a silent change of a value, never a
//! hang. The corpus: a real recording cut at every record boundary and at random offsets, and
//! with bits flipped in its header, chunks, indexes, summary, footer and magic.

mod common;

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, TickRecord};
use contact_io::reader::{read_bytes, ReadError, RecordedRun};
use contact_io::recorder::schema::{self, encode_state, CONFIG_METADATA, STATE_TOPIC};
use contact_io::recorder::StateMsg;
use contact_io::{config_json, read_run, run_simulation, RunOutput};
use std::collections::BTreeMap;
use std::time::Duration;

/// A recording of several chunks (a 6 s run: chunks end every ~768 KiB of JSON) and its run.
fn recording() -> (Vec<u8>, RunOutput, SimConfig<f64>) {
    let mut c = paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity);
    c.duration = 6.0;
    // One directory per call: the tests of this file run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = common::tmp_dir(&format!("damage-{n}"));
    let path = dir.join("run.mcap");
    let out = run_simulation(&c, Some(&path)).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    (bytes, out, c)
}

/// One record of the file: opcode, start offset, end offset (exclusive).
#[derive(Clone, Copy, Debug)]
struct Rec {
    op: u8,
    start: usize,
    end: usize,
}

/// The records of a whole MCAP file, walked by their length prefixes.
fn records(b: &[u8]) -> Vec<Rec> {
    let mut out = Vec::new();
    let mut o = mcap::MAGIC.len();
    while o + 9 <= b.len() - mcap::MAGIC.len() {
        let len = u64::from_le_bytes(b[o + 1..o + 9].try_into().unwrap()) as usize;
        let end = o + 9 + len;
        out.push(Rec {
            op: b[o],
            start: o,
            end,
        });
        o = end;
    }
    assert_eq!(o, b.len() - mcap::MAGIC.len(), "walked to the end magic");
    out
}

const CHUNK: u8 = 0x06;
const MESSAGE_INDEX: u8 = 0x07;
const DATA_END: u8 = 0x0F;
const FOOTER: u8 = 0x02;
const HEADER: u8 = 0x01;
const METADATA: u8 = 0x0C;

/// A small deterministic generator (xorshift64*) for offsets and bits.
struct Rng(u64);
impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as usize % n.max(1)
    }
}

/// Every f64 of a record but the merged event, by bits.
fn same_tick(a: &TickRecord<f64>, b: &TickRecord<f64>) -> bool {
    let (fa, fb) = (common::fields(a), common::fields(b));
    a.tick == b.tick
        && a.output.mode == b.output.mode
        && a.output.terms.saturated == b.output.terms.saturated
        && fa
            .iter()
            .zip(&fb)
            .all(|((_, x), (_, y))| x.to_bits() == y.to_bits())
}

/// The outcome of reading a damaged copy: what the contract allows, or a panic saying what not.
fn judge(bytes: &[u8], truth: &RunOutput, config: &str, what: &str) -> Option<RecordedRun> {
    let run = match read_bytes(bytes) {
        Err(e) => {
            let text = e.to_string();
            assert!(text.len() > 10, "{what}: an unclear error {text:?}");
            return None;
        }
        Ok(run) => run,
    };
    assert!(
        run.ticks.len() <= truth.trace.len(),
        "{what}: more ticks than recorded"
    );
    for (i, (got, want)) in run.ticks.iter().zip(&truth.trace).enumerate() {
        assert!(
            same_tick(got, want),
            "{what}: tick {i} differs from the recorded run"
        );
    }
    assert!(
        run.events.len() <= truth.events.len(),
        "{what}: extra events"
    );
    for (got, want) in run.events.iter().zip(&truth.events) {
        assert_eq!(got.event, *want, "{what}: an event differs");
    }
    // The configuration is the recorded one, whatever else is damaged (its CRC guards it).
    assert_eq!(run.config_json.as_deref(), Some(config), "{what}");
    if run.complete {
        assert_eq!(run.damage, None);
        assert_eq!(
            run.ticks.len(),
            truth.trace.len(),
            "{what}: complete but short"
        );
    } else {
        let d = run
            .damage
            .as_deref()
            .unwrap_or_else(|| panic!("{what}: incomplete, no reason"));
        assert!(!d.is_empty(), "{what}");
    }
    Some(run)
}

#[test]
fn a_cut_at_every_record_boundary_reads_the_chunks_before_it() {
    let (bytes, truth, c) = recording();
    let config = config_json(&c);
    let recs = records(&bytes);
    let chunks = recs.iter().filter(|r| r.op == CHUNK).count();
    assert!(
        chunks >= 3,
        "only {chunks} chunks: the corpus needs several"
    );
    eprintln!(
        "{} bytes, {} records, {chunks} chunks",
        bytes.len(),
        recs.len()
    );
    let whole = judge(&bytes, &truth, &config, "whole file").unwrap();
    assert!(whole.complete, "{:?}", whole.damage);

    let data_end = recs.iter().find(|r| r.op == DATA_END).unwrap();
    let mut last = 0;
    let mut config_before = false;
    for r in &recs {
        let cut = &bytes[..r.start];
        let what = format!("cut before record 0x{:02x} at byte {}", r.op, r.start);
        let read = judge(cut, &truth, &config, &what);
        if config_before {
            // Past the configuration, every cut reads: a prefix, never fewer ticks than before.
            let run = read.unwrap_or_else(|| panic!("{what}: refused a readable prefix"));
            assert!(!run.complete, "{what}: a cut file read as complete");
            assert!(
                run.ticks.len() >= last,
                "{what}: fewer ticks than a shorter cut"
            );
            last = run.ticks.len();
        }
        if r.start >= data_end.start {
            assert_eq!(
                last,
                truth.trace.len(),
                "{what}: every chunk was before the cut"
            );
        }
        config_before |= r.op == METADATA;
    }
    // A cut just inside each chunk reads exactly what the previous cut did.
    for r in recs.iter().filter(|r| r.op == CHUNK) {
        let before = judge(&bytes[..r.start], &truth, &config, "before chunk");
        let inside = judge(&bytes[..r.end - 1], &truth, &config, "inside chunk");
        assert_eq!(
            before.map(|r| r.ticks.len()),
            inside.map(|r| r.ticks.len()),
            "a partial chunk yields nothing"
        );
    }
}

#[test]
fn a_cut_at_random_offsets_reads_a_prefix_or_errors() {
    let (bytes, truth, c) = recording();
    let config = config_json(&c);
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    for _ in 0..150 {
        let at = rng.below(bytes.len());
        let run = judge(&bytes[..at], &truth, &config, &format!("cut at byte {at}"));
        if let Some(run) = run {
            assert!(!run.complete, "cut at byte {at} read as complete");
        }
    }
}

#[test]
fn a_flipped_bit_anywhere_is_never_read_as_a_whole_file() {
    let (bytes, truth, c) = recording();
    let config = config_json(&c);
    let recs = records(&bytes);
    let mut rng = Rng(0xf1_1b17_0000_0001);
    let mut cases: Vec<(usize, String)> = Vec::new();
    for (i, byte) in bytes[..8].iter().enumerate() {
        let _ = byte;
        cases.push((i, "start magic".into()));
    }
    for r in &recs {
        let name = match r.op {
            HEADER => "header",
            CHUNK => "chunk",
            MESSAGE_INDEX => "message index",
            DATA_END => "data end",
            FOOTER => "footer",
            _ if r.start > recs.iter().find(|r| r.op == DATA_END).unwrap().start => "summary",
            _ => "metadata/schema",
        };
        // The opcode, the length, the first body bytes (a chunk's header), then at random.
        for at in [r.start, r.start + 1, r.start + 8, r.start + 9, r.start + 20] {
            if at < r.end {
                cases.push((at, format!("{name} at byte {at}")));
            }
        }
        let random = if r.op == CHUNK { 12 } else { 2 };
        for _ in 0..random {
            let at = r.start + rng.below(r.end - r.start);
            cases.push((at, format!("{name} at byte {at}")));
        }
    }
    for i in bytes.len() - 8..bytes.len() {
        cases.push((i, "end magic".into()));
    }
    let mut read_prefix = 0;
    for (at, what) in &cases {
        let mut damaged = bytes.clone();
        damaged[*at] ^= 1 << rng.below(8);
        if let Some(run) = judge(&damaged, &truth, &config, what) {
            assert!(!run.complete, "{what}: a flipped bit read as a whole file");
            read_prefix += 1;
        }
    }
    assert!(cases.len() > 150, "{} cases", cases.len());
    assert!(
        read_prefix > cases.len() / 4,
        "most damage keeps a readable prefix"
    );
}

#[test]
fn one_flipped_payload_bit_is_reported_and_nothing_of_its_chunk_is_used() {
    let (bytes, truth, c) = recording();
    let config = config_json(&c);
    let chunks: Vec<Rec> = records(&bytes)
        .into_iter()
        .filter(|r| r.op == CHUNK)
        .collect();
    let ch = chunks[1];
    let first = judge(&bytes[..ch.start], &truth, &config, "first chunk").unwrap();
    let mut rng = Rng(42);
    for k in 0..60 {
        // A bit of the compressed payload of the second chunk (past its header, ~60 bytes).
        let at = ch.start + 80 + rng.below(ch.end - ch.start - 80);
        let mut damaged = bytes.clone();
        damaged[at] ^= 1 << (k % 8);
        let run = judge(
            &damaged,
            &truth,
            &config,
            &format!("payload bit at byte {at}"),
        )
        .unwrap();
        assert!(!run.complete);
        let d = run.damage.unwrap();
        assert!(d.contains("byte"), "the damage says where: {d}");
        // Only the first chunk's ticks: the damaged chunk and everything after are left out.
        assert_eq!(run.ticks.len(), first.ticks.len(), "{d}");
    }
}

/// A file with our metadata and three states, plus a foreign channel of non-JSON messages.
fn with_foreign_topic(truth: &RunOutput, config: &str) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new().create(&mut out).unwrap();
    let state = schema::state_schema();
    let sid = w
        .add_schema("contact_rs.State", "jsonschema", state.as_bytes())
        .unwrap();
    let ours = w
        .add_channel(sid, STATE_TOPIC, "json", &BTreeMap::new())
        .unwrap();
    let theirs = w
        .add_channel(0, "/camera/raw", "raw", &BTreeMap::new())
        .unwrap();
    let mut meta = BTreeMap::new();
    meta.insert("json".to_string(), config.to_string());
    w.write_metadata(&mcap::records::Metadata {
        name: CONFIG_METADATA.into(),
        metadata: meta,
    })
    .unwrap();
    let mut buf = String::new();
    for (i, r) in truth.trace.iter().take(3).enumerate() {
        let header = |channel_id, sequence| mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time: i as u64,
            publish_time: i as u64,
        };
        w.write_to_known_channel(&header(theirs, i as u32), b"\xff\x00{not json")
            .unwrap();
        encode_state(
            &mut buf,
            &StateMsg {
                record: *r,
                has_truth: true,
            },
        );
        w.write_to_known_channel(&header(ours, i as u32), buf.as_bytes())
            .unwrap();
    }
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

#[test]
fn damaged_metadata_is_caught_by_its_own_crc_even_in_a_cut_file() {
    let (bytes, truth, c) = recording();
    let config = config_json(&c);
    let recs = records(&bytes);
    let meta: Vec<Rec> = recs.iter().copied().filter(|r| r.op == METADATA).collect();
    assert_eq!(meta.len(), 2, "configuration and run metadata");
    let data_end = recs.iter().find(|r| r.op == DATA_END).unwrap().start;
    // A digit of the configuration JSON changed, in a file cut before its summary (no
    // data-section CRC to catch it): refused, never a wrong configuration.
    let dt_at = meta[0].start
        + bytes[meta[0].start..meta[0].end]
            .windows(5)
            .position(|w| w == b"\"dt\":")
            .unwrap()
        + 7;
    let mut damaged = bytes[..data_end].to_vec();
    damaged[dt_at] ^= 0x02;
    let e = read_bytes(&damaged).unwrap_err().to_string();
    assert!(e.contains("fails its CRC"), "{e}");
    // The run metadata damaged: the trace is read, the metadata is not used.
    let mut damaged = bytes.clone();
    damaged[meta[1].end - 3] ^= 0x01;
    let run = judge(&damaged, &truth, &config, "run metadata").unwrap();
    assert!(run.metadata.is_empty() && !run.complete);
    assert!(run.damage.unwrap().contains("contact_rs.run"));
    assert_eq!(run.ticks.len(), truth.trace.len());
    // Undamaged, the CRC entry is checked and not shown.
    let whole = read_bytes(&bytes).unwrap();
    assert!(!whole.metadata.contains_key("crc32") && whole.metadata.contains_key("dt"));
}

#[test]
fn messages_on_foreign_topics_are_left_alone() {
    let (_, truth, c) = recording();
    let config = config_json(&c);
    let run = read_bytes(&with_foreign_topic(&truth, &config)).unwrap();
    assert!(run.complete, "{:?}", run.damage);
    assert_eq!(run.ticks.len(), 3);
    for (a, b) in run.ticks.iter().zip(&truth.trace) {
        assert!(same_tick(a, b));
    }
}

#[test]
fn files_that_are_not_recordings_are_clear_errors() {
    let msg = |r: Result<RecordedRun, ReadError>| match r {
        Err(e) => e.to_string(),
        Ok(run) => panic!("read as a run of {} ticks", run.ticks.len()),
    };
    let magic_only = msg(read_bytes(mcap::MAGIC));
    assert!(magic_only.contains("no header"), "{magic_only}");
    let twice = [mcap::MAGIC, mcap::MAGIC].concat();
    assert!(msg(read_bytes(&twice)).contains("MCAP"));
    assert!(msg(read_bytes(b"")).contains("no MCAP magic"));
    assert!(msg(read_bytes(b"{\"t\": 0.0}\n")).contains("no MCAP magic"));

    // An MCAP file of someone else's: no configuration.
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new().create(&mut out).unwrap();
    w.add_channel(0, "/camera/raw", "raw", &BTreeMap::new())
        .unwrap();
    w.finish().unwrap();
    drop(w);
    let foreign = msg(read_bytes(&out.into_inner()));
    assert!(foreign.contains("not a contact_rs recording"), "{foreign}");

    let dir = common::tmp_dir("notafile");
    assert!(msg(read_run(&dir)).contains("a directory"));
    let missing = msg(read_run(dir.join("none.mcap")));
    assert!(missing.contains("none.mcap"), "{missing}");
}

/// `read_run` on `path` in a thread, failing the test if it takes more than 10 s.
fn read_within_10s(path: std::path::PathBuf) -> Result<RecordedRun, ReadError> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(read_run(&path));
    });
    rx.recv_timeout(Duration::from_secs(10))
        .expect("read_run returns within 10 s")
}

#[test]
fn dev_zero_and_a_fifo_are_refused_at_once() {
    let zero = read_within_10s("/dev/zero".into()).unwrap_err();
    assert!(
        matches!(
            zero,
            ReadError::NotAFile {
                kind: "a character device",
                ..
            }
        ),
        "{zero}"
    );
    let dir = common::tmp_dir("fifo");
    let fifo = dir.join("pipe.mcap");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let e = read_within_10s(fifo).unwrap_err();
    assert!(e.to_string().contains("a FIFO, not a regular file"), "{e}");
}
