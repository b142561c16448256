//! The unified contact-transition controller of Fig. 2: force law G_f, acceleration and velocity
//! feedback G_a, G_v, free-motion position law G_p, switches K1-K3 driven by the mode machine,
//! bumpless switching, command limits with anti-windup, and a latched fault on a sensor reading
//! that is not finite or outside its [`SensorRange`], or on a command that overflowed.
//!
//! The command is, with the switches of [`Switches::for_mode`],
//! `u = K1 G_f (f_d - f_f) + K2 G_p (theta_ref - theta) + K3 feedback`, where `feedback` is
//! `G_v (omega_ref - theta')` when only velocity feedback is used and, with both, eq. (9)'s
//! `G_a (G_v (omega_ref - theta') - theta'')` (cascade) or `G_v (omega_ref - theta') - G_a theta''`
//! (parallel). `omega_ref` is the approach speed in free motion and zero in contact. With a
//! static G_f and G_v and velocity feedback alone this is the proportional law of eq. (4); with
//! eq. (15)'s laws the closed loop in contact is eq. (16) (eq. (20) with the integral law alone).
//!
//! One tick ([`Controller::update`]) runs these steps, each a small function below:
//! check the readings against their ranges, advance the mode machine, reconnect the feedback
//! chain if K3 closed, advance the free-motion reference, form the errors, run the feedback
//! chain, the force law (bumpless on a switch, anti-windup at a limit) and the position law
//! (bumpless on entering free motion), clamp to the command limits, and check the result.

mod config;
mod discrete;
mod laws;
mod measurement;
mod mode;
mod output;
mod robust;
mod state;
mod switches;

pub use config::{ControllerConfig, Feedback, Kinematics, SensorRange, Topology};
pub use discrete::{DiscreteLaw, DiscreteLaws, LawState, LawStates};
pub use laws::{ContinuousLaw, Laws, DEFAULT_K_P, LAW_LEN};
pub use measurement::Measurement;
pub use mode::{Cause, Mode, ModeConfig, ModeEvent, ModeMachine};
pub use output::{Output, Terms};
pub use state::ControllerState;
pub use switches::Switches;

use crate::error::Error;
use discrete::{feedback_terms, Inputs};
use num_traits::Float;

/// The controller: immutable designed laws plus a small mutable state.
#[derive(Clone, Debug)]
pub struct Controller<T> {
    laws: DiscreteLaws<T>,
    /// The DC gains of G_f and G_p ([`Iir::dc_gain`](crate::filter::Iir::dc_gain)), kept from
    /// construction for the bumpless switches.
    dc_f: Option<T>,
    dc_p: Option<T>,
    feedback: Feedback,
    topology: Topology,
    dt: T,
    omega_app: T,
    velocity_ref: T,
    command_min: T,
    command_max: T,
    range: Range<T>,
    post_contact_gain: T,
    /// The factor on the force error in the current mode: `post_contact_gain` in post-contact,
    /// else 1 (set on each switch, so the common tick multiplies without a test).
    force_scale: T,
    /// True when an impact phase is configured (else the tick skips it, bit for bit the same).
    impact_on: bool,
    /// Command per unit of sensed force above `impact_threshold` in the impact phase.
    impact_gain: T,
    /// Sensed force below which an impact gets no push.
    impact_threshold: T,
    /// Factor on the push per tick after the impact phase: `exp(-dt / impact_release)`.
    impact_decay: T,
    /// The largest force sensed since contact, while the impact phase lasts.
    impact_force: T,
    /// The impact push of the last tick in contact.
    push: T,
    /// Ticks of the loop-gain estimate after contact (`gain_window`; 0: none).
    gain_ticks: u32,
    /// True from the first tick in contact until the estimate's window ends (or the contact
    /// does), so that the common tick after the window tests one flag.
    estimating: bool,
    /// The nominal force-loop gain `k_s k_amp / l` (`loop_gain`).
    loop_gain: T,
    /// The tip's momentum per tachometer unit, in sensed impulse (`loop_momentum`).
    loop_momentum: T,
    /// Sums over the window: sensed force, and the command applied over each period.
    sum_f: T,
    sum_u: T,
    /// The force law's factor from the estimate: nominal over estimated loop gain (1 before
    /// an estimate).
    gain_scale: T,
    machine: ModeMachine<T>,
    states: LawStates<T>,
    theta_ref: Option<T>,
    last_command: T,
    last_u_f: T,
    tick: u64,
    fault: Option<ModeEvent>,
    // Read once per contact (the window's end, a switch): after the hot fields.
    /// Factor on G_f in the transition once the window saw the tip stop (`stopped_gain`).
    stopped_gain: T,
    /// G_f's factor in the transition: `gain_scale`, times `stopped_gain` when the window saw
    /// the tip stop.
    transition_scale: T,
}

