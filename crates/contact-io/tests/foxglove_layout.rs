//! The Foxglove layout in `docs/` plots force, desired force and command, and
//! every field it names exists in the recorded schema.

use contact_io::recorder::schema::{
    diagnostics_schema, events_schema, state_schema, DIAGNOSTICS_TOPIC, EVENTS_TOPIC, STATE_TOPIC,
};
use serde_json::Value;

fn layout() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/foxglove-layout.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Every `"value"` / `"topicPath"` string in the layout.
fn paths(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                match (k.as_str(), x) {
                    ("value" | "topicPath", Value::String(s)) => out.push(s.clone()),
                    _ => paths(x, out),
                }
            }
        }
        Value::Array(a) => a.iter().for_each(|x| paths(x, out)),
        _ => {}
    }
}

#[test]
fn the_layout_plots_force_desired_force_and_command_from_real_fields() {
    let l = layout();
    let mut all = Vec::new();
    paths(&l, &mut all);
    for want in ["force", "force_desired", "command"] {
        assert!(
            all.contains(&format!("{STATE_TOPIC}.{want}")),
            "layout does not plot {want}"
        );
    }
    let state: Value = serde_json::from_str(&state_schema()).unwrap();
    let topics = [
        (STATE_TOPIC, state),
        (EVENTS_TOPIC, serde_json::from_str(events_schema()).unwrap()),
        (
            DIAGNOSTICS_TOPIC,
            serde_json::from_str(diagnostics_schema()).unwrap(),
        ),
    ];
    for p in &all {
        let (topic, schema) = topics
            .iter()
            .find(|(t, _)| p == t || p.starts_with(&format!("{t}.")))
            .unwrap_or_else(|| panic!("layout path {p} names no recorded topic"));
        if let Some(field) = p.strip_prefix(&format!("{topic}.")) {
            assert!(
                schema["properties"].get(field).is_some(),
                "{p}: no field `{field}` in the {topic} schema"
            );
        }
    }
    // Every panel placed in the layout tree is configured.
    let mut placed = Vec::new();
    fn leaves(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) => out.push(s.clone()),
            Value::Object(m) => {
                for k in ["first", "second"] {
                    if let Some(x) = m.get(k) {
                        leaves(x, out);
                    }
                }
            }
            _ => {}
        }
    }
    leaves(&l["layout"], &mut placed);
    for id in &placed {
        assert!(
            l["configById"].get(id).is_some(),
            "panel {id} not configured"
        );
    }
    assert_eq!(placed.len(), l["configById"].as_object().unwrap().len());
}
