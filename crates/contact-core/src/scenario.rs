//! The paper's experiments as ready configurations: the calibrated rig (link, amplifier,
//! sensors), the three environments, and the nine runs plus the 50 ms f_d pulse of Figs. 9-10.
//! Their numbers are [`crate::calibration`]'s (re-exported here), which `docs/calibration.md`
//! derives.

pub use crate::calibration::{
    kelvin_voigt_constants, tip_mass, ACCELERATION_LOOP_GAIN, ACCELEROMETER_CORNER_HZ,
    ACCELEROMETER_GAIN, AMPLIFIER_GAIN, APPROACH_SPEED, CARDBOARD, DT, FORCE_LOOP_GAIN, F_D, G0,
    INERTIA, LINK_LENGTH, SPONGE, STEEL, TACHOMETER_GAIN, VELOCITY_LOOP_GAIN,
};
use crate::controller::{ControllerConfig, Feedback};
use crate::plant::{Environment, PlantConfig};
use crate::sim::{ForceProfile, Pulse, SimConfig};
use num_traits::Float;

/// The three surfaces of the experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Surface {
    /// Elastic (sponge).
    Sponge,
    /// Less elastic (cardboard).
    Cardboard,
    /// Hard (steel plate).
    Steel,
}

impl Surface {
    /// All three, in the paper's order.
    pub const ALL: [Surface; 3] = [Surface::Sponge, Surface::Cardboard, Surface::Steel];

    /// The stable name ("sponge", "cardboard", "steel").
    pub fn name(self) -> &'static str {
        match self {
            Surface::Sponge => "sponge",
            Surface::Cardboard => "cardboard",
            Surface::Steel => "steel",
        }
    }

    /// The surface of a name, if known.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The calibrated Kelvin-Voigt environment (eq. (2)) of this surface.
    pub fn environment<T: Float>(self) -> Environment<T> {
        let (f, zeta) = match self {
            Surface::Sponge => SPONGE,
            Surface::Cardboard => CARDBOARD,
            Surface::Steel => STEEL,
        };
        let (k_e, b_e) = kelvin_voigt_constants(f, zeta);
        Environment::kelvin_voigt(cast(k_e), cast(b_e))
    }
}

fn cast<T: Float>(x: f64) -> T {
    T::from(x).unwrap_or_else(T::zero)
}

impl<T: Float> Environment<T> {
    /// The calibrated sponge (elastic) surface.
    pub fn sponge() -> Self {
        Surface::Sponge.environment()
    }
    /// The calibrated cardboard (less elastic) surface.
    pub fn cardboard() -> Self {
        Surface::Cardboard.environment()
    }
    /// The calibrated steel-plate (hard) surface.
    pub fn steel() -> Self {
        Surface::Steel.environment()
    }
}

/// The calibrated rig in contact with `surface`.
pub fn rig<T: Float>(surface: Surface) -> PlantConfig<T> {
    let mut p = PlantConfig::<T>::default();
    p.link.inertia = cast(INERTIA);
    p.link.length = cast(LINK_LENGTH);
    p.environment = surface.environment();
    p.actuator.gain = cast(AMPLIFIER_GAIN);
    p.sensors.tachometer.gain = cast(TACHOMETER_GAIN);
    p.sensors.accelerometer.gain = cast(ACCELEROMETER_GAIN);
    p.sensors.accelerometer.bandwidth_hz = cast(ACCELEROMETER_CORNER_HZ);
    p.approach_speed = cast(APPROACH_SPEED);
    p
}

/// One of the nine runs of Figs. 4, 5 and 7: `surface` under `feedback`, 1 s.
pub fn paper<T: Float>(surface: Surface, feedback: Feedback) -> SimConfig<T> {
    SimConfig {
        dt: DT,
        duration: 1.0,
        plant: rig(surface),
        controller: ControllerConfig::paper(feedback, F_D),
        force: ForceProfile {
            f_d: cast(F_D),
            pulse: None,
        },
        disturbance: None,
    }
}

