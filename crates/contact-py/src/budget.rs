//! What a run may allocate, and what a recorded run's period must fit. A run keeps its whole
//! trace (one row per tick), so its length is bounded before anything is allocated: a typo such
//! as `duration=1e9` gets a `ConfigError` naming `duration` and the memory it would need, not
//! an abort of the interpreter.

use crate::errors::{self, Exc};
use crate::fields::Config;
use crate::trace::BYTES_PER_TICK;
use contact_core::sim::SimConfig;
use contact_io::human_bytes;
use pyo3::prelude::*;
use pyo3::types::PyFloat;

/// The most memory the traces of one call (`simulate`, or all runs of a traced `sweep`) may
/// hold: contact-io's budget ([`contact_io::MAX_TRACE_BYTES`], 4 GiB), the one the programs'
/// command lines check too.
pub const MAX_TRACE_BYTES: f64 = contact_io::MAX_TRACE_BYTES as f64;

/// Ticks of a run, as a float (no saturation, no overflow for any duration and period).
pub fn ticks(sim: &SimConfig<f64>) -> f64 {
    (sim.duration / sim.dt).round()
}

/// Bytes the trace of one run holds.
pub fn trace_bytes(sim: &SimConfig<f64>) -> f64 {
    ticks(sim) * BYTES_PER_TICK as f64
}

/// Refuses traces of `bytes` in total above [`MAX_TRACE_BYTES`], naming `duration` (of `c`)
/// and what they would need; `runs` is how many runs share the bytes (1 for `simulate`).
pub fn check_traces(py: Python<'_>, c: &Config, bytes: f64, runs: usize) -> PyResult<()> {
    if bytes <= MAX_TRACE_BYTES {
        return Ok(());
    }
    let sim = &c.sim;
    let duration = PyFloat::new(py, sim.duration);
    let what = if runs == 1 {
        format!(
            "a run of {:.3e} ticks (dt = {}) keeps a trace of {}",
            ticks(sim),
            sim.dt,
            human_bytes(bytes)
        )
    } else {
        format!("the traces of {runs} runs need {}", human_bytes(bytes))
    };
    Err(errors::raise(
        py,
        Exc::OutOfRange,
        format!(
            "duration = {}: {what}, above the {} a call may hold; shorten the run, raise dt, \
             or sweep without traces",
            errors::shown(&duration),
            human_bytes(MAX_TRACE_BYTES)
        ),
        Some("duration"),
        Some(duration.into_any().unbind()),
    ))
}

/// Refuses a recorded run whose period is not a representable time span (the recorder paces
/// and stamps by it), naming `dt`.
pub fn check_recording(py: Python<'_>, c: &Config) -> PyResult<()> {
    if std::time::Duration::try_from_secs_f64(c.sim.dt).is_ok() {
        return Ok(());
    }
    let dt = PyFloat::new(py, c.sim.dt);
    Err(errors::raise(
        py,
        Exc::OutOfRange,
        format!(
            "dt = {}: too long a period to record (at most {} s)",
            errors::shown(&dt),
            u64::MAX
        ),
        Some("dt"),
        Some(dt.into_any().unbind()),
    ))
}

/// The `MemoryError` of a trace that passed [`check_traces`] but that this machine (or the
/// process's memory limit) cannot hold.
pub fn out_of_memory(c: &Config, bytes: f64) -> PyErr {
    pyo3::exceptions::PyMemoryError::new_err(format!(
        "duration = {:?}: cannot allocate the {} trace of this run",
        c.sim.duration,
        human_bytes(bytes)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields;
    use contact_core::controller::Feedback;
    use contact_core::scenario::Surface;

    #[test]
    fn bytes_grow_with_the_ticks_without_overflow() {
        let mut sim = fields::preset(Surface::Steel, Feedback::AccelVelocity, false).sim;
        sim.duration = 2.0;
        assert_eq!(ticks(&sim), 2000.0);
        assert_eq!(trace_bytes(&sim), 2000.0 * BYTES_PER_TICK as f64);
        sim.duration = 1e300;
        assert!(trace_bytes(&sim).is_finite() && trace_bytes(&sim) > MAX_TRACE_BYTES);
        sim.duration = 1e9;
        assert!(trace_bytes(&sim) > MAX_TRACE_BYTES);
    }
}
