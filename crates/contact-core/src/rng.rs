//! Seeded, reproducible noise for the sensor models: xoshiro256++ (from `rand_xoshiro`) and a
//! Box-Muller normal deviate. The same seed gives the same sequence on every target.

use num_traits::Float;
use rand_xoshiro::rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// A deterministic Gaussian noise source.
#[derive(Clone, Debug)]
pub struct Noise {
    rng: Xoshiro256PlusPlus,
    spare: Option<f64>,
}

impl Noise {
    /// A source seeded with `seed`; equal seeds give bit-identical sequences.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            spare: None,
        }
    }

    /// A uniform deviate in `(0, 1]`, never zero (so `ln` below is finite).
    fn uniform(&mut self) -> f64 {
        // 53 random mantissa bits, shifted into (0, 1].
        ((self.rng.next_u64() >> 11) as f64 + 1.0) * (1.0 / 9_007_199_254_740_992.0)
    }

    /// A standard normal deviate (Box-Muller, both values used).
    pub fn standard_normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let r = libm::sqrt(-2.0 * libm::log(self.uniform()));
        let phi = 2.0 * core::f64::consts::PI * self.uniform();
        self.spare = Some(r * libm::sin(phi));
        r * libm::cos(phi)
    }

    /// A normal deviate with standard deviation `sigma`; draws nothing when `sigma == 0`, so
    /// noise that is switched off costs nothing and does not disturb the other channels.
    pub fn gaussian<T: Float>(&mut self, sigma: T) -> T {
        if sigma == T::zero() {
            return T::zero();
        }
        sigma * T::from(self.standard_normal()).unwrap_or_else(T::zero)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_sequence() {
        let (mut a, mut b) = (Noise::new(7), Noise::new(7));
        for _ in 0..100 {
            assert_eq!(a.standard_normal().to_bits(), b.standard_normal().to_bits());
        }
        let mut c = Noise::new(8);
        assert_ne!(Noise::new(7).standard_normal(), c.standard_normal());
    }

    #[test]
    fn moments_are_standard() {
        let mut n = Noise::new(1);
        let k = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..k {
            let z = n.standard_normal();
            s += z;
            s2 += z * z;
        }
        let mean = s / k as f64;
        let var = s2 / k as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
    }

    #[test]
    fn zero_sigma_draws_nothing() {
        let mut a = Noise::new(3);
        let mut b = Noise::new(3);
        assert_eq!(a.gaussian(0.0f64), 0.0);
        assert_eq!(a.standard_normal(), b.standard_normal());
    }
}
