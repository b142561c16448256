//! The serial rig against a scripted in-memory port: error classification and the commands
//! it sends.

use super::*;
use crate::hal::Error as _;
use crate::wire::status;
use std::collections::VecDeque;

/// A port that plays back scripted reads and records writes.
#[derive(Default)]
struct Script {
    reads: VecDeque<io::Result<Vec<u8>>>,
    written: Vec<u8>,
}

impl io::Read for Script {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.reads.pop_front() {
            None => Err(io::Error::new(io::ErrorKind::TimedOut, "timeout")),
            Some(Err(e)) => Err(e),
            Some(Ok(mut bytes)) => {
                let n = bytes.len().min(buf.len());
                buf[..n].copy_from_slice(&bytes[..n]);
                if n < bytes.len() {
                    self.reads.push_front(Ok(bytes.split_off(n)));
                }
                Ok(n)
            }
        }
    }
}

impl io::Write for Script {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.written.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Port for Script {
    fn set_read_timeout(&mut self, _: Duration) -> io::Result<()> {
        Ok(())
    }
}

fn bytes(m: &RigMsg) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    wire::encode(m, &mut buf).unwrap().to_vec()
}

fn hello() -> Vec<u8> {
    bytes(&RigMsg::Hello(Hello {
        version: VERSION,
        period: 1e-3,
        status: status::LOCKSTEP,
    }))
}

fn sensor(seq: u32, force: f64) -> Vec<u8> {
    bytes(&RigMsg::Sensor(SensorFrame {
        seq,
        time: seq as f64 * 1e-3,
        position: 0.1,
        velocity: -0.2,
        acceleration: 0.3,
        force,
        status: status::LOCKSTEP,
    }))
}

/// The device's acknowledgement of a STOP: a frame with the STOPPED bit.
fn ack(seq: u32) -> Vec<u8> {
    bytes(&RigMsg::Sensor(SensorFrame {
        seq,
        time: seq as f64 * 1e-3,
        position: 0.1,
        velocity: -0.2,
        acceleration: 0.3,
        force: 0.0,
        status: status::LOCKSTEP | status::STOPPED,
    }))
}

fn timed_out() -> io::Result<Vec<u8>> {
    Err(io::Error::new(io::ErrorKind::TimedOut, "timeout"))
}

fn rig(reads: Vec<io::Result<Vec<u8>>>) -> SerialRig<Script> {
    let mut all = vec![Ok(hello())];
    all.extend(reads);
    SerialRig::connect(
        Script {
            reads: all.into(),
            written: Vec::new(),
        },
        Duration::from_millis(5),
    )
    .unwrap()
}

fn sent(rig: &SerialRig<Script>) -> Vec<ControllerMsg> {
    let mut d = Decoder::<ControllerMsg>::new();
    rig.port()
        .written
        .iter()
        .filter_map(|&b| d.feed(b))
        .map(Result::unwrap)
        .collect()
}

#[test]
fn connect_sends_connect_and_reads_hello() {
    let r = rig(vec![]);
    assert_eq!(sent(&r), vec![ControllerMsg::Connect { version: VERSION }]);
    assert_eq!(r.period(), 1e-3);
    assert!(r.drives_clock());
    assert_eq!(r.time(), None);
}

#[test]
fn garbage_and_old_frames_before_hello_are_skipped() {
    let script = Script {
        reads: vec![
            Ok(vec![1, 2, 3, 0]),
            Ok(sensor(41, 1.0)),
            Ok(hello()),
            Ok(sensor(0, 2.0)),
        ]
        .into(),
        written: Vec::new(),
    };
    let mut r = SerialRig::connect(script, Duration::from_millis(5)).unwrap();
    assert_eq!(r.read().unwrap().force, 2.0);
}

#[test]
fn wrong_version_is_refused() {
    let bad = bytes(&RigMsg::Hello(Hello {
        version: VERSION + 1,
        period: 1e-3,
        status: 0,
    }));
    let script = Script {
        reads: vec![Ok(bad)].into(),
        written: Vec::new(),
    };
    let e = SerialRig::connect(script, Duration::from_millis(5)).unwrap_err();
    assert_eq!(
        e,
        SerialError::Version {
            device: VERSION + 1
        }
    );
}

