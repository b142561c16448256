//! Streaming figures of merit of a contact transition: peak impact force, bounces and time out
//! of contact, the oscillation frequency and damping of the transition, settling time,
//! overshoot, steady-state and RMS error, and the energy balance of eqs. (5)-(6) of Xu, Han and
//! Tso (2000).
//!
//! [`Metrics`] takes one [`Sample`] per control period and keeps fixed-size state only: no
//! allocation, O(1) work per sample, no panic, and never a NaN or infinite figure (a figure that
//! is undefined is `None`). It suits a microcontroller as well as the simulation.
//!
//! The tail window (`tail` seconds at the end, used for the steady-state error and the verdict)
//! cannot be stored sample by sample, and the end of the record is not known in advance; it is
//! kept as a ring of [`settle::TAIL_BLOCKS`] block summaries of `tail / TAIL_BLOCKS` each, so
//! [`Metrics::report`] may be called at any time and judges the latest `tail` seconds (to a
//! resolution of one block). Only samples after first contact enter it.
//!
//! Forces, desired forces and times are saturated at `±sqrt(T::MAX) / 4` on entry (far beyond
//! any physical force, even in `f32`), so squares and sums stay finite; a sample with a
//! non-finite field is ignored and not counted.
//!
//! ```
//! use contact_core::metrics::{Metrics, MetricsConfig, Sample, Verdict};
//! let f_d = 2.9_f64;
//! let mut m = Metrics::new(MetricsConfig::new(f_d, 1e-3)).unwrap();
//! for i in 0..1000 {
//!     let t = i as f64 * 1e-3;
//!     let force = if t < 0.1 { 0.0 } else { f_d };
//!     m.update(&Sample { t, force, force_desired: f_d, in_contact: t >= 0.1, energy: None });
//! }
//! let r = m.report();
//! assert_eq!(r.first_contact, Some(0.1));
//! assert_eq!(r.verdict, Verdict::Settled);
//! assert_eq!(r.steady_state_error, Some(0.0));
//! ```

pub mod energy;
pub mod extrema;
pub mod settle;
pub mod verdict;

use num_traits::Float;

use crate::error::{check, Error};
pub use energy::{EnergyBalance, EnergyTerms};
use extrema::ExtremaTracker;
use settle::{Settling, TailWindow, TAIL_BLOCKS};
pub use verdict::Verdict;

/// Largest magnitude accepted for a force or a time: `sqrt(T::MAX) / 4`, so that the square of a
/// difference of two such values is still finite.
pub(crate) fn limit<T: Float>() -> T {
    T::max_value().sqrt() / (T::one() + T::one() + T::one() + T::one())
}

/// `x` saturated to `±limit()`.
pub(crate) fn clamp<T: Float>(x: T) -> T {
    let l = limit::<T>();
    x.max(-l).min(l)
}

/// One control period's worth of measurements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T> {
    /// Time, s.
    pub t: T,
    /// Sensed contact force `f_f`, N.
    pub force: T,
    /// Desired force `f_d(t)` at this instant, N.
    pub force_desired: T,
    /// Whether the link touches the environment (the caller's contact detector or the plant).
    pub in_contact: bool,
    /// Cumulative energy terms of eq. (6), when the caller knows them (the simulation).
    pub energy: Option<EnergyTerms<T>>,
}

/// What the metrics measure against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetricsConfig<T> {
    /// Nominal desired force, N: the reference of the band and of the overshoot.
    pub f_d: T,
    /// Sample period, s.
    pub dt: T,
    /// Half-width of the settling band as a fraction of `f_d` (default 0.05).
    pub settle_band: T,
    /// Reversals of the force error smaller than this (N) are not extrema (default 1 % of
    /// `f_d`).
    pub extremum_hysteresis: T,
    /// Span at the end of the record used for the steady-state error and the verdict, s
    /// (default 0.2).
    pub tail: T,
}

