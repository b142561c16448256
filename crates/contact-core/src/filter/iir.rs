//! Discrete IIR filters in transposed direct form II: immutable coefficients ([`Iir`]) kept
//! apart from the delay line ([`IirState`]), so a mode switch can swap coefficients and keep
//! (or re-initialise) state without touching the hot path.

use crate::error::{check, Error};
use nalgebra::Complex;
use num_traits::Float;

/// Discrete IIR filter coefficients for transposed direct form II (DF2T):
/// `H(z) = (b0 + b1 z^-1 + ...) / (1 + a1 z^-1 + ...)`, ascending powers of `z^-1`, with
/// `a[0] == 1`. `M` is the order bound plus one. `Copy` and immutable once built.
///
/// ```
/// use contact_core::filter::{Iir, IirState};
/// // A one-pole smoother y[n] = 0.5 x[n] + 0.5 y[n-1].
/// let f = Iir::<f64, 2>::from_coefficients([0.5, 0.0], [1.0, -0.5]).unwrap();
/// let mut s = IirState::default();
/// assert_eq!(f.process(&mut s, 1.0), 0.5);
/// assert_eq!(f.process(&mut s, 1.0), 0.75);
/// assert_eq!(f.dc_gain(), Some(1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iir<T, const M: usize> {
    b: [T; M],
    a: [T; M],
}

/// The DF2T delay line of an [`Iir`] of the same `M` (`M - 1` elements used; the last slot
/// stays zero). `Default` is the zero state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IirState<T, const M: usize> {
    s: [T; M],
}

impl<T: Copy + Default, const M: usize> Default for IirState<T, M> {
    fn default() -> Self {
        Self {
            s: [T::default(); M],
        }
    }
}

impl<T: Copy, const M: usize> IirState<T, M> {
    /// The delay-line contents (for logging and tests); element `M - 1` is always zero.
    pub fn as_array(&self) -> &[T; M] {
        &self.s
    }
}

impl<T: Copy + Default, const M: usize> IirState<T, M> {
    /// The delay line of saved contents (from [`Self::as_array`]), to restore a filter mid-run;
    /// element `M - 1` is unused and cleared.
    pub fn from_array(mut s: [T; M]) -> Self {
        if let Some(last) = s.last_mut() {
            *last = T::default();
        }
        Self { s }
    }
}

/// Float-to-float conversion; num-traits never fails here (out-of-range values saturate to
/// infinity), and NaN is the no-panic fallback that `try_cast` then rejects.
fn conv<A: Float, B: Float>(x: A) -> B {
    B::from(x).unwrap_or_else(B::nan)
}

impl<T: Float, const M: usize> Iir<T, M> {
    /// Coefficients `b`, `a` in ascending powers of `z^-1`; all are divided by `a[0]` so that
    /// `a[0] == 1`.
    ///
    /// # Errors
    /// [`Error::NonFinite`] (`"b"` / `"a"`) for a non-finite coefficient, before or after
    /// normalisation; [`Error::Improper`] (`"a"`) when `a[0] == 0` (a non-causal filter).
    pub fn from_coefficients(b: [T; M], a: [T; M]) -> Result<Self, Error> {
        for &x in &b {
            check::finite("b", x)?;
        }
        for &x in &a {
            check::finite("a", x)?;
        }
        let a0 = match a.first() {
            Some(&a0) if a0 != T::zero() => a0,
            _ => return Err(Error::Improper { param: "a" }),
        };
        let b = b.map(|x| x / a0);
        let mut a = a.map(|x| x / a0);
        a[0] = T::one();
        for &x in &b {
            check::finite("b", x)?;
        }
        for &x in &a {
            check::finite("a", x)?;
        }
        Ok(Self { b, a })
    }

    /// The pass-through filter `y = x`.
    pub fn identity() -> Self {
        const { assert!(M >= 1, "an IIR filter needs M >= 1") };
        let mut b = [T::zero(); M];
        b[0] = T::one();
        Self { b, a: b }
    }

    /// Numerator coefficients, ascending powers of `z^-1`.
    pub fn b(&self) -> &[T; M] {
        &self.b
    }

    /// Denominator coefficients, ascending powers of `z^-1`, `a()[0] == 1`.
    pub fn a(&self) -> &[T; M] {
        &self.a
    }

