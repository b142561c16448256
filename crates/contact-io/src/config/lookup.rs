//! Fields found by flat name and by the parameter a contact-core error names. contact-core
//! names a parameter by the end of its path (`"link.inertia"`, `"substeps"`,
//! `"environment.k_e"`, `"g_a.den"`), so one rule maps every error to its field and a new field
//! needs no alias.

use super::field::Field;
use super::flat::Config;
use super::table::FIELDS;
use contact_core::Error;

/// The field of a flat name.
pub fn field(name: &str) -> Option<&'static Field> {
    FIELDS.iter().find(|f| f.name == name)
}

/// Whether `path` ends with the dot-separated `param` (with or without the `model` segment
/// that contact-core leaves out of a contact model's parameters).
fn ends_with(path: &str, param: &str) -> bool {
    let tail = |p: &str| p == param || p.ends_with(&format!(".{param}"));
    tail(path) || tail(&path.replace(".model.", "."))
}

/// The field a contact-core error parameter refers to, if any: the field at that path or of
/// that flat name, else the first whose path ends with it (`"environment.k_e"` -> `k_e`,
/// `"pulse.start"` -> `pulse_start`), else the field its first segment names (`"g_f.den"` ->
/// `g_f`). `"command_limits"`, the pair, names `command_min`.
pub fn field_of_param(param: &str) -> Option<&'static Field> {
    let param = if param == "command_limits" {
        "command_min"
    } else {
        param
    };
    FIELDS
        .iter()
        .find(|f| f.path == param || f.name == param)
        .or_else(|| FIELDS.iter().find(|f| ends_with(f.path, param)))
        .or_else(|| param.split('.').next().and_then(field))
}

/// The field a contact-core error about `c` names: as [`field_of_param`], except that an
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
