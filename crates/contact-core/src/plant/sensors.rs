//! Sensor models: force sensor (eq. (3)), tachometer, tip accelerometer, encoder.

use crate::controller::Measurement;
use crate::error::{check, Error};
use crate::rng::Noise;
use num_traits::Float;

/// The force sensor at the tip: `f_f = k_s f_e + noise` (eq. (3)).
///
/// Defaults: `gain` = 1, `noise` = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceSensor<T> {
    /// Sensor gain `k_s`, sensed units per N.
    pub gain: T,
    /// Standard deviation of additive Gaussian noise, sensed units.
    pub noise: T,
}

impl<T: Float> Default for ForceSensor<T> {
    fn default() -> Self {
        Self {
            gain: T::one(),
            noise: T::zero(),
        }
    }
}

/// The joint tachometer: `gain * θ' + noise`.
///
/// Defaults: `gain` = 1, `noise` = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tachometer<T> {
    /// Gain, sensed units per rad/s.
    pub gain: T,
    /// Standard deviation of additive Gaussian noise, sensed units.
    pub noise: T,
}

impl<T: Float> Default for Tachometer<T> {
    fn default() -> Self {
        Self {
            gain: T::one(),
            noise: T::zero(),
        }
    }
}

/// The linear accelerometer at the link tip: it senses `l θ''` through a 2nd-order Butterworth
/// low-pass at `bandwidth_hz` (the paper's 0-200 Hz band), quantised to `resolution` (the
/// paper's 1e-5 g), plus noise; reported in joint units, `gain * a / l`.
///
/// Defaults: `gain` = 1, `bandwidth_hz` = 200, `resolution` = 1e-5 * 9.80665 m/s^2, `noise` = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Accelerometer<T> {
    /// Gain applied to the joint acceleration, sensed units per rad/s^2.
    pub gain: T,
    /// -3 dB bandwidth of the 2nd-order Butterworth low-pass, Hz; must lie below the Nyquist
    /// frequency of the integration sub-step rate.
    pub bandwidth_hz: T,
    /// Quantisation step of the tip acceleration, m/s^2 (round to nearest); 0 = none.
    pub resolution: T,
    /// Standard deviation of additive Gaussian noise on the tip acceleration, m/s^2.
    pub noise: T,
}

impl<T: Float> Default for Accelerometer<T> {
    fn default() -> Self {
        Self {
            gain: T::one(),
            bandwidth_hz: super::c(200.0),
            resolution: super::c(1e-5 * 9.80665),
            noise: T::zero(),
        }
    }
}

/// The joint encoder: the angle rounded to `2 pi / counts_per_rev`.
///
/// Default: `counts_per_rev` = 0 (ideal, no quantisation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoder<T> {
    /// Counts per revolution; 0 = ideal.
    pub counts_per_rev: T,
}

impl<T: Float> Default for Encoder<T> {
    fn default() -> Self {
        Self {
            counts_per_rev: T::zero(),
        }
    }
}

/// All sensors of the link (Fig. 3 of the paper).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sensors<T> {
    /// Tip force sensor.
    pub force: ForceSensor<T>,
    /// Joint tachometer.
    pub tachometer: Tachometer<T>,
    /// Tip linear accelerometer.
    pub accelerometer: Accelerometer<T>,
    /// Joint encoder.
    pub encoder: Encoder<T>,
}

impl<T: Float> Default for Sensors<T> {
    fn default() -> Self {
        Self {
            force: ForceSensor::default(),
            tachometer: Tachometer::default(),
            accelerometer: Accelerometer::default(),
            encoder: Encoder::default(),
        }
    }
}

/// Largest magnitude of a sensor gain or noise level, `1e100`: far beyond any real sensor, and
/// small enough that the reading of any state the plant can reach stays finite.
pub const MAX_SENSOR_SCALE: f64 = 1e100;

/// `x` finite with `|x| <= MAX_SENSOR_SCALE` (`OutOfRange` above it).
fn scale<T: Float>(param: &'static str, x: T) -> Result<T, Error> {
    check::finite(param, x)?;
    if x.abs() > super::c(MAX_SENSOR_SCALE) {
        return Err(Error::OutOfRange { param });
    }
    Ok(x)
}

/// A quantisation step: zero (none) or a normal positive number. A subnormal step is below any
/// real resolution and overflows `x / step`.
fn step<T: Float>(param: &'static str, x: T) -> Result<T, Error> {
    check::non_negative(param, x)?;
    if x != T::zero() && !x.is_normal() {
        return Err(Error::OutOfRange { param });
    }
    Ok(x)
}

impl<T: Float> Sensors<T> {
    /// Checks every field (`"sensors.force.gain"`, ..., `"sensors.accelerometer.bandwidth_hz"`)
    /// given the integration sub-step `h` (s): the accelerometer band must lie below `1 / (2 h)`;
    /// gains and noise levels at most [`MAX_SENSOR_SCALE`] in magnitude; the accelerometer
    /// resolution zero or normal (not subnormal).
    pub fn validate(&self, h: T) -> Result<(), Error> {
        scale("sensors.force.gain", self.force.gain)?;
        check::non_negative("sensors.force.noise", self.force.noise)?;
        scale("sensors.force.noise", self.force.noise)?;
        scale("sensors.tachometer.gain", self.tachometer.gain)?;
        check::non_negative("sensors.tachometer.noise", self.tachometer.noise)?;
        scale("sensors.tachometer.noise", self.tachometer.noise)?;
        let a = &self.accelerometer;
        scale("sensors.accelerometer.gain", a.gain)?;
        check::positive("sensors.accelerometer.bandwidth_hz", a.bandwidth_hz)?;
        if a.bandwidth_hz * super::c(2.0) * h >= T::one() {
            return Err(Error::AboveNyquist {
                param: "sensors.accelerometer.bandwidth_hz",
            });
        }
        step("sensors.accelerometer.resolution", a.resolution)?;
        check::non_negative("sensors.accelerometer.noise", a.noise)?;
        scale("sensors.accelerometer.noise", a.noise)?;
        check::non_negative(
            "sensors.encoder.counts_per_rev",
            self.encoder.counts_per_rev,
        )?;
        Ok(())
    }
}

