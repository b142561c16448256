//! What a device applies when every command misses its window: the command answering frame
//! `k` drives period `k + n` instead of period `k` (`n` periods of transport delay), the
//! periods before the first delayed command holding zero torque. A free-running emulator that
//! finds no command in its window applies the newest one it has, which is this with `n = 1`;
//! wrapped around the simulated rig it shows, deterministically, what that delay does to an
//! experiment (the generated table of `docs/wire-protocol.md`).

use crate::hal::{ErrorType, Rig};
use contact_core::controller::Measurement;

/// The longest delay [`TransportDelay`] models, periods.
pub const MAX_DELAY: usize = 8;

/// A rig whose commands reach the plant `periods` periods late (see the module docs).
#[derive(Debug)]
pub struct TransportDelay<R> {
    inner: R,
    periods: usize,
    /// The commands in flight, oldest first at `head`.
    queue: [f64; MAX_DELAY],
    head: usize,
}

impl<R> TransportDelay<R> {
    /// `inner` with `periods` (at most [`MAX_DELAY`]) of delay; `None` when `periods` is
    /// larger.
    pub fn new(inner: R, periods: usize) -> Option<Self> {
        (periods <= MAX_DELAY).then_some(Self {
            inner,
            periods,
            queue: [0.0; MAX_DELAY],
            head: 0,
        })
    }

    /// The wrapped rig.
    pub fn inner(&self) -> &R {
        &self.inner
    }
}

impl<R: ErrorType> ErrorType for TransportDelay<R> {
    type Error = R::Error;
}

impl<R: Rig> Rig for TransportDelay<R> {
    fn read(&mut self) -> Result<Measurement<f64>, Self::Error> {
        self.inner.read()
    }

    /// Queue `command` and apply the one sent `periods` writes ago.
    fn write(&mut self, command: f64) -> Result<(), Self::Error> {
        if self.periods == 0 {
            return self.inner.write(command);
        }
        let due = self.queue[self.head];
        self.queue[self.head] = command;
        self.head = (self.head + 1) % self.periods;
        self.inner.write(due)
    }

    /// Zero torque at once: a STOP is not delayed (the line's own safety path).
    fn stop(&mut self) -> Result<(), Self::Error> {
        self.queue = [0.0; MAX_DELAY];
        self.inner.stop()
    }

    crate::hal::rig_clock_by_inner!();
}

crate::sim::simulated_by_inner!(TransportDelay);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SimRig;
    use contact_core::controller::Feedback;
    use contact_core::scenario::{paper, Surface};

    #[test]
    fn commands_arrive_the_given_number_of_periods_late() {
        let cfg = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
        let mut rig = TransportDelay::new(SimRig::new(&cfg).unwrap(), 2).unwrap();
        let mut applied = Vec::new();
        for k in 1..=5 {
            rig.write(f64::from(k)).unwrap();
            applied.push(rig.inner().last_command());
        }
        assert_eq!(applied, [0.0, 0.0, 1.0, 2.0, 3.0]);
        let mut none = TransportDelay::new(SimRig::new(&cfg).unwrap(), 0).unwrap();
        none.write(7.0).unwrap();
        assert_eq!(none.inner().last_command(), 7.0);
        assert!(TransportDelay::new((), MAX_DELAY + 1).is_none());
    }
}
