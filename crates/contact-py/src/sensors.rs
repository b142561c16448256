//! `contact_rs.Sensors`: the built-in plant's sensor models for any mechanics. A reading goes
//! through `contact_core::plant::Sensors::read`, the code the built-in plant reads its own
//! state with: the gains, the encoder's counts, the accelerometer's resolution and the seeded
//! noise in the same draw order, so with the same seed the same truth reads the same.
//!
//! The accelerometer's band: the built-in plant integrates its Butterworth low-pass with the
//! mechanics (inside each period). Other mechanics hand over the joint acceleration as samples,
//! one per tick or several evenly spaced over the period (the last at the tick, as a simulator
//! with sub-steps has them), and the same low-pass runs on them discretised by Tustin at the
//! sample period, prewarped to keep the -3 dB corner; a band at or above the samples' Nyquist
//! frequency leaves them as they are. A caller that has the band-limited tip acceleration
//! already (the built-in plant's `Truth.a_tip`) passes it as `a_tip` and the filter is not used.

use crate::controller::{loop_of, reading};
use crate::fields::Config;
use crate::filters::float_vector;
use crate::plant::PyMeasurement;
use crate::scenario::PyScenario;
use contact_core::filter::{Iir, IirState, TransferFunction};
use contact_core::plant::Sensors;
use contact_core::rng::Noise;
use pyo3::prelude::*;
use pyo3::types::{PyFloat, PyInt};

/// The accelerometer's low-pass on samples, and its state.
#[derive(Clone, Copy)]
struct Band {
    bandwidth_hz: f64,
    dt: f64,
    /// Samples per period the filter is designed for.
    per_period: usize,
    filter: Option<Iir<f64, 3>>,
    state: IirState<f64, 3>,
    /// False until the first sample, which starts the filter at rest on it (as the built-in
    /// plant starts its low-pass on the initial acceleration).
    started: bool,
    /// The last output.
    last: f64,
}

impl Band {
    /// The second-order Butterworth at `bandwidth_hz` for one sample per period `dt`.
    fn new(bandwidth_hz: f64, dt: f64) -> Self {
        Self {
            bandwidth_hz,
            dt,
            per_period: 1,
            filter: Self::design(bandwidth_hz, dt),
            state: IirState::default(),
            started: false,
            last: 0.0,
        }
    }

    /// The low-pass for samples `h` apart; None when the band is at or above their Nyquist
    /// frequency (or the design fails): a transparent band.
    fn design(bandwidth_hz: f64, h: f64) -> Option<Iir<f64, 3>> {
        let wc = std::f64::consts::TAU * bandwidth_hz;
        (2.0 * bandwidth_hz * h < 1.0)
            .then(|| {
                let tf = TransferFunction::<3>::new(&[wc * wc], &[1.0, 2f64.sqrt() * wc, wc * wc])
                    .ok()?;
                Iir::tustin(&tf, h, Some(bandwidth_hz)).ok()
            })
            .flatten()
    }

    /// The band's output after the samples of one period (redesigned, state kept, when their
    /// number changes); an empty period leaves the output where it was.
    fn period(&mut self, samples: &[f64]) -> f64 {
        if samples.len() != self.per_period && !samples.is_empty() {
            self.per_period = samples.len();
            self.filter = Self::design(self.bandwidth_hz, self.dt / samples.len() as f64);
            // The old delay line means nothing to the new coefficients: restart at rest.
            self.started = false;
        }
        let mut y = self.last;
        for &a in samples {
            y = self.process(a);
        }
        y
    }

    /// One sample through the low-pass (the first starts it at rest on itself).
    fn process(&mut self, a: f64) -> f64 {
        self.last = match self.filter {
            None => a,
            Some(f) => {
                if !self.started {
                    self.started = true;
                    f.init_steady(&mut self.state, a, a);
                }
                f.process(&mut self.state, a)
            }
        };
        self.last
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
    /// control tick, in order (the accelerometer's low-pass and the noise carry over). `alpha`
    /// is the tick's value or a sequence of samples evenly spaced over the period, the last at
    /// the tick (the low-pass runs at their rate; keep their number fixed). `a_tip` (m/s^2):
    /// the band-limited tip acceleration, when the caller has it (then `alpha` is not used and
    /// the low-pass does not advance).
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
            None if alpha.cast::<PyFloat>().is_ok() || alpha.cast::<PyInt>().is_ok() => {
                self.band.period(&[self.length * reading(alpha)?])
            }
            None => {
                let mut samples = float_vector(alpha, "alpha")?;
                samples.iter_mut().for_each(|a| *a *= self.length);
                self.band.period(&samples)
            }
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
