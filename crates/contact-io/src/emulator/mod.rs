//! A rig device emulator that speaks the [`crate::wire`] protocol, so the serial path is
//! tested for real on a pseudo-terminal.
//!
//! The emulator owns a contact-core [`Plant`] built from a [`SimConfig`] and plays the device:
//! it answers [`ControllerMsg::Connect`] with a [`Hello`] and sensor frame 0, and then
//!
//! * in [`Pacing::Lockstep`] advances exactly one control period per command received: the
//!   command answering frame `k` is applied with the configuration's torque disturbance
//!   `tau_n(k dt)` and frame `k + 1` is sent. The frame for tick `k` carries
//!   `plant.measurement()` and `time = k as f64 * dt`, exactly what
//!   [`contact_core::sim::Simulation`] reads at tick `k`, and `f64`s cross the line bit for
//!   bit, so a controller run over the serial line equals the in-process simulation bit for
//!   bit;
//! * in [`Pacing::FreeRunning`] streams a frame every `dt` of host time from the host's first
//!   command on (the device's cycle starts with the host's loop), like a real device with a
//!   stated timing: the command answering frame `k` is applied for period `k` when it
//!   arrives within [`EmulatorConfig::command_window`] of frame `k` being sent; otherwise the
//!   device applies the newest command it received before the window closed (usually the
//!   previous period's: one period of transport delay), counts the period and the command as
//!   late, and sets [`status::LATE_COMMAND`] in frame `k + 1`, so the host counts it too. A
//!   run in which every command is on time equals the lockstep run (and the simulation).
//!
//! [`Faults`] injects link faults at chosen ticks: a dropped frame, a corrupted CRC, a NaN
//! force, a frame cut short, a repeated (stale) frame, a skipped sequence number, going silent
//! (the sensor is gone), hanging up the line. In lockstep the device normally waits for the
//! answer to every frame, so after a spoiled frame it waits until the host gives up; with
//! [`EmulatorConfig::elapse_lost_periods`] a period the host cannot answer elapses at once
//! with the held command, as on a real rig, which makes a controller's lost-period count
//! deterministic whatever the speed of the machine. A STOP command makes the
//! device hold zero torque and acknowledge it at once with a sensor frame carrying
//! [`status::STOPPED`] (and, with [`EmulatorConfig::exit_on_stop`], end the session). Each
//! wait for the host reads the line before checking its deadline, so after a pause the
//! emulator sees what the host sent before it writes again.

mod delay;

pub use delay::{TransportDelay, MAX_DELAY};

use crate::runner::stats::Histogram;
use crate::serial::Port;
use crate::wire::{
    self, status, CommandFrame, ControllerMsg, Decoder, FrameBuf, Hello, RigMsg, SensorFrame,
    SequenceCheck, WireError, CRC, MAX_FRAME, MAX_MESSAGE, VERSION,
};
use contact_core::plant::Plant;
use contact_core::sim::SimConfig;
use core::convert::Infallible;
use std::io;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long the emulator keeps the line open after acknowledging a STOP that ends the
/// session, waiting for the host to hang up.
pub const LINGER: Duration = Duration::from_millis(250);

/// How long the device waits for room on the line before it gives up on the host. A host that
/// stalls (starting up, the machine busy) lets the frames pile up until the line's buffer is
/// full; the device then waits to send, and the periods that pass go late (counted), instead
/// of the session ending on the first full buffer.
pub const WRITE_WAIT: Duration = Duration::from_secs(2);

/// The default [`EmulatorConfig::command_window`]: 800 us of a 1 ms period, leaving the
/// device 200 us to latch the command before the next sample.
pub const DEFAULT_COMMAND_WINDOW: Duration = Duration::from_micros(800);

/// How the emulated device advances time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pacing {
    /// One control period per command received (deterministic; equals the simulation).
    Lockstep,
    /// A frame every period of host time, holding the last command.
    FreeRunning,
}

