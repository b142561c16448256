//! `contact_rs.Scenario`: a plain, picklable, editable configuration with flat fields (see
//! [`crate::fields`]).

use crate::errors::{self, Exc};
use crate::fields::{self, Config, Field, Kind, SetError, Value, FIELDS};
use contact_core::controller::{Feedback, Laws};
use contact_core::filter::Iir;
use contact_core::scenario::Surface;
use contact_core::sim::{SimConfig, Simulation};
use contact_core::Error;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString, PyTuple, PyType};

/// Python value of a field value.
pub fn to_py(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::F(x) => PyFloat::new(py, *x).into_any().unbind(),
        Value::None => py.None(),
        Value::U(x) => x.into_pyobject(py)?.into_any().unbind(),
        Value::B(x) => PyBool::new(py, *x).to_owned().into_any().unbind(),
        Value::S(x) => PyString::new(py, x).into_any().unbind(),
        Value::Tf(n, d) => {
            let n = PyTuple::new(py, n)?;
            let d = PyTuple::new(py, d)?;
            PyTuple::new(py, [n, d])?.into_any().unbind()
        }
    })
}

fn type_error(py: Python<'_>, field: &Field, obj: &Bound<'_, PyAny>) -> PyErr {
    let r = obj.repr().map(|r| r.to_string()).unwrap_or_default();
    errors::raise(
        py,
        Exc::FieldType,
        format!(
            "{} must be {}, got {r}",
            field.name,
            field.kind.annotation()
        ),
        Some(field.name),
        Some(obj.clone().unbind()),
    )
}

fn coefficients(obj: &Bound<'_, PyAny>) -> Option<Vec<f64>> {
    if obj.is_instance_of::<PyString>() {
        return None;
    }
    let mut out = Vec::new();
    for item in obj.try_iter().ok()? {
        let item = item.ok()?;
        if item.is_instance_of::<PyBool>() {
            return None;
        }
        out.push(item.extract::<f64>().ok()?);
    }
    Some(out)
}

/// The field value of a Python object, checked against the field's kind.
pub fn from_py(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let py = obj.py();
    let bad = || type_error(py, field, obj);
    let number = |o: &Bound<'_, PyAny>| -> Option<f64> {
        if o.is_instance_of::<PyBool>() || o.is_instance_of::<PyString>() {
            None
        } else {
            o.extract::<f64>().ok()
        }
    };
    Ok(match field.kind {
        Kind::Float => Value::F(number(obj).ok_or_else(bad)?),
        Kind::OptFloat if obj.is_none() => Value::None,
        Kind::OptFloat => Value::F(number(obj).ok_or_else(bad)?),
        Kind::Int => {
            if !obj.is_instance_of::<PyInt>() || obj.is_instance_of::<PyBool>() {
                // Also accept numpy integers (they are not PyInt subclasses).
                let index = obj.call_method0("__index__").map_err(|_| bad())?;
                return from_py(field, &index);
            }
            match obj.extract::<u64>() {
                Ok(x) => Value::U(x),
                Err(_) => {
                    let r = obj.repr().map(|r| r.to_string()).unwrap_or_default();
                    return Err(errors::raise(
                        py,
                        Exc::OutOfRange,
                        format!("{} = {r}: must be an integer in [0, 2**64)", field.name),
                        Some(field.name),
                        Some(obj.clone().unbind()),
                    ));
                }
            }
        }
        Kind::Bool => {
            // numpy.bool_ is not a PyBool subclass.
            let t = obj
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default();
            if obj.is_instance_of::<PyBool>() || t == "bool" || t == "bool_" {
                Value::B(obj.is_truthy()?)
            } else {
                return Err(bad());
            }
        }
        Kind::Name(_) => Value::S(
            obj.cast::<PyString>()
                .map_err(|_| bad())?
                .to_str()?
                .to_owned(),
        ),
        Kind::Tf => {
            let parts: Vec<Bound<'_, PyAny>> = obj
                .try_iter()
                .map_err(|_| bad())?
                .collect::<PyResult<_>>()
                .map_err(|_| bad())?;
            if parts.len() != 2 || obj.is_instance_of::<PyString>() {
                return Err(bad());
            }
            let num = coefficients(&parts[0]).ok_or_else(bad)?;
            let den = coefficients(&parts[1]).ok_or_else(bad)?;
            Value::Tf(num, den)
        }
    })
}

