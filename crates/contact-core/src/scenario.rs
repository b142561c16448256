//! The paper's experiments as ready configurations: the calibrated rig (link, amplifier,
//! sensors), the three environments, and the nine runs plus the 50 ms f_d pulse of Figs. 9-10.
//! `docs/calibration.md` derives every number here.

use crate::controller::{ControllerConfig, Feedback};
use crate::plant::{Environment, PlantConfig};
use crate::sim::{ForceProfile, Pulse, SimConfig};
use num_traits::Float;

/// Standard gravity, m/s^2 (the accelerometer reads in g).
pub const G0: f64 = 9.80665;

/// The paper's sampling period, s (1 kHz).
pub const DT: f64 = 1e-3;
/// Desired force, N (Sec. IV-A).
pub const F_D: f64 = 2.9;
/// Approach speed at the link tip, m/s (Sec. IV-A: 0.195 m/s = 36 deg/s).
pub const APPROACH_SPEED: f64 = 0.195;
/// Link length, m: 0.195 m/s at 36 deg/s gives l = 0.195 / (36 pi / 180).
pub const LINK_LENGTH: f64 = 0.195 / (36.0 * core::f64::consts::PI / 180.0);
/// Link inertia about the joint, kg m^2 (third link of a direct-drive arm).
pub const INERTIA: f64 = 0.05;
/// Amplifier gain, N m per command unit, fitted so the velocity loop has the 12.5 Hz 3-dB
/// bandwidth of Fig. 6 (`k_amp / J = 1.062 s^-2` per unit).
pub const AMPLIFIER_GAIN: f64 = 1.0622 * INERTIA;
/// Accelerometer output per rad/s^2 of joint acceleration: the tip accelerometer reads in g.
pub const ACCELEROMETER_GAIN: f64 = LINK_LENGTH / G0;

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
        let (k_e, b_e) = match self {
            Surface::Sponge => SPONGE,
            Surface::Cardboard => CARDBOARD,
            Surface::Steel => STEEL,
        };
        Environment::kelvin_voigt(cast(k_e), cast(b_e))
    }
}

/// Sponge: (k_e N/m, B_e N s/m).
pub const SPONGE: (f64, f64) = (4.556e3, 1.0);
/// Cardboard: (k_e N/m, B_e N s/m).
pub const CARDBOARD: (f64, f64) = (1.094e5, 28.0);
/// Steel plate: (k_e N/m, B_e N s/m).
pub const STEEL: (f64, f64) = (2.05e5, 39.0);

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
    p.sensors.accelerometer.gain = cast(ACCELEROMETER_GAIN);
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
    c.duration = 1.2;
    c.force.pulse = Some(Pulse {
        start: cast(0.6),
        duration: cast(0.05),
        amplitude: cast(F_D),
    });
    c
}
