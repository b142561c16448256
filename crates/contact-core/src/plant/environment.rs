//! The contacted environment: Kelvin-Voigt (eq. (2)) or Hunt-Crossley, unilateral by default.

use crate::error::{check, Error};
use num_traits::Float;

/// The force law of the surface as a function of penetration `x` and its rate `ẋ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel<T> {
    /// Spring and dashpot in parallel, eq. (2): `f_e = B_e ẋ + k_e x` for `x >= 0`. The force
    /// jumps at `x = 0` when `b_e > 0` and the tip arrives with speed.
    KelvinVoigt {
        /// Stiffness `k_e`, N/m.
        k_e: T,
        /// Damping `B_e`, N s/m.
        b_e: T,
    },
    /// Hunt-Crossley, `f_e = k x^n (1 + lambda ẋ)` for `x >= 0`: continuous at `x = 0`, with a
    /// loss per impact that grows with `lambda` and the impact speed.
    HuntCrossley {
        /// Stiffness coefficient `k`, N/m^n.
        k: T,
        /// Damping coefficient `lambda`, s/m.
        lambda: T,
        /// Exponent `n` (>= 1; 1.5 for Hertzian contact).
        n: T,
    },
}

/// A contact surface: a force law plus whether the surface can pull.
///
/// Default: Kelvin-Voigt with `k_e` = 1e4 N/m and `b_e` = 0, unilateral. This is a neutral
/// placeholder, not a calibration of the paper's sponge, cardboard or steel.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment<T> {
    /// The force law.
    pub model: ContactModel<T>,
    /// `true` (default): the force is clamped at `>= 0`, a surface pushes but never pulls (a
    /// damper leaving the surface fast would otherwise pull the tip back). `false`: eq. (2)
    /// literally, negative forces allowed while `x >= 0`.
    pub unilateral: bool,
}

impl<T: Float> Default for Environment<T> {
    fn default() -> Self {
        Self::kelvin_voigt(super::c(1e4), T::zero())
    }
}

impl<T: Float> Environment<T> {
    /// A unilateral Kelvin-Voigt surface, eq. (2), with stiffness `k_e` (N/m) and damping `b_e`
    /// (N s/m).
    pub fn kelvin_voigt(k_e: T, b_e: T) -> Self {
        Self {
            model: ContactModel::KelvinVoigt { k_e, b_e },
            unilateral: true,
        }
    }

    /// A unilateral Hunt-Crossley surface `f = k x^n (1 + lambda ẋ)`.
    pub fn hunt_crossley(k: T, lambda: T, n: T) -> Self {
        Self {
            model: ContactModel::HuntCrossley { k, lambda, n },
            unilateral: true,
        }
    }

    /// A unilateral Hertzian Hunt-Crossley surface (`n = 1.5`).
    pub fn hertz(k: T, lambda: T) -> Self {
        Self::hunt_crossley(k, lambda, super::c(1.5))
    }

    /// A unilateral Kelvin-Voigt surface that, against a tip mass `tip_mass` (kg, see
    /// [`Link::tip_mass`](super::Link::tip_mass)), oscillates at `frequency_hz` (undamped) with
    /// damping ratio `zeta`: `k_e = m (2 pi f)^2`, `b_e = 2 zeta sqrt(k_e m)`. A helper for
    /// calibration from an observed contact frequency; no values are implied.
    pub fn from_frequency(tip_mass: T, frequency_hz: T, zeta: T) -> Self {
        let w = super::c::<T>(core::f64::consts::TAU) * frequency_hz;
        let k_e = tip_mass * w * w;
        Self::kelvin_voigt(k_e, super::c::<T>(2.0) * zeta * (k_e * tip_mass).sqrt())
    }

    /// The same surface with eq. (2) taken literally: no clamp, so it can pull while `x >= 0`.
    pub fn literal(self) -> Self {
        Self {
            unilateral: false,
            ..self
        }
    }

    /// Checks the parameters, naming the bad one (`"environment.k_e"`, `"environment.b_e"`,
    /// `"environment.k"`, `"environment.lambda"`, `"environment.n"`).
    pub fn validate(&self) -> Result<(), Error> {
        match self.model {
            ContactModel::KelvinVoigt { k_e, b_e } => {
                check::non_negative("environment.k_e", k_e)?;
                check::non_negative("environment.b_e", b_e)?;
            }
            ContactModel::HuntCrossley { k, lambda, n } => {
                check::non_negative("environment.k", k)?;
                check::non_negative("environment.lambda", lambda)?;
                check::finite("environment.n", n)?;
                // n < 1 has infinite stiffness at x = 0, which no fixed step integrates.
                if n < T::one() {
                    return Err(Error::OutOfRange {
                        param: "environment.n",
                    });
                }
            }
        }
        Ok(())
    }

    /// The reaction force `f_e` (N) at penetration `x` (m, positive into the surface) and rate
    /// `ẋ` (m/s). Implements eq. (2) for a Kelvin-Voigt surface (Hunt-Crossley otherwise): zero
    /// when `x < 0`, clamped at `>= 0` when unilateral.
    pub fn force(&self, x: T, xdot: T) -> T {
        if x < T::zero() {
            T::zero()
        } else {
            self.contact_force(x, xdot)
        }
    }

