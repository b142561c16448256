//! A sweep grid: the base scenario and the swept axes read from Python, any row built from
//! its index without the GIL, and the rows a call runs (`rows=`).

use super::MAX_RUNS;
use crate::bounded;
use crate::errors::{self, Exc};
use crate::fields::{Config, Field, Kind, Value, FIELDS};
use crate::scenario::{config_error, field_named, from_py, set_value, to_py, validate};
use contact_core::sim::SimConfig;
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyRange, PyString};
use std::ops::Range;

/// One swept field and its values.
pub(super) struct Axis {
    pub(super) field: &'static Field,
    pub(super) values: Values,
}

/// The values of an axis: converted from Python (integers and floats as plain vectors, 8
/// bytes a value), or an integer range kept as its bounds (so `range(10**7)` of seeds takes no
/// memory).
#[derive(PartialEq)]
pub(super) enum Values {
    List(Vec<Value>),
    Ints(Vec<u64>),
    Floats(Vec<f64>),
    Range { start: u64, step: i64, len: usize },
}

impl Values {
    pub(super) fn len(&self) -> usize {
        match self {
            Values::List(v) => v.len(),
            Values::Ints(v) => v.len(),
            Values::Floats(v) => v.len(),
            Values::Range { len, .. } => *len,
        }
    }

    pub(super) fn get(&self, j: usize) -> Value {
        match self {
            Values::List(v) => v[j].clone(),
            Values::Ints(v) => Value::U(v[j]),
            Values::Floats(v) => Value::F(v[j]),
            Values::Range { start, step, .. } => {
                Value::U((i128::from(*start) + i128::from(*step) * j as i128) as u64)
            }
        }
    }

    pub(super) fn same(&self, other: &Self) -> bool {
        self == other
            || (self.len() == other.len() && (0..self.len()).all(|j| self.get(j) == other.get(j)))
    }
}

/// A sweep grid: the base configuration and the swept axes; any row is built from its index.
pub struct Grid {
    pub(super) base: Config,
    pub(super) axes: Vec<Axis>,
    /// Axis indices in field-table order (`environment` before `k_e`, whatever the grid's order).
    pub(super) order: Vec<usize>,
    pub(super) runs: usize,
}

impl Grid {
    /// Reads the axes of `grid` (field name -> sized sequence of values). The run count is
    /// checked against [`MAX_RUNS`] from the axes' lengths before any value is converted.
    pub(super) fn parse(py: Python<'_>, base: &Config, grid: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut sized = Vec::with_capacity(grid.len());
        for (k, vs) in grid.iter() {
            let name: String = k.extract().map_err(|_| {
                errors::raise(
                    py,
                    Exc::FieldType,
                    format!("grid keys must be field names (str), got {}", type_name(&k)),
                    None,
                    Some(k.clone().unbind()),
                )
            })?;
            let field = field_named(py, &name)?;
            let len = axis_len(py, field, &vs)?;
            sized.push((field, vs, len));
        }
        let runs = sized.iter().try_fold(1usize, |n, (_, _, len)| {
            n.checked_mul(*len).filter(|&n| n <= MAX_RUNS)
        });
        let Some(runs) = runs else {
            let shape: Vec<String> = sized
                .iter()
                .map(|(f, _, len)| format!("{}: {len}", f.name))
                .collect();
            return Err(errors::raise(
                py,
                Exc::OutOfRange,
                format!(
                    "grid = {{{}}}: more than {MAX_RUNS} runs in one sweep; split the grid into \
                     several sweeps",
                    shape.join(", ")
                ),
                Some("grid"),
                None,
            ));
        };
        let mut axes = Vec::with_capacity(sized.len());
        for (field, vs, len) in sized {
            axes.push(Axis {
                field,
                values: axis_values(py, field, &vs, len)?,
            });
        }
        let mut order: Vec<usize> = (0..axes.len()).collect();
        order.sort_by_key(|&k| FIELDS.iter().position(|f| f.name == axes[k].field.name));
        Ok(Self {
            base: *base,
            axes,
            order,
            runs,
        })
    }

