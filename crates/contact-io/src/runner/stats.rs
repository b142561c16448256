//! Timing statistics of the loop: deadline misses and preallocated log-linear histograms of
//! period jitter, tick compute time and the pacing sleep's wake-up latency, so recording a
//! tick never allocates.

use crate::diagnostics::{Quantiles, Timing};
use std::time::Duration;

/// Sub-buckets per power of two: quantiles are exact below 64 ns and within 1/32 (3 %) above.
const SUB: u32 = 32;
const LINEAR: u64 = 64;
const BINS: usize = LINEAR as usize + (64 - 6) * SUB as usize;

/// A histogram of durations in nanoseconds, allocated once.
#[derive(Clone, PartialEq, Eq)]
pub struct Histogram {
    counts: Box<[u64; BINS]>,
    count: u64,
    max: u64,
}

impl std::fmt::Debug for Histogram {
    // The bins are thousands of numbers: the count and the maximum say what a debug print needs.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Histogram")
            .field("count", &self.count)
            .field("max", &self.max)
            .finish_non_exhaustive()
    }
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

fn bin(v: u64) -> usize {
    if v < LINEAR {
        return v as usize;
    }
    let exp = 63 - v.leading_zeros(); // >= 6
    let sub = (v >> (exp - 5)) & u64::from(SUB - 1);
    LINEAR as usize + (exp as usize - 6) * SUB as usize + sub as usize
}

/// The largest value that falls in bin `i`.
fn upper(i: usize) -> u64 {
    if i < LINEAR as usize {
        return i as u64;
    }
    let j = i - LINEAR as usize;
    let exp = (j / SUB as usize) as u32 + 6;
    let sub = (j % SUB as usize) as u64;
    let width = 1u64 << (exp - 5);
    ((u64::from(SUB) + sub) << (exp - 5)).saturating_add(width - 1)
}

impl Histogram {
    /// An empty histogram (allocates its bins).
    pub fn new() -> Self {
        Self {
            counts: Box::new([0; BINS]),
            count: 0,
            max: 0,
        }
    }

    /// Add one value, ns. No allocation.
    #[inline]
    pub fn record(&mut self, ns: u64) {
        self.counts[bin(ns)] += 1;
        self.count += 1;
        self.max = self.max.max(ns);
    }

    /// Add one duration.
    #[inline]
    pub fn record_duration(&mut self, d: Duration) {
        self.record(u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
    }

    /// Number of values.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// The `q`-quantile (0..=1), ns: the upper edge of its bin, never above the maximum.
    pub fn quantile(&self, q: f64) -> u64 {
        if self.count == 0 {
            return 0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.count as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return upper(i).min(self.max);
            }
        }
        self.max
    }

    /// The largest value, ns.
    pub fn max(&self) -> u64 {
        self.max
    }

    /// The non-empty bins in order: (the largest value a bin holds, ns; its count). Bins of
    /// two histograms with the same upper edge hold the same values, so these lines add up
    /// across runs.
    pub fn bins(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        self.counts
            .iter()
            .enumerate()
            .filter(|(_, &c)| c > 0)
            .map(|(i, &c)| (upper(i), c))
    }

    /// p50, p99 and maximum.
    pub fn quantiles(&self) -> Quantiles {
        Quantiles {
            count: self.count,
            p50_ns: self.quantile(0.5),
            p99_ns: self.quantile(0.99),
            max_ns: self.max,
        }
    }
}

/// The host-clock pacing sleep's wake-up latency, as cyclictest measures it but from the
/// loop itself: per sleep, how long after the wake-up point it asked for
/// (`release - RunnerConfig::spin`) `clock_nanosleep` returned. The spin covers latencies up
/// to the spin; a longer one starts the tick late.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Wakeup {
    /// Sleeps measured (0 when not paced by the host clock).
    pub count: u64,
    /// Median latency, ns.
    pub p50_ns: u64,
    /// 99th percentile, ns.
    pub p99_ns: u64,
    /// 99.9th percentile, ns.
    pub p999_ns: u64,
    /// Maximum, ns.
    pub max_ns: u64,
    /// Sleeps that returned after the release itself: the spin did not cover the latency.
    pub late: u64,
    /// The spin, ns.
    pub spin_ns: u64,
}

/// Live timing statistics (owned by the loop).
#[derive(Clone, Debug, Default)]
pub struct TimingStats {
    ticks: u64,
    misses: u64,
    consecutive: u32,
    max_consecutive: u32,
    jitter: Histogram,
    compute: Histogram,
    wakeup: Histogram,
    late_wakeups: u64,
    lost_periods: u64,
    late_commands: u64,
}

impl TimingStats {
    /// Empty statistics (allocates the histograms).
    pub fn new() -> Self {
        Self::default()
    }

    /// Record one tick: its compute time and whether it missed its deadline; returns the
    /// current run of consecutive misses.
    #[inline]
    pub fn tick(&mut self, compute: Duration, missed: bool) -> u32 {
        self.tick_ns(
            u64::try_from(compute.as_nanos()).unwrap_or(u64::MAX),
            missed,
        )
    }

    /// [`TimingStats::tick`] in nanoseconds.
    #[inline]
    pub fn tick_ns(&mut self, compute_ns: u64, missed: bool) -> u32 {
        self.ticks += 1;
        self.compute.record(compute_ns);
        if missed {
            self.misses += 1;
            self.consecutive += 1;
            self.max_consecutive = self.max_consecutive.max(self.consecutive);
        } else {
            self.consecutive = 0;
        }
        self.consecutive
    }

