//! `contact_rs.Controller`: the scenario's controller stepped from Python, one tick per
//! `update` call, for a loop around any plant (another simulator, a robot driver). It is the
//! controller `simulate` runs, built by the same code ([`SimConfig::build_controller`]) after
//! the same validation, so a loop that feeds it the built-in plant's measurements reproduces
//! `simulate`'s commands bit for bit.

use crate::errors::{self, Exc};
use crate::fields::Config;
use crate::scenario::{config_error, validate, PyScenario};
use contact_core::controller::{
    Cause, Controller, ControllerState, Measurement, Mode, ModeEvent, Terms,
};
use contact_core::sim::{ForceProfile, SimConfig};
use pyo3::exceptions::PyOverflowError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyString, PyTuple};
use pyo3::{intern, IntoPyObjectExt};

/// The mode names by code, as `Run.mode` codes them.
pub const MODES: [&str; 4] = ["free", "transition", "post_contact", "fault"];

/// The validated loop of a scenario object (ConfigError naming the field otherwise).
pub fn loop_of(scenario: &Bound<'_, PyScenario>) -> PyResult<(Config, SimConfig<f64>)> {
    let py = scenario.py();
    let config = PyScenario::config_of(scenario)?;
    let sim = validate(&config).map_err(|e| config_error(py, &config, &e))?;
    Ok((config, sim))
}

/// A reading as a float. A Python int too large for a float is an infinite reading (the
/// controller faults on it as on any non-finite reading), not an exception mid-run.
#[inline]
pub fn reading(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    match obj.extract::<f64>() {
        Ok(x) => Ok(x),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => {
            let negative = obj.lt(0)?;
            Ok(if negative {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            })
        }
        Err(e) => Err(e),
    }
}

/// The interned name of a mode.
pub fn mode_name(py: Python<'_>, mode: Mode) -> &Bound<'_, PyString> {
    match mode {
        Mode::Free => intern!(py, "free"),
        Mode::Transition => intern!(py, "transition"),
        Mode::PostContact => intern!(py, "post_contact"),
        Mode::Fault => intern!(py, "fault"),
    }
}

/// A mode event as `Run.events` gives it: a dict with tick, t, from, to, cause.
pub fn event_dict<'py>(py: Python<'py>, e: &ModeEvent, dt: f64) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(intern!(py, "tick"), e.tick)?;
    d.set_item(intern!(py, "t"), e.tick as f64 * dt)?;
    d.set_item(intern!(py, "from"), mode_name(py, e.from))?;
    d.set_item(intern!(py, "to"), mode_name(py, e.to))?;
    d.set_item(intern!(py, "cause"), e.cause.name())?;
    Ok(d)
}

/// The desired force of the scenario's reference at `tick`: the time as `simulate` computes
/// it, so the pulse starts and ends on the same ticks.
#[inline(always)]
pub fn reference(force: &ForceProfile<f64>, tick: u64, dt: f64) -> f64 {
    force.at(tick as f64 * dt)
}

/// What one `Controller.update` returns.
#[pyclass(module = "contact_rs._contact_rs", name = "Output", frozen)]
pub struct PyOutput {
    command: f64,
    mode: Mode,
    event: Option<ModeEvent>,
    terms: Terms<f64>,
    dt: f64,
}

#[pymethods]
impl PyOutput {
    /// The command to the actuator (after the command limits; zero in fault).
    #[getter]
    fn command(&self) -> f64 {
        self.command
    }