/// [`SensorRange`] in the sample type.
#[derive(Clone, Copy, Debug)]
struct Range<T> {
    position: T,
    velocity: T,
    acceleration: T,
    force: T,
}

/// `x` in `T`, or [`Error::NonFinite`] naming `param` when it does not fit (an f64 value beyond
/// `f32`'s range), so a setting cannot turn into an infinity on the tick path.
fn to_t<T: Float>(param: &'static str, x: f64) -> Result<T, Error> {
    T::from(x)
        .filter(|v| v.is_finite())
        .ok_or(Error::NonFinite { param })
}

/// `x` in `T` where an infinity is meaningful (a command limit: none).
fn to_t_or_inf<T: Float>(x: f64) -> T {
    T::from(x).unwrap_or_else(T::nan)
}

impl<T: Float + Default> Controller<T> {
    /// Design the laws and validate everything; `dt` is the control period, s.
    ///
    /// # Errors
    /// The fields' own checks ([`ControllerConfig::validate`], [`Kinematics::validate`],
    /// [`DiscreteLaws::design`]), and [`Error::NonFinite`] naming the field when a derived
    /// quantity does not fit `T`: the approach rate `approach_speed / link_length` (named
    /// `"link_length"` when the length is below 1 m, else `"approach_speed"`), the velocity
    /// reference `tachometer_gain` times that rate, a sensor range.
    pub fn new(config: &ControllerConfig, kinematics: &Kinematics, dt: f64) -> Result<Self, Error> {
        config.validate()?;
        kinematics.validate()?;
        let laws = DiscreteLaws::design(config, dt)?;
        let omega_app = config.approach_speed / kinematics.link_length;
        let rate_param = if kinematics.link_length < 1.0 {
            "link_length"
        } else {
            "approach_speed"
        };
        let omega_app_t = to_t(rate_param, omega_app)?;
        let velocity_ref = to_t(
            if kinematics.tachometer_gain > 1.0 {
                "tachometer_gain"
            } else {
                rate_param
            },
            omega_app * kinematics.tachometer_gain,
        )?;
        let r = &config.sensor_range;
        Ok(Self {
            dc_f: laws.g_f.dc_gain(),
            dc_p: laws.g_p.dc_gain(),
            laws,
            feedback: config.feedback,
            topology: config.topology,
            dt: to_t("dt", dt)?,
            omega_app: omega_app_t,
            velocity_ref,
            command_min: to_t_or_inf(config.command_min),
            command_max: to_t_or_inf(config.command_max),
            range: Range {
                position: to_t("sensor_range.position", r.position)?,
                velocity: to_t("sensor_range.velocity", r.velocity)?,
                acceleration: to_t("sensor_range.acceleration", r.acceleration)?,
                force: to_t("sensor_range.force", r.force)?,
            },
            post_contact_gain: to_t("post_contact_gain", config.post_contact_gain)?,
            force_scale: T::one(),
            impact_on: config.mode.impact_duration > 0.0 && config.impact_gain != 0.0,
            impact_gain: to_t("impact_gain", config.impact_gain)?,
            impact_threshold: to_t("impact_threshold", config.impact_threshold)?,
            impact_decay: to_t(
                "impact_release",
                if config.impact_release > 0.0 {
                    libm::exp(-dt / config.impact_release)
                } else {
                    0.0
                },
            )?,
            impact_force: T::zero(),
            push: T::zero(),
            gain_ticks: if config.loop_gain > 0.0 {
                libm::round(config.gain_window / dt).min(u32::MAX as f64) as u32
            } else {
                0
            },
            estimating: false,
            loop_gain: to_t("loop_gain", config.loop_gain)?,
            loop_momentum: to_t("loop_momentum", config.loop_momentum)?,
            sum_f: T::zero(),
            sum_u: T::zero(),
            gain_scale: T::one(),
            machine: ModeMachine::new(&config.mode, dt)?,
            states: LawStates::default(),
            theta_ref: None,
            last_command: T::zero(),
            last_u_f: T::zero(),
            tick: 0,
            fault: None,
            stopped_gain: to_t("stopped_gain", config.stopped_gain)?,
            transition_scale: T::one(),
        })
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.machine.mode()
    }

