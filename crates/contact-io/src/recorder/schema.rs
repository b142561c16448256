//! Channels, their JSON Schemas (`jsonschema` schema encoding, `json` messages) and the
//! encoders. Self-describing: the Python `mcap` package and Foxglove decode them without code
//! from this project.
//!
//! **Numbers.** One convention for every number this crate writes to JSON (messages and the
//! configuration metadata), read back by [`parse_number`]: a finite value is a JSON number in
//! shortest round-trip form (`-0.0` keeps its sign); JSON has no infinity or NaN, so those are
//! strings: `"inf"`, `"-inf"`, `"nan"` (the quiet NaN `f64::NAN`), and `"nan:0x<16 hex digits>"`
//! for any other NaN, with its bits (the sign and payload of e.g. `inf - inf`). Every `f64` thus
//! reads back bit for bit.
//!
//! **State fields.** The per-tick numbers are listed once, in [`STATE_NUMBERS`] and
//! [`TRUTH_NUMBERS`]: each entry names the JSON key and says where the value lives in a
//! [`TickRecord`]. The schema, the encoder and [`crate::reader`] all walk these tables, so a
//! reordered or renamed entry cannot put one field's value under another's name.

use super::{Msg, StateMsg};
use crate::diagnostics::Diagnostics;
use crate::diagnostics::{Quantiles, Timing};
use contact_core::controller::ModeEvent;
use contact_core::sim::TickRecord;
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

/// One recorded number of a tick: its JSON key, what it is, and where it lives in a
/// [`TickRecord`] (read by the encoder, written by the reader).
#[derive(Clone, Copy)]
pub struct StateField {
    /// JSON key in `/contact/state` messages.
    pub name: &'static str,
    /// What it is, with units (the schema's `description`).
    pub description: &'static str,
    /// The value of a record.
    pub get: fn(&TickRecord<f64>) -> f64,
    /// Store a value into a record.
    pub set: fn(&mut TickRecord<f64>, f64),
}

impl core::fmt::Debug for StateField {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name)
    }
}

macro_rules! state_field {
    ($name:literal, $desc:literal, |$r:ident| $($path:tt)+) => {
        StateField {
            name: $name,
            description: $desc,
            get: |$r| $($path)+,
            set: |$r, v| $($path)+ = v,
        }
    };
}

/// The per-tick numeric state fields, in the order written.
pub const STATE_NUMBERS: [StateField; 14] = [
    state_field!("t", "time, s", |r| r.t),
    state_field!("position", "joint angle from the encoder, rad", |r| r
        .measurement
        .position),
    state_field!("velocity", "joint velocity from the tachometer", |r| r
        .measurement
        .velocity),
    state_field!(
        "acceleration",
        "joint acceleration from the tip accelerometer",
        |r| r.measurement.acceleration
    ),
    state_field!("force", "sensed force f_f, eq. (3)", |r| r
        .measurement
        .force),
    state_field!("force_desired", "desired force f_d(t)", |r| r.force_desired),
    state_field!("disturbance", "torque disturbance tau_n(t), eq. (1)", |r| r
        .disturbance),
    state_field!("command", "torque command after the limits", |r| r
        .output
        .command),
    state_field!("u_f", "force-law output G_f (f_d - f_f)", |r| r
        .output
        .terms
        .u_f),
    state_field!("u_p", "position-law output G_p (theta_ref - theta)", |r| r
        .output
        .terms
        .u_p),
    state_field!("u_v", "velocity-law output", |r| r.output.terms.u_v),
    state_field!("u_a", "acceleration-law output", |r| r.output.terms.u_a),
    state_field!("theta_ref", "free-motion position reference, rad", |r| r
        .output
        .terms
        .theta_ref),
    state_field!("unsaturated", "command before the limits", |r| r
        .output
        .terms
        .unsaturated),
];

/// The ground-truth fields, written when the backend knows them (simulation).
pub const TRUTH_NUMBERS: [StateField; 6] = [
    state_field!("truth_theta", "true joint angle, rad (simulation)", |r| r
        .truth
        .theta),
    state_field!(
        "truth_omega",
        "true joint velocity, rad/s (simulation)",
        |r| r.truth.omega
    ),
    state_field!(
        "truth_alpha",
        "true joint acceleration, rad/s^2 (simulation)",
        |r| r.truth.alpha
    ),
    state_field!("truth_x", "true penetration, m (simulation)", |r| r.truth.x),
    state_field!(
        "truth_f_e",
        "true reaction force f_e, N (simulation)",
        |r| r.truth.f_e
    ),
    state_field!(
        "truth_tau_a",
        "applied torque after saturation, N m (simulation)",
        |r| r.truth.tau_a
    ),
];

