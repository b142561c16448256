//! Link faults over a real pseudo-terminal: each surfaces as its typed `ErrorKind`, and the
//! host's zero-torque STOP reaches the device (on any fault the runner commands zero torque and
//! ends with a clear reason).

use contact_core::controller::Feedback;
use contact_core::scenario::{self, Surface};
use contact_core::sim::SimConfig;
use contact_io::emulator::{
    Emulator, EmulatorConfig, EmulatorHandle, EmulatorReport, Faults, SessionEnd,
};
use contact_io::hal::{Error as _, ErrorKind, Rig};
use contact_io::serial::{SerialError, SerialRig};
use contact_io::wire::WireError;
use std::time::{Duration, Instant};

/// The frame timeout where the device goes silent.
const TIMEOUT: Duration = Duration::from_millis(100);
/// Elsewhere: generous, so a loaded test machine gives no spurious timeout.
const GENEROUS: Duration = Duration::from_secs(2);

fn cfg() -> SimConfig<f64> {
    scenario::paper::<f64>(Surface::Steel, Feedback::AccelVelocity)
}

fn start(config: EmulatorConfig) -> (EmulatorHandle, SerialRig) {
    let emulator = Emulator::new(&cfg(), config).unwrap().spawn_pty().unwrap();
    let timeout = if config.faults.go_silent.is_some() {
        TIMEOUT
    } else {
        GENEROUS
    };
    let rig = SerialRig::open_with_timeout(emulator.path(), 115_200, timeout).unwrap();
    (emulator, rig)
}

/// A plain read -> write loop with a constant command until the first error. Returns the tick
/// of the error and the error.
fn read_until_fault(rig: &mut SerialRig, max: u64) -> (u64, SerialError) {
    for tick in 0..max {
        match rig.read() {
            Ok(_) => rig.write(0.01).unwrap(),
            Err(e) => return (tick, e),
        }
    }
    panic!("no fault in {max} ticks");
}

/// [`read_until_fault`], then at once STOP (as the runner does). Returns the tick of the
/// error, the error, and the stop's result.
fn run_until_fault(rig: &mut SerialRig, max: u64) -> (u64, SerialError, Result<(), SerialError>) {
    let (tick, e) = read_until_fault(rig, max);
    (tick, e, rig.stop())
}

fn stopped(report: &EmulatorReport) {
    assert_eq!(report.end, SessionEnd::Stopped);
    let last = report.last_command.unwrap();
    assert!(last.is_stop());
    assert_eq!(last.command, 0.0);
}