/// Applies a checked value, mapping a refusal to the Python hierarchy.
pub fn set_value(py: Python<'_>, c: &mut Config, field: &Field, v: Value) -> PyResult<()> {
    let shown = to_py(py, &v)?;
    (field.set)(c, v).map_err(|e| match e {
        SetError::Core(e) => field_error(py, field, shown, &e),
        SetError::UnknownName { name, choices } => unknown_name(py, field.name, &name, choices),
    })
}

/// An `UnknownNameError` listing the accepted names.
pub fn unknown_name(py: Python<'_>, what: &str, name: &str, choices: &[&str]) -> PyErr {
    errors::raise(
        py,
        Exc::UnknownName,
        format!("unknown {what} {name:?}; expected one of {choices:?}"),
        Some(what),
        Some(PyString::new(py, name).into_any().unbind()),
    )
}

fn field_error(py: Python<'_>, field: &Field, value: Py<PyAny>, e: &Error) -> PyErr {
    let r = value
        .bind(py)
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_default();
    errors::raise(
        py,
        errors::class_of(e),
        format!("{} = {r}: {e}", field.name),
        Some(field.name),
        Some(value),
    )
}

/// A contact-core error raised while building `c`, naming the flat field and its value.
pub fn config_error(py: Python<'_>, c: &Config, e: &Error) -> PyErr {
    match fields::field_of_param(e.param()) {
        Some(field) => {
            let value = to_py(py, &(field.get)(c)).unwrap_or_else(|_| py.None());
            field_error(py, field, value, e)
        }
        None => errors::raise(
            py,
            errors::class_of(e),
            e.to_string(),
            Some(e.param()),
            None,
        ),
    }
}

/// Checks what contact-core cannot name unambiguously, then builds the loop once.
pub fn validate(c: &Config) -> Result<SimConfig<f64>, Error> {
    let sim = c.sim();
    if !sim.plant.approach_speed.is_finite() {
        return Err(Error::NonFinite {
            param: "plant.approach_speed",
        });
    }
    // Design each law here so a Tustin error names the law, not a bare "num" / "dt".
    let laws = &sim.controller.laws;
    for (law, num, den) in [
        (&laws.g_f, "g_f.num", "g_f.den"),
        (&laws.g_a, "g_a.num", "g_a.den"),
        (&laws.g_v, "g_v.num", "g_v.den"),
        (&laws.g_p, "g_p.num", "g_p.den"),
    ] {
        if sim.dt > 0.0 && sim.dt.is_finite() {
            Iir::tustin(law, sim.dt, sim.controller.prewarp_hz).map_err(|e| match e {
                Error::Singular { .. } => Error::Singular { param: den },
                Error::Improper { param: "num" } => Error::Improper { param: num },
                Error::Improper { .. } => Error::Improper { param: den },
                e => e,
            })?;
        }
    }
    Simulation::new(&sim)?;
    Ok(sim)
}

/// A complete configuration of one closed-loop run: the rig (link, sensors, actuator), the
/// environment, the controller (laws, feedback, thresholds) and the desired-force profile.
#[pyclass(module = "contact_rs._contact_rs", name = "Scenario", eq)]
#[derive(Clone, PartialEq)]
pub struct PyScenario {
    pub config: Config,
}

fn surface(py: Python<'_>, name: &str) -> PyResult<Surface> {
    Surface::from_name(name)
        .ok_or_else(|| unknown_name(py, "environment", name, &["sponge", "cardboard", "steel"]))
}

fn feedback(py: Python<'_>, name: &str) -> PyResult<Feedback> {
    Feedback::from_name(name).ok_or_else(|| unknown_name(py, "feedback", name, fields::FEEDBACKS))
}

