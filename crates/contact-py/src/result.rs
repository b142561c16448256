//! The Python `Run` class: the result of a run, whichever way it was made (simulated, or read
//! back from a recording): the per-tick channels as numpy arrays, the metrics and the mode
//! events. `run` (simulate) and `record` (MCAP) both build on it; it depends on neither.

use crate::controller::MODES;
use crate::errors::{self, Exc};
use crate::metrics::{METRICS, VERDICTS};
use crate::scenario::PyScenario;
use crate::trace::{Trace, CHANNELS};
use contact_core::controller::Cause;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt, PyList};

/// The result of one closed-loop run: per-tick numpy arrays (one row per 1 ms control period),
/// the metrics and the mode events.
#[pyclass(module = "contact_rs._contact_rs", name = "Run", frozen)]
pub struct PyRun {
    /// Time of each tick, s.
    #[pyo3(get)]
    t: Py<PyArray1<f64>>,
    /// Sensed force f_f, N.
    #[pyo3(get)]
    force: Py<PyArray1<f64>>,
    /// Desired force f_d(t), N.
    #[pyo3(get)]
    force_desired: Py<PyArray1<f64>>,
    /// Actuator command.
    #[pyo3(get)]
    command: Py<PyArray1<f64>>,
    /// Measured joint angle, rad.
    #[pyo3(get)]
    position: Py<PyArray1<f64>>,
    /// Measured joint velocity (tachometer units).
    #[pyo3(get)]
    velocity: Py<PyArray1<f64>>,
    /// Measured joint acceleration (accelerometer units).
    #[pyo3(get)]
    acceleration: Py<PyArray1<f64>>,
    /// Mode code per tick (0 free, 1 transition, 2 post_contact, 3 fault).
    #[pyo3(get)]
    mode: Py<PyArray1<u8>>,
    /// True reaction force f_e of eq. (2), N.
    #[pyo3(get)]
    f_e: Py<PyArray1<f64>>,
    /// True joint angle, rad.
    #[pyo3(get)]
    theta: Py<PyArray1<f64>>,
    /// True joint velocity, rad/s.
    #[pyo3(get)]
    omega: Py<PyArray1<f64>>,
    /// Force-law term G_f (f_d - f_f).
    #[pyo3(get)]
    u_f: Py<PyArray1<f64>>,
    /// Position-law term (free motion).
    #[pyo3(get)]
    u_p: Py<PyArray1<f64>>,
    /// Velocity-law term.
    #[pyo3(get)]
    u_v: Py<PyArray1<f64>>,
    /// Acceleration-law term.
    #[pyo3(get)]
    u_a: Py<PyArray1<f64>>,
    /// Figures of merit (`contact_core::metrics::Report`).
    #[pyo3(get)]
    metrics: Py<PyDict>,
    /// Mode switches: dicts with tick, t, from, to, cause.
    #[pyo3(get)]
    events: Py<PyList>,
    /// The scenario that produced the run; for `read_run`, rebuilt from the recorded
    /// configuration (`simulate` of it replays the recording bit for bit).
    #[pyo3(get)]
    scenario: Option<Py<PyScenario>>,
    /// Where the run came from: `{}` for `simulate`; for `read_run` the path, the recorded
    /// configuration JSON, `complete` (a whole file whose every CRC checked), `damage` (why
    /// reading stopped early, or None), `has_truth`, and the run metadata.
    #[pyo3(get)]
    pub info: Py<PyDict>,
}

