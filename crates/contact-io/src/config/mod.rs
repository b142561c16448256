//! The full configuration of a run as JSON, for the recording's metadata, and back
//! ([`from_json`]): a recording replays as the run it was. Every field of [`SimConfig`] is
//! written and read: the destructurings below have no `..`, so a new field in contact-core fails
//! to compile here until it is recorded too. Numbers follow the crate's one convention (see
//! [`crate::recorder::schema`]): non-finite ones, e.g. an unlimited command, are the strings
//! `"inf"`, `"-inf"`, `"nan"`, and every value reads back bit for bit.
//!
//! The submodules: [`write`] (to JSON), [`read`] (back, strictly, through the field reader of
//! `object`) and [`error`] (what reading back refuses).

mod error;
mod object;
mod read;
mod write;

pub use error::ConfigError;
pub use read::from_json;
pub use write::{config_json, config_value, controller_json, plant_json};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recorder::schema::number_value as number;
    use contact_core::controller::Feedback;
    use contact_core::controller::Topology;
    use contact_core::plant::ContactModel;
    use contact_core::scenario::{paper, Surface};
    use contact_core::sim::{Pulse, SimConfig};
    use serde_json::{json, Value};

    #[test]
    fn every_field_is_written_and_round_trips() {
        let mut c = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
        c.plant.seed = u64::MAX;
        c.disturbance = Some(Pulse {
            start: 0.1,
            duration: 0.05,
            amplitude: -0.25,
        });
        let v: Value = serde_json::from_str(&config_json(&c)).unwrap();
        assert_eq!(v["dt"], json!(c.dt));
        assert_eq!(v["plant"]["seed"], json!(u64::MAX.to_string()));
        assert_eq!(v["plant"]["link"]["inertia"], json!(c.plant.link.inertia));
        assert_eq!(v["controller"]["feedback"], json!("accel_velocity"));
        assert_eq!(
            v["controller"]["laws"]["g_a"]["den"][2],
            json!(c.controller.laws.g_a.den[2])
        );
        assert_eq!(v["disturbance"]["amplitude"], json!(-0.25));
        assert_eq!(
            v["controller"]["command_max"],
            number(c.controller.command_max)
        );
        // Leaves count: a dropped field shows up as a smaller count.
        fn leaves(v: &Value) -> usize {
            match v {
                Value::Object(m) => m.values().map(leaves).sum(),
                Value::Array(a) => a.iter().map(leaves).sum(),
                _ => 1,
            }
        }
        // link 3, environment 4, sensors 9, actuator 2, substeps/gap/approach/seed 4.
        assert_eq!(leaves(&v["plant"]), 22);
        // laws 4 x 6, mode 5, feedback, topology, approach, limits 2, prewarp, sensor range 4,
        // post-contact gain.
        assert_eq!(leaves(&v["controller"]), 4 * 6 + 16);
        assert!(v["force"].get("pulse").is_some());
    }

    #[test]
    fn non_finite_numbers_become_strings() {
        assert_eq!(number(f64::INFINITY), json!("inf"));
        assert_eq!(number(f64::NEG_INFINITY), json!("-inf"));
        assert_eq!(number(f64::NAN), json!("nan"));
    }

    fn every_preset() -> Vec<SimConfig<f64>> {
        let mut all = Vec::new();
        for s in Surface::ALL {
            for f in Feedback::ALL {
                all.push(paper::<f64>(s, f));
                all.push(contact_core::scenario::pulse::<f64>(s, f));
            }
        }
        all
    }

    #[test]
    fn a_recorded_configuration_reads_back_equal_bit_for_bit() {
        let mut odd = paper::<f64>(Surface::Sponge, Feedback::Integral);
        odd.plant.seed = u64::MAX;
        odd.plant.sensors.force.noise = 0.01;
        odd.plant.environment.model = ContactModel::HuntCrossley {
            k: 1e6,
            lambda: 0.3,
            n: 1.5,
        };
        odd.controller.command_min = f64::NEG_INFINITY;
        odd.controller.command_max = f64::INFINITY;
        odd.controller.prewarp_hz = Some(30.0);
        odd.controller.topology = Topology::Parallel;
        odd.plant.gap = -0.0;
        odd.plant.approach_speed = f64::from_bits(1);
        odd.disturbance = Some(Pulse {
            start: 0.1,
            duration: 0.05,
            amplitude: -0.25,
        });
        let mut all = every_preset();
        all.push(odd);
        for c in all {
            let back = from_json(&config_json(&c)).unwrap();
            assert_eq!(back, c);
            // Equal bit for bit too (== would let -0.0 stand for 0.0).
            assert_eq!(config_json(&back), config_json(&c));
            assert_eq!(back.plant.gap.to_bits(), c.plant.gap.to_bits());
        }
    }

    #[test]
    fn missing_unknown_and_wrong_fields_are_named() {
        let c = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
        let mut v = config_value(&c);
        v["plant"]["link"]
            .as_object_mut()
            .unwrap()
            .remove("inertia");
        v["controller"]["mode"]
            .as_object_mut()
            .unwrap()
            .remove("settle_dwell");
        v["plant"]["sensors"]["force"]["offset"] = json!(0.1);
        v["extra"] = json!(1);
        v["controller"]["laws"]["g_a"]["den"] = json!([1.0, 2.0]);
        v["controller"]["feedback"] = json!("pid");
        v["plant"]["seed"] = json!(7);
        let e = from_json(&v.to_string()).unwrap_err();
        assert_eq!(
            e.missing,
            ["plant.link.inertia", "controller.mode.settle_dwell"]
        );
        assert_eq!(e.unknown, ["plant.sensors.force.offset", "extra"]);
        let invalid: Vec<&str> = e.invalid.iter().map(|(p, _)| p.as_str()).collect();
        assert_eq!(
            invalid,
            [
                "plant.seed",
                "controller.laws.g_a.den",
                "controller.feedback"
            ]
        );
        let text = e.to_string();
        for name in [
            "plant.link.inertia",
            "extra",
            "controller.feedback",
            "plant.seed",
        ] {
            assert!(text.contains(name), "{text}");
        }
        let syntax = from_json("{not json").unwrap_err();
        assert!(syntax.syntax.is_some() && syntax.to_string().contains("not JSON"));
        let whole = from_json("{}").unwrap_err();
        assert_eq!(
            whole.missing,
            [
                "dt",
                "duration",
                "plant",
                "controller",
                "force",
                "disturbance"
            ]
        );
    }
}