/// The field of a name, or an `UnknownFieldError` with a suggestion.
pub fn field_named(py: Python<'_>, name: &str) -> PyResult<&'static Field> {
    fields::field(name).ok_or_else(|| {
        let close = FIELDS
            .iter()
            .filter(|f| similar(f.name, name))
            .map(|f| f.name)
            .collect::<Vec<_>>();
        let hint = if close.is_empty() {
            String::from("; see Scenario.fields()")
        } else {
            format!("; did you mean {}?", close.join(" or "))
        };
        let err = errors::raise(
            py,
            Exc::UnknownField,
            format!("Scenario has no field {name:?}{hint}"),
            Some(name),
            None,
        );
        // AttributeError's own `name` attribute, used by Python's suggestions.
        let _ = err.value(py).setattr("name", name);
        err
    })
}

fn similar(a: &str, b: &str) -> bool {
    a.contains(b) && b.len() >= 3 || b.contains(a) || edit_distance(a, b) <= 2
}

fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

impl PyScenario {
    fn apply(&mut self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<()> {
        for (k, _) in values.iter() {
            let k: String = k.extract()?;
            field_named(py, &k)?;
        }
        // Table order: `environment` before `k_e`, whatever the dict's order.
        for field in FIELDS {
            if let Some(obj) = values.get_item(field.name)? {
                let v = from_py(field, &obj)?;
                set_value(py, &mut self.config, field, v)?;
            }
        }
        Ok(())
    }
}

impl PyScenario {
    /// A paper preset (`pulse`: the Figs. 9-10 variant) with keyword overrides.
    fn preset(
        py: Python<'_>,
        environment: &str,
        feedback: &str,
        pulse: bool,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut s = Self {
            config: fields::preset(
                surface(py, environment)?,
                self::feedback(py, feedback)?,
                pulse,
            ),
        };
        if let Some(f) = fields {
            s.apply(py, f)?;
        }
        Ok(s)
    }
}

#[pymethods]
impl PyScenario {
    /// One of the nine runs of Figs. 4, 5 and 7; keyword arguments override fields.
    #[classmethod]
    #[pyo3(signature = (environment, feedback, **fields))]
    fn paper(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        environment: &str,
        feedback: &str,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Self::preset(py, environment, feedback, false, fields)
    }

    /// The f_d pulse run of Figs. 9-10 (50 ms pulse of +f_d at 0.6 s, in post-contact, 1.5 s long).
    #[classmethod]
    #[pyo3(signature = (environment, feedback, **fields))]
    fn pulse(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        environment: &str,
        feedback: &str,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Self::preset(py, environment, feedback, true, fields)
    }

    /// The robust law of docs/design.md on `environment` (1 s, no pulse); keyword arguments
    /// override fields (the pulse fields give the Figs. 9-10 run).
    #[classmethod]
    #[pyo3(signature = (environment, **fields))]
    fn robust(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        environment: &str,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut s = Self {
            config: fields::robust_preset(surface(py, environment)?),
        };
        if let Some(f) = fields {
            s.apply(py, f)?;
        }
        Ok(s)
    }

    /// A scenario from a dict of fields (as `to_dict` returns); missing fields take the values
    /// of `Scenario.paper("steel", "accel_velocity")`.
    #[classmethod]
    fn from_dict(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        d: &Bound<'_, PyDict>,
    ) -> PyResult<Self> {
        let mut s = Self {
            config: fields::preset(Surface::Steel, Feedback::AccelVelocity, false),
        };
        s.apply(py, d)?;
        Ok(s)
    }

    /// One of the nine runs of Figs. 4, 5 and 7 with the analytic laws of eq. (15) in place of
    /// the filters of eq. (24): G_f = k_f/s, G_v = k_v, G_a = k_a/s with k_f = 48,
    /// k_v = 4100/75 and k_a = 3.96e6/219 (the mid-band asymptotes of eq. (24)); G_p unchanged.
    /// Keyword arguments override fields.
    #[classmethod]
    #[pyo3(signature = (environment, feedback, **fields))]
    fn paper_analytic(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        environment: &str,
        feedback: &str,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut s = Self::preset(py, environment, feedback, false, None)?;
        s.config.sim.controller.laws = Laws::paper_analytic();
        if let Some(f) = fields {
            s.apply(py, f)?;
        }
        Ok(s)
    }

    /// The names of every field, in the order they are applied.
    #[staticmethod]
    fn fields() -> Vec<&'static str> {
        FIELDS.iter().map(|f| f.name).collect()
    }

    /// `{field: (rust_path, python_type, description)}` for every field.
    #[staticmethod]
    fn field_docs() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
        FIELDS
            .iter()
            .map(|f| (f.name, f.rust, f.kind.annotation(), f.doc))
            .collect()
    }

    /// Every field as a plain dict (round-trips through `from_dict`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for f in FIELDS {
            d.set_item(f.name, to_py(py, &(f.get)(&self.config))?)?;
        }
        Ok(d)
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// A copy with some fields changed.
    #[pyo3(signature = (**fields))]
    fn replace(&self, py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut s = self.clone();
        if let Some(f) = fields {
            s.apply(py, f)?;
        }
        Ok(s)
    }

    /// Raises the `ConfigError` that `simulate` would raise, naming the field and its value.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        validate(&self.config)
            .map(|_| ())
            .map_err(|e| config_error(py, &self.config, &e))
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let f = field_named(py, name)?;
        to_py(py, &(f.get)(&self.config))
    }

    fn __setattr__(
        &mut self,
        py: Python<'_>,
        name: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let f = field_named(py, name)?;
        let v = from_py(f, value)?;
        set_value(py, &mut self.config, f, v)
    }

    fn __delattr__(&mut self, name: &str) -> PyResult<()> {
        Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "Scenario field {name:?} cannot be deleted"
        )))
    }

    fn __dir__(&self) -> Vec<&'static str> {
        let mut v: Vec<&'static str> = FIELDS.iter().map(|f| f.name).collect();
        v.extend([
            "copy",
            "field_docs",
            "fields",
            "from_dict",
            "paper",
            "paper_analytic",
            "pulse",
            "replace",
            "to_dict",
            "validate",
        ]);
        v
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let from_dict = py.get_type::<PyScenario>().getattr("from_dict")?;
        Ok((from_dict, (self.to_dict(py)?,)))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let env = self.config.environment_name();
        let base_env = Surface::from_name(env).unwrap_or(Surface::Steel);
        let fb = self.config.sim.controller.feedback;
        let pulse = self.config.sim.force.pulse.is_some();
        let base = fields::preset(base_env, fb, pulse);
        let mut parts = vec![format!("{:?}", base_env.name()), format!("{:?}", fb.name())];
        for f in FIELDS {
            let v = (f.get)(&self.config);
            if f.name != "environment" && v != (f.get)(&base) {
                parts.push(format!("{}={}", f.name, to_py(py, &v)?.bind(py).repr()?));
            }
        }
        let ctor = if pulse { "pulse" } else { "paper" };
        Ok(format!("Scenario.{ctor}({})", parts.join(", ")))
    }
}

