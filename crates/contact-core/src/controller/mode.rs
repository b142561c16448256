//! The mode machine of the unified scheme: Free -> Transition (on `f_f >= epsilon`) ->
//! Post-contact (once tracking has settled), with contact-loss detection (hysteresis + dwell)
//! back to Free, and a latched Fault.
//!
//! The transition opens with an optional impact phase: its first `impact_duration` of ticks,
//! from the first sample in contact, in which the controller holds a push against the impact
//! (see [`Controller`](super::Controller)) that it then releases to the force law of eq. (15). The
//! machine counts the ticks since contact for it, and for the least time from contact before
//! the switch to post-contact (`settle_min_time`): an impact whose force passes through the
//! settle band on its way up or down cannot then be taken for settled tracking.

use crate::error::{check, Error};
use num_traits::Float;

/// The phase of the task, which sets the switches K1-K3 of Fig. 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Mode {
    /// Free motion: K1 off, K2 and K3 on; the link approaches the surface at a set speed.
    Free = 0,
    /// Contact transition: K1 on, K2 off; K3 per the feedback configuration.
    Transition = 1,
    /// Post-contact force tracking: same switches as the transition, entered once settled.
    PostContact = 2,
    /// A sensor reading was NaN, infinite or outside its configured range, or the command (or
    /// one of its terms) overflowed: zero command, latched until reset. The [`Cause`] of the
    /// switch says which.
    Fault = 3,
}

impl Mode {
    /// The numeric code used in traces and recordings.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// The mode of a code, if valid.
    pub fn from_code(code: u8) -> Option<Self> {
        match code {
            0 => Some(Mode::Free),
            1 => Some(Mode::Transition),
            2 => Some(Mode::PostContact),
            3 => Some(Mode::Fault),
            _ => None,
        }
    }

    /// A stable lower-case name ("free", "transition", "post_contact", "fault").
    pub fn name(self) -> &'static str {
        match self {
            Mode::Free => "free",
            Mode::Transition => "transition",
            Mode::PostContact => "post_contact",
            Mode::Fault => "fault",
        }
    }

    /// True in the two contact modes (K1 on).
    pub fn in_contact(self) -> bool {
        matches!(self, Mode::Transition | Mode::PostContact)
    }
}

/// Why the mode changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cause {
    /// The sensed force reached `epsilon`.
    Contact,
    /// The force error stayed inside the settle band for the settle dwell.
    Settled,
    /// The sensed force stayed below the loss threshold for the loss dwell.
    ContactLost,
    /// A sensor reading (or the desired force) was NaN or infinite.
    NonFiniteSensor,
    /// A sensor reading (or the desired force) was finite but outside its configured valid range
    /// ([`SensorRange`](super::SensorRange)): a failed or disconnected sensor, a bad frame.
    SensorOutOfRange,
    /// The sensors were good but the command, a term of it or the position reference was not
    /// finite: the loop diverged until it overflowed.
    NonFiniteCommand,
}

impl Cause {
    /// Every cause, in declaration order.
    pub const ALL: [Cause; 6] = [
        Cause::Contact,
        Cause::Settled,
        Cause::ContactLost,
        Cause::NonFiniteSensor,
        Cause::SensorOutOfRange,
        Cause::NonFiniteCommand,
    ];

    /// A stable lower-case name ("contact", "settled", "contact_lost", "non_finite_sensor",
    /// "sensor_out_of_range", "non_finite_command"), as recordings and the Python API spell it.
    pub fn name(self) -> &'static str {
        match self {
            Cause::Contact => "contact",
            Cause::Settled => "settled",
            Cause::ContactLost => "contact_lost",
            Cause::NonFiniteSensor => "non_finite_sensor",
            Cause::SensorOutOfRange => "sensor_out_of_range",
            Cause::NonFiniteCommand => "non_finite_command",
        }
    }

    /// The cause of a name given by [`Cause::name`], if known.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// True for the causes that latch [`Mode::Fault`].
    pub fn is_fault(self) -> bool {
        matches!(
            self,
            Cause::NonFiniteSensor | Cause::SensorOutOfRange | Cause::NonFiniteCommand
        )
    }
}

