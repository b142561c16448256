//! The serial backend: a rig device that streams [`SensorFrame`]s and takes [`CommandFrame`]s
//! over a serial line, framed, CRC-checked and sequence numbered ([`crate::wire`]).
//!
//! [`SerialRig`] implements [`hal::Rig`]. The device's frames pace the loop
//! ([`Rig::drives_clock`] is `true`): [`Rig::read`] blocks until the next sensor frame, and
//! [`Rig::time`] is the device time of that frame. Faults are typed:
//!
//! | what happened                                   | [`ErrorKind`]                       |
//! |-------------------------------------------------|-------------------------------------|
//! | no complete sensor frame within the timeout     | [`ErrorKind::Timeout`]              |
//! | end of file, hang-up, `EIO` on the line         | [`ErrorKind::Disconnected`]         |
//! | bad COBS, oversize, undecodable frame           | [`ErrorKind::Framing`]              |
//! | CRC mismatch                                    | [`ErrorKind::Checksum`]             |
//! | a sensor frame lost or repeated; device restart | [`ErrorKind::Sequence`]             |
//! | NaN or infinity in a frame, or in a command     | [`ErrorKind::NonFinite`]            |
//!
//! A free-running device sets [`status::LATE_COMMAND`] in a frame when the period before it
//! ran without its own command (the command answering the previous frame reached the device
//! after its window); the rig counts those frames ([`Rig::late_commands`]) and the runner
//! counts each as a deadline miss, in its summary, its diagnostics and the recording.
//!
//! Every error is surfaced at once: the rig does not skip bad frames, because the runner's
//! policy is to command zero torque and end the run on any fault. Non-finite sensor
//! values are rejected here rather than handed to the controller, so the fault is named by the
//! link, not only by the controller's `Cause::NonFiniteSensor`.
//!
//! The read path allocates nothing: fixed receive and frame buffers, `ppoll` + `read` per
//! chunk. (An operating-system timeout or hang-up error may allocate inside `std::io::Error`,
//! but only on the fault path.)

mod port;

pub use port::Port;

use crate::hal::{self, ErrorKind, ErrorType, Rig};
use crate::wire::{
    self, flags, status, CommandFrame, ControllerMsg, Decoder, FrameBuf, Hello, RigMsg,
    SensorFrame, SequenceCheck, WireError, MAX_FRAME, VERSION,
};
use contact_core::controller::Measurement;
use core::fmt;
use std::io;
use std::time::{Duration, Instant};

/// The default time to wait for a sensor frame: well above a 1 ms control period, short
/// enough that a silent device is noticed within a few periods of a human's reaction.
pub const DEFAULT_TIMEOUT: Duration = Duration::from_millis(50);

/// Time to wait for the device's [`Hello`] after a connect request.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(2);

/// How long [`Rig::stop`] keeps repeating STOP while the device does not acknowledge it
/// (long enough for a device that was paused for a second or two to come back).
pub const STOP_TIMEOUT: Duration = Duration::from_secs(5);

/// How long [`Rig::stop`] waits for the acknowledgement before sending STOP again.
pub const STOP_RETRY: Duration = Duration::from_millis(20);

/// A serial-backend error. [`hal::Error::kind`] classifies it.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum SerialError {
    /// A frame was rejected (framing, checksum, sequence).
    Wire(WireError),
    /// No complete sensor frame within the timeout.
    Timeout,
    /// The line went away (end of file, hang-up, `EIO`).
    Disconnected,
    /// A NaN or infinite value, in a received frame or in a command to send.
    NonFinite {
        /// The field.
        field: &'static str,
    },
    /// The device speaks another protocol version.
    Version {
        /// The device's version.
        device: u8,
    },
    /// A [`Hello`] in the middle of the stream: the device restarted.
    Restarted,
    /// The device did not acknowledge STOP within the stop timeout (the line stayed up).
    StopUnacknowledged {
        /// STOP commands sent.
        attempts: u32,
    },
    /// Another operating-system error on the line.
    Io(io::ErrorKind),
    /// The port could not be opened.
    Open(String),
}

impl fmt::Display for SerialError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SerialError::Wire(e) => write!(f, "serial frame: {e}"),
            SerialError::Timeout => f.write_str("no sensor frame within the timeout"),
            SerialError::Disconnected => f.write_str("serial line disconnected"),
            SerialError::NonFinite { field } => write!(f, "non-finite {field}"),
            SerialError::Version { device } => {
                write!(f, "device protocol version {device}, host {VERSION}")
            }
            SerialError::Restarted => f.write_str("device restarted (hello mid-stream)"),
            SerialError::StopUnacknowledged { attempts } => {
                write!(f, "STOP not acknowledged after {attempts} attempts")
            }
            SerialError::Io(k) => write!(f, "serial I/O: {k}"),
            SerialError::Open(s) => write!(f, "cannot open serial port: {s}"),
        }
    }
}

