//! The rigid link of eq. (1): inertia, length and joint friction.

use crate::error::{check, Error};
use num_traits::Float;

/// The single rigid link of eq. (1), `J θ'' + τ_e + τ_n = τ_a`, driven at its joint and touching
/// the environment with its tip at distance `length` from the joint.
///
/// The defaults are placeholders, not a calibration of the paper's robot (which gives no
/// inertia): `length` = 0.31 m follows from its 0.195 m/s tip speed at 36 deg/s, `inertia` =
/// 0.05 kg m^2 is arbitrary, `friction` = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link<T> {
    /// Link inertia about the joint `J`, kg m^2 (eq. (1)).
    pub inertia: T,
    /// Link length `l` from joint to tip (force sensor and accelerometer), m.
    pub length: T,
    /// Viscous joint friction, N m s/rad (not in eq. (1); default 0).
    pub friction: T,
}

impl<T: Float> Default for Link<T> {
    fn default() -> Self {
        Self {
            inertia: super::c(0.05),
            length: super::c(0.31),
            friction: T::zero(),
        }
    }
}

impl<T: Float> Link<T> {
    /// Effective mass at the tip, `J / l^2`, kg: the mass the environment feels.
    pub fn tip_mass(&self) -> T {
        self.inertia / (self.length * self.length)
    }

    /// Checks every field, naming the first bad one (`"link.inertia"`, ...).
    pub fn validate(&self) -> Result<(), Error> {
        check::positive("link.inertia", self.inertia)?;
        check::positive("link.length", self.length)?;
        check::non_negative("link.friction", self.friction)?;
        Ok(())
    }
}
