//! The control thread's page faults and context switches over a run, read from
//! `/proc/thread-self` before the first tick and after the last (never during the ticks).
//! With memory locked and the stack pre-faulted a tick takes no page fault; under `SCHED_FIFO`
//! an involuntary switch means something of higher priority (or the kernel) took the CPU.

use std::fs;

/// Counters of one thread, from `/proc/thread-self/stat` and `.../status`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ThreadCounters {
    /// Minor page faults (a page mapped without I/O).
    pub minor_faults: u64,
    /// Major page faults (a page read from disk).
    pub major_faults: u64,
    /// Voluntary context switches (the pacing sleep, a blocking read).
    pub voluntary_switches: u64,
    /// Involuntary context switches (preempted).
    pub involuntary_switches: u64,
}

impl ThreadCounters {
    /// The calling thread's counters now; `None` without `/proc`.
    pub fn now() -> Option<Self> {
        let stat = fs::read_to_string("/proc/thread-self/stat").ok()?;
        let status = fs::read_to_string("/proc/thread-self/status").ok()?;
        Self::parse(&stat, &status)
    }

    /// Parse the two files' texts.
    fn parse(stat: &str, status: &str) -> Option<Self> {
        // The name (field 2) may hold spaces and parentheses: count fields after its last ')'.
        let rest = &stat[stat.rfind(')')? + 1..];
        let fields: Vec<&str> = rest.split_whitespace().collect();
        // Field 3 is the state (index 0): minflt is field 10, majflt field 12.
        let field = |n: usize| fields.get(n - 3)?.parse::<u64>().ok();
        let line = |key: &str| {
            status
                .lines()
                .find_map(|l| l.strip_prefix(key)?.trim().parse::<u64>().ok())
        };
        Some(Self {
            minor_faults: field(10)?,
            major_faults: field(12)?,
            voluntary_switches: line("voluntary_ctxt_switches:")?,
            involuntary_switches: line("nonvoluntary_ctxt_switches:")?,
        })
    }

    /// The counts from `earlier` to `self`.
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            minor_faults: self.minor_faults.saturating_sub(earlier.minor_faults),
            major_faults: self.major_faults.saturating_sub(earlier.major_faults),
            voluntary_switches: self
                .voluntary_switches
                .saturating_sub(earlier.voluntary_switches),
            involuntary_switches: self
                .involuntary_switches
                .saturating_sub(earlier.involuntary_switches),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_name_with_spaces_and_parentheses() {
        let stat = "4242 (a (b) c) S 1 4242 4242 0 -1 4194560 17 0 3 0 5 2 0 0 20 0 1 0 1 1 1";
        let status = "Name:\ta\nvoluntary_ctxt_switches:\t12\nnonvoluntary_ctxt_switches:\t4\n";
        let c = ThreadCounters::parse(stat, status).unwrap();
        assert_eq!(
            c,
            ThreadCounters {
                minor_faults: 17,
                major_faults: 3,
                voluntary_switches: 12,
                involuntary_switches: 4,
            }
        );
        assert_eq!(ThreadCounters::parse("garbage", status), None);
    }

    #[test]
    fn touching_new_pages_counts_minor_faults() {
        let before = ThreadCounters::now().expect("/proc on Linux");
        // 64 fresh pages, written once each (not locked: this test does not call mlockall). The
        // buffer is above the largest threshold glibc raises its mmap threshold to (32 MiB), so
        // its pages are new whatever other tests of this binary allocated and freed before.
        let mut v = vec![0u8; (32 << 20) + 64 * 4096 + 4096];
        for i in (0..64 * 4096 + 4096).step_by(4096) {
            v[i] = 1;
        }
        std::hint::black_box(&mut v);
        let d = ThreadCounters::now().unwrap().since(&before);
        assert!(d.minor_faults >= 1, "{d:?}");
    }
}
