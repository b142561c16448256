//! `contact_rs.Scenario`: a plain, picklable, editable configuration with flat fields (see
//! [`crate::fields`]).

use crate::errors::{self, Exc};
use crate::fields::{self, Config, Field, Kind, SetError, Value, FIELDS};
use crate::{budget, filters};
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
    let r = errors::shown(obj);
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

/// Coefficients read from an iterable: at most [`MAX_COEFFICIENTS`] of them are drawn, so an
/// endless iterator is refused instead of filling memory.
fn coefficients(obj: &Bound<'_, PyAny>) -> Option<Vec<f64>> {
    if obj.is_instance_of::<PyString>() {
        return None;
    }
    let mut out = Vec::new();
    for item in obj.try_iter().ok()? {
        let item = item.ok()?;
        if out.len() == MAX_COEFFICIENTS || is_bool(&item) {
            return None;
        }
        out.push(number(&item)?);
    }
    Some(out)
}

/// More coefficients than any law can hold (order 8, the bound of `tustin`), so a longer
/// iterable is surely wrong.
const MAX_COEFFICIENTS: usize = 9;

/// `bool` or `numpy.bool_` (which is not a `bool` subclass).
fn is_bool(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyBool>()
        || obj
            .get_type()
            .name()
            .is_ok_and(|n| n.to_str().is_ok_and(|n| n == "bool_" || n == "bool"))
}

/// A real number (`float`, `int`, `numpy.float64`, anything with `__float__` or
/// `__index__`), refusing `bool` and `str`.
fn number(obj: &Bound<'_, PyAny>) -> Option<f64> {
    if is_bool(obj) || obj.is_instance_of::<PyString>() {
        None
    } else {
        obj.extract::<f64>().ok()
    }
}

/// An exception to show as "the value of `field` is of the wrong type", or `None` when the
/// conversion failed on something the caller must see as it is (Ctrl-C, `MemoryError`).
fn passes_through(py: Python<'_>, err: &PyErr) -> bool {
    !err.is_instance_of::<pyo3::exceptions::PyException>(py)
        || err.is_instance_of::<pyo3::exceptions::PyMemoryError>(py)
}

/// An integer field with `operator.index` semantics: `int` and its subclasses, or an object
/// whose `__index__` returns an `int` (numpy integers); `bool` is refused, as it is for floats.
fn integer(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let py = obj.py();
    if is_bool(obj) {
        return Err(type_error(py, field, obj));
    }
    // `operator.index` calls `__index__` once and insists on an `int` result, so an
    // `__index__` returning itself (or another non-int) is a TypeError, never a recursion.
    let index = if obj.is_instance_of::<PyInt>() {
        obj.clone()
    } else {
        py.import("operator")
            .and_then(|m| m.getattr("index"))
            .and_then(|index| index.call1((obj,)))
            .map_err(|e| {
                if passes_through(py, &e) {
                    e
                } else {
                    let err = type_error(py, field, obj);
                    err.set_cause(py, Some(e));
                    err
                }
            })?
    };
    index.extract::<u64>().map_err(|_| {
        let r = errors::shown(&index);
        errors::raise(
            py,
            Exc::OutOfRange,
            format!("{} = {r}: must be an integer in [0, 2**64)", field.name),
            Some(field.name),
            Some(index.clone().unbind()),
        )
    })
}

