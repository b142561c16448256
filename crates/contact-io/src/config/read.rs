//! A recorded configuration read back as the [`SimConfig`] that was run.

use super::error::ConfigError;
use super::object::Obj;
use contact_core::controller::{ControllerConfig, Laws, ModeConfig, SensorRange};
use contact_core::controller::{Feedback, Topology};
use contact_core::filter::TransferFunction;
use contact_core::plant::{
    Accelerometer, Actuator, ContactModel, Encoder, Environment, ForceSensor, Link, PlantConfig,
    Sensors, Tachometer,
};
use contact_core::sim::{ForceProfile, Pulse, SimConfig};
use serde_json::Value;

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
