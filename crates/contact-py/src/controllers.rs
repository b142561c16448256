//! `contact_rs.Controllers`: n copies of the scenario's controller stepped by one call on
//! numpy arrays of shape (n,), the GIL released while they run: for vectorised environments.
//! Each is the controller `Controller` wraps, ticked the same way, so n `Controllers` are n
//! `Controller`s bit for bit.

use crate::budget;
use crate::controller::{event_dict, load, loop_of, reading, reference, save, SavedState};
use crate::errors::{self, Exc};
use crate::fields::Config;
use crate::filters::float_vector;
use crate::scenario::{config_error, PyScenario};
use contact_core::controller::{Controller, Measurement, ModeEvent};
use contact_core::sim::ForceProfile;
use contact_io::human_bytes;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use pyo3::IntoPyObjectExt;

/// One input column: a contiguous float64 array read in place, or a converted copy.
enum Column<'py> {
    View(PyReadonlyArray1<'py, f64>),
    Copy(Vec<f64>),
}

impl Column<'_> {
    fn slice(&self) -> &[f64] {
        match self {
            // A view is made only of a contiguous array.
            Column::View(v) => v.as_slice().unwrap_or(&[]),
            Column::Copy(v) => v,
        }
    }
}

fn shape_error(obj: &Bound<'_, PyAny>, param: &str, len: usize, n: usize) -> PyErr {
    errors::raise(
        obj.py(),
        Exc::Shape,
        format!("{param} must have shape ({n},), got {len} values"),
        Some(param),
        Some(obj.clone().unbind()),
    )
}

/// `obj` as n floats (`ShapeError` / `DtypeError` naming `param` otherwise).
fn column<'py>(obj: &Bound<'py, PyAny>, param: &str, n: usize) -> PyResult<Column<'py>> {
    if let Ok(a) = obj.cast::<PyArray1<f64>>() {
        if a.len() != n {
            return Err(shape_error(obj, param, a.len(), n));
        }
        if a.is_contiguous() {
            if let Ok(view) = a.try_readonly() {
                return Ok(Column::View(view));
            }
        }
    }
    let v = float_vector(obj, param)?;
    if v.len() != n {
        return Err(shape_error(obj, param, v.len(), n));
    }
    Ok(Column::Copy(v))
}

/// The desired forces of one call.
enum Desired<'py> {
    /// Each controller's scenario reference at its own tick.
    Reference,
    /// One value for all.
    All(f64),
    /// One value each.
    Each(Column<'py>),
}

/// n controllers of one scenario.
#[pyclass(module = "contact_rs._contact_rs", name = "Controllers")]
pub struct PyControllers {
    controllers: Vec<Controller<f64>>,
    /// The mode events of the last call: (index, event); capacity n, so a call never grows it.
    events: Vec<(usize, ModeEvent)>,
    force: ForceProfile<f64>,
    dt: f64,
    config: Config,
}

/// One tick of every controller; no allocation, no Python.
#[allow(clippy::too_many_arguments)]
fn step_all(
    controllers: &mut [Controller<f64>],
    events: &mut Vec<(usize, ModeEvent)>,
    force: &ForceProfile<f64>,
    dt: f64,
    input: [&[f64]; 4],
    f_d: Result<f64, Option<&[f64]>>,
    out: &mut [f64],
) {
    events.clear();
    let [p, v, a, f] = input;
    for (i, c) in controllers.iter_mut().enumerate() {
        let m = Measurement {
            position: p[i],
            velocity: v[i],
            acceleration: a[i],
            force: f[i],
        };
        let f_d = match f_d {
            Ok(x) => x,
            Err(Some(each)) => each[i],
            Err(None) => reference(force, c.tick(), dt),
        };
        let o = c.update(&m, f_d);
        out[i] = o.command;
        if let Some(e) = o.event {
            events.push((i, e));
        }
    }
}

#[pymethods]
impl PyControllers {
    /// `n` controllers of `scenario`, each as `Controller(scenario)` builds it. Raises the
    /// `ConfigError` `simulate` raises for the same scenario, and `NotPositiveError` naming `n`
    /// for n < 1 (`OutOfRangeError` when they would need more than 4 GiB).
    #[new]
    fn new(scenario: &Bound<'_, PyScenario>, n: i64) -> PyResult<Self> {
        let py = scenario.py();
        let (config, sim) = loop_of(scenario)?;
        if n < 1 {
            return Err(errors::raise(
                py,
                Exc::NotPositive,
                format!("n must be at least 1, got {n}"),
                Some("n"),
                Some(n.into_py_any(py)?),
            ));
        }
        let one = sim
            .build_controller()
            .map_err(|e| config_error(py, &config, &e))?;
        let bytes = n as f64 * std::mem::size_of::<Controller<f64>>() as f64;
        if bytes > budget::MAX_TRACE_BYTES {
            return Err(errors::raise(
                py,
                Exc::OutOfRange,
                format!(
                    "{n} controllers would need {}, above the {} one call may hold",
                    human_bytes(bytes),
                    human_bytes(budget::MAX_TRACE_BYTES)
                ),
                Some("n"),
                Some(n.into_py_any(py)?),
            ));
        }
        let n = usize::try_from(n).map_err(|_| PyMemoryError::new_err("n controllers"))?;
        let mut controllers = Vec::new();
        let mut events = Vec::new();
        let no_memory = |_| {
            PyMemoryError::new_err(format!(
                "{n} controllers need {} bytes",
                n.saturating_mul(std::mem::size_of::<Controller<f64>>())
            ))
        };
        controllers.try_reserve_exact(n).map_err(no_memory)?;
        events.try_reserve_exact(n).map_err(no_memory)?;
        controllers.resize(n, one);
        Ok(Self {
            controllers,
            events,
            force: sim.force,
            dt: sim.dt,
            config,
        })
    }

