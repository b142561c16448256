//! Every run to MCAP, read back by the Python `mcap` package (no
//! project code) and by `read_run`; losses counted; a killed process and a full disk leave a
//! readable file; an uncreatable path fails before the run.

mod common;

use common::Disk;
use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, TickRecord};
use contact_io::fault::{Fault, FaultRig};
use contact_io::reader::read_bytes;
use contact_io::recorder::{run_metadata, RecordError};
use contact_io::{
    config_json, controller_for, read_run, run_simulation, IoError, LoopPacing, Recorder,
    RecorderOptions, RunEnd, RunSummary, Runner, RunnerConfig, SimRig,
};
use serde_json::Value;
use std::io;
use std::time::Duration;

fn cfg() -> SimConfig<f64> {
    paper::<f64>(Surface::Cardboard, Feedback::AccelVelocity)
}

fn run_with(
    c: &SimConfig<f64>,
    rc: RunnerConfig,
    recorder: Recorder,
) -> (RunSummary, Vec<TickRecord<f64>>, FaultRig<SimRig>) {
    let mut rig = FaultRig::new(SimRig::new(c).unwrap(), Fault::None);
    let mut ctl = controller_for(c).unwrap();
    let mut trace = Vec::new();
    let s = Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |r| trace.push(*r))
        .expect("the run starts");
    (s, trace, rig)
}

#[test]
fn a_recorded_run_reads_back_bit_for_bit_in_rust_and_in_python() {
    let c = cfg();
    let dir = common::tmp_dir("readback");
    let path = dir.join("run.mcap");
    let out = run_simulation(&c, Some(&path)).unwrap();
    let n = out.trace.len();
    assert_eq!(out.summary.end, RunEnd::Completed);
    assert_eq!(out.summary.dropped_records, 0);
    let rec = out.summary.recording.as_ref().unwrap();
    assert_eq!(rec.error, None);
    let periodic = n / 1000;
    assert_eq!(rec.written as usize, n + out.events.len() + periodic + 1);

    // Rust reader: the same records, bit for bit, events merged back.
    let run = read_run(&path).unwrap();
    assert!(run.complete && run.has_truth, "{:?}", run.damage);
    assert_eq!(run.ticks.len(), n);
    for (a, b) in run.ticks.iter().zip(&out.trace) {
        common::assert_bits_eq(a, b, "read_run");
    }
    assert_eq!(run.events.len(), out.events.len());
    let fin = run.diagnostics.last().unwrap();
    assert_eq!(fin.kind, "final");
    assert_eq!(fin.end_reason.as_deref(), Some("completed"));
    assert_eq!(fin.timing.ticks, n as u64);
    assert_eq!(run.config_json.as_deref(), Some(config_json(&c).as_str()));
    assert_eq!(run.metadata["version"], env!("CARGO_PKG_VERSION"));

    // Python, with the mcap package and json only.
    let Some(py) = common::python_with_mcap() else {
        return;
    };
    let v = common::python_read(&py, &path);
    assert_eq!(v["error"], Value::Null, "{}", v["error"]);
    assert_eq!(v["indexed"], true, "a finished file has its summary");
    assert_eq!(v["counts"]["/contact/state"], n as u64);
    assert_eq!(v["counts"]["/contact/events"], out.events.len() as u64);
    assert_eq!(v["counts"]["/contact/diagnostics"], (periodic + 1) as u64);
    assert_eq!(
        v["schemas"]["/contact/state"],
        serde_json::json!(["jsonschema", "json", "contact_rs.State"])
    );
    let states = v["messages"]["/contact/state"].as_array().unwrap();
    for k in [0, n / 3, n / 2, n - 1] {
        let (py, r) = (&states[k], &out.trace[k]);
        assert_eq!(py["tick"], r.tick);
        for (name, want) in [
            ("t", r.t),
            ("force", r.measurement.force),
            ("force_desired", r.force_desired),
            ("command", r.output.command),
            ("u_a", r.output.terms.u_a),
            ("truth_f_e", r.truth.f_e),
        ] {
            let got = py[name].as_f64().unwrap();
            assert_eq!(got.to_bits(), want.to_bits(), "python {name} at tick {k}");
        }
        assert_eq!(py["mode"], r.output.mode.code());
        assert_eq!(py["mode_name"], r.output.mode.name());
    }
    let ev = &v["messages"]["/contact/events"][0];
    assert_eq!(ev["cause"], "contact");
    let diag = v["messages"]["/contact/diagnostics"].as_array().unwrap();
    let last = diag.last().unwrap();
    assert_eq!(last["kind"], "final");
    assert_eq!(last["ticks"], n as u64);
    assert!(last["period_jitter"]["p99_ns"].is_u64());
    assert!(last["compute"]["max_ns"].as_u64().unwrap() > 0);
    let meta = &v["metadata"];
    assert_eq!(meta["contact_rs.run"]["version"], env!("CARGO_PKG_VERSION"));
    let conf: Value =
        serde_json::from_str(meta["contact_rs.config"]["json"].as_str().unwrap()).unwrap();
    assert_eq!(conf["controller"]["feedback"], "accel_velocity");
    assert_eq!(conf["dt"], c.dt);
}

