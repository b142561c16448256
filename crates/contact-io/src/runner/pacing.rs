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

/// What one [`wait_until`] saw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Wait {
    /// The clock when the sleep returned (its first reading after it), ns; `None` when the
    /// wake-up point had already passed and the wait did not sleep.
    pub woke_ns: Option<u64>,
    /// The wake-up point the sleep asked for (`deadline - spin`), ns.
    pub wake_ns: u64,
    /// The clock when the wait returned: at or after the deadline, ns.
    pub now_ns: u64,
}

/// Wait until `deadline_ns`: sleep on the absolute deadline less `spin_ns` (the OS wakes late
/// by tens of microseconds; an absolute sleep cannot drift when interrupted), run `on_wake`
/// (work that warms the tick up, off the deadline), then spin on the clock for the rest.
/// Returns at or after the deadline, with the clock readings it made (no extra one: the first
/// reading after the sleep is the wake-up time).
#[inline]
pub(crate) fn wait_until(deadline_ns: u64, spin_ns: u64, on_wake: impl FnOnce()) -> Wait {
    let wake_ns = deadline_ns.saturating_sub(spin_ns);
    let mut now = now_ns();
    let mut woke_ns = None;
    if now < wake_ns {
        let ts = Timespec {
            tv_sec: (wake_ns / 1_000_000_000) as _,
            tv_nsec: (wake_ns % 1_000_000_000) as _,
        };
        // EINTR (a signal) only ends the sleep early: the spin below still waits.
        let _ = clock_nanosleep_absolute(ClockId::Monotonic, &ts);
        now = now_ns();
        woke_ns = Some(now);
    }
    on_wake();
    while now < deadline_ns {
        std::hint::spin_loop();
        now = now_ns();
    }
    Wait {
        woke_ns,
        wake_ns,
        now_ns: now,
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
            let mut warmed = false;
            let w = wait_until(d, spin, || warmed = true);
            assert!(warmed);
            assert!(w.now_ns >= d && now_ns() >= w.now_ns);
            assert_eq!(w.wake_ns, d.saturating_sub(spin));
            // A spin longer than the wait never sleeps; a sleep ends at or after its point.
            if spin > 3_000_000 {
                assert_eq!(w.woke_ns, None);
            }
            if let Some(t) = w.woke_ns {
                assert!(t >= w.wake_ns, "{w:?}");
            }
        }
    }
}