/// A mode switch, reported on the tick it happened.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ModeEvent {
    /// Controller tick of the switch.
    pub tick: u64,
    /// Mode before.
    pub from: Mode,
    /// Mode after.
    pub to: Mode,
    /// Why.
    pub cause: Cause,
}

/// Thresholds of the mode machine, in sensed-force units and seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModeConfig {
    /// Contact threshold epsilon: contact when `f_f >= epsilon` (paper: 10 % of f_d).
    pub epsilon: f64,
    /// Contact is lost when `f_f < loss_threshold` (hysteresis: `0 < loss_threshold <= epsilon`).
    pub loss_threshold: f64,
    /// ... for at least this long, s.
    pub loss_dwell: f64,
    /// Settled when `|f_d - f_f| <= settle_band * f_d` ...
    pub settle_band: f64,
    /// ... for at least this long, s.
    pub settle_dwell: f64,
    /// ... and no earlier than this long after contact, s (0: the paper's machine, no least
    /// time). The impact spike of a stiff surface passes through the settle band within a few
    /// of its contact half periods; a settled force is one seen after them.
    pub settle_min_time: f64,
    /// Length of the impact phase that opens the transition, s from the first sample in
    /// contact (0: none, the paper's machine). Rounded to ticks as the dwells are.
    pub impact_duration: f64,
}

impl ModeConfig {
    /// The defaults for a desired force `f_d`: epsilon = 10 % of f_d, loss below half of that for
    /// 5 ms, settled within +-5 % for 20 ms.
    pub fn for_force(f_d: f64) -> Self {
        let epsilon = 0.1 * f_d;
        Self {
            epsilon,
            loss_threshold: 0.5 * epsilon,
            loss_dwell: 5e-3,
            settle_band: 0.05,
            settle_dwell: 20e-3,
            settle_min_time: 0.0,
            impact_duration: 0.0,
        }
    }

    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<(), Error> {
        check::positive("epsilon", self.epsilon)?;
        check::positive("loss_threshold", self.loss_threshold)?;
        if self.loss_threshold > self.epsilon {
            return Err(Error::Unordered {
                param: "loss_threshold",
            });
        }
        check::non_negative("loss_dwell", self.loss_dwell)?;
        check::positive("settle_band", self.settle_band)?;
        if self.settle_band >= 1.0 {
            return Err(Error::OutOfRange {
                param: "settle_band",
            });
        }
        check::non_negative("settle_dwell", self.settle_dwell)?;
        check::non_negative("settle_min_time", self.settle_min_time)?;
        check::non_negative("impact_duration", self.impact_duration)?;
        Ok(())
    }
}

/// The mode machine, with dwell counters in ticks (converted once at construction).
#[derive(Clone, Copy, Debug)]
pub struct ModeMachine<T> {
    mode: Mode,
    epsilon: T,
    loss_threshold: T,
    settle_band: T,
    loss_ticks: u32,
    settle_ticks: u32,
    settle_min_ticks: u32,
    impact_ticks: u32,
    below: u32,
    inside: u32,
    /// Ticks in contact since the switch to Transition (0 on the first sample in contact).
    contact: u32,
}

fn ticks(seconds: f64, dt: f64) -> u32 {
    // Round to the nearest tick; a zero dwell switches on the first qualifying tick.
    let n = libm::round(seconds / dt);
    if n >= u32::MAX as f64 {
        u32::MAX
    } else {
        n as u32
    }
}