/// Faults to inject, each at a tick (the frame of that tick is affected). `None`: never.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Faults {
    /// Do not send this tick's frame (the host sees a timeout in lockstep, a sequence gap
    /// when free-running).
    pub drop_frame: Option<u64>,
    /// Send this tick's frame with a wrong CRC (the host sees a checksum error).
    pub corrupt_crc: Option<u64>,
    /// Send NaN as this tick's force (the host sees a non-finite value).
    pub nan_force: Option<u64>,
    /// From this tick on send nothing, but keep listening (the sensor is gone).
    pub go_silent: Option<u64>,
    /// At this tick close the line (the host sees a disconnection).
    pub hang_up: Option<u64>,
    /// Send this tick's frame cut short: about half its bytes, then the delimiter (the rest
    /// is lost on the line). The host sees a framing error at that delimiter (the cut falls
    /// inside a COBS run, so the decoder reports `WireError::Cobs`), and the next frame
    /// decodes.
    pub truncate_frame: Option<u64>,
    /// Send the previous frame again just before this tick's (a repeated, stale sequence
    /// number; the host sees a sequence error, then this tick's frame in sequence).
    pub repeat_frame: Option<u64>,
    /// From this tick on number the frames `span` (at least one) higher: the device's counter
    /// skipped, and the host sees a sequence gap at this tick's frame.
    pub skip_sequence: Option<u64>,
    /// Consecutive ticks each of `drop_frame`, `corrupt_crc`, `nan_force`, `truncate_frame`
    /// and `repeat_frame` lasts from its tick (0 or 1: that tick alone), and the numbers
    /// `skip_sequence` skips.
    pub span: u64,
}

impl Faults {
    fn span(&self) -> u64 {
        self.span.max(1)
    }

    /// Whether a fault starting at `at` covers `tick`.
    fn covers(&self, at: Option<u64>, tick: u64) -> bool {
        at.is_some_and(|a| tick >= a && tick - a < self.span())
    }
}

/// How the emulator behaves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EmulatorConfig {
    /// Lockstep or free-running.
    pub pacing: Pacing,
    /// Faults to inject.
    pub faults: Faults,
    /// End the session when the host has said nothing for this long.
    pub idle_timeout: Duration,
    /// End the session when a STOP command arrives (after recording it).
    pub exit_on_stop: bool,
    /// In lockstep, let a period whose frame the host cannot act on (dropped, corrupted, cut
    /// short, non-finite or out of sequence) elapse at once with the held command, and send
    /// the next frame, instead of waiting for an answer that cannot come. The device follows
    /// the receiver's sequence check over what it sent (an undecodable frame standing for the
    /// number expected, as `SequenceCheck::skip`) to know which frames those are. Going
    /// silent and hanging up still wait. Off in [`EmulatorConfig::lockstep`].
    pub elapse_lost_periods: bool,
    /// Free-running: how long after frame `k` is sent the command answering it may arrive
    /// and still be applied for period `k` (clamped to the period). A later command is late.
    pub command_window: Duration,
}

impl EmulatorConfig {
    /// Lockstep, no faults, 2 s idle timeout, exit on STOP.
    pub fn lockstep() -> Self {
        Self {
            pacing: Pacing::Lockstep,
            faults: Faults::default(),
            idle_timeout: Duration::from_secs(2),
            exit_on_stop: true,
            elapse_lost_periods: false,
            command_window: DEFAULT_COMMAND_WINDOW,
        }
    }

    /// Free-running, no faults, 2 s idle timeout, exit on STOP.
    pub fn free_running() -> Self {
        Self {
            pacing: Pacing::FreeRunning,
            ..Self::lockstep()
        }
    }

    /// The same with `faults`.
    pub fn with_faults(self, faults: Faults) -> Self {
        Self { faults, ..self }
    }

    /// The same with [`EmulatorConfig::elapse_lost_periods`] on.
    pub fn elapsing_lost_periods(self) -> Self {
        Self {
            elapse_lost_periods: true,
            ..self
        }
    }
}

/// How an emulator session ended, in the words of the runner's [`crate::RunEnd`] and the
/// firmware's where they mean the same.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SessionEnd {
    /// A STOP command arrived ([`EmulatorConfig::exit_on_stop`]).
    Stopped,
    /// The controller closed the line.
    ControllerHungUp,
    /// The controller said nothing for [`EmulatorConfig::idle_timeout`].
    Silent,
    /// The emulator hung up ([`Faults::hang_up`]).
    InjectedHangUp,
    /// Another I/O error on the line.
    Io(io::ErrorKind),
}