    /// The same filter with coefficients converted to `U` (for example an f64 design run in
    /// f32). Values beyond `U`'s range saturate to infinity; use [`Iir::try_cast`] to reject
    /// that.
    pub fn cast<U: Float>(&self) -> Iir<U, M> {
        Iir {
            b: self.b.map(conv),
            a: self.a.map(conv),
        }
    }

    /// As [`Iir::cast`], but fails with [`Error::NonFinite`] if a coefficient does not fit `U`.
    pub fn try_cast<U: Float>(&self) -> Result<Iir<U, M>, Error> {
        Iir::from_coefficients(self.b.map(conv), self.a.map(conv))
    }

    /// One sample through the filter (DF2T): returns `y[n]` and advances the delay line.
    /// Never fails, panics or allocates; finite input into a stable filter gives finite output.
    #[inline]
    pub fn process(&self, state: &mut IirState<T, M>, x: T) -> T {
        let y = self.output_with(state, x);
        // s[i] <- s[i+1] + b[i+1] x - a[i+1] y, in scipy's lfilter operation order (so runs
        // match it bit for bit); s[M-1] is never written and stays zero.
        for i in 0..M.saturating_sub(1) {
            state.s[i] = state.s[i + 1] + x * self.b[i + 1] - y * self.a[i + 1];
        }
        y
    }

    /// The output `process` would return for input `x`, without advancing the state.
    #[inline]
    pub fn output_with(&self, state: &IirState<T, M>, x: T) -> T {
        match (self.b.first(), state.s.first()) {
            (Some(&b0), Some(&s0)) => b0 * x + s0,
            _ => T::zero(),
        }
    }

    /// The gain at DC, `H(1) = sum(b) / sum(a)`, or `None` when there is a pole at `z = 1`
    /// (an integrator such as the Tustin image of `G_f = k_f / s`, eq. (15)). A sum within a
    /// few rounding errors of zero counts as a pole at 1.
    pub fn dc_gain(&self) -> Option<T> {
        let sa = self.a.iter().fold(T::zero(), |acc, &x| acc + x);
        let scale = self.a.iter().fold(T::zero(), |acc, &x| acc + x.abs());
        let tol = T::epsilon() * conv::<f64, T>(8.0) * scale;
        if sa.abs() <= tol {
            return None;
        }
        let g = self.b.iter().fold(T::zero(), |acc, &x| acc + x) / sa;
        g.is_finite().then_some(g)
    }

    /// Sets the state that constant input `x` holding constant output `y` would have reached.
    /// It is a true steady state when `y == dc_gain * x` or, for an integrator, any `y` with
    /// `x == 0`; otherwise the first output is `y` plus the inconsistency `b0 x + s0 - y`.
    pub fn init_steady(&self, state: &mut IirState<T, M>, x: T, y: T) {
        // From the DF2T recurrence with s constant: s[i] = sum_{k > i} (b[k] x - a[k] y).
        let mut acc = T::zero();
        for i in (0..M.saturating_sub(1)).rev() {
            acc = acc + self.b[i + 1] * x - self.a[i + 1] * y;
            state.s[i] = acc;
        }
        if let Some(last) = state.s.last_mut() {
            *last = T::zero();
        }
    }

    /// Prepares a bumpless switch onto this filter: afterwards `process(state, x)` returns `y`
    /// (to rounding). The rest of the delay line is put in the steady state of input
    /// `y / dc_gain` (or 0 when the DC gain is zero, infinite or absent) and output `y`; then
    /// the first element is corrected to hit `y` exactly with the next input `x`.
    pub fn bumpless(&self, state: &mut IirState<T, M>, x: T, y: T) {
        self.bumpless_with(state, x, y, self.dc_gain());
    }

    /// [`Iir::bumpless`] with the filter's [`Iir::dc_gain`] computed beforehand (a controller
    /// keeps it from construction, so a mode switch does not sum the coefficients again).
    #[inline]
    pub(crate) fn bumpless_with(&self, state: &mut IirState<T, M>, x: T, y: T, dc: Option<T>) {
        let x_ss = match dc {
            Some(g) if g != T::zero() && (y / g).is_finite() => y / g,
            _ => T::zero(),
        };
        self.init_steady(state, x_ss, y);
        if let (Some(s0), Some(&b0)) = (state.s.first_mut(), self.b.first()) {
            *s0 = y - b0 * x;
        }
    }

