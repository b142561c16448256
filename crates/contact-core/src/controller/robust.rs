//! The robust preset: one law for every surface, found by `scripts/design_search.py` and
//! documented in `docs/design.md`.

use super::config::{ControllerConfig, Feedback};
use super::laws::{Laws, DEFAULT_K_P};
use crate::filter::TransferFunction;

impl Laws {
    /// The robust law of `docs/design.md`, inside the structure of Fig. 2 (parallel): a slow
    /// integral force law, a proportional velocity feedback and a band-limited acceleration
    /// integrator `G_a = k_a / (s + w_a)` (the eq. (15) form with its memory of the impact
    /// velocity fading at `w_a`).
    pub fn robust() -> Self {
        let tf = |num: &[f64], den: &[f64]| {
            TransferFunction::new(num, den).expect("the robust laws are proper")
        };
        Self {
            g_f: tf(&[ROBUST_K_F], &[1.0, 0.0]),
            g_a: tf(&[ROBUST_K_A], &[1.0, ROBUST_W_A]),
            g_v: tf(&[ROBUST_K_V], &[1.0]),
            g_p: TransferFunction::gain(DEFAULT_K_P),
        }
    }
}

/// k_f of the robust G_f = k_f / s.
pub const ROBUST_K_F: f64 = 48.0;
/// k_a of the robust G_a = k_a / (s + w_a).
pub const ROBUST_K_A: f64 = 18_082.0;
/// w_a of the robust G_a, rad/s.
pub const ROBUST_W_A: f64 = 0.0;
/// k_v of the robust G_v = k_v.
pub const ROBUST_K_V: f64 = 54.7;
/// The robust factor on G_f in post-contact mode.
pub const ROBUST_POST_CONTACT_GAIN: f64 = 0.2;

impl ControllerConfig {
    /// The paper's controller for `f_d` with [`Laws::robust`], acceleration and velocity
    /// feedback in parallel, and the robust post-contact force-law factor.
    pub fn robust(f_d: f64) -> Self {
        Self {
            laws: Laws::robust(),
            post_contact_gain: ROBUST_POST_CONTACT_GAIN,
            ..Self::paper(Feedback::AccelVelocity, f_d)
        }
    }
}