impl<T: Float> MetricsConfig<T> {
    /// Defaults for a desired force `f_d` (N) sampled every `dt` (s): 5 % band, hysteresis 1 %
    /// of `f_d`, 0.2 s tail.
    pub fn new(f_d: T, dt: T) -> Self {
        let c = |x: f64| T::from(x).unwrap_or_else(T::zero);
        Self {
            f_d,
            dt,
            settle_band: c(0.05),
            extremum_hysteresis: f_d * c(0.01),
            tail: c(0.2),
        }
    }
}

/// The figures of merit of one record (or of the record so far).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report<T> {
    /// Largest sensed force, N (zero before any sample).
    pub peak_force: T,
    /// Time of the first sample in contact, s.
    pub first_contact: Option<T>,
    /// Contact losses after first contact, as the samples see them: a sample in contact
    /// followed by one out of contact. A bounce that leaves the surface and returns between
    /// two samples is not seen here; [`Report::truth_bounces`] counts it.
    pub bounces: u32,
    /// Time spent out of contact after first contact, s, as the samples see it (each interval
    /// that starts at a sample out of contact).
    pub time_out_of_contact: T,
    /// Contact losses counted on the plant's own contact state between samples (every
    /// crossing out of the surface, located inside the integrator's sub-steps), when the
    /// record comes from a simulated plant ([`Report::with_truth`]); `None` for a record of
    /// samples alone (a recording read back, a rig).
    ///
    /// It differs from [`Report::bounces`] where the samples miss what happens between
    /// them: a contact half period of 0.14-0.26 ms (1.8e6-1e7 N/m with the paper's tip) lets
    /// the tip leave and return between two 1 kHz samples, which only the truth counts. Each
    /// sampled bounce is a crossing out of the surface, so a record the samples see bounce
    /// has a truth count of at least one, and a record that never leaves the surface has
    /// zero of both. The truth also covers the last period, after the last sample.
    pub truth_bounces: Option<u32>,
    /// Time off the surface after the plant's first contact, s, summed between the located
    /// crossings (see [`Report::truth_bounces`]); `None` for a record of samples alone.
    pub truth_time_out_of_contact: Option<T>,
    /// Dominant (damped) frequency of the transition oscillation, Hz, from the spacing of the
    /// force-error extrema after first contact ([`extrema::oscillation`]).
    pub oscillation_hz: Option<T>,
    /// Damping ratio from the logarithmic decrement of successive same-sign peaks; negative for
    /// a growing oscillation. `None` when contact was lost during the oscillation it is
    /// estimated on: a bounce clips the force at zero, so the peaks no longer decay as the
    /// oscillation does.
    pub damping_ratio: Option<T>,
    /// Time from first contact until the force enters, and stays within, `±settle_band * f_d`
    /// of `f_d(t)` while in contact. Reported only for a [`Verdict::Settled`] record, so a
    /// figure and the verdict never disagree.
    pub settling_time: Option<T>,
    /// `(max force after first contact - f_d) / f_d`, at least 0.
    pub overshoot: T,
    /// Mean of `f_d(t) - f` over the tail window; `None` until the record after first contact
    /// covers the whole tail.
    pub steady_state_error: Option<T>,
    /// RMS of `f - f_d(t)` since the force settled (see `settling_time`; `None` when it is).
    pub rms_error: Option<T>,
    /// The outcome, judged on the tail window ([`Verdict::Fault`] after a controller fault,
    /// see [`Report::with_fault`]).
    pub verdict: Verdict,
    /// Time of the controller fault, s, if one was latched.
    pub fault_time: Option<T>,
    /// Energy balance of eq. (5) from the latest sample that carried energy terms.
    pub energy: Option<EnergyBalance<T>>,
    /// Samples accepted (non-finite samples are ignored).
    pub samples: u64,
}

/// What the plant's own contact state says of a run, between the samples as well as at them:
/// the crossings out of the surface and the time off it after the first contact (the
/// plant's `PlantState::contact_exits` and `PlantState::time_off_surface`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactTruth<T> {
    /// Crossings out of the surface, located inside the integrator's sub-steps.
    pub bounces: u32,
    /// Time off the surface after the first contact, s.
    pub time_out_of_contact: T,
}

