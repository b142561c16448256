//! Channels, their JSON Schemas (`jsonschema` schema encoding, `json` messages) and the
//! encoders. Self-describing: the Python `mcap` package and Foxglove decode them without code
//! from this project. Non-finite numbers, which JSON cannot hold, are written as `null`.

use super::{Msg, StateMsg};
use crate::diagnostics::Diagnostics;
use crate::diagnostics::{Quantiles, Timing};
use contact_core::controller::ModeEvent;
use core::fmt::Write;

/// Topic of the per-tick state.
pub const STATE_TOPIC: &str = "/contact/state";
/// Topic of the mode events.
pub const EVENTS_TOPIC: &str = "/contact/events";
/// Topic of the diagnostics (deadline statistics, faults, dropped records).
pub const DIAGNOSTICS_TOPIC: &str = "/contact/diagnostics";

/// Name of the metadata record holding the full configuration (key `json`).
pub const CONFIG_METADATA: &str = "contact_rs.config";
/// Name of the metadata record describing the run (crate versions, rate, start time).
pub const RUN_METADATA: &str = "contact_rs.run";

/// The per-tick numeric state fields, in the order written.
pub const STATE_NUMBERS: [(&str, &str); 14] = [
    ("t", "time, s"),
    ("position", "joint angle from the encoder, rad"),
    ("velocity", "joint velocity from the tachometer"),
    (
        "acceleration",
        "joint acceleration from the tip accelerometer",
    ),
    ("force", "sensed force f_f, eq. (3)"),
    ("force_desired", "desired force f_d(t)"),
    ("disturbance", "torque disturbance tau_n(t), eq. (1)"),
    ("command", "torque command after the limits"),
    ("u_f", "force-law output G_f (f_d - f_f)"),
    ("u_p", "position-law output G_p (theta_ref - theta)"),
    ("u_v", "velocity-law output"),
    ("u_a", "acceleration-law output"),
    ("theta_ref", "free-motion position reference, rad"),
    ("unsaturated", "command before the limits"),
];

/// The ground-truth fields, written when the backend knows them (simulation).
pub const TRUTH_NUMBERS: [(&str, &str); 6] = [
    ("truth_theta", "true joint angle, rad (simulation)"),
    ("truth_omega", "true joint velocity, rad/s (simulation)"),
    (
        "truth_alpha",
        "true joint acceleration, rad/s^2 (simulation)",
    ),
    ("truth_x", "true penetration, m (simulation)"),
    ("truth_f_e", "true reaction force f_e, N (simulation)"),
    (
        "truth_tau_a",
        "applied torque after saturation, N m (simulation)",
    ),
];

fn number_prop(out: &mut String, name: &str, desc: &str) {
    let _ = write!(
        out,
        r#""{name}":{{"type":["number","null"],"description":"{desc}"}},"#
    );
}

/// JSON Schema of `/contact/state`.
pub fn state_schema() -> String {
    let mut s = String::from(
        r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.State","description":"One control tick: read (state) -> update -> write (command)","type":"object","properties":{"tick":{"type":"integer","description":"tick index"},"#,
    );
    for (n, d) in STATE_NUMBERS.iter().chain(TRUTH_NUMBERS.iter()) {
        number_prop(&mut s, n, d);
    }
    s.push_str(
        r#""mode":{"type":"integer","description":"mode code: 0 free, 1 transition, 2 post_contact, 3 fault"},"mode_name":{"type":"string"},"saturated":{"type":"boolean"},"truth_in_contact":{"type":"boolean"}},"required":["tick","t","force","force_desired","command","mode"]}"#,
    );
    s
}

/// JSON Schema of `/contact/events`.
pub fn events_schema() -> &'static str {
    r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.ModeEvent","description":"A switch of the mode machine","type":"object","properties":{"tick":{"type":"integer"},"t":{"type":"number"},"from":{"type":"integer"},"to":{"type":"integer"},"from_name":{"type":"string"},"to_name":{"type":"string"},"cause":{"type":"string","enum":["contact","settled","contact_lost","non_finite_sensor"]}},"required":["tick","t","from","to","cause"]}"#
}

/// JSON Schema of `/contact/diagnostics`.
pub fn diagnostics_schema() -> &'static str {
    r##"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.Diagnostics","description":"Loop timing (durations in ns), faults and recorder losses","type":"object","$defs":{"q":{"type":"object","properties":{"count":{"type":"integer"},"p50_ns":{"type":"integer"},"p99_ns":{"type":"integer"},"max_ns":{"type":"integer"}}}},"properties":{"tick":{"type":"integer"},"t":{"type":"number"},"kind":{"type":"string","enum":["periodic","fault","final"]},"ticks":{"type":"integer"},"deadline_misses":{"type":"integer"},"consecutive_misses":{"type":"integer"},"max_consecutive_misses":{"type":"integer"},"period_jitter":{"$ref":"#/$defs/q"},"compute":{"$ref":"#/$defs/q"},"dropped_records":{"type":"integer"},"end_reason":{"type":["string","null"]},"end_detail":{"type":["string","null"]},"stop_error":{"type":["string","null"]}},"required":["tick","kind","deadline_misses","dropped_records"]}"##
}