impl std::error::Error for SerialError {}

impl hal::Error for SerialError {
    fn kind(&self) -> ErrorKind {
        match self {
            SerialError::Wire(e) => hal::Error::kind(e),
            SerialError::Timeout => ErrorKind::Timeout,
            SerialError::Disconnected => ErrorKind::Disconnected,
            SerialError::NonFinite { .. } => ErrorKind::NonFinite,
            SerialError::Version { .. } => ErrorKind::Other,
            SerialError::Restarted => ErrorKind::Sequence,
            SerialError::StopUnacknowledged { .. } => ErrorKind::Timeout,
            SerialError::Io(_) | SerialError::Open(_) => ErrorKind::Io,
        }
    }
}

impl From<WireError> for SerialError {
    fn from(e: WireError) -> Self {
        SerialError::Wire(e)
    }
}

/// Classify an I/O error from the line.
fn io_error(e: &io::Error) -> SerialError {
    const EIO: i32 = 5;
    match e.kind() {
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock => SerialError::Timeout,
        io::ErrorKind::BrokenPipe
        | io::ErrorKind::UnexpectedEof
        | io::ErrorKind::ConnectionReset
        | io::ErrorKind::ConnectionAborted
        | io::ErrorKind::NotConnected => SerialError::Disconnected,
        // A pty whose other side closed answers EIO; so does an unplugged USB adapter.
        _ if e.raw_os_error() == Some(EIO) => SerialError::Disconnected,
        k => SerialError::Io(k),
    }
}

/// A rig device on a serial line (see the module docs).
pub struct SerialRig<P: Port = serialport::TTYPort> {
    port: P,
    timeout: Duration,
    decoder: Decoder<RigMsg>,
    rx: [u8; 256],
    rx_start: usize,
    rx_end: usize,
    sequence: SequenceCheck,
    hello: Hello,
    last: Option<SensorFrame>,
    stop_timeout: Duration,
    late: u64,
}

impl<P: Port> fmt::Debug for SerialRig<P> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("SerialRig")
            .field("timeout", &self.timeout)
            .field("hello", &self.hello)
            .field("last", &self.last)
            .finish_non_exhaustive()
    }
}

impl SerialRig<serialport::TTYPort> {
    /// Open the serial device at `path` with `baud` (8N1, raw, no flow control), connect, and
    /// wait for the device's [`Hello`]. Uses [`DEFAULT_TIMEOUT`] per frame.
    pub fn open(path: &str, baud: u32) -> Result<Self, SerialError> {
        Self::open_with_timeout(path, baud, DEFAULT_TIMEOUT)
    }

    /// [`SerialRig::open`] with a frame timeout.
    pub fn open_with_timeout(
        path: &str,
        baud: u32,
        timeout: Duration,
    ) -> Result<Self, SerialError> {
        let port = serialport::new(path, baud)
            .timeout(timeout)
            .open_native()
            .map_err(|e| SerialError::Open(format!("{path}: {e}")))?;
        Self::connect(port, timeout)
    }
}

