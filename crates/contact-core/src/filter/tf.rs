//! Continuous SISO transfer functions, the form in which the paper states its control laws
//! (eq. (15) analytically, eq. (24) as run in the experiments).

use crate::error::{check, Error};
use nalgebra::Complex;

/// A continuous SISO transfer function `num(s) / den(s)`.
///
/// Coefficients are in *descending* powers of `s` (the scipy convention) and stored
/// right-aligned in arrays of length `M` (the order bound plus one); leading entries pad with
/// zeros. For example, `G_a(s) = 3.96e6 / ((s + 30)(s + 219))` of eq. (24) with `M = 3` is
/// `num = [0, 0, 3.96e6]`, `den = [1, 249, 6570]`.
///
/// ```
/// use contact_core::filter::TransferFunction;
/// let g_v = TransferFunction::<2>::new(&[4100.0], &[1.0, 75.0]).unwrap(); // eq. (24)
/// assert_eq!(g_v.order(), 1);
/// assert_eq!(g_v.num, [0.0, 4100.0]);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransferFunction<const M: usize> {
    /// Numerator coefficients, descending powers of `s`, right-aligned.
    pub num: [f64; M],
    /// Denominator coefficients, descending powers of `s`, right-aligned.
    pub den: [f64; M],
}

impl<const M: usize> TransferFunction<M> {
    /// A transfer function from coefficient slices in descending powers of `s`; errors name
    /// the parameters `"num"` and `"den"`.
    ///
    /// Leading zeros are ignored. The denominator's highest nonzero coefficient fixes the
    /// order; an empty or all-zero numerator is allowed (the zero filter).
    ///
    /// # Errors
    /// [`Error::NonFinite`] for a NaN or infinite coefficient, [`Error::OrderTooHigh`] for more
    /// than `M` significant coefficients, [`Error::Improper`] for an all-zero denominator or a
    /// numerator of higher degree than the denominator (named by the numerator).
    pub fn new(num: &[f64], den: &[f64]) -> Result<Self, Error> {
        Self::named("num", "den", num, den)
    }

    /// As [`TransferFunction::new`], with the error parameter names given, so a controller can
    /// report for example `"g_a.num"` / `"g_a.den"`.
    pub fn named(
        num_param: &'static str,
        den_param: &'static str,
        num: &[f64],
        den: &[f64],
    ) -> Result<Self, Error> {
        let num_arr = right_aligned::<M>(num_param, num)?;
        let den_arr = right_aligned::<M>(den_param, den)?;
        let den_deg = degree(&den_arr).ok_or(Error::Improper { param: den_param })?;
        if let Some(num_deg) = degree(&num_arr) {
            if num_deg > den_deg {
                return Err(Error::Improper { param: num_param });
            }
        }
        Ok(Self {
            num: num_arr,
            den: den_arr,
        })
    }

    /// A static gain `k` (the position law `G_p = k_p` of eq. (15)). Not validated here; a
    /// non-finite `k` is rejected by [`Iir::tustin`](super::Iir::tustin) (`"num"`).
    pub fn gain(k: f64) -> Self {
        const { assert!(M >= 1, "a transfer function needs M >= 1") };
        let mut num = [0.0; M];
        let mut den = [0.0; M];
        num[M - 1] = k;
        den[M - 1] = 1.0;
        Self { num, den }
    }

    /// The denominator degree (0 for a static gain, and for an invalid all-zero denominator).
    pub fn order(&self) -> usize {
        degree(&self.den).unwrap_or(0)
    }

    /// The response `num(s) / den(s)` at a complex frequency `s` (Horner's rule).
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        horner(&self.num, s) / horner(&self.den, s)
    }
}

/// The degree of a right-aligned descending polynomial, or `None` if it is identically zero.
pub(crate) fn degree<const M: usize>(p: &[f64; M]) -> Option<usize> {
    p.iter().position(|&c| c != 0.0).map(|i| M - 1 - i)
}

fn horner(p: &[f64], s: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, &c| acc * s + c)
}

/// Checks finiteness, drops leading zeros and right-aligns into `M` slots.
fn right_aligned<const M: usize>(param: &'static str, p: &[f64]) -> Result<[f64; M], Error> {
    for &c in p {
        check::finite(param, c)?;
    }
    let first = p.iter().position(|&c| c != 0.0).unwrap_or(p.len());
    let sig = &p[first..];
    if sig.len() > M {
        return Err(Error::OrderTooHigh { param });
    }
    let mut out = [0.0; M];
    out[M - sig.len()..].copy_from_slice(sig);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pads_and_strips_leading_zeros() {
        let g = TransferFunction::<4>::new(&[0.0, 0.0, 3.96e6], &[1.0, 249.0, 6570.0]).unwrap();
        assert_eq!(g.num, [0.0, 0.0, 0.0, 3.96e6]);
        assert_eq!(g.den, [0.0, 1.0, 249.0, 6570.0]);
        assert_eq!(g.order(), 2);
        // Leading zeros beyond M are not "too many coefficients".
        let h = TransferFunction::<2>::new(&[0.0, 0.0, 0.0, 48.0], &[0.0, 0.0, 1.0, 0.0]).unwrap();
        assert_eq!(h.den, [1.0, 0.0]);
    }

    #[test]
    fn errors_name_the_parameter() {
        type Tf = TransferFunction<3>;
        assert_eq!(
            Tf::new(&[1.0, 0.0], &[1.0]),
            Err(Error::Improper { param: "num" })
        );
        assert_eq!(
            Tf::new(&[1.0], &[0.0, 0.0]),
            Err(Error::Improper { param: "den" })
        );
        assert_eq!(Tf::new(&[1.0], &[]), Err(Error::Improper { param: "den" }));
        assert_eq!(
            Tf::new(&[f64::NAN], &[1.0]),
            Err(Error::NonFinite { param: "num" })
        );
        assert_eq!(
            Tf::new(&[1.0], &[1.0, f64::INFINITY]),
            Err(Error::NonFinite { param: "den" })
        );
        assert_eq!(
            Tf::new(&[1.0], &[1.0, 2.0, 3.0, 4.0]),
            Err(Error::OrderTooHigh { param: "den" })
        );
        assert_eq!(
            Tf::named("g_a.num", "g_a.den", &[1.0, 0.0, 0.0, 0.0], &[1.0, 1.0]),
            Err(Error::OrderTooHigh { param: "g_a.num" })
        );
        assert_eq!(
            Tf::named("g_v.num", "g_v.den", &[1.0, 0.0, 0.0], &[1.0, 1.0]),
            Err(Error::Improper { param: "g_v.num" })
        );
    }

    #[test]
    fn zero_numerator_is_allowed() {
        let z = TransferFunction::<2>::new(&[], &[1.0, 1.0]).unwrap();
        assert_eq!(z.eval(Complex::new(0.0, 3.0)), Complex::new(0.0, 0.0));
    }

    #[test]
    fn gain_and_eval() {
        let g = TransferFunction::<3>::gain(2.5);
        assert_eq!(g.order(), 0);
        assert_eq!(g.eval(Complex::new(0.0, 100.0)), Complex::new(2.5, 0.0));
        // G_f = 48/s at s = j 48 has magnitude 1 and phase -90 degrees.
        let gf = TransferFunction::<2>::new(&[48.0], &[1.0, 0.0]).unwrap();
        let h = gf.eval(Complex::new(0.0, 48.0));
        assert!(libm::hypot(h.re, h.im + 1.0) < 1e-15);
    }
}
