//! The hardware side of the loop in embedded-hal's style: a [`Rig`] reads its sensors, takes a
//! command and stops; every method is fallible, errors classified by a `#[non_exhaustive]`
//! [`ErrorKind`] the runner acts on.

use contact_core::controller::Measurement;
use core::convert::Infallible;
use core::fmt;

/// What went wrong, in terms a loop runner can act on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// No answer in time.
    Timeout,
    /// A frame could not be delimited or decoded.
    Framing,
    /// A frame's checksum did not match.
    Checksum,
    /// A frame arrived out of sequence (lost or repeated).
    Sequence,
    /// The device or link went away.
    Disconnected,
    /// A value outside the device's range.
    OutOfRange,
    /// A value that is NaN or infinite.
    NonFinite,
    /// An operating-system I/O error.
    Io,
    /// Anything else.
    Other,
}

impl ErrorKind {
    /// A stable lower-case name, used in recordings.
    pub fn name(self) -> &'static str {
        match self {
            ErrorKind::Timeout => "timeout",
            ErrorKind::Framing => "framing",
            ErrorKind::Checksum => "checksum",
            ErrorKind::Sequence => "sequence",
            ErrorKind::Disconnected => "disconnected",
            ErrorKind::OutOfRange => "out_of_range",
            ErrorKind::NonFinite => "non_finite",
            ErrorKind::Io => "io",
            ErrorKind::Other => "other",
        }
    }
}

impl fmt::Display for ErrorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(feature = "serial")]
impl From<contact_wire::ErrorClass> for ErrorKind {
    fn from(class: contact_wire::ErrorClass) -> Self {
        match class {
            contact_wire::ErrorClass::Framing => ErrorKind::Framing,
            contact_wire::ErrorClass::Checksum => ErrorKind::Checksum,
            contact_wire::ErrorClass::Sequence => ErrorKind::Sequence,
            contact_wire::ErrorClass::Encode => ErrorKind::Other,
        }
    }
}

/// A backend error that can be classified.
pub trait Error: fmt::Debug + fmt::Display {
    /// The class of the error.
    fn kind(&self) -> ErrorKind;
}

#[cfg(feature = "serial")]
impl Error for contact_wire::WireError {
    fn kind(&self) -> ErrorKind {
        self.class().into()
    }
}

impl Error for Infallible {
    fn kind(&self) -> ErrorKind {
        match *self {}
    }
}

impl Error for ErrorKind {
    fn kind(&self) -> ErrorKind {
        *self
    }
}

/// The error type of a device.
pub trait ErrorType {
    /// The device's error.
    type Error: Error;
}

impl<T: ErrorType + ?Sized> ErrorType for &mut T {
    type Error = T::Error;
}