impl<T: Copy> Report<T> {
    /// The report with the plant's own contact counts ([`Report::truth_bounces`],
    /// [`Report::truth_time_out_of_contact`]) beside the sampled ones.
    pub fn with_truth(self, truth: ContactTruth<T>) -> Self {
        Self {
            truth_bounces: Some(truth.bounces),
            truth_time_out_of_contact: Some(truth.time_out_of_contact),
            ..self
        }
    }

    /// The report of a record whose controller latched a fault at time `at` (s): the verdict is
    /// [`Verdict::Fault`], and the figures judged on the settled tail (settling time,
    /// steady-state and RMS error) are `None`, since after the fault the controller commanded
    /// zero. The figures of what did happen (peak force, contact, bounces, the transition's
    /// oscillation) are kept.
    pub fn with_fault(self, at: T) -> Self {
        Self {
            verdict: Verdict::Fault,
            fault_time: Some(at),
            settling_time: None,
            steady_state_error: None,
            rms_error: None,
            ..self
        }
    }
}

/// Streaming metrics of a contact transition. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct Metrics<T> {
    config: MetricsConfig<T>,
    band: T,
    threshold: T,
    samples: u64,
    peak_force: Option<T>,
    first_contact: Option<T>,
    max_after_contact: T,
    prev_t: T,
    prev_in_contact: bool,
    bounces: u32,
    first_loss: Option<T>,
    last_loss: Option<T>,
    time_out: T,
    extrema: ExtremaTracker<T>,
    settling: Settling<T>,
    tail: TailWindow<T>,
    energy: Option<EnergyTerms<T>>,
}

impl<T: Float> Metrics<T> {
    /// Validates `config`: `f_d`, `dt`, `settle_band` and `tail` positive, `extremum_hysteresis`
    /// not negative, all finite, and `tail / (16 dt)` representable as a block length.
    pub fn new(config: MetricsConfig<T>) -> Result<Self, Error> {
        check::positive("f_d", config.f_d)?;
        check::positive("dt", config.dt)?;
        check::positive("settle_band", config.settle_band)?;
        check::non_negative("extremum_hysteresis", config.extremum_hysteresis)?;
        check::positive("tail", config.tail)?;
        let blocks = T::from(TAIL_BLOCKS).unwrap_or_else(T::one);
        let block_len = (config.tail / (blocks * config.dt))
            .round()
            .to_u64()
            .filter(|&n| n < (1 << 40))
            .ok_or(Error::OutOfRange { param: "tail" })?;
        let band = check::finite("settle_band", config.settle_band * config.f_d)?;
        let two = T::one() + T::one();
        // Extrema smaller than half the band (or twice the hysteresis) are the settled tail or
        // noise, not the transition oscillation.
        let threshold = (band / two).max(config.extremum_hysteresis * two);
        check::finite("extremum_hysteresis", threshold)?;
        Ok(Self {
            config,
            band,
            threshold,
            samples: 0,
            peak_force: None,
            first_contact: None,
            max_after_contact: T::zero(),
            prev_t: T::zero(),
            prev_in_contact: false,
            bounces: 0,
            first_loss: None,
            last_loss: None,
            time_out: T::zero(),
            extrema: ExtremaTracker::new(config.extremum_hysteresis, config.dt),
            settling: Settling::default(),
            tail: TailWindow::new(block_len),
            energy: None,
        })
    }

    /// The configuration these metrics were built with.
    pub fn config(&self) -> &MetricsConfig<T> {
        &self.config
    }

    /// Back to the state after [`Metrics::new`], keeping the configuration.
    pub fn reset(&mut self) {
        self.samples = 0;
        self.peak_force = None;
        self.first_contact = None;
        self.max_after_contact = T::zero();
        self.prev_t = T::zero();
        self.prev_in_contact = false;
        self.bounces = 0;
        self.first_loss = None;
        self.last_loss = None;
        self.time_out = T::zero();
        self.extrema.reset();
        self.settling = Settling::default();
        self.tail.reset();
        self.energy = None;
    }

