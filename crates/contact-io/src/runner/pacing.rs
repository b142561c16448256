//! LoopPacing of the loop: host clock with absolute deadlines (sleep, then spin for the last
//! part), the backend's clock, or none.

use std::time::{Duration, Instant};

/// Who sets the loop's rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LoopPacing {
    /// The backend's clock if [`crate::hal::Rig::drives_clock`], else the host clock.
    #[default]
    Auto,
    /// Host clock: tick `k` is released at `start + k dt` (absolute, so no drift).
    HostClock,
    /// The backend's clock: `read` blocks until the device's next frame.
    Backend,
    /// As fast as possible (simulations, tests): no deadlines.
    Unpaced,
}

/// The pacing actually used for a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Clock {
    Host,
    Backend,
    None,
}

impl LoopPacing {
    pub(crate) fn resolve(self, rig_drives_clock: bool) -> Clock {
        match self {
            LoopPacing::Auto if rig_drives_clock => Clock::Backend,
            LoopPacing::Auto | LoopPacing::HostClock => Clock::Host,
            LoopPacing::Backend => Clock::Backend,
            LoopPacing::Unpaced => Clock::None,
        }
    }
}

/// Release time of tick `k`: computed from the start each time, so errors never accumulate.
#[inline]
pub(crate) fn release(start: Instant, period_ns: u64, k: u64) -> Instant {
    start + Duration::from_nanos(period_ns.saturating_mul(k))
}

/// Wait until `deadline`: sleep until `spin` before it (the OS wakes late by tens of
/// microseconds), then busy-wait the rest.
#[inline]
pub(crate) fn wait_until(deadline: Instant, spin: Duration) {
    let now = Instant::now();
    if deadline <= now {
        return;
    }
    let left = deadline - now;
    if left > spin {
        std::thread::sleep(left - spin);
    }
    while Instant::now() < deadline {
        std::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_follows_the_backend() {
        assert_eq!(LoopPacing::Auto.resolve(true), Clock::Backend);
        assert_eq!(LoopPacing::Auto.resolve(false), Clock::Host);
        assert_eq!(LoopPacing::HostClock.resolve(true), Clock::Host);
        assert_eq!(LoopPacing::Unpaced.resolve(true), Clock::None);
    }

    #[test]
    fn releases_are_absolute() {
        let s = Instant::now();
        assert_eq!(release(s, 1_000_000, 1000) - s, Duration::from_secs(1));
    }

    #[test]
    fn wait_until_does_not_return_early() {
        let d = Instant::now() + Duration::from_millis(3);
        wait_until(d, Duration::from_micros(200));
        assert!(Instant::now() >= d);
    }
}
