//! The paper's rig in numbers: the sampling period, the desired force and approach speed, the
//! link, the amplifier and sensor gains and the three surfaces, calibrated so that the model
//! reproduces the paper's figures (`docs/calibration.md` derives every number here). Plain
//! constants, without the plant model: the controller on a microcontroller takes its
//! [`kinematics`] from here, and `contact_core::scenario` (feature `sim`) builds the plant and the
//! paper's runs from the same numbers.

use crate::controller::Kinematics;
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

/// The calibrated rig's [`Kinematics`] as a controller with samples of type `T` sees them: the
/// link length and the tachometer gain rounded to `T` (as the plant configuration
/// `scenario::rig::<T>` holds them) and widened back to `f64`, the controller's design
/// precision. A value `T` cannot hold is NaN, which [`Kinematics::validate`] refuses.
pub fn kinematics<T: Float>() -> Kinematics {
    let round = |x: f64| T::from(x).and_then(|t| t.to_f64()).unwrap_or(f64::NAN);
    Kinematics {
        link_length: round(LINK_LENGTH),
        tachometer_gain: round(TACHOMETER_GAIN),
    }
}