/// Key of the tick index.
pub const TICK: &str = "tick";
/// Key of the mode code ([`contact_core::controller::Mode::code`]).
pub const MODE: &str = "mode";
/// Key of the mode name.
pub const MODE_NAME: &str = "mode_name";
/// Key of the saturation flag.
pub const SATURATED: &str = "saturated";
/// Key of the true contact flag (present exactly when the truth fields are).
pub const TRUTH_IN_CONTACT: &str = "truth_in_contact";

/// The JSON Schema type of a number written by [`write_number`] (a literal, for `concat!`).
macro_rules! number_type {
    () => {
        r#""anyOf":[{"type":"number"},{"type":"string","pattern":"^(inf|-inf|nan|nan:0x[0-9a-f]{16})$"}]"#
    };
}
const NUMBER_TYPE: &str = number_type!();

/// The string of a non-finite number, `None` for a finite one (see the module docs).
fn non_finite_text(v: f64) -> Option<String> {
    if v.is_finite() {
        None
    } else if v.is_nan() {
        Some(if v.to_bits() == f64::NAN.to_bits() {
            "nan".into()
        } else {
            format!("nan:0x{:016x}", v.to_bits())
        })
    } else if v > 0.0 {
        Some("inf".into())
    } else {
        Some("-inf".into())
    }
}

/// Append `v` as JSON, following the crate's number convention (see the module docs).
pub fn write_number(out: &mut String, v: f64) {
    match non_finite_text(v) {
        // Debug formatting of f64 is the shortest string that round-trips exactly.
        None => {
            let _ = write!(out, "{v:?}");
        }
        Some(s) => {
            let _ = write!(out, "\"{s}\"");
        }
    }
}

/// `v` as a JSON value, following the crate's number convention (see the module docs).
pub fn number_value(v: f64) -> serde_json::Value {
    match non_finite_text(v) {
        None => serde_json::json!(v),
        Some(s) => serde_json::Value::String(s),
    }
}

/// Read a number written by [`write_number`] or [`number_value`], bit for bit. `None` for
/// anything else (JSON `null` included: this crate never writes it).
pub fn parse_number(v: &serde_json::Value) -> Option<f64> {
    match v {
        serde_json::Value::Number(n) => n.as_f64(),
        serde_json::Value::String(s) => match s.as_str() {
            "inf" => Some(f64::INFINITY),
            "-inf" => Some(f64::NEG_INFINITY),
            "nan" => Some(f64::NAN),
            s => {
                let hex = s.strip_prefix("nan:0x")?;
                if hex.len() != 16 {
                    return None;
                }
                let v = f64::from_bits(u64::from_str_radix(hex, 16).ok()?);
                v.is_nan().then_some(v)
            }
        },
        _ => None,
    }
}

fn number_prop(out: &mut String, name: &str, desc: &str) {
    let _ = write!(out, r#""{name}":{{{NUMBER_TYPE},"description":"{desc}"}},"#);
}

/// Key of the CRC-32 each metadata record of this crate carries over its other entries: the
/// file's own CRCs cover metadata only in a whole file, and not where the damage is.
pub const METADATA_CRC: &str = "crc32";

/// CRC-32 (ISO-HDLC, as MCAP's) over every entry but [`METADATA_CRC`], each as `key NUL value
/// NUL`, in key order; eight lower-case hex digits.
pub fn metadata_crc(m: &std::collections::BTreeMap<String, String>) -> String {
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);
    let mut d = crc.digest();
    for (k, v) in m.iter().filter(|(k, _)| *k != METADATA_CRC) {
        d.update(k.as_bytes());
        d.update(&[0]);
        d.update(v.as_bytes());
        d.update(&[0]);
    }
    format!("{:08x}", d.finalize())
}

/// `m` with its [`METADATA_CRC`] entry.
pub fn with_crc(
    mut m: std::collections::BTreeMap<String, String>,
) -> std::collections::BTreeMap<String, String> {
    let crc = metadata_crc(&m);
    m.insert(METADATA_CRC.into(), crc);
    m
}