impl PyRun {
    /// The `f64` channels with their names (all of [`CHANNELS`] but `mode`).
    fn float_channels(&self) -> [(&'static str, &Py<PyArray1<f64>>); 14] {
        [
            ("t", &self.t),
            ("force", &self.force),
            ("force_desired", &self.force_desired),
            ("command", &self.command),
            ("position", &self.position),
            ("velocity", &self.velocity),
            ("acceleration", &self.acceleration),
            ("f_e", &self.f_e),
            ("theta", &self.theta),
            ("omega", &self.omega),
            ("u_f", &self.u_f),
            ("u_p", &self.u_p),
            ("u_v", &self.u_v),
            ("u_a", &self.u_a),
        ]
    }

    /// Moves a trace into numpy arrays (no copy of the data, no per-element objects).
    pub fn new(
        py: Python<'_>,
        trace: Trace,
        metrics: Bound<'_, PyDict>,
        scenario: Option<PyScenario>,
    ) -> PyResult<Self> {
        let events = PyList::empty(py);
        for (e, t) in &trace.events {
            let d = PyDict::new(py);
            d.set_item("tick", e.tick)?;
            d.set_item("t", *t)?;
            d.set_item("from", e.from.name())?;
            d.set_item("to", e.to.name())?;
            d.set_item("cause", e.cause.name())?;
            events.append(d)?;
        }
        let a = |v: Vec<f64>| v.into_pyarray(py).unbind();
        Ok(Self {
            t: a(trace.t),
            force: a(trace.force),
            force_desired: a(trace.force_desired),
            command: a(trace.command),
            position: a(trace.position),
            velocity: a(trace.velocity),
            acceleration: a(trace.acceleration),
            mode: trace.mode.into_pyarray(py).unbind(),
            f_e: a(trace.f_e),
            theta: a(trace.theta),
            omega: a(trace.omega),
            u_f: a(trace.u_f),
            u_p: a(trace.u_p),
            u_v: a(trace.u_v),
            u_a: a(trace.u_a),
            metrics: metrics.unbind(),
            events: events.unbind(),
            scenario: scenario.map(|s| Py::new(py, s)).transpose()?,
            info: PyDict::new(py).unbind(),
        })
    }
}

impl PyRun {
    /// The count `name` of the metrics (None when unknown or absent).
    fn count(&self, py: Python<'_>, name: &str) -> PyResult<Option<u64>> {
        match self.metrics.bind(py).get_item(name)? {
            Some(v) if !v.is_none() => Ok(Some(v.extract()?)),
            _ => Ok(None),
        }
    }

    /// The scenario that produced the run, if known.
    pub fn scenario(&self) -> Option<&Py<PyScenario>> {
        self.scenario.as_ref()
    }

    /// The metrics dict.
    pub fn metrics(&self) -> &Py<PyDict> {
        &self.metrics
    }
}

#[pymethods]
impl PyRun {
    /// Force error f_d - f_f, N (the third panel of the paper's figures).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let fd = self.force_desired.bind(py).readonly();
        let f = self.force.bind(py).readonly();
        let v: Vec<f64> = fd
            .as_slice()?
            .iter()
            .zip(f.as_slice()?)
            .map(|(a, b)| a - b)
            .collect();
        Ok(v.into_pyarray(py))
    }

