//! Sensor and actuator traits in embedded-hal's style: one small trait per capability, every
//! method fallible, errors classified by a `#[non_exhaustive]` [`ErrorKind`].
//!
//! The loop is read (state) -> update -> write (command): a [`Rig`] bundles the capabilities
//! the runner needs; [`Bundle`] builds one from separate sensors and an actuator.

use contact_core::controller::Measurement;
use contact_core::metrics::EnergyTerms;
use contact_core::sim::Truth;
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

/// Reads the sensed contact force f_f of eq. (3).
pub trait ForceSensor: ErrorType {
    /// The sensed force, in the sensor's units.
    fn read_force(&mut self) -> Result<f64, Self::Error>;
}

/// Reads the joint angle.
pub trait JointEncoder: ErrorType {
    /// The joint angle, rad.
    fn read_position(&mut self) -> Result<f64, Self::Error>;
}

/// Reads the joint velocity.
pub trait Tachometer: ErrorType {
    /// The joint velocity, in the tachometer's units.
    fn read_velocity(&mut self) -> Result<f64, Self::Error>;
}

/// Reads the joint acceleration (from the tip accelerometer).
pub trait Accelerometer: ErrorType {
    /// The joint acceleration, in the accelerometer's units.
    fn read_acceleration(&mut self) -> Result<f64, Self::Error>;
}

/// Applies a torque command (tau of eq. (1), before actuator gain and saturation).
pub trait TorqueActuator: ErrorType {
    /// Apply `command`.
    fn write_command(&mut self, command: f64) -> Result<(), Self::Error>;
}

/// A rig bundles the capabilities; the loop is read (state) -> update -> write (command).
pub trait Rig: ErrorType {
    /// Read the state for this tick.
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error>;
    /// Write this tick's command.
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
    /// The torque disturbance acting at this tick, if the backend knows it (simulation only),
    /// for recording.
    fn disturbance(&self) -> Option<f64> {
        None
    }
    /// Ground truth for recording, when a backend knows it (simulation only).
    fn truth(&self) -> Option<Truth<f64>> {
        None
    }
    /// The energy terms of eqs. (5)-(6) so far, when a backend knows them (simulation only),
    /// for the metrics' energy balance.
    fn energy(&self) -> Option<EnergyTerms<f64>> {
        None
    }
}

macro_rules! forward_mut {
    ($tr:ident, $m:ident, $ret:ty $(, $arg:ident: $ty:ty)*) => {
        impl<T: $tr + ?Sized> $tr for &mut T {
            #[inline]
            fn $m(&mut self $(, $arg: $ty)*) -> Result<$ret, Self::Error> {
                T::$m(self $(, $arg)*)
            }
        }
    };
}
forward_mut!(ForceSensor, read_force, f64);
forward_mut!(JointEncoder, read_position, f64);
forward_mut!(Tachometer, read_velocity, f64);
forward_mut!(Accelerometer, read_acceleration, f64);
forward_mut!(TorqueActuator, write_command, (), command: f64);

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
    fn disturbance(&self) -> Option<f64> {
        T::disturbance(self)
    }
    fn truth(&self) -> Option<Truth<f64>> {
        T::truth(self)
    }
    fn energy(&self) -> Option<EnergyTerms<f64>> {
        T::energy(self)
    }
}

/// Which part of a [`Bundle`] failed, with that part's error.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BundleError<F, E, V, A, Q> {
    /// The force sensor.
    Force(F),
    /// The joint encoder.
    Encoder(E),
    /// The tachometer.
    Tachometer(V),
    /// The accelerometer.
    Accelerometer(A),
    /// The torque actuator.
    Actuator(Q),
}

impl<F: Error, E: Error, V: Error, A: Error, Q: Error> fmt::Display for BundleError<F, E, V, A, Q> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BundleError::Force(e) => write!(f, "force sensor: {e}"),
            BundleError::Encoder(e) => write!(f, "joint encoder: {e}"),
            BundleError::Tachometer(e) => write!(f, "tachometer: {e}"),
            BundleError::Accelerometer(e) => write!(f, "accelerometer: {e}"),
            BundleError::Actuator(e) => write!(f, "torque actuator: {e}"),
        }
    }
}

impl<F: Error, E: Error, V: Error, A: Error, Q: Error> Error for BundleError<F, E, V, A, Q> {
    fn kind(&self) -> ErrorKind {
        match self {
            BundleError::Force(e) => e.kind(),
            BundleError::Encoder(e) => e.kind(),
            BundleError::Tachometer(e) => e.kind(),
            BundleError::Accelerometer(e) => e.kind(),
            BundleError::Actuator(e) => e.kind(),
        }
    }
}