/// What the emulator saw in a session.
#[derive(Clone, Debug, PartialEq)]
pub struct EmulatorReport {
    /// Control periods simulated.
    pub ticks: u64,
    /// Sensor frames sent.
    pub frames_sent: u64,
    /// Commands received (STOPs included).
    pub commands: u64,
    /// The last command received.
    pub last_command: Option<CommandFrame>,
    /// A STOP arrived.
    pub stop_received: bool,
    /// Frames from the host rejected (framing, checksum).
    pub wire_errors: u64,
    /// Lockstep commands that did not answer the last frame sent (ignored).
    pub sequence_errors: u64,
    /// Non-finite commands (replaced by zero torque).
    pub bad_commands: u64,
    /// Periods elapsed without waiting for the host ([`EmulatorConfig::elapse_lost_periods`]).
    pub lost_periods: u64,
    /// Free-running: periods for which the command answering their frame had not arrived
    /// within the command window, so an older command (or zero) was applied.
    pub late_periods: u64,
    /// Free-running: commands that arrived after their window (answering a frame whose window
    /// had closed); none of them was applied for its own period.
    pub late_commands: u64,
    /// Free-running: per command answering a frame, the time from the frame written to the
    /// command read, ns (the transport both ways plus the host's compute time).
    pub delay: Histogram,
    /// Why the session ended.
    pub end: SessionEnd,
}

/// The emulated device (see the module docs).
#[derive(Debug)]
pub struct Emulator {
    sim: SimConfig<f64>,
    plant: Plant<f64>,
    config: EmulatorConfig,
    tick: u64,
    command: f64,
    stopped: bool,
    connected: bool,
    /// Added to the tick to number frames ([`Faults::skip_sequence`]).
    seq_offset: u32,
    /// The receiver's sequence check, fed what it can decode of what was sent.
    receiver: SequenceCheck,
    /// The last frame sent ([`Faults::repeat_frame`] sends it again).
    last_frame: Option<SensorFrame>,
    /// Free-running: the previous period ran without its own command ([`status::LATE_COMMAND`]
    /// in the next frame).
    previous_late: bool,
    report: EmulatorReport,
}

/// Frames [`SentTimes`] remembers: a second of them at 1 kHz (a command later than that is
/// counted late but not timed).
const SENT_TIMES: usize = 1024;

/// Free-running: when the recent frames were written, by sequence number, to time the
/// commands that answer them.
struct SentTimes([(u32, Option<Instant>); SENT_TIMES]);

impl SentTimes {
    fn new() -> Self {
        Self([(0, None); SENT_TIMES])
    }

    fn mark(&mut self, seq: u32, at: Instant) {
        self.0[seq as usize % SENT_TIMES] = (seq, Some(at));
    }

    fn get(&self, seq: u32) -> Option<Instant> {
        match self.0[seq as usize % SENT_TIMES] {
            (s, at) if s == seq => at,
            _ => None,
        }
    }
}

/// A running emulator on a pseudo-terminal.
#[derive(Debug)]
pub struct EmulatorHandle {
    path: String,
    thread: JoinHandle<EmulatorReport>,
}

impl EmulatorHandle {
    /// The path of the pseudo-terminal's slave side: open it with
    /// [`crate::serial::SerialRig::open`].
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Wait for the session to end.
    pub fn join(self) -> EmulatorReport {
        match self.thread.join() {
            Ok(r) => r,
            Err(p) => std::panic::resume_unwind(p),
        }
    }
}

impl Emulator {
    /// An emulator for the rig and disturbance of `sim` (its controller and force profile are
    /// the host's business).
    pub fn new(sim: &SimConfig<f64>, config: EmulatorConfig) -> Result<Self, contact_core::Error> {
        sim.validate()?;
        let plant = Plant::new(&sim.plant, sim.dt)?;
        Ok(Self {
            sim: *sim,
            plant,
            config,
            tick: 0,
            command: 0.0,
            stopped: false,
            connected: false,
            seq_offset: 0,
            receiver: SequenceCheck::expecting(0),
            last_frame: None,
            previous_late: false,
            report: EmulatorReport {
                ticks: 0,
                frames_sent: 0,
                commands: 0,
                last_command: None,
                stop_received: false,
                wire_errors: 0,
                sequence_errors: 0,
                bad_commands: 0,
                lost_periods: 0,
                late_periods: 0,
                late_commands: 0,
                delay: Histogram::new(),
                end: SessionEnd::Silent,
            },
        })
    }

    /// The emulated plant.
    pub fn plant(&self) -> &Plant<f64> {
        &self.plant
    }

