//! Real-time scheduling of the control thread: `SCHED_FIFO` at a chosen priority, all memory
//! locked (`mlockall(MCL_CURRENT | MCL_FUTURE)`), an optional CPU, and a pre-faulted stack, so
//! the loop neither waits behind ordinary processes nor takes a page fault mid-tick.
//!
//! Like libfranka's `RealtimeConfig::kEnforce`, [`Realtime::Enforce`] refuses to start a loop
//! without what it asked for, with a typed [`RealtimeError`] naming what the system refused;
//! [`Realtime::BestEffort`] runs on and reports, in [`RealtimeStatus`], what it got and what it
//! did not. Only the thread that calls [`apply`] is raised: threads it started before (the
//! recorder's writer) keep their ordinary priority.

use core::fmt;
use rustix::io::Errno;
use rustix::process::{getrlimit, Resource};
use thread_priority::unix::{
    set_thread_priority_and_policy, thread_native_id, thread_schedule_policy_param,
    RealtimeThreadSchedulePolicy, ThreadSchedulePolicy,
};
use thread_priority::{ThreadPriority, ThreadPriorityValue};

/// How hard to ask for real-time scheduling.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Realtime {
    /// Fail before the first tick unless every setting was granted.
    Enforce,
    /// Take what the system grants and report the rest.
    BestEffort,
    /// Leave the thread as it is (simulations, tests).
    #[default]
    Off,
}

impl Realtime {
    /// A stable lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Realtime::Enforce => "enforce",
            Realtime::BestEffort => "best_effort",
            Realtime::Off => "off",
        }
    }

    /// Parse [`Realtime::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Realtime::Enforce, Realtime::BestEffort, Realtime::Off]
            .into_iter()
            .find(|r| r.name() == name)
    }
}

/// Real-time settings of the control thread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealtimeConfig {
    /// Enforce, best effort or off.
    pub mode: Realtime,
    /// `SCHED_FIFO` priority, 1..=99 (default 80, as libfranka and most rigs use).
    pub priority: u8,
    /// Pin the control thread to this CPU (`None`: leave the affinity alone).
    pub cpu: Option<usize>,
    /// Lock all current and future memory (`mlockall`).
    pub lock_memory: bool,
    /// Touch this many bytes of stack up front (default 256 KiB), so growing it later does not
    /// fault.
    pub prefault_stack: usize,
}

impl RealtimeConfig {
    /// The given mode with the defaults: priority 80, any CPU, memory locked, 256 KiB stack.
    pub const fn new(mode: Realtime) -> Self {
        Self {
            mode,
            priority: 80,
            cpu: None,
            lock_memory: true,
            prefault_stack: 256 * 1024,
        }
    }

    /// No real-time settings.
    pub const fn off() -> Self {
        Self::new(Realtime::Off)
    }
}

impl Default for RealtimeConfig {
    fn default() -> Self {
        Self::off()
    }
}

/// One setting the system refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// `SCHED_FIFO` at `priority` was refused with `errno`; `rtprio_limit` is the process's
    /// `RLIMIT_RTPRIO` (soft) at the time.
    Priority {
        /// The priority asked for.
        priority: u8,
        /// The OS error number.
        errno: i32,
        /// `RLIMIT_RTPRIO`, soft limit (`u64::MAX`: unlimited).
        rtprio_limit: u64,
    },
    /// `mlockall` was refused with `errno` (`RLIMIT_MEMLOCK` too small, no `CAP_IPC_LOCK`).
    LockMemory {
        /// The OS error number.
        errno: i32,
        /// `RLIMIT_MEMLOCK`, soft limit in bytes (`u64::MAX`: unlimited).
        memlock_limit: u64,
    },
    /// The thread could not be pinned to `cpu` (no such CPU, or outside the allowed set).
    Affinity {
        /// The CPU asked for.
        cpu: usize,
        /// The OS error number (0: no such CPU).
        errno: i32,
    },
}

fn errno_text(errno: i32) -> String {
    if errno == 0 {
        return "no such CPU".into();
    }
    std::io::Error::from_raw_os_error(errno).to_string()
}

fn limit_text(v: u64) -> String {
    if v == u64::MAX {
        "unlimited".into()
    } else {
        v.to_string()
    }
}

impl Refusal {
    /// A stable lower-case name of the setting refused.
    pub fn name(&self) -> &'static str {
        match self {
            Refusal::Priority { .. } => "sched_fifo",
            Refusal::LockMemory { .. } => "mlockall",
            Refusal::Affinity { .. } => "cpu_affinity",
        }
    }
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Refusal::Priority {
                priority,
                errno,
                rtprio_limit,
            } => write!(
                f,
                "SCHED_FIFO priority {priority} refused ({}): needs CAP_SYS_NICE or RLIMIT_RTPRIO >= {priority}, which is {}",
                errno_text(errno),
                limit_text(rtprio_limit)
            ),
            Refusal::LockMemory {
                errno,
                memlock_limit,
            } => write!(
                f,
                "mlockall refused ({}): needs CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK, which is {}",
                errno_text(errno),
                limit_text(memlock_limit)
            ),
            Refusal::Affinity { cpu, errno } => {
                write!(f, "pinning to CPU {cpu} refused ({})", errno_text(errno))
            }
        }
    }
}

