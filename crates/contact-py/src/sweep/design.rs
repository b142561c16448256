//! Validation that scales with designs, not rows. Validating a row designs its filters (the
//! Tustin images of the four laws, the accelerometer and the plant), some microseconds a row;
//! but the seed, the run's duration and the sensor noise levels change no design: contact-core
//! checks each of them alone (`duration` finite and positive, a noise level finite,
//! non-negative and at most `MAX_SENSOR_SCALE`; any seed), and nothing else reads them before
//! the run. So a row is valid exactly when its design (the row with those fields at fixed valid
//! values, [`design_key`]) is valid and each of them is ([`free_value_ok`]): a sweep over
//! ten million seeds validates one design and ten million integers.

use crate::fields::{Config, Value};
use contact_core::plant::MAX_SENSOR_SCALE;

/// The fields that change no design, in field-table order.
pub const DESIGN_FREE: [&str; 5] = [
    "duration",
    "force_noise",
    "tachometer_noise",
    "accelerometer_noise",
    "seed",
];

/// True for a field of [`DESIGN_FREE`].
pub fn is_free(name: &str) -> bool {
    DESIGN_FREE.contains(&name)
}

/// Whether contact-core accepts value `v` of the design-free field `name`, which it checks
/// alone (the same checks, in `SimConfig::validate` and `Sensors::validate`).
pub fn free_value_ok(name: &str, v: &Value) -> bool {
    match (name, v) {
        ("seed", Value::U(_)) => true,
        ("duration", Value::F(x)) => x.is_finite() && *x > 0.0,
        (_, Value::F(x)) => x.is_finite() && *x >= 0.0 && x.abs() <= MAX_SENSOR_SCALE,
        _ => false,
    }
}

/// `c` with its design-free fields at fixed valid values: rows with one key share a design,
/// valid or not.
pub fn design_key(c: &Config) -> Config {
    let mut k = *c;
    k.sim.duration = 1.0;
    k.sim.plant.seed = 0;
    let s = &mut k.sim.plant.sensors;
    s.force.noise = 0.0;
    s.tachometer.noise = 0.0;
    s.accelerometer.noise = 0.0;
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{field, preset, FIELDS};
    use crate::scenario::validate;
    use contact_core::controller::Feedback;
    use contact_core::scenario::Surface;

    /// Whether the design-free fields of `c` are all valid.
    fn free_fields_ok(c: &Config) -> bool {
        FIELDS
            .iter()
            .filter(|f| is_free(f.name))
            .all(|f| free_value_ok(f.name, &(f.get)(c)))
    }

    /// Hostile values of the design-free fields.
    fn free_values(name: &str) -> Vec<Value> {
        if name == "seed" {
            return [0, 1, u64::MAX].map(Value::U).to_vec();
        }
        [
            0.0,
            -0.0,
            -1.0,
            5e-324,
            1e-3,
            2.0,
            1e100,
            1e101,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ]
        .map(Value::F)
        .to_vec()
    }

    #[test]
    fn the_key_and_the_free_fields_decide_validity_as_the_whole_row_does() {
        // Designs that are valid, and some that are not (a negative stiffness, a period whose
        // accelerometer is above Nyquist, a law with a zero denominator).
        let mut designs = Vec::new();
        for (surface, feedback) in [
            (Surface::Steel, Feedback::AccelVelocity),
            (Surface::Sponge, Feedback::Velocity),
        ] {
            let base = preset(surface, feedback, false);
            designs.push(base);
            for (name, v) in [
                ("k_e", Value::F(-1.0)),
                ("dt", Value::F(0.5)),
                ("g_f", Value::Tf(vec![1.0], vec![0.0])),
            ] {
                let mut c = base;
                if (field(name).unwrap().set)(&mut c, v).is_ok() {
                    designs.push(c);
                }
            }
        }
        let mut checked = 0;
        for d in &designs {
            for name in DESIGN_FREE {
                for v in free_values(name) {
                    let mut c = *d;
                    (field(name).unwrap().set)(&mut c, v.clone()).unwrap();
                    let whole = validate(&c).is_ok();
                    let split = validate(&design_key(&c)).is_ok() && free_fields_ok(&c);
                    assert_eq!(whole, split, "{name} = {v:?} on a design");
                    checked += 1;
                }
            }
        }
        assert!(checked > 100);
        assert!(designs.iter().any(|d| validate(d).is_err()));
    }

    #[test]
    fn the_free_fields_are_fields_of_the_table() {
        for name in DESIGN_FREE {
            assert!(field(name).is_some(), "{name}");
        }
    }
}
