//! The energy balance of a contact transition, eqs. (5) and (6) of Xu, Han and Tso (2000).

use num_traits::Float;

use super::clamp;

/// Cumulative energy terms of eq. (6), in joules, as the caller (usually the simulation, which
/// knows `J`, `tau_a` and `f_e`) integrates them from the instant of impact.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EnergyTerms<T> {
    /// Initial kinetic energy `E_i = J theta_dot_0^2 / 2`, eq. (6).
    pub e_i: T,
    /// Actuating work `E_a = integral tau_a theta_dot dt`, eq. (6).
    pub e_a: T,
    /// Work of the reaction force `E_c = integral l f_e theta_dot dt`, eq. (6).
    pub e_c: T,
    /// Kinetic energy now, `E_r = J theta_dot^2 / 2`, eq. (6).
    pub e_r: T,
    /// Friction and disturbance work, which eq. (5) leaves out (dissipated counts positive).
    pub e_other: T,
}

/// How well the energy terms close eq. (5): `E_i + E_a = E_c + E_r` (+ the work eq. (5) omits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyBalance<T> {
    /// The terms the balance was computed from (the latest sample that carried them).
    pub terms: EnergyTerms<T>,
    /// `e_i + e_a - e_c - e_r - e_other`: zero for an exact integration of eq. (5).
    pub closure_error: T,
    /// `closure_error / max(e_i, T::epsilon())`: the error as a fraction of the impact energy.
    pub relative_closure_error: T,
}

impl<T: Float> EnergyBalance<T> {
    /// The balance of `terms`. Implements eq. (5), `E_i + E_a = E_c + E_r`, as its closure
    /// error (with the work it leaves out). Each term is first saturated at the metrics' force
    /// limit (`sqrt(T::MAX) / 4`), so the sum and the ratio are always finite; any non-finite
    /// term is treated as zero.
    pub fn of(terms: EnergyTerms<T>) -> Self {
        let c = |x: T| if x.is_finite() { clamp(x) } else { T::zero() };
        let terms = EnergyTerms {
            e_i: c(terms.e_i),
            e_a: c(terms.e_a),
            e_c: c(terms.e_c),
            e_r: c(terms.e_r),
            e_other: c(terms.e_other),
        };
        let closure_error = terms.e_i + terms.e_a - terms.e_c - terms.e_r - terms.e_other;
        // Divided by epsilon at worst: 5 * sqrt(MAX) / 4 / epsilon is still finite for f32/f64.
        let relative_closure_error = closure_error / terms.e_i.max(T::epsilon());
        Self {
            terms,
            closure_error,
            relative_closure_error,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closure_error_is_eq5_residual() {
        let t = EnergyTerms {
            e_i: 0.5,
            e_a: 0.25,
            e_c: 0.5,
            e_r: 0.125,
            e_other: 0.0625,
        };
        let b = EnergyBalance::of(t);
        // 0.5 + 0.25 - 0.5 - 0.125 - 0.0625 = 0.0625, exact in binary.
        assert_eq!(b.closure_error, 0.0625);
        assert_eq!(b.relative_closure_error, 0.125);
        assert_eq!(b.terms, t);
    }

    #[test]
    fn zero_impact_energy_and_non_finite_terms_stay_finite() {
        let b = EnergyBalance::of(EnergyTerms {
            e_i: 0.0,
            e_a: 1.0,
            ..Default::default()
        });
        assert_eq!(b.closure_error, 1.0);
        assert!(b.relative_closure_error.is_finite() && b.relative_closure_error > 0.0);
        let b = EnergyBalance::of(EnergyTerms {
            e_i: f32::INFINITY,
            e_a: f32::MAX,
            e_c: f32::NAN,
            e_r: -f32::MAX,
            e_other: 1.0,
        });
        assert!(b.closure_error.is_finite() && b.relative_closure_error.is_finite());
        assert_eq!(b.terms.e_i, 0.0);
    }
}
