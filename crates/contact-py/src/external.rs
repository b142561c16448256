//! `external_run`: the `Run` of a loop stepped outside Rust (another simulator such as MuJoCo,
//! stepped from Python, with `Sensors` measuring it and `Controller` commanding). The ticks the
//! loop saw (its measurements, its plant's true state and the commands it applied) are replayed
//! through contact-io's runner with the scenario's own controller, so the run gets the metrics,
//! the events, the trace and, on request, the MCAP recording that `simulate` gives a run of the
//! built-in plant, from the same code. The replayed controller must command what the loop
//! applied, bit for bit: a loop whose commands came from another controller is refused.

use crate::errors::{self, Exc};
use crate::metrics::metrics_dict;
use crate::result::PyRun;
use crate::scenario::{validate_run, PyScenario};
use crate::trace::Trace;
use contact_core::controller::Measurement;
use contact_core::sim::{Pulse, SimConfig, Truth};
use contact_io::hal::{ErrorType, Rig};
use contact_io::recorder::{self, RecorderOptions};
use contact_io::sim::Simulated;
use contact_io::{IoError, Runner, RunnerConfig};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::convert::Infallible;
use std::path::{Path, PathBuf};

/// The float channels a loop hands over, one value per tick, in [`Ticks`] order.
pub const CHANNELS: [&str; 11] = [
    "position",
    "velocity",
    "acceleration",
    "force",
    "command",
    "theta",
    "omega",
    "alpha",
    "x",
    "f_e",
    "tau_a",
];

/// One loop's ticks, borrowed from its arrays.
struct Ticks<'a> {
    /// [`CHANNELS`], each `n` long.
    f: [&'a [f64]; 11],
    in_contact: &'a [bool],
}

/// The loop's ticks as a backend of contact-io's runner: each tick reads what the loop's
/// sensors read and knows what its plant's true state was; `write` checks the replayed
/// command against the one the loop applied.
struct Replay<'a> {
    ticks: Ticks<'a>,
    dt: f64,
    disturbance: Option<Pulse<f64>>,
    tick: usize,
    /// The first tick whose replayed command differs from the loop's, with both commands.
    mismatch: Option<(usize, f64, f64)>,
}

impl ErrorType for Replay<'_> {
    type Error = Infallible;
}

impl Replay<'_> {
    fn at(&self, channel: usize) -> f64 {
        self.ticks.f[channel].get(self.tick).copied().unwrap_or(0.0)
    }
}

impl Rig for Replay<'_> {
    fn read(&mut self) -> Result<Measurement<f64>, Infallible> {
        Ok(Measurement {
            position: self.at(0),
            velocity: self.at(1),
            acceleration: self.at(2),
            force: self.at(3),
        })
    }

    fn write(&mut self, command: f64) -> Result<(), Infallible> {
        let applied = self.at(4);
        if self.mismatch.is_none() && command.to_bits() != applied.to_bits() {
            self.mismatch = Some((self.tick, command, applied));
        }
        self.tick += 1;
        Ok(())
    }

    fn stop(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// The loop's plant is simulated: its true state is known (its energy terms are not).
impl Simulated for Replay<'_> {
    fn disturbance(&self) -> f64 {
        // The time as `simulate` computes it, so a pulse covers the same ticks.
        let t = self.tick as f64 * self.dt;
        self.disturbance.map_or(0.0, |p| p.at(t))
    }

    fn truth(&self) -> Truth<f64> {
        Truth {
            theta: self.at(5),
            omega: self.at(6),
            alpha: self.at(7),
            x: self.at(8),
            f_e: self.at(9),
            tau_a: self.at(10),
            in_contact: self
                .ticks
                .in_contact
                .get(self.tick)
                .copied()
                .unwrap_or(false),
        }
    }
}

fn array_error(py: Python<'_>, e: Exc, name: &str, message: String) -> PyErr {
    errors::raise(py, e, message, Some(name), None)
}

/// The channel `name` of `ticks` as a read-only float64 array of `n` values.
fn channel<'py>(
    py: Python<'py>,
    ticks: &Bound<'py, PyDict>,
    name: &str,
    n: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let Some(obj) = ticks.get_item(name)? else {
        return Err(array_error(
            py,
            Exc::Shape,
            name,
            format!("ticks has no {name:?}: it needs {CHANNELS:?} and \"in_contact\""),
        ));
    };
    let len = obj.len().unwrap_or(usize::MAX);
    if len != n {
        return Err(array_error(
            py,
            Exc::Shape,
            name,
            format!("ticks[{name:?}] has {len} values, the scenario runs {n} ticks"),
        ));
    }
    Ok(obj)
}

fn floats<'py>(
    py: Python<'py>,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<PyReadonlyArray1<'py, f64>> {
    let a = obj.cast::<PyArray1<f64>>().map_err(|_| {
        array_error(
            py,
            Exc::Dtype,
            name,
            format!("ticks[{name:?}] must be a 1-D float64 numpy array"),
        )
    })?;
    Ok(a.readonly())
}

/// Runs the replay through the runner (unpaced, the whole run even after a controller fault,
/// as `simulate`), recording to `path` when given; every tick goes to `trace`.
fn replay(
    sim: &SimConfig<f64>,
    rig: &mut Replay<'_>,
    record: Option<(&Path, &str, String)>,
    trace: &mut Trace,
) -> Result<
    (
        contact_io::RunSummary,
        Option<contact_core::controller::ModeEvent>,
    ),
    IoError,