    /// Open a pseudo-terminal pair and run the session on its master side in a thread.
    pub fn spawn_pty(self) -> io::Result<EmulatorHandle> {
        let (master, slave) = serialport::TTYPort::pair().map_err(io::Error::from)?;
        let path = serialport::SerialPort::name(&slave)
            .ok_or_else(|| io::Error::other("pseudo-terminal without a name"))?;
        let thread = std::thread::Builder::new()
            .name("contact-emulator".into())
            .spawn(move || {
                let mut emulator = self;
                emulator.run_holding(master, Some(slave))
            })?;
        Ok(EmulatorHandle { path, thread })
    }

    /// Run one session on `port` until STOP (with `exit_on_stop`), hang-up or idle timeout.
    pub fn run<P: Port>(&mut self, port: P) -> EmulatorReport {
        self.run_holding(port, None::<()>)
    }

    /// Run, keeping `pty_slave` (the pty's own slave end) open until the host connects: a pty
    /// master reads EIO while no slave is open, which would look like a hang-up.
    fn run_holding<P: Port, K>(&mut self, mut port: P, mut pty_slave: Option<K>) -> EmulatorReport {
        let result = match self.config.pacing {
            Pacing::Lockstep => self.lockstep(&mut port, &mut pty_slave),
            Pacing::FreeRunning => self.free_running(&mut port, &mut pty_slave),
        };
        let end = match result {
            Ok(never) => match never {},
            Err(end) => end,
        };
        self.report.end = end;
        self.report.ticks = self.tick;
        self.report.clone()
    }

    fn lockstep<P: Port, K>(
        &mut self,
        port: &mut P,
        pty_slave: &mut Option<K>,
    ) -> Result<Infallible, SessionEnd> {
        let mut decoder = Decoder::<ControllerMsg>::new();
        let mut rx = [0u8; 256];
        let mut pending = (0usize, 0usize);
        loop {
            let deadline = Instant::now() + self.config.idle_timeout;
            let Some(message) =
                self.next_message(port, &mut decoder, &mut rx, &mut pending, deadline)?
            else {
                return Err(SessionEnd::Silent);
            };
            match message {
                ControllerMsg::Connect { .. } => {
                    *pty_slave = None;
                    let answerable = self.start(port)?;
                    self.elapse_unanswerable(port, answerable)?;
                }
                ControllerMsg::Command(c) => {
                    if !self.accept(port, &c)? {
                        continue;
                    }
                    if c.seq != self.seq() {
                        self.report.sequence_errors += 1;
                        continue;
                    }
                    self.step();
                    let answerable = self.send_frame(port)?;
                    self.elapse_unanswerable(port, answerable)?;
                }
            }
        }
    }

    /// With [`EmulatorConfig::elapse_lost_periods`]: while the frame just sent cannot be
    /// answered, step the plant with the held command and send the next one.
    fn elapse_unanswerable<P: Port>(
        &mut self,
        port: &mut P,
        mut answerable: bool,
    ) -> Result<(), SessionEnd> {
        while self.config.elapse_lost_periods && !answerable {
            self.report.lost_periods += 1;
            self.step();
            answerable = self.send_frame(port)?;
        }
        Ok(())
    }

    /// The sequence number of the current tick's frame.
    fn seq(&self) -> u32 {
        (self.tick as u32).wrapping_add(self.seq_offset)
    }

