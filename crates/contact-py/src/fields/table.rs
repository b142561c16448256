//! The table itself: every flat field of a `Scenario`, in the order they are applied.

use super::config::Model;
use super::value::{Field, Kind, SetError, Value};
use contact_core::controller::{ContinuousLaw, Feedback, Topology};
use contact_core::filter::TransferFunction;
use contact_core::plant::ContactModel;
use contact_core::scenario::Surface;
use contact_core::sim::Pulse;
use contact_core::Error;

/// The most RK4 sub-steps per control period a scenario accepts (contact-core's bound, checked
/// when the field is set, so a typo such as `2**31` fails at once with the bound in the message).
pub const MAX_SUBSTEPS: u64 = contact_core::plant::MAX_SUBSTEPS as u64;

/// Names accepted by `environment`.
pub const ENVIRONMENTS: &[&str] = &["sponge", "cardboard", "steel", "custom"];
/// Names accepted by `feedback`.
pub const FEEDBACKS: &[&str] = &["integral", "velocity", "accel_velocity"];
/// Names accepted by `topology`.
pub const TOPOLOGIES: &[&str] = &["cascade", "parallel"];
/// Names accepted by `contact_model`.
pub const MODELS: &[&str] = &["kelvin_voigt", "hunt_crossley"];

fn f(v: &Value) -> f64 {
    match v {
        Value::F(x) => *x,
        _ => f64::NAN,
    }
}

fn opt(v: &Value) -> Option<f64> {
    match v {
        Value::F(x) => Some(*x),
        _ => None,
    }
}

fn u(v: &Value) -> u64 {
    match v {
        Value::U(x) => *x,
        _ => 0,
    }
}

fn b(v: &Value) -> bool {
    matches!(v, Value::B(true))
}

fn s(v: &Value) -> &str {
    match v {
        Value::S(x) => x,
        _ => "",
    }
}

fn tf_value(tf: &ContinuousLaw) -> Value {
    let trim = |c: &[f64]| -> Vec<f64> {
        let first = c.iter().position(|&x| x != 0.0).unwrap_or(c.len() - 1);
        c[first..].to_vec()
    };
    Value::Tf(trim(&tf.num), trim(&tf.den))
}

fn tf_set(num: &'static str, den: &'static str, v: Value) -> Result<ContinuousLaw, SetError> {
    match v {
        Value::Tf(n, d) => Ok(TransferFunction::named(num, den, &n, &d)?),
        _ => Err(Error::Improper { param: den }.into()),
    }
}

/// Sets an optional pulse field: a number creates the pulse (other fields zero), `None` removes
/// it.
fn pulse_set(p: &mut Option<Pulse<f64>>, v: Value, which: fn(&mut Pulse<f64>) -> &mut f64) {
    match opt(&v) {
        None => *p = None,
        Some(x) => {
            let mut q = p.unwrap_or(Pulse {
                start: 0.0,
                duration: 0.0,
                amplitude: 0.0,
            });
            *which(&mut q) = x;
            *p = Some(q);
        }
    }
}

macro_rules! float_field {
    ($name:literal, $rust:literal, $doc:literal, |$c:ident| $place:expr) => {
        Field {
            name: $name,
            rust: $rust,
            kind: Kind::Float,
            doc: $doc,
            get: |$c| Value::F($place),
            set: |$c, v| {
                $place = f(&v);
                Ok(())
            },
        }
    };
}

macro_rules! pulse_field {
    ($name:literal, $rust:literal, $doc:literal, |$c:ident| $opt:expr, $part:ident) => {
        Field {
            name: $name,
            rust: $rust,
            kind: Kind::OptFloat,
            doc: $doc,
            get: |$c| $opt.as_ref().map_or(Value::None, |p| Value::F(p.$part)),
            set: |$c, v| {
                pulse_set(&mut $opt, v, |p| &mut p.$part);
                Ok(())
            },
        }
    };
}