impl<T: Float> ModeMachine<T> {
    /// A machine in `Mode::Free`.
    pub fn new(config: &ModeConfig, dt: f64) -> Result<Self, Error> {
        config.validate()?;
        check::positive("dt", dt)?;
        let cast = |x: f64| T::from(x).unwrap_or_else(T::zero);
        Ok(Self {
            mode: Mode::Free,
            epsilon: cast(config.epsilon),
            loss_threshold: cast(config.loss_threshold),
            settle_band: cast(config.settle_band),
            loss_ticks: ticks(config.loss_dwell, dt),
            settle_ticks: ticks(config.settle_dwell, dt),
            settle_min_ticks: ticks(config.settle_min_time, dt),
            impact_ticks: ticks(config.impact_duration, dt),
            below: 0,
            inside: 0,
            contact: 0,
        })
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The dwell counters: ticks below the loss threshold, ticks inside the settle band, ticks
    /// since contact.
    pub(crate) fn counters(&self) -> (u32, u32, u32) {
        (self.below, self.inside, self.contact)
    }

    /// Sets the mode and the counters (a saved machine restored).
    pub(crate) fn restore(&mut self, mode: Mode, below: u32, inside: u32, contact: u32) {
        self.mode = mode;
        self.below = below;
        self.inside = inside;
        self.contact = contact;
    }

    /// Back to Free, counters cleared (also clears a latched fault).
    pub fn reset(&mut self) {
        self.mode = Mode::Free;
        self.below = 0;
        self.inside = 0;
        self.contact = 0;
    }

    /// Ticks in contact since the switch to Transition (0 on the first sample in contact; it
    /// keeps counting in post-contact, saturating).
    pub fn ticks_in_contact(&self) -> u32 {
        self.contact
    }

    /// True in the impact phase (after [`update`](Self::update)): the first `impact_duration`
    /// of ticks in Transition, from the first sample in contact.
    #[inline(always)]
    pub fn in_impact(&self) -> bool {
        self.mode == Mode::Transition && self.contact < self.impact_ticks
    }

    /// Latch the fault mode; returns the previous mode if it changed.
    pub fn fault(&mut self) -> Option<Mode> {
        let from = self.mode;
        self.mode = Mode::Fault;
        (from != Mode::Fault).then_some(from)
    }

    /// Advance one tick with the sensed force `f_f` and the desired force `f_d` (both finite);
    /// returns `(from, cause)` when the mode changed.
    #[inline]
    pub fn update(&mut self, f_f: T, f_d: T) -> Option<(Mode, Cause)> {
        let from = self.mode;
        let (to, cause) = match self.mode {
            Mode::Fault => return None,
            Mode::Free => {
                if f_f >= self.epsilon {
                    (Mode::Transition, Cause::Contact)
                } else {
                    return None;
                }
            }
            Mode::Transition | Mode::PostContact => {
                self.contact = self.contact.saturating_add(1);
                self.below = if f_f < self.loss_threshold {
                    self.below.saturating_add(1)
                } else {
                    0
                };
                if self.below > self.loss_ticks {
                    (Mode::Free, Cause::ContactLost)
                } else if self.mode == Mode::Transition {
                    let inside = (f_d - f_f).abs() <= self.settle_band * f_d.abs();
                    self.inside = if inside {
                        self.inside.saturating_add(1)
                    } else {
                        0
                    };
                    if self.inside > self.settle_ticks && self.contact >= self.settle_min_ticks {
                        (Mode::PostContact, Cause::Settled)
                    } else {
                        return None;
                    }
                } else {
                    return None;
                }
            }
        };
        self.mode = to;
        self.below = 0;
        self.inside = 0;
        if to != Mode::PostContact {
            // Contact starts the count (the first sample in contact is tick 0); contact loss
            // clears it. Post-contact keeps it.
            self.contact = 0;
        }
        Some((from, cause))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn machine() -> ModeMachine<f64> {
        ModeMachine::new(&ModeConfig::for_force(2.9), 1e-3).unwrap()
    }

    #[test]
    fn contact_at_epsilon() {
        let mut m = machine();
        assert_eq!(m.update(0.28, 2.9), None);
        assert_eq!(m.update(0.30, 2.9), Some((Mode::Free, Cause::Contact)));
        assert_eq!(m.mode(), Mode::Transition);
    }

    #[test]
    fn settles_after_dwell_only() {
        let mut m = machine();
        m.update(1.0, 2.9);
        for _ in 0..20 {
            assert_eq!(m.update(2.9, 2.9), None);
        }
        // One tick outside the band restarts the dwell.
        assert_eq!(m.update(2.0, 2.9), None);
        for _ in 0..20 {
            assert_eq!(m.update(2.95, 2.9), None);
        }
        assert_eq!(m.update(2.9, 2.9), Some((Mode::Transition, Cause::Settled)));
        assert_eq!(m.mode(), Mode::PostContact);
    }

    #[test]
    fn no_switch_to_post_contact_before_the_least_time_from_contact() {
        let mut c = ModeConfig::for_force(2.9);
        c.settle_dwell = 2e-3;
        c.settle_min_time = 10e-3;
        let mut m = ModeMachine::<f64>::new(&c, 1e-3).unwrap();
        // An impact spike rises through the band in three samples, the force then settles.
        assert_eq!(m.update(1.0, 2.9), Some((Mode::Free, Cause::Contact)));
        assert_eq!(m.ticks_in_contact(), 0);
        for (k, f) in [2.85, 2.9, 2.95, 2.9, 2.9].into_iter().enumerate() {
            assert_eq!(m.update(f, 2.9), None, "tick {}", k + 1);
        }
        // In the band ever since the spike, but only from tick 10 may it switch.
        for k in 6..10 {
            assert_eq!(m.update(2.9, 2.9), None, "tick {k}");
        }
        assert_eq!(m.update(2.9, 2.9), Some((Mode::Transition, Cause::Settled)));
        assert_eq!(m.ticks_in_contact(), 10);
        // Without the least time the same samples switch on the third tick in the band.
        let mut p = ModeMachine::<f64>::new(
            &ModeConfig {
                settle_min_time: 0.0,
                ..c
            },
            1e-3,
        )
        .unwrap();
        p.update(1.0, 2.9);
        assert_eq!(p.update(2.85, 2.9), None);
        assert_eq!(p.update(2.9, 2.9), None);
        assert_eq!(
            p.update(2.95, 2.9),
            Some((Mode::Transition, Cause::Settled))
        );
    }

    #[test]
    fn the_least_time_does_not_restart_the_dwell() {
        // A force settled long before the least time switches on the least time itself.
        let mut c = ModeConfig::for_force(2.9);
        c.settle_dwell = 2e-3;
        c.settle_min_time = 5e-3;
        let mut m = ModeMachine::<f64>::new(&c, 1e-3).unwrap();
        m.update(2.9, 2.9);
        for _ in 1..5 {
            assert_eq!(m.update(2.9, 2.9), None);
        }
        assert_eq!(m.update(2.9, 2.9), Some((Mode::Transition, Cause::Settled)));
        // A force that leaves the band after the least time still needs the whole dwell.
        let mut m = ModeMachine::<f64>::new(&c, 1e-3).unwrap();
        m.update(2.9, 2.9);
        for _ in 1..7 {
            assert_eq!(m.update(2.0, 2.9), None);
        }
        for _ in 0..2 {
            assert_eq!(m.update(2.9, 2.9), None);
        }
        assert_eq!(m.update(2.9, 2.9), Some((Mode::Transition, Cause::Settled)));
    }

    #[test]
    fn impact_phase_from_the_first_sample_in_contact() {
        let mut c = ModeConfig::for_force(2.9);
        c.impact_duration = 3e-3;
        let mut m = ModeMachine::<f64>::new(&c, 1e-3).unwrap();
        assert!(!m.in_impact());
        m.update(0.1, 2.9);
        assert!(!m.in_impact(), "free motion");
        m.update(5.0, 2.9);
        let mut phases = [false; 6];
        phases[0] = m.in_impact();
        for p in phases.iter_mut().skip(1) {
            m.update(2.9, 2.9);
            *p = m.in_impact();
        }
        assert_eq!(phases, [true, true, true, false, false, false]);
        // Contact lost and found again: a new impact phase.
        let mut lost = ModeConfig::for_force(2.9);
        lost.impact_duration = 3e-3;
        lost.loss_dwell = 0.0;
        let mut m = ModeMachine::<f64>::new(&lost, 1e-3).unwrap();
        m.update(5.0, 2.9);
        m.update(5.0, 2.9);
        assert_eq!(
            m.update(0.0, 2.9),
            Some((Mode::Transition, Cause::ContactLost))
        );
        assert!(!m.in_impact());
        m.update(5.0, 2.9);
        assert_eq!((m.in_impact(), m.ticks_in_contact()), (true, 0));
        // None configured: never an impact phase.
        let mut m = machine();
        m.update(5.0, 2.9);
        assert!(!m.in_impact());
    }

    #[test]
    fn loss_needs_hysteresis_and_dwell() {
        let mut m = machine();
        m.update(1.0, 2.9);
        // Below epsilon but above the loss threshold: still in contact, however long.
        for _ in 0..100 {
            assert_eq!(m.update(0.2, 2.9), None);
        }
        for _ in 0..5 {
            assert_eq!(m.update(0.1, 2.9), None);
        }
        assert_eq!(
            m.update(0.1, 2.9),
            Some((Mode::Transition, Cause::ContactLost))
        );
        assert_eq!(m.mode(), Mode::Free);
    }

    #[test]
    fn fault_latches() {
        let mut m = machine();
        assert_eq!(m.fault(), Some(Mode::Free));
        assert_eq!(m.fault(), None);
        assert_eq!(m.update(5.0, 2.9), None);
        assert_eq!(m.mode(), Mode::Fault);
        m.reset();
        assert_eq!(m.mode(), Mode::Free);
    }

    #[test]
    fn validation_names_fields() {
        let mut c = ModeConfig::for_force(2.9);
        c.epsilon = 0.0;
        assert_eq!(c.validate(), Err(Error::NotPositive { param: "epsilon" }));
        let mut c = ModeConfig::for_force(2.9);
        c.loss_threshold = 0.5;
        assert_eq!(
            c.validate(),
            Err(Error::Unordered {
                param: "loss_threshold"
            })
        );
        let mut c = ModeConfig::for_force(2.9);
        c.settle_band = 1.5;
        assert_eq!(
            c.validate(),
            Err(Error::OutOfRange {
                param: "settle_band"
            })
        );
        for (name, set) in [
            (
                "settle_min_time",
                (|c: &mut ModeConfig| c.settle_min_time = -1.0) as fn(&mut ModeConfig),
            ),
            ("impact_duration", |c: &mut ModeConfig| {
                c.impact_duration = f64::INFINITY
            }),
        ] {
            let mut c = ModeConfig::for_force(2.9);
            set(&mut c);
            assert_eq!(c.validate().unwrap_err().param(), name);
        }
        let mut c = ModeConfig::for_force(2.9);
        c.loss_dwell = f64::NAN;
        assert_eq!(
            c.validate(),
            Err(Error::NonFinite {
                param: "loss_dwell"
            })
        );
        for code in 0..4 {
            assert_eq!(Mode::from_code(code).unwrap().code(), code);
        }
        assert_eq!(Mode::from_code(4), None);
        for cause in Cause::ALL {
            assert_eq!(Cause::from_name(cause.name()), Some(cause));
        }
        assert_eq!(Cause::from_name("sensor"), None);
    }
}
