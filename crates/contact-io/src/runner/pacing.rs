//! Pacing of the loop: the host's `CLOCK_MONOTONIC` with absolute deadlines
//! (`clock_nanosleep(TIMER_ABSTIME)` until shortly before the release, then a spin on the
//! clock for the rest), the backend's clock, or none.

use rustix::thread::{clock_nanosleep_absolute, ClockId};
use rustix::time::{clock_gettime, Timespec};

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
    /// As fast as possible (simulations, tests): no deadlines, no period jitter.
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

/// `CLOCK_MONOTONIC` now, ns (the vDSO: no system call).
#[inline]
pub(crate) fn now_ns() -> u64 {
    let t = clock_gettime(ClockId::Monotonic);
    (t.tv_sec as u64).wrapping_mul(1_000_000_000) + t.tv_nsec as u64
}

/// Release time of tick `k`, ns: computed from the start each time, so errors never accumulate.
#[inline]
pub(crate) fn release(start_ns: u64, period_ns: u64, k: u64) -> u64 {
    start_ns.saturating_add(period_ns.saturating_mul(k))
}

/// Wait until `deadline_ns`: sleep on the absolute deadline less `spin_ns` (the OS wakes late
/// by tens of microseconds; an absolute sleep cannot drift when interrupted), then spin on
/// the clock for the rest. Returns at or after the deadline.
#[inline]
pub(crate) fn wait_until(deadline_ns: u64, spin_ns: u64) {
    let wake = deadline_ns.saturating_sub(spin_ns);
    if now_ns() < wake {
        let ts = Timespec {
            tv_sec: (wake / 1_000_000_000) as _,
            tv_nsec: (wake % 1_000_000_000) as _,
        };
        // EINTR (a signal) only ends the sleep early: the spin below still waits.
        let _ = clock_nanosleep_absolute(ClockId::Monotonic, &ts);
    }
    while now_ns() < deadline_ns {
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
        assert_eq!(release(5, 1_000_000, 1000), 5 + 1_000_000_000);
    }

    #[test]
    fn the_clock_is_std_monotonic() {
        // Instant is CLOCK_MONOTONIC on Linux: both advance together.
        let (a, i) = (now_ns(), std::time::Instant::now());
        std::thread::sleep(std::time::Duration::from_millis(5));
        let (b, j) = (now_ns(), std::time::Instant::now());
        let d = (j - i).as_nanos() as i128 - i128::from(b - a);
        assert!(d.abs() < 1_000_000, "{d}");
    }

    #[test]
    fn wait_until_does_not_return_early() {
        for spin in [0, 200_000, 10_000_000] {
            let d = now_ns() + 3_000_000;
            wait_until(d, spin);
            assert!(now_ns() >= d);
        }
    }
}
