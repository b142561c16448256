//! `contact_rs.Scenario`: a plain, picklable, editable configuration with flat fields (see
//! [`crate::fields`]).
//!
//! The submodules: [`convert`] (Python values to field values and back), [`validate`] (a
//! scenario checked before it runs) and [`error`] (how a refusal is raised).

mod convert;
mod error;
mod validate;

pub use convert::{from_py, number, to_py};
pub use error::{config_error, field_named, set_value, unknown_name};
pub use validate::{validate, validate_run};

use crate::errors::{self, Exc};
use crate::fields::{self, Config, Field, Value, FIELDS};
use contact_core::controller::{Feedback, Laws};
use contact_core::scenario::Surface;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyType};

/// A complete configuration of one closed-loop run: the rig (link, sensors, actuator), the
/// environment, the controller (laws, feedback, thresholds) and the desired-force profile.
#[pyclass(module = "contact_rs._contact_rs", name = "Scenario", eq)]
#[derive(Clone)]
pub struct PyScenario {
    pub config: Config,
}

impl PartialEq for PyScenario {
    /// Equal when every field is: a NaN equals a NaN (a scenario equals its copy, its pickle
    /// and its `repr` evaluated back), and `0.0` equals `-0.0`, as floats compare.
    fn eq(&self, other: &Self) -> bool {
        FIELDS
            .iter()
            .all(|f| same_value(&(f.get)(&self.config), &(f.get)(&other.config)))
    }
}

/// Field values equal as Python compares them, except that a NaN equals a NaN.
pub fn same_value(a: &Value, b: &Value) -> bool {
    let same = |x: f64, y: f64| x == y || (x.is_nan() && y.is_nan());
    match (a, b) {
        (Value::F(x), Value::F(y)) => same(*x, *y),
        (Value::Tf(n, d), Value::Tf(m, e)) => {
            n.len() == m.len()
                && d.len() == e.len()
                && n.iter()
                    .zip(m)
                    .chain(d.iter().zip(e))
                    .all(|(x, y)| same(*x, *y))
        }
        (a, b) => a == b,
    }
}

fn surface(py: Python<'_>, name: &str) -> PyResult<Surface> {
    Surface::from_name(name)
        .ok_or_else(|| unknown_name(py, "environment", name, &["sponge", "cardboard", "steel"]))
}

fn feedback(py: Python<'_>, name: &str) -> PyResult<Feedback> {
    Feedback::from_name(name).ok_or_else(|| unknown_name(py, "feedback", name, fields::FEEDBACKS))
}

