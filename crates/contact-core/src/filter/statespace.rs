//! Continuous SISO state-space models and their Tustin images, the state-space route to the
//! same control laws (eqs. (15), (24)) when a realisation is given rather than num/den.

use super::tf::{degree, TransferFunction};
use super::tustin::warped_period;
use crate::error::{check, Error};
use nalgebra::{SMatrix, SVector};
use num_traits::Float;

/// A continuous SISO model `x' = A x + B u`, `y = C x + D u` (f64, design time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateSpace<const N: usize> {
    /// State matrix `A`.
    pub a: SMatrix<f64, N, N>,
    /// Input vector `B`.
    pub b: SVector<f64, N>,
    /// Output row `C`.
    pub c: SMatrix<f64, 1, N>,
    /// Feedthrough `D`.
    pub d: f64,
}

/// A discrete SISO model `x[n+1] = Ad x[n] + Bd u[n]`, `y[n] = Cd x[n] + Dd u[n]` in sample
/// type `T`; the state is a plain `[T; N]` (zeros to start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteStateSpace<T, const N: usize> {
    ad: [[T; N]; N],
    bd: [T; N],
    cd: [T; N],
    dd: T,
}

fn all_finite<const R: usize, const C: usize>(
    param: &'static str,
    m: &SMatrix<f64, R, C>,
) -> Result<(), Error> {
    m.iter()
        .try_for_each(|&x| check::finite(param, x).map(|_| ()))
}

fn conv<T: Float>(x: f64) -> T {
    T::from(x).unwrap_or_else(T::nan)
}

impl<const N: usize> StateSpace<N> {
    /// A model from its matrices; every entry must be finite (errors name `"a"`, `"b"`, `"c"`,
    /// `"d"`).
    pub fn new(
        a: SMatrix<f64, N, N>,
        b: SVector<f64, N>,
        c: SMatrix<f64, 1, N>,
        d: f64,
    ) -> Result<Self, Error> {
        all_finite("a", &a)?;
        all_finite("b", &b)?;
        all_finite("c", &c)?;
        check::finite("d", d)?;
        Ok(Self { a, b, c, d })
    }

    /// The controllable canonical realisation of `tf` (scipy's `tf2ss` form); an order below
    /// `N` leaves the trailing states unused (zero rows and columns).
    ///
    /// # Errors
    /// The checks of [`TransferFunction::new`] (naming `"num"` / `"den"`), and
    /// [`Error::OrderTooHigh`] (`"den"`) when the order exceeds `N`.
    pub fn from_transfer_function<const M: usize>(tf: &TransferFunction<M>) -> Result<Self, Error> {
        let tf = TransferFunction::<M>::new(&tf.num, &tf.den)?;
        let n = degree(&tf.den).ok_or(Error::Improper { param: "den" })?;
        if n > N {
            return Err(Error::OrderTooHigh { param: "den" });
        }
        let lead = tf.den[M - 1 - n];
        let den = |i: usize| tf.den[M - 1 - n + i] / lead; // s^(n - i)
        let num = |i: usize| tf.num[M - 1 - n + i] / lead;
        let d = num(0);
        let mut a = SMatrix::<f64, N, N>::zeros();
        let b = SVector::<f64, N>::from_fn(|i, _| if i == 0 && n > 0 { 1.0 } else { 0.0 });
        let mut c = SMatrix::<f64, 1, N>::zeros();
        for j in 0..n {
            a[(0, j)] = -den(j + 1);
            c[(0, j)] = num(j + 1) - d * den(j + 1);
            if j > 0 {
                a[(j, j - 1)] = 1.0;
            }
        }
        Self::new(a, b, c, d)
    }

