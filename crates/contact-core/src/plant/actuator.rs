//! The joint actuator: amplifier gain and torque saturation.

use crate::error::{check, Error};
use num_traits::Float;

/// Amplifier and motor: `τ_a = clamp(gain * command, ±torque_limit)`.
///
/// Defaults: `gain` = 1 N m per command unit, `torque_limit` = infinity (no saturation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator<T> {
    /// Amplifier gain, N m per command unit (any finite value; a negative gain reverses the
    /// motor).
    pub gain: T,
    /// Largest torque magnitude `|τ_a|`, N m; `T::infinity()` means no saturation.
    pub torque_limit: T,
}

impl<T: Float> Default for Actuator<T> {
    fn default() -> Self {
        Self {
            gain: T::one(),
            torque_limit: T::infinity(),
        }
    }
}

impl<T: Float> Actuator<T> {
    /// Checks every field (`"actuator.gain"`, `"actuator.torque_limit"`).
    pub fn validate(&self) -> Result<(), Error> {
        check::finite("actuator.gain", self.gain)?;
        if self.torque_limit.is_nan() {
            return Err(Error::NonFinite {
                param: "actuator.torque_limit",
            });
        }
        if self.torque_limit <= T::zero() {
            return Err(Error::NotPositive {
                param: "actuator.torque_limit",
            });
        }
        Ok(())
    }

    /// The applied torque for a command, saturated. A NaN command (or a product that is not
    /// finite after clamping) gives zero torque, so the plant never integrates a NaN.
    pub fn torque(&self, command: T) -> T {
        let raw = self.gain * command;
        if raw.is_nan() {
            return T::zero();
        }
        let tau = raw.max(-self.torque_limit).min(self.torque_limit);
        if tau.is_finite() {
            tau
        } else {
            T::zero()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn saturates_and_rejects_nan() {
        let a = Actuator {
            gain: 2.0,
            torque_limit: 3.0,
        };
        assert_eq!(a.torque(1.0), 2.0);
        assert_eq!(a.torque(10.0), 3.0);
        assert_eq!(a.torque(-10.0), -3.0);
        assert_eq!(a.torque(f64::INFINITY), 3.0);
        assert_eq!(a.torque(f64::NAN), 0.0);
        assert_eq!(Actuator::<f64>::default().torque(f64::INFINITY), 0.0);
        assert_eq!(Actuator::<f64>::default().torque(1e300), 1e300);
    }

    #[test]
    fn validation_names_fields() {
        let bad = Actuator {
            gain: f64::NAN,
            ..Default::default()
        };
        assert_eq!(
            bad.validate(),
            Err(Error::NonFinite {
                param: "actuator.gain"
            })
        );
        let bad = Actuator {
            torque_limit: 0.0,
            ..Actuator::<f64>::default()
        };
        assert_eq!(
            bad.validate(),
            Err(Error::NotPositive {
                param: "actuator.torque_limit"
            })
        );
        let bad = Actuator {
            torque_limit: f64::NAN,
            ..Actuator::<f64>::default()
        };
        assert_eq!(
            bad.validate(),
            Err(Error::NonFinite {
                param: "actuator.torque_limit"
            })
        );
        assert!(Actuator::<f64>::default().validate().is_ok());
    }
}