    /// Names of the per-tick array attributes.
    #[staticmethod]
    fn channels() -> Vec<&'static str> {
        CHANNELS.to_vec()
    }

    /// Pickles as its arrays, metrics, events, scenario and info (see `_from_state`).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let py = slf.py();
        let this = slf.get();
        let state = PyDict::new(py);
        for (name, a) in this.float_channels() {
            state.set_item(name, a.bind(py))?;
        }
        state.set_item("mode", this.mode.bind(py))?;
        state.set_item("metrics", this.metrics.bind(py))?;
        state.set_item("events", this.events.bind(py))?;
        state.set_item("scenario", this.scenario.as_ref().map(|s| s.bind(py)))?;
        state.set_item("info", this.info.bind(py))?;
        let ctor = py.get_type::<PyRun>().getattr("_from_state")?;
        Ok((ctor, (state,)))
    }

    /// A `Run` from the state `__reduce__` gives (for pickle), checked as [`check_state`]
    /// says: a state that no run can have is refused (a `ConfigError` naming the key).
    #[staticmethod]
    fn _from_state(state: &Bound<'_, PyDict>) -> PyResult<Self> {
        let py = state.py();
        let bad = |k: &str, why: String| {
            errors::raise(
                py,
                Exc::Config,
                format!("Run state[{k:?}]: {why}"),
                Some(k),
                None,
            )
        };
        for k in state.keys() {
            let known = k
                .extract::<String>()
                .is_ok_and(|k| STATE.contains(&k.as_str()) || CHANNELS.contains(&k.as_str()));
            if !known {
                let name = k.str().map(|s| s.to_string()).unwrap_or_default();
                return Err(bad(&name, "not a key of a Run's state".into()));
            }
        }
        let item = |k: &str| -> PyResult<Bound<'_, PyAny>> {
            state.get_item(k)?.ok_or_else(|| bad(k, "missing".into()))
        };
        let f = |k: &str| -> PyResult<Py<PyArray1<f64>>> {
            Ok(item(k)?
                .cast_into::<PyArray1<f64>>()
                .map_err(|_| bad(k, "must be a one-dimensional float64 array".into()))?
                .unbind())
        };
        let typed = |k: &str, what: &str| bad(k, format!("must be {what}"));
        let run = Self {
            t: f("t")?,
            force: f("force")?,
            force_desired: f("force_desired")?,
            command: f("command")?,
            position: f("position")?,
            velocity: f("velocity")?,
            acceleration: f("acceleration")?,
            mode: item("mode")?
                .cast_into::<PyArray1<u8>>()
                .map_err(|_| typed("mode", "a one-dimensional uint8 array"))?
                .unbind(),
            f_e: f("f_e")?,
            theta: f("theta")?,
            omega: f("omega")?,
            u_f: f("u_f")?,
            u_p: f("u_p")?,
            u_v: f("u_v")?,
            u_a: f("u_a")?,
            metrics: upgrade_metrics(
                &item("metrics")?
                    .cast_into_exact::<PyDict>()
                    .map_err(|_| typed("metrics", "a dict"))?,
            )?
            .unbind(),
            events: item("events")?
                .cast_into_exact::<PyList>()
                .map_err(|_| typed("events", "a list"))?
                .unbind(),
            scenario: item("scenario")?
                .extract::<Option<Py<PyScenario>>>()
                .map_err(|_| typed("scenario", "a Scenario or None"))?,
            info: item("info")?
                .cast_into_exact::<PyDict>()
                .map_err(|_| typed("info", "a dict"))?
                .unbind(),
        };
        check_state(py, &run).map_err(|(k, why)| bad(k, why))?;
        Ok(run)
    }

    /// Contact losses after first contact as the 1 kHz samples see them
    /// (`metrics["bounces"]`).
    #[getter]
    fn bounces(&self, py: Python<'_>) -> PyResult<Option<u64>> {
        self.count(py, "bounces")
    }

    /// Contact losses counted on the plant's own contact state between samples (every
    /// crossing out of the surface, located inside the integrator's sub-steps;
    /// `metrics["truth_bounces"]`): at least `bounces`, and more where the tip leaves and
    /// returns between two samples. None for a run read back from a recording.
    #[getter]
    fn truth_bounces(&self, py: Python<'_>) -> PyResult<Option<u64>> {
        self.count(py, "truth_bounces")
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.t.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = self.metrics.bind(py);
        let get = |k: &str| -> String {
            m.get_item(k)
                .ok()
                .flatten()
                .and_then(|v| v.repr().ok().map(|r| r.to_string()))
                .unwrap_or_else(|| "None".into())
        };
        Ok(format!(
            "Run(ticks={}, verdict={}, peak_force={}, settling_time={}, events={})",
            self.t.bind(py).len(),
            get("verdict"),
            get("peak_force"),
            get("settling_time"),
            self.events.bind(py).len()
        ))
    }
}

/// The metrics a version before the plant's own contact counts did not have.
const ADDED_METRICS: [&str; 2] = ["truth_bounces", "truth_time_out_of_contact"];