/// [`Realtime::Enforce`] was not granted everything: the run did not start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealtimeError {
    /// The first setting refused.
    pub refused: Refusal,
}

impl fmt::Display for RealtimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "real-time policy enforce: {}", self.refused)
    }
}

impl std::error::Error for RealtimeError {}

/// What the control thread got.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RealtimeStatus {
    /// The policy asked for.
    pub mode: Realtime,
    /// The `SCHED_FIFO` priority in force (`None`: ordinary scheduling).
    pub priority: Option<u8>,
    /// Is all memory locked?
    pub memory_locked: bool,
    /// The CPU the thread is pinned to.
    pub cpu: Option<usize>,
    /// Bytes of stack touched up front.
    pub stack_prefaulted: usize,
    /// What was asked for and refused (best effort), in the order tried.
    pub refused: [Option<Refusal>; 3],
}

impl RealtimeStatus {
    /// The refusals, in order.
    pub fn refusals(&self) -> impl Iterator<Item = &Refusal> {
        self.refused.iter().flatten()
    }

    /// Everything asked for was granted.
    pub fn granted(&self) -> bool {
        self.refused.iter().all(Option::is_none)
    }
}

impl fmt::Display for RealtimeStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "realtime {}", self.mode.name())?;
        if self.mode == Realtime::Off {
            return Ok(());
        }
        match self.priority {
            Some(p) => write!(f, ": SCHED_FIFO {p}")?,
            None => write!(f, ": ordinary scheduling")?,
        }
        write!(
            f,
            ", memory {}",
            if self.memory_locked {
                "locked"
            } else {
                "not locked"
            }
        )?;
        if let Some(c) = self.cpu {
            write!(f, ", CPU {c}")?;
        }
        write!(
            f,
            ", {} KiB stack pre-faulted",
            self.stack_prefaulted / 1024
        )?;
        for r in self.refusals() {
            write!(f, "; {r}")?;
        }
        Ok(())
    }
}

/// The scheduling of the calling thread before [`apply`], put back by [`Restore::restore`].
#[derive(Debug)]
pub struct Restore {
    policy: Option<(ThreadSchedulePolicy, i32)>,
    affinity: Option<rustix::thread::CpuSet>,
    timer_slack_ns: Option<u64>,
}

impl Restore {
    /// Put the thread's policy, priority and affinity back (memory stays locked: it is
    /// process-wide and other threads may rely on it).
    pub fn restore(self) {
        if let Some((policy, prio)) = self.policy {
            let value = ThreadPriorityValue::try_from(u8::try_from(prio).unwrap_or(0))
                .map_or(ThreadPriority::Min, ThreadPriority::Crossplatform);
            let _ = set_thread_priority_and_policy(thread_native_id(), value, policy);
        }
        if let Some(set) = self.affinity {
            let _ = rustix::thread::sched_setaffinity(None, &set);
        }
        if let Some(slack) = self.timer_slack_ns {
            let _ = rustix::thread::set_current_timer_slack(std::num::NonZeroU64::new(slack));
        }
    }
}

fn rlimit(resource: Resource) -> u64 {
    getrlimit(resource).current.unwrap_or(u64::MAX)
}

fn errno_of(e: &thread_priority::Error) -> i32 {
    match e {
        thread_priority::Error::OS(n) => *n,
        _ => Errno::INVAL.raw_os_error(),
    }
}

/// Touch `bytes` of this thread's stack, so it is mapped (and, with `mlockall`, locked) before
/// the loop needs it.
#[inline(never)]
fn prefault_stack(bytes: usize) -> usize {
    const PAGE: usize = 4096;
    const CHUNK: usize = 16 * PAGE;
    fn touch(left: usize) -> usize {
        let mut buf = [0u8; CHUNK];
        let mut i = 0;
        while i < CHUNK {
            buf[i] = 1;
            i += PAGE;
        }
        std::hint::black_box(&mut buf);
        if left > CHUNK {
            CHUNK + touch(left - CHUNK)
        } else {
            CHUNK
        }
    }
    if bytes == 0 {
        0
    } else {
        touch(bytes)
    }
}