/// Registers the class and gives it one property per field, so `dir()`, `help()` and the type
/// stubs see the fields (access still goes through the field table).
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyScenario>()?;
    let cls = py.get_type::<PyScenario>();
    let builtins = py.import("builtins")?;
    let property = builtins.getattr("property")?;
    for f in FIELDS {
        let name = f.name;
        let getter = pyo3::types::PyCFunction::new_closure(
            py,
            None,
            None,
            move |args, _kw| -> PyResult<Py<PyAny>> {
                let py = args.py();
                let this = args.get_item(0)?;
                let s = this.cast::<PyScenario>()?.borrow();
                let field = fields::field(name).expect("field of the table");
                to_py(py, &(field.get)(&s.config))
            },
        )?;
        let setter = pyo3::types::PyCFunction::new_closure(
            py,
            None,
            None,
            move |args, _kw| -> PyResult<()> {
                let py = args.py();
                let this = args.get_item(0)?;
                let value = args.get_item(1)?;
                let mut s = this.cast::<PyScenario>()?.borrow_mut();
                let field = fields::field(name).expect("field of the table");
                let v = from_py(field, &value)?;
                set_value(py, &mut s.config, field, v)
            },
        )?;
        let doc = format!("{} ({}; Rust `{}`)", f.doc, f.kind.annotation(), f.rust);
        let prop = property.call1((getter, setter, py.None(), doc))?;
        cls.setattr(name, prop)?;
    }
    Ok(())
}
