//! `tustin`: the bilinear design of contact-core's filter module for any continuous transfer
//! function up to order 8, returning numpy coefficient arrays.

use crate::bounded;
use crate::errors::{self, Exc};
use contact_core::filter::{Iir, TransferFunction};
use contact_core::Error;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

/// Coefficient bound: order 8.
const M: usize = 9;

/// A 1-D float array from any array-like, or a `DtypeError` / `ShapeError` naming `param`
/// (a `FieldTypeError` for a set or mapping, or a container whose length lies: see
/// [`bounded::ordered`]).
pub fn float_vector(obj: &Bound<'_, PyAny>, param: &str) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let shown = || errors::shown(obj);
    let items = bounded::ordered(obj, param)?;
    let arr = np.call_method1("asarray", (&items,)).map_err(|e| {
        if bounded::passes_through(py, &e) {
            return e;
        }
        errors::raise(
            py,
            Exc::Dtype,
            format!("{param} must be an array of real numbers, got {}", shown()),
            Some(param),
            Some(obj.clone().unbind()),
        )
    })?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(errors::raise(
            py,
            Exc::Dtype,
            format!(
                "{param} must hold real numbers (float or int dtype), got dtype {dtype}: {}",
                shown()
            ),
            Some(param),
            Some(obj.clone().unbind()),
        ));
    }
    let ndim: usize = arr.getattr("ndim")?.extract()?;
    if ndim != 1 {
        let shape = arr.getattr("shape")?.repr()?.to_string();
        return Err(errors::raise(
            py,
            Exc::Shape,
            format!("{param} must be one-dimensional, got shape {shape}"),
            Some(param),
            Some(obj.clone().unbind()),
        ));
    }
    arr.call_method1("astype", ("float64",))?
        .extract::<Vec<f64>>()
}

fn named(e: Error, num: &'static str, den: &'static str) -> Error {
    match e {
        Error::NonFinite { param: "num" } => Error::NonFinite { param: num },
        Error::NonFinite { param: "den" } => Error::NonFinite { param: den },
        Error::Improper { param: "num" } => Error::Improper { param: num },
        Error::Improper { param: "den" } => Error::Improper { param: den },
        Error::OrderTooHigh { param: "num" } => Error::OrderTooHigh { param: num },
        Error::OrderTooHigh { param: "den" } => Error::OrderTooHigh { param: den },
        e => e,
    }
}

/// Which polynomial's bilinear expansion overflows f64 at this period: `Some(0)` for the
/// numerator, `Some(1)` for the denominator, `None` if neither does. Tustin maps `s^k` to
/// `c^k (1 - q)^k (1 + q)^(n - k)` with `c = 2 / dt` (prewarped: `2 pi f / tan(pi f dt)`),
/// whose coefficients are at most `c^k 2^n`, so a coefficient of order `k` contributes at most
/// `|p_k| c^k 2^n`; a sum that is not finite is an overflow of that polynomial, not of `dt`.
pub fn overflowing(num: &[f64], den: &[f64], dt: f64, prewarp_hz: Option<f64>) -> Option<usize> {
    let c = match prewarp_hz {
        Some(f) => std::f64::consts::TAU * f / (std::f64::consts::PI * f * dt).tan(),
        None => 2.0 / dt,
    };
    let n = den.len().max(num.len()).saturating_sub(1);
    let bound = |p: &[f64]| -> f64 {
        p.iter()
            .rev()
            .enumerate()
            .map(|(k, x)| x.abs() * c.powi(k as i32) * 2f64.powi(n as i32))
            .sum()
    };
    if !c.is_finite() || c <= 0.0 {
        return None;
    }
    if !bound(num).is_finite() {
        Some(0)
    } else if !bound(den).is_finite() {
        Some(1)
    } else {
        None
    }
}

