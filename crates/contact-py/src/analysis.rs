//! `frequency_response` and `loop_bandwidth_hz`: thin wrappers over `contact_core::analysis`
//! (the discrete closed loops of Figs. 6 and 8, and the force loop of eq. (16)).

use crate::errors::{self, Exc};
use crate::fields::Config;
use crate::filters::float_vector;
use crate::interrupt::interruptible;
use crate::scenario::{config_error, unknown_name, validate, PyScenario};
use contact_core::analysis::{self as core_analysis, ClosedLoop, Loop};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Names accepted as `loop`.
const LOOPS: [&str; 4] = [
    "velocity",
    "acceleration",
    "velocity_with_acceleration",
    "force",
];

/// The closed loop `name` of a scenario that `simulate` would accept: the same validation, so
/// a rig that cannot run (a zero tachometer gain, a vanishing inertia) has no response either.
fn closed(py: Python<'_>, config: &Config, name: &str) -> PyResult<ClosedLoop> {
    let l = Loop::from_name(name).ok_or_else(|| unknown_name(py, "loop", name, &LOOPS))?;
    let sim = validate(config).map_err(|e| config_error(py, config, &e))?;
    core_analysis::closed_loop(&sim, l).map_err(|e| config_error(py, config, &e))
}

/// Default grid: 400 log-spaced points from 0.1 Hz to 0.99 of Nyquist.
fn default_grid(dt: f64) -> Vec<f64> {
    let (lo, hi) = (0.1f64.log10(), (0.99 * 0.5 / dt).log10());
    (0..400)
        .map(|i| 10f64.powf(lo + (hi - lo) * i as f64 / 399.0))
        .collect()
}

/// Phase in degrees, unwrapped along the grid.
fn unwrap_deg(phase_rad: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(phase_rad.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for &p in phase_rad {
        if let Some(q) = prev {
            let d = p - q;
            if d > std::f64::consts::PI {
                offset -= std::f64::consts::TAU;
            } else if d < -std::f64::consts::PI {
                offset += std::f64::consts::TAU;
            }
        }
        prev = Some(p);
        out.push((p + offset).to_degrees());
    }
    out
}

type Bode<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<f64>>,
);

/// The frequency response of a discrete closed loop of `scenario`: `(f_hz, magnitude_db,
/// phase_deg)` (phase unwrapped).
#[pyfunction]
#[pyo3(signature = (scenario, r#loop, f_hz=None))]
pub fn frequency_response<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    r#loop: &str,
    f_hz: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bode<'py>> {
    let config = PyScenario::config_of(scenario)?;
    let cl = closed(py, &config, r#loop)?;
    let f = match f_hz {
        None => default_grid(config.sim.dt),
        Some(obj) => {
            let f = float_vector(obj, "f_hz")?;
            if let Some(bad) = f.iter().find(|x| !x.is_finite() || **x < 0.0) {
                let e = if bad.is_finite() {
                    Exc::Negative
                } else {
                    Exc::NonFinite
                };
                return Err(errors::raise(
                    py,
                    e,
                    format!("f_hz must hold finite frequencies >= 0, got {bad}"),
                    Some("f_hz"),
                    Some(obj.clone().unbind()),
                ));
            }
            f
        }
    };
    // Off the GIL and interruptible: a grid of millions of points takes seconds.
    let stop = AtomicBool::new(false);
    let (mag, phase): (Vec<f64>, Vec<f64>) = interruptible(py, &stop, || {
        f.iter()
            .take_while(|_| !stop.load(Ordering::Relaxed))
            .map(|&x| {
                let h = cl.response(x);
                (20.0 * h.norm().log10(), h.arg())
            })
            .unzip()
    })?;
    Ok((
        f.into_pyarray(py),
        mag.into_pyarray(py),
        unwrap_deg(&phase).into_pyarray(py),
    ))
}

/// The 3-dB bandwidth of a closed loop of `scenario`, Hz (the lowest frequency where the gain
/// falls to 1/sqrt(2) of its DC value), or None if it does not below Nyquist.
#[pyfunction]
#[pyo3(signature = (scenario, r#loop))]
pub fn loop_bandwidth_hz(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    r#loop: &str,
) -> PyResult<Option<f64>> {
    let config = PyScenario::config_of(scenario)?;
    Ok(closed(py, &config, r#loop)?.bandwidth_hz())
}

/// The spectral radius of a discrete closed loop of `scenario` (below 1: stable), or None when
/// the loop has no state.
#[pyfunction]
#[pyo3(signature = (scenario, r#loop))]
pub fn spectral_radius(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    r#loop: &str,
) -> PyResult<Option<f64>> {
    let config = PyScenario::config_of(scenario)?;
    Ok(closed(py, &config, r#loop)?.spectral_radius())
}
