//! The Tustin (bilinear) transform `s = c (1 - z^-1) / (1 + z^-1)`, the discretisation the
//! paper's controller is run with at 1 kHz (eq. (24)).
//!
//! Without prewarping `c = 2 / dt`. With a prewarp frequency `w = 2 pi f_w` the transform
//! uses the warped period `T_w = 2 tan(w dt / 2) / w` in place of `dt` (as python-control's
//! `c2d(sys, dt, "tustin", prewarp_frequency=w)` does), so `c = w / tan(w dt / 2)` and the
//! discrete response at `f_w` equals the continuous one there.

use super::iir::Iir;
use super::tf::{degree, TransferFunction};
use crate::error::{check, Error};

/// The period the bilinear map is built with: `dt`, or the warped `T_w` when prewarping.
///
/// # Errors
/// `"dt"`: [`Error::NonFinite`] / [`Error::NotPositive`]; `"prewarp_hz"`: the same, or
/// [`Error::AboveNyquist`] at or above `1 / (2 dt)`.
pub(crate) fn warped_period(dt: f64, prewarp_hz: Option<f64>) -> Result<f64, Error> {
    check::positive("dt", dt)?;
    let Some(f) = prewarp_hz else { return Ok(dt) };
    check::positive("prewarp_hz", f)?;
    if f >= 0.5 / dt {
        return Err(Error::AboveNyquist {
            param: "prewarp_hz",
        });
    }
    let w = 2.0 * core::f64::consts::PI * f;
    let t_w = 2.0 * libm::tan(w * dt / 2.0) / w;
    // Just below Nyquist tan() can overflow; it is not a usable design.
    if t_w.is_finite() && t_w > 0.0 {
        Ok(t_w)
    } else {
        Err(Error::AboveNyquist {
            param: "prewarp_hz",
        })
    }
}

/// `p <- p * (1 + sign q)` for a polynomial in ascending powers of `q`.
fn mul_linear<const M: usize>(p: &mut [f64; M], sign: f64) {
    for j in (1..M).rev() {
        p[j] += sign * p[j - 1];
    }
}

