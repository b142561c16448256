//! What one tick of the controller returns: the command, the mode and every term of it.

use super::mode::{Mode, ModeEvent};

/// One tick's result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output<T> {
    /// The command to the actuator (after the command limits; zero in Fault).
    pub command: T,
    /// The mode this tick ran in.
    pub mode: Mode,
    /// The mode switch of this tick, if any.
    pub event: Option<ModeEvent>,
    /// The terms of the command.
    pub terms: Terms<T>,
}

/// Every term of one tick's command, for recording and analysis.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Terms<T> {
    /// Force-law output G_f (f_d - f_f) (K1).
    pub u_f: T,
    /// Position-law output G_p (theta_ref - theta) (K2).
    pub u_p: T,
    /// Velocity-law output.
    pub u_v: T,
    /// Acceleration-law output (in cascade it already contains the velocity law).
    pub u_a: T,
    /// The free-motion position reference, rad.
    pub theta_ref: T,
    /// Sum of the connected terms before the command limits.
    pub unsaturated: T,
    /// True when the command limits cut the command.
    pub saturated: bool,
}