    /// The designed discrete laws.
    pub fn laws(&self) -> &DiscreteLaws<T> {
        &self.laws
    }

    /// G_f's factor from the loop-gain estimate (nominal over estimated gain; 1 before an
    /// estimate or without one).
    pub fn loop_gain_factor(&self) -> T {
        self.gain_scale
    }

    /// G_f's factor in the transition: [`Controller::loop_gain_factor`], times `stopped_gain`
    /// once the estimate's window saw the tip stop (1 before an estimate or without one).
    pub fn transition_gain_factor(&self) -> T {
        self.transition_scale
    }

    /// Ticks run since construction or reset.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The switch into [`Mode::Fault`] (its tick, the mode before and the cause), while the
    /// fault is latched; `None` otherwise.
    pub fn fault(&self) -> Option<ModeEvent> {
        self.fault
    }

    /// Back to the initial state (Free, zero filter states), clearing a latched fault.
    pub fn reset(&mut self) {
        self.machine.reset();
        self.states = LawStates::default();
        self.theta_ref = None;
        self.last_command = T::zero();
        self.last_u_f = T::zero();
        self.tick = 0;
        self.fault = None;
        self.force_scale = T::one();
        self.impact_force = T::zero();
        self.push = T::zero();
        self.sum_f = T::zero();
        self.sum_u = T::zero();
        self.gain_scale = T::one();
        self.transition_scale = T::one();
        self.estimating = false;
    }

    /// One control period: read the state `m` and the desired force `f_d`, return the command.
    /// Never panics and never returns a non-finite command.
    #[inline]
    pub fn update(&mut self, m: &Measurement<T>, f_d: T) -> Output<T> {
        if !self.in_range(m, f_d) || self.machine.mode() == Mode::Fault {
            return self.reject(m, f_d);
        }
        match self.machine.update(m.force, f_d) {
            None => {
                let mode = self.machine.mode();
                // Free motion and contact each get their own copy of the tick, with the
                // switches K1-K3 of the mode folded in, rather than one that works them out.
                if mode == Mode::Free {
                    return self.run(m, f_d, Mode::Free, None, false);
                }
                // The loop-gain estimate's window runs on the common tick; the one tick that
                // ends it rescales G_f and goes out of line, so the common tick keeps no
                // bumpless code, and after it the tick tests one flag.
                if self.estimating && self.estimate_gain(m) {
                    return self.rescaled(m, f_d, mode);
                }
                self.run(m, f_d, mode, None, false)
            }
            Some((from, cause)) => self.switched(m, f_d, from, cause),
        }
    }

    /// The tick on which the loop-gain estimate ends: G_f takes its new factor bumplessly.
    /// Out of line: once per contact.
    #[cold]
    #[inline(never)]
    fn rescaled(&mut self, m: &Measurement<T>, f_d: T, mode: Mode) -> Output<T> {
        self.run(m, f_d, mode, None, true)
    }

    /// Every reading (and `f_d`) within its range. The ranges are finite, so NaN and infinity
    /// fail too; `&` rather than `&&` keeps it one branch.
    #[inline(always)]
    fn in_range(&self, m: &Measurement<T>, f_d: T) -> bool {
        let r = &self.range;
        (m.position.abs() <= r.position)
            & (m.velocity.abs() <= r.velocity)
            & (m.acceleration.abs() <= r.acceleration)
            & (m.force.abs() <= r.force)
            & (f_d.abs() <= r.force)
    }

    /// A tick with a bad reading, or after a fault: latch (or stay in) the fault. Out of line:
    /// a tick never gets here unless a sensor failed or the loop diverged.
    #[cold]
    #[inline(never)]
    fn reject(&mut self, m: &Measurement<T>, f_d: T) -> Output<T> {
        let finite = m.position.is_finite()
            && m.velocity.is_finite()
            && m.acceleration.is_finite()
            && m.force.is_finite()
            && f_d.is_finite();
        let cause = if finite {
            Cause::SensorOutOfRange
        } else {
            Cause::NonFiniteSensor
        };
        self.latch_fault(cause)
    }

    /// Latch the fault: zero command, empty terms; the event on the tick it latches.
    #[cold]
    #[inline(never)]
    fn latch_fault(&mut self, cause: Cause) -> Output<T> {
        let event = self.machine.fault().map(|from| ModeEvent {
            tick: self.tick,
            from,
            to: Mode::Fault,
            cause,
        });
        if event.is_some() {
            self.fault = event;
        }
        self.last_command = T::zero();
        self.tick += 1;
        Output {
            command: T::zero(),
            mode: Mode::Fault,
            event,
            terms: Terms::default(),
        }
    }