/// A rig: the sensors read together, the torque command, zero torque, and its errors. The loop is
/// read (state) -> update -> write (command).
///
/// This is all a real rig has to offer. What only a simulation knows (ground truth, the energy
/// terms, the disturbance) is the separate [`crate::sim::Simulated`] capability, which
/// [`crate::Runner::run_simulated`] uses.
///
/// # A new robot
///
/// Its devices are read in [`Rig::read`], each failure classified as an [`ErrorKind`]; the
/// runner ends the run on the first one, with zero torque:
///
/// ```
/// use contact_core::controller::{Feedback, Measurement};
/// use contact_core::scenario::{paper, Surface};
/// use contact_io::diagnostics::Phase;
/// use contact_io::hal::{ErrorKind, ErrorType, Rig};
/// use contact_io::{controller_for, RunEnd, Runner, RunnerConfig};
///
/// /// A robot whose force sensor cable comes loose at tick 50.
/// struct Robot {
///     amplifier: f64,
///     ticks: u64,
/// }
///
/// impl ErrorType for Robot {
///     type Error = ErrorKind;
/// }
///
/// impl Rig for Robot {
///     fn read(&mut self) -> Result<Measurement<f64>, ErrorKind> {
///         if self.ticks == 50 {
///             return Err(ErrorKind::Disconnected);
///         }
///         self.ticks += 1;
///         let (position, velocity, acceleration, force) = (0.0, 0.0, 0.0, 0.0);
///         Ok(Measurement { position, velocity, acceleration, force })
///     }
///     fn write(&mut self, command: f64) -> Result<(), ErrorKind> {
///         self.amplifier = command;
///         Ok(())
///     }
///     fn stop(&mut self) -> Result<(), ErrorKind> {
///         self.amplifier = 0.0;
///         Ok(())
///     }
/// }
///
/// let config = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
/// let mut controller = controller_for(&config)?;
/// let mut robot = Robot { amplifier: 1.0, ticks: 0 };
/// let runner = Runner::new(RunnerConfig::from_sim(&config))?;
/// let summary = runner.run(&mut robot, &mut controller, None, |_| {})?;
/// let failed = RunEnd::Backend { tick: 50, phase: Phase::Read, kind: ErrorKind::Disconnected };
/// assert_eq!((summary.ticks, summary.end), (50, failed));
/// assert_eq!(robot.amplifier, 0.0, "the run ends in zero torque");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub trait Rig: ErrorType {
    /// Read the state for this tick (joint angle, tachometer, accelerometer, sensed force).
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error>;
    /// Write this tick's command (tau of eq. (1), before actuator gain and saturation).
    fn write(&mut self, command: f64) -> Result<(), Self::Error>;
    /// Command zero torque (called on every fault and at the end of a run).
    fn stop(&mut self) -> Result<(), Self::Error>;
    /// Does the backend's clock drive the loop (a device streaming frames, or lockstep)?
    fn drives_clock(&self) -> bool {
        false
    }
    /// Commands the device reported, so far, as having reached it too late for their period
    /// (it applied an older command for that period). A device-paced loop counts each as a
    /// deadline miss: the transport delay changed the experiment. 0 for a backend that cannot
    /// tell.
    fn late_commands(&self) -> u64 {
        0
    }
    /// The backend's own time of the last reading, s, if it has one.
    fn time(&self) -> Option<f64> {
        None
    }
}

/// Inside a wrapper backend's `impl Rig`: the clock methods ([`Rig::drives_clock`],
/// [`Rig::late_commands`], [`Rig::time`]) of the backend in its field `inner`, so every wrapper
/// passes the device's clock through (a clock method added to the trait is forwarded here
/// once, not left at its default in one wrapper). The wrapper writes `read`, `write` and
/// `stop` itself.
#[cfg(any(feature = "fault", feature = "serial"))]
macro_rules! rig_clock_by_inner {
    () => {
        fn drives_clock(&self) -> bool {
            $crate::hal::Rig::drives_clock(&self.inner)
        }
        fn late_commands(&self) -> u64 {
            $crate::hal::Rig::late_commands(&self.inner)
        }
        fn time(&self) -> Option<f64> {
            $crate::hal::Rig::time(&self.inner)
        }
    };
}
#[cfg(any(feature = "fault", feature = "serial"))]
pub(crate) use rig_clock_by_inner;

impl<T: Rig + ?Sized> Rig for &mut T {
    #[inline]
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        T::read(self)
    }
    #[inline]
    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        T::write(self, command)
    }
    #[inline]
    fn stop(&mut self) -> Result<(), Self::Error> {
        T::stop(self)
    }
    fn drives_clock(&self) -> bool {
        T::drives_clock(self)
    }
    fn late_commands(&self) -> u64 {
        T::late_commands(self)
    }
    fn time(&self) -> Option<f64> {
        T::time(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn error_kinds_have_distinct_names() {
        let all = [
            ErrorKind::Timeout,
            ErrorKind::Framing,
            ErrorKind::Checksum,
            ErrorKind::Sequence,
            ErrorKind::Disconnected,
            ErrorKind::OutOfRange,
            ErrorKind::NonFinite,
            ErrorKind::Io,
            ErrorKind::Other,
        ];
        let names: std::collections::HashSet<_> = all.iter().map(|k| k.name()).collect();
        assert_eq!(names.len(), all.len());
    }
}