    /// One control period of every controller: the readings as arrays of shape (n,) (float64
    /// arrays are read in place, anything else is converted), the desired force None (each
    /// controller's scenario reference at its tick), a number for all or an array. Returns the
    /// commands (written into `out`, a float64 array of shape (n,), when given). A bad reading
    /// latches that controller's fault, as on the target; it never raises.
    #[pyo3(signature = (position, velocity, acceleration, force, f_d=None, *, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        acceleration: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
        f_d: Option<&Bound<'py, PyAny>>,
        out: Option<Bound<'py, PyArray1<f64>>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.controllers.len();
        let p = column(position, "position", n)?;
        let v = column(velocity, "velocity", n)?;
        let a = column(acceleration, "acceleration", n)?;
        let f = column(force, "force", n)?;
        let desired = match f_d {
            None => Desired::Reference,
            Some(x)
                if x.cast::<PyUntypedArray>().is_ok()
                    || x.cast::<PyList>().is_ok()
                    || x.cast::<PyTuple>().is_ok() =>
            {
                Desired::Each(column(x, "f_d", n)?)
            }
            Some(x) => Desired::All(reading(x)?),
        };
        let out = match out {
            Some(o) => {
                if o.len() != n {
                    return Err(shape_error(o.as_any(), "out", o.len(), n));
                }
                o
            }
            None => PyArray1::zeros(py, n, false),
        };
        let mut w = out.try_readwrite().map_err(|e| {
            errors::raise(
                py,
                Exc::Array,
                format!("out must be a writable array not in use: {e}"),
                Some("out"),
                None,
            )
        })?;
        let Ok(slot) = w.as_slice_mut() else {
            return Err(errors::raise(
                py,
                Exc::Shape,
                "out must be a contiguous float64 array".into(),
                Some("out"),
                None,
            ));
        };
        let input = [p.slice(), v.slice(), a.slice(), f.slice()];
        let f_d = match &desired {
            Desired::Reference => Err(None),
            Desired::All(x) => Ok(*x),
            Desired::Each(c) => Err(Some(c.slice())),
        };
        // Checked when each column was made; kept here so the loop can never index past one.
        let each = if let Err(Some(e)) = f_d { e.len() } else { n };
        if input.iter().any(|c| c.len() != n) || each != n || slot.len() != n {
            return Err(errors::raise(
                py,
                Exc::Shape,
                format!("every array must have shape ({n},)"),
                None,
                None,
            ));
        }
        let (controllers, events) = (&mut self.controllers, &mut self.events);
        let (fp, dt) = (&self.force, self.dt);
        py.detach(|| step_all(controllers, events, fp, dt, input, f_d, slot));
        drop(w);
        Ok(out)
    }

    /// Back to the initial state: every controller, or the one at `index`.
    #[pyo3(signature = (index=None))]
    fn reset(&mut self, index: Option<isize>) -> PyResult<()> {
        match index {
            None => self.controllers.iter_mut().for_each(Controller::reset),
            Some(i) => {
                let n = self.controllers.len() as isize;
                let k = if i < 0 { i + n } else { i };
                if !(0..n).contains(&k) {
                    return Err(pyo3::exceptions::PyIndexError::new_err(format!(
                        "index {i} out of range for {n} controllers"
                    )));
                }
                self.controllers[k as usize].reset();
            }
        }
        self.events.clear();
        Ok(())
    }

    /// Each controller's mode code (an index into `MODES`), shape (n,), uint8.
    #[getter]
    fn mode<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        PyArray1::from_iter(py, self.controllers.iter().map(|c| c.mode().code()))
    }

    /// Each controller's tick, shape (n,), uint64.
    #[getter]
    fn tick<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_iter(py, self.controllers.iter().map(Controller::tick))
    }

    /// The mode switches of the last `update`: dicts like `Run.events`' entries, with the
    /// controller's `index`.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (i, e) in &self.events {
            let d = event_dict(py, e, self.dt)?;
            d.set_item("index", *i)?;
            list.append(d)?;
        }
        Ok(list)
    }

    /// The control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// A copy of the scenario they were built from.
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario {
            config: self.config,
        }
    }

    fn __len__(&self) -> usize {
        self.controllers.len()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let scenario = Bound::new(py, this.scenario())?.into_any();
        let n = this.controllers.len().into_bound_py_any(py)?;
        let states: Vec<SavedState> = this.controllers.iter().map(|c| save(&c.state())).collect();
        PyTuple::new(
            py,
            [
                py.get_type::<Self>().into_any(),
                PyTuple::new(py, [scenario, n])?.into_any(),
                states.into_bound_py_any(py)?,
            ],
        )
    }

    fn __setstate__(&mut self, py: Python<'_>, states: Vec<SavedState>) -> PyResult<()> {
        if states.len() != self.controllers.len() {
            return Err(errors::raise(
                py,
                Exc::OutOfRange,
                "not a saved Controllers state: wrong number of controllers".into(),
                Some("state"),
                None,
            ));
        }
        let loaded = states
            .into_iter()
            .map(|s| load(py, s))
            .collect::<PyResult<Vec<_>>>()?;
        for (c, s) in self.controllers.iter_mut().zip(&loaded) {
            c.restore(s);
        }
        Ok(())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let scenario = Bound::new(py, self.scenario())?.repr()?.to_string();
        Ok(format!(
            "Controllers({scenario}, n={})",
            self.controllers.len()
        ))
    }
}
