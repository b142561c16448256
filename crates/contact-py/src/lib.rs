//! The Python extension `contact_rs._contact_rs` (pyo3): thin wrappers over contact-core (and
//! contact-io for recording). The public package is `python/contact_rs`, which re-exports this
//! module; `_contact_rs.pyi` documents it.

mod analysis;
mod bounded;
mod budget;
mod controller;
mod controllers;
mod errors;
mod external;
mod fields;
mod filters;
mod interrupt;
mod metrics;
mod plant;
mod record;
mod result;
mod run;
mod scenario;
mod sensors;
mod sweep;
mod trace;

use pyo3::prelude::*;

/// Contact-transition force control after Xu, Han and Tso (2000), in Rust.
#[pymodule]
fn _contact_rs(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    scenario::register(m)?;
    controller::register(m)?;
    m.add_class::<controllers::PyControllers>()?;
    m.add_class::<plant::PyMeasurement>()?;
    m.add_class::<plant::PyTruth>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<sensors::PySensors>()?;
    m.add_class::<result::PyRun>()?;
    m.add_class::<sweep::PySweepResult>()?;
    m.add_function(wrap_pyfunction!(run::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::check_grid, m)?)?;
    m.add_function(wrap_pyfunction!(filters::tustin, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::frequency_response, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::loop_bandwidth_hz, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::spectral_radius, m)?)?;
    m.add_function(wrap_pyfunction!(record::read_run, m)?)?;
    m.add_function(wrap_pyfunction!(external::external_run, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("VERDICTS", metrics::VERDICTS.to_vec())?;
    Ok(())
}
