//! The one-word outcome of a contact transition, judged on the tail of the record.

use num_traits::Float;

use super::extrema::ExtremaTracker;
use super::settle::TailStats;

/// Outcome of a contact transition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The force never made contact.
    NoContact,
    /// Over the whole tail window the link stayed in contact and the force stayed within
    /// `±settle_band * f_d` of `f_d(t)`.
    Settled,
    /// Not settled and not growing: a limit cycle (including a contact that keeps bouncing), an
    /// oscillation still decaying when the record ends, or a constant error outside the band.
    SustainedOscillation,
    /// The oscillation (or the error) grows: its late amplitude exceeds the earlier one by more
    /// than [`GROWTH`].
    Diverging,
}

/// Growth factor between the newer and the older half of the evidence that counts as diverging.
pub const GROWTH: f64 = 1.25;

/// Extrema needed (at least 4 swings) before the extrema growth test is used.
const MIN_EXTREMA: usize = 5;

/// Judges the tail.
///
/// - [`Verdict::Settled`] when every tail sample is in contact and within `band` (N).
/// - [`Verdict::Diverging`] when the oscillation grows. If the latest extremum is within the
///   tail window, the evidence is the latest peak-to-peak swings (up to 15, from the ring of the
///   last 16 extrema): the mean of the newer half exceeds `GROWTH` times the mean of the older
///   half. A swing is offset-free and still grows when a bouncing contact clips the force at
///   zero. Otherwise (no recent turning point: a drift) the peak `|e|` of the newer half of the
///   tail exceeds `GROWTH` times that of the older half.
/// - [`Verdict::SustainedOscillation`] otherwise.
pub fn classify<T: Float>(
    contact: bool,
    tail: Option<TailStats<T>>,
    extrema: &ExtremaTracker<T>,
    band: T,
    now: T,
    tail_span: T,
) -> Verdict {
    let Some(tail) = tail.filter(|_| contact) else {
        return Verdict::NoContact;
    };
    if !tail.all.lost_contact && tail.all.max_abs_err <= band {
        return Verdict::Settled;
    }
    let growth = T::from(GROWTH).unwrap_or_else(T::one);
    let n = extrema.latest_len();
    let recent = extrema.latest(0).is_some_and(|x| now - x.t <= tail_span);
    if recent && n >= MIN_EXTREMA {
        // Swings oldest to newest: swing i is between latest(n-1-i) and latest(n-2-i).
        let swings = n - 1;
        let half = swings / 2;
        let (mut early, mut late) = (T::zero(), T::zero());
        for i in 0..swings {
            let (Some(a), Some(b)) = (extrema.latest(n - 1 - i), extrema.latest(n - 2 - i)) else {
                continue;
            };
            let s = (b.e - a.e).abs();
            if i < half {
                early = early + s;
            } else if i >= swings - half {
                late = late + s;
            }
        }
        // Equal counts in both halves, so sums compare like means.
        if late > growth * early {
            return Verdict::Diverging;
        }
        return Verdict::SustainedOscillation;
    }
    if tail.late.n > 0
        && tail.early.n > 0
        && tail.late.max_abs_err > growth * tail.early.max_abs_err
    {
        return Verdict::Diverging;
    }
    Verdict::SustainedOscillation
}