    /// A frame every period of host time; the command for each period latched when its
    /// window closes (see the module docs).
    fn free_running<P: Port, K>(
        &mut self,
        port: &mut P,
        pty_slave: &mut Option<K>,
    ) -> Result<Infallible, SessionEnd> {
        let mut decoder = Decoder::<ControllerMsg>::new();
        let mut rx = [0u8; 256];
        let mut pending = (0usize, 0usize);
        let mut start = Instant::now();
        let mut heard = Instant::now();
        let period = Duration::from_secs_f64(self.sim.dt);
        let window = self.config.command_window.min(period);
        let mut sent = SentTimes::new();
        // The period's command as it will be latched: the newest received before its window
        // closed, and whether that one answers the period's own frame.
        let mut latched = 0.0;
        let mut candidate: Option<f64> = None;
        let mut on_time = false;
        // The newest command received after the window closed: the next period's candidate.
        let mut after: Option<f64> = None;
        // The device's cycle starts with the host's first command, as a drive enters its
        // cyclic mode when the host's loop starts: the host's own start-up (locking memory,
        // raising its priority) is not a run of late periods.
        let mut cycling = false;
        loop {
            let next = if self.connected && cycling {
                start + Duration::from_secs_f64((self.tick + 1) as f64 * self.sim.dt)
            } else {
                heard + self.config.idle_timeout
            };
            match self.next_message(port, &mut decoder, &mut rx, &mut pending, next)? {
                Some(ControllerMsg::Connect { .. }) => {
                    *pty_slave = None;
                    heard = Instant::now();
                    start = heard;
                    (latched, candidate, on_time, after) = (0.0, None, false, None);
                    cycling = false;
                    let _ = self.start(port)?;
                    sent.mark(self.seq(), Instant::now());
                }
                Some(ControllerMsg::Command(c)) => {
                    heard = Instant::now();
                    if !self.accept(port, &c)? {
                        continue;
                    }
                    if !cycling {
                        // Period 0 runs from this command: frame 0 counts as sent now.
                        cycling = true;
                        start = heard;
                        sent.mark(self.seq(), heard);
                    }
                    let current = c.seq == self.seq();
                    if let Some(at) = sent.get(c.seq) {
                        self.report
                            .delay
                            .record_duration(heard.saturating_duration_since(at));
                    }
                    let window_open = sent.get(self.seq()).is_some_and(|at| heard <= at + window);
                    if window_open {
                        candidate = Some(self.command);
                        on_time = current;
                    } else {
                        after = Some(self.command);
                    }
                    if !(current && window_open) {
                        self.report.late_commands += 1;
                    }
                }
                None if !self.connected || !cycling => return Err(SessionEnd::Silent),
                None => {
                    if heard.elapsed() > self.config.idle_timeout {
                        return Err(SessionEnd::Silent);
                    }
                    if let Some(c) = candidate.take() {
                        latched = c;
                    }
                    if self.stopped {
                        latched = 0.0;
                    }
                    self.previous_late = !on_time;
                    self.report.late_periods += u64::from(!on_time);
                    self.command = latched;
                    self.step();
                    let _ = self.send_frame(port)?;
                    sent.mark(self.seq(), Instant::now());
                    candidate = after.take();
                    on_time = false;
                }
            }
        }
    }

    /// (Re)start the run at t = 0: fresh plant, hello, frame 0 (whether the host can answer
    /// it, as [`Emulator::send_frame`]).
    fn start<P: Port>(&mut self, port: &mut P) -> Result<bool, SessionEnd> {
        // Cannot fail: the same configuration was accepted by `new`.
        if let Ok(p) = Plant::new(&self.sim.plant, self.sim.dt) {
            self.plant = p;
        }
        self.tick = 0;
        self.command = 0.0;
        self.stopped = false;
        self.connected = true;
        self.seq_offset = 0;
        self.receiver = SequenceCheck::expecting(0);
        self.last_frame = None;
        self.previous_late = false;
        let hello = RigMsg::Hello(Hello {
            version: VERSION,
            period: self.sim.dt,
            status: self.status(),
        });
        let mut buf: FrameBuf = [0; MAX_FRAME];
        let bytes =
            wire::encode(&hello, &mut buf).map_err(|_| SessionEnd::Io(io::ErrorKind::Other))?;
        write(port, bytes)?;
        self.send_frame(port)
    }

    /// Record a command and hold it; `Ok(false)` if it does not drive the plant (not
    /// connected yet, or a STOP without exit). A STOP is acknowledged at once.
    fn accept<P: Port>(&mut self, port: &mut P, c: &CommandFrame) -> Result<bool, SessionEnd> {
        self.report.commands += 1;
        self.report.last_command = Some(*c);
        if c.is_stop() {
            self.report.stop_received = true;
            self.stopped = true;
            self.command = 0.0;
            self.acknowledge_stop(port);
            if self.config.exit_on_stop {
                self.linger(port);
                return Err(SessionEnd::Stopped);
            }
        }
        if !self.connected {
            return Ok(false);
        }
        if self.stopped {
            self.command = 0.0;
        } else if c.command.is_finite() {
            self.command = c.command;
        } else {
            self.report.bad_commands += 1;
            self.command = 0.0;
        }
        Ok(!c.is_stop())
    }

