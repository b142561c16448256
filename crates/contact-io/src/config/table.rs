//! The field table: every field of a run's configuration, described once, in the order they
//! are applied (`environment` before `k_e`, so a dict or a sweep grid that names both ends with
//! the explicit stiffness). The Python `Scenario`, the recorded JSON (written and read back),
//! the error names and the generated stubs and docs all come from [`FIELDS`].
//!
//! A new field is one entry here (and its home in contact-core); see docs/architecture.md,
//! "Adding a field".

use super::field::{Field, Kind, Range, Recorded, SetError, Value};
use super::flat::Model;
use contact_core::controller::{ContinuousLaw, Feedback, Topology};
use contact_core::filter::TransferFunction;
use contact_core::plant::ContactModel;
use contact_core::scenario::Surface;
use contact_core::sim::Pulse;
use contact_core::Error;

/// The most RK4 sub-steps per control period a configuration accepts (contact-core's bound,
/// checked when the field is set, so a typo such as `2**31` fails at once with the bound in the
/// message).
pub const MAX_SUBSTEPS: u64 = contact_core::plant::MAX_SUBSTEPS as u64;

/// Names accepted by `environment`.
pub const ENVIRONMENTS: &[&str] = &["sponge", "cardboard", "steel", "custom"];
/// Names accepted by `feedback`.
pub const FEEDBACKS: &[&str] = &["integral", "velocity", "accel_velocity"];
/// Names accepted by `topology`.
pub const TOPOLOGIES: &[&str] = &["cascade", "parallel"];
/// Names accepted by `contact_model`.
pub const MODELS: &[&str] = &["kelvin_voigt", "hunt_crossley"];

/// A sensor gain or noise level: finite and within contact-core's sensor scale.
const SCALE: Range = Range::Rule("finite, |x| <= contact_core::plant::MAX_SENSOR_SCALE");
/// A sensor noise level.
const NOISE: Range = Range::Rule(">= 0, at most contact_core::plant::MAX_SENSOR_SCALE");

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

fn name_error(v: &Value, choices: &'static [&'static str]) -> SetError {
    SetError::UnknownName {
        name: s(v).into(),
        choices,
    }
}

/// A float field stored at `place`.
macro_rules! float {
    ($name:literal, $path:literal, $unit:literal, $range:expr, $doc:literal, |$c:ident| $place:expr) => {
        // Braces keep rustfmt from turning the place into a block.
        float! { $name, $path, $unit, $range, $doc, Recorded::Always, |$c| $place }
    };
    ($name:literal, $path:literal, $unit:literal, $range:expr, $doc:literal, $rec:expr, |$c:ident| $place:expr) => {
        Field {
            name: $name,
            path: $path,
            kind: Kind::Float,
            unit: $unit,
            range: $range,
            doc: $doc,
            json: None,
            recorded: $rec,
            get: |$c| Value::F($place),
            set: |$c, v| {
                $place = f(&v);
                Ok(())
            },
            law: None,
        }
    };
}

/// One number of an optional pulse `$opt` (`None`: no pulse).
macro_rules! pulse {
    ($name:literal, $path:literal, $group:literal, $unit:literal, $range:expr, $doc:literal, |$c:ident| $opt:expr, $part:ident) => {
        Field {
            name: $name,
            path: $path,
            kind: Kind::OptFloat,
            unit: $unit,
            range: $range,
            doc: $doc,
            json: None,
            recorded: Recorded::InGroup($group),
            get: |$c| $opt.as_ref().map_or(Value::None, |p| Value::F(p.$part)),
            set: |$c, v| {
                pulse_set(&mut $opt, v, |p| &mut p.$part);
                Ok(())
            },
            law: None,
        }
    };
}

/// A control law of `controller.laws`.
macro_rules! law {
    ($name:literal, $num:literal, $den:literal, $doc:literal, $law:ident) => {
        Field {
            name: $name,
            path: concat!("controller.laws.", $name),
            kind: Kind::Tf,
            unit: "",
            range: Range::Rule("proper, at most the law length of coefficients, finite"),
            doc: $doc,
            json: None,
            recorded: Recorded::Always,
            get: |c| tf_value(&c.sim.controller.laws.$law),
            set: |c, v| {
                c.sim.controller.laws.$law = tf_set($num, $den, v)?;
                Ok(())
            },
            law: Some(|c| &mut c.sim.controller.laws.$law),
        }
    };
}

