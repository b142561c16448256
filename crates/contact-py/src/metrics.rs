//! The figures of merit of a run as Python sees them: the verdict names and codes, the metric
//! columns in order ([`METRICS`]) and a report as a dict. Shared by `simulate`, `read_run` and
//! the sweep's columns.

use contact_core::metrics::{Report, Verdict};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Stable name of a verdict.
pub fn verdict_name(v: Verdict) -> &'static str {
    v.name()
}

/// Numeric code of a verdict (the index in [`VERDICTS`]).
pub fn verdict_code(v: Verdict) -> u8 {
    match v {
        Verdict::NoContact => 0,
        Verdict::Settled => 1,
        Verdict::SustainedOscillation => 2,
        Verdict::Diverging => 3,
        Verdict::Fault => 4,
    }
}

/// Verdict names by code.
pub const VERDICTS: [&str; 5] = [
    "no_contact",
    "settled",
    "sustained_oscillation",
    "diverging",
    "fault",
];

/// One metric of a report.
#[derive(Clone, Copy, Debug)]
pub enum Metric {
    /// A figure, `None` when undefined.
    F(Option<f64>),
    /// A count.
    U(u64),
    /// A count that may be unknown (`None`): the plant's own contact counts, which a record
    /// of samples alone does not have.
    N(Option<u64>),
    /// The verdict.
    V(Verdict),
}

/// How many metrics a report has ([`METRICS`]).
pub const N_METRICS: usize = 21;

/// Names of the metrics, in column order (energy terms flattened with an `energy_` prefix).
/// `bounces` and `time_out_of_contact` are what the 1 kHz samples see; `truth_bounces` and
/// `truth_time_out_of_contact` are counted on the plant's own contact state between samples
/// (`contact_core::metrics::Report::truth_bounces`), `None` for a run read back from a
/// recording.
pub const METRICS: [&str; N_METRICS] = [
    "peak_force",
    "first_contact",
    "bounces",
    "time_out_of_contact",
    "truth_bounces",
    "truth_time_out_of_contact",
    "oscillation_hz",
    "damping_ratio",
    "settling_time",
    "overshoot",
    "steady_state_error",
    "rms_error",
    "verdict",
    "energy_e_i",
    "energy_e_a",
    "energy_e_c",
    "energy_e_r",
    "energy_e_other",
    "energy_closure_error",
    "energy_relative_closure_error",
    "samples",
];

/// The metrics of a report, in [`METRICS`] order.
pub fn metrics(r: &Report<f64>) -> [Metric; N_METRICS] {
    let e = r.energy;
    let en =
        |g: fn(&contact_core::metrics::EnergyBalance<f64>) -> f64| Metric::F(e.as_ref().map(g));
    [
        Metric::F(Some(r.peak_force)),
        Metric::F(r.first_contact),
        Metric::U(u64::from(r.bounces)),
        Metric::F(Some(r.time_out_of_contact)),
        Metric::N(r.truth_bounces.map(u64::from)),
        Metric::F(r.truth_time_out_of_contact),
        Metric::F(r.oscillation_hz),
        Metric::F(r.damping_ratio),
        Metric::F(r.settling_time),
        Metric::F(Some(r.overshoot)),
        Metric::F(r.steady_state_error),
        Metric::F(r.rms_error),
        Metric::V(r.verdict),
        en(|b| b.terms.e_i),
        en(|b| b.terms.e_a),
        en(|b| b.terms.e_c),
        en(|b| b.terms.e_r),
        en(|b| b.terms.e_other),
        en(|b| b.closure_error),
        en(|b| b.relative_closure_error),
        Metric::U(r.samples),
    ]
}

/// The metrics as a Python dict (`None` where undefined, the verdict as its name).
pub fn metrics_dict<'py>(py: Python<'py>, r: &Report<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, m) in METRICS.iter().zip(metrics(r)) {
        match m {
            Metric::F(x) => d.set_item(name, x)?,
            Metric::U(x) => d.set_item(name, x)?,
            Metric::N(x) => d.set_item(name, x)?,
            Metric::V(v) => d.set_item(name, verdict_name(v))?,
        }
    }
    Ok(d)
}
