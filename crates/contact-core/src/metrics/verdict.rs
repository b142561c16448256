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
    /// The controller latched a fault (a sensor reading that was not finite or out of range, or
    /// a command that overflowed) and commanded zero from then on: the record says nothing
    /// about the transition after it.
    Fault,
}

impl Verdict {
    /// Every verdict, in declaration order.
    pub const ALL: [Verdict; 5] = [
        Verdict::NoContact,
        Verdict::Settled,
        Verdict::SustainedOscillation,
        Verdict::Diverging,
        Verdict::Fault,
    ];

    /// A stable lower-case name ("no_contact", "settled", "sustained_oscillation", "diverging",
    /// "fault").
    pub fn name(self) -> &'static str {
        match self {
            Verdict::NoContact => "no_contact",
            Verdict::Settled => "settled",
            Verdict::SustainedOscillation => "sustained_oscillation",
            Verdict::Diverging => "diverging",
            Verdict::Fault => "fault",
        }
    }

    /// The verdict of a name given by [`Verdict::name`], if known.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// Growth factor between the newer and the older half of the evidence that counts as diverging.
pub const GROWTH: f64 = 1.25;

/// Extrema needed (at least 4 swings) before the extrema growth test is used.
const MIN_EXTREMA: usize = 5;

/// Judges the tail.
///
/// - [`Verdict::Settled`] when every tail sample is in contact and within `band` (N).
/// - [`Verdict::Diverging`] when the oscillation or the error grows, by either of two tests:
///   - extrema: the latest extremum lies within the tail window and the latest peak-to-peak
///     swings (up to 15, from the ring of the last 16 extrema) grow: the mean of the newer half
///     exceeds [`GROWTH`] times the mean of the older half, i.e. over four periods. A swing is
///     offset-free and still grows when a bouncing contact clips the force at zero. This catches
///     a growth faster than about 5.7 % per period (damping ratio below about -0.009).
///   - tail: the peak `|e|` of the newer half of the tail window exceeds [`GROWTH`] times that
///     of the older half. Used when each half spans at least one period of the latest
///     oscillation (or there is no recent turning point at all: a drift), so that each half
///     holds a peak; it catches a growth faster than `ln(1.25) / (tail / 2)` per second.
/// - [`Verdict::SustainedOscillation`] otherwise.
pub fn classify<T: Float>(
    contact: bool,
    tail: Option<TailStats<T>>,
    extrema: &ExtremaTracker<T>,
    band: T,
    now: T,
    config: (T, T),
) -> Verdict {
    let (tail_span, dt) = config;
    let Some(tail) = tail.filter(|_| contact) else {
        return Verdict::NoContact;
    };
    if !tail.all.lost_contact && tail.all.max_abs_err <= band {
        return Verdict::Settled;
    }
    let growth = T::from(GROWTH).unwrap_or_else(T::one);
    let n = extrema.latest_len();
    let newest = extrema.latest(0).filter(|x| now - x.t <= tail_span);
    if newest.is_some() && n >= MIN_EXTREMA {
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
    }
    // A period of the latest oscillation: two spacings of the newest extrema.
    let period = match (newest, extrema.latest(2)) {
        (Some(a), Some(c)) => Some(a.t - c.t),
        (Some(_), None) => None,
        (None, _) => Some(T::zero()),
    };
    let half_span = T::from(tail.early.samples.min(tail.late.samples)).unwrap_or_else(T::zero) * dt;
    let tail_test_valid = period.is_some_and(|p| p <= half_span);
    if tail_test_valid
        && tail.late.samples > 0
        && tail.early.samples > 0
        && tail.late.max_abs_err > growth * tail.early.max_abs_err
    {
        return Verdict::Diverging;
    }
    Verdict::SustainedOscillation
}
