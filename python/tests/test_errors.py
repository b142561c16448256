"""The ContactError hierarchy, one class per Rust error variant, messages naming the
field and the bad value."""

from __future__ import annotations

import math
import pathlib
from typing import Any

import contact_rs as cr
import numpy as np
import pytest


def test_hierarchy() -> None:
    assert issubclass(cr.ContactError, Exception)
    assert issubclass(cr.ConfigError, cr.ContactError) and issubclass(cr.ConfigError, ValueError)
    for cls in [
        cr.NonFiniteError,
        cr.NegativeError,
        cr.NotPositiveError,
        cr.ImproperError,
        cr.OrderTooHighError,
        cr.AboveNyquistError,
        cr.UnorderedError,
        cr.OutOfRangeError,
        cr.SingularError,
        cr.UnknownNameError,
        cr.FieldTypeError,
        cr.ArrayError,
        cr.DtypeError,
        cr.ShapeError,
    ]:
        assert issubclass(cls, cr.ConfigError) and issubclass(cls, ValueError), cls
    assert issubclass(cr.UnknownFieldError, cr.UnknownNameError) and issubclass(
        cr.UnknownFieldError, AttributeError
    )
    assert issubclass(cr.FieldTypeError, TypeError)
    assert issubclass(cr.DtypeError, cr.ArrayError) and issubclass(cr.ShapeError, cr.ArrayError)
    assert issubclass(cr.RecordingError, cr.ContactError) and issubclass(cr.RecordingError, OSError)
    assert not issubclass(cr.RecordingError, ValueError)
    assert cr.ConfigError.__module__ == "contact_rs._contact_rs"


CASES: list[tuple[dict[str, Any], type[cr.ConfigError], str, str]] = [
    ({"k_e": math.nan}, cr.NonFiniteError, "k_e", "nan"),
    ({"k_e": -1.0}, cr.NegativeError, "k_e", "-1.0"),
    ({"dt": 0.0}, cr.NotPositiveError, "dt", "0.0"),
    ({"inertia": -0.1}, cr.NotPositiveError, "inertia", "-0.1"),
    ({"force_noise": -1.0}, cr.NegativeError, "force_noise", "-1.0"),
    ({"accelerometer_bandwidth_hz": 0.0}, cr.NotPositiveError, "accelerometer_bandwidth_hz", "0.0"),
    ({"prewarp_hz": 600.0}, cr.AboveNyquistError, "prewarp_hz", "600.0"),
    ({"prewarp_hz": -5.0}, cr.NotPositiveError, "prewarp_hz", "-5.0"),
    ({"command_min": 1.0, "command_max": 0.0}, cr.UnorderedError, "command_min", "1.0"),
    ({"settle_band": 1.5}, cr.OutOfRangeError, "settle_band", "1.5"),
    ({"loss_threshold": 1.0}, cr.UnorderedError, "loss_threshold", "1.0"),
    ({"substeps": 0}, cr.NotPositiveError, "substeps", "0"),
    ({"torque_limit": 0.0}, cr.NotPositiveError, "torque_limit", "0.0"),
    ({"initial_speed": math.inf}, cr.NonFiniteError, "initial_speed", "inf"),
    ({"g_v": ([1.0], [1.0, -2000.0])}, cr.SingularError, "g_v", "-2000.0"),
]


@pytest.mark.parametrize("fields,cls,field,shown", CASES)
def test_invalid_configuration_names_field_and_value(
    fields: dict[str, Any], cls: type[cr.ConfigError], field: str, shown: str
) -> None:
    s = cr.Scenario.paper("steel", "accel_velocity").replace(**fields)
    for call in (s.validate, lambda: cr.simulate(s)):
        with pytest.raises(cls) as e:
            call()
        assert type(e.value) is cls
        assert e.value.field == field
        assert str(e.value).startswith(f"{field} = ") and shown in str(e.value), str(e.value)
        assert isinstance(e.value, ValueError)


def test_transfer_functions_are_checked_when_set() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    with pytest.raises(
        cr.ImproperError, match=r"g_f = \(\(1\.0, 0\.0, 0\.0\), \(1\.0, 0\.0\)\)"
    ) as e:
        s.g_f = ([1.0, 0.0, 0.0], [1.0, 0.0])
    assert e.value.field == "g_f"
    with pytest.raises(cr.NonFiniteError, match="g_v"):
        s.g_v = ([math.nan], [1.0, 75.0])
    with pytest.raises(cr.OrderTooHighError, match="g_a") as e:
        s.g_a = ([1.0], [1.0, 2.0, 3.0, 4.0])
    assert e.value.field == "g_a"
    assert s.g_a == ((3.96e6,), (1.0, 249.0, 6570.0))  # unchanged


