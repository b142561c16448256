//! The field table against the code it describes: every leaf of `SimConfig` is a field, every
//! field round-trips through its getter, setter and the recorded JSON, every contact-core
//! error names a field, and every range is what contact-core checks.

use super::*;
use crate::recorder::schema::number_value as number;
use contact_core::controller::{Feedback, Topology};
use contact_core::plant::ContactModel;
use contact_core::scenario::{self, paper, Surface};
use contact_core::sim::{Pulse, SimConfig};
use contact_core::Error;
use serde_json::{json, Value as Json};
use std::collections::BTreeSet;

fn steel() -> Config {
    preset(Surface::Steel, Feedback::AccelVelocity, false)
}

#[test]
fn hunt_crossley_scenario_keeps_the_steel_kelvin_voigt_constants() {
    let mut sim = scenario::paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    sim.plant.environment.model = ContactModel::HuntCrossley {
        k: 2e6,
        lambda: 0.3,
        n: 1.5,
    };
    let c = Config::from_sim(sim);
    assert_eq!(c.model, Model::HuntCrossley);
    assert_eq!(c.hc, (2e6, 0.3, 1.5));
    // The shadow Kelvin-Voigt parameters are stiffness and damping, not the natural
    // frequency and damping ratio the surface is calibrated with.
    assert_eq!(c.kv, steel().kv);
    assert_ne!(c.kv, scenario::STEEL);
    // Switching back to Kelvin-Voigt gives the steel surface.
    let mut c = c;
    (field("contact_model").unwrap().set)(&mut c, Value::S("kelvin_voigt".into())).unwrap();
    assert_eq!(c.environment_name(), "steel");
    assert_eq!(c.sim(), steel().sim());
}

#[test]
fn every_field_round_trips_through_its_getter_and_setter() {
    let base = steel();
    for f in FIELDS {
        let mut c = base;
        let v = (f.get)(&base);
        (f.set)(&mut c, v.clone()).unwrap_or_else(|e| panic!("{}: {e:?}", f.name));
        assert_eq!((f.get)(&c), v, "{}", f.name);
        assert!(c == base, "{}", f.name);
    }
}

#[test]
fn field_names_are_unique_and_errors_map_back_to_them() {
    for (i, f) in FIELDS.iter().enumerate() {
        assert!(FIELDS[..i].iter().all(|g| g.name != f.name), "{}", f.name);
        assert_eq!(field(f.name).map(|g| g.name), Some(f.name));
        assert_eq!(
            field_of_param(f.path).map(|g| g.name),
            Some(f.name),
            "{}",
            f.path
        );
    }
    for (param, name) in [
        ("command_limits", "command_min"),
        ("link.inertia", "inertia"),
        ("link.length", "link_length"),
        ("pulse.start", "pulse_start"),
        ("g_a.den", "g_a"),
        ("environment.k_e", "k_e"),
        ("substeps", "substeps"),
        (
            "sensors.accelerometer.resolution",
            "accelerometer_resolution",
        ),
    ] {
        assert_eq!(field_of_param(param).map(|f| f.name), Some(name), "{param}");
    }
}

#[test]
fn unordered_command_limits_name_the_limit_set_wrong() {
    let unordered = Error::Unordered {
        param: "command_limits",
    };
    let named = |lo: f64, hi: f64| {
        let mut c = steel();
        c.sim.controller.command_min = lo;
        c.sim.controller.command_max = hi;
        field_of_error(&c, &unordered).map(|f| f.name)
    };
    let inf = f64::INFINITY;
    assert_eq!(named(-inf, -inf), Some("command_max"));
    assert_eq!(named(inf, inf), Some("command_min"));
    assert_eq!(named(1.0, 0.0), Some("command_min"));
    assert_eq!(named(5.0, -inf), Some("command_max"));
    assert_eq!(named(inf, 5.0), Some("command_min"));
    let other = Error::NotPositive { param: "dt" };
    assert_eq!(field_of_error(&steel(), &other).map(|f| f.name), Some("dt"));
}

#[test]
fn substeps_are_bounded_when_set() {
    let f = field("substeps").unwrap();
    let mut c = steel();
    assert_eq!((f.set)(&mut c, Value::U(MAX_SUBSTEPS)), Ok(()));
    assert_eq!(c.sim.plant.substeps as u64, MAX_SUBSTEPS);
    for n in [MAX_SUBSTEPS + 1, 1 << 31, u64::MAX] {
        assert_eq!(
            (f.set)(&mut c, Value::U(n)),
            Err(SetError::AboveLimit { max: MAX_SUBSTEPS })
        );
    }
    assert_eq!(
        c.sim.plant.substeps as u64, MAX_SUBSTEPS,
        "unchanged by a refusal"
    );
}

#[test]
fn environment_names_set_kelvin_voigt_constants() {
    let f = field("environment").unwrap();
    for surface in Surface::ALL {
        let mut c = steel();
        c.model = Model::HuntCrossley;
        (f.set)(&mut c, Value::S(surface.name().into())).unwrap();
        assert_eq!(c.model, Model::KelvinVoigt);
        assert_eq!(c.environment_name(), surface.name());
        assert_eq!(c.sim().plant.environment, surface.environment::<f64>());
    }
    let mut c = steel();
    (field("k_e").unwrap().set)(&mut c, Value::F(1.0)).unwrap();
    assert_eq!(c.environment_name(), "custom");
    let before = c;
    (f.set)(&mut c, Value::S("custom".into())).unwrap();
    assert!(c == before);
    assert!(matches!(
        (f.set)(&mut c, Value::S("glass".into())),
        Err(SetError::UnknownName { .. })
    ));
}