#[test]
fn a_recording_replays_from_its_own_configuration_bit_for_bit() {
    let dir = common::tmp_dir("replay");
    let mut noisy = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    noisy.plant.sensors.force.noise = 0.02;
    noisy.plant.sensors.accelerometer.noise = 1e-3;
    noisy.plant.seed = u64::MAX - 2;
    let mut configs = vec![noisy];
    for s in Surface::ALL {
        for f in Feedback::ALL {
            configs.push(paper::<f64>(s, f));
        }
    }
    configs.push(contact_core::scenario::pulse::<f64>(
        Surface::Cardboard,
        Feedback::AccelVelocity,
    ));
    for (i, c) in configs.iter().enumerate() {
        let path = dir.join(format!("run{i}.mcap"));
        run_simulation(c, Some(&path)).unwrap();
        let rec = read_run(&path).unwrap();
        let back = rec.config().unwrap();
        assert_eq!(&back, c, "run {i}: the configuration reads back equal");
        // Replayed without contact-io: the plain simulation of the recorded configuration.
        let mut sim = contact_core::sim::Simulation::new(&back).unwrap();
        let mut replay = Vec::new();
        sim.run(|r| replay.push(*r));
        assert_eq!(replay.len(), rec.ticks.len());
        for (a, b) in rec.ticks.iter().zip(&replay) {
            common::assert_bits_eq(a, b, &format!("replay of run {i}"));
        }
    }
}

#[test]
fn non_finite_values_read_back_bit_for_bit() {
    // The force turns NaN at tick 300: the controller faults and the NaN is in the file.
    let c = cfg();
    let dir = common::tmp_dir("nonfinite");
    let path = dir.join("nan.mcap");
    let recorder = RecorderOptions::new(config_json(&c))
        .run_metadata(run_metadata(c.dt, &[]))
        .create(&path)
        .unwrap();
    let mut rig = FaultRig::new(SimRig::new(&c).unwrap(), Fault::NonFinite { after: 300 });
    let mut ctl = controller_for(&c).unwrap();
    let mut trace = Vec::new();
    Runner::new(RunnerConfig::from_sim(&c))
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |r| trace.push(*r))
        .expect("the run starts");
    let nan_force = trace
        .iter()
        .filter(|r| r.measurement.force.is_nan())
        .count();
    assert!(nan_force > 0, "the fault put a NaN in the trace");
    let run = read_run(&path).unwrap();
    assert!(run.complete, "{:?}", run.damage);
    assert_eq!(run.ticks.len(), trace.len());
    for (a, b) in run.ticks.iter().zip(&trace) {
        common::assert_bits_eq(a, b, "non-finite read_run");
    }
    // Unlimited command limits (inf) come back from the configuration too.
    assert_eq!(run.config().unwrap(), c);
}

#[test]
fn the_python_halves_fail_rather_than_skip_when_contact_python_is_set() {
    let no_python =
        std::panic::catch_unwind(|| common::python_for(Some("/nonexistent/bin/python3".into())));
    assert!(no_python.is_err(), "a missing CONTACT_PYTHON must fail");
    // `false` runs and fails as an interpreter without mcap does.
    let no_mcap = std::panic::catch_unwind(|| common::python_for(Some("false".into())));
    assert!(no_mcap.is_err(), "a CONTACT_PYTHON without mcap must fail");
}

#[test]
fn an_uncreatable_recording_path_fails_before_the_run() {
    let dir = common::tmp_dir("nopath");
    let path = dir.join("no/such/dir/run.mcap");
    match run_simulation(&cfg(), Some(&path)) {
        Err(IoError::Record(RecordError::Create { path: p, source })) => {
            assert_eq!(p, path);
            assert_eq!(source.kind(), io::ErrorKind::NotFound);
        }
        other => panic!("expected a create error, got {other:?}"),
    }
    assert!(!path.exists());
}

