//! The flat field table of a Python `Scenario`: one source of truth for attribute access,
//! `to_dict` / `from_dict`, sweep grids, the generated docs and error messages.
//!
//! A `Scenario` is a [`Config`]: the nested Rust `SimConfig<f64>` plus the parameters of the
//! contact model that is not selected (so switching `contact_model` back and forth loses
//! nothing). Each [`Field`] names one flat attribute, the Rust path it maps to, and a getter and
//! setter on plain Rust [`Value`]s, so a sweep can apply grid values without the GIL.

use contact_core::controller::{ContinuousLaw, Feedback, Topology};
use contact_core::filter::TransferFunction;
use contact_core::plant::ContactModel;
use contact_core::scenario::{self, Surface};
use contact_core::sim::{Pulse, SimConfig};
use contact_core::Error;

/// The contact model selected in a [`Config`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Model {
    /// Kelvin-Voigt, eq. (2).
    KelvinVoigt,
    /// Hunt-Crossley.
    HuntCrossley,
}

impl Model {
    fn name(self) -> &'static str {
        match self {
            Model::KelvinVoigt => "kelvin_voigt",
            Model::HuntCrossley => "hunt_crossley",
        }
    }
}

/// A Python-side scenario: a `SimConfig<f64>` with both contact models' parameters kept.
#[derive(Clone, Copy, Debug)]
pub struct Config {
    /// Everything but the environment model, which [`Config::sim`] fills in.
    pub sim: SimConfig<f64>,
    /// Selected contact model.
    pub model: Model,
    /// Kelvin-Voigt `(k_e, b_e)`.
    pub kv: (f64, f64),
    /// Hunt-Crossley `(k, lambda, n)`.
    pub hc: (f64, f64, f64),
}

impl PartialEq for Config {
    /// Equal when they run the same configuration and keep the same inactive-model parameters
    /// (`sim.plant.environment` itself is only filled in by [`Config::sim`]).
    fn eq(&self, other: &Self) -> bool {
        self.sim() == other.sim()
            && self.model == other.model
            && self.kv == other.kv
            && self.hc == other.hc
    }
}

/// The Kelvin-Voigt `(k_e, b_e)` of the steel surface (the shadow parameters of a scenario
/// built on a Hunt-Crossley contact).
fn steel_kelvin_voigt() -> (f64, f64) {
    match Surface::Steel.environment::<f64>().model {
        ContactModel::KelvinVoigt { k_e, b_e } => (k_e, b_e),
        ContactModel::HuntCrossley { .. } => (f64::NAN, f64::NAN),
    }
}

impl Config {
    /// From a Rust configuration (the Hunt-Crossley shadow defaults to a Hertzian contact).
    pub fn from_sim(sim: SimConfig<f64>) -> Self {
        let (model, kv, hc) = match sim.plant.environment.model {
            ContactModel::KelvinVoigt { k_e, b_e } => {
                (Model::KelvinVoigt, (k_e, b_e), (1e6, 0.0, 1.5))
            }
            ContactModel::HuntCrossley { k, lambda, n } => {
                (Model::HuntCrossley, steel_kelvin_voigt(), (k, lambda, n))
            }
        };
        Self { sim, model, kv, hc }
    }

    /// The Rust configuration this scenario stands for.
    pub fn sim(&self) -> SimConfig<f64> {
        let mut s = self.sim;
        s.plant.environment.model = match self.model {
            Model::KelvinVoigt => ContactModel::KelvinVoigt {
                k_e: self.kv.0,
                b_e: self.kv.1,
            },
            Model::HuntCrossley => ContactModel::HuntCrossley {
                k: self.hc.0,
                lambda: self.hc.1,
                n: self.hc.2,
            },
        };
        s
    }

    /// The preset this configuration reads as an edit of: its surface (steel when custom), its
    /// feedback, and the pulse run when it has a pulse. `repr` lists the fields that differ.
    pub fn preset_base(&self) -> Config {
        let surface = Surface::from_name(self.environment_name()).unwrap_or(Surface::Steel);
        let pulse = self.sim.force.pulse.is_some();
        preset(surface, self.sim.controller.feedback, pulse)
    }

    /// The surface name when the contact model is one of the calibrated surfaces.
    pub fn environment_name(&self) -> &'static str {
        if self.model == Model::KelvinVoigt {
            for s in Surface::ALL {
                if let ContactModel::KelvinVoigt { k_e, b_e } = s.environment::<f64>().model {
                    if (k_e, b_e) == self.kv {
                        return s.name();
                    }
                }
            }
        }
        "custom"
    }
}

/// A field value in plain Rust, converted from / to Python by [`Kind`].
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A float.
    F(f64),
    /// No value (an optional field that is unset).
    None,
    /// An unsigned integer.
    U(u64),
    /// A boolean.
    B(bool),
    /// A name.
    S(String),
    /// A transfer function `(num, den)`, descending powers of s.
    Tf(Vec<f64>, Vec<f64>),
}

/// The Python type of a field.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `float`.
    Float,
    /// `float | None`.
    OptFloat,
    /// `int` (non-negative).
    Int,
    /// `bool`.
    Bool,
    /// One of the given names.
    Name(&'static [&'static str]),
    /// `(num, den)` tuples of floats.
    Tf,
}

impl Kind {
    /// The Python annotation of the kind.
    pub fn annotation(self) -> &'static str {
        match self {
            Kind::Float => "float",
            Kind::OptFloat => "float | None",
            Kind::Int => "int",
            Kind::Bool => "bool",
            Kind::Name(_) => "str",
            Kind::Tf => "tuple[tuple[float, ...], tuple[float, ...]]",
        }
    }
}

/// Why a setter refused a value.
#[derive(Clone, Debug, PartialEq)]
pub enum SetError {
    /// A contact-core validation error.
    Core(Error),
    /// An integer above the field's bound.
    AboveLimit {
        /// The largest accepted value.
        max: u64,
    },
    /// A name not among the choices.
    UnknownName {
        /// The rejected name.
        name: String,
        /// The accepted names.
        choices: &'static [&'static str],
    },
}

impl From<Error> for SetError {
    fn from(e: Error) -> Self {
        SetError::Core(e)
    }
}

type Get = fn(&Config) -> Value;
type Set = fn(&mut Config, Value) -> Result<(), SetError>;

/// One flat attribute of a `Scenario`.
pub struct Field {
    /// Flat Python name.
    pub name: &'static str,
    /// The Rust path it maps to (also the `param` of contact-core errors about it).
    pub rust: &'static str,
    /// Python type.
    pub kind: Kind,
    /// One-line description with units.
    pub doc: &'static str,
    /// Getter.
    pub get: Get,
    /// Setter (the value already has the field's kind).
    pub set: Set,
}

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

/// The preset of Figs. 4, 5 and 7 (or the pulse run of Figs. 9-10).
/// The robust preset on `surface` (see `contact_core::scenario::robust`).
pub fn robust_preset(surface: Surface) -> Config {
    Config::from_sim(scenario::robust::<f64>(surface))
}

pub fn preset(surface: Surface, feedback: Feedback, pulse: bool) -> Config {
    let sim = if pulse {
        scenario::pulse::<f64>(surface, feedback)
    } else {
        scenario::paper::<f64>(surface, feedback)
    };
    Config::from_sim(sim)
}

#[cfg(test)]
mod tests {
    use super::*;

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