    /// The frequency response `H(e^{j 2 pi f dt})` at `f_hz`, evaluated in f64.
    pub fn frequency_response(&self, f_hz: f64, dt: f64) -> Complex<f64> {
        let w = 2.0 * core::f64::consts::PI * f_hz * dt;
        let zinv = Complex::new(libm::cos(w), -libm::sin(w));
        // Horner in z^-1 from the highest power down.
        let poly = |p: &[T; M]| {
            p.iter().rev().fold(Complex::new(0.0, 0.0), |acc, &c| {
                acc * zinv + c.to_f64().unwrap_or(f64::NAN)
            })
        };
        poly(&self.b) / poly(&self.a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrator() -> Iir<f64, 3> {
        // Tustin of 1/s at dt = 1: y[n] = y[n-1] + (x[n] + x[n-1]) / 2.
        Iir::from_coefficients([0.5, 0.5, 0.0], [1.0, -1.0, 0.0]).unwrap()
    }

    #[test]
    fn normalises_and_rejects() {
        let f = Iir::<f64, 2>::from_coefficients([2.0, 4.0], [2.0, -1.0]).unwrap();
        assert_eq!(f.b(), &[1.0, 2.0]);
        assert_eq!(f.a(), &[1.0, -0.5]);
        assert_eq!(
            Iir::<f64, 2>::from_coefficients([1.0, 0.0], [0.0, 1.0]),
            Err(Error::Improper { param: "a" })
        );
        assert_eq!(
            Iir::<f64, 2>::from_coefficients([f64::NAN, 0.0], [1.0, 0.0]),
            Err(Error::NonFinite { param: "b" })
        );
        assert_eq!(
            Iir::<f64, 2>::from_coefficients([1.0, 0.0], [1.0, f64::INFINITY]),
            Err(Error::NonFinite { param: "a" })
        );
        // Overflow on normalisation is caught too.
        assert_eq!(
            Iir::<f64, 2>::from_coefficients([1e300, 0.0], [1e-300, 0.0]),
            Err(Error::NonFinite { param: "b" })
        );
    }

    #[test]
    fn try_cast_rejects_overflow() {
        let f = Iir::<f64, 2>::from_coefficients([1e300, 0.0], [1.0, 0.0]).unwrap();
        assert!(f.cast::<f32>().b()[0].is_infinite());
        assert_eq!(f.try_cast::<f32>(), Err(Error::NonFinite { param: "b" }));
    }

    #[test]
    fn identity_passes_through() {
        let f = Iir::<f32, 4>::identity();
        let mut s = IirState::default();
        for x in [1.0f32, -2.5, 3.25] {
            assert_eq!(f.process(&mut s, x), x);
        }
        assert_eq!(f.dc_gain(), Some(1.0));
        let one = Iir::<f64, 1>::identity();
        assert_eq!(one.process(&mut IirState::default(), 7.0), 7.0);
    }

    #[test]
    fn integrator_accumulates_and_has_no_dc_gain() {
        let f = integrator();
        let mut s = IirState::default();
        let ys: [f64; 3] = core::array::from_fn(|_| f.process(&mut s, 1.0));
        assert_eq!(ys, [0.5, 1.5, 2.5]);
        assert_eq!(f.dc_gain(), None);
    }

    #[test]
    fn integrator_bumpless_and_hold() {
        let f = integrator();
        let mut s = IirState::default();
        f.bumpless(&mut s, 0.3, 2.0);
        assert_eq!(f.output_with(&s, 0.3), 2.0);
        assert_eq!(f.process(&mut s, 0.3), 2.0);
        // init_steady with zero input holds any output.
        f.init_steady(&mut s, 0.0, -4.0);
        for _ in 0..5 {
            assert_eq!(f.process(&mut s, 0.0), -4.0);
        }
    }

    #[test]
    fn frequency_response_of_a_delay() {
        let f = Iir::<f64, 2>::from_coefficients([0.0, 1.0], [1.0, 0.0]).unwrap();
        // z^-1 at a quarter of the sample rate is -j.
        let h = f.frequency_response(250.0, 1e-3);
        assert!(libm::hypot(h.re, h.im + 1.0) < 1e-15);
    }
}