/// Apply `config` to the calling thread. `Off` changes nothing. `Enforce` fails at the first
/// refusal (with what was applied so far put back); `BestEffort` records refusals and runs on.
pub fn apply(config: &RealtimeConfig) -> Result<(RealtimeStatus, Restore), RealtimeError> {
    let mut status = RealtimeStatus {
        mode: config.mode,
        ..RealtimeStatus::default()
    };
    let mut restore = Restore {
        policy: None,
        affinity: None,
        timer_slack_ns: None,
    };
    if config.mode == Realtime::Off {
        return Ok((status, restore));
    }
    let enforce = config.mode == Realtime::Enforce;
    // The pacing sleep ends on time, not up to the default 50 us late. (The kernel gives a
    // SCHED_FIFO thread no slack anyway; this matters when SCHED_FIFO is refused.)
    if let Ok(slack) = rustix::thread::current_timer_slack() {
        if rustix::thread::set_current_timer_slack(std::num::NonZeroU64::new(1)).is_ok() {
            restore.timer_slack_ns = Some(slack);
        }
    }
    let mut refused = Vec::with_capacity(3);
    if let Some(cpu) = config.cpu {
        let before = rustix::thread::sched_getaffinity(None).ok();
        let mut set = rustix::thread::CpuSet::new();
        let result = if cpu < rustix::thread::CpuSet::MAX_CPU {
            set.set(cpu);
            rustix::thread::sched_setaffinity(None, &set).map_err(|e| e.raw_os_error())
        } else {
            Err(0)
        };
        match result {
            Ok(()) => {
                status.cpu = Some(cpu);
                restore.affinity = before;
            }
            Err(errno) => refused.push(Refusal::Affinity { cpu, errno }),
        }
    }
    if config.lock_memory {
        use rustix::mm::{mlockall, MlockAllFlags};
        match mlockall(MlockAllFlags::CURRENT | MlockAllFlags::FUTURE) {
            Ok(()) => status.memory_locked = true,
            Err(e) => refused.push(Refusal::LockMemory {
                errno: e.raw_os_error(),
                memlock_limit: rlimit(Resource::Memlock),
            }),
        }
    }
    let before = thread_schedule_policy_param(thread_native_id()).ok();
    let priority = config.priority.clamp(1, 99);
    let fifo = ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo);
    let asked = ThreadPriorityValue::try_from(priority)
        .map(ThreadPriority::Crossplatform)
        .map_err(|_| thread_priority::Error::OS(Errno::INVAL.raw_os_error()));
    match asked.and_then(|p| set_thread_priority_and_policy(thread_native_id(), p, fifo)) {
        Ok(()) => {
            status.priority = Some(priority);
            restore.policy = before.map(|(policy, params)| (policy, params.sched_priority));
        }
        Err(e) => refused.push(Refusal::Priority {
            priority,
            errno: errno_of(&e),
            rtprio_limit: rlimit(Resource::Rtprio),
        }),
    }
    status.stack_prefaulted = prefault_stack(config.prefault_stack);
    if enforce {
        if let Some(&first) = refused.first() {
            restore.restore();
            return Err(RealtimeError { refused: first });
        }
    }
    for (slot, r) in status.refused.iter_mut().zip(refused) {
        *slot = Some(r);
    }
    Ok((status, restore))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn off_changes_nothing() {
        let (s, _) = apply(&RealtimeConfig::off()).unwrap();
        assert_eq!(s.priority, None);
        assert!(!s.memory_locked);
        assert!(s.granted());
        assert_eq!(s.to_string(), "realtime off");
    }

    #[test]
    fn names_round_trip() {
        for r in [Realtime::Enforce, Realtime::BestEffort, Realtime::Off] {
            assert_eq!(Realtime::from_name(r.name()), Some(r));
        }
        assert_eq!(Realtime::from_name("fifo"), None);
    }

    #[test]
    fn an_impossible_cpu_is_refused_by_name() {
        let mut c = RealtimeConfig::new(Realtime::Enforce);
        c.cpu = Some(100_000);
        c.lock_memory = false;
        let e = apply(&c).unwrap_err();
        assert_eq!(
            e.refused,
            Refusal::Affinity {
                cpu: 100_000,
                errno: 0
            }
        );
        assert!(e.to_string().contains("CPU 100000"), "{e}");
        c.mode = Realtime::BestEffort;
        c.priority = 1;
        let (s, restore) = apply(&c).unwrap();
        restore.restore();
        assert_eq!(s.cpu, None);
        assert_eq!(s.refusals().next().map(Refusal::name), Some("cpu_affinity"));
        assert_eq!(s.stack_prefaulted, 256 * 1024);
    }

    #[test]
    fn refusal_messages_name_the_limit() {
        let r = Refusal::Priority {
            priority: 80,
            errno: Errno::PERM.raw_os_error(),
            rtprio_limit: 0,
        };
        let t = r.to_string();
        assert!(
            t.contains("SCHED_FIFO priority 80") && t.contains("RLIMIT_RTPRIO >= 80, which is 0"),
            "{t}"
        );
    }
}
