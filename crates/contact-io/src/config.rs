//! The full configuration of a run as JSON, for the recording's metadata, and back
//! ([`from_json`]): a recording replays as the run it was. Every field of [`SimConfig`] is
//! written and read: the destructurings below have no `..`, so a new field in contact-core fails
//! to compile here until it is recorded too. Numbers follow the crate's one convention (see
//! [`crate::recorder::schema`]): non-finite ones, e.g. an unlimited command, are the strings
//! `"inf"`, `"-inf"`, `"nan"`, and every value reads back bit for bit.

use crate::recorder::schema::{number_value as number, parse_number};
use contact_core::controller::{ControllerConfig, Laws, ModeConfig, SensorRange};
use contact_core::controller::{Feedback, Topology};
use contact_core::filter::TransferFunction;
use contact_core::plant::{
    Accelerometer, Actuator, ContactModel, Encoder, Environment, ForceSensor, Link, PlantConfig,
    Sensors, Tachometer,
};
use contact_core::sim::{ForceProfile, Pulse, SimConfig};
use serde_json::{json, Map, Value};
use std::fmt;

fn pulse(p: &Option<Pulse<f64>>) -> Value {
    match p {
        None => Value::Null,
        Some(Pulse {
            start,
            duration,
            amplitude,
        }) => {
            json!({"start": number(*start), "duration": number(*duration), "amplitude": number(*amplitude)})
        }
    }
}

fn tf<const M: usize>(t: &TransferFunction<M>) -> Value {
    let TransferFunction { num, den } = t;
    let arr = |a: &[f64; M]| Value::Array(a.iter().map(|v| number(*v)).collect());
    json!({"num": arr(num), "den": arr(den)})
}

/// The plant configuration as JSON.
pub fn plant_json(p: &PlantConfig<f64>) -> Value {
    let PlantConfig {
        link: Link {
            inertia,
            length,
            friction,
        },
        environment: Environment { model, unilateral },
        sensors:
            Sensors {
                force:
                    ForceSensor {
                        gain: force_gain,
                        noise: force_noise,
                    },
                tachometer:
                    Tachometer {
                        gain: tacho_gain,
                        noise: tacho_noise,
                    },
                accelerometer:
                    Accelerometer {
                        gain: acc_gain,
                        bandwidth_hz,
                        resolution,
                        noise: acc_noise,
                    },
                encoder: Encoder { counts_per_rev },
            },
        actuator: Actuator { gain, torque_limit },
        substeps,
        gap,
        approach_speed,
        seed,
    } = p;
    let model = match model {
        ContactModel::KelvinVoigt { k_e, b_e } => {
            json!({"type": "kelvin_voigt", "k_e": number(*k_e), "b_e": number(*b_e)})
        }
        ContactModel::HuntCrossley { k, lambda, n } => {
            json!({"type": "hunt_crossley", "k": number(*k), "lambda": number(*lambda), "n": number(*n)})
        }
    };
    json!({
        "link": {"inertia": number(*inertia), "length": number(*length), "friction": number(*friction)},
        "environment": {"model": model, "unilateral": unilateral},
        "sensors": {
            "force": {"gain": number(*force_gain), "noise": number(*force_noise)},
            "tachometer": {"gain": number(*tacho_gain), "noise": number(*tacho_noise)},
            "accelerometer": {"gain": number(*acc_gain), "bandwidth_hz": number(*bandwidth_hz),
                "resolution": number(*resolution), "noise": number(*acc_noise)},
            "encoder": {"counts_per_rev": number(*counts_per_rev)},
        },
        "actuator": {"gain": number(*gain), "torque_limit": number(*torque_limit)},
        "substeps": substeps,
        "gap": number(*gap),
        "approach_speed": number(*approach_speed),
        // As a string: JSON readers may hold integers in doubles.
        "seed": seed.to_string(),
    })
}

/// The controller configuration as JSON.
pub fn controller_json(c: &ControllerConfig) -> Value {
    let ControllerConfig {
        laws: Laws { g_f, g_a, g_v, g_p },
        feedback,
        topology,
        mode:
            ModeConfig {
                epsilon,
                loss_threshold,
                loss_dwell,
                settle_band,
                settle_dwell,
            },
        approach_speed,
        command_min,
        command_max,
        prewarp_hz,
        sensor_range:
            SensorRange {
                position,
                velocity,
                acceleration,
                force,
            },
        post_contact_gain,
    } = c;
    json!({
        "laws": {"g_f": tf(g_f), "g_a": tf(g_a), "g_v": tf(g_v), "g_p": tf(g_p)},
        "feedback": feedback.name(),
        "topology": topology.name(),
        "mode": {"epsilon": number(*epsilon), "loss_threshold": number(*loss_threshold),
            "loss_dwell": number(*loss_dwell), "settle_band": number(*settle_band),
            "settle_dwell": number(*settle_dwell)},
        "approach_speed": number(*approach_speed),
        "command_min": number(*command_min),
        "command_max": number(*command_max),
        "prewarp_hz": prewarp_hz.map_or(Value::Null, number),
        "sensor_range": {"position": number(*position), "velocity": number(*velocity),
            "acceleration": number(*acceleration), "force": number(*force)},
        "post_contact_gain": number(*post_contact_gain),
    })
}

