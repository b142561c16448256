//! `simulate`: one closed-loop run in Rust, returned as a [`PyRun`] (see [`crate::result`]).
//! The run is bounded in memory before it starts ([`crate::budget`]) and stops on Ctrl-C
//! ([`crate::interrupt`]).

use crate::budget;
use crate::interrupt::interruptible;
use crate::metrics::metrics_dict;
use crate::result::PyRun;
use crate::scenario::{validate_run, PyScenario};
use crate::trace::Trace;
use contact_core::metrics::Report;
use contact_core::sim::{SimConfig, Simulation};
use pyo3::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Runs a validated configuration into `trace` until it ends or `stop` is set (checked every
/// tick); no Python involved.
pub fn run_until(sim: &SimConfig<f64>, trace: &mut Trace, stop: &AtomicBool) -> Report<f64> {
    let mut s = Simulation::new(sim).expect("validated configuration");
    while !stop.load(Ordering::Relaxed) {
        match s.step() {
            Some(r) => trace.push(&r),
            None => break,
        }
    }
    s.report()
}

/// Runs `scenario` (the GIL released while it runs; Ctrl-C stops it within a few
/// milliseconds); with `record`, also writes an MCAP file.
#[pyfunction]
#[pyo3(signature = (scenario, record=None))]
pub fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    record: Option<std::path::PathBuf>,
) -> PyResult<PyRun> {
    let config = PyScenario::config_of(scenario)?;
    let sim = validate_run(py, &config, record.is_some())?;
    let bytes = budget::trace_bytes(&sim);
    let mut trace = Trace::try_with_capacity(budget::ticks(&sim) as usize)
        .map_err(|_| budget::out_of_memory(&config, bytes))?;
    let report = match record {
        None => {
            let stop = AtomicBool::new(false);
            interruptible(py, &stop, || run_until(&sim, &mut trace, &stop))?
        }
        Some(path) => crate::record::run_recorded(py, &sim, &config, &path, &mut trace)?,
    };
    let m = metrics_dict(py, &report)?;
    PyRun::new(py, trace, m, Some(PyScenario { config }))
}