    /// The mode this tick ran in ("free", "transition", "post_contact", "fault").
    #[getter]
    fn mode<'py>(&self, py: Python<'py>) -> Bound<'py, PyString> {
        mode_name(py, self.mode).clone()
    }

    /// The mode switch of this tick (a dict like `Run.events`' entries), or None.
    #[getter]
    fn event<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.event.map(|e| event_dict(py, &e, self.dt)).transpose()
    }

    /// The force-law term G_f (f_d - f_f) (as `Run.u_f`).
    #[getter]
    fn u_f(&self) -> f64 {
        self.terms.u_f
    }

    /// The position-law term G_p (theta_ref - theta) (as `Run.u_p`).
    #[getter]
    fn u_p(&self) -> f64 {
        self.terms.u_p
    }

    /// The velocity-law term (as `Run.u_v`).
    #[getter]
    fn u_v(&self) -> f64 {
        self.terms.u_v
    }

    /// The acceleration-law term (as `Run.u_a`).
    #[getter]
    fn u_a(&self) -> f64 {
        self.terms.u_a
    }

    /// True when the command limits cut the command.
    #[getter]
    fn saturated(&self) -> bool {
        self.terms.saturated
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let event = match self.event {
            None => "None".to_string(),
            Some(e) => event_dict(py, &e, self.dt)?.repr()?.to_string(),
        };
        Ok(format!(
            "Output(command={}, mode='{}', event={event})",
            PyFloat::new(py, self.command).repr()?,
            self.mode.name()
        ))
    }
}

/// The scenario's controller, stepped one tick per `update`.
#[pyclass(module = "contact_rs._contact_rs", name = "Controller")]
pub struct PyController {
    controller: Controller<f64>,
    force: ForceProfile<f64>,
    dt: f64,
    config: Config,
}

impl PyController {
    /// One tick; `f_d` None follows the scenario's reference at this tick.
    #[inline]
    fn tick_once(&mut self, m: &Measurement<f64>, f_d: Option<f64>) -> PyOutput {
        let f_d = f_d.unwrap_or_else(|| reference(&self.force, self.controller.tick(), self.dt));
        let o = self.controller.update(m, f_d);
        PyOutput {
            command: o.command,
            mode: o.mode,
            event: o.event,
            terms: o.terms,
            dt: self.dt,
        }
    }
}

/// A pickled mode code back, or an error naming the state.
fn mode_of(py: Python<'_>, code: u8) -> PyResult<Mode> {
    Mode::from_code(code).ok_or_else(|| bad_state(py, format!("unknown mode code {code}")))
}

fn bad_state(py: Python<'_>, what: String) -> PyErr {
    errors::raise(
        py,
        Exc::OutOfRange,
        format!("not a saved Controller state: {what}"),
        Some("state"),
        None,
    )
}

/// The saved fault event: (tick, from code, to code, cause name).
type FaultState = (u64, u8, u8, String);
/// The pickled state: mode code, dwell counters, the law delay lines (G_f, G_a, G_v, G_p, three
/// each), theta_ref, last command, last force-law output, tick, fault, and the contact's state.
pub type SavedState = (
    u8,
    u32,
    u32,
    Vec<f64>,
    Option<f64>,
    f64,
    f64,
    u64,
    Option<FaultState>,
    ContactState,
);
/// The saved state of the contact: ticks since contact, the impact phase's peak force and push,
/// the loop-gain estimate's sums and factor, and G_f's factor in the transition.
type ContactState = (u32, f64, f64, f64, f64, f64, f64);

pub fn save(s: &ControllerState<f64>) -> SavedState {
    (
        s.mode.code(),
        s.below,
        s.inside,
        s.laws.iter().flatten().copied().collect(),
        s.theta_ref,
        s.last_command,
        s.last_u_f,
        s.tick,
        s.fault.map(|e| {
            (
                e.tick,
                e.from.code(),
                e.to.code(),
                e.cause.name().to_string(),
            )
        }),
        (
            s.contact,
            s.impact_force,
            s.push,
            s.gain[0],
            s.gain[1],
            s.gain[2],
            s.gain[3],
        ),
    )
}