    /// The Tustin (bilinear) discretisation, as `scipy.signal.cont2discrete(..., "bilinear")`
    /// (its `gbt` with `alpha = 1/2`), and with `prewarp_hz` as python-control's
    /// `c2d(sys, dt, "tustin", prewarp_frequency = 2 pi prewarp_hz)`. With `T` the (warped)
    /// period and `E = I - A T / 2`:
    /// `Ad = E^-1 (I + A T / 2)`, `Bd = E^-1 B T`, `Cd = C E^-1`, `Dd = D + C Bd / 2`.
    ///
    /// # Errors
    /// `"dt"`: [`Error::NonFinite`] / [`Error::NotPositive`]; `"prewarp_hz"`: the same, or
    /// [`Error::AboveNyquist`]; [`Error::Singular`] (`"dt"`) when `E` is exactly singular (an
    /// eigenvalue of `A` at `2 / T`); [`Error::NonFinite`] (`"dt"`) if a result is not
    /// finite in `T` (a nearly singular `E`, or overflow of the sample type).
    pub fn tustin<T: Float>(
        &self,
        dt: f64,
        prewarp_hz: Option<f64>,
    ) -> Result<DiscreteStateSpace<T, N>, Error> {
        let sys = Self::new(self.a, self.b, self.c, self.d)?;
        let t = warped_period(dt, prewarp_hz)?;
        let eye = SMatrix::<f64, N, N>::identity();
        let e = eye - sys.a * (t / 2.0);
        let singular = Error::Singular { param: "dt" };
        let lu = Lu::new(&e).ok_or(singular)?;
        let ad = lu.solve(&(eye + sys.a * (t / 2.0)));
        let bd = lu.solve(&(sys.b * t));
        let cd = Lu::new(&e.transpose())
            .ok_or(singular)?
            .solve(&sys.c.transpose())
            .transpose();
        let dd = sys.d + 0.5 * (sys.c * bd)[(0, 0)];
        let out: DiscreteStateSpace<T, N> = DiscreteStateSpace {
            ad: core::array::from_fn(|i| core::array::from_fn(|j| conv(ad[(i, j)]))),
            bd: core::array::from_fn(|i| conv(bd[i])),
            cd: core::array::from_fn(|j| conv(cd[(0, j)])),
            dd: conv(dd),
        };
        let finite = out
            .ad
            .iter()
            .flatten()
            .chain(&out.bd)
            .chain(&out.cd)
            .all(|x| x.is_finite());
        if finite && out.dd.is_finite() {
            Ok(out)
        } else {
            Err(Error::NonFinite { param: "dt" })
        }
    }
}

/// LU factors with partial pivoting (as LAPACK's `gesv`, which scipy uses); nalgebra's own LU
/// needs type-level dimension bounds that a generic `const N` cannot satisfy.
struct Lu<const N: usize> {
    lu: SMatrix<f64, N, N>,
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// `None` when a pivot is exactly zero (as LAPACK reports singularity); a nearly
    /// singular `E` shows up as non-finite results, which the caller rejects.
    fn new(m: &SMatrix<f64, N, N>) -> Option<Self> {
        let mut lu = *m;
        let mut perm: [usize; N] = core::array::from_fn(|i| i);
        for k in 0..N {
            let p = (k..N).max_by(|&i, &j| lu[(i, k)].abs().total_cmp(&lu[(j, k)].abs()))?;
            if lu[(p, k)] == 0.0 {
                return None;
            }
            lu.swap_rows(k, p);
            perm.swap(k, p);
            for i in k + 1..N {
                let l = lu[(i, k)] / lu[(k, k)];
                lu[(i, k)] = l;
                for j in k + 1..N {
                    lu[(i, j)] -= l * lu[(k, j)];
                }
            }
        }
        Some(Self { lu, perm })
    }

    /// `X` with `M X = R`, column by column.
    fn solve<const C: usize>(&self, r: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let mut x = SMatrix::<f64, N, C>::from_fn(|i, j| r[(self.perm[i], j)]);
        for col in 0..C {
            for i in 0..N {
                for k in 0..i {
                    x[(i, col)] -= self.lu[(i, k)] * x[(k, col)];
                }
            }
            for i in (0..N).rev() {
                for k in i + 1..N {
                    x[(i, col)] -= self.lu[(i, k)] * x[(k, col)];
                }
                x[(i, col)] /= self.lu[(i, i)];
            }
        }
        x
    }
}