/// A name field read and written through `from_name` / `name()` at `place`.
macro_rules! name {
    ($name:literal, $path:literal, $names:expr, $ty:ident, $doc:literal, |$c:ident| $place:expr) => {
        Field {
            name: $name,
            path: $path,
            kind: Kind::Name($names),
            unit: "",
            range: Range::Any,
            doc: $doc,
            json: None,
            recorded: Recorded::Always,
            get: |$c| Value::S($place.name().into()),
            set: |$c, v| {
                $place = $ty::from_name(s(&v)).ok_or_else(|| name_error(&v, $names))?;
                Ok(())
            },
            law: None,
        }
    };
}

const KV: Recorded = Recorded::WithModel(Model::KelvinVoigt);
const HC: Recorded = Recorded::WithModel(Model::HuntCrossley);

/// Every field, in the order they are applied.
#[rustfmt::skip]
pub static FIELDS: &[Field] = &[
    // Run.
    float!("dt", "dt", "s", Range::Positive, "Control period (paper: 1e-3).", |c| c.sim.dt),
    float!("duration", "duration", "s", Range::Positive, "Length of the run.", |c| c.sim.duration),
    float!("f_d", "force.f_d", "N", Range::Rule("> 0, at most sensor_range_force"), "Desired force f_d (paper: 2.9).", |c| c.sim.force.f_d),
    pulse!("pulse_start", "force.pulse.start", "force.pulse", "s", Range::NonNegative, "Start of the f_d pulse (Figs. 9-10); None: no pulse.", |c| c.sim.force.pulse, start),
    pulse!("pulse_duration", "force.pulse.duration", "force.pulse", "s", Range::NonNegative, "Length of the f_d pulse; None: no pulse.", |c| c.sim.force.pulse, duration),
    pulse!("pulse_amplitude", "force.pulse.amplitude", "force.pulse", "N", Range::Rule("finite, |f_d + amplitude| <= sensor_range_force"), "Height of the f_d pulse; None: no pulse.", |c| c.sim.force.pulse, amplitude),
    pulse!("disturbance_start", "disturbance.start", "disturbance", "s", Range::NonNegative, "Start of the torque disturbance pulse tau_n of eq. (1); None: none.", |c| c.sim.disturbance, start),
    pulse!("disturbance_duration", "disturbance.duration", "disturbance", "s", Range::NonNegative, "Length of the torque disturbance pulse; None: none.", |c| c.sim.disturbance, duration),
    pulse!("disturbance_amplitude", "disturbance.amplitude", "disturbance", "N m", Range::Finite, "Height of the torque disturbance pulse; None: none.", |c| c.sim.disturbance, amplitude),
    // Controller.
    name!("feedback", "controller.feedback", FEEDBACKS, Feedback, "Feedbacks connected in contact: 'integral' (Fig. 4), 'velocity' (Fig. 5), 'accel_velocity' (Fig. 7).", |c| c.sim.controller.feedback),
    name!("topology", "controller.topology", TOPOLOGIES, Topology, "How G_a and G_v combine: 'cascade' (eq. (9)) or 'parallel'.", |c| c.sim.controller.topology),
    law!("g_f", "g_f.num", "g_f.den", "Force law G_f (num, den), descending powers of s (eq. (24): 48/s).", g_f),
    law!("g_a", "g_a.num", "g_a.den", "Acceleration law G_a (eq. (24): 3.96e6/((s+30)(s+219))).", g_a),
    law!("g_v", "g_v.num", "g_v.den", "Velocity law G_v (eq. (24): 4100/(s+75)).", g_v),
    law!("g_p", "g_p.num", "g_p.den", "Free-motion position law G_p (not in the paper: 500).", g_p),
    float!("epsilon", "controller.mode.epsilon", "N", Range::Positive, "Contact threshold: contact when f_f >= epsilon (paper: 10 % of f_d).", |c| c.sim.controller.mode.epsilon),
    float!("loss_threshold", "controller.mode.loss_threshold", "N", Range::Rule("> 0, <= epsilon"), "Contact lost when f_f < loss_threshold ...", |c| c.sim.controller.mode.loss_threshold),
    float!("loss_dwell", "controller.mode.loss_dwell", "s", Range::NonNegative, "... for at least this long.", |c| c.sim.controller.mode.loss_dwell),
    float!("settle_band", "controller.mode.settle_band", "", Range::Rule("> 0, < 1"), "Settled when |f_d - f_f| <= settle_band * f_d (a fraction) ...", |c| c.sim.controller.mode.settle_band),
    float!("settle_dwell", "controller.mode.settle_dwell", "s", Range::NonNegative, "... for at least this long.", |c| c.sim.controller.mode.settle_dwell),
    float!("settle_min_time", "controller.mode.settle_min_time", "s", Range::NonNegative, "... and no earlier than this long after contact (0: no least time).", |c| c.sim.controller.mode.settle_min_time),
    float!("impact_duration", "controller.mode.impact_duration", "s", Range::NonNegative, "Impact phase from the first sample in contact, with its push of impact_gain (0: none).", |c| c.sim.controller.mode.impact_duration),
    float!("approach_speed", "controller.approach_speed", "m/s", Range::NonNegative, "Free-motion reference speed of the tip (paper: 0.195).", |c| c.sim.controller.approach_speed),
    float!("command_min", "controller.command_min", "", Range::Rule("not NaN, < command_max, not +inf"), "Lower command limit (anti-windup on G_f); -inf: none.", |c| c.sim.controller.command_min),
    float!("command_max", "controller.command_max", "", Range::Rule("not NaN, > command_min, not -inf"), "Upper command limit; inf: none.", |c| c.sim.controller.command_max),
    float!("post_contact_gain", "controller.post_contact_gain", "", Range::Positive, "Factor on G_f in post-contact mode (1: the paper; bumpless at the switch).", |c| c.sim.controller.post_contact_gain),
    float!("impact_gain", "controller.impact_gain", "command per sensed unit", Range::Finite, "Impact-phase push per unit of the largest force sensed since contact above impact_threshold (0: the paper).", |c| c.sim.controller.impact_gain),
    float!("impact_threshold", "controller.impact_threshold", "sensed units", Range::Finite, "Sensed force below which an impact gets no push.", |c| c.sim.controller.impact_threshold),
    float!("impact_release", "controller.impact_release", "s", Range::NonNegative, "Time constant of the push's release after the impact phase (0: at once).", |c| c.sim.controller.impact_release),
    float!("gain_window", "controller.gain_window", "s", Range::NonNegative, "Window after contact of the force-loop gain estimate that G_f is divided by (0: none).", |c| c.sim.controller.gain_window),
    float!("loop_gain", "controller.loop_gain", "sensed units per command unit", Range::NonNegative, "Nominal force-loop gain k_s k_amp / l of the estimate (0: none).", |c| c.sim.controller.loop_gain),
    float!("loop_momentum", "controller.loop_momentum", "sensed units s per tachometer unit", Range::Finite, "Nominal tip momentum per tachometer unit k_s m l / k_t of the estimate.", |c| c.sim.controller.loop_momentum),
    float!("stopped_gain", "controller.stopped_gain", "", Range::Positive, "Factor on G_f in the transition after the gain estimate's window where the tip stopped within it (1: none).", |c| c.sim.controller.stopped_gain),
    float!("sensor_range_position", "controller.sensor_range.position", "rad", Range::Positive, "Largest valid |position| reading; beyond it the controller faults.", |c| c.sim.controller.sensor_range.position),
    float!("sensor_range_velocity", "controller.sensor_range.velocity", "tachometer units", Range::Positive, "Largest valid |velocity| reading.", |c| c.sim.controller.sensor_range.velocity),
    float!("sensor_range_acceleration", "controller.sensor_range.acceleration", "accelerometer units", Range::Positive, "Largest valid |acceleration| reading.", |c| c.sim.controller.sensor_range.acceleration),
    float!("sensor_range_force", "controller.sensor_range.force", "sensed units", Range::Positive, "Largest valid |force| reading (and |f_d|).", |c| c.sim.controller.sensor_range.force),
    Field {
        name: "prewarp_hz",
        path: "controller.prewarp_hz",
        kind: Kind::OptFloat,
        unit: "Hz",
        range: Range::Rule("> 0, below the Nyquist frequency 1/(2 dt), or None"),
        doc: "Tustin prewarp frequency of every law; None: plain bilinear.",
        json: None,
        recorded: Recorded::Always,
        get: |c| c.sim.controller.prewarp_hz.map_or(Value::None, Value::F),
        set: |c, v| {
            c.sim.controller.prewarp_hz = opt(&v);
            Ok(())
        },
        law: None,
    },
    // Plant: link.
    float!("inertia", "plant.link.inertia", "kg m^2", Range::Positive, "Link inertia J about the joint (eq. (1)).", |c| c.sim.plant.link.inertia),
    float!("link_length", "plant.link.length", "m", Range::Positive, "Link length l, joint to tip.", |c| c.sim.plant.link.length),
    float!("friction", "plant.link.friction", "N m s/rad", Range::NonNegative, "Viscous joint friction.", |c| c.sim.plant.link.friction),
    // Plant: environment.
    Field {
        name: "environment",
        path: "plant.environment",
        kind: Kind::Name(ENVIRONMENTS),
        unit: "",
        range: Range::Any,
        doc: "Surface: 'sponge', 'cardboard', 'steel' (sets a Kelvin-Voigt k_e, b_e), or 'custom' when edited (setting 'custom' changes nothing).",
        json: None,
        recorded: Recorded::Never,
        get: |c| Value::S(c.environment_name().into()),
        set: |c, v| {
            let name = s(&v);
            if name == "custom" {
                return Ok(());
            }
            let surface = Surface::from_name(name).ok_or_else(|| name_error(&v, ENVIRONMENTS))?;
            if let ContactModel::KelvinVoigt { k_e, b_e } = surface.environment::<f64>().model {
                c.kv = (k_e, b_e);
            }
            c.model = Model::KelvinVoigt;
            Ok(())
        },
        law: None,
    },
    Field {
        name: "contact_model",
        path: "plant.environment.model",
        kind: Kind::Name(MODELS),
        unit: "",
        range: Range::Any,
        doc: "Contact law: 'kelvin_voigt' (eq. (2): k_e, b_e) or 'hunt_crossley' (hc_k, hc_lambda, hc_n).",
        json: Some("plant.environment.model.type"),
        recorded: Recorded::Always,
        get: |c| Value::S(c.model.name().into()),
        set: |c, v| {
            c.model = match s(&v) {
                "kelvin_voigt" => Model::KelvinVoigt,
                "hunt_crossley" => Model::HuntCrossley,
                _ => return Err(name_error(&v, MODELS)),
            };
            Ok(())
        },
        law: None,
    },
    float!("k_e", "plant.environment.model.k_e", "N/m", Range::NonNegative, "Kelvin-Voigt stiffness k_e (eq. (2)).", KV, |c| c.kv.0),
    float!("b_e", "plant.environment.model.b_e", "N s/m", Range::NonNegative, "Kelvin-Voigt damping B_e (eq. (2)).", KV, |c| c.kv.1),
    float!("hc_k", "plant.environment.model.k", "N/m^n", Range::NonNegative, "Hunt-Crossley stiffness k.", HC, |c| c.hc.0),
    float!("hc_lambda", "plant.environment.model.lambda", "s/m", Range::NonNegative, "Hunt-Crossley damping lambda.", HC, |c| c.hc.1),
    float!("hc_n", "plant.environment.model.n", "", Range::Rule(">= 1, finite"), "Hunt-Crossley exponent n.", HC, |c| c.hc.2),
    Field {
        name: "unilateral",
        path: "plant.environment.unilateral",
        kind: Kind::Bool,
        unit: "",
        range: Range::Any,
        doc: "True: the surface pushes but never pulls (f_e >= 0); False: eq. (2) literally.",
        json: None,
        recorded: Recorded::Always,
        get: |c| Value::B(c.sim.plant.environment.unilateral),
        set: |c, v| {
            c.sim.plant.environment.unilateral = b(&v);
            Ok(())
        },
        law: None,
    },
    // Plant: sensors.
    float!("force_gain", "plant.sensors.force.gain", "", SCALE, "Force sensor gain k_s (eq. (3)).", |c| c.sim.plant.sensors.force.gain),
    float!("force_noise", "plant.sensors.force.noise", "sensed units", NOISE, "Force sensor noise standard deviation.", |c| c.sim.plant.sensors.force.noise),
    float!("tachometer_gain", "plant.sensors.tachometer.gain", "per rad/s", SCALE, "Tachometer output per rad/s.", |c| c.sim.plant.sensors.tachometer.gain),
    float!("tachometer_noise", "plant.sensors.tachometer.noise", "sensed units", NOISE, "Tachometer noise standard deviation.", |c| c.sim.plant.sensors.tachometer.noise),
    float!("accelerometer_gain", "plant.sensors.accelerometer.gain", "per rad/s^2", SCALE, "Accelerometer output per rad/s^2 of joint acceleration.", |c| c.sim.plant.sensors.accelerometer.gain),
    float!("accelerometer_bandwidth_hz", "plant.sensors.accelerometer.bandwidth_hz", "Hz", Range::Rule("> 0, below 1/(2 h) for the RK4 sub-step h"), "Accelerometer -3 dB bandwidth (paper: 200).", |c| c.sim.plant.sensors.accelerometer.bandwidth_hz),
    float!("accelerometer_resolution", "plant.sensors.accelerometer.resolution", "m/s^2", Range::Rule("0 or a normal positive number"), "Accelerometer quantisation of the tip acceleration (paper: 1e-5 g).", |c| c.sim.plant.sensors.accelerometer.resolution),
    float!("accelerometer_noise", "plant.sensors.accelerometer.noise", "m/s^2", NOISE, "Accelerometer noise standard deviation.", |c| c.sim.plant.sensors.accelerometer.noise),
    float!("encoder_counts_per_rev", "plant.sensors.encoder.counts_per_rev", "", Range::NonNegative, "Encoder counts per revolution; 0: ideal.", |c| c.sim.plant.sensors.encoder.counts_per_rev),
    // Plant: actuator and integration.
    float!("amplifier_gain", "plant.actuator.gain", "N m per command unit", Range::Finite, "Amplifier gain.", |c| c.sim.plant.actuator.gain),
    float!("torque_limit", "plant.actuator.torque_limit", "N m", Range::Rule("> 0 (inf: none)"), "Torque saturation |tau_a|; inf: none.", |c| c.sim.plant.actuator.torque_limit),
    Field {
        name: "substeps",
        path: "plant.substeps",
        kind: Kind::Int { max: MAX_SUBSTEPS },
        unit: "",
        range: Range::Rule("1 to contact_core::plant::MAX_SUBSTEPS"),
        doc: "RK4 sub-steps per control period.",
        json: None,
        recorded: Recorded::Always,
        get: |c| Value::U(u64::from(c.sim.plant.substeps)),
        set: |c, v| {
            let n = u(&v);
            if n > MAX_SUBSTEPS {
                return Err(SetError::AboveLimit { max: MAX_SUBSTEPS });
            }
            c.sim.plant.substeps = n as u32;
            Ok(())
        },
        law: None,
    },
    float!("gap", "plant.gap", "m", Range::NonNegative, "Initial tip distance from the surface.", |c| c.sim.plant.gap),
    float!("initial_speed", "plant.approach_speed", "m/s", Range::Finite, "Initial tip speed toward the surface.", |c| c.sim.plant.approach_speed),
    Field {
        name: "seed",
        path: "plant.seed",
        kind: Kind::Wide,
        unit: "",
        range: Range::Any,
        doc: "Seed of the sensor noise.",
        json: None,
        recorded: Recorded::Always,
        get: |c| Value::U(c.sim.plant.seed),
        set: |c, v| {
            c.sim.plant.seed = u(&v);
            Ok(())
        },
        law: None,
    },
];
