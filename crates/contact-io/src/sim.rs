//! The `sim` backend: the contact-core plant of eqs. (1)-(3) behind the [`Rig`] trait, and the
//! [`Simulated`] capability: what only a simulation knows about a tick (ground truth, the energy
//! terms, the disturbance), which [`crate::Runner::run_simulated`] records and feeds to the
//! metrics.
//!
//! A tick is `read` (the plant's measurement at `t_k`) then `write` (zero-order hold of the
//! command over one period, with the disturbance tau_n(t_k)), exactly as
//! [`contact_core::sim::Simulation::step`] does, so a run through the runner equals a
//! `Simulation` bit for bit.

use crate::hal::{ErrorType, Rig};
use contact_core::controller::Measurement;
use contact_core::metrics::{ContactTruth, EnergyTerms};
use contact_core::plant::Plant;
use contact_core::sim::{Pulse, SimConfig, Truth};
use core::convert::Infallible;

/// What a simulated backend knows about the tick about to run, beyond what its sensors read.
/// The runner asks before [`Rig::write`] advances the backend.
pub trait Simulated {
    /// The torque disturbance tau_n acting at this tick.
    fn disturbance(&self) -> f64;
    /// The plant's true state at this tick.
    fn truth(&self) -> Truth<f64>;
    /// The energy terms of eqs. (5)-(6) so far, for the metrics' energy balance, when the
    /// backend integrates them (a replayed loop may not).
    fn energy(&self) -> Option<EnergyTerms<f64>> {
        None
    }
    /// The plant's own contact counts so far (crossings out of the surface located between
    /// samples, time off it after the first contact), for the report beside the sampled
    /// counts ([`contact_core::metrics::Report::with_truth`]), when the backend integrates
    /// the contact itself (a replayed loop only has its samples).
    fn contact_truth(&self) -> Option<ContactTruth<f64>> {
        None
    }
}

impl<T: Simulated + ?Sized> Simulated for &mut T {
    fn disturbance(&self) -> f64 {
        T::disturbance(self)
    }
    fn truth(&self) -> Truth<f64> {
        T::truth(self)
    }
    fn energy(&self) -> Option<EnergyTerms<f64>> {
        T::energy(self)
    }
    fn contact_truth(&self) -> Option<ContactTruth<f64>> {
        T::contact_truth(self)
    }
}

/// Implements [`Simulated`] for a wrapper backend `$wrapper<R>` by the backend in its field
/// `inner`, method by method, so every wrapper passes every capability through (a method
/// added to the trait is forwarded here once, not left at its default in one wrapper).
#[cfg(any(feature = "fault", feature = "serial"))]
macro_rules! simulated_by_inner {
    ($wrapper:ident) => {
        impl<R: $crate::sim::Simulated> $crate::sim::Simulated for $wrapper<R> {
            fn disturbance(&self) -> f64 {
                $crate::sim::Simulated::disturbance(&self.inner)
            }
            fn truth(&self) -> contact_core::sim::Truth<f64> {
                $crate::sim::Simulated::truth(&self.inner)
            }
            fn energy(&self) -> Option<contact_core::metrics::EnergyTerms<f64>> {
                $crate::sim::Simulated::energy(&self.inner)
            }
            fn contact_truth(&self) -> Option<contact_core::metrics::ContactTruth<f64>> {
                $crate::sim::Simulated::contact_truth(&self.inner)
            }
        }
    };
}
#[cfg(any(feature = "fault", feature = "serial"))]
pub(crate) use simulated_by_inner;

/// The simulated rig: a [`Plant`] built from a [`SimConfig`], with its disturbance pulse.
#[derive(Clone, Debug)]
pub struct SimRig {
    plant: Plant<f64>,
    dt: f64,
    disturbance: Option<Pulse<f64>>,
    tick: u64,
    last_command: f64,
}

impl SimRig {
    /// Build the plant of `config` (validated by contact-core).
    pub fn new(config: &SimConfig<f64>) -> Result<Self, contact_core::Error> {
        config.validate()?;
        Ok(Self {
            plant: Plant::new(&config.plant, config.dt)?,
            dt: config.dt,
            disturbance: config.disturbance,
            tick: 0,
            last_command: 0.0,
        })
    }

    /// The plant.
    pub fn plant(&self) -> &Plant<f64> {
        &self.plant
    }

    /// Ticks completed (commands written).
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The last command applied (zero after [`Rig::stop`]).
    pub fn last_command(&self) -> f64 {
        self.last_command
    }

    /// Time of the current tick, s: computed as `Simulation::time` does, for bit equality.
    fn t(&self) -> f64 {
        self.tick as f64 * self.dt
    }
}

impl ErrorType for SimRig {
    type Error = Infallible;
}

impl Rig for SimRig {
    #[inline]
    fn read(&mut self) -> Result<Measurement<f64>, Infallible> {
        Ok(self.plant.measurement())
    }

    /// Hold `command` for one period and integrate the plant (advances time by `dt`).
    #[inline]
    fn write(&mut self, command: f64) -> Result<(), Infallible> {
        let tau_n = self.disturbance.map_or(0.0, |p| p.at(self.t()));
        self.plant.step(command, tau_n);
        self.last_command = command;
        self.tick += 1;
        Ok(())
    }

    /// Zero torque from now on. The simulated plant is not advanced: time only moves with
    /// [`Rig::write`].
    fn stop(&mut self) -> Result<(), Infallible> {
        self.last_command = 0.0;
        Ok(())
    }

    fn time(&self) -> Option<f64> {
        Some(self.t())
    }
}

impl Simulated for SimRig {
    fn disturbance(&self) -> f64 {
        self.disturbance.map_or(0.0, |p| p.at(self.t()))
    }

    fn truth(&self) -> Truth<f64> {
        Truth::of(self.plant.state())
    }

    fn energy(&self) -> Option<EnergyTerms<f64>> {
        Some(contact_core::sim::energy_terms(&self.plant))
    }

    fn contact_truth(&self) -> Option<ContactTruth<f64>> {
        Some(contact_core::sim::contact_truth(&self.plant))
    }
}