#[test]
fn pulse_fields_create_and_remove_the_pulse() {
    let start = field("pulse_start").unwrap();
    let amplitude = field("pulse_amplitude").unwrap();
    let mut c = steel();
    assert_eq!((start.get)(&c), Value::None);
    (amplitude.set)(&mut c, Value::F(1.5)).unwrap();
    assert_eq!((start.get)(&c), Value::F(0.0));
    assert_eq!((amplitude.get)(&c), Value::F(1.5));
    (start.set)(&mut c, Value::None).unwrap();
    assert_eq!((amplitude.get)(&c), Value::None);
}

#[test]
fn every_field_is_written_and_round_trips() {
    let mut c = paper::<f64>(Surface::Steel, Feedback::AccelVelocity);
    c.plant.seed = u64::MAX;
    c.disturbance = Some(Pulse {
        start: 0.1,
        duration: 0.05,
        amplitude: -0.25,
    });
    let v: Json = serde_json::from_str(&config_json(&c)).unwrap();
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
        ["controller.mode.settle_dwell", "plant.link.inertia"]
    );
    assert_eq!(e.unknown, ["extra", "plant.sensors.force.offset"]);
    let invalid: Vec<&str> = e.invalid.iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        invalid,
        [
            "controller.feedback",
            "controller.laws.g_a.den",
            "plant.seed"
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
            "controller",
            "disturbance",
            "dt",
            "duration",
            "force",
            "plant"
        ]
    );
}

/// The leaf paths of `c` as its `Debug` form shows them (`plant.link.inertia`; an array or an
/// option is one leaf), so a field added to contact-core shows up here without being listed.
fn debug_leaves(c: &SimConfig<f64>) -> BTreeSet<String> {
    let text = format!("{c:#?}");
    let mut stack: Vec<Option<String>> = Vec::new();
    let mut out = BTreeSet::new();
    let path = |stack: &[Option<String>], last: Option<&str>| {
        let mut parts: Vec<&str> = stack.iter().flatten().map(String::as_str).collect();
        parts.extend(last);
        parts.join(".")
    };
    for line in text.lines().map(str::trim) {
        let (key, rest) = match line.split_once(": ") {
            Some((k, r))
                if k.chars()
                    .all(|ch| ch.is_ascii_lowercase() || ch == '_' || ch.is_ascii_digit()) =>
            {
                (Some(k), r)
            }
            _ => (None, line),
        };
        if rest.ends_with('{') || rest.ends_with('[') || rest.ends_with('(') {
            stack.push(key.map(str::to_string));
        } else if rest.starts_with('}') || rest.starts_with(']') || rest.starts_with(')') {
            stack.pop();
        } else {
            out.insert(path(&stack, key));
        }
    }
    out
}

#[test]
fn every_leaf_of_the_configuration_is_a_field() {
    let mut hunt = scenario::pulse::<f64>(Surface::Steel, Feedback::Integral);
    hunt.plant.environment.model = ContactModel::HuntCrossley {
        k: 1e6,
        lambda: 0.3,
        n: 1.5,
    };
    hunt.controller.prewarp_hz = Some(30.0);
    for mut c in [
        scenario::pulse::<f64>(Surface::Sponge, Feedback::AccelVelocity),
        hunt,
    ] {
        c.disturbance = Some(Pulse {
            start: 0.1,
            duration: 0.05,
            amplitude: -0.25,
        });
        let recorded: Vec<&str> = FIELDS
            .iter()
            .filter(|f| f.recorded != Recorded::Never)
            .map(|f| f.json_path())
            .collect();
        for leaf in debug_leaves(&c) {
            let covered = recorded
                .iter()
                .any(|p| leaf == *p || leaf.starts_with(&format!("{p}.")));
            assert!(covered, "`{leaf}` of SimConfig is in no field of the table");
        }
        // And every leaf reaches the JSON.
        let v = config_value(&c);
        for f in FIELDS
            .iter()
            .filter(|f| f.is_recorded(&Config::from_sim(c)))
        {
            let mut at = &v;
            for k in f.json_path().split('.') {
                at = &at[k];
            }
            assert!(
                !at.is_null() || f.kind == Kind::OptFloat,
                "{} not written",
                f.name
            );
        }
    }
}

#[test]
fn every_range_is_what_contact_core_checks() {
    let pulse = preset(Surface::Steel, Feedback::AccelVelocity, true);
    let refused = |f: &Field, x: f64| {
        let mut base = pulse;
        if let Recorded::WithModel(m) = f.recorded {
            base.model = m;
        }
        let mut c = base;
        (f.set)(&mut c, Value::F(x)).is_ok() && c.sim().validate().is_err() || {
            let mut c = base;
            let _ = (f.set)(&mut c, Value::F(x));
            contact_core::sim::Simulation::new(&c.sim()).is_err()
        }
    };
    for f in FIELDS
        .iter()
        .filter(|f| matches!(f.kind, Kind::Float | Kind::OptFloat))
    {
        let outside: &[f64] = match f.range {
            Range::Positive => &[0.0, -1.0, f64::NAN, f64::INFINITY],
            Range::NonNegative => &[-1.0, f64::NAN, f64::INFINITY],
            Range::Finite => &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
            Range::Any | Range::Rule(_) => &[],
        };
        for &x in outside {
            assert!(
                refused(f, x),
                "{} = {x} is outside {:?} but accepted",
                f.name,
                f.range
            );
        }
    }
}