    /// The tick of a mode switch, kept out of line: it happens a few times per task.
    #[cold]
    #[inline(never)]
    fn switched(&mut self, m: &Measurement<T>, f_d: T, from: Mode, cause: Cause) -> Output<T> {
        let mode = self.machine.mode();
        self.force_scale = if mode == Mode::PostContact {
            self.post_contact_gain * self.gain_scale
        } else {
            self.transition_scale
        };
        let event = ModeEvent {
            tick: self.tick,
            from,
            to: mode,
            cause,
        };
        // The estimate's window counts this tick too (the first in contact starts it); G_f is
        // re-initialised on a switch anyway. Free motion ends it.
        if mode == Mode::Free {
            self.estimating = false;
        } else if from == Mode::Free {
            self.estimating = self.gain_ticks > 0;
        }
        if self.estimating {
            self.estimate_gain(m);
        }
        self.run(m, f_d, mode, Some(event), true)
    }

    /// The laws, switches and limits of one tick in `mode` (after the mode machine). Inlined
    /// into every caller, so the common tick (`switched` false) compiles without the bumpless
    /// code.
    #[inline(always)]
    fn run(
        &mut self,
        m: &Measurement<T>,
        f_d: T,
        mode: Mode,
        event: Option<ModeEvent>,
        switched: bool,
    ) -> Output<T> {
        let sw = Switches::for_mode(mode == Mode::Free, self.feedback);
        let entered_free = event.is_some() && mode == Mode::Free;
        if entered_free {
            self.reconnect_feedback();
        }
        let theta_ref = self.advance_reference(sw, entered_free, m.position);
        let input = self.errors(sw, m, f_d, theta_ref);
        let (u_v, u_a, u_fb) = if sw.k3 {
            feedback_terms(
                &self.laws,
                &mut self.states,
                self.feedback,
                self.topology,
                &input,
            )
        } else {
            (T::zero(), T::zero(), T::zero())
        };
        let (g_f, u_f) = if sw.k1 {
            if self.impact_on {
                let push = self.impact_push(m.force);
                let g_f = self.force_law(&input, u_fb, push, switched);
                // The push fills the command up to its upper limit, never beyond: the demand
                // stays within the actuator's range.
                // `room` is not NaN where `push > room` holds, so the two compares are
                // `room.max(0)` bit for bit, without a call to the soft `fmaxf`.
                let room = self.command_max - (g_f + u_fb);
                let push = if push > room {
                    if room < T::zero() {
                        T::zero()
                    } else {
                        room
                    }
                } else {
                    push
                };
                (g_f, g_f + push)
            } else {
                let g_f = self.force_law(&input, u_fb, T::zero(), switched);
                (g_f, g_f)
            }
        } else {
            (T::zero(), T::zero())
        };
        let (u_p, theta_ref) = if sw.k2 {
            self.position_law(&input, u_fb, entered_free, m.position, theta_ref)
        } else {
            (T::zero(), theta_ref)
        };
        self.theta_ref = Some(theta_ref);

        let unsaturated = u_f + u_p + u_fb;
        // The sum is finite exactly when every term is (an infinite or NaN term, or an overflow
        // of the sum, makes it infinite or NaN), so one test covers the whole command.
        if !unsaturated.is_finite() {
            return self.latch_fault(Cause::NonFiniteCommand);
        }
        let command = self.limit(unsaturated);
        self.last_command = command;
        self.last_u_f = g_f;
        self.tick += 1;
        Output {
            command,
            mode,
            event,
            terms: Terms {
                u_f,
                u_p,
                u_v,
                u_a,
                theta_ref,
                unsaturated,
                saturated: command != unsaturated,
            },
        }
    }

    /// K3 closes again on entering free motion: with the integral law alone it was open in
    /// contact, so the feedback chain starts from rest.
    #[inline(always)]
    fn reconnect_feedback(&mut self) {
        if self.feedback == Feedback::Integral {
            self.states.a = LawState::default();
            self.states.v = LawState::default();
        }
    }

    /// The free-motion position reference: it advances at the approach speed while K2 is closed,
    /// and restarts at the measured position otherwise.
    #[inline(always)]
    fn advance_reference(&self, sw: Switches, entered_free: bool, position: T) -> T {
        match self.theta_ref {
            Some(r) if sw.k2 && !entered_free => r + self.omega_app * self.dt,
            _ => position,
        }
    }