    /// Takes one sample. O(1), no allocation, no panic; a sample with a non-finite time or force
    /// is ignored.
    pub fn update(&mut self, sample: &Sample<T>) {
        if !(sample.t.is_finite() && sample.force.is_finite() && sample.force_desired.is_finite()) {
            return;
        }
        let (t, f, fd) = (
            clamp(sample.t),
            clamp(sample.force),
            clamp(sample.force_desired),
        );
        self.samples = self.samples.saturating_add(1);
        self.peak_force = Some(self.peak_force.map_or(f, |p| p.max(f)));
        if let Some(e) = sample.energy {
            self.energy = Some(e);
        }
        if self.first_contact.is_none() {
            if !sample.in_contact {
                self.prev_t = t;
                return;
            }
            self.first_contact = Some(t);
            self.max_after_contact = f;
            self.prev_in_contact = true;
        }
        // After first contact.
        if self.prev_in_contact && !sample.in_contact {
            self.bounces = self.bounces.saturating_add(1);
        }
        if !sample.in_contact {
            self.first_loss = self.first_loss.or(Some(t));
            self.last_loss = Some(t);
        }
        if !self.prev_in_contact {
            // The interval since the previous sample was spent out of contact.
            let gap = (t - self.prev_t).max(T::zero());
            self.time_out = clamp(self.time_out + gap);
        }
        self.prev_in_contact = sample.in_contact;
        self.prev_t = t;
        self.max_after_contact = self.max_after_contact.max(f);
        let e = f - fd;
        let in_band = sample.in_contact && e.abs() <= self.band;
        self.extrema.update(t, e);
        self.settling.push(t, e, in_band);
        self.tail.push(-e, sample.in_contact);
    }

    /// The figures so far. Cheap (a walk over the 16 tail blocks), so it may be called at any
    /// time, not only at the end of the record.
    pub fn report(&self) -> Report<T> {
        let contact = self.first_contact.is_some();
        let tail = self.tail.stats();
        let (oscillation_hz, damping_ratio) =
            extrema::oscillation(self.extrema.first(), self.threshold);
        // Out of contact during the run of extrema the decrement is taken on (judged from the
        // first and the latest sample out of contact, so conservatively): the force was
        // clipped at zero there, so the decrement is not the oscillation's.
        let clipped = match (
            extrema::oscillation_span(self.extrema.first(), self.threshold),
            self.last_loss,
            self.first_loss,
        ) {
            (Some((start, end)), Some(last), Some(first)) => first <= end && last >= start,
            _ => false,
        };
        let damping_ratio = damping_ratio.filter(|_| !clipped);
        let overshoot = if contact {
            ((self.max_after_contact - self.config.f_d) / self.config.f_d).max(T::zero())
        } else {
            T::zero()
        };
        let verdict = verdict::classify(
            contact,
            tail,
            &self.extrema,
            self.band,
            self.prev_t,
            (self.config.tail, self.config.dt),
        );
        let settled = verdict == Verdict::Settled;
        let settling_time = match (self.first_contact, self.settling.entered) {
            (Some(t0), Some(t1)) if settled => Some((t1 - t0).max(T::zero())),
            _ => None,
        };
        Report {
            peak_force: self.peak_force.unwrap_or_else(T::zero),
            first_contact: self.first_contact,
            bounces: self.bounces,
            time_out_of_contact: self.time_out,
            truth_bounces: None,
            truth_time_out_of_contact: None,
            oscillation_hz: finite(oscillation_hz),
            damping_ratio: finite(damping_ratio),
            settling_time: finite(settling_time),
            overshoot: if overshoot.is_finite() {
                overshoot
            } else {
                T::zero()
            },
            steady_state_error: finite(tail.filter(|s| s.full).map(|s| s.all.mean_err)),
            rms_error: finite(self.settling.rms().filter(|_| settled)),
            verdict,
            fault_time: None,
            energy: self.energy.map(EnergyBalance::of),
            samples: self.samples,
        }
    }
}

/// Drops a non-finite value (belt and braces: the saturation on entry already prevents them).
fn finite<T: Float>(x: Option<T>) -> Option<T> {
    x.filter(|v| v.is_finite())
}