/// The pulse experiment of Figs. 9-10: a 50 ms pulse on f_d in the post-contact phase.
pub fn pulse<T: Float>(surface: Surface, feedback: Feedback) -> SimConfig<T> {
    let mut c = paper(surface, feedback);
    c.duration = 1.5;
    c.force.pulse = Some(Pulse {
        start: cast(0.6),
        duration: cast(0.05),
        amplitude: cast(F_D),
    });
    c
}

/// The robust law of `docs/robust-law.md` ([`ControllerConfig::robust`]) on `surface`, 1 s: the
/// same controller on every surface, with the paper's rig, approach and f_d.
pub fn robust<T: Float>(surface: Surface) -> SimConfig<T> {
    let mut c = paper(surface, Feedback::AccelVelocity);
    c.controller = ControllerConfig::robust(F_D);
    c
}

/// The named scenarios: the nine runs of Figs. 4, 5 and 7 (`"<surface>_<feedback>"`, e.g.
/// `"steel_accel_velocity"`) and the four pulse runs of Figs. 9-10
/// (`"pulse_<surface>_<feedback>"` for sponge and steel, velocity and accel_velocity).
pub const NAMES: [&str; 13] = [
    "sponge_integral",
    "sponge_velocity",
    "sponge_accel_velocity",
    "cardboard_integral",
    "cardboard_velocity",
    "cardboard_accel_velocity",
    "steel_integral",
    "steel_velocity",
    "steel_accel_velocity",
    "pulse_sponge_velocity",
    "pulse_sponge_accel_velocity",
    "pulse_steel_velocity",
    "pulse_steel_accel_velocity",
];

/// The scenario of a name in [`NAMES`].
pub fn named<T: Float>(name: &str) -> Option<SimConfig<T>> {
    let (is_pulse, rest) = match name.strip_prefix("pulse_") {
        Some(rest) => (true, rest),
        None => (false, name),
    };
    let (surface, feedback) = rest.split_once('_')?;
    let (surface, feedback) = (Surface::from_name(surface)?, Feedback::from_name(feedback)?);
    if is_pulse {
        (surface != Surface::Cardboard && feedback != Feedback::Integral)
            .then(|| pulse(surface, feedback))
    } else {
        Some(paper(surface, feedback))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_resolves_and_nothing_else_does() {
        for name in NAMES {
            let c = named::<f64>(name).unwrap_or_else(|| panic!("{name}"));
            assert_eq!(
                c.force.pulse.is_some(),
                name.starts_with("pulse_"),
                "{name}"
            );
        }
        for bad in [
            "steel",
            "steel_bogus",
            "pulse_cardboard_velocity",
            "pulse_steel_integral",
            "wood_velocity",
        ] {
            assert!(named::<f64>(bad).is_none(), "{bad}");
        }
        assert_eq!(
            named::<f64>("steel_accel_velocity"),
            Some(paper(Surface::Steel, Feedback::AccelVelocity))
        );
    }

    #[test]
    fn presets_build() {
        for name in NAMES {
            crate::sim::Simulation::new(&named::<f64>(name).unwrap()).unwrap();
            crate::sim::Simulation::new(&named::<f32>(name).unwrap()).unwrap();
        }
        let (k, b) = kelvin_voigt_constants(STEEL.0, STEEL.1);
        assert!(k > 0.0 && b > 0.0);
        assert_eq!(Environment::<f64>::steel(), Surface::Steel.environment());
    }

    #[test]
    fn the_calibrated_kinematics_are_the_rigs() {
        for s in Surface::ALL {
            assert_eq!(
                crate::calibration::kinematics::<f32>(),
                rig::<f32>(s).kinematics()
            );
            assert_eq!(
                crate::calibration::kinematics::<f64>(),
                rig::<f64>(s).kinematics()
            );
        }
        // Rounded through f32, not the f64 constants.
        assert_ne!(
            crate::calibration::kinematics::<f32>().link_length,
            LINK_LENGTH
        );
    }
}