> {
    let mut controller = contact_io::controller_for(sim)?;
    let config = RunnerConfig {
        stop_on_controller_fault: false,
        ..RunnerConfig::from_sim(sim)
    };
    let runner = Runner::new(config)?;
    let recorder = match record {
        None => None,
        Some((path, plant, models)) => Some(
            RecorderOptions::new(contact_io::config_json(sim))
                .run_metadata(recorder::run_metadata(
                    sim.dt,
                    &[
                        ("plant", plant.to_string()),
                        (crate::record::CONTACT_MODELS, models),
                    ],
                ))
                .create(path)?,
        ),
    };
    let summary = runner.run_simulated(rig, &mut controller, recorder, |r| trace.push(r))?;
    Ok((summary, controller.fault()))
}

/// The `Run` of a loop stepped outside Rust. `ticks` maps each of `position`, `velocity`,
/// `acceleration`, `force` (what the sensors read, as `Sensors.measure` gives it), `command`
/// (what `Controller.update` returned and the plant applied), `theta`, `omega`, `alpha`, `x`,
/// `f_e`, `tau_a` (the plant's true state at the tick, as `Run` names it) to a float64 array and
/// `in_contact` to a bool array, one value per tick of the scenario. The ticks are replayed
/// through the scenario's controller and contact-io's runner: the metrics, events and trace are
/// `simulate`'s, from the same code (energy terms are None: the loop does not report them), and
/// `record` writes the MCAP file `simulate(..., record=)` writes, with `plant` in its metadata.
/// `info` becomes the run's `info` (with `plant` added). A replayed command that differs from
/// `ticks["command"]` raises `ConfigError` naming the first such tick.
#[pyfunction]
#[pyo3(signature = (scenario, ticks, *, plant, info=None, record=None))]
pub fn external_run(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    ticks: &Bound<'_, PyDict>,
    plant: &str,
    info: Option<&Bound<'_, PyDict>>,
    record: Option<PathBuf>,
) -> PyResult<PyRun> {
    let config = PyScenario::config_of(scenario)?;
    let sim = validate_run(py, &config, record.is_some())?;
    let n = usize::try_from(sim.ticks()).unwrap_or(usize::MAX);
    let objs = CHANNELS
        .iter()
        .map(|name| channel(py, ticks, name, n))
        .collect::<PyResult<Vec<_>>>()?;
    let arrays = CHANNELS
        .iter()
        .zip(&objs)
        .map(|(name, obj)| floats(py, name, obj))
        .collect::<PyResult<Vec<_>>>()?;
    let contact_obj = channel(py, ticks, "in_contact", n)?;
    let contact = contact_obj
        .cast::<PyArray1<bool>>()
        .map_err(|_| {
            array_error(
                py,
                Exc::Dtype,
                "in_contact",
                "ticks[\"in_contact\"] must be a 1-D bool numpy array".into(),
            )
        })?
        .readonly();
    let slices = arrays
        .iter()
        .map(|a| a.as_slice())
        .collect::<Result<Vec<_>, _>>()?;
    let f: [&[f64]; 11] = slices
        .try_into()
        .map_err(|_| pyo3::exceptions::PyRuntimeError::new_err("channel count"))?;
    let mut rig = Replay {
        ticks: Ticks {
            f,
            in_contact: contact.as_slice()?,
        },
        dt: sim.dt,
        disturbance: sim.disturbance,
        tick: 0,
        mismatch: None,
    };
    let mut trace = Trace::try_with_capacity(n).map_err(|_| {
        pyo3::exceptions::PyMemoryError::new_err(format!("no room for a trace of {n} ticks"))
    })?;
    let models = crate::record::contact_models(&config);
    let path = record.as_deref();
    let result = py.detach(|| replay(&sim, &mut rig, path.map(|p| (p, plant, models)), &mut trace));
    let recording_error = |e: &dyn std::fmt::Display| {
        let p = path.map(|p| p.display().to_string()).unwrap_or_default();
        let shown = PyString::new(py, &p).into_any().unbind();
        errors::raise(
            py,
            Exc::Recording,
            format!("{e} ({p})"),
            Some("record"),
            Some(shown),
        )
    };
    let (summary, fault) = result.map_err(|e| match &e {
        IoError::Config(c) => errors::core(py, c, None),
        _ => recording_error(&e),
    })?;
    // Names the error and how much of the run reached the file.
    if let Some(Err(e)) = summary.recording.as_ref().map(|r| r.check()) {
        return Err(recording_error(&e));
    }
    if let Some((tick, replayed, applied)) = rig.mismatch {
        return Err(errors::raise(
            py,
            Exc::Config,
            format!(
                "ticks[\"command\"][{tick}] = {applied:?}, but the scenario's controller commands \
                 {replayed:?} on these measurements: the commands must come from \
                 contact_rs.Controller(scenario)"
            ),
            Some("command"),
            None,
        ));
    }
    // As `Simulation::report`: a faulted run's verdict is the fault.
    let report = match fault {
        Some(e) => summary.report.with_fault(e.tick as f64 * sim.dt),
        None => summary.report,
    };
    let metrics = metrics_dict(py, &report)?;
    let mut run = PyRun::new(py, trace, metrics, Some(PyScenario { config }))?;
    let out = PyDict::new(py);
    if let Some(info) = info {
        out.update(info.as_mapping())?;
    }
    out.set_item("plant", plant)?;
    if let Some(p) = path {
        out.set_item("path", p.to_string_lossy())?;
    }
    run.info = out.unbind();
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_channels_are_the_truth_and_measurement_fields() {
        // Replay reads channels by position: the order is part of the contract.
        assert_eq!(
            CHANNELS[..5],
            ["position", "velocity", "acceleration", "force", "command"]
        );
        assert_eq!(
            CHANNELS[5..],
            ["theta", "omega", "alpha", "x", "f_e", "tau_a"]
        );
    }
}