/// `(b, a)` coefficient arrays.
type Coefficients<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Tustin (bilinear) discretisation of `num(s)/den(s)` (descending powers of s) at period `dt`,
/// optionally prewarped at `prewarp_hz`; returns `(b, a)` in powers of z^-1 with `a[0] == 1`.
#[pyfunction]
#[pyo3(signature = (num, den, dt, prewarp_hz=None))]
pub fn tustin<'py>(
    py: Python<'py>,
    num: &Bound<'py, PyAny>,
    den: &Bound<'py, PyAny>,
    dt: &Bound<'py, PyAny>,
    prewarp_hz: Option<&Bound<'py, PyAny>>,
) -> PyResult<Coefficients<'py>> {
    // Real numbers as a Scenario's fields take them: a complex one (numpy's too) is refused.
    let real = |obj: &Bound<'py, PyAny>, name: &str| -> PyResult<f64> {
        crate::scenario::number(obj)?.ok_or_else(|| {
            errors::raise(
                py,
                Exc::FieldType,
                format!("{name} must be a real number, got {}", errors::shown(obj)),
                Some(name),
                Some(obj.clone().unbind()),
            )
        })
    };
    let dt = real(dt, "dt")?;
    let prewarp_hz = match prewarp_hz.filter(|p| !p.is_none()) {
        Some(p) => Some(real(p, "prewarp_hz")?),
        None => None,
    };
    let n = float_vector(num, "num")?;
    let d = float_vector(den, "den")?;
    let value_of = |e: &Error| -> Option<Py<PyAny>> {
        match e.param() {
            "num" => Some(num.clone().unbind()),
            "den" => Some(den.clone().unbind()),
            "dt" => dt.into_pyobject(py).ok().map(|x| x.into_any().unbind()),
            "prewarp_hz" => prewarp_hz
                .into_pyobject(py)
                .ok()
                .map(|x| x.into_any().unbind()),
            _ => None,
        }
    };
    let tf = TransferFunction::<M>::named("num", "den", &n, &d)
        .map_err(|e| named(e, "num", "den"))
        .map_err(|e| errors::core(py, &e, value_of(&e)))?;
    let f = Iir::<f64, M>::tustin(&tf, dt, prewarp_hz).map_err(|e| {
        // A finite period with coefficients whose discrete form overflows: name them.
        let which = match e {
            // Finite coefficients whose discrete image overflows (contact-core may name the
            // polynomial or the period): say so.
            Error::NonFinite {
                param: "dt" | "num" | "den",
            }
            | Error::Singular { param: "dt" }
                if dt.is_finite() && n.iter().chain(&d).all(|x| x.is_finite()) =>
            {
                overflowing(&n, &d, dt, prewarp_hz)
            }
            _ => None,
        };
        match which {
            Some(k) => {
                let (param, obj) = if k == 0 { ("num", num) } else { ("den", den) };
                errors::raise(
                    py,
                    Exc::NonFinite,
                    format!(
                        "{param} = {}: the Tustin coefficients at dt = {dt} overflow",
                        errors::shown(obj)
                    ),
                    Some(param),
                    Some(obj.clone().unbind()),
                )
            }
            None => errors::core(py, &e, value_of(&e)),
        }
    })?;
    let order = tf.order();
    Ok((
        f.b()[..=order].to_vec().into_pyarray(py),
        f.a()[..=order].to_vec().into_pyarray(py),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_is_traced_to_the_polynomial_that_overflows() {
        assert_eq!(
            overflowing(&[1e308, 1e308], &[1.0, 1e308], 1e-3, None),
            Some(0)
        );
        assert_eq!(overflowing(&[1.0], &[1e308, 1.0], 1e-3, None), Some(1));
        assert_eq!(overflowing(&[48.0], &[1.0, 0.0], 1e-3, None), None);
        assert_eq!(
            overflowing(&[3.96e6], &[1.0, 249.0, 6570.0], 1e-3, Some(100.0)),
            None
        );
        // At a longer period the same coefficients fit.
        assert_eq!(overflowing(&[1e300, 1.0], &[1.0, 1.0], 1e-3, None), None);
        assert_eq!(
            overflowing(&[1e300, 1.0], &[1.0, 1.0], 1e-300, None),
            Some(0)
        );
    }
}
