//! Turning points of the force error with hysteresis, and the oscillation frequency and damping
//! estimated from them (logarithmic decrement).

use num_traits::Float;

/// How many of the first extrema after first contact are kept for the frequency and damping
/// estimate.
pub const FIRST_EXTREMA: usize = 32;
/// How many of the latest extrema are kept for the growth test of the verdict.
pub const LATE_EXTREMA: usize = 16;

/// One confirmed turning point of the error `e = f - f_d(t)`, refined to sub-sample accuracy by
/// a parabola through the three samples around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum<T> {
    /// Time of the vertex, s.
    pub t: T,
    /// Error at the vertex, N.
    pub e: T,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Candidate<T> {
    t: T,
    e: T,
    left: Option<T>,
    right: Option<T>,
    /// The first sample seen: a run that starts on its maximum has no turning point there.
    at_start: bool,
}

impl<T: Float> Candidate<T> {
    fn new(t: T, e: T, left: Option<T>, at_start: bool) -> Self {
        Self {
            t,
            e,
            left,
            right: None,
            at_start,
        }
    }

    /// Vertex of the parabola through (left, e, right) at uniform spacing `dt`.
    fn refine(&self, dt: T) -> Extremum<T> {
        let half = T::from(0.5).unwrap_or_else(T::zero);
        if let (Some(y0), Some(y2)) = (self.left, self.right) {
            let y1 = self.e;
            let den = y0 - (y1 + y1) + y2;
            if den != T::zero() {
                let p = (half * (y0 - y2) / den).max(-half).min(half);
                let e = y1 - half * half * (y0 - y2) * p;
                let t = self.t + p * dt;
                if e.is_finite() && t.is_finite() {
                    return Extremum { t, e };
                }
            }
        }
        Extremum {
            t: self.t,
            e: self.e,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Direction<T> {
    /// Nothing seen yet.
    Empty,
    /// Direction not known yet: the first sample and the highest and lowest samples so far.
    Unknown {
        start: T,
        hi: Candidate<T>,
        lo: Candidate<T>,
    },
    /// Rising towards a maximum candidate.
    Rising(Candidate<T>),
    /// Falling towards a minimum candidate.
    Falling(Candidate<T>),
}

/// Streaming extremum detector: a turning point is confirmed once the signal has moved back from
/// it by more than the hysteresis. O(1) per sample, fixed storage.
#[derive(Clone, Debug)]
pub struct ExtremaTracker<T> {
    hysteresis: T,
    dt: T,
    dir: Direction<T>,
    prev: Option<T>,
    first: [Extremum<T>; FIRST_EXTREMA],
    late: [Extremum<T>; LATE_EXTREMA],
    count: u32,
}

impl<T: Float> ExtremaTracker<T> {
    /// A tracker ignoring reversals no larger than `hysteresis`, for samples `dt` apart.
    pub fn new(hysteresis: T, dt: T) -> Self {
        Self {
            hysteresis,
            dt,
            dir: Direction::Empty,
            prev: None,
            first: [Extremum {
                t: T::zero(),
                e: T::zero(),
            }; FIRST_EXTREMA],
            late: [Extremum {
                t: T::zero(),
                e: T::zero(),
            }; LATE_EXTREMA],
            count: 0,
        }
    }

    /// Back to no samples seen.
    pub fn reset(&mut self) {
        *self = Self::new(self.hysteresis, self.dt);
    }

    fn emit(&mut self, c: &Candidate<T>) {
        let x = c.refine(self.dt);
        let n = self.count as usize;
        if let Some(slot) = self.first.get_mut(n) {
            *slot = x;
        }
        self.late[n % LATE_EXTREMA] = x;
        self.count = self.count.saturating_add(1);
    }

    /// Feeds the error `e` at time `t`.
    pub fn update(&mut self, t: T, e: T) {
        let h = self.hysteresis;
        let prev = self.prev;
        self.prev = Some(e);
        self.dir = match self.dir {
            Direction::Empty => {
                let c = Candidate::new(t, e, None, true);
                Direction::Unknown {
                    start: e,
                    hi: c,
                    lo: c,
                }
            }
            Direction::Unknown {
                start,
                mut hi,
                mut lo,
            } => {
                if e > hi.e {
                    hi = Candidate::new(t, e, prev, false);
                } else if hi.right.is_none() && !hi.at_start {
                    hi.right = Some(e);
                }
                if e < lo.e {
                    lo = Candidate::new(t, e, prev, false);
                } else if lo.right.is_none() && !lo.at_start {
                    lo.right = Some(e);
                }
                if e < hi.e - h {
                    // A first maximum must also stand out from where the record began.
                    if !hi.at_start && hi.e > start + h {
                        self.emit(&hi);
                    }
                    Direction::Falling(Candidate::new(t, e, prev, false))
                } else if e > lo.e + h {
                    if !lo.at_start && lo.e < start - h {
                        self.emit(&lo);
                    }
                    Direction::Rising(Candidate::new(t, e, prev, false))
                } else {
                    Direction::Unknown { start, hi, lo }
                }
            }
            Direction::Rising(mut c) => {
                if e > c.e {
                    Direction::Rising(Candidate::new(t, e, prev, false))
                } else {
                    if c.right.is_none() {
                        c.right = Some(e);
                    }
                    if e < c.e - h {
                        self.emit(&c);
                        Direction::Falling(Candidate::new(t, e, prev, false))
                    } else {
                        Direction::Rising(c)
                    }
                }
            }
            Direction::Falling(mut c) => {
                if e < c.e {
                    Direction::Falling(Candidate::new(t, e, prev, false))
                } else {
                    if c.right.is_none() {
                        c.right = Some(e);
                    }
                    if e > c.e + h {
                        self.emit(&c);
                        Direction::Rising(Candidate::new(t, e, prev, false))
                    } else {
                        Direction::Falling(c)
                    }
                }
            }
        };
    }

    /// Number of extrema confirmed so far (saturating).
    pub fn count(&self) -> u32 {
        self.count
    }

    /// The first confirmed extrema, oldest first (at most [`FIRST_EXTREMA`]).
    pub fn first(&self) -> &[Extremum<T>] {
        let n = (self.count as usize).min(FIRST_EXTREMA);
        &self.first[..n]
    }

    /// The `k`-th latest extremum (`k = 0` is the newest), if it is still in the ring.
    pub fn latest(&self, k: usize) -> Option<Extremum<T>> {
        let n = self.count as usize;
        if k >= n.min(LATE_EXTREMA) {
            return None;
        }
        Some(self.late[(n - 1 - k) % LATE_EXTREMA])
    }

    /// Number of extrema available through [`Self::latest`].
    pub fn latest_len(&self) -> usize {
        (self.count as usize).min(LATE_EXTREMA)
    }
}

/// The first run of consecutive extrema with `|e| >= threshold` (empty if none).
fn oscillation_run<T: Float>(extrema: &[Extremum<T>], threshold: T) -> &[Extremum<T>] {
    let Some(a) = extrema.iter().position(|x| x.e.abs() >= threshold) else {
        return &[];
    };
    let run = &extrema[a..];
    let len = run
        .iter()
        .position(|x| x.e.abs() < threshold)
        .unwrap_or(run.len());
    &run[..len]
}

/// The times of the first and last extremum of the run [`oscillation`] estimates on.
pub fn oscillation_span<T: Float>(extrema: &[Extremum<T>], threshold: T) -> Option<(T, T)> {
    let run = oscillation_run(extrema, threshold);
    Some((run.first()?.t, run.last()?.t))
}

/// Frequency (Hz) and damping ratio of the oscillation in `extrema`.
///
/// The oscillation is the first run of consecutive extrema whose magnitude `|e|` is at least
/// `threshold` (smaller ones are noise or the settled tail). The frequency is `1 / (2 h)` with
/// `h` the mean spacing of the run's extrema (a half period of the damped oscillation, so this is
/// the damped frequency `omega_d / 2 pi`). The damping comes from the logarithmic decrement of
/// same-sign peaks, `delta = ln(|e_k| / |e_{k+2}|)` averaged over the run for both signs, and
/// `zeta = delta / sqrt(4 pi^2 + delta^2)`; it is negative for a growing oscillation.
pub fn oscillation<T: Float>(extrema: &[Extremum<T>], threshold: T) -> (Option<T>, Option<T>) {
    let run = oscillation_run(extrema, threshold);
    let (Some(first), Some(last)) = (run.first(), run.last()) else {
        return (None, None);
    };
    let n = T::from(run.len() - 1).unwrap_or_else(T::zero);
    let span = last.t - first.t;
    let freq = if run.len() >= 2 && span > T::zero() {
        let hz = n / (span + span);
        hz.is_finite().then_some(hz)
    } else {
        None
    };
    // Sum of log ratios over whole periods, for each sign (parity) separately.
    let (mut logs, mut periods) = (T::zero(), T::zero());
    for start in 0..2 {
        let Some(p0) = run.get(start) else { continue };
        let last_same = start + (run.len() - 1 - start) / 2 * 2;
        if last_same <= start {
            continue;
        }
        let Some(pn) = run.get(last_same) else {
            continue;
        };
        // Both magnitudes are >= threshold > 0 here, so the logarithm is finite.
        logs = logs + (p0.e.abs() / pn.e.abs()).ln();
        periods = periods + T::from((last_same - start) / 2).unwrap_or_else(T::zero);
    }
    let zeta = if periods > T::zero() {
        let delta = logs / periods;
        let two_pi = T::from(core::f64::consts::TAU).unwrap_or_else(T::one);
        let z = delta / (two_pi * two_pi + delta * delta).sqrt();
        z.is_finite().then_some(z)
    } else {
        None
    };
    (freq, zeta)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(tr: &mut ExtremaTracker<f64>, f: impl Fn(f64) -> f64, n: usize, dt: f64) {
        for i in 0..n {
            let t = i as f64 * dt;
            tr.update(t, f(t));
        }
    }

    #[test]
    fn finds_sine_peaks_with_subsample_accuracy() {
        let dt = 1e-3;
        let w = 2.0 * core::f64::consts::PI * 73.0;
        let mut tr = ExtremaTracker::new(0.01, dt);
        feed(&mut tr, |t| (w * t).sin(), 200, dt);
        let first = tr.first();
        assert!(first.len() >= 20, "{}", first.len());
        for (k, x) in first.iter().enumerate() {
            let t_true = (k as f64 + 0.5) * core::f64::consts::PI / w;
            assert!(
                (x.t - t_true).abs() < 0.05 * dt,
                "k={k} t={} true={t_true}",
                x.t
            );
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            assert!((x.e - sign).abs() < 5e-3, "k={k} e={}", x.e);
        }
    }

    #[test]
    fn start_point_and_wiggles_below_hysteresis_are_not_extrema() {
        let dt = 1e-3;
        let mut tr = ExtremaTracker::new(0.1, dt);
        // Monotone fall from the first sample, with small ripples: no turning point.
        feed(&mut tr, |t| -t * 10.0 + 0.02 * (t * 2000.0).sin(), 500, dt);
        assert_eq!(tr.count(), 0);
    }

    #[test]
    fn oscillation_recovers_frequency_and_damping() {
        let dt = 1e-3;
        let (fr, zeta) = (20.0, 0.05);
        let wn = 2.0 * core::f64::consts::PI * fr;
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let mut tr = ExtremaTracker::new(0.005, dt);
        feed(
            &mut tr,
            |t| (-zeta * wn * t).exp() * (wd * t).sin(),
            1000,
            dt,
        );
        let (f, z) = oscillation(tr.first(), 0.02);
        let (f, z) = (f.unwrap(), z.unwrap());
        assert!(
            (f / (wd / (2.0 * core::f64::consts::PI)) - 1.0).abs() < 2e-3,
            "f={f}"
        );
        assert!((z / zeta - 1.0).abs() < 0.02, "zeta={z}");
        // Growing oscillation: negative damping ratio.
        let mut tr = ExtremaTracker::new(0.005, dt);
        feed(
            &mut tr,
            |t| 0.1 * (zeta * wn * t).exp() * (wd * t).sin(),
            400,
            dt,
        );
        let (_, z) = oscillation(tr.first(), 0.02);
        assert!((z.unwrap() / -zeta - 1.0).abs() < 0.05, "zeta={z:?}");
    }

    #[test]
    fn latest_ring_returns_newest_first() {
        let dt = 1e-3;
        let mut tr = ExtremaTracker::new(0.01, dt);
        let w = 2.0 * core::f64::consts::PI * 50.0;
        feed(&mut tr, |t| (w * t).sin(), 1000, dt);
        let n = tr.count() as usize;
        assert!(n > LATE_EXTREMA);
        let newest = tr.latest(0).unwrap();
        let expect_t = (n as f64 - 0.5) * core::f64::consts::PI / w;
        assert!(
            (newest.t - expect_t).abs() < 1e-4,
            "{} vs {expect_t}",
            newest.t
        );
        assert!(tr.latest(LATE_EXTREMA).is_none());
        assert!(tr.latest(LATE_EXTREMA - 1).unwrap().t < newest.t);
    }
}