    /// The value index of axis `k` for row `i` (the last axis varies fastest, as in
    /// `itertools.product`).
    pub(super) fn index(&self, i: usize, k: usize) -> usize {
        let stride: usize = self.axes[k + 1..].iter().map(|a| a.values.len()).product();
        (i / stride) % self.axes[k].values.len()
    }

    /// The value index of every axis for row `i`.
    pub(super) fn indices(&self, i: usize) -> Vec<usize> {
        (0..self.axes.len()).map(|k| self.index(i, k)).collect()
    }

    /// The configuration of row `i`, or `None` if a value is refused (see [`Grid::row_py`]
    /// for the error). Needs no Python.
    pub(super) fn row(&self, i: usize) -> Option<Config> {
        let idx = self.indices(i);
        let mut c = self.base;
        for &k in &self.order {
            let a = &self.axes[k];
            (a.field.set)(&mut c, a.values.get(idx[k])).ok()?;
        }
        Some(c)
    }

    /// Row `i` validated, ready to run, or `None` if it is not valid.
    pub(super) fn sim(&self, i: usize) -> Option<SimConfig<f64>> {
        self.row(i).and_then(|c| validate(&c).ok())
    }

    /// The error of an invalid row `i`, as `Scenario` would raise it, with the row's values.
    pub(super) fn row_error(&self, py: Python<'_>, i: usize) -> PyErr {
        let idx = self.indices(i);
        let mut c = self.base;
        for &k in &self.order {
            let a = &self.axes[k];
            if let Err(e) = set_value(py, &mut c, a.field, a.values.get(idx[k])) {
                return self.with_row(py, e, i);
            }
        }
        match validate(&c) {
            Err(e) => self.with_row(py, config_error(py, &c, &e), i),
            Ok(_) => pyo3::exceptions::PyRuntimeError::new_err(format!(
                "sweep row {i} was refused once and accepted on a second look"
            )),
        }
    }

    /// Adds the row and its grid values to an error's message.
    pub(super) fn with_row(&self, py: Python<'_>, err: PyErr, i: usize) -> PyErr {
        let values: Vec<String> = self
            .axes
            .iter()
            .zip(self.indices(i))
            .map(|(a, j)| {
                let r = to_py(py, &a.values.get(j))
                    .ok()
                    .and_then(|o| o.bind(py).repr().ok().map(|r| r.to_string()))
                    .unwrap_or_default();
                format!("{}={r}", a.field.name)
            })
            .collect();
        let value = err.value(py);
        if let Ok(msg) = value.str() {
            let new = format!("{msg} (sweep row {i}: {})", values.join(", "));
            let _ = value.setattr("args", (new,));
        }
        err
    }

    /// The grid as a dict of lists and ranges (what `pickle` sends).
    pub(super) fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for a in &self.axes {
            match &a.values {
                Values::Range { start, step, len } => {
                    let stop = i128::from(*start) + i128::from(*step) * *len as i128;
                    let range = py
                        .import("builtins")?
                        .getattr("range")?
                        .call1((*start, stop, *step))?;
                    d.set_item(a.field.name, range)?;
                }
                Values::List(_) | Values::Ints(_) | Values::Floats(_) => {
                    let vs: Vec<Value> = (0..a.values.len()).map(|j| a.values.get(j)).collect();
                    let vs = vs
                        .iter()
                        .map(|v| to_py(py, v))
                        .collect::<PyResult<Vec<_>>>()?;
                    d.set_item(a.field.name, PyList::new(py, vs)?)?;
                }
            }
        }
        Ok(d)
    }

    /// A digest of the base configuration and the axes (names and values, bit for bit), the
    /// same in every process that parses the same grid: a chunk's result carries the digest
    /// of what its worker ran.
    pub(super) fn digest(&self) -> String {
        let mut d = Digest::new();
        for f in FIELDS {
            d.value(&(f.get)(&self.base));
        }
        for a in &self.axes {
            d.bytes(a.field.name.as_bytes());
            d.u64(a.values.len() as u64);
            for j in 0..a.values.len() {
                d.value(&a.values.get(j));
            }
        }
        d.hex()
    }

    pub(super) fn same(&self, other: &Self) -> bool {
        self.base == other.base
            && self.axes.len() == other.axes.len()
            && self
                .axes
                .iter()
                .zip(&other.axes)
                .all(|(a, b)| a.field.name == b.field.name && a.values.same(&b.values))
    }
}