    /// The errors the laws act on: force error (scaled by `post_contact_gain` in post-contact,
    /// which scales G_f), position error, velocity error (against the approach speed in free
    /// motion, against rest in contact), and the acceleration.
    #[inline(always)]
    fn errors(&self, sw: Switches, m: &Measurement<T>, f_d: T, theta_ref: T) -> Inputs<T> {
        Inputs {
            force_error: (f_d - m.force) * self.force_scale,
            position_error: theta_ref - m.position,
            velocity_error: if sw.k2 {
                self.velocity_ref - m.velocity
            } else {
                -m.velocity
            },
            acceleration: m.acceleration,
        }
    }

    /// G_f (K1): bumpless on a mode switch, and anti-windup: a step that would drive a saturated
    /// command (with the impact `push`) further into its limit is dropped (the state holds).
    /// Returns G_f's output.
    #[inline(always)]
    fn force_law(&mut self, input: &Inputs<T>, u_fb: T, push: T, switched: bool) -> T {
        // Work on a copy so anti-windup can drop the step without saving the old state.
        let mut next = self.states.f;
        if switched {
            // Bumpless: the integrator takes up whatever keeps the command continuous.
            self.laws.g_f.bumpless_with(
                &mut next,
                input.force_error,
                self.last_command - u_fb,
                self.dc_f,
            );
        }
        let u_f = self.laws.g_f.process(&mut next, input.force_error);
        let u = u_f + u_fb + push;
        // `(u > max && u_f > last) || (u < min && u_f < last)`, with the step's direction
        // tested first: then one limit is compared, not both.
        let deeper = if u_f > self.last_u_f {
            u > self.command_max
        } else {
            u_f < self.last_u_f && u < self.command_min
        };
        if deeper && !switched {
            self.last_u_f
        } else {
            self.states.f = next;
            u_f
        }
    }

    /// The impact push of this tick in contact, added to G_f's output (K1). In the impact phase
    /// it is `impact_gain` times the largest force sensed since contact above
    /// `impact_threshold`, provided the first sample in contact is already above it; after the
    /// phase it decays with the time constant `impact_release`, so the force law of eq. (15),
    /// which runs throughout, takes the command over smoothly.
    ///
    /// Why the first sample decides: contact is declared at `epsilon`, so the first sample in
    /// contact is at most the force's rise over one period, `k_s k_e v_0 dt` (to the peak).
    /// On a surface whose impact lasts one to three samples that alone exceeds the threshold;
    /// on a slower surface (the paper's steel: under 1.6 N on every rig of the spread) it does
    /// not, although the peak a few samples later may, on a rig with a strong force sensor.
    /// The linear laws damp those impacts themselves, and a push there only holds the force
    /// above f_d until it has been released.
    ///
    /// Why a held push: in contact the tip obeys eq. (1) with eq. (2), and the impact's energy
    /// `E_i` of eq. (6) must go before the tip can rest. Pushed with a constant `F` from the
    /// sample at penetration `x_1`, the undamped tip keeps contact exactly when its energy about
    /// the equilibrium `F / k_e` is below `F^2 / (2 k_e)`, i.e. `F >= E_i / x_1`; with
    /// `f_1 = k_e x_1` sensed and `E_i = k_e x_1^2 / (2 sin^2 phi_1)` at the phase `phi_1` of the
    /// contact mode that the sample falls on, that is `F >= f_1 / (2 sin^2 phi_1)`. A push in
    /// proportion to the sensed impact force is therefore enough where the sample sees the
    /// impact near its deepest point (the stiff surfaces, whose impact lasts a sample or two),
    /// and nothing where the surface is soft and the force stays under the threshold (the
    /// linear laws damp those impacts themselves), so the same gains serve every surface.
    #[inline(always)]
    fn impact_push(&mut self, force: T) -> T {
        if self.machine.in_impact() {
            // The first sample arms the push: it follows the largest force sensed since contact
            // only when that sample already exceeds the threshold, else it stays off for the
            // whole contact.
            self.impact_force = if self.machine.ticks_in_contact() == 0
                || (force > self.impact_force && self.impact_force > self.impact_threshold)
            {
                force
            } else {
                self.impact_force
            };
            let excess = self.impact_force - self.impact_threshold;
            self.push = if excess > T::zero() {
                self.impact_gain * excess
            } else {
                T::zero()
            };
        } else {
            self.push = self.push * self.impact_decay;
        }
        self.push
    }

