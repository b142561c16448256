//! `simulate`: one closed-loop run in Rust, returned as a [`PyRun`] (see [`crate::trace`]).

use crate::scenario::{config_error, validate, PyScenario};
// Re-exported for the sweep, which builds the same results.
pub use crate::trace::{
    metrics, metrics_dict, verdict_code, Metric, PyRun, Trace, METRICS, VERDICTS,
};
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, Simulation};
use pyo3::prelude::*;

/// Runs a validated configuration to the end; no Python involved (call it without the GIL).
pub fn run_traced(sim: &SimConfig<f64>) -> (Trace, Report<f64>) {
    let mut s = Simulation::new(sim).expect("validated configuration");
    let mut trace = Trace::with_capacity(s.ticks() as usize);
    let report = s.run(|r| trace.push(r));
    (trace, report)
}

/// Runs a validated configuration and keeps only the metrics.
pub fn run_metrics(sim: &SimConfig<f64>) -> Report<f64> {
    let mut s = Simulation::new(sim).expect("validated configuration");
    s.run(|_| ())
}

/// Runs `scenario` (the GIL released while it runs); with `record`, also writes an MCAP file.
#[pyfunction]
#[pyo3(signature = (scenario, record=None))]
pub fn simulate(
    py: Python<'_>,
    scenario: &PyScenario,
    record: Option<std::path::PathBuf>,
) -> PyResult<PyRun> {
    let sim = validate(&scenario.config).map_err(|e| config_error(py, &scenario.config, &e))?;
    let (trace, report) = match record {
        None => py.detach(|| run_traced(&sim)),
        Some(path) => crate::record::run_recorded(py, &sim, &path)?,
    };
    let m = metrics_dict(py, &report)?;
    PyRun::new(py, trace, m, Some(scenario.clone()))
}