fn num(out: &mut String, name: &str, v: f64) {
    if v.is_finite() {
        // Debug formatting of f64 is the shortest string that round-trips exactly.
        let _ = write!(out, r#""{name}":{v:?},"#);
    } else {
        let _ = write!(out, r#""{name}":null,"#);
    }
}

/// Encode a state message into `out` (cleared first).
pub fn encode_state(out: &mut String, m: &StateMsg) {
    out.clear();
    let r = &m.record;
    let o = &r.output;
    let _ = write!(out, r#"{{"tick":{},"#, r.tick);
    let vals = [
        r.t,
        r.measurement.position,
        r.measurement.velocity,
        r.measurement.acceleration,
        r.measurement.force,
        r.force_desired,
        r.disturbance,
        o.command,
        o.terms.u_f,
        o.terms.u_p,
        o.terms.u_v,
        o.terms.u_a,
        o.terms.theta_ref,
        o.terms.unsaturated,
    ];
    for ((name, _), v) in STATE_NUMBERS.iter().zip(vals) {
        num(out, name, v);
    }
    if m.has_truth {
        let tr = &r.truth;
        let truth = [tr.theta, tr.omega, tr.alpha, tr.x, tr.f_e, tr.tau_a];
        for ((name, _), v) in TRUTH_NUMBERS.iter().zip(truth) {
            num(out, name, v);
        }
        let _ = write!(out, r#""truth_in_contact":{},"#, tr.in_contact);
    }
    let _ = write!(
        out,
        r#""mode":{},"mode_name":"{}","saturated":{}}}"#,
        o.mode.code(),
        o.mode.name(),
        o.terms.saturated
    );
}

/// Encode a mode event at time `t` into `out` (cleared first).
pub fn encode_event(out: &mut String, t: f64, e: &ModeEvent) {
    out.clear();
    let _ = write!(out, r#"{{"tick":{},"#, e.tick);
    num(out, "t", t);
    let _ = write!(
        out,
        r#""from":{},"to":{},"from_name":"{}","to_name":"{}","cause":"{}"}}"#,
        e.from.code(),
        e.to.code(),
        e.from.name(),
        e.to.name(),
        e.cause.name()
    );
}

fn quantiles(out: &mut String, name: &str, q: &Quantiles) {
    let _ = write!(
        out,
        r#""{name}":{{"count":{},"p50_ns":{},"p99_ns":{},"max_ns":{}}},"#,
        q.count, q.p50_ns, q.p99_ns, q.max_ns
    );
}

fn opt_str(out: &mut String, name: &str, v: Option<String>) {
    match v {
        // Display texts here are ASCII without quotes or backslashes.
        Some(v) => {
            let _ = write!(out, r#""{name}":"{v}""#);
        }
        None => {
            let _ = write!(out, r#""{name}":null"#);
        }
    }
}

/// Encode diagnostics into `out` (cleared first).
pub fn encode_diagnostics(out: &mut String, d: &Diagnostics) {
    out.clear();
    let Timing {
        ticks,
        deadline_misses,
        consecutive_misses,
        max_consecutive_misses,
        period_jitter,
        compute,
    } = d.timing;
    let _ = write!(out, r#"{{"tick":{},"#, d.tick);
    num(out, "t", d.t);
    let _ = write!(
        out,
        r#""kind":"{}","ticks":{ticks},"deadline_misses":{deadline_misses},"consecutive_misses":{consecutive_misses},"max_consecutive_misses":{max_consecutive_misses},"dropped_records":{},"#,
        d.kind.name(),
        d.dropped
    );
    quantiles(out, "period_jitter", &period_jitter);
    quantiles(out, "compute", &compute);
    opt_str(out, "end_reason", d.end.map(|e| e.name().to_string()));
    out.push(',');
    opt_str(out, "end_detail", d.end.map(|e| e.to_string()));
    out.push(',');
    opt_str(
        out,
        "stop_error",
        d.stop_error.map(|e| e.name().to_string()),
    );
    out.push('}');
}

/// Encode any message: its topic index (0 state, 1 events, 2 diagnostics) and log time, ns.
pub(crate) fn encode(out: &mut String, msg: &Msg) -> (usize, u64) {
    let ns = |t: f64| {
        if t.is_finite() && t > 0.0 {
            (t * 1e9).round() as u64
        } else {
            0
        }
    };
    match msg {
        Msg::State(m) => {
            encode_state(out, m);
            (0, ns(m.record.t))
        }
        Msg::Event { t, event } => {
            encode_event(out, *t, event);
            (1, ns(*t))
        }
        Msg::Diagnostics(d) => {
            encode_diagnostics(out, d);
            (2, ns(d.t))
        }
    }
}
