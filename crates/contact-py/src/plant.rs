//! `contact_rs.Plant`: the built-in plant (link, surface, sensors, actuator) stepped from
//! Python one control period per `step`, with the scenario's torque disturbance; and the
//! `Measurement` and `Truth` it returns. Together with `Controller` it is `simulate`'s loop
//! written out in Python.

use crate::controller::{loop_of, reading};
use crate::fields::Config;
use crate::scenario::{config_error, PyScenario};
use contact_core::controller::Measurement;
use contact_core::plant::Plant;
use contact_core::sim::Pulse;
use pyo3::prelude::*;
use pyo3::types::PyFloat;

/// `repr` of a float as Python writes it.
fn float_repr(py: Python<'_>, x: f64) -> PyResult<String> {
    Ok(PyFloat::new(py, x).repr()?.to_string())
}

/// The four readings, as a measurement pickles.
type Readings = (f64, f64, f64, f64);

/// What the controller reads after a period: the four sensor signals, in the sensors' units.
#[pyclass(module = "contact_rs._contact_rs", name = "Measurement", frozen, eq)]
#[derive(Clone, Copy, PartialEq)]
pub struct PyMeasurement {
    /// The Rust measurement.
    pub m: Measurement<f64>,
}

#[pymethods]
impl PyMeasurement {
    /// A measurement of the four readings.
    #[new]
    fn new(position: f64, velocity: f64, acceleration: f64, force: f64) -> Self {
        Self {
            m: Measurement {
                position,
                velocity,
                acceleration,
                force,
            },
        }
    }

    /// Joint angle from the encoder, rad.
    #[getter]
    fn position(&self) -> f64 {
        self.m.position
    }

    /// Joint velocity from the tachometer, tachometer units.
    #[getter]
    fn velocity(&self) -> f64 {
        self.m.velocity
    }

    /// Joint acceleration from the tip accelerometer, accelerometer units.
    #[getter]
    fn acceleration(&self) -> f64 {
        self.m.acceleration
    }

    /// Sensed force, force-sensor units.
    #[getter]
    fn force(&self) -> f64 {
        self.m.force
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Readings)> {
        let m = slf.get().m;
        Ok((
            slf.get_type().into_any(),
            (m.position, m.velocity, m.acceleration, m.force),
        ))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let m = &self.m;
        Ok(format!(
            "Measurement(position={}, velocity={}, acceleration={}, force={})",
            float_repr(py, m.position)?,
            float_repr(py, m.velocity)?,
            float_repr(py, m.acceleration)?,
            float_repr(py, m.force)?,
        ))
    }
}

/// What the plant really did at the end of the last period (not seen by the controller).
#[pyclass(module = "contact_rs._contact_rs", name = "Truth", frozen)]
#[derive(Clone, Copy)]
pub struct PyTruth {
    #[pyo3(get)]
    /// Time, s.
    time: f64,
    #[pyo3(get)]
    /// Joint angle, rad.
    theta: f64,
    #[pyo3(get)]
    /// Joint velocity, rad/s.
    omega: f64,
    #[pyo3(get)]
    /// Joint acceleration, rad/s^2.
    alpha: f64,
    #[pyo3(get)]
    /// Tip penetration of the surface, m (negative: the gap).
    x: f64,
    #[pyo3(get)]
    /// Reaction force of the surface, N.
    f_e: f64,
    #[pyo3(get)]
    /// Applied torque after saturation over the last period, N m.
    tau_a: f64,
    #[pyo3(get)]
    /// The tip on the contact side of the surface.
    in_contact: bool,
    #[pyo3(get)]
    /// The accelerometer's band-limited tip acceleration (before quantisation and noise), m/s^2.
    a_tip: f64,
}

#[pymethods]
impl PyTruth {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = |x| float_repr(py, x);
        Ok(format!(
            "Truth(time={}, theta={}, omega={}, alpha={}, x={}, f_e={}, tau_a={}, in_contact={}, \
             a_tip={})",
            f(self.time)?,
            f(self.theta)?,
            f(self.omega)?,
            f(self.alpha)?,
            f(self.x)?,
            f(self.f_e)?,
            f(self.tau_a)?,
            if self.in_contact { "True" } else { "False" },
            f(self.a_tip)?,
        ))
    }
}

/// The scenario's plant, stepped one control period per `step`.
#[pyclass(module = "contact_rs._contact_rs", name = "Plant")]
pub struct PyPlant {
    plant: Plant<f64>,
    start: Plant<f64>,
    disturbance: Option<Pulse<f64>>,
    dt: f64,
    tick: u64,
    config: Config,
}

#[pymethods]
impl PyPlant {
    /// The plant of `scenario` at its initial state (the gap, the approach speed, the sensors'
    /// seed). Raises the `ConfigError` `simulate` raises for the same scenario.
    #[new]
    fn new(scenario: &Bound<'_, PyScenario>) -> PyResult<Self> {
        let (config, sim) = loop_of(scenario)?;
        let plant =
            Plant::new(&sim.plant, sim.dt).map_err(|e| config_error(scenario.py(), &config, &e))?;
        Ok(Self {
            start: plant.clone(),
            plant,
            disturbance: sim.disturbance,
            dt: sim.dt,
            tick: 0,
            config,
        })
    }

    /// The last measurement (the initial one before the first step).
    fn measurement(&self) -> PyMeasurement {
        PyMeasurement {
            m: self.plant.measurement(),
        }
    }

    /// One control period with `command` held (and the scenario's torque disturbance at this
    /// tick); returns the measurement at its end. A NaN command is taken as zero.
    fn step(&mut self, command: &Bound<'_, PyAny>) -> PyResult<PyMeasurement> {
        let command = reading(command)?;
        let t = self.tick as f64 * self.dt;
        let tau_n = self.disturbance.map_or(0.0, |p| p.at(t));
        let m = self.plant.step(command, tau_n);
        self.tick += 1;
        Ok(PyMeasurement { m })
    }

    /// The true state at the end of the last period.
    #[getter]
    fn truth(&self) -> PyTruth {
        let s = self.plant.state();
        PyTruth {
            time: s.time,
            theta: s.theta,
            omega: s.omega,
            alpha: s.alpha,
            x: s.x,
            f_e: s.f_e,
            tau_a: s.tau_a,
            in_contact: s.in_contact,
            a_tip: self.plant.tip_acceleration(),
        }
    }

    /// Periods stepped since construction or reset.
    #[getter]
    fn tick(&self) -> u64 {
        self.tick
    }

    /// The control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// A copy of the scenario it was built from.
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario {
            config: self.config,
        }
    }

    /// Back to the initial state (the noise restarts from the seed).
    fn reset(&mut self) {
        self.plant = self.start.clone();
        self.tick = 0;
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let scenario = Bound::new(py, self.scenario())?.repr()?.to_string();
        Ok(format!("Plant({scenario}, tick={})", self.tick))
    }
}