impl<P: Port> SerialRig<P> {
    /// Connect over an open `port`: send [`ControllerMsg::Connect`], wait up to
    /// [`HANDSHAKE_TIMEOUT`] for the device's [`Hello`], and expect sensor frame 0 next.
    /// Bytes before the hello (a stream already running) are discarded.
    pub fn connect(port: P, timeout: Duration) -> Result<Self, SerialError> {
        let mut rig = Self {
            port,
            timeout,
            decoder: Decoder::new(),
            rx: [0; 256],
            rx_start: 0,
            rx_end: 0,
            sequence: SequenceCheck::expecting(0),
            hello: Hello {
                version: 0,
                period: 0.0,
                status: 0,
            },
            last: None,
            stop_timeout: STOP_TIMEOUT,
            late: 0,
        };
        rig.send(&ControllerMsg::Connect { version: VERSION })?;
        let deadline = Instant::now() + HANDSHAKE_TIMEOUT;
        loop {
            match rig.receive(deadline) {
                Ok(RigMsg::Hello(h)) => {
                    if h.version != VERSION {
                        return Err(SerialError::Version { device: h.version });
                    }
                    rig.hello = h;
                    return Ok(rig);
                }
                // Old stream or line noise before the hello: not our session yet.
                Ok(RigMsg::Sensor(_)) | Err(SerialError::Wire(_)) => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// The device's hello (protocol version, period, status).
    pub fn hello(&self) -> &Hello {
        &self.hello
    }

    /// The device's control period, s, from its hello.
    pub fn period(&self) -> f64 {
        self.hello.period
    }

    /// The last sensor frame accepted.
    pub fn last_frame(&self) -> Option<&SensorFrame> {
        self.last.as_ref()
    }

    /// The frame timeout.
    pub fn timeout(&self) -> Duration {
        self.timeout
    }

    /// Change the frame timeout.
    pub fn set_timeout(&mut self, timeout: Duration) {
        self.timeout = timeout;
    }

    /// Change how long [`Rig::stop`] repeats an unacknowledged STOP.
    pub fn set_stop_timeout(&mut self, timeout: Duration) {
        self.stop_timeout = timeout;
    }

    /// The port.
    pub fn port(&self) -> &P {
        &self.port
    }

    /// Give back the port.
    pub fn into_port(self) -> P {
        self.port
    }

    /// Encode and send one message.
    fn send(&mut self, message: &ControllerMsg) -> Result<(), SerialError> {
        let mut buf: FrameBuf = [0; MAX_FRAME];
        let bytes = wire::encode(message, &mut buf)?;
        self.port.write_all(bytes).map_err(|e| io_error(&e))
    }

    /// Receive the next decoded message (or frame error) before `deadline`.
    fn receive(&mut self, deadline: Instant) -> Result<RigMsg, SerialError> {
        loop {
            if self.rx_start < self.rx_end {
                let (r, rest) = self.decoder.push(&self.rx[self.rx_start..self.rx_end]);
                self.rx_start = self.rx_end - rest.len();
                if let Some(r) = r {
                    return r.map_err(SerialError::Wire);
                }
            }
            let now = Instant::now();
            if now >= deadline {
                return Err(SerialError::Timeout);
            }
            self.port
                .set_read_timeout(deadline - now)
                .map_err(|e| io_error(&e))?;
            match self.port.read(&mut self.rx) {
                Ok(0) => return Err(SerialError::Disconnected),
                Ok(n) => {
                    self.rx_start = 0;
                    self.rx_end = n;
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(io_error(&e)),
            }
        }
    }

    fn send_command(&mut self, command: f64, flags: u8) -> Result<(), SerialError> {
        let seq = self.last.map_or(0, |f| f.seq);
        self.send(&ControllerMsg::Command(CommandFrame {
            seq,
            command,
            flags,
        }))
    }
}

impl<P: Port> ErrorType for SerialRig<P> {
    type Error = SerialError;
}

impl<P: Port> Rig for SerialRig<P> {
    /// Block until the next sensor frame (at most the timeout); check its sequence number and
    /// that every value is finite.
    fn read(&mut self) -> Result<Measurement<f64>, SerialError> {
        let deadline = Instant::now() + self.timeout;
        match self.receive(deadline)? {
            RigMsg::Sensor(frame) => {
                self.sequence.check(frame.seq)?;
                if let Some(field) = frame.non_finite_field() {
                    return Err(SerialError::NonFinite { field });
                }
                self.late += u64::from(frame.status & status::LATE_COMMAND != 0);
                self.last = Some(frame);
                Ok(frame.measurement())
            }
            RigMsg::Hello(_) => Err(SerialError::Restarted),
        }
    }

    /// Send `command` answering the last sensor frame. A non-finite command is refused (and
    /// nothing is sent): the caller is expected to [`Rig::stop`].
    fn write(&mut self, command: f64) -> Result<(), SerialError> {
        if !command.is_finite() {
            return Err(SerialError::NonFinite { field: "command" });
        }
        self.send_command(command, 0)
    }

    /// Send a zero command with the STOP flag and wait for the device's acknowledgement (a
    /// sensor frame with [`status::STOPPED`]), repeating STOP every [`STOP_RETRY`]. `Ok` once
    /// acknowledged; [`SerialError::Disconnected`] (or another line error) if the line went
    /// away first; [`SerialError::StopUnacknowledged`] after the stop timeout
    /// ([`STOP_TIMEOUT`] unless [`SerialRig::set_stop_timeout`] changed it).
    fn stop(&mut self) -> Result<(), SerialError> {
        let give_up = Instant::now() + self.stop_timeout;
        let mut attempts = 0u32;
        loop {
            self.send_command(0.0, flags::STOP)?;
            attempts += 1;
            let retry = (Instant::now() + STOP_RETRY).min(give_up);
            loop {
                match self.receive(retry) {
                    Ok(RigMsg::Sensor(f)) if f.status & status::STOPPED != 0 => return Ok(()),
                    // Frames still in flight, or noise: keep waiting for the acknowledgement.
                    Ok(_) | Err(SerialError::Wire(_)) => {}
                    Err(SerialError::Timeout) => break,
                    Err(e) => return Err(e),
                }
                if Instant::now() >= retry {
                    break;
                }
            }
            if Instant::now() >= give_up {
                return Err(SerialError::StopUnacknowledged { attempts });
            }
        }
    }

    fn drives_clock(&self) -> bool {
        true
    }

    /// Frames whose status said the period before them ran without its own command.
    fn late_commands(&self) -> u64 {
        self.late
    }

    fn time(&self) -> Option<f64> {
        self.last.map(|f| f.time)
    }
}

#[cfg(test)]
mod tests;
