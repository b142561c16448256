//! A process SIGKILLed mid-run leaves an MCAP file that the Python `mcap`
//! reader opens, holding at least everything up to the last flush.
//!
//! The child is this test binary itself, re-run on the ignored `child_records_forever` test with
//! `CONTACT_IO_CHILD` naming the file; it prints the recorder's flushed-message count as it goes.

mod common;

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_io::recorder::run_metadata;
use contact_io::{
    config_json, controller_for, read_run, LoopPacing, RecorderOptions, Runner, RunnerConfig,
    SimRig,
};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const CHILD: &str = "CONTACT_IO_CHILD";

/// Kills the child if the test fails before it does (no orphan recording forever).
struct Reap(std::process::Child);
impl Drop for Reap {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
#[ignore = "child process of `a_killed_recording_stays_readable`"]
fn child_records_forever() {
    let Ok(path) = std::env::var(CHILD) else {
        return;
    };
    let mut c = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    c.duration = 3600.0;
    let mut rc = RunnerConfig::from_sim(&c);
    rc.ticks = None; // --record-forever
    rc.pacing = LoopPacing::HostClock;
    rc.max_consecutive_misses = 0;
    let recorder = RecorderOptions::new(config_json(&c))
        .run_metadata(run_metadata(c.dt, &[]))
        .flush_every(Duration::from_millis(50))
        .create(path)
        .unwrap();
    let monitor = recorder.monitor();
    std::thread::spawn(move || loop {
        println!("flushed {}", monitor.flushed());
        std::thread::sleep(Duration::from_millis(10));
    });
    let mut rig = SimRig::new(&c).unwrap();
    let mut ctl = controller_for(&c).unwrap();
    Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |_| {})
        .expect("the run starts");
}

#[test]
fn a_killed_recording_stays_readable() {
    let dir = common::tmp_dir("sigkill");
    let path = dir.join("killed.mcap");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "child_records_forever",
            "--exact",
            "--ignored",
            "--nocapture",
        ])
        .env(CHILD, &path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let mut child = Reap(child);
    let start = Instant::now();
    let mut flushed = 0u64;
    while start.elapsed() < Duration::from_millis(500) || flushed == 0 {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "child never flushed"
        );
        let Some(Ok(line)) = lines.next() else {
            panic!("child ended early")
        };
        if let Some(n) = line.strip_prefix("flushed ") {
            flushed = n.trim().parse().unwrap();
        }
    }
    child.0.kill().unwrap(); // SIGKILL: no destructor, no finish
    child.0.wait().unwrap();
    assert!(flushed > 100, "only {flushed} messages flushed in 0.5 s");

    let run = read_run(&path).unwrap();
    assert!(!run.complete, "a killed run has no footer");
    let in_file = (run.ticks.len() + run.events.len() + run.diagnostics.len()) as u64;
    assert!(in_file >= flushed, "{in_file} messages < {flushed} flushed");
    assert!(run
        .ticks
        .iter()
        .enumerate()
        .all(|(i, r)| r.tick == i as u64));
    assert!(run.config_json.is_some());

    let Some(py) = common::python_with_mcap() else {
        return;
    };
    let v = common::python_read(&py, &path);
    let counts = v["counts"].as_object().unwrap();
    let total: u64 = counts.values().map(|c| c.as_u64().unwrap()).sum();
    assert!(
        total >= flushed,
        "python read {total} < {flushed} flushed: {}",
        v["error"]
    );
    assert_eq!(
        counts["/contact/state"].as_u64(),
        Some(run.ticks.len() as u64)
    );
    assert!(v["metadata"]["contact_rs.config"]["json"].is_string());

    // The recovery recipe of docs/foxglove.md, as pasted, recovers every complete chunk.
    assert_eq!(
        common::run_recovery_recipe(&py, &dir),
        run.ticks.len() as u64,
        "the documented recipe recovers what read_run reads"
    );
}
