//! The runner's timing figures, deadline-miss limit, watchdog and stop
//! request, and every backend fault ending in zero torque with a typed reason.

mod common;

use contact_core::controller::{Cause, Feedback};
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::fault::{Fault, FaultRig};
use contact_io::hal::{ErrorKind, ErrorType, Rig};
use contact_io::runner::Phase;
use contact_io::{controller_for, LoopPacing, RunEnd, RunSummary, Runner, RunnerConfig, SimRig};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn cfg() -> SimConfig<f64> {
    paper::<f64>(Surface::Steel, Feedback::AccelVelocity)
}

fn run_fault(fault: Fault, rc: RunnerConfig) -> (RunSummary, FaultRig<SimRig>, Vec<f64>) {
    let c = cfg();
    let mut rig = FaultRig::new(SimRig::new(&c).unwrap(), fault);
    let mut ctl = controller_for(&c).unwrap();
    let mut commands = Vec::new();
    let s = Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, None, |r| {
            commands.push(r.output.command)
        })
        .expect("the run starts");
    (s, rig, commands)
}

#[test]
fn a_read_error_stops_with_zero_torque_and_a_typed_reason() {
    let (s, rig, _) = run_fault(
        Fault::ReadError {
            after: 250,
            kind: ErrorKind::Timeout,
        },
        RunnerConfig::from_sim(&cfg()),
    );
    assert_eq!(
        s.end,
        RunEnd::Backend {
            tick: 250,
            phase: Phase::Read,
            kind: ErrorKind::Timeout
        }
    );
    assert!(s.end.is_fault());
    assert_eq!(s.ticks, 250);
    assert_eq!(rig.stops, 1, "zero torque commanded once");
    assert_eq!(rig.last_command, Some(0.0));
    assert_eq!(rig.inner().last_command(), 0.0);
    assert_eq!(rig.writes, 250);
}

#[test]
fn a_write_error_stops_with_zero_torque() {
    let (s, rig, _) = run_fault(
        Fault::WriteError {
            after: 10,
            kind: ErrorKind::Disconnected,
        },
        RunnerConfig::from_sim(&cfg()),
    );
    assert_eq!(
        s.end,
        RunEnd::Backend {
            tick: 10,
            phase: Phase::Write,
            kind: ErrorKind::Disconnected
        }
    );
    assert_eq!(s.ticks, 10);
    assert_eq!((rig.stops, rig.last_command), (1, Some(0.0)));
}

#[test]
fn a_nan_sensor_latches_the_controller_fault_and_ends_the_run() {
    let (s, rig, commands) = run_fault(
        Fault::NonFinite { after: 100 },
        RunnerConfig::from_sim(&cfg()),
    );
    assert_eq!(
        s.end,
        RunEnd::ControllerFault {
            tick: 100,
            cause: Cause::NonFiniteSensor
        }
    );
    assert_eq!(commands.len(), 101);
    // The run's verdict says so too (as the simulation's does).
    assert_eq!(s.report.verdict, contact_core::metrics::Verdict::Fault);
    assert_eq!(s.report.fault_time, Some(100.0 * cfg().dt));
    assert_eq!(commands[100], 0.0, "fault tick commands zero, never NaN");
    assert!(commands.iter().all(|c| c.is_finite()));
    assert_eq!((rig.stops, rig.last_command), (1, Some(0.0)));
}

#[test]
fn a_stalled_read_trips_the_watchdog_and_its_hook() {
    let hits = Arc::new(AtomicU32::new(0));
    let h = Arc::clone(&hits);
    let mut rc = RunnerConfig::from_sim(&cfg());
    rc.watchdog = Some(Duration::from_millis(30));
    let c = cfg();
    let mut rig = FaultRig::new(
        SimRig::new(&c).unwrap(),
        Fault::Stall {
            at: 50,
            duration: Duration::from_millis(150),
        },
    );
    let mut ctl = controller_for(&c).unwrap();
    let s = Runner::new(rc)
        .unwrap()
        .with_watchdog_hook(Arc::new(move || {
            h.fetch_add(1, Ordering::SeqCst);
        }))
        .run_simulated(&mut rig, &mut ctl, None, |_| {})
        .expect("the run starts");
    assert_eq!(s.end, RunEnd::Watchdog { tick: 50 });
    assert_eq!(hits.load(Ordering::SeqCst), 1, "hook ran once");
    assert_eq!((rig.stops, rig.last_command), (1, Some(0.0)));
}

#[test]
fn a_fed_watchdog_does_not_trip() {
    let mut rc = RunnerConfig::from_sim(&cfg());
    rc.watchdog = Some(Duration::from_millis(200));
    let (s, _, _) = run_fault(Fault::None, rc);
    assert_eq!(s.end, RunEnd::Completed);
}

