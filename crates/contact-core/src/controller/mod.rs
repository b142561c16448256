//! The unified contact-transition controller of Fig. 2: force law G_f, acceleration and velocity
//! feedback G_a, G_v, free-motion position law G_p, switches K1-K3 driven by the mode machine,
//! bumpless switching, command limits with anti-windup, and a latched fault on non-finite input.
//!
//! The command is, with the switches of [`Switches::for_mode`],
//! `u = K1 G_f (f_d - f_f) + K2 G_p (theta_ref - theta) + K3 feedback`, where `feedback` is
//! `G_v (omega_ref - theta')` when only velocity feedback is used and, with both, eq. (9)'s
//! `G_a (G_v (omega_ref - theta') - theta'')` (cascade) or `G_v (omega_ref - theta') - G_a theta''`
//! (parallel). `omega_ref` is the approach speed in free motion and zero in contact.

mod config;
mod discrete;
mod laws;
mod measurement;
mod mode;
mod output;
mod robust;
mod switches;

pub use config::{ControllerConfig, Feedback, Kinematics, Topology};
pub use discrete::{DiscreteLaw, DiscreteLaws, LawState, LawStates};
pub use laws::{ContinuousLaw, Laws, DEFAULT_K_P, LAW_LEN};
pub use measurement::Measurement;
pub use mode::{Cause, Mode, ModeConfig, ModeEvent, ModeMachine};
pub use output::{Output, Terms};
pub use switches::Switches;

use crate::error::Error;
use discrete::{feedback_terms, Inputs};
use num_traits::Float;

/// The controller: immutable designed laws plus a small mutable state.
#[derive(Clone, Debug)]
pub struct Controller<T> {
    laws: DiscreteLaws<T>,
    feedback: Feedback,
    topology: Topology,
    dt: T,
    omega_app: T,
    velocity_ref: T,
    command_min: T,
    command_max: T,
    post_contact_gain: T,
    machine: ModeMachine<T>,
    states: LawStates<T>,
    theta_ref: Option<T>,
    last_command: T,
    last_u_f: T,
    tick: u64,
}

fn cast<T: Float>(x: f64) -> T {
    T::from(x).unwrap_or_else(T::zero)
}

/// Zero for finite `x`, NaN for NaN or infinity: a sum of probes is zero exactly when every
/// term is finite.
#[inline(always)]
#[allow(clippy::eq_op)] // `x - x` is the point: IEEE 754 makes it NaN exactly for non-finite x.
fn finite_probe<T: Float>(x: T) -> T {
    x - x
}

