//! A watchdog thread, armed by the first feed: trips when the loop stops feeding it for longer
//! than its timeout (a hung device read, a stalled tick), runs an optional hook at once (e.g.
//! cut the amplifier), and the loop ends the run with [`super::RunEnd::Watchdog`] as soon as it
//! regains control.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The watchdog thread's stack: it needs little, and with locked memory every byte is locked.
pub const DEFAULT_STACK: usize = 64 * 1024;

/// Called from the watchdog thread when it trips.
pub type WatchdogHook = Arc<dyn Fn() + Send + Sync>;

#[derive(Default)]
struct Shared {
    heartbeat: AtomicU64,
    tripped: AtomicBool,
    done: AtomicBool,
}

/// A running watchdog; stops its thread on drop.
pub struct Watchdog {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

impl Watchdog {
    /// Start watching with `timeout`, on a thread with the default stack (64 KiB).
    pub fn start(timeout: Duration, hook: Option<WatchdogHook>) -> std::io::Result<Self> {
        Self::start_with_stack(timeout, hook, DEFAULT_STACK)
    }

    /// [`Watchdog::start`] with a thread stack of `stack` bytes; fails when the thread cannot
    /// be started.
    pub fn start_with_stack(
        timeout: Duration,
        hook: Option<WatchdogHook>,
        stack: usize,
    ) -> std::io::Result<Self> {
        let shared = Arc::new(Shared::default());
        let s = Arc::clone(&shared);
        let poll = (timeout / 4).max(Duration::from_micros(100));
        let thread = std::thread::Builder::new()
            .name("contact-watchdog".into())
            .stack_size(stack)
            .spawn(move || {
                let mut seen = s.heartbeat.load(Ordering::Acquire);
                let mut since = Instant::now();
                while !s.done.load(Ordering::Acquire) {
                    std::thread::park_timeout(poll);
                    let beat = s.heartbeat.load(Ordering::Acquire);
                    // Armed by the first feed: the set-up before the first tick (locking
                    // memory can take longer than the timeout) is not a stalled tick.
                    if beat != seen || beat == 0 {
                        seen = beat;
                        since = Instant::now();
                    } else if since.elapsed() > timeout && !s.done.load(Ordering::Acquire) {
                        s.tripped.store(true, Ordering::Release);
                        if let Some(h) = &hook {
                            h();
                        }
                        return;
                    }
                }
            })?;
        Ok(Self {
            shared,
            thread: Some(thread),
        })
    }

    /// The loop is alive (one atomic increment).
    #[inline]
    pub fn feed(&self) {
        self.shared.heartbeat.fetch_add(1, Ordering::Release);
    }

    /// Has the watchdog tripped?
    #[inline]
    pub fn tripped(&self) -> bool {
        self.shared.tripped.load(Ordering::Acquire)
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.shared.done.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_when_not_fed_and_runs_the_hook() {
        let hits = Arc::new(AtomicU64::new(0));
        let h = Arc::clone(&hits);
        let w = Watchdog::start(
            Duration::from_millis(100),
            Some(Arc::new(move || {
                h.fetch_add(1, Ordering::SeqCst);
            })),
        )
        .unwrap();
        for _ in 0..10 {
            w.feed();
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(!w.tripped(), "tripped while fed");
        let t0 = Instant::now();
        while !w.tripped() && t0.elapsed() < Duration::from_secs(2) {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(w.tripped());
        assert!(t0.elapsed() >= Duration::from_millis(90), "tripped early");
        assert_eq!(hits.load(Ordering::SeqCst), 1);
    }
}