#[test]
fn a_stop_request_ends_the_run_cleanly() {
    let c = cfg();
    let mut rc = RunnerConfig::from_sim(&c);
    rc.ticks = None; // forever
    rc.pacing = LoopPacing::HostClock;
    rc.max_consecutive_misses = 0; // a loaded machine must not end it first
    let runner = Runner::new(rc).unwrap();
    let stop = runner.stop_handle();
    let mut rig = FaultRig::new(SimRig::new(&c).unwrap(), Fault::None);
    let mut ctl = controller_for(&c).unwrap();
    std::thread::spawn(move || {
        std::thread::sleep(Duration::from_millis(100));
        stop.store(true, Ordering::SeqCst);
    });
    let t0 = Instant::now();
    let s = runner
        .run_simulated(&mut rig, &mut ctl, None, |_| {})
        .expect("the run starts");
    assert!(matches!(s.end, RunEnd::Stopped { tick } if tick == s.ticks));
    assert!(!s.end.is_fault());
    assert!(t0.elapsed() < Duration::from_secs(2));
    // Host-paced at 1 kHz for ~100 ms.
    assert!((50..=200).contains(&s.ticks), "{} ticks", s.ticks);
    assert_eq!((rig.stops, rig.last_command), (1, Some(0.0)));
}

/// A rig whose reads take 3 ms: every 1 ms deadline is missed.
struct Slow(SimRig, bool);
impl ErrorType for Slow {
    type Error = core::convert::Infallible;
}
impl Rig for Slow {
    fn read(&mut self) -> Result<contact_core::controller::Measurement<f64>, Self::Error> {
        std::thread::sleep(Duration::from_millis(3));
        self.0.read()
    }
    fn write(&mut self, c: f64) -> Result<(), Self::Error> {
        self.0.write(c)
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.0.stop()
    }
    fn drives_clock(&self) -> bool {
        self.1
    }
}

#[test]
fn consecutive_deadline_misses_stop_the_run() {
    for (pacing, drives) in [(LoopPacing::HostClock, false), (LoopPacing::Auto, true)] {
        let c = cfg();
        let mut rc = RunnerConfig::from_sim(&c);
        rc.pacing = pacing;
        rc.max_consecutive_misses = 5;
        let mut rig = Slow(SimRig::new(&c).unwrap(), drives);
        let mut ctl = controller_for(&c).unwrap();
        let s = Runner::new(rc)
            .unwrap()
            .run(&mut rig, &mut ctl, None, |_| {})
            .expect("the run starts");
        // Backend-driven: the tick starts when the frame arrives, so a slow read is no miss.
        if drives {
            assert_eq!(s.end, RunEnd::Completed, "backend clock");
            assert!(s.timing.period_jitter.p50_ns > 1_500_000, "{:?}", s.timing);
            continue;
        }
        assert_eq!(
            s.end,
            RunEnd::DeadlineMisses {
                tick: 4,
                consecutive: 5
            }
        );
        assert_eq!(s.timing.deadline_misses, 5);
        assert_eq!(s.timing.max_consecutive_misses, 5);
        assert!(
            s.timing.compute.p50_ns >= 3_000_000,
            "{:?}",
            s.timing.compute
        );
        assert_eq!(rig.0.last_command(), 0.0);
    }
}

#[test]
fn host_paced_one_khz_keeps_time_and_reports_jitter() {
    let mut c = cfg();
    c.duration = 2.0;
    let mut rc = RunnerConfig::from_sim(&c);
    rc.pacing = LoopPacing::HostClock;
    rc.max_consecutive_misses = 0; // measure, don't stop (shared 2-core machine)
    let mut rig = SimRig::new(&c).unwrap();
    let mut ctl = controller_for(&c).unwrap();
    let t0 = Instant::now();
    let s = Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, None, |_| {})
        .expect("the run starts");
    let wall = t0.elapsed().as_secs_f64();
    assert_eq!(s.end, RunEnd::Completed);
    assert_eq!(s.ticks, 2000);
    // Absolute deadlines: never early (the last tick is released at 1.999 s), and late ticks
    // are caught up instead of shifting every later release (no drift). The bound is loose:
    // timing figures are measured, not asserted, on a shared machine.
    assert!((1.999..3.0).contains(&wall), "wall {wall} s");
    let j = s.timing.period_jitter;
    assert_eq!(j.count, 1999);
    assert!(j.p50_ns <= j.p99_ns && j.p99_ns <= j.max_ns);
    assert!(j.max_ns > 0 && s.timing.compute.count == 2000);
    eprintln!(
        "host-paced 1 kHz, 2 s: wall {wall:.4} s, misses {} (max run {}), jitter p50/p99/max {}/{}/{} ns, compute p50/p99/max {}/{}/{} ns",
        s.timing.deadline_misses,
        s.timing.max_consecutive_misses,
        j.p50_ns,
        j.p99_ns,
        j.max_ns,
        s.timing.compute.p50_ns,
        s.timing.compute.p99_ns,
        s.timing.compute.max_ns
    );
}
