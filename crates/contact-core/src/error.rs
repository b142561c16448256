//! Construction-time errors. The tick path never returns one: everything is validated when a
//! filter, plant, controller or simulation is built.

use core::fmt;

/// Why a configuration was rejected. Every variant names the offending parameter by its field
/// name (for example `"k_e"` or `"g_f.den"`), so a caller (or the Python layer) can point at it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The value is NaN or infinite.
    NonFinite {
        /// Field name.
        param: &'static str,
    },
    /// The value must be `>= 0`.
    Negative {
        /// Field name.
        param: &'static str,
    },
    /// The value must be `> 0` (a period, a mass, a threshold).
    NotPositive {
        /// Field name.
        param: &'static str,
    },
    /// A transfer function whose numerator order exceeds its denominator order, or whose
    /// leading denominator coefficient is zero.
    Improper {
        /// Field name.
        param: &'static str,
    },
    /// More coefficients than the filter's const-generic order bound can hold.
    OrderTooHigh {
        /// Field name.
        param: &'static str,
    },
    /// A prewarp frequency at or above the Nyquist frequency `1 / (2 dt)`.
    AboveNyquist {
        /// Field name.
        param: &'static str,
    },
    /// A pair of limits that must satisfy `low < high` (or a threshold pair out of order).
    Unordered {
        /// Field name.
        param: &'static str,
    },
    /// A value outside its admissible range (for example a ratio that must lie in `(0, 1)`).
    OutOfRange {
        /// Field name.
        param: &'static str,
    },
    /// The bilinear transform is singular at this sample period (`I - A dt / 2` not invertible,
    /// i.e. a continuous pole at `s = 2 / dt`).
    Singular {
        /// Field name.
        param: &'static str,
    },
}

impl Error {
    /// The name of the parameter that was rejected.
    pub fn param(&self) -> &'static str {
        match *self {
            Error::NonFinite { param }
            | Error::Negative { param }
            | Error::NotPositive { param }
            | Error::Improper { param }
            | Error::OrderTooHigh { param }
            | Error::AboveNyquist { param }
            | Error::Unordered { param }
            | Error::OutOfRange { param }
            | Error::Singular { param } => param,
        }
    }

    /// The same kind of error, naming `param` instead (a caller that knows which field it
    /// passed down, for example `"g_a.num"` for a transfer function's `"num"`).
    pub fn with_param(self, param: &'static str) -> Self {
        match self {
            Error::NonFinite { .. } => Error::NonFinite { param },
            Error::Negative { .. } => Error::Negative { param },
            Error::NotPositive { .. } => Error::NotPositive { param },
            Error::Improper { .. } => Error::Improper { param },
            Error::OrderTooHigh { .. } => Error::OrderTooHigh { param },
            Error::AboveNyquist { .. } => Error::AboveNyquist { param },
            Error::Unordered { .. } => Error::Unordered { param },
            Error::OutOfRange { .. } => Error::OutOfRange { param },
            Error::Singular { .. } => Error::Singular { param },
        }
    }

    /// A short, stable name for the kind of error (used by the Python exception mapping).
    pub fn kind_name(&self) -> &'static str {
        match self {
            Error::NonFinite { .. } => "non_finite",
            Error::Negative { .. } => "negative",
            Error::NotPositive { .. } => "not_positive",
            Error::Improper { .. } => "improper",
            Error::OrderTooHigh { .. } => "order_too_high",
            Error::AboveNyquist { .. } => "above_nyquist",
            Error::Unordered { .. } => "unordered",
            Error::OutOfRange { .. } => "out_of_range",
            Error::Singular { .. } => "singular",
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = self.param();
        match self {
            Error::NonFinite { .. } => write!(f, "`{p}` must be finite"),
            Error::Negative { .. } => write!(f, "`{p}` must not be negative"),
            Error::NotPositive { .. } => write!(f, "`{p}` must be positive"),
            Error::Improper { .. } => write!(
                f,
                "`{p}` is not a proper transfer function (numerator order above denominator order, or zero leading denominator coefficient)"
            ),
            Error::OrderTooHigh { .. } => write!(f, "`{p}` has more coefficients than the filter order allows"),
            Error::AboveNyquist { .. } => write!(f, "`{p}` must be below the Nyquist frequency 1/(2 dt)"),
            Error::Unordered { .. } => write!(f, "`{p}` limits are not ordered (need low < high)"),
            Error::OutOfRange { .. } => write!(f, "`{p}` is out of range"),
            Error::Singular { .. } => write!(f, "`{p}`: the bilinear transform is singular at this sample period"),
        }
    }
}

#[cfg(feature = "std")]
extern crate std;

#[cfg(feature = "std")]
impl std::error::Error for Error {}

/// Checks shared by every constructor: each returns the value or an error naming `param`.
pub(crate) mod check {
    use super::Error;
    use num_traits::Float;

    /// `x` is finite.
    pub fn finite<T: Float>(param: &'static str, x: T) -> Result<T, Error> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(Error::NonFinite { param })
        }
    }

    /// `x` is finite and `>= 0`.
    pub fn non_negative<T: Float>(param: &'static str, x: T) -> Result<T, Error> {
        finite(param, x)?;
        if x < T::zero() {
            Err(Error::Negative { param })
        } else {
            Ok(x)
        }
    }

    /// `x` is finite and `> 0`.
    pub fn positive<T: Float>(param: &'static str, x: T) -> Result<T, Error> {
        finite(param, x)?;
        if x > T::zero() {
            Ok(x)
        } else {
            Err(Error::NotPositive { param })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_name_the_parameter() {
        assert_eq!(
            check::finite("k_e", f64::NAN),
            Err(Error::NonFinite { param: "k_e" })
        );
        assert_eq!(
            check::non_negative("b_e", -1.0),
            Err(Error::Negative { param: "b_e" })
        );
        assert_eq!(
            check::positive("dt", 0.0),
            Err(Error::NotPositive { param: "dt" })
        );
        assert!(check::positive("dt", 1e-3).is_ok());
        assert_eq!(Error::Improper { param: "g_a" }.param(), "g_a");
        assert_eq!(
            Error::Singular { param: "dt" }.with_param("g_f.den"),
            Error::Singular { param: "g_f.den" }
        );
    }
}