/// Two FNV-1a hashes (of different offsets) over a canonical encoding of values: stable across
/// processes, builds and machines (unlike `std`'s hasher), 128 bits against accidents.
struct Digest([u64; 2]);

impl Digest {
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    fn new() -> Self {
        Self([0xcbf2_9ce4_8422_2325, 0x6c62_272e_07bb_0142])
    }

    fn bytes(&mut self, b: &[u8]) {
        for h in &mut self.0 {
            for &x in b {
                *h = (*h ^ u64::from(x)).wrapping_mul(Self::PRIME);
            }
            // The length ends the field, so ("ab", "c") and ("a", "bc") differ.
            *h = (*h ^ b.len() as u64).wrapping_mul(Self::PRIME);
        }
    }

    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }

    fn value(&mut self, v: &Value) {
        match v {
            Value::F(x) => {
                self.bytes(b"f");
                self.u64(x.to_bits());
            }
            Value::None => self.bytes(b"n"),
            Value::U(x) => {
                self.bytes(b"u");
                self.u64(*x);
            }
            Value::B(x) => self.bytes(if *x { b"t" } else { b"b" }),
            Value::S(x) => {
                self.bytes(b"s");
                self.bytes(x.as_bytes());
            }
            Value::Tf(n, den) => {
                self.bytes(b"tf");
                for c in [n, den] {
                    self.u64(c.len() as u64);
                    for x in c {
                        self.u64(x.to_bits());
                    }
                }
            }
        }
    }

    fn hex(&self) -> String {
        format!("{:016x}{:016x}", self.0[0], self.0[1])
    }
}

pub(super) fn type_name(o: &Bound<'_, PyAny>) -> String {
    o.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default()
}

/// The length of an axis: a sized sequence (list, tuple, range, numpy array); strings, sets,
/// mappings and iterators without a length (generators, `itertools.count()`) are refused, and
/// so is a length above [`MAX_RUNS`] (whatever the other axes: one may be empty).
fn axis_len(py: Python<'_>, field: &'static Field, vs: &Bound<'_, PyAny>) -> PyResult<usize> {
    let refuse = |why: String| {
        errors::raise(
            py,
            Exc::FieldType,
            format!(
                "grid[{:?}] must be a sized sequence of values {why}",
                field.name
            ),
            Some(field.name),
            Some(vs.clone().unbind()),
        )
    };
    if vs.is_instance_of::<PyString>() {
        return Err(refuse(
            "(a list, tuple, range or numpy array), got a string".into(),
        ));
    }
    if bounded::is_unordered(vs)? {
        return Err(refuse(format!(
            "in row order, got a {}, whose order is not an order of rows",
            type_name(vs)
        )));
    }
    let what = format!("grid[{:?}]", field.name);
    let Some(len) = bounded::stated_len(vs, &what, field.name)? else {
        return Err(refuse(format!(
            "(a list, tuple, range or numpy array), got a {} object, which has no length; pass \
             list(...) of a finite iterator",
            type_name(vs)
        )));
    };
    if len > MAX_RUNS {
        return Err(errors::raise(
            py,
            Exc::OutOfRange,
            format!("{what} has {len} values: more than the {MAX_RUNS} runs of one sweep"),
            Some(field.name),
            None,
        ));
    }
    Ok(len)
}