@pytest.mark.parametrize("kind,name", [("environment", "glass"), ("feedback", "pid")])
def test_unknown_names(kind: str, name: str) -> None:
    args = {"environment": "steel", "feedback": "velocity", kind: name}
    with pytest.raises(cr.UnknownNameError, match=f'unknown {kind} "{name}"') as e:
        cr.Scenario.paper(args["environment"], args["feedback"])
    assert e.value.value == name and isinstance(e.value, ValueError)
    s = cr.Scenario.paper("steel", "velocity")
    with pytest.raises(cr.UnknownNameError):
        setattr(s, kind, name)
    with pytest.raises(cr.UnknownNameError):
        s.topology = "serial"


def test_unknown_field() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    with pytest.raises(cr.UnknownFieldError, match="did you mean k_e"):
        s.k_ee = 1.0
    with pytest.raises(AttributeError):
        _ = s.stiffness
    assert getattr(s, "stiffness", None) is None
    with pytest.raises(cr.UnknownFieldError):
        cr.Scenario.paper("steel", "velocity", stiffness=1.0)
    with pytest.raises(cr.UnknownFieldError):
        cr.Scenario.from_dict({"nope": 1})


@pytest.mark.parametrize(
    "field,value",
    [
        ("dt", "fast"),
        ("seed", 1.5),
        ("seed", -1),
        ("unilateral", 1),
        ("feedback", 3),
        ("g_f", 48.0),
        ("g_f", ([48.0],)),
        ("prewarp_hz", "x"),
    ],
)
def test_wrong_python_types(field: str, value: Any) -> None:
    s = cr.Scenario.paper("steel", "velocity")
    with pytest.raises((cr.FieldTypeError, cr.OutOfRangeError)) as e:
        setattr(s, field, value)
    assert e.value.field == field and isinstance(e.value, cr.ConfigError)


def test_numpy_scalars_are_accepted() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    s.k_e, s.seed, s.unilateral = np.float64(2e5), np.int64(3), np.bool_(False)
    assert (s.k_e, s.seed, s.unilateral) == (2e5, 3, False)


def test_tustin_errors() -> None:
    with pytest.raises(cr.DtypeError, match="num"):
        cr.tustin(["a"], [1.0, 0.0], 1e-3)
    with pytest.raises(cr.DtypeError, match="complex"):
        cr.tustin([1.0], np.array([1.0, 2j]), 1e-3)
    with pytest.raises(cr.ShapeError, match=r"den must be one-dimensional, got shape \(2, 2\)"):
        cr.tustin([1.0], [[1.0, 0.0], [1.0, 0.0]], 1e-3)
    with pytest.raises(cr.NotPositiveError, match="dt") as e:
        cr.tustin([1.0], [1.0, 1.0], 0.0)
    assert e.value.field == "dt" and e.value.value == 0.0
    with pytest.raises(cr.NonFiniteError, match="dt"):
        cr.tustin([1.0], [1.0, 1.0], math.nan)
    with pytest.raises(cr.NonFiniteError, match="num"):
        cr.tustin([math.nan], [1.0, 1.0], 1e-3)
    with pytest.raises(cr.ImproperError, match="num"):
        cr.tustin([1.0, 0.0, 0.0], [1.0, 1.0], 1e-3)
    with pytest.raises(cr.ImproperError, match="den"):
        cr.tustin([1.0], [0.0], 1e-3)
    with pytest.raises(cr.AboveNyquistError, match="prewarp_hz"):
        cr.tustin([1.0], [1.0, 1.0], 1e-3, prewarp_hz=500.0)
    with pytest.raises(cr.OrderTooHighError, match="den"):
        cr.tustin([1.0], [1.0] * 10, 1e-3)
    with pytest.raises(cr.SingularError):
        cr.tustin([1.0], [1.0, -2000.0], 1e-3)


def test_frequency_grid_errors() -> None:
    s = cr.Scenario.paper("steel", "velocity")
    with pytest.raises(cr.ShapeError):
        cr.frequency_response(s, "velocity", np.ones((2, 2)))
    with pytest.raises(cr.NegativeError):
        cr.frequency_response(s, "velocity", [-1.0])
    with pytest.raises(cr.NonFiniteError):
        cr.frequency_response(s, "velocity", [math.nan])
    with pytest.raises(cr.NegativeError, match="k_e"):
        cr.loop_bandwidth_hz(s.replace(k_e=-1.0), "force")


def test_recording_errors(tmp_path: pathlib.Path) -> None:
    s = cr.Scenario.paper("steel", "velocity", duration=0.05)
    with pytest.raises(cr.RecordingError) as e:
        cr.simulate(s, record=tmp_path / "missing-dir" / "x.mcap")
    assert isinstance(e.value, OSError) and "missing-dir" in str(e.value)
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"not an mcap file at all")
    with pytest.raises(cr.RecordingError, match="junk.mcap"):
        cr.read_run(junk)
    with pytest.raises(cr.RecordingError):
        cr.read_run(tmp_path / "absent.mcap")