    /// One control period with the held command and the disturbance tau_n(t), as
    /// `Simulation::step` does.
    fn step(&mut self) {
        let t = self.time();
        let disturbance = self.sim.disturbance.map_or(0.0, |p| p.at(t));
        self.plant.step(self.command, disturbance);
        self.tick += 1;
    }

    /// Time of the current tick, computed as `Simulation::time` does.
    fn time(&self) -> f64 {
        self.tick as f64 * self.sim.dt
    }

    fn status(&self) -> u8 {
        let mut s = 0;
        if self.config.pacing == Pacing::Lockstep {
            s |= status::LOCKSTEP;
        }
        if self.stopped {
            s |= status::STOPPED;
        }
        if self.report.bad_commands > 0 {
            s |= status::BAD_COMMAND;
        }
        if self.previous_late {
            s |= status::LATE_COMMAND;
        }
        s
    }

    /// Acknowledge a STOP: the current tick's frame with [`status::STOPPED`] set, sent whatever
    /// faults are configured (the acknowledgement is the link's, not a sensor's). The host
    /// repeats its STOP until it sees this; a write error here means the host has gone, which
    /// the next read reports.
    fn acknowledge_stop<P: Port>(&mut self, port: &mut P) {
        let frame = SensorFrame::new(
            self.seq(),
            self.time(),
            &self.plant.measurement(),
            self.status(),
        );
        let mut buf: FrameBuf = [0; MAX_FRAME];
        if let Ok(bytes) = wire::encode(&RigMsg::Sensor(frame), &mut buf) {
            let _ = write(port, bytes);
        }
    }

    /// After acknowledging STOP, before ending the session: keep the line open until the host
    /// hangs up or has been quiet for [`LINGER`], acknowledging any repeated STOP. Closing at
    /// once could take the acknowledgement with it (a pseudo-terminal discards unread bytes
    /// when its other side closes).
    fn linger<P: Port>(&mut self, port: &mut P) {
        let mut decoder = Decoder::<ControllerMsg>::new();
        let mut rx = [0u8; 256];
        let mut pending = (0usize, 0usize);
        loop {
            let deadline = Instant::now() + LINGER;
            match self.next_message(port, &mut decoder, &mut rx, &mut pending, deadline) {
                Ok(Some(ControllerMsg::Command(c))) if c.is_stop() => {
                    self.report.commands += 1;
                    self.report.last_command = Some(c);
                    self.acknowledge_stop(port);
                }
                Ok(Some(_)) => {}
                Ok(None) | Err(_) => return,
            }
        }
    }

    /// Send the current tick's sensor frame, with any fault due. `Ok(true)` when the host
    /// can act on it (or the device is silent and listens); `Ok(false)` when the frame was
    /// dropped, spoiled or out of sequence for the receiver.
    fn send_frame<P: Port>(&mut self, port: &mut P) -> Result<bool, SessionEnd> {
        let f = self.config.faults;
        let tick = self.tick;
        if f.hang_up == Some(tick) {
            return Err(SessionEnd::InjectedHangUp);
        }
        if f.covers(f.drop_frame, tick) {
            return Ok(false);
        }
        if f.go_silent.is_some_and(|at| tick >= at) {
            return Ok(true);
        }
        if f.covers(f.repeat_frame, tick) {
            if let Some(previous) = self.last_frame {
                let mut buf: FrameBuf = [0; MAX_FRAME];
                let bytes = wire::encode(&RigMsg::Sensor(previous), &mut buf)
                    .map_err(|_| SessionEnd::Io(io::ErrorKind::Other))?;
                write(port, bytes)?;
                self.report.frames_sent += 1;
                let _ = self.receiver.check(previous.seq);
            }
        }
        if f.skip_sequence == Some(tick) {
            self.seq_offset = self.seq_offset.wrapping_add(f.span() as u32);
        }
        let mut frame = SensorFrame::new(
            self.seq(),
            self.time(),
            &self.plant.measurement(),
            self.status(),
        );
        let non_finite = f.covers(f.nan_force, tick);
        if non_finite {
            frame.force = f64::NAN;
        }
        let message = RigMsg::Sensor(frame);
        let mut bytes = [0u8; MAX_MESSAGE];
        let len = postcard::to_slice(&message, &mut bytes)
            .map_err(|_| SessionEnd::Io(io::ErrorKind::Other))?
            .len();
        let mut crc = CRC.checksum(&bytes[..len]);
        let corrupt = f.covers(f.corrupt_crc, tick);
        if corrupt {
            crc ^= 0x0000_0100;
        }
        let mut buf: FrameBuf = [0; MAX_FRAME];
        let out = wire::encode_raw(&bytes[..len], crc, &mut buf)
            .map_err(|_| SessionEnd::Io(io::ErrorKind::Other))?;
        let truncate = f.covers(f.truncate_frame, tick);
        if truncate {
            // The leading delimiter and part of the body, then a delimiter too early.
            let cut = truncation_point(&out[1..out.len() - 1]);
            write(port, &out[..1 + cut])?;
            write(port, &[0])?;
        } else {
            write(port, out)?;
        }
        self.report.frames_sent += 1;
        self.last_frame = Some(frame);
        // What the receiver makes of it.
        if corrupt || truncate {
            self.receiver.skip();
            return Ok(false);
        }
        let in_sequence = self.receiver.check(frame.seq).is_ok();
        Ok(in_sequence && !non_finite)
    }

