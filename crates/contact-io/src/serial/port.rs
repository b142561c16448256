//! What the serial backend needs from a port.

use std::io;
use std::time::Duration;

/// A byte stream with a settable read timeout: a serial port, a pseudo-terminal, or a test
/// double. `read` must return `Ok(0)` only at end of file and fail with
/// [`io::ErrorKind::TimedOut`] when the timeout passes.
pub trait Port: io::Read + io::Write {
    /// Set how long the next `read` may wait (a serial port's timeout bounds its writes too).
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()>;
}

impl Port for serialport::TTYPort {
    #[inline]
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        serialport::SerialPort::set_timeout(self, timeout).map_err(io::Error::from)
    }
}

impl Port for Box<dyn serialport::SerialPort> {
    #[inline]
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        self.set_timeout(timeout).map_err(io::Error::from)
    }
}

impl<P: Port + ?Sized> Port for &mut P {
    #[inline]
    fn set_read_timeout(&mut self, timeout: Duration) -> io::Result<()> {
        P::set_read_timeout(self, timeout)
    }
}
