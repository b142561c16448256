//! What the loop reports about itself, shared by the runner (which measures it) and the
//! recorder (which writes it): how a run ended, its timing figures and the diagnostics
//! messages. Neither module depends on the other for these types.

use crate::hal::ErrorKind;
use crate::realtime::RealtimeStatus;
use contact_core::controller::Cause;
use core::fmt;

/// Which half of the tick's I/O failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Reading the state.
    Read,
    /// Writing the command.
    Write,
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum RunEnd {
    /// All configured ticks ran.
    Completed,
    /// A stop request (Ctrl-C) arrived before tick `tick`.
    Stopped {
        /// Ticks completed.
        tick: u64,
    },
    /// `consecutive` deadlines in a row were missed, the last at `tick`.
    DeadlineMisses {
        /// The tick of the last miss.
        tick: u64,
        /// The run of misses.
        consecutive: u32,
    },
    /// The watchdog was not fed in time (a stalled read or tick) at `tick`.
    Watchdog {
        /// The stalled tick.
        tick: u64,
    },
    /// The backend failed.
    Backend {
        /// The failing tick.
        tick: u64,
        /// Read or write.
        phase: Phase,
        /// The error's class.
        kind: ErrorKind,
    },
    /// The controller latched its fault mode (zero command) at `tick`.
    ControllerFault {
        /// The tick.
        tick: u64,
        /// Why.
        cause: Cause,
    },
    /// The recording failed (e.g. disk full) at `tick`.
    Recorder {
        /// The tick at which the failure was seen.
        tick: u64,
    },
}

impl RunEnd {
    /// A stable lower-case name.
    pub fn name(&self) -> &'static str {
        match self {
            RunEnd::Completed => "completed",
            RunEnd::Stopped { .. } => "stopped",
            RunEnd::DeadlineMisses { .. } => "deadline_misses",
            RunEnd::Watchdog { .. } => "watchdog",
            RunEnd::Backend { .. } => "backend",
            RunEnd::ControllerFault { .. } => "controller_fault",
            RunEnd::Recorder { .. } => "recorder",
        }
    }

    /// A fault, as opposed to completion or a requested stop.
    pub fn is_fault(&self) -> bool {
        !matches!(self, RunEnd::Completed | RunEnd::Stopped { .. })
    }
}

impl fmt::Display for RunEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunEnd::Completed => write!(f, "completed"),
            RunEnd::Stopped { tick } => write!(f, "stopped on request after {tick} ticks"),
            RunEnd::DeadlineMisses { tick, consecutive } => {
                write!(
                    f,
                    "{consecutive} consecutive deadline misses at tick {tick}"
                )
            }
            RunEnd::Watchdog { tick } => write!(f, "watchdog expired at tick {tick}"),
            RunEnd::Backend { tick, phase, kind } => {
                let p = match phase {
                    Phase::Read => "read",
                    Phase::Write => "write",
                };
                write!(f, "backend {p} error ({kind}) at tick {tick}")
            }
            RunEnd::ControllerFault { tick, cause } => {
                write!(f, "controller fault ({}) at tick {tick}", cause.name())
            }
            RunEnd::Recorder { tick } => write!(f, "recording failed at tick {tick}"),
        }
    }
}

/// A distribution summarised: median, 99th percentile, maximum (nanoseconds).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Quantiles {
    /// Number of values.
    pub count: u64,
    /// Median, ns.
    pub p50_ns: u64,
    /// 99th percentile, ns.
    pub p99_ns: u64,
    /// Maximum, ns.
    pub max_ns: u64,
}

/// The runner's timing figures at a point of the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Timing {
    /// Ticks measured.
    pub ticks: u64,
    /// Ticks that finished after their deadline.
    pub deadline_misses: u64,
    /// Current run of consecutive misses.
    pub consecutive_misses: u32,
    /// Longest run of consecutive misses.
    pub max_consecutive_misses: u32,
    /// Host-clock pacing: releases skipped because their own deadline had passed when the
    /// loop got the CPU back (after a stall of several periods the loop resumes on the grid,
    /// as cyclictest does, instead of running the lost ticks back to back).
    pub lost_periods: u64,
    /// Commands the device reported it received too late for their period (it applied an
    /// older command for that period); each also counts as a deadline miss.
    pub late_commands: u64,
    /// |actual period - dt| between consecutive tick starts.
    pub period_jitter: Quantiles,
    /// Time from a tick's start (release, or the backend's frame) to its command written and
    /// its record queued.
    pub compute: Quantiles,
}

/// Why a diagnostics message was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiagnosticsKind {
    /// Every [`crate::runner::RunnerConfig::diagnostics_every`] ticks.
    Periodic,
    /// At a fault, before the final message.
    Fault,
    /// At the end of the run.
    Final,
}

impl DiagnosticsKind {
    /// A stable lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            DiagnosticsKind::Periodic => "periodic",
            DiagnosticsKind::Fault => "fault",
            DiagnosticsKind::Final => "final",
        }
    }
}

/// A `/contact/diagnostics` message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Diagnostics {
    /// Tick at which it was taken.
    pub tick: u64,
    /// Time, s.
    pub t: f64,
    /// Why.
    pub kind: DiagnosticsKind,
    /// The timing figures so far.
    pub timing: Timing,
    /// Records dropped so far because the recorder's ring was full (clock-paced runs only).
    pub dropped: u64,
    /// Mode events beyond the run's event capacity, not kept in the run's event list (they
    /// are still recorded on `/contact/events`).
    pub dropped_events: u64,
    /// The real-time policy and what the control thread got.
    pub realtime: RealtimeStatus,
    /// How the run ended (fault and final messages).
    pub end: Option<RunEnd>,
    /// The error of the final zero-torque command, if it failed.
    pub stop_error: Option<ErrorKind>,
}
