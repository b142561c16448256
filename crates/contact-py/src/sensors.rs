//! `contact_rs.Sensors`: the built-in plant's sensor models for any mechanics. A reading goes
//! through `contact_core::plant::Sensors::read`, the code the built-in plant reads its own
//! state with: the gains, the encoder's counts, the accelerometer's resolution and the seeded
//! noise in the same draw order, so with the same seed the same truth reads the same.
//!
//! The accelerometer's band: the built-in plant integrates its Butterworth low-pass with the
//! mechanics (inside each period). Mechanics known only at the control ticks are filtered by
//! the same low-pass discretised by Tustin at the control period, prewarped to keep the -3 dB
//! corner; a band at or above the Nyquist frequency of the ticks leaves the samples as they
//! are. A caller that has the band-limited tip acceleration already (the built-in plant's
//! `Truth.a_tip`) passes it as `a_tip` and the filter is not used.

use crate::controller::{loop_of, reading};
use crate::fields::Config;
use crate::plant::PyMeasurement;
use crate::scenario::PyScenario;
use contact_core::filter::{Iir, IirState, TransferFunction};
use contact_core::plant::Sensors;
use contact_core::rng::Noise;
use pyo3::prelude::*;

/// The accelerometer's low-pass on tick samples, and its state.
#[derive(Clone, Copy)]
struct Band {
    filter: Option<Iir<f64, 3>>,
    state: IirState<f64, 3>,
    /// False until the first sample, which starts the filter at rest on it (as the built-in
    /// plant starts its low-pass on the initial acceleration).
    started: bool,
}

impl Band {
    /// The second-order Butterworth at `bandwidth_hz` for samples `dt` apart; None when the
    /// band is at or above the Nyquist frequency (or the design fails: a transparent band).
    fn new(bandwidth_hz: f64, dt: f64) -> Self {
        let wc = std::f64::consts::TAU * bandwidth_hz;
        let filter = (2.0 * bandwidth_hz * dt < 1.0)
            .then(|| {
                let tf = TransferFunction::<3>::new(&[wc * wc], &[1.0, 2f64.sqrt() * wc, wc * wc])
                    .ok()?;
                Iir::tustin(&tf, dt, Some(bandwidth_hz)).ok()
            })
            .flatten();
        Self {
            filter,
            state: IirState::default(),
            started: false,
        }
    }

    fn process(&mut self, a: f64) -> f64 {
        let Some(f) = &self.filter else {
            return a;
        };
        if !self.started {
            self.started = true;
            f.init_steady(&mut self.state, a, a);
        }
        f.process(&mut self.state, a)
    }
}

/// The scenario's sensors, reading any true state.
#[pyclass(module = "contact_rs._contact_rs", name = "Sensors")]
pub struct PySensors {
    sensors: Sensors<f64>,
    length: f64,
    seed: u64,
    noise: Noise,
    band: Band,
    start: Band,
    config: Config,
}

#[pymethods]
impl PySensors {
    /// The sensors of `scenario` (their gains, resolutions, noise and seed, the link length the
    /// accelerometer reports through, the accelerometer's band at the control period). Raises
    /// the `ConfigError` `simulate` raises for the same scenario.
    #[new]
    fn new(scenario: &Bound<'_, PyScenario>) -> PyResult<Self> {
        let (config, sim) = loop_of(scenario)?;
        let p = &sim.plant;
        let band = Band::new(p.sensors.accelerometer.bandwidth_hz, sim.dt);
        Ok(Self {
            sensors: p.sensors,
            length: p.link.length,
            seed: p.seed,
            noise: Noise::new(p.seed),
            band,
            start: band,
            config,
        })
    }

    /// The reading of a true state: joint angle `theta` (rad), velocity `omega` (rad/s),
    /// acceleration `alpha` (rad/s^2) and the surface's force `f_e` (N). Call it once per
    /// control tick, in order (the accelerometer's low-pass and the noise carry over).
    /// `a_tip` (m/s^2): the band-limited tip acceleration, when the caller has it (then `alpha`
    /// is not used and the low-pass does not advance).
    #[pyo3(signature = (theta, omega, alpha, f_e, *, a_tip=None))]
    fn measure(
        &mut self,
        theta: &Bound<'_, PyAny>,
        omega: &Bound<'_, PyAny>,
        alpha: &Bound<'_, PyAny>,
        f_e: &Bound<'_, PyAny>,
        a_tip: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyMeasurement> {
        let (theta, omega, f_e) = (reading(theta)?, reading(omega)?, reading(f_e)?);
        let a_tip = match a_tip {
            Some(a) => reading(a)?,
            None => self.band.process(self.length * reading(alpha)?),
        };
        let m = self
            .sensors
            .read(&mut self.noise, theta, omega, a_tip, f_e, self.length);
        Ok(PyMeasurement { m })
    }

    /// Back to the initial state: the noise restarts from the seed, the low-pass from rest.
    fn reset(&mut self) {
        self.noise = Noise::new(self.seed);
        self.band = self.start;
    }

    /// A copy of the scenario it was built from.
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario {
            config: self.config,
        }
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let scenario = Bound::new(py, self.scenario())?.repr()?.to_string();
        Ok(format!("Sensors({scenario})"))
    }
}
