//! The loop runner over the serial backend: lockstep runs equal the in-process `Simulation`
//! bit for bit, and link faults end the run with a typed reason after a zero-torque STOP.

use contact_core::controller::{Controller, Feedback};
use contact_core::scenario::{self, Surface};
use contact_core::sim::{SimConfig, Simulation};
use contact_io::emulator::{Emulator, EmulatorConfig, EmulatorReport, Faults, SessionEnd};
use contact_io::hal::ErrorKind;
use contact_io::runner::{LoopPacing, Phase, RunEnd, RunSummary, Runner, RunnerConfig};
use contact_io::serial::SerialRig;
use contact_io::wire::flags;
use std::time::{Duration, Instant};

fn cfg() -> SimConfig<f64> {
    scenario::paper::<f64>(Surface::Steel, Feedback::AccelVelocity)
}

fn controller(cfg: &SimConfig<f64>) -> Controller<f64> {
    let kinematics = cfg.plant.kinematics();
    Controller::new(&cfg.controller, &kinematics, cfg.dt).unwrap()
}

/// Run the runner (device-paced) over the emulator with `faults`; check every record against
/// the simulation while they agree.
fn run(faults: Faults) -> (RunSummary, EmulatorReport, u64) {
    let cfg = cfg();
    let emulator = Emulator::new(&cfg, EmulatorConfig::lockstep().with_faults(faults))
        .unwrap()
        .spawn_pty()
        .unwrap();
    let mut rig = SerialRig::open_with_timeout(emulator.path(), 115_200, timeout(&faults)).unwrap();
    let runner = Runner::new(RunnerConfig {
        pacing: LoopPacing::Auto,
        // Lockstep equality is not about timing; a loaded test machine must not end the run.
        max_consecutive_misses: 0,
        ..RunnerConfig::from_sim(&cfg)
    })
    .unwrap();
    let mut sim = Simulation::new(&cfg).unwrap();
    let mut matched = 0u64;
    let summary = runner
        .run(&mut rig, &mut controller(&cfg), None, |rec| {
            let s = sim.step().unwrap();
            assert_eq!(rec.tick, s.tick);
            assert_eq!(rec.t.to_bits(), s.t.to_bits(), "t at {}", s.tick);
            assert_eq!(
                rec.measurement.force.to_bits(),
                s.measurement.force.to_bits()
            );
            assert_eq!(
                rec.measurement.position.to_bits(),
                s.measurement.position.to_bits()
            );
            assert_eq!(
                rec.measurement.velocity.to_bits(),
                s.measurement.velocity.to_bits()
            );
            assert_eq!(
                rec.measurement.acceleration.to_bits(),
                s.measurement.acceleration.to_bits()
            );
            assert_eq!(rec.output.command.to_bits(), s.output.command.to_bits());
            assert_eq!(rec.output.mode, s.output.mode);
            matched += 1;
        })
        .expect("the run starts");
    (summary, emulator.join(), matched)
}

/// Generous on a loaded 2-core test machine; short only where the device goes silent.
fn timeout(faults: &Faults) -> Duration {
    if faults.go_silent.is_some() {
        Duration::from_millis(100)
    } else {
        Duration::from_secs(2)
    }
}

fn zero_stop_last(report: &EmulatorReport) {
    let last = report.last_command.unwrap();
    assert_eq!((last.command, last.flags & flags::STOP), (0.0, flags::STOP));
}

#[test]
fn runner_over_serial_completes_and_equals_simulation() {
    let t0 = Instant::now();
    let (summary, device, matched) = run(Faults::default());
    let rate = matched as f64 / t0.elapsed().as_secs_f64();
    eprintln!(
        "runner over pty: {rate:.0} ticks/s, timing {:?}",
        summary.timing
    );
    assert_eq!(summary.end, RunEnd::Completed);
    assert_eq!(summary.ticks, cfg().ticks());
    assert_eq!(matched, cfg().ticks());
    assert_eq!(summary.stop_error, None);
    assert_eq!(device.end, SessionEnd::Stopped);
    assert_eq!(device.ticks, cfg().ticks());
    zero_stop_last(&device);
    assert!(summary.report.peak_force > 0.0, "the run made contact");
}

#[test]
fn corrupted_frame_ends_the_run_with_checksum() {
    let (summary, device, matched) = run(Faults {
        corrupt_crc: Some(120),
        ..Faults::default()
    });
    assert_eq!(
        summary.end,
        RunEnd::Backend {
            tick: 120,
            phase: Phase::Read,
            kind: ErrorKind::Checksum
        }
    );
    assert_eq!((summary.ticks, matched), (120, 120));
    assert_eq!(summary.stop_error, None);
    assert_eq!(device.end, SessionEnd::Stopped);
    zero_stop_last(&device);
}

/// A frame cut short, a repeated frame and a skipped sequence number each end the run at
/// their tick with their kind, after a zero-torque STOP; every earlier record equals the
/// simulation's.
#[test]
fn truncated_and_out_of_sequence_frames_end_the_run_with_their_kind() {
    let cases = [
        (
            Faults {
                truncate_frame: Some(90),
                ..Faults::default()
            },
            ErrorKind::Framing,
        ),
        (
            Faults {
                repeat_frame: Some(90),
                ..Faults::default()
            },
            ErrorKind::Sequence,
        ),
        (
            Faults {
                skip_sequence: Some(90),
                ..Faults::default()
            },
            ErrorKind::Sequence,
        ),
    ];
    for (faults, kind) in cases {
        let (summary, device, matched) = run(faults);
        assert_eq!(
            summary.end,
            RunEnd::Backend {
                tick: 90,
                phase: Phase::Read,
                kind
            },
            "{faults:?}"
        );
        assert_eq!((summary.ticks, matched), (90, 90), "{faults:?}");
        assert_eq!(summary.stop_error, None);
        assert_eq!(device.end, SessionEnd::Stopped);
        assert_eq!(
            device.ticks, 90,
            "{faults:?}: the plant advanced past the bad frame"
        );
        zero_stop_last(&device);
    }
}

#[test]
fn silent_device_ends_the_run_with_timeout() {
    let (summary, device, _) = run(Faults {
        go_silent: Some(300),
        ..Faults::default()
    });
    assert_eq!(
        summary.end,
        RunEnd::Backend {
            tick: 300,
            phase: Phase::Read,
            kind: ErrorKind::Timeout
        }
    );
    assert_eq!(summary.stop_error, None);
    assert_eq!(device.ticks, 300);
    zero_stop_last(&device);
}

#[test]
fn nan_frame_ends_the_run_with_non_finite() {
    let (summary, device, _) = run(Faults {
        nan_force: Some(10),
        ..Faults::default()
    });
    assert_eq!(
        summary.end,
        RunEnd::Backend {
            tick: 10,
            phase: Phase::Read,
            kind: ErrorKind::NonFinite
        }
    );
    zero_stop_last(&device);
}

#[test]
fn hang_up_ends_the_run_with_disconnected() {
    let (summary, device, _) = run(Faults {
        hang_up: Some(50),
        ..Faults::default()
    });
    assert_eq!(
        summary.end,
        RunEnd::Backend {
            tick: 50,
            phase: Phase::Read,
            kind: ErrorKind::Disconnected
        }
    );
    // The STOP could not be delivered: the runner says so.
    assert_eq!(summary.stop_error, Some(ErrorKind::Disconnected));
    assert_eq!(device.end, SessionEnd::InjectedHangUp);
}
