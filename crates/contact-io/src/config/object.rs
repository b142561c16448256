//! A JSON object being read field by field, recording what is missing, unknown or of the
//! wrong kind into one [`ConfigError`] (so every offending field is named at once).

use super::error::ConfigError;
use crate::recorder::schema::parse_number;
use serde_json::{Map, Value};

/// A JSON object being read: records what is missing, unknown or of the wrong kind.
pub(super) struct Obj<'a> {
    path: String,
    map: Option<&'a Map<String, Value>>,
    seen: Vec<&'static str>,
}

impl<'a> Obj<'a> {
    pub(super) fn new(v: Option<&'a Value>, path: String, err: &mut ConfigError) -> Self {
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

    pub(super) fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    /// The value of `k`; `None` (recorded as missing, unless the whole object is) when absent.
    pub(super) fn get(&mut self, k: &'static str, err: &mut ConfigError) -> Option<&'a Value> {
        self.seen.push(k);
        let m = self.map?;
        let v = m.get(k);
        if v.is_none() {
            err.missing.push(self.key(k));
        }
        v
    }

    pub(super) fn obj(&mut self, k: &'static str, err: &mut ConfigError) -> Obj<'a> {
        let path = self.key(k);
        let v = self.get(k, err);
        Obj::new(v, path, err)
    }

    pub(super) fn num(&mut self, k: &'static str, err: &mut ConfigError) -> f64 {
        match self.get(k, err) {
            None => 0.0,
            Some(v) => parse_number(v).unwrap_or_else(|| {
                err.invalid
                    .push((self.key(k), "a number or \"inf\", \"-inf\", \"nan\""));
                0.0
            }),
        }
    }

    pub(super) fn opt_num(&mut self, k: &'static str, err: &mut ConfigError) -> Option<f64> {
        match self.get(k, err) {
            Some(Value::Null) | None => None,
            Some(_) => {
                self.seen.pop();
                Some(self.num(k, err))
            }
        }
    }

    pub(super) fn bool(&mut self, k: &'static str, err: &mut ConfigError) -> bool {
        match self.get(k, err) {
            None => false,
            Some(v) => v.as_bool().unwrap_or_else(|| {
                err.invalid.push((self.key(k), "true or false"));
                false
            }),
        }
    }

    pub(super) fn name<T>(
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

    pub(super) fn array<const M: usize>(
        &mut self,
        k: &'static str,
        err: &mut ConfigError,
    ) -> [f64; M] {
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
    pub(super) fn finish(self, err: &mut ConfigError) {
        if let Some(m) = self.map {
            for k in m.keys() {
                if !self.seen.contains(&k.as_str()) {
                    err.unknown.push(self.key(k));
                }
            }
        }
    }
}