/// Converts an axis' values; a `range` of integers is kept as its bounds (its end values are
/// converted, so their errors are those of any other value).
fn axis_values(
    py: Python<'_>,
    field: &'static Field,
    vs: &Bound<'_, PyAny>,
    len: usize,
) -> PyResult<Values> {
    if let (Kind::Int { .. } | Kind::Wide, Ok(r)) = (&field.kind, vs.cast::<PyRange>()) {
        if len > 0 {
            let first = from_py(field, &r.get_item(0)?)?;
            let last = from_py(field, &r.get_item(len - 1)?)?;
            if let (Ok(step), Value::U(start), Value::U(_)) =
                (r.getattr("step")?.extract::<i64>(), first, last)
            {
                return Ok(Values::Range { start, step, len });
            }
        }
    }
    if let Some(values) = numeric_array(py, field, vs)? {
        return Ok(values);
    }
    // At most `len + 1` items are drawn: a `__len__` that lies is refused, not followed.
    let what = format!("grid[{:?}]", field.name);
    let items = bounded::items(vs, len, &what, field.name)?;
    let int = matches!(field.kind, Kind::Int { .. } | Kind::Wide);
    let float = field.kind == Kind::Float;
    let (mut ints, mut floats) = (
        Vec::with_capacity(if int { len } else { 0 }),
        Vec::with_capacity(if float { len } else { 0 }),
    );
    let numeric = int || float;
    let mut values = Vec::with_capacity(if numeric { 0 } else { len });
    for (j, v) in items.iter().enumerate() {
        if j % 65_536 == 65_535 {
            py.check_signals()?;
        }
        // Integers and floats straight into plain vectors (8 bytes a value, not 56).
        match (field.kind, from_py(field, v)?) {
            (Kind::Int { .. } | Kind::Wide, Value::U(x)) => ints.push(x),
            (Kind::Float, Value::F(x)) => floats.push(x),
            (_, v) => values.push(v),
        }
    }
    Ok(match field.kind {
        Kind::Int { .. } | Kind::Wide => Values::Ints(ints),
        Kind::Float => Values::Floats(floats),
        _ => Values::List(values),
    })
}

/// The values of a one-dimensional numpy array of real numbers for an integer or float field,
/// converted in bulk (ten million seeds in a fraction of a second, not one Python object
/// each); `None` for anything else, or an array holding a value a field refuses (negative
/// integers, for one), which the item by item conversion then reports as for any sequence.
fn numeric_array(
    py: Python<'_>,
    field: &'static Field,
    vs: &Bound<'_, PyAny>,
) -> PyResult<Option<Values>> {
    let np = py.import("numpy")?;
    if !vs.get_type().is(&np.getattr("ndarray")?) || vs.getattr("ndim")?.extract::<usize>()? != 1 {
        return Ok(None);
    }
    let kind: String = vs.getattr("dtype")?.getattr("kind")?.extract()?;
    let converted = match (field.kind, kind.as_str()) {
        (Kind::Int { .. } | Kind::Wide, "u" | "i") => {
            if kind == "i" && vs.call_method0("min").and_then(|m| m.lt(0)).unwrap_or(true) {
                return Ok(None);
            }
            let a = vs.call_method1("astype", ("uint64",))?;
            let a = a.cast::<numpy::PyArray1<u64>>()?.readonly();
            Values::Ints(a.as_slice()?.to_vec())
        }
        (Kind::Float | Kind::OptFloat, "f" | "u" | "i") => {
            let a = vs.call_method1("astype", ("float64",))?;
            let a = a.cast::<numpy::PyArray1<f64>>()?.readonly();
            Values::Floats(a.as_slice()?.to_vec())
        }
        _ => return Ok(None),
    };
    Ok(Some(converted))
}