macro_rules! law_field {
    ($name:literal, $num:literal, $den:literal, $doc:literal, $law:ident) => {
        Field {
            name: $name,
            rust: concat!("controller.laws.", $name),
            kind: Kind::Tf,
            doc: $doc,
            get: |c| tf_value(&c.sim.controller.laws.$law),
            set: |c, v| {
                c.sim.controller.laws.$law = tf_set($num, $den, v)?;
                Ok(())
            },
        }
    };
}

/// Every field, in the order they are applied (`environment` before `k_e`, so a dict or a grid
/// that names both ends with the explicit stiffness).
pub static FIELDS: &[Field] = &[
    // Run.
    float_field!("dt", "dt", "Control period, s (paper: 1e-3).", |c| c.sim.dt),
    float_field!("duration", "duration", "Length of the run, s.", |c| c
        .sim
        .duration),
    float_field!("f_d", "force.f_d", "Desired force f_d, N (paper: 2.9).", |c| c
        .sim
        .force
        .f_d),
    pulse_field!(
        "pulse_start",
        "force.pulse.start",
        "Start of the f_d pulse (Figs. 9-10), s; None: no pulse.",
        |c| c.sim.force.pulse,
        start
    ),
    pulse_field!(
        "pulse_duration",
        "force.pulse.duration",
        "Length of the f_d pulse, s; None: no pulse.",
        |c| c.sim.force.pulse,
        duration
    ),
    pulse_field!(
        "pulse_amplitude",
        "force.pulse.amplitude",
        "Height of the f_d pulse, N; None: no pulse.",
        |c| c.sim.force.pulse,
        amplitude
    ),
    pulse_field!(
        "disturbance_start",
        "disturbance.start",
        "Start of the torque disturbance pulse tau_n of eq. (1), s; None: none.",
        |c| c.sim.disturbance,
        start
    ),
    pulse_field!(
        "disturbance_duration",
        "disturbance.duration",
        "Length of the torque disturbance pulse, s; None: none.",
        |c| c.sim.disturbance,
        duration
    ),
    pulse_field!(
        "disturbance_amplitude",
        "disturbance.amplitude",
        "Height of the torque disturbance pulse, N m; None: none.",
        |c| c.sim.disturbance,
        amplitude
    ),
    // Controller.
    Field {
        name: "feedback",
        rust: "controller.feedback",
        kind: Kind::Name(FEEDBACKS),
        doc: "Feedbacks connected in contact: 'integral' (Fig. 4), 'velocity' (Fig. 5), 'accel_velocity' (Fig. 7).",
        get: |c| Value::S(c.sim.controller.feedback.name().into()),
        set: |c, v| {
            c.sim.controller.feedback = Feedback::from_name(s(&v)).ok_or_else(|| SetError::UnknownName {
                name: s(&v).into(),
                choices: FEEDBACKS,
            })?;
            Ok(())
        },
    },
    Field {
        name: "topology",
        rust: "controller.topology",
        kind: Kind::Name(TOPOLOGIES),
        doc: "How G_a and G_v combine: 'cascade' (eq. (9)) or 'parallel'.",
        get: |c| Value::S(c.sim.controller.topology.name().into()),
        set: |c, v| {
            c.sim.controller.topology = Topology::from_name(s(&v)).ok_or_else(|| SetError::UnknownName {
                name: s(&v).into(),
                choices: TOPOLOGIES,
            })?;
            Ok(())
        },
    },
    law_field!("g_f", "g_f.num", "g_f.den", "Force law G_f (num, den), descending powers of s (eq. (24): 48/s).", g_f),
    law_field!("g_a", "g_a.num", "g_a.den", "Acceleration law G_a (eq. (24): 3.96e6/((s+30)(s+219))).", g_a),
    law_field!("g_v", "g_v.num", "g_v.den", "Velocity law G_v (eq. (24): 4100/(s+75)).", g_v),
    law_field!("g_p", "g_p.num", "g_p.den", "Free-motion position law G_p (not in the paper: 500).", g_p),
    float_field!("epsilon", "controller.mode.epsilon", "Contact threshold: contact when f_f >= epsilon, N (paper: 10 % of f_d).", |c| c.sim.controller.mode.epsilon),
    float_field!("loss_threshold", "controller.mode.loss_threshold", "Contact lost when f_f < loss_threshold (<= epsilon), N.", |c| c.sim.controller.mode.loss_threshold),
    float_field!("loss_dwell", "controller.mode.loss_dwell", "... for at least this long, s.", |c| c.sim.controller.mode.loss_dwell),
    float_field!("settle_band", "controller.mode.settle_band", "Settled when |f_d - f_f| <= settle_band * f_d (fraction, < 1) ...", |c| c.sim.controller.mode.settle_band),
    float_field!("settle_dwell", "controller.mode.settle_dwell", "... for at least this long, s.", |c| c.sim.controller.mode.settle_dwell),
    float_field!("approach_speed", "controller.approach_speed", "Free-motion reference speed of the tip, m/s (paper: 0.195).", |c| c.sim.controller.approach_speed),
    float_field!("command_min", "controller.command_min", "Lower command limit (anti-windup on G_f); -inf: none.", |c| c.sim.controller.command_min),
    float_field!("command_max", "controller.command_max", "Upper command limit; inf: none.", |c| c.sim.controller.command_max),
    float_field!("post_contact_gain", "controller.post_contact_gain", "Factor on G_f in post-contact mode (1: the paper; bumpless at the switch).", |c| c.sim.controller.post_contact_gain),
    Field {
        name: "prewarp_hz",
        rust: "controller.prewarp_hz",
        kind: Kind::OptFloat,
        doc: "Tustin prewarp frequency of every law, Hz; None: plain bilinear.",
        get: |c| c.sim.controller.prewarp_hz.map_or(Value::None, Value::F),
        set: |c, v| {
            c.sim.controller.prewarp_hz = opt(&v);
            Ok(())
        },
    },
    // Plant: link.
    float_field!("inertia", "plant.link.inertia", "Link inertia J about the joint, kg m^2 (eq. (1)).", |c| c.sim.plant.link.inertia),
    float_field!("link_length", "plant.link.length", "Link length l, joint to tip, m.", |c| c.sim.plant.link.length),
    float_field!("friction", "plant.link.friction", "Viscous joint friction, N m s/rad.", |c| c.sim.plant.link.friction),
    // Plant: environment.
    Field {
        name: "environment",
        rust: "plant.environment",
        kind: Kind::Name(ENVIRONMENTS),
        doc: "Surface: 'sponge', 'cardboard', 'steel' (sets a Kelvin-Voigt k_e, b_e), or 'custom' when edited (setting 'custom' changes nothing).",
        get: |c| Value::S(c.environment_name().into()),
        set: |c, v| {
            let name = s(&v);
            if name == "custom" {
                return Ok(());
            }
            let surface = Surface::from_name(name).ok_or_else(|| SetError::UnknownName {
                name: name.into(),
                choices: ENVIRONMENTS,
            })?;
            if let ContactModel::KelvinVoigt { k_e, b_e } = surface.environment::<f64>().model {
                c.kv = (k_e, b_e);
            }
            c.model = Model::KelvinVoigt;
            Ok(())
        },
    },
    Field {
        name: "contact_model",
        rust: "plant.environment.model",
        kind: Kind::Name(MODELS),
        doc: "Contact law: 'kelvin_voigt' (eq. (2): k_e, b_e) or 'hunt_crossley' (hc_k, hc_lambda, hc_n).",
        get: |c| Value::S(c.model.name().into()),
        set: |c, v| {
            c.model = match s(&v) {
                "kelvin_voigt" => Model::KelvinVoigt,
                "hunt_crossley" => Model::HuntCrossley,
                other => {
                    return Err(SetError::UnknownName {
                        name: other.into(),
                        choices: MODELS,
                    })
                }
            };
            Ok(())
        },
    },
    float_field!("k_e", "environment.k_e", "Kelvin-Voigt stiffness k_e, N/m (eq. (2)).", |c| c.kv.0),
    float_field!("b_e", "environment.b_e", "Kelvin-Voigt damping B_e, N s/m (eq. (2)).", |c| c.kv.1),
    float_field!("hc_k", "environment.k", "Hunt-Crossley stiffness k, N/m^n.", |c| c.hc.0),
    float_field!("hc_lambda", "environment.lambda", "Hunt-Crossley damping lambda, s/m.", |c| c.hc.1),
    float_field!("hc_n", "environment.n", "Hunt-Crossley exponent n (>= 1).", |c| c.hc.2),
    Field {
        name: "unilateral",
        rust: "plant.environment.unilateral",
        kind: Kind::Bool,
        doc: "True: the surface pushes but never pulls (f_e >= 0); False: eq. (2) literally.",
        get: |c| Value::B(c.sim.plant.environment.unilateral),
        set: |c, v| {
            c.sim.plant.environment.unilateral = b(&v);
            Ok(())
        },
    },
    // Plant: sensors.
    float_field!("force_gain", "sensors.force.gain", "Force sensor gain k_s (eq. (3)).", |c| c.sim.plant.sensors.force.gain),
    float_field!("force_noise", "sensors.force.noise", "Force sensor noise standard deviation, sensed units.", |c| c.sim.plant.sensors.force.noise),
    float_field!("tachometer_gain", "sensors.tachometer.gain", "Tachometer output per rad/s.", |c| c.sim.plant.sensors.tachometer.gain),
    float_field!("tachometer_noise", "sensors.tachometer.noise", "Tachometer noise standard deviation.", |c| c.sim.plant.sensors.tachometer.noise),
    float_field!("accelerometer_gain", "sensors.accelerometer.gain", "Accelerometer output per rad/s^2 of joint acceleration.", |c| c.sim.plant.sensors.accelerometer.gain),
    float_field!("accelerometer_bandwidth_hz", "sensors.accelerometer.bandwidth_hz", "Accelerometer -3 dB bandwidth, Hz (paper: 200).", |c| c.sim.plant.sensors.accelerometer.bandwidth_hz),
    float_field!("accelerometer_resolution", "sensors.accelerometer.resolution", "Accelerometer quantisation of the tip acceleration, m/s^2 (paper: 1e-5 g).", |c| c.sim.plant.sensors.accelerometer.resolution),
    float_field!("accelerometer_noise", "sensors.accelerometer.noise", "Accelerometer noise standard deviation, m/s^2.", |c| c.sim.plant.sensors.accelerometer.noise),
    float_field!("encoder_counts_per_rev", "sensors.encoder.counts_per_rev", "Encoder counts per revolution; 0: ideal.", |c| c.sim.plant.sensors.encoder.counts_per_rev),
    // Plant: actuator and integration.
    float_field!("amplifier_gain", "actuator.gain", "Amplifier gain, N m per command unit.", |c| c.sim.plant.actuator.gain),
    float_field!("torque_limit", "actuator.torque_limit", "Torque saturation |tau_a|, N m; inf: none.", |c| c.sim.plant.actuator.torque_limit),
    Field {
        name: "substeps",
        rust: "plant.substeps",
        kind: Kind::Int,
        doc: "RK4 sub-steps per control period (1 to 10000).",
        get: |c| Value::U(u64::from(c.sim.plant.substeps)),
        set: |c, v| {
            let n = u(&v);
            if n > MAX_SUBSTEPS {
                return Err(SetError::AboveLimit { max: MAX_SUBSTEPS });
            }
            c.sim.plant.substeps = n as u32;
            Ok(())
        },
    },
    float_field!("gap", "plant.gap", "Initial tip distance from the surface, m.", |c| c.sim.plant.gap),
    float_field!("initial_speed", "plant.approach_speed", "Initial tip speed toward the surface, m/s (plant.approach_speed).", |c| c.sim.plant.approach_speed),
    Field {
        name: "seed",
        rust: "plant.seed",
        kind: Kind::Int,
        doc: "Seed of the sensor noise.",
        get: |c| Value::U(c.sim.plant.seed),
        set: |c, v| {
            c.sim.plant.seed = u(&v);
            Ok(())
        },
    },
];