#[test]
fn frames_split_across_reads_and_commands_answer_them() {
    let mut two = sensor(0, 1.5);
    two.extend(sensor(1, 2.5));
    let (a, b) = two.split_at(7);
    let mut r = rig(vec![Ok(a.to_vec()), Ok(b.to_vec()), Ok(ack(1))]);
    let m = r.read().unwrap();
    assert_eq!(
        (m.position, m.velocity, m.acceleration, m.force),
        (0.1, -0.2, 0.3, 1.5)
    );
    assert_eq!(r.time(), Some(0.0));
    r.write(0.25).unwrap();
    assert_eq!(r.read().unwrap().force, 2.5);
    assert_eq!(r.time(), Some(1e-3));
    r.stop().unwrap();
    assert_eq!(
        sent(&r)[1..],
        [
            ControllerMsg::Command(CommandFrame {
                seq: 0,
                command: 0.25,
                flags: 0
            }),
            ControllerMsg::Command(CommandFrame {
                seq: 1,
                command: 0.0,
                flags: flags::STOP
            }),
        ]
    );
}

#[test]
fn silence_is_timeout() {
    let mut r = rig(vec![]);
    let e = r.read().unwrap_err();
    assert_eq!(e, SerialError::Timeout);
    assert_eq!(e.kind(), ErrorKind::Timeout);
}

#[test]
fn eof_hangup_and_eio_are_disconnected() {
    for err in [
        Ok(vec![]),
        Err(io::Error::new(io::ErrorKind::BrokenPipe, "hup")),
        Err(io::Error::from_raw_os_error(5)),
    ] {
        let mut r = rig(vec![err]);
        assert_eq!(r.read().unwrap_err().kind(), ErrorKind::Disconnected);
    }
    let mut r = rig(vec![Err(io::Error::new(
        io::ErrorKind::PermissionDenied,
        "no",
    ))]);
    assert_eq!(r.read().unwrap_err().kind(), ErrorKind::Io);
}

#[test]
fn gap_is_sequence_and_nan_is_non_finite() {
    let mut r = rig(vec![
        Ok(sensor(0, 1.0)),
        Ok(sensor(2, 1.0)),
        Ok(sensor(3, f64::NAN)),
    ]);
    r.read().unwrap();
    let e = r.read().unwrap_err();
    assert_eq!(
        e,
        SerialError::Wire(WireError::Sequence {
            expected: 1,
            received: 2
        })
    );
    assert_eq!(e.kind(), ErrorKind::Sequence);
    let e = r.read().unwrap_err();
    assert_eq!(e, SerialError::NonFinite { field: "force" });
    assert_eq!(e.kind(), ErrorKind::NonFinite);
}

#[test]
fn corrupted_frame_is_checksum() {
    let mut f = sensor(0, 1.0);
    let i = f.len() - 3;
    f[i] ^= 0x10;
    let mut r = rig(vec![Ok(f)]);
    assert_eq!(r.read().unwrap_err().kind(), ErrorKind::Checksum);
}

#[test]
fn hello_mid_stream_is_a_restart() {
    let mut r = rig(vec![Ok(sensor(0, 1.0)), Ok(hello())]);
    r.read().unwrap();
    assert_eq!(r.read().unwrap_err(), SerialError::Restarted);
}

#[test]
fn non_finite_command_is_refused_and_not_sent() {
    let mut r = rig(vec![Ok(sensor(0, 1.0))]);
    r.read().unwrap();
    for c in [f64::NAN, f64::INFINITY] {
        assert_eq!(r.write(c).unwrap_err().kind(), ErrorKind::NonFinite);
    }
    assert_eq!(sent(&r).len(), 1);
}

#[test]
fn stop_repeats_until_acknowledged() {
    // Two silent waits, a frame still in flight, then the acknowledgement.
    let mut r = rig(vec![
        Ok(sensor(0, 1.0)),
        timed_out(),
        timed_out(),
        Ok(sensor(1, 1.0)),
        Ok(ack(1)),
    ]);
    r.read().unwrap();
    r.stop().unwrap();
    let stops: Vec<_> = sent(&r)
        .into_iter()
        .filter(|m| matches!(m, ControllerMsg::Command(c) if c.is_stop() && c.command == 0.0))
        .collect();
    assert_eq!(stops.len(), 3);
}

#[test]
fn stop_reports_a_vanished_line() {
    let mut r = rig(vec![
        Ok(sensor(0, 1.0)),
        Err(io::Error::from(io::ErrorKind::BrokenPipe)),
    ]);
    r.read().unwrap();
    let e = r.stop().unwrap_err();
    assert_eq!(e, SerialError::Disconnected);
}

#[test]
fn stop_reports_no_acknowledgement() {
    let mut r = rig(vec![Ok(sensor(0, 1.0))]);
    r.read().unwrap();
    r.set_stop_timeout(Duration::from_millis(60));
    let e = r.stop().unwrap_err();
    assert!(
        matches!(e, SerialError::StopUnacknowledged { attempts } if attempts >= 2),
        "{e:?}"
    );
    assert_eq!(e.kind(), ErrorKind::Timeout);
}