#[test]
fn corrupted_crc_is_checksum_and_host_stops() {
    let faults = Faults {
        corrupt_crc: Some(5),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(tick, 5);
    assert!(
        matches!(e, SerialError::Wire(WireError::Checksum { .. })),
        "{e:?}"
    );
    assert_eq!(e.kind(), ErrorKind::Checksum);
    stop.unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!(
        report.last_command.unwrap().seq,
        4,
        "STOP answers the last good frame"
    );
}

#[test]
fn truncated_frame_is_framing_and_host_stops() {
    let faults = Faults {
        truncate_frame: Some(6),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(tick, 6);
    assert_eq!(e, SerialError::Wire(WireError::Cobs), "{e:?}");
    assert_eq!(e.kind(), ErrorKind::Framing);
    stop.unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!(
        report.last_command.unwrap().seq,
        5,
        "STOP answers the last good frame"
    );
    assert_eq!(
        report.ticks, 6,
        "the plant did not advance on the cut frame"
    );
}

/// Free-running, the frame after a cut one follows on the line and decodes intact: the
/// truncation costs that one frame (the next read reports the gap it left, frame 21 where 20
/// was expected).
#[test]
fn free_running_truncated_frame_costs_one_frame() {
    let faults = Faults {
        truncate_frame: Some(20),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::free_running().with_faults(faults));
    let (tick, e) = read_until_fault(&mut rig, 1000);
    assert_eq!((tick, e.kind()), (20, ErrorKind::Framing), "{e:?}");
    assert_eq!(
        rig.read().unwrap_err(),
        SerialError::Wire(WireError::Sequence {
            expected: 20,
            received: 21
        })
    );
    rig.stop().unwrap();
    stopped(&emulator.join());
}

#[test]
fn repeated_frame_is_a_stale_sequence_number() {
    let faults = Faults {
        repeat_frame: Some(8),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(tick, 8);
    assert_eq!(
        e,
        SerialError::Wire(WireError::Sequence {
            expected: 8,
            received: 7
        })
    );
    assert_eq!(e.kind(), ErrorKind::Sequence);
    stop.unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!(report.last_command.unwrap().seq, 7);
}

#[test]
fn skipped_sequence_number_is_a_gap() {
    let faults = Faults {
        skip_sequence: Some(9),
        span: 3,
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(tick, 9);
    assert_eq!(
        e,
        SerialError::Wire(WireError::Sequence {
            expected: 9,
            received: 12
        })
    );
    assert_eq!(e.kind(), ErrorKind::Sequence);
    stop.unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!(report.last_command.unwrap().seq, 8);
    assert_eq!(report.ticks, 9);
}

/// With `elapse_lost_periods`, a lockstep device does not wait for answers to frames the host
/// cannot act on: three corrupted frames elapse three periods with the held command, and the
/// next frame follows at once.
#[test]
fn lockstep_device_elapses_the_periods_of_spoiled_frames() {
    let faults = Faults {
        corrupt_crc: Some(5),
        span: 3,
        ..Faults::default()
    };
    let config = EmulatorConfig::lockstep()
        .with_faults(faults)
        .elapsing_lost_periods();
    let (emulator, mut rig) = start(config);
    for _ in 0..5 {
        rig.read().unwrap();
        rig.write(0.02).unwrap();
    }
    for _ in 5..8 {
        assert_eq!(rig.read().unwrap_err().kind(), ErrorKind::Checksum);
    }
    // Frame 8 came without a command for 5, 6 or 7 (the host's own check reports the gap).
    assert_eq!(
        rig.read().unwrap_err(),
        SerialError::Wire(WireError::Sequence {
            expected: 5,
            received: 8
        })
    );
    rig.stop().unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!((report.ticks, report.lost_periods), (8, 3));
}

#[test]
fn silent_device_is_timeout_and_host_commands_zero() {
    let faults = Faults {
        go_silent: Some(10),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    for _ in 0..10 {
        rig.read().unwrap();
        rig.write(0.02).unwrap();
    }
    let t0 = Instant::now();
    let e = rig.read().unwrap_err();
    let waited = t0.elapsed();
    assert_eq!(e, SerialError::Timeout);
    assert_eq!(e.kind(), ErrorKind::Timeout);
    assert!(
        waited >= TIMEOUT && waited < 5 * TIMEOUT,
        "waited {waited:?}"
    );
    rig.stop().unwrap();
    let report = emulator.join();
    stopped(&report);
    assert_eq!(report.ticks, 10);
}

#[test]
fn nan_in_a_frame_is_non_finite() {
    let faults = Faults {
        nan_force: Some(3),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(
        (tick, e.clone()),
        (3, SerialError::NonFinite { field: "force" })
    );
    assert_eq!(e.kind(), ErrorKind::NonFinite);
    stop.unwrap();
    stopped(&emulator.join());
}

#[test]
fn hang_up_is_disconnected() {
    let faults = Faults {
        hang_up: Some(7),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::lockstep().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 100);
    assert_eq!(tick, 7);
    assert_eq!(e, SerialError::Disconnected);
    assert_eq!(e.kind(), ErrorKind::Disconnected);
    // Nobody is left to take the STOP.
    assert_eq!(stop.unwrap_err().kind(), ErrorKind::Disconnected);
    assert_eq!(emulator.join().end, SessionEnd::InjectedHangUp);
}

#[test]
fn host_closing_the_line_ends_the_device_session() {
    let (emulator, mut rig) = start(EmulatorConfig::lockstep());
    rig.read().unwrap();
    rig.write(0.0).unwrap();
    rig.read().unwrap();
    drop(rig);
    let report = emulator.join();
    assert_eq!(report.end, SessionEnd::ControllerHungUp);
    assert_eq!(report.ticks, 1);
}

#[test]
fn free_running_dropped_frame_is_a_sequence_gap() {
    let faults = Faults {
        drop_frame: Some(20),
        ..Faults::default()
    };
    let (emulator, mut rig) = start(EmulatorConfig::free_running().with_faults(faults));
    let (tick, e, stop) = run_until_fault(&mut rig, 1000);
    assert_eq!(tick, 20);
    assert_eq!(
        e,
        SerialError::Wire(WireError::Sequence {
            expected: 20,
            received: 21
        })
    );
    assert_eq!(e.kind(), ErrorKind::Sequence);
    stop.unwrap();
    stopped(&emulator.join());
}

#[test]
fn free_running_streams_at_the_period() {
    let (emulator, mut rig) = start(EmulatorConfig::free_running());
    let dt = rig.period();
    let n = 300u32;
    let t0 = Instant::now();
    for k in 0..n {
        rig.read().unwrap();
        assert_eq!(
            rig.time().unwrap(),
            f64::from(k) * dt,
            "device time is seq * dt"
        );
        // Answer only every other frame: a free-running device does not wait for commands.
        if k % 2 == 0 {
            rig.write(0.03).unwrap();
        }
    }
    let rate = f64::from(n - 1) / t0.elapsed().as_secs_f64();
    eprintln!("free-running: {rate:.0} frames/s at dt = {dt} s");
    // Paced by the device: neither much faster nor much slower than 1/dt.
    assert!(rate < 1.1 / dt && rate > 0.5 / dt, "rate {rate}");
    rig.stop().unwrap();
    let report = emulator.join();
    stopped(&report);
    assert!(report.commands >= u64::from(n / 2));
}

/// A port that blocks once, for `pause`, before its `at`-th write: the emulator's thread really
/// stops, as the whole process would under SIGSTOP.
struct Pausing<P> {
    inner: P,
    writes: u32,
    at: u32,
    pause: Duration,
}

impl<P: std::io::Read> std::io::Read for Pausing<P> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.inner.read(buf)
    }
}

impl<P: std::io::Write> std::io::Write for Pausing<P> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writes += 1;
        if self.writes == self.at {
            std::thread::sleep(self.pause);
        }
        self.inner.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

impl<P: contact_io::serial::Port> contact_io::serial::Port for Pausing<P> {
    fn set_read_timeout(&mut self, timeout: Duration) -> std::io::Result<()> {
        self.inner.set_read_timeout(timeout)
    }
}

/// The device stops for a second mid-run (free-running, the host's frame timeout is 100 ms):
/// the host times out and sends STOP; it repeats STOP until the device, back, reads it and
/// acknowledges. `stop()` returns only after the acknowledgement, and the device has seen the
/// STOP and holds zero torque.
#[test]
fn stop_is_acknowledged_after_the_device_pauses() {
    const PAUSE: Duration = Duration::from_secs(1);
    let (master, slave) = serialport::TTYPort::pair().unwrap();
    let device = Pausing {
        inner: master,
        writes: 0,
        at: 200,
        pause: PAUSE,
    };
    let mut emulator = Emulator::new(&cfg(), EmulatorConfig::free_running()).unwrap();
    let thread = std::thread::spawn(move || emulator.run(device));
    let mut rig = SerialRig::connect(slave, TIMEOUT).unwrap();
    let e = loop {
        match rig.read() {
            Ok(_) => rig.write(0.5).unwrap(),
            Err(e) => break e,
        }
    };
    assert_eq!(e.kind(), ErrorKind::Timeout, "{e:?}");
    let t0 = Instant::now();
    rig.stop().unwrap();
    let waited = t0.elapsed();
    let report = thread.join().unwrap();
    assert!(
        waited >= PAUSE - 2 * TIMEOUT,
        "stop() returned after {waited:?}, before the device was back"
    );
    assert!(report.stop_received, "{report:?}");
    assert_eq!(report.end, SessionEnd::Stopped);
    let last = report.last_command.unwrap();
    assert!(last.is_stop() && last.command == 0.0, "{last:?}");
}
