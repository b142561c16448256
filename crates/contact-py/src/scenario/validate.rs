//! Validation of a scenario before it runs: what contact-core cannot name unambiguously (each
//! law's Tustin design, named by law), the loop built once, then the memory and recording
//! bounds of a run.

use super::error::config_error;
use crate::budget;
use crate::fields::Config;
use crate::filters;
use contact_core::filter::Iir;
use contact_core::sim::{SimConfig, Simulation};
use contact_core::Error;
use pyo3::prelude::*;

/// Checks what contact-core cannot name unambiguously, then builds the loop once.
pub fn validate(c: &Config) -> Result<SimConfig<f64>, Error> {
    let sim = c.sim();
    if !sim.plant.approach_speed.is_finite() {
        return Err(Error::NonFinite {
            param: "plant.approach_speed",
        });
    }
    // Design each law here so a Tustin error names the law, not a bare "num" / "dt".
    let laws = &sim.controller.laws;
    for (law, num, den) in [
        (&laws.g_f, "g_f.num", "g_f.den"),
        (&laws.g_a, "g_a.num", "g_a.den"),
        (&laws.g_v, "g_v.num", "g_v.den"),
        (&laws.g_p, "g_p.num", "g_p.den"),
    ] {
        if sim.dt > 0.0 && sim.dt.is_finite() {
            let prewarp = sim.controller.prewarp_hz;
            Iir::tustin(law, sim.dt, prewarp).map_err(|e| {
                // Coefficients too large for their discrete form: an overflow, named by law.
                if let Error::NonFinite { param: "dt" } | Error::Singular { .. } = e {
                    match filters::overflowing(&law.num, &law.den, sim.dt, prewarp) {
                        Some(0) => return Error::NonFinite { param: num },
                        Some(_) => return Error::NonFinite { param: den },
                        None => {}
                    }
                }
                match e {
                    Error::Singular { .. } => Error::Singular { param: den },
                    Error::Improper { param: "num" } => Error::Improper { param: num },
                    Error::Improper { .. } => Error::Improper { param: den },
                    Error::NonFinite { param: "num" } => Error::NonFinite { param: num },
                    Error::NonFinite { param: "den" } => Error::NonFinite { param: den },
                    Error::OrderTooHigh { param: "num" } => Error::OrderTooHigh { param: num },
                    Error::OrderTooHigh { param: "den" } => Error::OrderTooHigh { param: den },
                    e => e,
                }
            })?;
        }
    }
    Simulation::new(&sim)?;
    Ok(sim)
}

/// [`validate`], then what `simulate` needs beyond a valid loop: a trace that fits
/// [`budget::MAX_TRACE_BYTES`] and, when `recording`, a period the recorder can represent.
/// Errors are Python `ConfigError`s naming the field.
pub fn validate_run(py: Python<'_>, c: &Config, recording: bool) -> PyResult<SimConfig<f64>> {
    let sim = validate(c).map_err(|e| config_error(py, c, &e))?;
    budget::check_traces(py, c, budget::trace_bytes(&sim), 1)?;
    if recording {
        budget::check_recording(py, c)?;
    }
    Ok(sim)
}
