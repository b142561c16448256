//! MCAP recording and read-back through contact-io's recorder and reader.

use crate::errors::{self, Exc};
use crate::fields::{preset, Config, Model, FIELDS};
use crate::interrupt::interruptible;
use crate::metrics::metrics_dict;
use crate::result::PyRun;
use crate::scenario::{same_value, set_value, PyScenario};
use crate::trace::Trace;
use contact_core::controller::{Feedback, Mode, ModeEvent};
use contact_core::metrics::{Metrics, MetricsConfig, Report, Sample};
use contact_core::scenario::Surface;
use contact_core::sim::SimConfig;
use contact_io::recorder::{self, RecorderOptions};
use contact_io::{IoError, RunSummary, Runner, RunnerConfig, SimRig};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

fn recording_error(py: Python<'_>, path: &Path, e: &dyn std::fmt::Display) -> PyErr {
    recording_error_at(py, path, e, "record")
}

/// A `RecordingError` for `path` naming `field` (the argument or recorded field at fault).
fn recording_error_at(
    py: Python<'_>,
    path: &Path,
    e: &dyn std::fmt::Display,
    field: &str,
) -> PyErr {
    let shown = pyo3::types::PyString::new(py, &path.to_string_lossy())
        .into_any()
        .unbind();
    errors::raise(
        py,
        Exc::Recording,
        format!("{e} ({})", path.display()),
        Some(field),
        Some(shown),
    )
}

/// Runs a validated `sim` through contact-io's runner (unpaced), recording to `path` and
/// appending every tick to `trace`; the GIL is released while it runs, and Ctrl-C stops the
/// run (the recording is closed before the exception propagates).
pub fn run_recorded(
    py: Python<'_>,
    sim: &SimConfig<f64>,
    scenario: &Config,
    path: &Path,
    trace: &mut Trace,
) -> PyResult<Report<f64>> {
    // One flag for the runner and for Ctrl-C.
    let stop = Arc::new(AtomicBool::new(false));
    let runner_stop = Arc::clone(&stop);
    let run = move || -> Result<(RunSummary, Option<ModeEvent>), IoError> {
        let mut rig = SimRig::new(sim)?;
        let mut controller = contact_io::controller_for(sim)?;
        // The whole run, as `simulate` without a recording gives it: a controller fault is part
        // of the run (zero torque to the end), not a reason to stop recording it.
        let config = RunnerConfig {
            stop_on_controller_fault: false,
            ..RunnerConfig::from_sim(sim)
        };
        let runner = Runner::new(config)?.with_stop(runner_stop);
        let recorder = RecorderOptions::new(contact_io::config_json(sim))
            .run_metadata(recorder::run_metadata(
                sim.dt,
                &[(CONTACT_MODELS, contact_models(scenario))],
            ))
            .create(path)?;
        let summary =
            runner.run_simulated(&mut rig, &mut controller, Some(recorder), |r| trace.push(r))?;
        Ok((summary, controller.fault()))
    };
    let (summary, fault) = interruptible(py, &stop, run)?.map_err(|e| match &e {
        IoError::Config(c) => errors::core(py, c, None),
        _ => recording_error(py, path, &e),
    })?;
    // Names the error and how much of the run reached the file.
    if let Some(Err(e)) = summary.recording.as_ref().map(|r| r.check()) {
        return Err(recording_error(py, path, &e));
    }
    // As `Simulation::report`: a faulted run's verdict is the fault.
    Ok(match fault {
        Some(e) => summary.report.with_fault(e.tick as f64 * sim.dt),
        None => summary.report,
    })
}

/// Reads an MCAP recording (written by `simulate(..., record=path)` or by contact-io's runner)
/// back into a `Run`. Its metrics are recomputed from the recorded ticks (energy terms are not
/// recorded, so they are None); `info` holds the configuration JSON, whether the file was
/// complete and how many records a clock-paced run dropped (`dropped_records`). A file cut
/// short or damaged reads up to its first damaged chunk (`info["damage"]` says where); a file
/// that is not a recording raises `RecordingError`. `scenario` is rebuilt from the recorded
/// configuration: `simulate(read_run(p).scenario)` replays the recording bit for bit; a
/// configuration with missing or unknown fields raises `RecordingError` naming them.
#[pyfunction]
pub fn read_run(py: Python<'_>, path: PathBuf) -> PyResult<PyRun> {
    let rec = py
        .detach(|| contact_io::read_run(&path))
        .map_err(|e| recording_error(py, &path, &e))?;
    let scenario = replay_scenario(py, &path, rec.config_json.as_deref(), &rec.metadata)?;
    let dt = rec
        .metadata
        .get("dt")
        .and_then(|s| s.parse::<f64>().ok())
        .or_else(|| (rec.ticks.len() > 1).then(|| rec.ticks[1].t - rec.ticks[0].t))
        .unwrap_or(1e-3);
    let f_d = rec.ticks.first().map_or(1.0, |r| r.force_desired);
    let report = py.detach(|| {
        let mut trace = Trace::with_capacity(rec.ticks.len());
        let mut m = Metrics::new(MetricsConfig::new(f_d, dt)).ok();
        // A run that faulted reads back with the fault verdict, as it was reported when run.
        let fault_at = rec
            .ticks
            .iter()
            .find(|r| r.output.mode == Mode::Fault)
            .map(|r| r.t);
        for r in &rec.ticks {
            trace.push(r);
            if let Some(m) = m.as_mut() {
                let in_contact = if rec.has_truth {
                    r.truth.in_contact
                } else {
                    r.output.mode.in_contact()
                };
                m.update(&Sample {
                    t: r.t,
                    force: r.measurement.force,
                    force_desired: r.force_desired,
                    in_contact,
                    energy: None,
                });
            }
        }
        let report = m.map(|m| match fault_at {
            Some(t) => m.report().with_fault(t),
            None => m.report(),
        });
        (trace, report)
    });
    let (mut trace, report) = report;
    // The reader merges events back into the ticks; keep the recorded list as the source.
    trace.events = rec.events.iter().map(|e| (e.event, e.t)).collect();
    let metrics = match report {
        Some(r) => metrics_dict(py, &r)?,
        None => PyDict::new(py),
    };
    let info = PyDict::new(py);
    info.set_item("path", path.to_string_lossy())?;
    info.set_item("config_json", rec.config_json.as_deref())?;
    info.set_item("complete", rec.complete)?;
    info.set_item("dropped_records", rec.dropped_records)?;
    info.set_item("damage", rec.damage.as_deref())?;
    info.set_item("has_truth", rec.has_truth)?;
    let meta = PyDict::new(py);
    for (k, v) in &rec.metadata {
        meta.set_item(k, v)?;
    }
    info.set_item("metadata", meta)?;
    let mut run = PyRun::new(py, trace, metrics, Some(scenario))?;
    run.info = info.unbind();
    Ok(run)
}