    /// The next host message before `deadline` (`None` at the deadline); frame errors are
    /// counted and skipped.
    fn next_message<P: Port>(
        &mut self,
        port: &mut P,
        decoder: &mut Decoder<ControllerMsg>,
        rx: &mut [u8; 256],
        pending: &mut (usize, usize),
        deadline: Instant,
    ) -> Result<Option<ControllerMsg>, SessionEnd> {
        loop {
            while pending.0 < pending.1 {
                let (r, rest) = decoder.push(&rx[pending.0..pending.1]);
                pending.0 = pending.1 - rest.len();
                match r {
                    Some(Ok(m)) => return Ok(Some(m)),
                    Some(Err(WireError::Sequence { .. })) => self.report.sequence_errors += 1,
                    Some(Err(_)) => self.report.wire_errors += 1,
                    None => {}
                }
            }
            // Read before giving up on the deadline: after a pause (the process stopped, the
            // machine busy) the deadline has long passed, and what the host sent meanwhile (a
            // STOP) must be seen before another frame is written.
            let now = Instant::now();
            let late = now >= deadline;
            let wait = if late {
                // A poll: whatever has arrived, no waiting.
                Duration::from_micros(100)
            } else {
                deadline - now
            };
            port.set_read_timeout(wait)
                .map_err(|e| SessionEnd::Io(e.kind()))?;
            match port.read(rx) {
                Ok(0) => return Err(SessionEnd::ControllerHungUp),
                Ok(n) => {
                    *pending = (0, n);
                    continue;
                }
                Err(e) => {
                    if let Some(end) = classify(&e) {
                        return Err(end);
                    }
                }
            }
            if late {
                return Ok(None);
            }
        }
    }
}

/// Where to cut a COBS-encoded frame body (no delimiters) so that the decoder sees a COBS run
/// end early (`WireError::Cobs`): about half way, moved past any point where a run ends.
fn truncation_point(body: &[u8]) -> usize {
    let mut ends = [false; MAX_FRAME];
    let mut i = 0usize;
    while i < body.len() {
        i += usize::from(body[i].max(1));
        if let Some(e) = ends.get_mut(i) {
            *e = true;
        }
    }
    let mut cut = (body.len() / 2).max(1);
    while cut + 1 < body.len() && ends[cut] {
        cut += 1;
    }
    cut
}

/// `None` for errors that only mean "nothing yet".
fn classify(e: &io::Error) -> Option<SessionEnd> {
    match e.kind() {
        io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted => None,
        io::ErrorKind::BrokenPipe | io::ErrorKind::UnexpectedEof => {
            Some(SessionEnd::ControllerHungUp)
        }
        _ if e.raw_os_error() == Some(5) => Some(SessionEnd::ControllerHungUp),
        k => Some(SessionEnd::Io(k)),
    }
}

/// Write `bytes`, waiting up to [`WRITE_WAIT`] for room on the line (the port's timeout
/// bounds its writes as well as its reads).
fn write<P: Port>(port: &mut P, bytes: &[u8]) -> Result<(), SessionEnd> {
    port.set_read_timeout(WRITE_WAIT)
        .map_err(|e| SessionEnd::Io(e.kind()))?;
    port.write_all(bytes)
        .map_err(|e| classify(&e).unwrap_or(SessionEnd::Io(e.kind())))
}
