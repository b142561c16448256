//! Shared by the benches: the clock and the criterion settings.
//!
//! By default the benches time the calling thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`)
//! rather than the wall clock: on a virtual machine whose vCPUs are preempted by the host
//! (steal time), wall-clock time counts the time the vCPU did not run, and CPU time does not.
//! `CONTACT_BENCH_CLOCK=wall` switches to criterion's wall clock.

// Each bench is its own crate and uses only part of this module.
#![allow(dead_code)]

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{Criterion, Throughput};
use rustix::time::{clock_gettime, ClockId};
use std::time::Duration;

/// The calling thread's CPU time, ns.
pub fn thread_cpu_ns() -> u64 {
    let t = clock_gettime(ClockId::ThreadCPUTime);
    let s = u64::try_from(t.tv_sec).unwrap_or(0);
    let ns = u64::try_from(t.tv_nsec).unwrap_or(0);
    s * 1_000_000_000 + ns
}

/// Criterion measurement: CPU time of the benchmarking thread, ns.
pub struct ThreadCpu;

impl Measurement for ThreadCpu {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        thread_cpu_ns()
    }
    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// Formats ns values as criterion's wall clock does (ps ... s), marked "cpu".
struct CpuFormatter;

fn time_unit(ns: f64) -> (f64, &'static str) {
    if ns < 1.0 {
        (1e3, "ps cpu")
    } else if ns < 1e3 {
        (1.0, "ns cpu")
    } else if ns < 1e6 {
        (1e-3, "µs cpu")
    } else if ns < 1e9 {
        (1e-6, "ms cpu")
    } else {
        (1e-9, "s cpu")
    }
}

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = time_unit(typical);
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }

    fn scale_throughputs(
        &self,
        _typical: f64,
        throughput: &Throughput,
        values: &mut [f64],
    ) -> &'static str {
        let (n, unit) = match throughput {
            Throughput::Bytes(n) | Throughput::BytesDecimal(n) => (*n as f64, "B/s cpu"),
            Throughput::Elements(n) => (*n as f64, "elem/s cpu"),
        };
        // Per second of CPU time.
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        unit
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

/// Is the wall clock asked for (`CONTACT_BENCH_CLOCK=wall`)?
pub fn wall_clock() -> bool {
    std::env::var("CONTACT_BENCH_CLOCK").is_ok_and(|v| v == "wall")
}

/// The settings of the nanosecond-scale benches (the whole suite stays within minutes on
/// two cores); command-line flags applied afterwards still override them.
pub fn settings<M: Measurement>(c: Criterion<M>) -> Criterion<M> {
    c.warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(50)
}

/// A `main` that runs the given bench functions (generic over the measurement) under the
/// thread CPU clock, or the wall clock with `CONTACT_BENCH_CLOCK=wall`.
#[macro_export]
macro_rules! bench_main {
    ($($f:ident),+ $(,)?) => {
        fn main() {
            if common::wall_clock() {
                let mut c = common::settings(criterion::Criterion::default()).configure_from_args();
                $($f(&mut c);)+
                c.final_summary();
            } else {
                let mut c = common::settings(
                    criterion::Criterion::default().with_measurement(common::ThreadCpu),
                )
                .configure_from_args();
                $($f(&mut c);)+
                c.final_summary();
            }
        }
    };
}

/// A measurement that can also time single calls (for `iter_custom`).
pub trait Stopwatch: Measurement + Sized {
    /// The clock.
    fn instance() -> Self;
    /// A reading of the clock, ns.
    fn now_ns(&self) -> u64;
    /// `ns` as a value of the measurement.
    fn value_of(&self, ns: u64) -> Self::Value;
}

impl Stopwatch for ThreadCpu {
    fn instance() -> Self {
        ThreadCpu
    }
    fn now_ns(&self) -> u64 {
        thread_cpu_ns()
    }
    fn value_of(&self, ns: u64) -> u64 {
        ns
    }
}

impl Stopwatch for criterion::measurement::WallTime {
    fn instance() -> Self {
        criterion::measurement::WallTime
    }
    fn now_ns(&self) -> u64 {
        static EPOCH: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
        let d = EPOCH.get_or_init(std::time::Instant::now).elapsed();
        u64::try_from(d.as_nanos()).unwrap_or(u64::MAX)
    }
    fn value_of(&self, ns: u64) -> Duration {
        Duration::from_nanos(ns)
    }
}