/// Run metadata key of both contact models' parameters, so a replayed `Scenario` keeps the
/// one that was not selected too (it is not part of the run's configuration).
pub(crate) const CONTACT_MODELS: &str = "scenario_contact_models";

pub(crate) fn contact_models(c: &Config) -> String {
    let n = contact_io::recorder::schema::number_value;
    serde_json::json!({
        "kelvin_voigt": {"k_e": n(c.kv.0), "b_e": n(c.kv.1)},
        "hunt_crossley": {"k": n(c.hc.0), "lambda": n(c.hc.1), "n": n(c.hc.2)},
    })
    .to_string()
}

/// Sets the parameters of the model `c` does not select from [`contact_models`]' text, when it
/// is well formed (the selected model's are the ones that ran, and stay).
fn restore_unselected_model(text: &str, c: &mut Config) -> Option<()> {
    let v: serde_json::Value = serde_json::from_str(text).ok()?;
    let n = |m: &str, k: &str| contact_io::recorder::schema::parse_number(v.get(m)?.get(k)?);
    match c.model {
        Model::KelvinVoigt => {
            c.hc = (
                n("hunt_crossley", "k")?,
                n("hunt_crossley", "lambda")?,
                n("hunt_crossley", "n")?,
            );
        }
        Model::HuntCrossley => c.kv = (n("kelvin_voigt", "k_e")?, n("kelvin_voigt", "b_e")?),
    }
    Some(())
}

/// The `Scenario` of a recording's configuration: `simulate` of it replays the recorded run bit
/// for bit. The parameters of the contact model that is not selected are not part of a run;
/// `simulate` records them in the run metadata, and recordings without them (contact-io's
/// runner) give the defaults. A configuration with missing, unknown or
/// malformed fields raises `RecordingError` naming them.
fn replay_scenario(
    py: Python<'_>,
    path: &Path,
    json: Option<&str>,
    metadata: &std::collections::BTreeMap<String, String>,
) -> PyResult<PyScenario> {
    let Some(json) = json else {
        return Err(recording_error(py, path, &"no recorded configuration"));
    };
    let sim = contact_io::config::from_json(json).map_err(|e| {
        let field = e
            .missing
            .iter()
            .chain(&e.unknown)
            .chain(e.invalid.iter().map(|(p, _)| p))
            .next()
            .cloned();
        recording_error_at(py, path, &e, field.as_deref().unwrap_or("config_json"))
    })?;
    let mut config = Config::from_sim(sim);
    if let Some(text) = metadata.get(CONTACT_MODELS) {
        restore_unselected_model(text, &mut config);
    }
    settable(py, &config).map_err(|(field, e)| {
        let why = format!("the recorded configuration holds a value a Scenario refuses: {e}");
        recording_error_at(py, path, &why, field)
    })?;
    Ok(PyScenario { config })
}

/// Checks that every field of `c` can be set as unpickling sets it (`Scenario.from_dict` of
/// `to_dict`: each value through its field's setter, in table order, from the preset), so a
/// recorded value a `Scenario` refuses (`substeps` above its bound, a name it does not know)
/// is refused when the file is read, naming the field, not when the `Scenario` is unpickled.
fn settable(py: Python<'_>, c: &Config) -> Result<(), (&'static str, String)> {
    let mut fresh = preset(Surface::Steel, Feedback::AccelVelocity, false);
    for f in FIELDS {
        let v = (f.get)(c);
        if let Err(e) = set_value(py, &mut fresh, f, v) {
            return Err((f.name, e.value(py).to_string()));
        }
    }
    match FIELDS
        .iter()
        .find(|f| !same_value(&(f.get)(c), &(f.get)(&fresh)))
    {
        Some(f) => Err((
            f.name,
            format!("{} does not read back as it was recorded", f.name),
        )),
        None => Ok(()),
    }
}
