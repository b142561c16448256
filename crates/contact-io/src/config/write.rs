//! A run configuration written as JSON: every field of [`SimConfig`], the destructurings
//! without `..` so a new field in contact-core fails to compile here until it is written too.

use crate::recorder::schema::number_value as number;
use contact_core::controller::{ControllerConfig, Laws, ModeConfig, SensorRange};
use contact_core::filter::TransferFunction;
use contact_core::plant::{
    Accelerometer, Actuator, ContactModel, Encoder, Environment, ForceSensor, Link, PlantConfig,
    Sensors, Tachometer,
};
use contact_core::sim::{ForceProfile, Pulse, SimConfig};
use serde_json::{json, Value};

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
