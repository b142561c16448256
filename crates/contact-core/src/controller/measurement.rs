//! What the controller reads each period: the four sensor signals of Fig. 2. The plant model
//! produces it in simulation and a rig's sensor driver on hardware, so the type lives with the
//! controller that consumes it.

use num_traits::Float;

/// What the controller sees after a period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement<T> {
    /// Joint angle from the encoder, rad (quantised).
    pub position: T,
    /// Joint velocity from the tachometer.
    pub velocity: T,
    /// Joint acceleration from the tip accelerometer: `gain * a_tip / l` with `a_tip` band
    /// limited, quantised and noisy.
    pub acceleration: T,
    /// Sensed force `f_f = k_s f_e + noise`, eq. (3).
    pub force: T,
}

impl<T: Float> Default for Measurement<T> {
    fn default() -> Self {
        let z = T::zero();
        Self {
            position: z,
            velocity: z,
            acceleration: z,
            force: z,
        }
    }
}