impl<const M: usize> Iir<f64, M> {
    /// The Tustin design of a continuous transfer function at sample period `dt` (seconds),
    /// optionally prewarped at `prewarp_hz` (Hz). Used for the laws of eqs. (15) and (24).
    ///
    /// The substitution `s = c (1 - q) / (1 + q)`, `q = z^-1`, is expanded in f64 and
    /// normalised by `a[0]`; an order-`n` design fills `b[..=n]`, `a[..=n]` and leaves the
    /// rest zero. It agrees with `scipy.signal.cont2discrete(..., method="bilinear")` to
    /// rounding (see `tests/golden_filters.rs`).
    ///
    /// ```
    /// use contact_core::filter::{Iir, TransferFunction};
    /// // G_f = 48/s of eq. (24) at 1 kHz: y[n] = y[n-1] + 0.024 (x[n] + x[n-1]).
    /// let g_f = TransferFunction::<2>::new(&[48.0], &[1.0, 0.0]).unwrap();
    /// let f = Iir::tustin(&g_f, 1e-3, None).unwrap();
    /// assert_eq!(f.a(), &[1.0, -1.0]);
    /// assert!((f.b()[0] - 0.024).abs() < 1e-15 && (f.b()[1] - 0.024).abs() < 1e-15);
    /// assert_eq!(f.dc_gain(), None); // an integrator
    /// ```
    ///
    /// # Errors
    /// `"dt"`: [`Error::NonFinite`] / [`Error::NotPositive`]; `"prewarp_hz"`: the same, or
    /// [`Error::AboveNyquist`] at or above `1 / (2 dt)`; the checks of
    /// [`TransferFunction::new`] again (its fields are public), naming `"num"` / `"den"`;
    /// [`Error::Singular`] (`"dt"`) when the denominator has a root at `s = c`, so the
    /// discrete `a[0]` vanishes; [`Error::NonFinite`] (`"num"` / `"den"`) when the coefficients
    /// are finite but their bilinear image overflows.
    pub fn tustin(
        tf: &TransferFunction<M>,
        dt: f64,
        prewarp_hz: Option<f64>,
    ) -> Result<Self, Error> {
        let tf = TransferFunction::<M>::new(&tf.num, &tf.den)?;
        let c = 2.0 / warped_period(dt, prewarp_hz)?;
        let n = degree(&tf.den).ok_or(Error::Improper { param: "den" })?;
        let mut b = [0.0; M];
        let mut a = [0.0; M];
        let mut ck = 1.0; // c^k
        for k in 0..=n {
            // s^k (1 + q)^n = c^k (1 - q)^k (1 + q)^(n - k)
            let mut p = [0.0; M];
            p[0] = 1.0;
            for _ in 0..k {
                mul_linear(&mut p, -1.0);
            }
            for _ in k..n {
                mul_linear(&mut p, 1.0);
            }
            let (nk, dk) = (tf.num[M - 1 - k], tf.den[M - 1 - k]);
            for j in 0..=n {
                b[j] += nk * ck * p[j];
                a[j] += dk * ck * p[j];
            }
            ck *= c;
        }
        // dt and the prewarp were checked above, so an overflow comes from the coefficients:
        // blame the polynomial whose image overflowed.
        if b.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { param: "num" });
        }
        if a.iter().any(|x| !x.is_finite()) {
            return Err(Error::NonFinite { param: "den" });
        }
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        if a[0].abs() <= 16.0 * f64::EPSILON * scale {
            return Err(Error::Singular { param: "dt" });
        }
        // Normalising by a[0] can still overflow (a tiny a[0]): the numerator's or the
        // denominator's image, as above.
        Iir::from_coefficients(b, a).map_err(|e| match e {
            Error::NonFinite { param: "b" } => Error::NonFinite { param: "num" },
            Error::NonFinite { .. } => Error::NonFinite { param: "den" },
            e => e,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Complex;

    fn tf<const M: usize>(num: &[f64], den: &[f64]) -> TransferFunction<M> {
        TransferFunction::new(num, den).unwrap()
    }

    #[test]
    fn first_order_lag_by_hand() {
        // G_v = 4100/(s + 75), eq. (24): b = 4100 (1 + q) / (2000 + 75), a = 1 + (75 - 2000) q / 2075.
        let f = Iir::tustin(&tf::<2>(&[4100.0], &[1.0, 75.0]), 1e-3, None).unwrap();
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-15 * y.abs().max(1.0);
        assert!(close(f.b()[0], 4100.0 / 2075.0) && close(f.b()[1], 4100.0 / 2075.0));
        assert!(close(f.a()[1], -1925.0 / 2075.0));
        assert!(close(f.dc_gain().unwrap(), 4100.0 / 75.0));
    }

    #[test]
    fn order_is_padded_inside_larger_bound() {
        let f = Iir::tustin(&tf::<5>(&[4100.0], &[1.0, 75.0]), 1e-3, None).unwrap();
        assert_eq!(&f.a()[2..], &[0.0, 0.0, 0.0]);
        assert_eq!(&f.b()[2..], &[0.0, 0.0, 0.0]);
        let g = TransferFunction::<5>::gain(3.0);
        assert_eq!(
            Iir::tustin(&g, 1e-3, None).unwrap().b(),
            &[3.0, 0.0, 0.0, 0.0, 0.0]
        );
    }

    #[test]
    fn dt_and_prewarp_errors_are_named() {
        let g = tf::<3>(&[1.0], &[1.0, 1.0]);
        assert_eq!(
            Iir::tustin(&g, 0.0, None),
            Err(Error::NotPositive { param: "dt" })
        );
        assert_eq!(
            Iir::tustin(&g, -1e-3, None),
            Err(Error::NotPositive { param: "dt" })
        );
        assert_eq!(
            Iir::tustin(&g, f64::NAN, None),
            Err(Error::NonFinite { param: "dt" })
        );
        assert_eq!(
            Iir::tustin(&g, 1e-3, Some(0.0)),
            Err(Error::NotPositive {
                param: "prewarp_hz"
            })
        );
        assert_eq!(
            Iir::tustin(&g, 1e-3, Some(f64::NAN)),
            Err(Error::NonFinite {
                param: "prewarp_hz"
            })
        );
        assert_eq!(
            Iir::tustin(&g, 1e-3, Some(500.0)),
            Err(Error::AboveNyquist {
                param: "prewarp_hz"
            })
        );
        assert_eq!(
            Iir::tustin(&g, 1e-3, Some(800.0)),
            Err(Error::AboveNyquist {
                param: "prewarp_hz"
            })
        );
        assert!(Iir::tustin(&g, 1e-3, Some(499.0)).is_ok());
    }

    #[test]
    fn public_fields_are_revalidated() {
        let bad = TransferFunction::<2> {
            num: [1.0, 0.0],
            den: [0.0, 1.0],
        };
        assert_eq!(
            Iir::tustin(&bad, 1e-3, None),
            Err(Error::Improper { param: "num" })
        );
        let nan = TransferFunction::<2> {
            num: [0.0, 1.0],
            den: [1.0, f64::NAN],
        };
        assert_eq!(
            Iir::tustin(&nan, 1e-3, None),
            Err(Error::NonFinite { param: "den" })
        );
    }

    #[test]
    fn coefficient_overflow_names_the_polynomial_not_dt() {
        // Finite coefficients whose bilinear image overflows: the numerator's fault.
        let g = tf::<2>(&[1e308, 1e308], &[1.0, 1e308]);
        assert_eq!(
            Iir::tustin(&g, 1e-3, None),
            Err(Error::NonFinite { param: "num" })
        );
        let g = tf::<3>(&[1.0], &[1e308, 1e308, 1.0]);
        assert_eq!(
            Iir::tustin(&g, 1e-3, None),
            Err(Error::NonFinite { param: "den" })
        );
    }

    #[test]
    fn pole_at_bilinear_point_is_singular() {
        // 1/(s - 2000) at dt = 1e-3: the pole maps to z = infinity.
        let g = tf::<2>(&[1.0], &[1.0, -2000.0]);
        assert_eq!(
            Iir::tustin(&g, 1e-3, None),
            Err(Error::Singular { param: "dt" })
        );
    }

    #[test]
    fn prewarp_matches_at_the_prewarp_frequency() {
        let g = tf::<3>(&[3.96e6], &[1.0, 249.0, 6570.0]);
        let (f_w, dt) = (100.0, 1e-3);
        let d = Iir::tustin(&g, dt, Some(f_w)).unwrap();
        let hc = g.eval(Complex::new(0.0, 2.0 * core::f64::consts::PI * f_w));
        let hd = d.frequency_response(f_w, dt);
        let abs = |z: Complex<f64>| libm::hypot(z.re, z.im);
        assert!(abs(hc - hd) <= 1e-12 * abs(hc), "{hc} vs {hd}");
        // Without prewarp the same point is off (frequency warping), by far more than rounding.
        let u = Iir::tustin(&g, dt, None)
            .unwrap()
            .frequency_response(f_w, dt);
        assert!(abs(hc - u) > 1e-3 * abs(hc));
    }
}
