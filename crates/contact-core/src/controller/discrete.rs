//! The four laws of Fig. 2 discretised by Tustin for the sample type, their states, and the
//! evaluation of the feedback chain (K3) of one tick.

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
    /// Tustin design (eq. (24)'s laws, or any others) of every law at period `dt`, prewarped if
    /// the configuration says so, then converted to `T`.
    ///
    /// # Errors
    /// As [`Iir::tustin`], with the coefficient errors naming the law (`"g_a.num"`,
    /// `"g_f.den"`, ...), and [`Error::NonFinite`] naming the law when a designed coefficient
    /// does not fit `T` (an f64 design beyond `f32`'s range), so no law can become a runtime
    /// fault. `"dt"` and `"prewarp_hz"` keep their own names.
    pub fn design(config: &ControllerConfig, dt: f64) -> Result<Self, Error> {
        let l = &config.laws;
        let d = |tf, num: &'static str, den: &'static str| {
            let rename = |e: Error| match e.param() {
                "num" | "b" => e.with_param(num),
                "den" | "a" => e.with_param(den),
                _ => e,
            };
            Iir::tustin(tf, dt, config.prewarp_hz)
                .and_then(|f| f.try_cast::<T>())
                .map_err(rename)
        };
        Ok(Self {
            g_f: d(&l.g_f, "g_f.num", "g_f.den")?,
            g_a: d(&l.g_a, "g_a.num", "g_a.den")?,
            g_v: d(&l.g_v, "g_v.num", "g_v.den")?,
            g_p: d(&l.g_p, "g_p.num", "g_p.den")?,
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
/// Implements eq. (9)'s feedback in [`Topology::Cascade`]: `G_a (G_v (omega_ref - theta') -
/// theta'')`, which is `-k_a ∫ (theta'' + k_v theta') dt` with eq. (15)'s laws in contact.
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
