//! What the runner gives the recorder and the caller: an unpaced run loses no record however
//! far it outruns the writer; mode events beyond the preallocated list are counted, never
//! allocated on the tick path; a run that cannot start fails before its first tick.

mod common;

use allocation_counter::measure;
use contact_core::controller::Feedback;
use contact_core::controller::Measurement;
use contact_core::scenario::{paper, Surface};
use contact_core::sim::SimConfig;
use contact_io::hal::{ErrorType, Rig};
use contact_io::reader::read_run;
use contact_io::recorder::run_metadata;
use contact_io::runner::StartError;
use contact_io::{
    config_json, controller_for, run_simulation, LoopPacing, RecorderOptions, RunEnd, Runner,
    RunnerConfig, SimRig,
};
use std::time::Duration;

#[test]
fn every_tick_of_a_60_s_unpaced_recording_is_in_the_file() {
    let mut cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    cfg.duration = 60.0;
    let dir = common::tmp_dir("unpaced60");
    let path = dir.join("run.mcap");
    let out = run_simulation(&cfg, Some(&path)).unwrap();
    assert_eq!(out.summary.end, RunEnd::Completed);
    assert_eq!(out.summary.ticks, 60_000);
    assert_eq!(out.summary.dropped_records, 0);
    let run = read_run(&path).unwrap();
    assert!(run.complete, "{:?}", run.damage);
    assert_eq!(run.dropped_records, 0);
    assert_eq!(run.ticks.len(), 60_000);
    for (k, r) in run.ticks.iter().enumerate() {
        assert_eq!(r.tick, k as u64);
    }
    // An unpaced run keeps no period: no jitter to report.
    assert_eq!(out.summary.timing.period_jitter.count, 0);
    // Log times are wall-clock: the run's Unix start plus the tick time.
    let started: u64 = run.metadata["started_unix_ns"].parse().unwrap();
    assert!(started > 1_600_000_000_000_000_000, "{started}");
}

/// A simulated rig whose sensed force chatters across the contact threshold (0 N and 20 N,
/// 10 ticks each): a contact and a contact-lost event every 20 ticks.
struct Chattering(SimRig, u64);

impl ErrorType for Chattering {
    type Error = <SimRig as ErrorType>::Error;
}

impl Rig for Chattering {
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        let mut m = self.0.read()?;
        m.force = if (self.1 / 10).is_multiple_of(2) {
            0.0
        } else {
            20.0
        };
        self.1 += 1;
        Ok(m)
    }
    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        self.0.write(command)
    }
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.0.stop()
    }
}

fn chattering() -> SimConfig<f64> {
    let mut cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    cfg.duration = 60.0;
    cfg
}

fn chattering_rig(cfg: &SimConfig<f64>) -> Chattering {
    Chattering(SimRig::new(cfg).unwrap(), 0)
}

#[test]
fn events_beyond_the_list_are_counted_without_allocating() {
    let cfg = chattering();
    let rc = RunnerConfig {
        max_events: 2,
        ..RunnerConfig::from_sim(&cfg)
    };
    let runner = Runner::new(rc).unwrap();
    let mut rig = chattering_rig(&cfg);
    let mut ctl = controller_for(&cfg).unwrap();
    let mut all = 0u64;
    let s = runner
        .run(&mut rig, &mut ctl, None, |r| {
            all += u64::from(r.output.event.is_some())
        })
        .unwrap();
    assert!(all > 2, "the scenario has {all} events");
    assert_eq!(s.events.len(), 2);
    assert_eq!(s.dropped_events, all - 2);
}

#[test]
fn more_than_1024_events_do_not_allocate_on_the_tick_path() {
    // Allocations counted over a short and a long run: the difference is the tick path's.
    let cfg = chattering();
    let count = |ticks: u64, max_events: usize| {
        let rc = RunnerConfig {
            ticks: Some(ticks),
            max_events,
            ..RunnerConfig::from_sim(&cfg)
        };
        let runner = Runner::new(rc).unwrap();
        let mut rig = chattering_rig(&cfg);
        let mut ctl = controller_for(&cfg).unwrap();
        let mut summary = None;
        let allocs = measure(|| {
            summary = Some(runner.run(&mut rig, &mut ctl, None, |_| {}).unwrap());
        })
        .count_total;
        (allocs, summary.unwrap())
    };
    // Bound 0: every event overflows the list.
    let (a, s1) = count(2_000, 0);
    let (b, s2) = count(20_000, 0);
    assert!(s2.dropped_events > s1.dropped_events && s2.events.is_empty());
    assert_eq!(a, b, "allocations grow with ticks and dropped events");
    // The default bound of 1024, passed by far: the list fills, then counts.
    let (c, s3) = count(2_000, 1024);
    let (d, s4) = count(60_000, 1024);
    assert!(
        s3.events.len() < 1024,
        "{} events in 2000 ticks",
        s3.events.len()
    );
    assert_eq!(s4.events.len(), 1024);
    assert!(s4.dropped_events > 1000, "{} dropped", s4.dropped_events);
    assert_eq!(
        c, d,
        "the 1024-event list is allocated once, before the first tick"
    );
}

#[test]
fn a_paced_run_that_drops_records_says_so_in_the_file() {
    let cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    let dir = common::tmp_dir("paced_drops");
    let path = dir.join("run.mcap");
    // A ring of 4 drained every 50 ms cannot hold 1 kHz.
    let recorder = RecorderOptions::new(config_json(&cfg))
        .run_metadata(run_metadata(cfg.dt, &[]))
        .queue(4)
        .drain_every(Duration::from_millis(50))
        .create(&path)
        .unwrap();
    let rc = RunnerConfig {
        ticks: Some(300),
        pacing: LoopPacing::HostClock,
        max_consecutive_misses: 0,
        ..RunnerConfig::from_sim(&cfg)
    };
    let mut rig = SimRig::new(&cfg).unwrap();
    let mut ctl = controller_for(&cfg).unwrap();
    let s = Runner::new(rc)
        .unwrap()
        .run_simulated(&mut rig, &mut ctl, Some(recorder), |_| {})
        .unwrap();
    assert!(s.dropped_records > 0);
    let run = read_run(&path).unwrap();
    assert!(
        !run.complete,
        "a recording that lost records is not complete"
    );
    assert_eq!(run.dropped_records, s.dropped_records);
    assert_eq!(run.diagnostics.last().unwrap().dropped, s.dropped_records);
}

#[test]
fn an_unstartable_watchdog_is_an_error_before_the_first_tick() {
    let cfg: SimConfig<f64> = paper(Surface::Steel, Feedback::AccelVelocity);
    let rc = RunnerConfig {
        watchdog: Some(Duration::from_millis(50)),
        ..RunnerConfig::from_sim(&cfg)
    };
    // A stack no system can map: the watchdog thread cannot start.
    let runner = Runner::new(rc).unwrap().with_watchdog_stack(usize::MAX / 2);
    let mut rig = SimRig::new(&cfg).unwrap();
    let mut ctl = controller_for(&cfg).unwrap();
    let mut ticks = 0;
    let r = runner.run_simulated(&mut rig, &mut ctl, None, |_| ticks += 1);
    assert!(matches!(r, Err(StartError::Watchdog(_))), "{r:?}");
    assert!(r.unwrap_err().to_string().contains("watchdog"));
    assert_eq!(ticks, 0, "no tick ran");
}
