//! Controller and plant stepped together: the closed loop of Fig. 2 around eq. (1)-(2).
//! No allocation, and bit-for-bit deterministic for the same configuration and seed.

use crate::controller::{Controller, ControllerConfig, Measurement, Output};
use crate::error::{check, Error};
use crate::metrics::{ContactTruth, EnergyTerms, Metrics, MetricsConfig, Report, Sample};
use crate::plant::{Plant, PlantConfig, PlantState};
use num_traits::Float;

/// A rectangular pulse added to a signal (the 50 ms f_d pulse of Figs. 9-10, or a torque
/// disturbance tau_n).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pulse<T> {
    /// Start time, s.
    pub start: T,
    /// Length, s.
    pub duration: T,
    /// Height, in the signal's units.
    pub amplitude: T,
}

impl<T: Float> Pulse<T> {
    /// The pulse's value at time `t` (half-open interval `[start, start + duration)`).
    #[inline]
    pub fn at(&self, t: T) -> T {
        if t >= self.start && t < self.start + self.duration {
            self.amplitude
        } else {
            T::zero()
        }
    }

    fn validate(
        &self,
        start: &'static str,
        duration: &'static str,
        amplitude: &'static str,
    ) -> Result<(), Error> {
        check::non_negative(start, self.start)?;
        check::non_negative(duration, self.duration)?;
        check::finite(amplitude, self.amplitude)?;
        Ok(())
    }
}

/// The desired force f_d(t): a constant with an optional pulse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceProfile<T> {
    /// The constant desired force, N (paper: 2.9).
    pub f_d: T,
    /// An optional pulse on top (paper: 50 ms).
    pub pulse: Option<Pulse<T>>,
}

impl<T: Float> ForceProfile<T> {
    /// f_d at time `t`.
    #[inline]
    pub fn at(&self, t: T) -> T {
        self.f_d + self.pulse.map_or(T::zero(), |p| p.at(t))
    }
}

/// Everything a closed-loop run needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<T> {
    /// Control period, s (paper: 1e-3).
    pub dt: f64,
    /// Length of the run, s.
    pub duration: f64,
    /// The rig: link, environment, sensors, actuator, initial gap.
    pub plant: PlantConfig<T>,
    /// The controller.
    pub controller: ControllerConfig,
    /// The desired force.
    pub force: ForceProfile<T>,
    /// An optional torque disturbance tau_n of eq. (1), N m.
    pub disturbance: Option<Pulse<T>>,
}

impl<T: Float> SimConfig<T> {
    /// Number of control ticks in the run.
    pub fn ticks(&self) -> u64 {
        libm::round(self.duration / self.dt) as u64
    }

    /// Checks the run-level fields (the parts validate themselves when built). The desired
    /// force `f_d` must be positive (the metrics measure against it, the mode thresholds are
    /// fractions of it), and `f_d` and `f_d` plus the pulse must lie within the force sensor's
    /// valid range (`controller.sensor_range.force`): a force that cannot be read cannot be
    /// tracked.
    pub fn validate(&self) -> Result<(), Error> {
        check::positive("dt", self.dt)?;
        check::positive("duration", self.duration)?;
        check::positive("f_d", self.force.f_d)?;
        let range = self.controller.sensor_range.force;
        let f_d = self.force.f_d.to_f64().unwrap_or(f64::NAN);
        if f_d > range {
            return Err(Error::OutOfRange { param: "f_d" });
        }
        if let Some(p) = &self.force.pulse {
            p.validate("pulse.start", "pulse.duration", "pulse.amplitude")?;
            let peak = f_d + p.amplitude.to_f64().unwrap_or(f64::NAN);
            if peak.abs() > range {
                return Err(Error::OutOfRange {
                    param: "pulse.amplitude",
                });
            }
        }
        if let Some(p) = &self.disturbance {
            p.validate(
                "disturbance.start",
                "disturbance.duration",
                "disturbance.amplitude",
            )?;
        }
        Ok(())
    }
}

impl<T: Float + Default> SimConfig<T> {
    /// The controller of this loop, as [`Simulation::new`] builds it: the controller settings
    /// with the rig's link length and tachometer gain and the period `dt`. A controller stepped
    /// by another loop (another plant, a Python driver) is built here so it is the same one.
    ///
    /// # Errors
    /// As [`Controller::new`]; the run-level fields are checked by [`SimConfig::validate`].
    pub fn build_controller(&self) -> Result<Controller<T>, Error> {
        Controller::new(&self.controller, &self.plant.kinematics(), self.dt)
    }
}

/// What the plant really did at a tick (not seen by the controller).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Truth<T> {
    /// Joint angle, rad.
    pub theta: T,
    /// Joint velocity, rad/s.
    pub omega: T,
    /// Joint acceleration, rad/s^2.
    pub alpha: T,
    /// Tip penetration of the surface, m (negative: gap).
    pub x: T,
    /// Reaction force f_e of eq. (2), N.
    pub f_e: T,
    /// Applied torque after actuator saturation, N m.
    pub tau_a: T,
    /// Tip touching the surface.
    pub in_contact: bool,
}

impl<T: Copy> Truth<T> {
    /// The truth of a plant state.
    pub fn of(s: &PlantState<T>) -> Self {
        Self {
            theta: s.theta,
            omega: s.omega,
            alpha: s.alpha,
            x: s.x,
            f_e: s.f_e,
            tau_a: s.tau_a,
            in_contact: s.in_contact,
        }
    }
}

