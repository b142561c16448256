//! The discrete unified law of Fig. 2: the four laws designed by Tustin, their states, and one
//! evaluation per tick with the switches K1-K3 set by the mode.

use super::config::{ControllerConfig, Feedback, Topology};
use super::laws::LAW_LEN;
use crate::error::Error;
use crate::filter::{Iir, IirState};
use num_traits::Float;

/// A law discretised for sample type `T`.
pub type DiscreteLaw<T> = Iir<T, LAW_LEN>;
/// Its state.
pub type LawState<T> = IirState<T, LAW_LEN>;

/// The four discrete laws (immutable coefficients).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteLaws<T> {
    /// G_f.
    pub g_f: DiscreteLaw<T>,
    /// G_a.
    pub g_a: DiscreteLaw<T>,
    /// G_v.
    pub g_v: DiscreteLaw<T>,
    /// G_p.
    pub g_p: DiscreteLaw<T>,
}

impl<T: Float> DiscreteLaws<T> {
    /// Tustin design of every law at period `dt` (prewarped if the configuration says so).
    pub fn design(config: &ControllerConfig, dt: f64) -> Result<Self, Error> {
        let l = &config.laws;
        let d = |tf| Iir::tustin(tf, dt, config.prewarp_hz).map(|f| f.cast::<T>());
        Ok(Self {
            g_f: d(&l.g_f)?,
            g_a: d(&l.g_a)?,
            g_v: d(&l.g_v)?,
            g_p: d(&l.g_p)?,
        })
    }
}

/// The states of the four laws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawStates<T> {
    /// State of G_f.
    pub f: LawState<T>,
    /// State of G_a.
    pub a: LawState<T>,
    /// State of G_v.
    pub v: LawState<T>,
    /// State of G_p.
    pub p: LawState<T>,
}

impl<T: Copy + Default> Default for LawStates<T> {
    fn default() -> Self {
        Self {
            f: LawState::default(),
            a: LawState::default(),
            v: LawState::default(),
            p: LawState::default(),
        }
    }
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

/// The switches of Fig. 2 for one tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Switches {
    /// K1: force law connected.
    pub k1: bool,
    /// K2: free-motion position law (and the velocity reference) connected.
    pub k2: bool,
    /// K3: velocity / acceleration feedback connected.
    pub k3: bool,
}

impl Switches {
    /// The switch settings of the paper (Sec. II-B, IV-A): free motion K1 off, K2 and K3 on;
    /// in contact K1 on, K2 off, K3 on unless only the integral law is used.
    pub fn for_mode(free: bool, feedback: Feedback) -> Self {
        if free {
            Self {
                k1: false,
                k2: true,
                k3: true,
            }
        } else {
            Self {
                k1: true,
                k2: false,
                k3: feedback != Feedback::Integral,
            }
        }
    }
}

/// The inputs of one evaluation, in sensor units.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Inputs<T> {
    pub force_error: T,
    pub position_error: T,
    pub velocity_error: T,
    pub acceleration: T,
}

/// Evaluate the feedback chain (K3) and return `(u_v, u_a, sum)`. In `Velocity` the velocity
/// law goes directly to the command (tau_ad of Fig. 3); otherwise per the topology.
#[inline]
pub(crate) fn feedback_terms<T: Float>(
    laws: &DiscreteLaws<T>,
    states: &mut LawStates<T>,
    feedback: Feedback,
    topology: Topology,
    input: &Inputs<T>,
) -> (T, T, T) {
    let u_v = laws.g_v.process(&mut states.v, input.velocity_error);
    match (feedback, topology) {
        (Feedback::Velocity, _) => (u_v, T::zero(), u_v),
        // Eq. (9): -G_a (theta'' + G_v theta'), with the velocity error in place of -theta'.
        (_, Topology::Cascade) => {
            let u_a = laws.g_a.process(&mut states.a, u_v - input.acceleration);
            (u_v, u_a, u_a)
        }
        (_, Topology::Parallel) => {
            let u_a = laws.g_a.process(&mut states.a, -input.acceleration);
            (u_v, u_a, u_v + u_a)
        }
    }
}