/// A [`Rig`] made of separate devices: force sensor `F`, encoder `E`, tachometer `V`,
/// accelerometer `A` and torque actuator `Q`. Pass `&mut` devices to share one device between
/// several roles.
#[derive(Debug)]
pub struct Bundle<F, E, V, A, Q> {
    /// The force sensor.
    pub force: F,
    /// The joint encoder.
    pub encoder: E,
    /// The tachometer.
    pub tachometer: V,
    /// The accelerometer.
    pub accelerometer: A,
    /// The torque actuator.
    pub actuator: Q,
}

impl<F, E, V, A, Q> Bundle<F, E, V, A, Q> {
    /// Bundle the devices.
    pub fn new(force: F, encoder: E, tachometer: V, accelerometer: A, actuator: Q) -> Self {
        Self {
            force,
            encoder,
            tachometer,
            accelerometer,
            actuator,
        }
    }
}

impl<F, E, V, A, Q> ErrorType for Bundle<F, E, V, A, Q>
where
    F: ForceSensor,
    E: JointEncoder,
    V: Tachometer,
    A: Accelerometer,
    Q: TorqueActuator,
{
    type Error = BundleError<F::Error, E::Error, V::Error, A::Error, Q::Error>;
}

impl<F, E, V, A, Q> Rig for Bundle<F, E, V, A, Q>
where
    F: ForceSensor,
    E: JointEncoder,
    V: Tachometer,
    A: Accelerometer,
    Q: TorqueActuator,
{
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        Ok(Measurement {
            position: self.encoder.read_position().map_err(BundleError::Encoder)?,
            velocity: self
                .tachometer
                .read_velocity()
                .map_err(BundleError::Tachometer)?,
            acceleration: self
                .accelerometer
                .read_acceleration()
                .map_err(BundleError::Accelerometer)?,
            force: self.force.read_force().map_err(BundleError::Force)?,
        })
    }

    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        self.actuator
            .write_command(command)
            .map_err(BundleError::Actuator)
    }

    fn stop(&mut self) -> Result<(), Self::Error> {
        self.write(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A device that reads `value` until `fail` is set, then fails with `kind`.
    struct Dev {
        value: f64,
        fail: Option<ErrorKind>,
        written: Vec<f64>,
    }
    impl Dev {
        fn new(value: f64) -> Self {
            Self {
                value,
                fail: None,
                written: Vec::new(),
            }
        }
        fn get(&self) -> Result<f64, ErrorKind> {
            self.fail.map_or(Ok(self.value), Err)
        }
    }
    impl ErrorType for Dev {
        type Error = ErrorKind;
    }
    impl ForceSensor for Dev {
        fn read_force(&mut self) -> Result<f64, ErrorKind> {
            self.get()
        }
    }
    impl JointEncoder for Dev {
        fn read_position(&mut self) -> Result<f64, ErrorKind> {
            self.get()
        }
    }
    impl Tachometer for Dev {
        fn read_velocity(&mut self) -> Result<f64, ErrorKind> {
            self.get()
        }
    }
    impl Accelerometer for Dev {
        fn read_acceleration(&mut self) -> Result<f64, ErrorKind> {
            self.get()
        }
    }
    impl TorqueActuator for Dev {
        fn write_command(&mut self, c: f64) -> Result<(), ErrorKind> {
            self.get()?;
            self.written.push(c);
            Ok(())
        }
    }

    #[test]
    fn a_bundle_reads_each_device_and_names_the_failing_one() {
        let (mut f, mut e, mut v, mut a, mut q) = (
            Dev::new(2.9),
            Dev::new(0.1),
            Dev::new(-0.5),
            Dev::new(7.0),
            Dev::new(0.0),
        );
        {
            // `&mut` devices work through the blanket impls.
            let mut rig = Bundle::new(&mut f, &mut e, &mut v, &mut a, &mut q);
            let m = rig.read().unwrap();
            assert_eq!(
                (m.force, m.position, m.velocity, m.acceleration),
                (2.9, 0.1, -0.5, 7.0)
            );
            rig.write(1.5).unwrap();
            rig.stop().unwrap();
            rig.accelerometer.fail = Some(ErrorKind::Timeout);
            let err = rig.read().unwrap_err();
            assert_eq!(err, BundleError::Accelerometer(ErrorKind::Timeout));
            assert_eq!(err.kind(), ErrorKind::Timeout);
            assert_eq!(err.to_string(), "accelerometer: timeout");
            rig.actuator.fail = Some(ErrorKind::Disconnected);
            assert_eq!(rig.write(1.0).unwrap_err().kind(), ErrorKind::Disconnected);
            assert!(!rig.drives_clock() && rig.time().is_none() && rig.truth().is_none());
        }
        assert_eq!(q.written, [1.5, 0.0], "stop writes zero torque");
    }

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