/// The rows a call runs: all of them, or `rows` (a `range` with step 1, or a `(start, stop)`
/// pair) within the grid.
pub(super) fn row_range(
    py: Python<'_>,
    rows: Option<&Bound<'_, PyAny>>,
    runs: usize,
) -> PyResult<Range<usize>> {
    let Some(r) = rows.filter(|r| !r.is_none()) else {
        return Ok(0..runs);
    };
    let bad = |msg: String| {
        errors::raise(
            py,
            Exc::OutOfRange,
            msg,
            Some("rows"),
            Some(r.clone().unbind()),
        )
    };
    let (start, stop): (i128, i128) = if let Ok(range) = r.cast::<PyRange>() {
        let step: i128 = range.getattr("step")?.extract()?;
        if step != 1 {
            return Err(bad(format!("rows = {r}: the step must be 1")));
        }
        (
            range.getattr("start")?.extract()?,
            range.getattr("stop")?.extract()?,
        )
    } else {
        r.extract().map_err(|_| {
            errors::raise(
                py,
                Exc::FieldType,
                format!(
                    "rows must be a range or a (start, stop) pair, got {}",
                    type_name(r)
                ),
                Some("rows"),
                Some(r.clone().unbind()),
            )
        })?
    };
    if start < 0 || stop < start || stop > runs as i128 {
        return Err(bad(format!(
            "rows = {}..{}: must lie within the grid's {runs} runs, start <= stop",
            start, stop
        )));
    }
    Ok(start as usize..stop as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fields::{field, preset};
    use contact_core::controller::Feedback;
    use contact_core::scenario::Surface;

    fn grid(axes: Vec<(&str, Values)>) -> Grid {
        let axes: Vec<Axis> = axes
            .into_iter()
            .map(|(name, values)| Axis {
                field: field(name).expect("a field"),
                values,
            })
            .collect();
        let mut order: Vec<usize> = (0..axes.len()).collect();
        order.sort_by_key(|&k| FIELDS.iter().position(|f| f.name == axes[k].field.name));
        let runs = axes.iter().map(|a| a.values.len()).product();
        Grid {
            base: preset(Surface::Steel, Feedback::AccelVelocity, false),
            axes,
            order,
            runs,
        }
    }

    #[test]
    fn rows_follow_itertools_product_order() {
        let g = grid(vec![
            ("k_e", Values::List(vec![Value::F(1e5), Value::F(2e5)])),
            (
                "seed",
                Values::Range {
                    start: 10,
                    step: 5,
                    len: 3,
                },
            ),
        ]);
        assert_eq!(g.runs, 6);
        let rows: Vec<Vec<usize>> = (0..6).map(|i| g.indices(i)).collect();
        assert_eq!(
            rows,
            [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]].map(|r| r.to_vec())
        );
        let c = g.row(5).expect("a valid row");
        assert_eq!(c.kv.0, 2e5);
        assert_eq!(c.sim.plant.seed, 20);
    }

    #[test]
    fn an_explicit_field_is_applied_after_the_environment_whatever_the_axis_order() {
        let g = grid(vec![
            ("k_e", Values::List(vec![Value::F(3e5)])),
            ("environment", Values::List(vec![Value::S("sponge".into())])),
        ]);
        assert_eq!(g.row(0).expect("a valid row").kv.0, 3e5);
    }

    #[test]
    fn a_range_equals_its_list() {
        let range = Values::Range {
            start: 7,
            step: -2,
            len: 4,
        };
        let list = Values::List([7, 5, 3, 1].map(Value::U).to_vec());
        assert!(range.same(&list) && list.same(&range));
        assert!(!range.same(&Values::List([7, 5, 3].map(Value::U).to_vec())));
    }

    #[test]
    fn a_refused_value_makes_the_row_invalid_without_python() {
        let g = grid(vec![(
            "k_e",
            Values::List(vec![Value::F(1e5), Value::F(-1.0)]),
        )]);
        assert!(g.sim(0).is_some());
        assert!(g.sim(1).is_none());
    }
}
