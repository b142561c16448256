//! The recorder's file: every compression written reads back bit for bit (here and with the
//! Python `mcap` package); a recorder that never starts leaves the path as it was and nothing
//! beside it; a failed write is an error naming the file, its cause and how much reached it.

mod common;

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::recorder::{run_metadata, Compression, RecordError};
use contact_io::{
    config_json, controller_for, read_run, RecorderOptions, RunEnd, Runner, RunnerConfig, SimRig,
};
use std::path::Path;
use std::time::Duration;

fn cfg() -> SimConfig<f64> {
    paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity)
}

fn options(c: &SimConfig<f64>) -> RecorderOptions {
    RecorderOptions::new(config_json(c)).run_metadata(run_metadata(c.dt, &[]))
}

/// The files in `dir` other than `keep`.
fn others(dir: &Path, keep: &str) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != keep)
        .collect()
}

#[test]
fn every_compression_reads_back_bit_for_bit() {
    let c = cfg();
    let dir = common::tmp_dir("compression");
    let mut sizes = Vec::new();
    for (name, compression) in [
        ("none", None),
        ("zstd", Some(Compression::Zstd)),
        ("lz4", Some(Compression::Lz4)),
    ] {
        let path = dir.join(format!("{name}.mcap"));
        // Small chunks: many, each compressed alone.
        let recorder = options(&c)
            .compression(compression)
            .chunk_size(Some(16 * 1024))
            .create(&path)
            .unwrap();
        let mut rig = SimRig::new(&c).unwrap();
        let mut ctl = controller_for(&c).unwrap();
        let mut trace = Vec::new();
        let s = Runner::new(RunnerConfig::from_sim(&c))
            .unwrap()
            .run(&mut rig, &mut ctl, Some(recorder), |r| trace.push(*r))
            .unwrap();
        assert_eq!(s.end, RunEnd::Completed);
        let rec = s.recording.unwrap();
        rec.check().unwrap();
        let bytes = std::fs::metadata(&path).unwrap().len();
        assert_eq!(rec.bytes, bytes, "{name}: the account is the file's length");
        let run = read_run(&path).unwrap();
        assert!(run.complete, "{name}: {:?}", run.damage);
        assert_eq!(run.ticks.len(), trace.len());
        for (a, b) in run.ticks.iter().zip(&trace) {
            common::assert_bits_eq(a, b, name);
        }
        if let Some(py) = common::python_with_mcap() {
            let v = common::python_read(&py, &path);
            assert_eq!(
                v["error"],
                serde_json::Value::Null,
                "{name}: {}",
                v["error"]
            );
            assert_eq!(v["counts"]["/contact/state"], trace.len() as u64, "{name}");
        }
        sizes.push((name, bytes));
    }
    eprintln!("recording sizes, bytes (16 KiB chunks): {sizes:?}");
    // Compression compresses: a regression to uncompressed chunks shows here.
    assert!(
        sizes[1].1 < sizes[0].1 / 2 && sizes[2].1 < sizes[0].1 / 2,
        "{sizes:?}"
    );
}

#[test]
fn a_recorder_that_never_starts_leaves_the_path_as_it_was() {
    let c = cfg();
    let dir = common::tmp_dir("never");
    let path = dir.join("keep.mcap");
    std::fs::write(&path, b"an earlier recording").unwrap();
    // The writer thread cannot go where asked: refused, the file untouched.
    let e = options(&c)
        .writer_cpu(Some(100_000))
        .create(&path)
        .unwrap_err();
    assert!(
        matches!(e, RecordError::WriterCpu { cpu: 100_000, .. }),
        "{e}"
    );
    // Started, then dropped (or abandoned) before any message: untouched too.
    drop(options(&c).create(&path).unwrap());
    options(&c).create(&path).unwrap().abandon();
    assert_eq!(std::fs::read(&path).unwrap(), b"an earlier recording");
    assert!(
        others(&dir, "keep.mcap").is_empty(),
        "{:?}",
        others(&dir, "keep.mcap")
    );
    // Where nothing was, nothing stays.
    drop(options(&c).create(dir.join("new.mcap")).unwrap());
    assert!(!dir.join("new.mcap").exists());
    // Finished with no message: an empty recording, put in place.
    let s = options(&c).create(&path).unwrap().finish();
    s.check().unwrap();
    let run = read_run(&path).unwrap();
    assert!(run.complete && run.ticks.is_empty(), "{:?}", run.damage);
    assert!(others(&dir, "keep.mcap").is_empty());
}

#[test]
fn a_directory_or_device_as_the_path_is_refused_and_left_alone() {
    let c = cfg();
    let dir = common::tmp_dir("notafile");
    let sub = dir.join("sub.mcap");
    std::fs::create_dir(&sub).unwrap();
    for path in [sub.as_path(), Path::new("/dev/null")] {
        let e = options(&c).create(path).unwrap_err();
        assert!(
            matches!(&e, RecordError::Create { path: p, .. } if p == path),
            "{e}"
        );
        assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    }
    assert!(sub.is_dir() && others(&dir, "sub.mcap").is_empty());
}

#[test]
fn a_full_disk_is_an_error_with_the_account() {
    // Unpaced and short: the disk fills when a chunk is written or at the end; either way the
    // summary is an error that says how much the disk took.
    let c = cfg();
    let disk = common::Disk::new(40 * 1024, Duration::ZERO);
    let recorder = options(&c).create_writer(disk.clone()).unwrap();
    let mut rig = SimRig::new(&c).unwrap();
    let mut ctl = controller_for(&c).unwrap();
    let s = Runner::new(RunnerConfig::from_sim(&c))
        .unwrap()
        .run(&mut rig, &mut ctl, Some(recorder), |_| {})
        .unwrap();
    let rec = s.recording.unwrap();
    let e = rec.check().unwrap_err();
    let text = e.to_string();
    assert!(text.contains("disk full"), "{text}");
    assert!(
        text.contains(&format!("({} bytes) reached it", 40 * 1024)),
        "{text}"
    );
    assert!(matches!(e, RecordError::Incomplete { bytes, .. } if bytes == 40 * 1024));
    let back = contact_io::reader::read_bytes(&disk.bytes());
    match back {
        Ok(run) => assert!(!run.complete),
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}