pub fn load(py: Python<'_>, saved: SavedState) -> PyResult<ControllerState<f64>> {
    let (
        mode,
        below,
        inside,
        laws,
        theta_ref,
        last_command,
        last_u_f,
        tick,
        fault,
        (contact, impact_force, push, sum_f, sum_u, scale, transition),
    ) = saved;
    let mut l = [[0.0; 3]; 4];
    if laws.len() != 12 {
        return Err(bad_state(py, format!("{} law states, need 12", laws.len())));
    }
    for (k, x) in laws.iter().enumerate() {
        l[k / 3][k % 3] = *x;
    }
    let fault = match fault {
        None => None,
        Some((tick, from, to, cause)) => Some(ModeEvent {
            tick,
            from: mode_of(py, from)?,
            to: mode_of(py, to)?,
            cause: Cause::from_name(&cause)
                .ok_or_else(|| bad_state(py, format!("unknown cause {cause:?}")))?,
        }),
    };
    Ok(ControllerState {
        mode: mode_of(py, mode)?,
        below,
        inside,
        contact,
        impact_force,
        push,
        gain: [sum_f, sum_u, scale, transition],
        laws: l,
        theta_ref,
        last_command,
        last_u_f,
        tick,
        fault,
    })
}

#[pymethods]
impl PyController {
    /// The controller of `scenario`: its laws, switches, mode machine, limits, sensor ranges,
    /// the rig's kinematics and `dt`. Raises the `ConfigError` `simulate` raises for the same
    /// scenario.
    #[new]
    fn new(scenario: &Bound<'_, PyScenario>) -> PyResult<Self> {
        let (config, sim) = loop_of(scenario)?;
        let controller = sim
            .build_controller()
            .map_err(|e| config_error(scenario.py(), &config, &e))?;
        Ok(Self {
            controller,
            force: sim.force,
            dt: sim.dt,
            config,
        })
    }

    /// One control period: the readings (position, velocity, acceleration, force, in the
    /// sensors' units) and the desired force (None: the scenario's reference at this tick,
    /// pulse included). A non-finite or out-of-range reading latches the fault (zero command)
    /// as on the target; it never raises.
    #[pyo3(signature = (position, velocity, acceleration, force, f_d=None))]
    fn update(
        &mut self,
        position: &Bound<'_, PyAny>,
        velocity: &Bound<'_, PyAny>,
        acceleration: &Bound<'_, PyAny>,
        force: &Bound<'_, PyAny>,
        f_d: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyOutput> {
        let m = Measurement {
            position: reading(position)?,
            velocity: reading(velocity)?,
            acceleration: reading(acceleration)?,
            force: reading(force)?,
        };
        let f_d = f_d.map(reading).transpose()?;
        Ok(self.tick_once(&m, f_d))
    }

    /// Back to the initial state (free motion, zero law states, tick 0), clearing a fault.
    fn reset(&mut self) {
        self.controller.reset();
    }

    /// The current mode's name.
    #[getter]
    fn mode<'py>(&self, py: Python<'py>) -> Bound<'py, PyString> {
        mode_name(py, self.controller.mode()).clone()
    }

    /// Ticks run since construction or reset.
    #[getter]
    fn tick(&self) -> u64 {
        self.controller.tick()
    }

    /// The control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// The latched fault's event (a dict like `Run.events`' entries), or None.
    #[getter]
    fn fault<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.controller
            .fault()
            .map(|e| event_dict(py, &e, self.dt))
            .transpose()
    }

    /// The scenario's desired force at this tick (what `update` uses when `f_d` is None).
    #[getter]
    fn f_d(&self) -> f64 {
        reference(&self.force, self.controller.tick(), self.dt)
    }

    /// A copy of the scenario it was built from.
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario {
            config: self.config,
        }
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let scenario = Bound::new(py, this.scenario())?;
        let state = save(&this.controller.state()).into_bound_py_any(py)?;
        PyTuple::new(
            py,
            [
                py.get_type::<Self>().into_any(),
                PyTuple::new(py, [scenario])?.into_any(),
                state,
            ],
        )
    }

    fn __setstate__(&mut self, py: Python<'_>, state: SavedState) -> PyResult<()> {
        let s = load(py, state)?;
        self.controller.restore(&s);
        Ok(())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let scenario = Bound::new(py, self.scenario())?.repr()?.to_string();
        Ok(format!(
            "Controller({scenario}, mode='{}', tick={})",
            self.controller.mode().name(),
            self.controller.tick()
        ))
    }
}

/// Registers the stepping API's mode table and classes.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("MODES", PyTuple::new(m.py(), MODES)?)?;
    m.add_class::<PyOutput>()?;
    m.add_class::<PyController>()?;
    Ok(())
}
