//! The paper's experiments as ready configurations: the calibrated rig (link, amplifier,
//! sensors), the three environments, and the nine runs plus the 50 ms f_d pulse of Figs. 9-10.
//! `docs/calibration.md` derives every number here.

use crate::controller::{ControllerConfig, Feedback};
use crate::plant::{Environment, PlantConfig};
use crate::sim::{ForceProfile, Pulse, SimConfig};
use num_traits::Float;

/// Standard gravity, m/s^2.
pub const G0: f64 = 9.80665;

/// The paper's sampling period, s (1 kHz).
pub const DT: f64 = 1e-3;
/// Desired force, N (Sec. IV-A).
pub const F_D: f64 = 2.9;
/// Approach speed at the link tip, m/s (Sec. IV-A: 0.195 m/s = 36 deg/s).
pub const APPROACH_SPEED: f64 = 0.195;
/// Link length, m: 0.195 m/s at 36 deg/s gives l = 0.195 / (36 pi / 180) = 0.310 m.
pub const LINK_LENGTH: f64 = 0.195 / (36.0 * core::f64::consts::PI / 180.0);
/// Link inertia about the joint, kg m^2: a light end link (effective tip mass J / l^2 = 21 g),
/// the heaviest for which the paper's bounce-free contacts are physically possible at 0.195 m/s
/// (see docs/calibration.md).
pub const INERTIA: f64 = 0.002;
/// Integral force-loop gain `k_amp k_s 48 / l`, 1/s: sets the amplifier gain.
pub const FORCE_LOOP_GAIN: f64 = 15.0;
/// Velocity-loop gain `k_amp k_t / J`, fitted so the velocity loop of Fig. 6 has its 12.5 Hz
/// 3-dB bandwidth.
pub const VELOCITY_LOOP_GAIN: f64 = 1.040_213_613_5;
/// Acceleration-loop gain `k_amp k_acc / J`, fitted so the acceleration loop of Fig. 8 has
/// seven times the velocity loop's bandwidth (eq. (13): `omega_ca >> omega_cv`).
pub const ACCELERATION_LOOP_GAIN: f64 = 0.034_870_949_65;
/// Amplifier gain, N m per volt of command.
pub const AMPLIFIER_GAIN: f64 = FORCE_LOOP_GAIN * LINK_LENGTH / 48.0;
/// Tachometer gain, V per rad/s.
pub const TACHOMETER_GAIN: f64 = VELOCITY_LOOP_GAIN * INERTIA / AMPLIFIER_GAIN;
/// Accelerometer gain, V per rad/s^2 of joint acceleration (about 21 mV/g at the tip).
pub const ACCELEROMETER_GAIN: f64 = ACCELERATION_LOOP_GAIN * INERTIA / AMPLIFIER_GAIN;
/// Corner of the accelerometer's second-order roll-off, Hz: flat within 0.1 dB over the
/// paper's 0-200 Hz sensitive band.
pub const ACCELEROMETER_CORNER_HZ: f64 = 1000.0;

/// Environment of a surface as (closed-loop-calibrated natural frequency Hz, damping ratio) of
/// the link tip mass on eq. (2): k_e = m (2 pi f)^2, B_e = 2 zeta sqrt(k_e m).
pub const SPONGE: (f64, f64) = (14.0, 0.05);
/// Cardboard: (natural frequency Hz, damping ratio).
pub const CARDBOARD: (f64, f64) = (87.0, 0.08);
/// Steel plate, with the sensor and link compliance in series: (natural frequency Hz, damping ratio).
pub const STEEL: (f64, f64) = (121.0, 0.06);

/// Effective tip mass J / l^2, kg.
pub fn tip_mass() -> f64 {
    INERTIA / (LINK_LENGTH * LINK_LENGTH)
}

/// The Kelvin-Voigt constants (k_e N/m, B_e N s/m) of a natural frequency and damping ratio for
/// the calibrated tip mass.
pub fn kelvin_voigt_constants(frequency_hz: f64, zeta: f64) -> (f64, f64) {
    let m = tip_mass();
    let w = 2.0 * core::f64::consts::PI * frequency_hz;
    let k_e = m * w * w;
    (k_e, 2.0 * zeta * libm::sqrt(k_e * m))
}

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
}
