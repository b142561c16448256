//! MCAP recording and read-back through contact-io's recorder.

use crate::errors::{self, Exc};
use crate::run::Trace;
use contact_core::metrics::Report;
use contact_core::sim::SimConfig;
use pyo3::prelude::*;
use std::path::Path;

/// Runs `sim` and records it to `path`.
pub fn run_recorded(
    py: Python<'_>,
    _sim: &SimConfig<f64>,
    path: &Path,
) -> PyResult<(Trace, Report<f64>)> {
    Err(errors::raise(
        py,
        Exc::Recording,
        format!(
            "cannot record to {}: the contact-io recorder is not available in this build",
            path.display()
        ),
        None,
        None,
    ))
}

/// Reads an MCAP recording written by `simulate(..., record=path)` back into a `Run`.
#[pyfunction]
pub fn read_run(py: Python<'_>, path: std::path::PathBuf) -> PyResult<crate::run::PyRun> {
    Err(errors::raise(
        py,
        Exc::Recording,
        format!(
            "cannot read {}: the contact-io reader is not available in this build",
            path.display()
        ),
        None,
        None,
    ))
}
