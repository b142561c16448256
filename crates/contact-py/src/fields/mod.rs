//! The flat field table of a Python `Scenario`: one source of truth for attribute access,
//! `to_dict` / `from_dict`, sweep grids, the generated docs and error messages.
//!
//! A `Scenario` is a [`Config`]: the nested Rust `SimConfig<f64>` plus the parameters of the
//! contact model that is not selected (so switching `contact_model` back and forth loses
//! nothing). Each [`Field`] names one flat attribute, the Rust path it maps to, and a getter and
//! setter on plain Rust [`Value`]s, so a sweep can apply grid values without the GIL.
//!
//! The submodules: [`config`] (the configuration and its presets), [`value`] (what a field
//! is) and [`table`] (every field); this module finds fields by name and by error parameter.

mod config;
mod table;
mod value;

pub use config::{preset, robust_preset, Config, Model};
pub use table::{FEEDBACKS, FIELDS};
pub use value::{Field, Kind, SetError, Value};

use contact_core::Error;

/// The field of a flat name.
pub fn field(name: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.name == name)
}

/// The flat field a contact-core error parameter refers to, if any (`"environment.k_e"` ->
/// `k_e`, `"command_limits"` -> `command_min`, `"g_f.den"` -> `g_f`).
pub fn field_of_param(param: &str) -> Option<&'static Field> {
    let param = match param {
        "command_limits" => "controller.command_min",
        "environment.model" => "plant.environment.model",
        "link.inertia" | "link.length" | "link.friction" => {
            return FIELDS.iter().find(|f| f.rust == format!("plant.{param}"))
        }
        "pulse.start" => "force.pulse.start",
        "pulse.duration" => "force.pulse.duration",
        "pulse.amplitude" => "force.pulse.amplitude",
        "substeps" => "plant.substeps",
        p => p,
    };
    FIELDS
        .iter()
        .find(|f| f.rust == param || f.name == param)
        .or_else(|| param.split('.').next().and_then(field))
}

/// The flat field a contact-core error about `c` names: as [`field_of_param`], except that an
/// unordered pair of command limits names the limit that was set wrong (an upper limit of
/// -inf, a lower limit of +inf, or the one set beside an unlimited other).
pub fn field_of_error(c: &Config, e: &Error) -> Option<&'static Field> {
    if e.param() == "command_limits" {
        let (lo, hi) = (c.sim.controller.command_min, c.sim.controller.command_max);
        let upper = hi == f64::NEG_INFINITY || lo == f64::NEG_INFINITY;
        return field(if upper { "command_max" } else { "command_min" });
    }
    field_of_param(e.param())
}

#[cfg(test)]
mod tests {
    use super::table::MAX_SUBSTEPS;
    use super::*;
    use contact_core::controller::Feedback;
    use contact_core::plant::ContactModel;
    use contact_core::scenario::{self, Surface};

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
                field_of_param(f.rust).map(|g| g.name),
                Some(f.name),
                "{}",
                f.rust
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
}
