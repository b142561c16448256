//! What a clock-paced run reports about its own pacing and thread (the wake-up latency of every
//! sleep, the control thread's page faults and context switches), the recorder hand-off's
//! warm-up (`Recorder::prepare` never shows in the file) and the writer thread pinned to a CPU.

use contact_core::controller::Feedback;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::{SimConfig, Simulation, TickRecord};
use contact_io::reader::read_run;
use contact_io::recorder::{run_metadata, RecordError, StateMsg};
use contact_io::{
    config_json, controller_for, LoopPacing, RecorderOptions, Runner, RunnerConfig, SimRig,
};
use std::path::PathBuf;
use std::time::Duration;

fn cfg() -> SimConfig<f64> {
    paper::<f64>(Surface::Steel, Feedback::AccelVelocity)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("contact-wakeup-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join("run.mcap")
}

fn options() -> RecorderOptions {
    let c = cfg();
    RecorderOptions::new(config_json(&c)).run_metadata(run_metadata(c.dt, &[]))
}

#[test]
fn a_clock_paced_run_measures_every_sleep_and_an_unpaced_one_none() {
    let c = cfg();
    for (pacing, ticks) in [(LoopPacing::HostClock, 200u64), (LoopPacing::Unpaced, 200)] {
        let spin = Duration::from_micros(300);
        let rc = RunnerConfig {
            ticks: Some(ticks),
            pacing,
            spin,
            max_consecutive_misses: 0,
            ..RunnerConfig::from_sim(&c)
        };
        let mut rig = SimRig::new(&c).unwrap();
        let mut ctl = controller_for(&c).unwrap();
        let s = Runner::new(rc)
            .unwrap()
            .run_simulated(&mut rig, &mut ctl, None, |_| {})
            .unwrap();
        assert_eq!(s.ticks, ticks);
        let w = s.wakeup;
        let t = s.thread.expect("/proc on Linux");
        if pacing == LoopPacing::HostClock {
            // Tick 0 is released at the start (no sleep); a wake-up point already passed (a
            // long stall) skips the sleep too, but never most of them.
            assert!(w.count > ticks / 2 && w.count < ticks, "{w:?}");
            assert_eq!(w.spin_ns, 300_000);
            assert!(w.p50_ns <= w.p99_ns && w.p99_ns <= w.p999_ns && w.p999_ns <= w.max_ns);
            assert!(w.late <= w.count);
            // Each sleep is a voluntary switch.
            assert!(t.voluntary_switches >= w.count, "{t:?} {w:?}");
        } else {
            assert_eq!((w.count, w.late, w.max_ns), (0, 0, 0), "{w:?}");
            assert_eq!(s.timing.period_jitter.count, 0);
        }
    }
}

#[test]
fn prepare_touches_the_next_slot_but_never_reaches_the_file() {
    let c = cfg();
    let mut sim = Simulation::new(&c).unwrap();
    let mut trace: Vec<TickRecord<f64>> = Vec::new();
    sim.run(|r| trace.push(*r));
    trace.truncate(300);
    let path = tmp("prepare");
    // A small ring, wrapped many times: every slot is prepared and pushed again.
    let mut rec = options()
        .queue(8)
        .drain_every(Duration::from_micros(200))
        .create(&path)
        .unwrap();
    for r in &trace {
        rec.prepare();
        rec.prepare();
        while !rec.record_state(StateMsg {
            record: *r,
            has_truth: true,
        }) {
            // A full ring counts a drop: this test wants every record, so it waits, as a loop
            // not paced by a clock does, and discounts the drops below.
            std::thread::sleep(Duration::from_micros(100));
            rec.prepare();
        }
    }
    rec.prepare();
    let dropped = rec.dropped();
    let summary = rec.finish();
    assert_eq!(summary.written, trace.len() as u64, "{summary:?}");
    assert_eq!(summary.dropped, dropped);
    let back = read_run(&path).unwrap();
    assert!(
        back.events.is_empty() && back.diagnostics.is_empty(),
        "no prepared filler became a message"
    );
    assert_eq!(back.ticks.len(), trace.len());
    for (got, want) in back.ticks.iter().zip(&trace) {
        let mut want = *want;
        // The reader merges events back from /contact/events: none was recorded here.
        want.output.event = None;
        assert_eq!(got.tick, want.tick);
        assert_eq!(format!("{got:?}"), format!("{want:?}"));
    }
}

/// The CPUs a thread of this process may run on (`Cpus_allowed_list`), by its name.
fn allowed_cpus(name: &str) -> Option<String> {
    for t in std::fs::read_dir("/proc/self/task").unwrap() {
        let dir = t.unwrap().path();
        let comm = std::fs::read_to_string(dir.join("comm")).unwrap_or_default();
        if comm.trim() == name {
            let status = std::fs::read_to_string(dir.join("status")).unwrap();
            return status
                .lines()
                .find_map(|l| l.strip_prefix("Cpus_allowed_list:"))
                .map(|v| v.trim().to_string());
        }
    }
    None
}

#[test]
fn the_writer_thread_runs_on_the_cpu_asked_for_and_an_impossible_one_is_refused() {
    let rec = options().writer_cpu(Some(0)).create(tmp("pinned")).unwrap();
    // The name keeps 15 bytes.
    assert_eq!(allowed_cpus("contact-recorde").as_deref(), Some("0"));
    assert_eq!(rec.finish().error, None);

    let e = options()
        .writer_cpu(Some(100_000))
        .create(tmp("impossible"))
        .unwrap_err();
    assert!(
        matches!(
            e,
            RecordError::WriterCpu {
                cpu: 100_000,
                source: None
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("CPU 100000"), "{e}");
}