impl<T: Float> Sensors<T> {
    /// The reading of a true state: the joint angle `theta` through the encoder, the velocity
    /// `omega` through the tachometer, the force `f_e` through the force sensor, and the
    /// accelerometer's band-limited tip acceleration `a_tip` (m/s^2, the output of its low-pass)
    /// quantised, noisy and reported in joint units for a link of length `length`. The plant
    /// reads its own state through this, so any other mechanics read through it is measured
    /// alike; the noise is drawn in a fixed order (force, velocity, acceleration).
    pub fn read(
        &self,
        noise: &mut Noise,
        theta: T,
        omega: T,
        a_tip: T,
        f_e: T,
        length: T,
    ) -> Measurement<T> {
        let force = self.force.gain * f_e + noise.gaussian(self.force.noise);
        let velocity = self.tachometer.gain * omega + noise.gaussian(self.tachometer.noise);
        let acc = &self.accelerometer;
        let a_tip = quantise(a_tip, acc.resolution) + noise.gaussian(acc.noise);
        Measurement {
            position: self.encoder.read(theta),
            velocity,
            acceleration: acc.gain * a_tip / length,
            force,
        }
    }
}

/// Rounds `x` to the nearest multiple of `step` (`step == 0` leaves `x` alone). Where `x / step`
/// is beyond 2^52 every representable value is already a whole number of steps to within
/// rounding, so `x` is returned rather than overflowing `x / step`.
pub(crate) fn quantise<T: Float>(x: T, step: T) -> T {
    if step > T::zero() {
        let q = x / step;
        if q.abs() < super::c(4_503_599_627_370_496.0) {
            q.round() * step
        } else {
            x
        }
    } else {
        x
    }
}

impl<T: Float> Encoder<T> {
    /// The encoder reading of the angle `theta` (rad).
    pub fn read(&self, theta: T) -> T {
        if self.counts_per_rev > T::zero() {
            quantise(
                theta,
                super::c::<T>(core::f64::consts::TAU) / self.counts_per_rev,
            )
        } else {
            theta
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantise_rounds_to_nearest() {
        assert_eq!(quantise(0.26, 0.1), 0.30000000000000004);
        assert_eq!(quantise(-0.24, 0.1), -0.2);
        assert_eq!(quantise(0.26, 0.0), 0.26);
        // A ratio beyond 2^52 (or one that overflows) leaves the value alone, never infinite.
        assert_eq!(quantise(1e300, 1e-300), 1e300);
        assert_eq!(quantise(3.0, f64::MIN_POSITIVE), 3.0);
        let e = Encoder {
            counts_per_rev: 4.0,
        };
        assert_eq!(e.read(1.0), core::f64::consts::FRAC_PI_2);
        assert_eq!(e.read(0.7), 0.0);
    }

    #[test]
    fn validation_names_fields() {
        let h = 1e-3 / 20.0;
        let ok = Sensors::<f64>::default();
        assert!(ok.validate(h).is_ok());
        let mut s = ok;
        s.accelerometer.bandwidth_hz = -1.0;
        assert_eq!(
            s.validate(h),
            Err(Error::NotPositive {
                param: "sensors.accelerometer.bandwidth_hz"
            })
        );
        s.accelerometer.bandwidth_hz = 10_000.0; // Nyquist of 20 kHz sub-steps
        assert_eq!(
            s.validate(h),
            Err(Error::AboveNyquist {
                param: "sensors.accelerometer.bandwidth_hz"
            })
        );
        let mut s = ok;
        s.force.gain = f64::NAN;
        assert_eq!(s.validate(h).unwrap_err().param(), "sensors.force.gain");
        let mut s = ok;
        s.tachometer.noise = -1.0;
        assert_eq!(
            s.validate(h).unwrap_err().param(),
            "sensors.tachometer.noise"
        );
        let mut s = ok;
        s.accelerometer.resolution = -1.0;
        assert_eq!(
            s.validate(h).unwrap_err().param(),
            "sensors.accelerometer.resolution"
        );
        let mut s = ok;
        s.accelerometer.resolution = 1e-320;
        assert_eq!(
            s.validate(h),
            Err(Error::OutOfRange {
                param: "sensors.accelerometer.resolution"
            })
        );
        for field in [
            "force.gain",
            "force.noise",
            "tachometer.gain",
            "accelerometer.noise",
        ] {
            let mut s = ok;
            match field {
                "force.gain" => s.force.gain = 1e308,
                "force.noise" => s.force.noise = 1e308,
                "tachometer.gain" => s.tachometer.gain = -1e101,
                _ => s.accelerometer.noise = 1e101,
            }
            let e = s.validate(h).unwrap_err();
            assert_eq!(e.param().strip_prefix("sensors."), Some(field));
        }
        let mut s = ok;
        s.encoder.counts_per_rev = f64::INFINITY;
        assert_eq!(
            s.validate(h).unwrap_err().param(),
            "sensors.encoder.counts_per_rev"
        );
    }
}
