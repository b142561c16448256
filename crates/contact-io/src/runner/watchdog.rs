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
        Self::start_off_cpu(timeout, hook, stack, None)
    }

    /// [`Watchdog::start_with_stack`], the thread kept off `avoid_cpu` (the control thread's
    /// CPU): its wake-ups every quarter of the timeout would otherwise land on the CPU the
    /// scheduler finds idle most, the control CPU, where a thread inside the kernel delays
    /// the control thread's wake-up on a kernel without preemption. Left alone when no other
    /// CPU is allowed.
    pub fn start_off_cpu(
        timeout: Duration,
        hook: Option<WatchdogHook>,
        stack: usize,
        avoid_cpu: Option<usize>,
    ) -> std::io::Result<Self> {
        let shared = Arc::new(Shared::default());
        let s = Arc::clone(&shared);
        let poll = (timeout / 4).max(Duration::from_micros(100));
        let thread = std::thread::Builder::new()
            .name("contact-watchdog".into())
            .stack_size(stack)
            .spawn(move || {
                if let Some(cpu) = avoid_cpu {
                    keep_off(cpu);
                }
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

/// Take `cpu` out of the calling thread's affinity, unless it is the only CPU allowed.
fn keep_off(cpu: usize) {
    use rustix::thread::{sched_getaffinity, sched_setaffinity, CpuSet};
    let Ok(mut set) = sched_getaffinity(None) else {
        return;
    };
    if cpu >= CpuSet::MAX_CPU || !set.is_set(cpu) || set.count() < 2 {
        return;
    }
    set.unset(cpu);
    let _ = sched_setaffinity(None, &set);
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

    #[test]
    fn keeps_off_the_cpu_it_is_told_to_avoid() {
        use rustix::thread::sched_getaffinity;
        let allowed = sched_getaffinity(None).unwrap();
        let Some(cpu) = (0..rustix::thread::CpuSet::MAX_CPU).find(|&c| allowed.is_set(c)) else {
            return;
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let hook: WatchdogHook = Arc::new(move || {
            let set = sched_getaffinity(None).unwrap();
            let _ = tx.send((set.is_set(cpu), set.count()));
        });
        let w = Watchdog::start_off_cpu(
            Duration::from_millis(20),
            Some(hook),
            DEFAULT_STACK,
            Some(cpu),
        )
        .unwrap();
        w.feed();
        let (on_it, count) = rx
            .recv_timeout(Duration::from_secs(5))
            .expect("the hook ran");
        if allowed.count() > 1 {
            assert!(!on_it, "the watchdog may still run on CPU {cpu}");
        } else {
            assert_eq!(count, 1, "a single allowed CPU is kept");
        }
    }
}