impl<T: Float, const N: usize> DiscreteStateSpace<T, N> {
    /// `Ad`, row-major (`ad()[i][j]` is row `i`, column `j`).
    pub fn ad(&self) -> &[[T; N]; N] {
        &self.ad
    }

    /// `Bd`.
    pub fn bd(&self) -> &[T; N] {
        &self.bd
    }

    /// `Cd`.
    pub fn cd(&self) -> &[T; N] {
        &self.cd
    }

    /// `Dd`.
    pub fn dd(&self) -> T {
        self.dd
    }

    /// One sample: returns `y[n] = Cd x + Dd u` and advances `x <- Ad x + Bd u`. Never fails,
    /// panics or allocates.
    #[inline]
    pub fn process(&self, state: &mut [T; N], u: T) -> T {
        let y = self
            .cd
            .iter()
            .zip(state.iter())
            .fold(self.dd * u, |acc, (&c, &x)| acc + c * x);
        let next: [T; N] = core::array::from_fn(|i| {
            self.ad[i]
                .iter()
                .zip(state.iter())
                .fold(self.bd[i] * u, |acc, (&a, &x)| acc + a * x)
        });
        *state = next;
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix1x2, Matrix2, Vector1, Vector2};

    #[test]
    fn integrator_by_hand() {
        // 1/s: E = 1, Ad = 1, Bd = dt, Cd = 1, Dd = dt/2, so y[n] = sum of trapezoids.
        let ss =
            StateSpace::new(Matrix1::new(0.0), Vector1::new(1.0), Matrix1::new(1.0), 0.0).unwrap();
        let d = ss.tustin::<f64>(0.5, None).unwrap();
        assert_eq!(
            (d.ad()[0][0], d.bd()[0], d.cd()[0], d.dd()),
            (1.0, 0.5, 1.0, 0.25)
        );
        let mut x = [0.0];
        let ys: [f64; 3] = core::array::from_fn(|_| d.process(&mut x, 1.0));
        assert_eq!(ys, [0.25, 0.75, 1.25]);
    }

    #[test]
    fn errors_are_named() {
        let nan = StateSpace::new(
            Matrix1::new(f64::NAN),
            Vector1::new(1.0),
            Matrix1::new(1.0),
            0.0,
        );
        assert_eq!(nan, Err(Error::NonFinite { param: "a" }));
        let dnan = StateSpace::new(
            Matrix1::new(0.0),
            Vector1::new(1.0),
            Matrix1::new(1.0),
            f64::INFINITY,
        );
        assert_eq!(dnan, Err(Error::NonFinite { param: "d" }));
        let ss = StateSpace::new(
            Matrix1::new(2000.0),
            Vector1::new(1.0),
            Matrix1::new(1.0),
            0.0,
        )
        .unwrap();
        assert_eq!(
            ss.tustin::<f64>(1e-3, None),
            Err(Error::Singular { param: "dt" })
        );
        assert_eq!(
            ss.tustin::<f64>(0.0, None),
            Err(Error::NotPositive { param: "dt" })
        );
        assert_eq!(
            ss.tustin::<f32>(1e-3, Some(600.0)),
            Err(Error::AboveNyquist {
                param: "prewarp_hz"
            })
        );
    }

    #[test]
    fn canonical_form_of_a_second_order_lag() {
        // G_a of eq. (24): den s^2 + 249 s + 6570.
        let tf = TransferFunction::<3>::new(&[3.96e6], &[1.0, 249.0, 6570.0]).unwrap();
        let ss = StateSpace::<2>::from_transfer_function(&tf).unwrap();
        assert_eq!(ss.a, Matrix2::new(-249.0, -6570.0, 1.0, 0.0));
        assert_eq!(ss.b, Vector2::new(1.0, 0.0));
        assert_eq!(ss.c, Matrix1x2::new(0.0, 3.96e6));
        assert_eq!(ss.d, 0.0);
        assert_eq!(
            StateSpace::<1>::from_transfer_function(&tf),
            Err(Error::OrderTooHigh { param: "den" })
        );
    }
}