impl<T: Float + Default> Controller<T> {
    /// Design the laws and validate everything; `dt` is the control period, s.
    pub fn new(config: &ControllerConfig, kinematics: &Kinematics, dt: f64) -> Result<Self, Error> {
        config.validate()?;
        kinematics.validate()?;
        let laws = DiscreteLaws::design(config, dt)?;
        let omega_app = config.approach_speed / kinematics.link_length;
        Ok(Self {
            laws,
            feedback: config.feedback,
            topology: config.topology,
            dt: cast(dt),
            omega_app: cast(omega_app),
            velocity_ref: cast(omega_app * kinematics.tachometer_gain),
            command_min: cast(config.command_min),
            command_max: cast(config.command_max),
            post_contact_gain: cast(config.post_contact_gain),
            machine: ModeMachine::new(&config.mode, dt)?,
            states: LawStates::default(),
            theta_ref: None,
            last_command: T::zero(),
            last_u_f: T::zero(),
            tick: 0,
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

    /// Ticks run since construction or reset.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Back to the initial state (Free, zero filter states), clearing a latched fault.
    pub fn reset(&mut self) {
        self.machine.reset();
        self.states = LawStates::default();
        self.theta_ref = None;
        self.last_command = T::zero();
        self.last_u_f = T::zero();
        self.tick = 0;
    }

    /// Latch the fault: zero command, empty terms. Out of line: a tick never gets here unless
    /// a sensor failed or the loop diverged.
    #[cold]
    #[inline(never)]
    fn fault(&mut self) -> Output<T> {
        let event = self.machine.fault().map(|from| ModeEvent {
            tick: self.tick,
            from,
            to: Mode::Fault,
            cause: Cause::NonFiniteSensor,
        });
        self.last_command = T::zero();
        self.tick += 1;
        Output {
            command: T::zero(),
            mode: Mode::Fault,
            event,
            terms: Terms::default(),
        }
    }

    /// One control period: read the state `m` and the desired force `f_d`, return the command.
    /// Never panics and never returns a non-finite command.
    #[inline]
    pub fn update(&mut self, m: &Measurement<T>, f_d: T) -> Output<T> {
        // `x - x` is zero for finite `x` and NaN for NaN or infinity, so one comparison checks
        // all five inputs.
        let probe = finite_probe(m.position)
            + finite_probe(m.velocity)
            + finite_probe(m.acceleration)
            + finite_probe(m.force)
            + finite_probe(f_d);
        if probe != T::zero() || self.machine.mode() == Mode::Fault {
            return self.fault();
        }
        match self.machine.update(m.force, f_d) {
            None => {
                let mode = self.machine.mode();
                self.run(m, f_d, mode, None)
            }
            Some((from, cause)) => self.switched(m, f_d, from, cause),
        }
    }

    /// The tick of a mode switch, kept out of line: it happens a few times per task.
    #[cold]
    #[inline(never)]
    fn switched(&mut self, m: &Measurement<T>, f_d: T, from: Mode, cause: Cause) -> Output<T> {
        let mode = self.machine.mode();
        let event = ModeEvent {
            tick: self.tick,
            from,
            to: mode,
            cause,
        };
        self.run(m, f_d, mode, Some(event))
    }

    /// The laws, switches and limits of one tick in `mode` (after the mode machine). Inlined
    /// into both callers, so the common no-event tick compiles without the bumpless code.
    #[inline(always)]
    fn run(
        &mut self,
        m: &Measurement<T>,
        f_d: T,
        mode: Mode,
        event: Option<ModeEvent>,
    ) -> Output<T> {
        let sw = Switches::for_mode(mode == Mode::Free, self.feedback);
        let entered_free = event.is_some() && mode == Mode::Free;
        if entered_free && self.feedback == Feedback::Integral {
            // K3 reconnects: start the feedback chain from rest.
            self.states.a = LawState::default();
            self.states.v = LawState::default();
        }

        // Free motion: the position reference advances at the approach speed.
        let mut theta_ref = match self.theta_ref {
            Some(r) if sw.k2 && !entered_free => r + self.omega_app * self.dt,
            _ => m.position,
        };
        let mut force_error = f_d - m.force;
        if mode == Mode::PostContact {
            force_error = force_error * self.post_contact_gain;
        }
        let input = Inputs {
            force_error,
            position_error: theta_ref - m.position,
            velocity_error: if sw.k2 {
                self.velocity_ref - m.velocity
            } else {
                -m.velocity
            },
            acceleration: m.acceleration,
        };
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

        let mut u_f = T::zero();
        if sw.k1 {
            // Work on a copy so anti-windup can drop the step without saving the old state.
            let mut next = self.states.f;
            if event.is_some() {
                // Bumpless: the integrator takes up whatever keeps the command continuous.
                self.laws
                    .g_f
                    .bumpless(&mut next, input.force_error, self.last_command - u_fb);
            }
            u_f = self.laws.g_f.process(&mut next, input.force_error);
            // Anti-windup: do not let G_f move further into a saturated command.
            let u = u_f + u_fb;
            let deeper = (u > self.command_max && u_f > self.last_u_f)
                || (u < self.command_min && u_f < self.last_u_f);
            if deeper && event.is_none() {
                u_f = self.last_u_f;
            } else {
                self.states.f = next;
            }
        }
        let mut u_p = T::zero();
        if sw.k2 {
            let mut ep = input.position_error;
            if entered_free {
                // Bumpless: shift the reference so the position law takes up the difference.
                let needed = self.last_command - u_fb;
                match self.laws.g_p.dc_gain() {
                    Some(g) if g.abs() > T::epsilon() => {
                        ep = needed / g;
                        theta_ref = m.position + ep;
                        self.laws.g_p.init_steady(&mut self.states.p, ep, needed);
                    }
                    _ => self.laws.g_p.bumpless(&mut self.states.p, ep, needed),
                }
            }
            u_p = self.laws.g_p.process(&mut self.states.p, ep);
        }
        self.theta_ref = Some(theta_ref);

        let unsaturated = u_f + u_p + u_fb;
        // The clamp written as compares: for a non-NaN sum it is `max(min).min(max)` bit for
        // bit, and a NaN sum gives a NaN command, which the finite test below turns into a
        // fault, so no NaN handling is needed.
        let low = if self.command_min > unsaturated {
            self.command_min
        } else {
            unsaturated
        };
        let command = if self.command_max < low {
            self.command_max
        } else {
            low
        };
        if !command.is_finite() {
            // A diverging loop overflowed: stop rather than emit inf or NaN.
            return self.fault();
        }
        self.last_command = command;
        self.last_u_f = u_f;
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
}

#[cfg(test)]
mod tests;