    /// The force-loop gain over the first `gain_window` after contact: accumulates the sensed
    /// force and the applied command on each tick of the window, and on its last tick sets
    /// G_f's factor to the nominal over the estimated gain (true when it did: G_f then takes
    /// the new factor bumplessly).
    ///
    /// The estimate is the tip's momentum balance, exact on any surface whatever its
    /// stiffness: integrating eq. (1) over the window, `∫ f_e dt = ∫ tau_a / l dt +
    /// m (v_a - v_b)` (tip mass `m`, tip speed `v_a` at contact and `v_b` at the window's end),
    /// and with eq. (3)'s `f_f = k_s f_e` and `tau_a = k_amp u`,
    /// `∫ f_f dt - k_s m (v_a - v_b) = (k_s k_amp / l) ∫ u dt`. The factor `k_s k_amp / l`
    /// sets the speed of the force loop (eq. (20)'s coefficients scale with it), so G_f
    /// divided by it runs at its nominal speed on every rig. The approach speed is the
    /// reference the free motion held; the momentum term uses the nominal `k_s m l / k_t`
    /// (`loop_momentum`). The factor stays within [1/2, 2]; an estimate with no drive or
    /// impulse leaves it at 1. Where the tip's speed at the window's end is below half the
    /// approach speed, the surface stopped it within the window, and the transition's G_f
    /// takes `stopped_gain` besides (post-contact keeps `post_contact_gain`).
    #[inline(always)]
    fn estimate_gain(&mut self, m: &Measurement<T>) -> bool {
        let k = self.machine.ticks_in_contact();
        if k >= self.gain_ticks {
            return false;
        }
        if k == 0 {
            self.sum_f = T::zero();
            self.sum_u = T::zero();
        }
        self.sum_f = self.sum_f + m.force;
        self.sum_u = self.sum_u + self.last_command;
        if k + 1 < self.gain_ticks {
            return false;
        }
        self.finish_estimate(m.velocity);
        true
    }

    /// The last tick of the estimate's window, out of line: once per contact.
    #[cold]
    #[inline(never)]
    fn finish_estimate(&mut self, velocity: T) {
        self.estimating = false;
        let impulse = self.sum_f * self.dt - self.loop_momentum * (self.velocity_ref - velocity);
        let drive = self.sum_u * self.dt * self.loop_gain;
        let two = T::one() + T::one();
        let half = T::one() / two;
        self.gain_scale = if impulse > T::zero() && drive > T::zero() {
            let r = drive / impulse;
            if r > two {
                two
            } else if r < half {
                half
            } else {
                r
            }
        } else {
            T::one()
        };
        self.transition_scale = if velocity + velocity < self.velocity_ref {
            self.gain_scale * self.stopped_gain
        } else {
            self.gain_scale
        };
        self.force_scale = if self.machine.mode() == Mode::PostContact {
            self.post_contact_gain * self.gain_scale
        } else {
            self.transition_scale
        };
    }

    /// G_p (K2), bumpless on entering free motion: the reference shifts so the position law
    /// takes up the last command. Returns u_p and the (possibly shifted) reference.
    #[inline(always)]
    fn position_law(
        &mut self,
        input: &Inputs<T>,
        u_fb: T,
        entered_free: bool,
        position: T,
        theta_ref: T,
    ) -> (T, T) {
        let mut ep = input.position_error;
        let mut theta_ref = theta_ref;
        if entered_free {
            let needed = self.last_command - u_fb;
            match self.dc_p {
                Some(g) if g.abs() > T::epsilon() => {
                    ep = needed / g;
                    theta_ref = position + ep;
                    self.laws.g_p.init_steady(&mut self.states.p, ep, needed);
                }
                _ => self
                    .laws
                    .g_p
                    .bumpless_with(&mut self.states.p, ep, needed, self.dc_p),
            }
        }
        (self.laws.g_p.process(&mut self.states.p, ep), theta_ref)
    }

    /// The command limits, written as the two compares that `maxsd`/`minsd` compute: for a
    /// finite sum, `max(min).min(max)` bit for bit.
    #[inline(always)]
    fn limit(&self, unsaturated: T) -> T {
        let low = if self.command_min > unsaturated {
            self.command_min
        } else {
            unsaturated
        };
        if self.command_max < low {
            self.command_max
        } else {
            low
        }
    }
}

#[cfg(test)]
mod tests;