    /// Count `n` releases skipped: their deadline had passed before the loop could start
    /// them, so no tick ran for them.
    #[inline]
    pub fn lost_periods(&mut self, n: u64) {
        self.lost_periods += n;
    }

    /// Count `n` commands that the backend reports reached the device too late for their
    /// period (the device applied an older one).
    #[inline]
    pub fn late_commands(&mut self, n: u64) {
        self.late_commands += n;
    }

    /// The current run of consecutive misses.
    #[inline]
    pub fn consecutive_misses(&self) -> u32 {
        self.consecutive
    }

    /// [`TimingStats::period`] in nanoseconds.
    #[inline]
    pub fn period_ns(&mut self, actual_ns: u64, period_ns: u64) {
        self.jitter.record(actual_ns.abs_diff(period_ns));
    }

    /// Record one period: `actual` between two tick starts against the nominal `period`.
    #[inline]
    pub fn period(&mut self, actual: Duration, period: Duration) {
        self.jitter.record_duration(actual.abs_diff(period));
    }

    /// Record one pacing sleep: it returned `latency_ns` after its wake-up point; `late` when
    /// that was after the release.
    #[inline]
    pub fn wakeup_ns(&mut self, latency_ns: u64, late: bool) {
        self.wakeup.record(latency_ns);
        self.late_wakeups += u64::from(late);
    }

    /// The wake-up latency so far, for a spin of `spin_ns` (scans the histogram).
    pub fn wakeup(&self, spin_ns: u64) -> Wakeup {
        let h = &self.wakeup;
        Wakeup {
            count: h.count(),
            p50_ns: h.quantile(0.5),
            p99_ns: h.quantile(0.99),
            p999_ns: h.quantile(0.999),
            max_ns: h.max(),
            late: self.late_wakeups,
            spin_ns,
        }
    }

    /// The wake-up latencies so far, ns.
    pub fn wakeup_histogram(&self) -> &Histogram {
        &self.wakeup
    }

    /// The figures so far (scans the histograms; no allocation).
    pub fn timing(&self) -> Timing {
        Timing {
            ticks: self.ticks,
            deadline_misses: self.misses,
            consecutive_misses: self.consecutive,
            max_consecutive_misses: self.max_consecutive,
            lost_periods: self.lost_periods,
            late_commands: self.late_commands,
            period_jitter: self.jitter.quantiles(),
            compute: self.compute.quantiles(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_monotone_and_cover_their_values() {
        let mut prev = 0;
        for v in (0..200_000u64).chain([u64::MAX / 3, u64::MAX]) {
            let b = bin(v);
            assert!(b >= prev, "bin not monotone at {v}");
            assert!(b < BINS);
            assert!(upper(b) >= v, "upper({b}) = {} < {v}", upper(b));
            // Relative resolution 1/32 above the linear range.
            assert!(upper(b) - v <= v / 32 + 1, "coarse at {v}");
            prev = b;
        }
    }

    #[test]
    fn quantiles_of_a_known_distribution() {
        let mut h = Histogram::new();
        for v in 1..=1000u64 {
            h.record(v * 1000); // 1 us .. 1 ms
        }
        let q = h.quantiles();
        assert_eq!(q.count, 1000);
        assert_eq!(q.max_ns, 1_000_000);
        let within = |got: u64, want: u64| got >= want && got <= want + want / 32;
        assert!(within(q.p50_ns, 500_000), "p50 {}", q.p50_ns);
        assert!(within(q.p99_ns, 990_000), "p99 {}", q.p99_ns);
        assert_eq!(Histogram::new().quantile(0.5), 0);
    }

    #[test]
    fn consecutive_misses_reset_on_a_met_deadline() {
        let mut s = TimingStats::new();
        let d = Duration::from_micros(10);
        assert_eq!(s.tick(d, true), 1);
        assert_eq!(s.tick(d, true), 2);
        assert_eq!(s.tick(d, false), 0);
        assert_eq!(s.tick(d, true), 1);
        let t = s.timing();
        assert_eq!(
            (t.ticks, t.deadline_misses, t.max_consecutive_misses),
            (4, 3, 2)
        );
        s.period(Duration::from_micros(1010), Duration::from_millis(1));
        s.period(Duration::from_micros(990), Duration::from_millis(1));
        assert_eq!(s.timing().period_jitter.max_ns, 10_000);
    }

    #[test]
    fn wake_up_latency_counts_late_sleeps() {
        let mut s = TimingStats::new();
        assert_eq!(s.wakeup(150_000).count, 0);
        for us in 1..=1000u64 {
            // 1 us .. 1 ms after the wake-up point; late beyond a 150 us spin.
            s.wakeup_ns(us * 1000, us > 150);
        }
        let w = s.wakeup(150_000);
        assert_eq!((w.count, w.late, w.spin_ns), (1000, 850, 150_000));
        assert_eq!(w.max_ns, 1_000_000);
        let within = |got: u64, want: u64| got >= want && got <= want + want / 32;
        assert!(within(w.p999_ns, 999_000), "p99.9 {}", w.p999_ns);
        assert!(
            within(w.p99_ns, 990_000) && within(w.p50_ns, 500_000),
            "{w:?}"
        );
    }
}