/// The whole run configuration as a JSON value.
pub fn config_value(config: &SimConfig<f64>) -> Value {
    let SimConfig {
        dt,
        duration,
        plant,
        controller,
        force: ForceProfile {
            f_d,
            pulse: f_pulse,
        },
        disturbance,
    } = config;
    json!({
        "dt": number(*dt),
        "duration": number(*duration),
        "plant": plant_json(plant),
        "controller": controller_json(controller),
        "force": {"f_d": number(*f_d), "pulse": pulse(f_pulse)},
        "disturbance": pulse(disturbance),
    })
}

/// The whole run configuration as a JSON string (the recording's `contact_rs.config` metadata).
pub fn config_json(config: &SimConfig<f64>) -> String {
    config_value(config).to_string()
}

/// Why a recorded configuration could not be read back. Names every offending field by its
/// path in [`SimConfig`] (`plant.link.inertia`, `controller.laws.g_a.den`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ConfigError {
    /// Not JSON at all (the parser's message).
    pub syntax: Option<String>,
    /// Fields the configuration lacks.
    pub missing: Vec<String>,
    /// Fields this version of contact-io does not know.
    pub unknown: Vec<String>,
    /// Fields present with a value of the wrong kind, and what was expected.
    pub invalid: Vec<(String, &'static str)>,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(e) = &self.syntax {
            return write!(f, "recorded configuration is not JSON: {e}");
        }
        let mut parts = Vec::new();
        if !self.missing.is_empty() {
            parts.push(format!("missing fields: {}", self.missing.join(", ")));
        }
        if !self.unknown.is_empty() {
            parts.push(format!("unknown fields: {}", self.unknown.join(", ")));
        }
        for (path, want) in &self.invalid {
            parts.push(format!("`{path}` must be {want}"));
        }
        write!(f, "recorded configuration: {}", parts.join("; "))
    }
}

impl std::error::Error for ConfigError {}

/// A JSON object being read: records what is missing, unknown or of the wrong kind.
struct Obj<'a> {
    path: String,
    map: Option<&'a Map<String, Value>>,
    seen: Vec<&'static str>,
}

impl<'a> Obj<'a> {
    fn new(v: Option<&'a Value>, path: String, err: &mut ConfigError) -> Self {
        let map = match v {
            Some(Value::Object(m)) => Some(m),
            Some(_) => {
                err.invalid.push((path.clone(), "an object"));
                None
            }
            None => None,
        };
        Self {
            path,
            map,
            seen: Vec::new(),
        }
    }

    fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    /// The value of `k`; `None` (recorded as missing, unless the whole object is) when absent.
    fn get(&mut self, k: &'static str, err: &mut ConfigError) -> Option<&'a Value> {
        self.seen.push(k);
        let m = self.map?;
        let v = m.get(k);
        if v.is_none() {
            err.missing.push(self.key(k));
        }
        v
    }

    fn obj(&mut self, k: &'static str, err: &mut ConfigError) -> Obj<'a> {
        let path = self.key(k);
        let v = self.get(k, err);
        Obj::new(v, path, err)
    }

    fn num(&mut self, k: &'static str, err: &mut ConfigError) -> f64 {
        match self.get(k, err) {
            None => 0.0,
            Some(v) => parse_number(v).unwrap_or_else(|| {
                err.invalid
                    .push((self.key(k), "a number or \"inf\", \"-inf\", \"nan\""));
                0.0
            }),
        }
    }

    fn opt_num(&mut self, k: &'static str, err: &mut ConfigError) -> Option<f64> {
        match self.get(k, err) {
            Some(Value::Null) | None => None,
            Some(_) => {
                self.seen.pop();
                Some(self.num(k, err))
            }
        }
    }

    fn bool(&mut self, k: &'static str, err: &mut ConfigError) -> bool {
        match self.get(k, err) {
            None => false,
            Some(v) => v.as_bool().unwrap_or_else(|| {
                err.invalid.push((self.key(k), "true or false"));
                false
            }),
        }
    }

    fn name<T>(
        &mut self,
        k: &'static str,
        from: fn(&str) -> Option<T>,
        want: &'static str,
        err: &mut ConfigError,
    ) -> Option<T> {
        let v = self.get(k, err)?;
        let t = v.as_str().and_then(from);
        if t.is_none() {
            err.invalid.push((self.key(k), want));
        }
        t
    }

    fn array<const M: usize>(&mut self, k: &'static str, err: &mut ConfigError) -> [f64; M] {
        let mut out = [0.0; M];
        let Some(v) = self.get(k, err) else {
            return out;
        };
        match v.as_array() {
            Some(a) if a.len() == M => {
                for (i, (o, x)) in out.iter_mut().zip(a).enumerate() {
                    *o = parse_number(x).unwrap_or_else(|| {
                        err.invalid
                            .push((format!("{}[{i}]", self.key(k)), "a number"));
                        0.0
                    });
                }
            }
            _ => err.invalid.push((
                self.key(k),
                // Names the length the running code has.
                match M {
                    3 => "an array of 3 numbers",
                    _ => "an array of numbers of the law length",
                },
            )),
        }
        out
    }

    /// Records every key not read as unknown.
    fn finish(self, err: &mut ConfigError) {
        if let Some(m) = self.map {
            for k in m.keys() {
                if !self.seen.contains(&k.as_str()) {
                    err.unknown.push(self.key(k));
                }
            }
        }
    }
}

fn read_tf<const M: usize>(mut o: Obj<'_>, err: &mut ConfigError) -> TransferFunction<M> {
    let tf = TransferFunction {
        num: o.array("num", err),
        den: o.array("den", err),
    };
    o.finish(err);
    tf
}

fn read_pulse(parent: &mut Obj<'_>, k: &'static str, err: &mut ConfigError) -> Option<Pulse<f64>> {
    let path = parent.key(k);
    match parent.get(k, err) {
        None | Some(Value::Null) => None,
        v => {
            let mut o = Obj::new(v, path, err);
            let p = Pulse {
                start: o.num("start", err),
                duration: o.num("duration", err),
                amplitude: o.num("amplitude", err),
            };
            o.finish(err);
            Some(p)
        }
    }
}

fn read_plant(mut p: Obj<'_>, err: &mut ConfigError) -> PlantConfig<f64> {
    let mut link = p.obj("link", err);
    let link_v = Link {
        inertia: link.num("inertia", err),
        length: link.num("length", err),
        friction: link.num("friction", err),
    };
    link.finish(err);
    let mut env = p.obj("environment", err);
    let mut m = env.obj("model", err);
    let model = match m.name(
        "type",
        |s| {
            ["kelvin_voigt", "hunt_crossley"]
                .into_iter()
                .find(|n| *n == s)
        },
        "\"kelvin_voigt\" or \"hunt_crossley\"",
        err,
    ) {
        Some("hunt_crossley") => ContactModel::HuntCrossley {
            k: m.num("k", err),
            lambda: m.num("lambda", err),
            n: m.num("n", err),
        },
        _ => ContactModel::KelvinVoigt {
            k_e: m.num("k_e", err),
            b_e: m.num("b_e", err),
        },
    };
    m.finish(err);
    let environment = Environment {
        model,
        unilateral: env.bool("unilateral", err),
    };
    env.finish(err);
    let mut sensors = p.obj("sensors", err);
    let mut force = sensors.obj("force", err);
    let force_v = ForceSensor {
        gain: force.num("gain", err),
        noise: force.num("noise", err),
    };
    force.finish(err);
    let mut tacho = sensors.obj("tachometer", err);
    let tacho_v = Tachometer {
        gain: tacho.num("gain", err),
        noise: tacho.num("noise", err),
    };
    tacho.finish(err);
    let mut acc = sensors.obj("accelerometer", err);
    let acc_v = Accelerometer {
        gain: acc.num("gain", err),
        bandwidth_hz: acc.num("bandwidth_hz", err),
        resolution: acc.num("resolution", err),
        noise: acc.num("noise", err),
    };
    acc.finish(err);
    let mut enc = sensors.obj("encoder", err);
    let enc_v = Encoder {
        counts_per_rev: enc.num("counts_per_rev", err),
    };
    enc.finish(err);
    sensors.finish(err);
    let mut act = p.obj("actuator", err);
    let actuator = Actuator {
        gain: act.num("gain", err),
        torque_limit: act.num("torque_limit", err),
    };
    act.finish(err);
    let substeps = match p.get("substeps", err) {
        None => 1,
        Some(v) => v
            .as_u64()
            .and_then(|n| u32::try_from(n).ok())
            .unwrap_or_else(|| {
                err.invalid
                    .push((p.key("substeps"), "an integer in [0, 2**32)"));
                1
            }),
    };
    let gap = p.num("gap", err);
    let approach_speed = p.num("approach_speed", err);
    let seed = match p.get("seed", err) {
        None => 0,
        Some(v) => v.as_str().and_then(|s| s.parse().ok()).unwrap_or_else(|| {
            err.invalid
                .push((p.key("seed"), "an integer in [0, 2**64) as a string"));
            0
        }),
    };
    p.finish(err);
    PlantConfig {
        link: link_v,
        environment,
        sensors: Sensors {
            force: force_v,
            tachometer: tacho_v,
            accelerometer: acc_v,
            encoder: enc_v,
        },
        actuator,
        substeps,
        gap,
        approach_speed,
        seed,
    }
}

fn read_controller(mut c: Obj<'_>, err: &mut ConfigError) -> Option<ControllerConfig> {
    let mut laws = c.obj("laws", err);
    let g_f = laws.obj("g_f", err);
    let g_f = read_tf(g_f, err);
    let g_a = laws.obj("g_a", err);
    let g_a = read_tf(g_a, err);
    let g_v = laws.obj("g_v", err);
    let g_v = read_tf(g_v, err);
    let g_p = laws.obj("g_p", err);
    let g_p = read_tf(g_p, err);
    laws.finish(err);
    let feedback = c.name(
        "feedback",
        Feedback::from_name,
        "a feedback name (\"integral\", \"velocity\", \"accel_velocity\")",
        err,
    );
    let topology = c.name(
        "topology",
        Topology::from_name,
        "\"cascade\" or \"parallel\"",
        err,
    );
    let mut m = c.obj("mode", err);
    let mode = ModeConfig {
        epsilon: m.num("epsilon", err),
        loss_threshold: m.num("loss_threshold", err),
        loss_dwell: m.num("loss_dwell", err),
        settle_band: m.num("settle_band", err),
        settle_dwell: m.num("settle_dwell", err),
    };
    m.finish(err);
    let approach_speed = c.num("approach_speed", err);
    let command_min = c.num("command_min", err);
    let command_max = c.num("command_max", err);
    let prewarp_hz = c.opt_num("prewarp_hz", err);
    let mut r = c.obj("sensor_range", err);
    let sensor_range = SensorRange {
        position: r.num("position", err),
        velocity: r.num("velocity", err),
        acceleration: r.num("acceleration", err),
        force: r.num("force", err),
    };
    r.finish(err);
    let post_contact_gain = c.num("post_contact_gain", err);
    c.finish(err);
    Some(ControllerConfig {
        laws: Laws { g_f, g_a, g_v, g_p },
        feedback: feedback?,
        topology: topology?,
        mode,
        approach_speed,
        command_min,
        command_max,
        prewarp_hz,
        sensor_range,
        post_contact_gain,
    })
}

/// The configuration of a recording ([`config_json`]'s output) back as the [`SimConfig`] that
/// was run, equal field for field and bit for bit. Strict: a missing field, a field this
/// version does not know, or a value of the wrong kind is an error naming every such field.
/// The result is not validated (contact-core does that when it is run).
pub fn from_json(text: &str) -> Result<SimConfig<f64>, ConfigError> {
    let v: Value = serde_json::from_str(text).map_err(|e| ConfigError {
        syntax: Some(e.to_string()),
        ..ConfigError::default()
    })?;
    let mut err = ConfigError::default();
    let mut root = Obj::new(Some(&v), String::new(), &mut err);
    let dt = root.num("dt", &mut err);
    let duration = root.num("duration", &mut err);
    let plant = root.obj("plant", &mut err);
    let plant = read_plant(plant, &mut err);
    let controller = root.obj("controller", &mut err);
    let controller = read_controller(controller, &mut err);
    let mut force = root.obj("force", &mut err);
    let f_d = force.num("f_d", &mut err);
    let f_pulse = read_pulse(&mut force, "pulse", &mut err);
    force.finish(&mut err);
    let disturbance = read_pulse(&mut root, "disturbance", &mut err);
    root.finish(&mut err);
    match controller {
        Some(controller) if err == ConfigError::default() => Ok(SimConfig {
            dt,
            duration,
            plant,
            controller,
            force: ForceProfile {
                f_d,
                pulse: f_pulse,
            },
            disturbance,
        }),
        _ => Err(err),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use contact_core::controller::Feedback;
    use contact_core::scenario::{paper, Surface};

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
