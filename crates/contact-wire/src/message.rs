//! The messages of the protocol (serialised with postcard; see the module docs).

use contact_core::controller::Measurement;
use serde::{Deserialize, Serialize};

/// Protocol version carried in [`Hello`] and [`ControllerMsg::Connect`]; both sides must agree.
pub const VERSION: u8 = 1;

/// Bits of [`SensorFrame::status`].
pub mod status {
    /// The device acknowledged a STOP and holds zero torque.
    pub const STOPPED: u8 = 1 << 0;
    /// The device advances one control period per command (lockstep).
    pub const LOCKSTEP: u8 = 1 << 1;
    /// The device replaced a non-finite or malformed command by zero torque.
    pub const BAD_COMMAND: u8 = 1 << 2;
    /// The period before this frame ran without its own command: the command answering the
    /// previous frame had not arrived within the device's command window, so the device
    /// applied an older one (free-running devices; the host counts it as a deadline miss).
    pub const LATE_COMMAND: u8 = 1 << 3;
}

/// Bits of [`CommandFrame::flags`].
pub mod flags {
    /// Stop: apply zero torque and hold it (sent by the host on every fault and at the end).
    pub const STOP: u8 = 1 << 0;
}

/// Device -> host: one sample of the rig's sensors at device time `time`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensorFrame {
    /// Frame number: 0 for the first frame after [`Hello`], then +1 per frame (wrapping).
    pub seq: u32,
    /// Device time of the sample, s (in lockstep: `seq * dt`, the simulation's time).
    pub time: f64,
    /// Joint angle from the encoder, rad.
    pub position: f64,
    /// Joint velocity from the tachometer.
    pub velocity: f64,
    /// Joint acceleration from the tip accelerometer.
    pub acceleration: f64,
    /// Sensed contact force f_f of eq. (3), N.
    pub force: f64,
    /// Device status bits ([`status`]).
    pub status: u8,
}

impl SensorFrame {
    /// A frame carrying `m`.
    pub fn new(seq: u32, time: f64, m: &Measurement<f64>, status: u8) -> Self {
        Self {
            seq,
            time,
            position: m.position,
            velocity: m.velocity,
            acceleration: m.acceleration,
            force: m.force,
            status,
        }
    }

    /// The sensor readings as a contact-core measurement.
    pub fn measurement(&self) -> Measurement<f64> {
        Measurement {
            position: self.position,
            velocity: self.velocity,
            acceleration: self.acceleration,
            force: self.force,
        }
    }

    /// The first field that is NaN or infinite, if any.
    pub fn non_finite_field(&self) -> Option<&'static str> {
        [
            ("time", self.time),
            ("position", self.position),
            ("velocity", self.velocity),
            ("acceleration", self.acceleration),
            ("force", self.force),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(name, _)| name)
    }
}

/// Host -> device: the torque command answering one sensor frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandFrame {
    /// The `seq` of the [`SensorFrame`] this command answers.
    pub seq: u32,
    /// The torque command tau of eq. (1), before actuator gain and saturation.
    pub command: f64,
    /// Command bits ([`flags`]).
    pub flags: u8,
}

impl CommandFrame {
    /// Is the STOP flag set?
    pub fn is_stop(&self) -> bool {
        self.flags & flags::STOP != 0
    }
}

/// Device -> host: the answer to [`ControllerMsg::Connect`], sent before sensor frame 0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hello {
    /// The device's protocol version ([`VERSION`]).
    pub version: u8,
    /// The device's control period, s.
    pub period: f64,
    /// Status bits ([`status`]), e.g. [`status::LOCKSTEP`].
    pub status: u8,
}

/// Everything the rig side sends (the device emulator, a real rig's interface board).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum RigMsg {
    /// Answer to a connect request.
    Hello(Hello),
    /// A sensor sample.
    Sensor(SensorFrame),
}

/// Everything the controller side sends: the host's runner, or the firmware when the controller
/// runs on the microcontroller.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ControllerMsg {
    /// Ask the device to (re)start the stream: it answers [`Hello`] then sensor frame 0.
    Connect {
        /// The host's protocol version ([`VERSION`]).
        version: u8,
    },
    /// A torque command.
    Command(CommandFrame),
}