/// The energy terms of eqs. (5)-(6) of a plant so far.
pub fn energy_terms<T: Float>(plant: &Plant<T>) -> EnergyTerms<T> {
    let s = plant.state();
    EnergyTerms {
        e_i: plant.initial_kinetic_energy(),
        e_a: s.work_actuator,
        e_c: s.work_contact,
        e_r: plant.kinetic_energy(),
        e_other: s.work_friction + s.work_disturbance,
    }
}

/// The plant's own contact counts so far (crossings out of the surface and the time off it
/// after the first contact, located between samples), for [`Report::with_truth`].
pub fn contact_truth<T: Float>(plant: &Plant<T>) -> ContactTruth<T> {
    let s = plant.state();
    ContactTruth {
        bounces: s.contact_exits,
        time_out_of_contact: s.time_off_surface,
    }
}

/// One tick of a run: what was read, what was commanded, what happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickRecord<T> {
    /// Tick index.
    pub tick: u64,
    /// Time, s.
    pub t: T,
    /// The measurement the controller read.
    pub measurement: Measurement<T>,
    /// f_d(t).
    pub force_desired: T,
    /// Torque disturbance tau_n(t).
    pub disturbance: T,
    /// The controller's output.
    pub output: Output<T>,
    /// The plant's true state at `t`.
    pub truth: Truth<T>,
}

/// Controller + plant + metrics.
#[derive(Clone, Debug)]
pub struct Simulation<T> {
    config: SimConfig<T>,
    plant: Plant<T>,
    controller: Controller<T>,
    metrics: Metrics<T>,
    tick: u64,
    ticks: u64,
}

impl<T: Float + Default> Simulation<T> {
    /// Build and validate the whole loop.
    pub fn new(config: &SimConfig<T>) -> Result<Self, Error> {
        config.validate()?;
        let dt_t = T::from(config.dt).ok_or(Error::NonFinite { param: "dt" })?;
        let plant = Plant::new(&config.plant, dt_t)?;
        let controller = config.build_controller()?;
        let metrics = Metrics::new(MetricsConfig::new(config.force.f_d, dt_t))?;
        Ok(Self {
            config: *config,
            plant,
            controller,
            metrics,
            tick: 0,
            ticks: config.ticks(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig<T> {
        &self.config
    }

    /// The plant.
    pub fn plant(&self) -> &Plant<T> {
        &self.plant
    }

    /// The controller.
    pub fn controller(&self) -> &Controller<T> {
        &self.controller
    }

    /// Ticks run so far.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Ticks in the whole run.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// True once `duration` has been simulated.
    pub fn is_done(&self) -> bool {
        self.tick >= self.ticks
    }

    /// Time of the next tick, s.
    pub fn time(&self) -> T {
        T::from(self.tick as f64 * self.config.dt).unwrap_or_else(T::zero)
    }

    /// One control period: read, update, write, integrate. `None` once the run is complete.
    #[inline]
    pub fn step(&mut self) -> Option<TickRecord<T>> {
        if self.is_done() {
            return None;
        }
        Some(self.advance())
    }

    /// Run to the end, handing every tick to `sink`; returns the metrics.
    pub fn run(&mut self, mut sink: impl FnMut(&TickRecord<T>)) -> Report<T> {
        // The tick body is inlined here (not a call to `step`), so a sink that reads only a
        // few fields (or none, as a sweep's) lets the compiler drop building the rest.
        while !self.is_done() {
            let r = self.advance();
            sink(&r);
        }
        self.report()
    }

    /// The tick itself (the run is not done).
    #[inline(always)]
    fn advance(&mut self) -> TickRecord<T> {
        let t = self.time();
        let measurement = self.plant.measurement();
        let force_desired = self.config.force.at(t);
        let disturbance = self.config.disturbance.map_or(T::zero(), |p| p.at(t));
        let truth = Truth::of(self.plant.state());
        self.metrics.update(&Sample {
            t,
            force: measurement.force,
            force_desired,
            in_contact: truth.in_contact,
            energy: Some(self.energy()),
        });
        let output = self.controller.update(&measurement, force_desired);
        self.plant.step(output.command, disturbance);
        let record = TickRecord {
            tick: self.tick,
            t,
            measurement,
            force_desired,
            disturbance,
            output,
            truth,
        };
        self.tick += 1;
        record
    }

    /// The energy terms of eqs. (5)-(6) so far.
    pub fn energy(&self) -> EnergyTerms<T> {
        energy_terms(&self.plant)
    }

    /// The metrics of the run so far, with the plant's own contact counts
    /// ([`Report::with_truth`]: up to the end of the last period run); after a controller
    /// fault its verdict is [`Verdict::Fault`](crate::metrics::Verdict::Fault)
    /// ([`Report::with_fault`]).
    pub fn report(&self) -> Report<T> {
        let report = self.metrics.report().with_truth(contact_truth(&self.plant));
        match self.controller.fault() {
            Some(e) => {
                let at = T::from(e.tick as f64 * self.config.dt).unwrap_or_else(T::zero);
                report.with_fault(at)
            }
            None => report,
        }
    }
}