/// The field value of a Python object, checked against the field's kind. Only this runs
/// Python code (`__float__`, `__index__`, iterators), so callers convert before they borrow.
pub fn from_py(field: &Field, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    let py = obj.py();
    let bad = || type_error(py, field, obj);
    let float = |o: &Bound<'_, PyAny>| -> PyResult<f64> {
        number(o).ok_or_else(|| {
            if o.is_instance_of::<PyInt>() && !is_bool(o) {
                let r = errors::shown(o);
                errors::raise(
                    py,
                    Exc::OutOfRange,
                    format!("{} = {r}: too large for a float", field.name),
                    Some(field.name),
                    Some(o.clone().unbind()),
                )
            } else {
                bad()
            }
        })
    };
    Ok(match field.kind {
        Kind::Float => Value::F(float(obj)?),
        Kind::OptFloat if obj.is_none() => Value::None,
        Kind::OptFloat => Value::F(float(obj)?),
        Kind::Int => Value::U(integer(field, obj)?),
        Kind::Bool => {
            if is_bool(obj) {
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
            if obj.is_instance_of::<PyString>() {
                return Err(bad());
            }
            // (num, den): draw at most three items, so an endless iterator is refused.
            let mut parts: Vec<Bound<'_, PyAny>> = Vec::with_capacity(2);
            for item in obj.try_iter().map_err(|_| bad())? {
                parts.push(item.map_err(|_| bad())?);
                if parts.len() > 2 {
                    break;
                }
            }
            if parts.len() != 2 {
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
        SetError::AboveLimit { max } => {
            let r = errors::shown(shown.bind(py));
            errors::raise(
                py,
                Exc::OutOfRange,
                format!("{} = {r}: must be at most {max}", field.name),
                Some(field.name),
                Some(shown.clone_ref(py)),
            )
        }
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
    let r = errors::shown(value.bind(py));
    errors::raise(
        py,
        errors::class_of(e),
        format!("{} = {r}: {e}", field.name),
        Some(field.name),
        Some(value),
    )
}

/// The fields the user set that cause `e`, when contact-core names another one that still has
/// its preset value: e.g. a vanishing `inertia` makes the plant too stiff for RK4 and core
/// reports `substeps`, which the user never touched. The culprits are the changed fields whose
/// preset value alone makes this error go away, or else those that alone on the preset are
/// refused, in table order (empty when none is).
fn culprits(c: &Config, e: &Error, named: &Field) -> Vec<&'static Field> {
    let base = c.preset_base();
    if (named.get)(c) != (named.get)(&base) {
        return Vec::new();
    }
    // `environment` only echoes k_e / b_e, which are candidates themselves.
    let changed: Vec<&'static Field> = FIELDS
        .iter()
        .filter(|f| f.name != "environment" && (f.get)(c) != (f.get)(&base))
        .collect();
    let fixes: Vec<&'static Field> = changed
        .iter()
        .copied()
        .filter(|f| {
            let mut t = *c;
            (f.set)(&mut t, (f.get)(&base)).is_ok() && validate(&t).err().as_ref() != Some(e)
        })
        .collect();
    if !fixes.is_empty() {
        return fixes;
    }
    // Several changes cause it together: those that alone on the preset are refused.
    changed
        .into_iter()
        .filter(|f| {
            let mut t = base;
            (f.set)(&mut t, (f.get)(c)).is_ok() && validate(&t).is_err()
        })
        .collect()
}

/// A contact-core error raised while building `c`, naming the flat field and its value.
pub fn config_error(py: Python<'_>, c: &Config, e: &Error) -> PyErr {
    match fields::field_of_error(c, e) {
        Some(named) => match culprits(c, e, named).as_slice() {
            [field, others @ ..] => {
                let value = to_py(py, &(field.get)(c)).unwrap_or_else(|_| py.None());
                let also = others.iter().map(|f| f.name).collect::<Vec<_>>();
                let also = if also.is_empty() {
                    String::new()
                } else {
                    format!("; so would {}'s", also.join(" or "))
                };
                errors::raise(
                    py,
                    errors::class_of(e),
                    format!(
                        "{} = {}: {e} with this value (the preset value works{also})",
                        field.name,
                        errors::shown(value.bind(py))
                    ),
                    Some(field.name),
                    Some(value),
                )
            }
            [] => {
                let value = to_py(py, &(named.get)(c)).unwrap_or_else(|_| py.None());
                field_error(py, named, value, e)
            }
        },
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
            let prewarp = sim.controller.prewarp_hz;
            Iir::tustin(law, sim.dt, prewarp).map_err(|e| {
                // Coefficients too large for their discrete form: an overflow, named by law.
                if let Error::NonFinite { param: "dt" } | Error::Singular { .. } = e {
                    match filters::overflowing(&law.num, &law.den, sim.dt, prewarp) {
                        Some(0) => return Error::NonFinite { param: num },
                        Some(_) => return Error::NonFinite { param: den },
                        None => {}
                    }
                }
                match e {
                    Error::Singular { .. } => Error::Singular { param: den },
                    Error::Improper { param: "num" } => Error::Improper { param: num },
                    Error::Improper { .. } => Error::Improper { param: den },
                    Error::NonFinite { param: "num" } => Error::NonFinite { param: num },
                    Error::NonFinite { param: "den" } => Error::NonFinite { param: den },
                    Error::OrderTooHigh { param: "num" } => Error::OrderTooHigh { param: num },
                    Error::OrderTooHigh { param: "den" } => Error::OrderTooHigh { param: den },
                    e => e,
                }
            })?;
        }
    }
    Simulation::new(&sim)?;
    Ok(sim)
}

/// [`validate`], then what `simulate` needs beyond a valid loop: a trace that fits
/// [`budget::MAX_TRACE_BYTES`] and, when `recording`, a period the recorder can represent.
/// Errors are Python `ConfigError`s naming the field.
pub fn validate_run(py: Python<'_>, c: &Config, recording: bool) -> PyResult<SimConfig<f64>> {
    let sim = validate(c).map_err(|e| config_error(py, c, &e))?;
    budget::check_traces(py, c, budget::trace_bytes(&sim), 1)?;
    if recording {
        budget::check_recording(py, c)?;
    }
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
            field.doc,
            field.kind.annotation(),
            field.rust
        );
        let prop = property.call1((getter, setter, py.None(), doc))?;
        cls.setattr(field.name, prop)?;
    }
    Ok(())
}