impl PyScenario {
    /// Applies a dict of fields to this (unshared) scenario.
    fn apply(&mut self, py: Python<'_>, values: &Bound<'_, PyDict>) -> PyResult<()> {
        // A snapshot of the keys: converting a value may run Python code that edits the dict.
        for k in values.keys() {
            let k: String = k.extract().map_err(|_| {
                let r = errors::shown(&k);
                errors::raise(
                    py,
                    Exc::FieldType,
                    format!("Scenario field names are strings, got {r}"),
                    None,
                    Some(k.clone().unbind()),
                )
            })?;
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

    /// A copy of the configuration of a Python `Scenario`, without holding a borrow (the
    /// caller may run Python code afterwards).
    pub fn config_of(slf: &Bound<'_, Self>) -> PyResult<Config> {
        Ok(slf.try_borrow()?.config)
    }

    /// Sets one field: the value is converted (which may run Python code, even code that
    /// reads or writes this scenario) before the scenario is borrowed.
    fn set_field(slf: &Bound<'_, Self>, field: &Field, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let py = slf.py();
        let v = from_py(field, value)?;
        let mut config = Self::config_of(slf)?;
        set_value(py, &mut config, field, v)?;
        slf.try_borrow_mut()?.config = config;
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

    /// The robust law of docs/robust-law.md on `environment` (1 s, no pulse); keyword arguments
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

    /// `(name, rust_path, python_type, description)` for every field: the path in
    /// `SimConfig<f64>` (also the recorded JSON's), and the description with unit and range.
    #[staticmethod]
    fn field_docs() -> Vec<(&'static str, &'static str, &'static str, String)> {
        FIELDS
            .iter()
            .map(|f| (f.name, f.path, f.kind.annotation(), f.describe()))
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
    fn replace(
        slf: &Bound<'_, Self>,
        py: Python<'_>,
        fields: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut s = Self {
            config: Self::config_of(slf)?,
        };
        if let Some(f) = fields {
            s.apply(py, f)?;
        }
        Ok(s)
    }

    /// Raises the `ConfigError` that `simulate` would raise, naming the field and its value.
    fn validate(&self, py: Python<'_>) -> PyResult<()> {
        validate_run(py, &self.config, false).map(|_| ())
    }

    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let f = field_named(py, name)?;
        to_py(py, &(f.get)(&self.config))
    }

    fn __setattr__(slf: &Bound<'_, Self>, name: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let f = field_named(slf.py(), name)?;
        Self::set_field(slf, f, value)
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
        let base = self.config.preset_base();
        let fb = self.config.sim.controller.feedback;
        let pulse = self.config.sim.force.pulse.is_some();
        let base_env = base.environment_name();
        let mut parts = vec![format!("{base_env:?}"), format!("{:?}", fb.name())];
        for f in FIELDS {
            let v = (f.get)(&self.config);
            if f.name != "environment" && v != (f.get)(&base) {
                parts.push(format!("{}={}", f.name, literal(py, &v)?));
            }
        }
        let ctor = if pulse { "pulse" } else { "paper" };
        Ok(format!("Scenario.{ctor}({})", parts.join(", ")))
    }
}

/// A Python expression of a float that evaluates back to it (`float('nan')` for NaN).
fn float_literal(py: Python<'_>, x: f64) -> PyResult<String> {
    Ok(if x.is_nan() {
        "float('nan')".into()
    } else if x.is_infinite() {
        if x > 0.0 {
            "float('inf')"
        } else {
            "-float('inf')"
        }
        .into()
    } else {
        PyFloat::new(py, x).repr()?.to_string()
    })
}

/// A Python expression of a field value that evaluates back to it, so `repr(scenario)`
/// evaluates back to an equal scenario whatever its floats are.
fn literal(py: Python<'_>, v: &Value) -> PyResult<String> {
    let tuple = |c: &[f64]| -> PyResult<String> {
        let items = c
            .iter()
            .map(|&x| float_literal(py, x))
            .collect::<PyResult<Vec<_>>>()?;
        Ok(match items.len() {
            1 => format!("({},)", items[0]),
            _ => format!("({})", items.join(", ")),
        })
    };
    match v {
        Value::F(x) => float_literal(py, *x),
        Value::Tf(n, d) => Ok(format!("({}, {})", tuple(n)?, tuple(d)?)),
        v => Ok(to_py(py, v)?.bind(py).repr()?.to_string()),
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
    for field in FIELDS {
        let getter = pyo3::types::PyCFunction::new_closure(
            py,
            None,
            None,
            move |args, _kw| -> PyResult<Py<PyAny>> {
                let py = args.py();
                let this = args.get_item(0)?;
                let config = PyScenario::config_of(this.cast::<PyScenario>()?)?;
                to_py(py, &(field.get)(&config))
            },
        )?;
        let setter = pyo3::types::PyCFunction::new_closure(
            py,
            None,
            None,
            move |args, _kw| -> PyResult<()> {
                let this = args.get_item(0)?;
                let value = args.get_item(1)?;
                PyScenario::set_field(this.cast::<PyScenario>()?, field, &value)
            },
        )?;
        let doc = format!(
            "{} ({}; Rust `{}`)",
            field.describe(),
            field.kind.annotation(),
            field.path
        );
        let prop = property.call1((getter, setter, py.None(), doc))?;
        cls.setattr(field.name, prop)?;
    }
    Ok(())
}