/// JSON Schema of `/contact/state`.
pub fn state_schema() -> String {
    let mut s = String::from(
        r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.State","description":"One control tick: read (state) -> update -> write (command)","type":"object","properties":{"tick":{"type":"integer","description":"tick index"},"#,
    );
    for f in STATE_NUMBERS.iter().chain(TRUTH_NUMBERS.iter()) {
        number_prop(&mut s, f.name, f.description);
    }
    s.push_str(
        r#""mode":{"type":"integer","description":"mode code: 0 free, 1 transition, 2 post_contact, 3 fault"},"mode_name":{"type":"string"},"saturated":{"type":"boolean"},"truth_in_contact":{"type":"boolean"}},"required":["tick","t","force","force_desired","command","mode"]}"#,
    );
    s
}

/// JSON Schema of `/contact/events`.
pub fn events_schema() -> &'static str {
    concat!(
        r#"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.ModeEvent","description":"A switch of the mode machine","type":"object","properties":{"tick":{"type":"integer"},"t":{"#,
        number_type!(),
        r#"},"from":{"type":"integer"},"to":{"type":"integer"},"from_name":{"type":"string"},"to_name":{"type":"string"},"cause":{"type":"string","enum":["contact","settled","contact_lost","non_finite_sensor","sensor_out_of_range","non_finite_command"]}},"required":["tick","t","from","to","cause"]}"#
    )
}

/// JSON Schema of `/contact/diagnostics`.
pub fn diagnostics_schema() -> &'static str {
    concat!(
        r##"{"$schema":"https://json-schema.org/draft/2020-12/schema","title":"contact_rs.Diagnostics","description":"Loop timing (durations in ns), faults and recorder losses","type":"object","$defs":{"q":{"type":"object","properties":{"count":{"type":"integer"},"p50_ns":{"type":"integer"},"p99_ns":{"type":"integer"},"max_ns":{"type":"integer"}}}},"properties":{"tick":{"type":"integer"},"t":{"##,
        number_type!(),
        r##"},"kind":{"type":"string","enum":["periodic","fault","final"]},"ticks":{"type":"integer"},"deadline_misses":{"type":"integer"},"consecutive_misses":{"type":"integer"},"max_consecutive_misses":{"type":"integer"},"lost_periods":{"type":"integer"},"late_commands":{"type":"integer"},"period_jitter":{"$ref":"#/$defs/q"},"compute":{"$ref":"#/$defs/q"},"dropped_records":{"type":"integer"},"dropped_events":{"type":"integer"},"realtime":{"type":"object","properties":{"mode":{"type":"string","enum":["enforce","best_effort","off"]},"priority":{"type":["integer","null"]},"memory_locked":{"type":"boolean"},"cpu":{"type":["integer","null"]},"stack_prefaulted":{"type":"integer"},"refused":{"type":"array","items":{"type":"string"}}}},"end_reason":{"type":["string","null"]},"end_detail":{"type":["string","null"]},"stop_error":{"type":["string","null"]}},"required":["tick","kind","deadline_misses","dropped_records"]}"##
    )
}