fn options(c: &SimConfig<f64>) -> RecorderOptions {
    RecorderOptions::new(config_json(c)).run_metadata(run_metadata(
        c.dt,
        &[("scenario", "cardboard/accel_velocity".into())],
    ))
}

fn recorder_on(disk: &Disk, options: RecorderOptions) -> Recorder {
    options.create_writer(disk.clone()).unwrap()
}

#[test]
fn a_full_disk_ends_the_run_with_zero_torque_and_a_readable_file() {
    let c = cfg();
    let disk = Disk::new(24 * 1024, Duration::ZERO);
    let options = options(&c).flush_every(Duration::from_millis(10));
    let mut rc = RunnerConfig::from_sim(&c);
    rc.pacing = LoopPacing::HostClock;
    rc.max_consecutive_misses = 0;
    let (s, trace, rig) = run_with(&c, rc, recorder_on(&disk, options));
    assert!(
        matches!(s.end, RunEnd::Recorder { tick } if tick + 1 == s.ticks),
        "{:?}",
        s.end
    );
    assert!(s.ticks < c.ticks(), "ended mid-run");
    assert_eq!((rig.stops, rig.last_command), (1, Some(0.0)));
    let err = s.recording.as_ref().unwrap().error.as_deref().unwrap();
    assert!(err.contains("disk full"), "{err}");

    // What reached the disk is readable up to the last complete chunk, in Rust and Python.
    let bytes = disk.bytes();
    assert_eq!(bytes.len(), 24 * 1024);
    let run = read_bytes(&bytes).unwrap();
    assert!(!run.complete);
    assert!(run.config_json.is_some());
    assert!(!run.ticks.is_empty(), "nothing readable");
    for (a, b) in run.ticks.iter().zip(&trace) {
        common::assert_bits_eq(a, b, "after disk full");
    }
    let Some(py) = common::python_with_mcap() else {
        return;
    };
    let dir = common::tmp_dir("diskfull");
    let path = dir.join("full.mcap");
    std::fs::write(&path, &bytes).unwrap();
    let v = common::python_read(&py, &path);
    assert_eq!(v["indexed"], false);
    assert_eq!(
        v["counts"]["/contact/state"].as_u64(),
        Some(run.ticks.len() as u64),
        "{v:#}"
    );
    assert!(v["metadata"]["contact_rs.config"]["json"].is_string());
}

#[test]
fn a_full_queue_counts_every_lost_record() {
    let c = cfg();
    // A disk stalling 5 x 200 ms stalls the writer thread; a clock-paced tick never waits for
    // it (an unpaced run would wait and lose nothing).
    let disk = Disk::new(u64::MAX, Duration::from_millis(200));
    let options = options(&c).queue(8).flush_every(Duration::from_millis(1));
    let rc = RunnerConfig {
        pacing: LoopPacing::HostClock,
        max_consecutive_misses: 0,
        ..RunnerConfig::from_sim(&c)
    };
    let (s, trace, _) = run_with(&c, rc, recorder_on(&disk, options));
    assert_eq!(s.end, RunEnd::Completed);
    let rec = s.recording.as_ref().unwrap();
    assert!(s.dropped_records > 100, "dropped {}", s.dropped_records);
    assert_eq!(rec.dropped, s.dropped_records);
    let events = trace.iter().filter(|r| r.output.event.is_some()).count() as u64;
    let attempted = s.ticks + events + s.ticks / 1000 + 1;
    assert_eq!(
        rec.written + rec.dropped,
        attempted,
        "every record written or counted"
    );
    // The loss is in the file's final diagnostics too, and the file does not read complete.
    let run = read_bytes(&disk.bytes()).unwrap();
    assert!(!run.complete);
    assert_eq!(run.dropped_records, s.dropped_records);
    let fin = run.diagnostics.last().unwrap();
    assert_eq!(fin.kind, "final");
    assert!(fin.dropped > 100 && fin.dropped <= s.dropped_records);
    // Whole records are lost, never corrupted: what is in the file is the trace's.
    assert!(run.ticks.len() < trace.len());
    for r in &run.ticks {
        common::assert_bits_eq(r, &trace[r.tick as usize], "after losses");
    }
}
