//! Fault injection for tests: a [`Rig`] wrapper that fails, returns NaN or stalls on cue, and
//! records what the runner commanded, so a test can check that a fault ends in zero torque. It
//! passes a simulated rig's [`Simulated`](crate::sim::Simulated) capability through.

use crate::hal::{Error, ErrorKind, ErrorType, Rig};
use contact_core::controller::Measurement;
use core::fmt;
use std::time::Duration;

/// What to inject, counted in reads (ticks) from the start of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// Nothing: a transparent wrapper.
    None,
    /// Reads from tick `after` on fail with `kind`.
    ReadError {
        /// First failing tick.
        after: u64,
        /// The injected error.
        kind: ErrorKind,
    },
    /// Writes from tick `after` on fail with `kind` (the zero-torque `stop` still succeeds).
    WriteError {
        /// First failing tick.
        after: u64,
        /// The injected error.
        kind: ErrorKind,
    },
    /// From tick `after` on, the sensed force reads NaN.
    NonFinite {
        /// First NaN tick.
        after: u64,
    },
    /// The read of tick `at` blocks for `duration` (a hung device).
    Stall {
        /// Stalling tick.
        at: u64,
        /// How long.
        duration: Duration,
    },
}

/// An injected error, or the wrapped rig's own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaultError<E> {
    /// Injected by [`FaultRig`].
    Injected(ErrorKind),
    /// From the wrapped rig.
    Inner(E),
}

impl<E: Error> fmt::Display for FaultError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FaultError::Injected(k) => write!(f, "injected fault: {k}"),
            FaultError::Inner(e) => fmt::Display::fmt(e, f),
        }
    }
}

impl<E: Error> Error for FaultError<E> {
    fn kind(&self) -> ErrorKind {
        match self {
            FaultError::Injected(k) => *k,
            FaultError::Inner(e) => e.kind(),
        }
    }
}

/// Wraps a rig and injects one [`Fault`].
#[derive(Clone, Debug)]
pub struct FaultRig<R> {
    inner: R,
    fault: Fault,
    reads: u64,
    /// Commands written successfully.
    pub writes: u64,
    /// Calls to [`Rig::stop`].
    pub stops: u32,
    /// The last torque command that reached the rig (`stop` writes 0).
    pub last_command: Option<f64>,
}

impl<R> FaultRig<R> {
    /// Wrap `inner`, injecting `fault`.
    pub fn new(inner: R, fault: Fault) -> Self {
        Self {
            inner,
            fault,
            reads: 0,
            writes: 0,
            stops: 0,
            last_command: None,
        }
    }

    /// The wrapped rig.
    pub fn inner(&self) -> &R {
        &self.inner
    }
}

impl<R: ErrorType> ErrorType for FaultRig<R> {
    type Error = FaultError<R::Error>;
}

impl<R: Rig> Rig for FaultRig<R> {
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        let tick = self.reads;
        self.reads += 1;
        match self.fault {
            Fault::ReadError { after, kind } if tick >= after => {
                return Err(FaultError::Injected(kind))
            }
            Fault::Stall { at, duration } if tick == at => std::thread::sleep(duration),
            _ => {}
        }
        let mut m = self.inner.read().map_err(FaultError::Inner)?;
        if let Fault::NonFinite { after } = self.fault {
            if tick >= after {
                m.force = f64::NAN;
            }
        }
        Ok(m)
    }

    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        if let Fault::WriteError { after, kind } = self.fault {
            if self.reads > after {
                return Err(FaultError::Injected(kind));
            }
        }
        self.inner.write(command).map_err(FaultError::Inner)?;
        self.writes += 1;
        self.last_command = Some(command);
        Ok(())
    }

    fn stop(&mut self) -> Result<(), Self::Error> {
        self.inner.stop().map_err(FaultError::Inner)?;
        self.stops += 1;
        self.last_command = Some(0.0);
        Ok(())
    }

    crate::hal::rig_clock_by_inner!();
}

crate::sim::simulated_by_inner!(FaultRig);
