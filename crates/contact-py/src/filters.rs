//! `tustin`: the bilinear design of contact-core's filter module for any continuous transfer
//! function up to order 8, returning numpy coefficient arrays.

use crate::errors::{self, Exc};
use contact_core::filter::{Iir, TransferFunction};
use contact_core::Error;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

/// Coefficient bound: order 8.
const M: usize = 9;

/// A 1-D float array from any array-like, or a `DtypeError` / `ShapeError` naming `param`.
pub fn float_vector(obj: &Bound<'_, PyAny>, param: &str) -> PyResult<Vec<f64>> {
    let py = obj.py();
    let np = py.import("numpy")?;
    let shown = || obj.repr().map(|r| r.to_string()).unwrap_or_default();
    let arr = np.call_method1("asarray", (obj,)).map_err(|_| {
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
    dt: f64,
    prewarp_hz: Option<f64>,
) -> PyResult<Coefficients<'py>> {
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
    let f = Iir::<f64, M>::tustin(&tf, dt, prewarp_hz)
        .map_err(|e| errors::core(py, &e, value_of(&e)))?;
    let order = tf.order();
    Ok((
        f.b()[..=order].to_vec().into_pyarray(py),
        f.a()[..=order].to_vec().into_pyarray(py),
    ))
}
