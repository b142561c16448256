//! The mutable part of a controller, saved and restored: a controller can be stored mid-run
//! (a Python pickle, a checkpoint) and continue bit for bit in one built from the same
//! configuration.

use super::discrete::LawState;
use super::laws::LAW_LEN;
use super::mode::{Mode, ModeEvent};
use super::Controller;
use num_traits::Float;

/// Everything of a [`Controller`] that changes while it runs (what [`Controller::reset`]
/// clears); the designed laws and the settings are not in it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState<T> {
    /// The current mode.
    pub mode: Mode,
    /// Consecutive ticks with the sensed force below the loss threshold.
    pub below: u32,
    /// Consecutive ticks with the force error inside the settle band.
    pub inside: u32,
    /// Ticks in contact since the switch to Transition.
    pub contact: u32,
    /// The largest force sensed in the impact phase so far.
    pub impact_force: T,
    /// The impact push of the last tick in contact.
    pub push: T,
    /// The loop-gain estimate's sums (sensed force, applied command), its factor on G_f, and
    /// G_f's factor in the transition (times the stopped gain where the window saw the tip
    /// stop).
    pub gain: [T; 4],
    /// The delay lines of G_f, G_a, G_v and G_p, in that order.
    pub laws: [[T; LAW_LEN]; 4],
    /// The free-motion position reference (`None` before the first tick).
    pub theta_ref: Option<T>,
    /// The last command.
    pub last_command: T,
    /// The last force-law output (for anti-windup).
    pub last_u_f: T,
    /// Ticks run since construction or reset.
    pub tick: u64,
    /// The latched fault, if any.
    pub fault: Option<ModeEvent>,
}

impl<T: Float + Default> Controller<T> {
    /// The state now, to [`restore`](Self::restore) later.
    pub fn state(&self) -> ControllerState<T> {
        let (below, inside, contact) = self.machine.counters();
        let s = &self.states;
        ControllerState {
            mode: self.machine.mode(),
            below,
            inside,
            contact,
            impact_force: self.impact_force,
            push: self.push,
            gain: [
                self.sum_f,
                self.sum_u,
                self.gain_scale,
                self.transition_scale,
            ],
            laws: [
                *s.f.as_array(),
                *s.a.as_array(),
                *s.v.as_array(),
                *s.p.as_array(),
            ],
            theta_ref: self.theta_ref,
            last_command: self.last_command,
            last_u_f: self.last_u_f,
            tick: self.tick,
            fault: self.fault,
        }
    }

    /// Continue from a saved state. The state of a controller of another configuration is
    /// accepted too (it is only numbers); the tick stays panic-free and a state that makes the
    /// command non-finite latches the fault as any divergence does.
    pub fn restore(&mut self, state: &ControllerState<T>) {
        self.machine
            .restore(state.mode, state.below, state.inside, state.contact);
        self.impact_force = state.impact_force;
        self.push = state.push;
        [
            self.sum_f,
            self.sum_u,
            self.gain_scale,
            self.transition_scale,
        ] = state.gain;
        let [f, a, v, p] = state.laws;
        self.states.f = LawState::from_array(f);
        self.states.a = LawState::from_array(a);
        self.states.v = LawState::from_array(v);
        self.states.p = LawState::from_array(p);
        self.theta_ref = state.theta_ref;
        self.last_command = state.last_command;
        self.last_u_f = state.last_u_f;
        self.tick = state.tick;
        self.fault = state.fault;
        // Within the estimate's window: in contact, and the window's last tick (the count's
        // `gain_ticks - 1`) still to come.
        self.estimating = matches!(state.mode, Mode::Transition | Mode::PostContact)
            && state.contact.saturating_add(1) < self.gain_ticks;
        // Set on each switch: the post-contact gain times the loop-gain estimate's factor in
        // post-contact, else the transition's factor.
        self.force_scale = if state.mode == Mode::PostContact {
            self.post_contact_gain * self.gain_scale
        } else {
            self.transition_scale
        };
    }
}
