//! The four continuous control laws of Fig. 2 and their presets: the experimental filters of
//! eq. (24) and the analytic form of eq. (15).

use crate::error::{check, Error};
use crate::filter::TransferFunction;

/// Coefficient-array length of every law: order 2 at most (eq. (24)'s G_a is second order).
pub const LAW_LEN: usize = 3;

/// A continuous law of at most second order.
pub type ContinuousLaw = TransferFunction<LAW_LEN>;

/// The laws of the unified scheme (Fig. 2), as continuous transfer functions.
///
/// Signs: every law is written as in the paper, and the controller applies them as
/// `tau = G_f (f_d - f_f) + G_p (theta_ref - theta) - [G_a, G_v] feedback`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Laws {
    /// G_f: the force law on the force error `f_d - f_f` (switch K1).
    pub g_f: ContinuousLaw,
    /// G_a: the joint acceleration feedback law (part of switch K3).
    pub g_a: ContinuousLaw,
    /// G_v: the joint velocity feedback law (part of switch K3).
    pub g_v: ContinuousLaw,
    /// G_p: the position law of free motion (switch K2).
    pub g_p: ContinuousLaw,
}

/// Default position gain of free motion. The paper gives none: 500 command units per rad puts
/// the position loop's corner (k_p / G_v(0) = 9 rad/s) well inside the 12.5 Hz velocity loop.
pub const DEFAULT_K_P: f64 = 500.0;

impl Laws {
    /// The experimental filters. Implements eq. (24): G_f = 48/s, G_a = 3.96e6/((s+30)(s+219)),
    /// G_v = 4100/(s+75); G_p = [`DEFAULT_K_P`] (not given in the paper).
    pub fn paper() -> Self {
        let tf =
            // Cannot fail: eq. (24)'s filters are proper (the unit tests pin them). A zero
            // filter instead of a panic keeps the firmware's panic-free link.
            |num: &[f64], den: &[f64]| {
                TransferFunction::new(num, den).unwrap_or_else(|_| TransferFunction::gain(0.0))
            };
        Self {
            g_f: tf(&[48.0], &[1.0, 0.0]),
            // (s + 30)(s + 219) = s^2 + 249 s + 6570
            g_a: tf(&[3.96e6], &[1.0, 249.0, 6570.0]),
            g_v: tf(&[4100.0], &[1.0, 75.0]),
            g_p: TransferFunction::gain(DEFAULT_K_P),
        }
    }

    /// The analytic form. Implements eq. (15): G_f = k_f/s, G_p = k_p, G_v = k_v, G_a = k_a/s.
    pub fn analytic(k_f: f64, k_p: f64, k_v: f64, k_a: f64) -> Result<Self, Error> {
        check::finite("k_f", k_f)?;
        check::non_negative("k_p", k_p)?;
        check::non_negative("k_v", k_v)?;
        check::non_negative("k_a", k_a)?;
        Ok(Self {
            g_f: TransferFunction::named("g_f.num", "g_f.den", &[k_f], &[1.0, 0.0])?,
            g_a: TransferFunction::named("g_a.num", "g_a.den", &[k_a], &[1.0, 0.0])?,
            g_v: TransferFunction::gain(k_v),
            g_p: TransferFunction::gain(k_p),
        })
    }

    /// Eq. (15) with the mid-band asymptotes of the eq. (24) filters: k_f = 48,
    /// k_v = G_v(0) = 4100/75, k_a = 3.96e6/219 (G_a behaves as k_a/s between 30 and 219 rad/s).
    pub fn paper_analytic() -> Self {
        Self::analytic(48.0, DEFAULT_K_P, 4100.0 / 75.0, 3.96e6 / 219.0)
            .expect("finite positive gains")
    }
}

impl Default for Laws {
    fn default() -> Self {
        Self::paper()
    }
}