fn num(out: &mut String, name: &str, v: f64) {
    let _ = write!(out, r#""{name}":"#);
    write_number(out, v);
    out.push(',');
}

/// Encode a state message into `out` (cleared first).
pub fn encode_state(out: &mut String, m: &StateMsg) {
    out.clear();
    let r = &m.record;
    let o = &r.output;
    let _ = write!(out, r#"{{"{TICK}":{},"#, r.tick);
    for f in &STATE_NUMBERS {
        num(out, f.name, (f.get)(r));
    }
    if m.has_truth {
        for f in &TRUTH_NUMBERS {
            num(out, f.name, (f.get)(r));
        }
        let _ = write!(out, r#""{TRUTH_IN_CONTACT}":{},"#, r.truth.in_contact);
    }
    let _ = write!(
        out,
        r#""{MODE}":{},"{MODE_NAME}":"{}","{SATURATED}":{}}}"#,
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
        Some(v) => {
            // Escaped as JSON: end details may quote OS error texts.
            let v = serde_json::Value::String(v);
            let _ = write!(out, r#""{name}":{v}"#);
        }
        None => {
            let _ = write!(out, r#""{name}":null"#);
        }
    }
}

/// `"dropped_events":N,"realtime":{...},`: what the control thread got.
fn realtime(out: &mut String, d: &Diagnostics) {
    let r = &d.realtime;
    let opt = |v: Option<u64>| v.map_or("null".to_string(), |v| v.to_string());
    let _ = write!(
        out,
        r#""dropped_events":{},"realtime":{{"mode":"{}","priority":{},"memory_locked":{},"cpu":{},"stack_prefaulted":{},"refused":["#,
        d.dropped_events,
        r.mode.name(),
        opt(r.priority.map(u64::from)),
        r.memory_locked,
        opt(r.cpu.map(|c| c as u64)),
        r.stack_prefaulted
    );
    for (i, refusal) in r.refusals().enumerate() {
        // Display texts here are ASCII without quotes or backslashes.
        let _ = write!(out, r#"{}"{refusal}""#, if i > 0 { "," } else { "" });
    }
    out.push_str("]},");
}

/// Encode diagnostics into `out` (cleared first).
pub fn encode_diagnostics(out: &mut String, d: &Diagnostics) {
    out.clear();
    let Timing {
        ticks,
        deadline_misses,
        consecutive_misses,
        max_consecutive_misses,
        lost_periods,
        late_commands,
        period_jitter,
        compute,
    } = d.timing;
    let _ = write!(out, r#"{{"tick":{},"#, d.tick);
    num(out, "t", d.t);
    let _ = write!(
        out,
        r#""kind":"{}","ticks":{ticks},"deadline_misses":{deadline_misses},"consecutive_misses":{consecutive_misses},"max_consecutive_misses":{max_consecutive_misses},"lost_periods":{lost_periods},"late_commands":{late_commands},"dropped_records":{},"#,
        d.kind.name(),
        d.dropped
    );
    quantiles(out, "period_jitter", &period_jitter);
    quantiles(out, "compute", &compute);
    realtime(out, d);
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

#[cfg(test)]
mod tests {
    use super::*;
    use contact_core::controller::{Measurement, Mode, Output, Terms};
    use contact_core::sim::Truth;
    use serde_json::Value;

    /// A record whose every number is different (so a misplaced value shows).
    fn distinct() -> TickRecord<f64> {
        TickRecord {
            tick: 7,
            t: 0.007,
            measurement: Measurement {
                position: 1.5,
                velocity: 2.5,
                acceleration: 3.5,
                force: 4.5,
            },
            force_desired: 5.5,
            disturbance: 6.5,
            output: Output {
                command: 7.5,
                mode: Mode::Transition,
                event: None,
                terms: Terms {
                    u_f: 8.5,
                    u_p: 9.5,
                    u_v: 10.5,
                    u_a: 11.5,
                    theta_ref: 12.5,
                    unsaturated: 13.5,
                    saturated: true,
                },
            },
            truth: Truth {
                theta: 14.5,
                omega: 15.5,
                alpha: 16.5,
                x: 17.5,
                f_e: 18.5,
                tau_a: 19.5,
                in_contact: true,
            },
        }
    }

    fn encoded(r: &TickRecord<f64>, has_truth: bool) -> Value {
        let mut out = String::new();
        encode_state(
            &mut out,
            &StateMsg {
                record: *r,
                has_truth,
            },
        );
        serde_json::from_str(&out).unwrap()
    }

    #[test]
    fn every_key_holds_its_own_field() {
        // Written out by hand, apart from the tables: a swapped table entry fails here.
        let r = distinct();
        let (m, o, tr) = (&r.measurement, &r.output, &r.truth);
        let want = [
            ("t", r.t),
            ("position", m.position),
            ("velocity", m.velocity),
            ("acceleration", m.acceleration),
            ("force", m.force),
            ("force_desired", r.force_desired),
            ("disturbance", r.disturbance),
            ("command", o.command),
            ("u_f", o.terms.u_f),
            ("u_p", o.terms.u_p),
            ("u_v", o.terms.u_v),
            ("u_a", o.terms.u_a),
            ("theta_ref", o.terms.theta_ref),
            ("unsaturated", o.terms.unsaturated),
            ("truth_theta", tr.theta),
            ("truth_omega", tr.omega),
            ("truth_alpha", tr.alpha),
            ("truth_x", tr.x),
            ("truth_f_e", tr.f_e),
            ("truth_tau_a", tr.tau_a),
        ];
        let v = encoded(&r, true);
        for (key, value) in want {
            assert_eq!(v[key].as_f64(), Some(value), "`{key}`");
        }
        assert_eq!(v["tick"], 7);
        assert_eq!(v["mode"], Mode::Transition.code());
        assert_eq!(v["mode_name"], "transition");
        assert_eq!(v["saturated"], true);
        assert_eq!(v["truth_in_contact"], true);
        // Nothing written that is not checked above.
        assert_eq!(v.as_object().unwrap().len(), want.len() + 5);
        let without = encoded(&r, false);
        assert!(without.get("truth_theta").is_none() && without.get("truth_in_contact").is_none());
    }

    #[test]
    fn getters_and_setters_of_each_entry_agree() {
        let r = distinct();
        let mut blank = distinct();
        for f in STATE_NUMBERS.iter().chain(&TRUTH_NUMBERS) {
            (f.set)(&mut blank, -1.0);
        }
        for f in STATE_NUMBERS.iter().chain(&TRUTH_NUMBERS) {
            (f.set)(&mut blank, (f.get)(&r));
        }
        assert_eq!(blank, r, "each setter writes the field its getter reads");
    }

    #[test]
    fn the_schema_lists_exactly_the_encoded_keys() {
        let schema: Value = serde_json::from_str(&state_schema()).unwrap();
        let props = schema["properties"].as_object().unwrap();
        let v = encoded(&distinct(), true);
        let mut written: Vec<&String> = v.as_object().unwrap().keys().collect();
        let mut listed: Vec<&String> = props.keys().collect();
        written.sort();
        listed.sort();
        assert_eq!(written, listed);
        for f in STATE_NUMBERS.iter().chain(&TRUTH_NUMBERS) {
            assert_eq!(props[f.name]["description"], f.description);
        }
        for s in [events_schema(), diagnostics_schema()] {
            serde_json::from_str::<Value>(s).unwrap();
        }
    }

    #[test]
    fn the_events_schema_lists_every_cause() {
        let v: Value = serde_json::from_str(events_schema()).unwrap();
        let listed: Vec<&str> = v["properties"]["cause"]["enum"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap())
            .collect();
        let all: Vec<&str> = contact_core::controller::Cause::ALL
            .iter()
            .map(|c| c.name())
            .collect();
        assert_eq!(listed, all);
    }

    #[test]
    fn metadata_crc_covers_keys_and_values() {
        let mut m = std::collections::BTreeMap::new();
        m.insert("json".to_string(), "{\"dt\":0.001}".to_string());
        let signed = with_crc(m.clone());
        assert_eq!(metadata_crc(&signed), signed[METADATA_CRC]);
        let mut value = signed.clone();
        value.insert("json".into(), "{\"dt\":0.003}".into());
        assert_ne!(metadata_crc(&value), signed[METADATA_CRC]);
        let mut key = m;
        key.insert("jsom".into(), key["json"].clone());
        key.remove("json");
        assert_ne!(metadata_crc(&key), signed[METADATA_CRC]);
    }

    #[test]
    fn every_f64_round_trips_bit_for_bit() {
        let odd_nan = f64::from_bits(0xfff8_0000_0000_0001);
        let computed_nan = f64::INFINITY - f64::INFINITY;
        let samples = [
            0.0,
            -0.0,
            1.0 / 3.0,
            -2.9,
            f64::MIN_POSITIVE,
            f64::from_bits(1), // smallest subnormal
            f64::MAX,
            f64::MIN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            odd_nan,
            computed_nan,
        ];
        for v in samples {
            let mut s = String::new();
            write_number(&mut s, v);
            let parsed: Value = serde_json::from_str(&s).unwrap();
            let back = parse_number(&parsed).unwrap();
            assert_eq!(back.to_bits(), v.to_bits(), "{v:e} written as {s}");
            let via_value = parse_number(&number_value(v)).unwrap();
            assert_eq!(via_value.to_bits(), v.to_bits(), "{v:e} as a value");
        }
        assert_eq!(number_value(f64::INFINITY), "inf");
        assert_eq!(number_value(f64::NEG_INFINITY), "-inf");
        assert_eq!(number_value(f64::NAN), "nan");
        for bad in [
            Value::Null,
            Value::from("Infinity"),
            Value::from("nan:0x0000000000000001"), // the bits of a subnormal, not a NaN
            Value::from("nan:0x7ff8"),
            Value::Bool(true),
        ] {
            assert_eq!(parse_number(&bad), None, "{bad}");
        }
    }

    #[test]
    fn a_record_with_non_finite_values_encodes_as_valid_json() {
        let mut r = distinct();
        r.measurement.force = f64::NAN;
        r.output.command = f64::NEG_INFINITY;
        r.truth.f_e = f64::INFINITY - f64::INFINITY;
        let v = encoded(&r, true);
        assert_eq!(v["force"], "nan");
        assert_eq!(v["command"], "-inf");
        let f_e = parse_number(&v["truth_f_e"]).unwrap();
        assert_eq!(f_e.to_bits(), r.truth.f_e.to_bits());
    }
}
