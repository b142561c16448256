//! A run's configuration as the field table sees it ([`Config`]): the nested `SimConfig<f64>`
//! plus the parameters of the contact model that is not selected (so switching
//! `contact_model` back and forth loses nothing), and the paper's presets.

use contact_core::controller::Feedback;
use contact_core::plant::ContactModel;
use contact_core::scenario::{self, Surface};
use contact_core::sim::SimConfig;

/// The contact model selected in a [`Config`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Kelvin-Voigt, eq. (2).
    KelvinVoigt,
    /// Hunt-Crossley.
    HuntCrossley,
}

impl Model {
    /// The `contact_model` name of the model.
    pub fn name(self) -> &'static str {
        match self {
            Model::KelvinVoigt => "kelvin_voigt",
            Model::HuntCrossley => "hunt_crossley",
        }
    }
}

/// A run's configuration with both contact models' parameters kept.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// Everything but the environment model, which [`Config::sim`] fills in.
    pub sim: SimConfig<f64>,
    /// Selected contact model.
    pub model: Model,
    /// Kelvin-Voigt `(k_e, b_e)`.
    pub kv: (f64, f64),
    /// Hunt-Crossley `(k, lambda, n)`.
    pub hc: (f64, f64, f64),
}

impl PartialEq for Config {
    /// Equal when they run the same configuration and keep the same inactive-model parameters
    /// (`sim.plant.environment` itself is only filled in by [`Config::sim`]).
    fn eq(&self, other: &Self) -> bool {
        self.sim() == other.sim()
            && self.model == other.model
            && self.kv == other.kv
            && self.hc == other.hc
    }
}

/// The Kelvin-Voigt `(k_e, b_e)` of the steel surface (the shadow parameters of a scenario
/// built on a Hunt-Crossley contact).
fn steel_kelvin_voigt() -> (f64, f64) {
    match Surface::Steel.environment::<f64>().model {
        ContactModel::KelvinVoigt { k_e, b_e } => (k_e, b_e),
        ContactModel::HuntCrossley { .. } => (f64::NAN, f64::NAN),
    }
}

impl Config {
    /// From a Rust configuration (the Hunt-Crossley shadow defaults to a Hertzian contact).
    pub fn from_sim(sim: SimConfig<f64>) -> Self {
        let (model, kv, hc) = match sim.plant.environment.model {
            ContactModel::KelvinVoigt { k_e, b_e } => {
                (Model::KelvinVoigt, (k_e, b_e), (1e6, 0.0, 1.5))
            }
            ContactModel::HuntCrossley { k, lambda, n } => {
                (Model::HuntCrossley, steel_kelvin_voigt(), (k, lambda, n))
            }
        };
        Self { sim, model, kv, hc }
    }

    /// The Rust configuration this scenario stands for.
    pub fn sim(&self) -> SimConfig<f64> {
        let mut s = self.sim;
        s.plant.environment.model = match self.model {
            Model::KelvinVoigt => ContactModel::KelvinVoigt {
                k_e: self.kv.0,
                b_e: self.kv.1,
            },
            Model::HuntCrossley => ContactModel::HuntCrossley {
                k: self.hc.0,
                lambda: self.hc.1,
                n: self.hc.2,
            },
        };
        s
    }

    /// The preset this configuration reads as an edit of: its surface (for a custom one, the
    /// surface it shares k_e or b_e with, else steel), its feedback, and the pulse run when it
    /// has a pulse. `repr` lists the fields that differ.
    pub fn preset_base(&self) -> Config {
        // A custom surface reads as an edit of the surface it shares k_e or b_e with.
        let shares = |s: &Surface| match s.environment::<f64>().model {
            ContactModel::KelvinVoigt { k_e, b_e } => k_e == self.kv.0 || b_e == self.kv.1,
            ContactModel::HuntCrossley { .. } => false,
        };
        let surface = Surface::from_name(self.environment_name())
            .or_else(|| Surface::ALL.into_iter().find(shares))
            .unwrap_or(Surface::Steel);
        let pulse = self.sim.force.pulse.is_some();
        preset(surface, self.sim.controller.feedback, pulse)
    }

    /// The surface name when the contact model is one of the calibrated surfaces.
    pub fn environment_name(&self) -> &'static str {
        if self.model == Model::KelvinVoigt {
            for s in Surface::ALL {
                if let ContactModel::KelvinVoigt { k_e, b_e } = s.environment::<f64>().model {
                    if (k_e, b_e) == self.kv {
                        return s.name();
                    }
                }
            }
        }
        "custom"
    }
}

/// The preset of Figs. 4, 5 and 7 (or the pulse run of Figs. 9-10).
pub fn preset(surface: Surface, feedback: Feedback, pulse: bool) -> Config {
    let sim = if pulse {
        scenario::pulse::<f64>(surface, feedback)
    } else {
        scenario::paper::<f64>(surface, feedback)
    };
    Config::from_sim(sim)
}

/// The robust preset on `surface` (see `contact_core::scenario::robust`).
pub fn robust_preset(surface: Surface) -> Config {
    Config::from_sim(scenario::robust::<f64>(surface))
}