    /// The force law extended smoothly to `x < 0` (used while integrating a contact segment,
    /// so a sub-step that slightly overshoots the surface stays smooth): Kelvin-Voigt as is,
    /// Hunt-Crossley with the odd extension `sign(x) |x|^n`. Clamped when unilateral.
    pub(crate) fn contact_force(&self, x: T, xdot: T) -> T {
        let f = match self.model {
            ContactModel::KelvinVoigt { k_e, b_e } => k_e * x + b_e * xdot,
            ContactModel::HuntCrossley { k, lambda, n } => {
                // |x|^n is finite for every finite x; the sign keeps the extension odd.
                let p = x.abs().powf(n);
                let p = if x < T::zero() { -p } else { p };
                k * p * (T::one() + lambda * xdot)
            }
        };
        if self.unilateral {
            f.max(T::zero())
        } else {
            f
        }
    }

    /// `d f / dt` of [`Self::contact_force`] along a trajectory with `ẍ = xddot` (for locating
    /// the force peak between sub-steps). May be infinite for Hunt-Crossley at `x = 0`; the
    /// caller checks.
    pub(crate) fn contact_force_rate(&self, x: T, xdot: T, xddot: T) -> T {
        if self.unilateral && self.contact_force(x, xdot) <= T::zero() {
            return T::zero();
        }
        match self.model {
            ContactModel::KelvinVoigt { k_e, b_e } => k_e * xdot + b_e * xddot,
            ContactModel::HuntCrossley { k, lambda, n } => {
                let a = x.abs();
                let p = a.powf(n);
                let p = if x < T::zero() { -p } else { p };
                let dp = n * a.powf(n - T::one());
                k * (dp * xdot * (T::one() + lambda * xdot) + p * lambda * xddot)
            }
        }
    }

    /// The linearised stiffness and damping at `x = 0+` (Kelvin-Voigt only; `None` for
    /// Hunt-Crossley, whose stiffness grows with penetration).
    pub(crate) fn linear(&self) -> Option<(T, T)> {
        match self.model {
            ContactModel::KelvinVoigt { k_e, b_e } => Some((k_e, b_e)),
            ContactModel::HuntCrossley { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kelvin_voigt_is_eq_2() {
        let e = Environment::kelvin_voigt(1000.0, 10.0);
        assert_eq!(e.force(-1e-3, 0.5), 0.0);
        assert_eq!(e.force(2e-3, 0.1), 1000.0 * 2e-3 + 10.0 * 0.1);
        // Leaving the surface fast: literal pulls, clamped does not.
        assert_eq!(e.force(1e-3, -1.0), 0.0);
        assert!((e.literal().force(1e-3, -1.0) - (1.0 - 10.0)).abs() < 1e-12);
    }

    #[test]
    fn hunt_crossley_known_value_and_continuity() {
        let e = Environment::hunt_crossley(2e5, 0.5, 1.5);
        let (x, v) = (4e-4, 0.2);
        let expect = 2e5 * (4e-4f64).powf(1.5) * (1.0 + 0.5 * 0.2);
        assert!((e.force(x, v) - expect).abs() < 1e-12 * expect);
        // Continuous at x = 0 even when arriving fast, and never NaN on the free side.
        assert_eq!(e.force(0.0, 0.3), 0.0);
        assert!(e.force(1e-12, 0.3) < 1e-10);
        assert_eq!(e.force(-1e-3, 0.3), 0.0);
        let ext = e.contact_force(-1e-3, 0.3);
        assert!(ext.is_finite() && ext == 0.0);
        assert!(e.literal().contact_force(-1e-3, 0.3) < 0.0);
    }

    #[test]
    fn from_frequency_gives_that_frequency() {
        let m = 0.52;
        let e = Environment::from_frequency(m, 100.0, 0.1);
        let (k, b) = e.linear().unwrap();
        let w = (k / m).sqrt();
        assert!((w / core::f64::consts::TAU - 100.0).abs() < 1e-9);
        assert!((b / (2.0 * (k * m).sqrt()) - 0.1).abs() < 1e-12);
    }

    #[test]
    fn validation_names_fields() {
        let p = |e: Environment<f64>| e.validate().unwrap_err().param();
        assert_eq!(p(Environment::kelvin_voigt(-1.0, 0.0)), "environment.k_e");
        assert_eq!(
            p(Environment::kelvin_voigt(f64::NAN, 0.0)),
            "environment.k_e"
        );
        assert_eq!(p(Environment::kelvin_voigt(1.0, -1.0)), "environment.b_e");
        assert_eq!(
            p(Environment::hunt_crossley(-1.0, 0.0, 1.5)),
            "environment.k"
        );
        assert_eq!(
            p(Environment::hunt_crossley(1.0, -0.1, 1.5)),
            "environment.lambda"
        );
        assert_eq!(
            Environment::hunt_crossley(1.0, 0.1, 0.5).validate(),
            Err(Error::OutOfRange {
                param: "environment.n"
            })
        );
        assert_eq!(
            p(Environment::hunt_crossley(1.0, 0.1, f64::INFINITY)),
            "environment.n"
        );
        assert!(Environment::<f64>::default().validate().is_ok());
    }
}