/// The metrics of a pickled `Run`, with the plant's own contact counts added as None when
/// the state was pickled before they existed (its keys are then [`METRICS`] without
/// [`ADDED_METRICS`], in order); any other dict is returned as it is, for [`check_state`].
fn upgrade_metrics<'py>(m: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    let py = m.py();
    let older = METRICS.iter().filter(|k| !ADDED_METRICS.contains(k));
    let names: Vec<String> = m
        .keys()
        .iter()
        .map(|k| k.extract::<String>().unwrap_or_default())
        .collect();
    if !names.iter().map(String::as_str).eq(older.copied()) {
        return Ok(m.clone());
    }
    let out = PyDict::new(py);
    for k in METRICS {
        match m.get_item(k)? {
            Some(v) => out.set_item(k, v)?,
            None => out.set_item(k, py.None())?,
        }
    }
    Ok(out)
}

/// The keys of a `Run`'s pickled state besides its [`CHANNELS`].
const STATE: [&str; 4] = ["metrics", "events", "scenario", "info"];

/// What every run holds, whichever way it was made: channels of one length, mode codes of
/// [`Mode`], times finite and strictly increasing, the [`METRICS`] (numbers or None, a
/// verdict of [`VERDICTS`]) and mode events at ticks of the run, in order, between modes.
/// The error names the state key at fault.
fn check_state(py: Python<'_>, run: &PyRun) -> Result<(), (&'static str, String)> {
    let n = run.t.bind(py).len();
    for (name, a) in run.float_channels() {
        if a.bind(py).len() != n {
            return Err((
                name,
                format!("{} values beside {n} times", a.bind(py).len()),
            ));
        }
    }
    let mode = run
        .mode
        .bind(py)
        .to_vec()
        .map_err(|e| ("mode", e.to_string()))?;
    if mode.len() != n {
        return Err(("mode", format!("{} values beside {n} times", mode.len())));
    }
    if let Some(m) = mode.iter().find(|&&m| usize::from(m) >= MODES.len()) {
        return Err(("mode", format!("mode code {m} (there are {})", MODES.len())));
    }
    let t = run.t.bind(py).to_vec().map_err(|e| ("t", e.to_string()))?;
    if t.iter().any(|x| !x.is_finite()) || t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(("t", "times must be finite and strictly increasing".into()));
    }
    let metrics = run.metrics.bind(py);
    let names: Vec<String> = metrics
        .keys()
        .iter()
        .map(|k| k.extract::<String>().unwrap_or_default())
        .collect();
    if names != METRICS {
        return Err(("metrics", format!("keys {names:?} instead of {METRICS:?}")));
    }
    for (k, v) in metrics.iter() {
        let ok = if k.extract::<String>().is_ok_and(|k| k == "verdict") {
            v.extract::<String>()
                .is_ok_and(|v| VERDICTS.contains(&v.as_str()))
        } else {
            v.is_none() || v.is_exact_instance_of::<PyFloat>() || v.is_exact_instance_of::<PyInt>()
        };
        if !ok {
            return Err(("metrics", format!("{k} = {}", crate::errors::shown(&v))));
        }
    }
    let mut last: Option<u64> = None;
    for e in run.events.bind(py).iter() {
        let event = || -> Option<(u64, f64, String, String, String)> {
            let d = e.cast_exact::<PyDict>().ok()?;
            let get = |k: &str| d.get_item(k).ok().flatten();
            (d.len() == 5).then_some(())?;
            Some((
                get("tick")?.extract().ok()?,
                get("t")?.extract().ok()?,
                get("from")?.extract().ok()?,
                get("to")?.extract().ok()?,
                get("cause")?.extract().ok()?,
            ))
        };
        let shown = || crate::errors::shown(&e);
        let Some((tick, time, from, to, cause)) = event() else {
            return Err(("events", format!("{} is not a mode event", shown())));
        };
        let in_order = last.is_none_or(|l| tick >= l) && (tick as usize) < n.max(1);
        let named = MODES.contains(&from.as_str())
            && MODES.contains(&to.as_str())
            && from != to
            && Cause::from_name(&cause).is_some();
        if !in_order || !named || !time.is_finite() {
            return Err((
                "events",
                format!("{} is not a mode event of this run", shown()),
            ));
        }
        last = Some(tick);
    }
    Ok(())
}
