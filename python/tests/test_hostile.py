"""Hostile values for Scenario fields and the analysis functions: each is refused with a
ConfigError that names the field, never a crash, a hang or a PanicException."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from typing import Any

import contact_rs as cr
import numpy as np
import pytest


def S(**kw: Any) -> cr.Scenario:
    return cr.Scenario.paper("steel", "accel_velocity", **kw)


class IndexSelf:
    """`__index__` returns itself: the integer conversion must not recurse on it."""

    def __index__(self) -> Any:
        return self


class IndexRaises:
    def __index__(self) -> int:
        raise RuntimeError("no index here")


class IndexSeven:
    def __index__(self) -> int:
        return 7


class FloatSelf:
    def __float__(self) -> Any:
        return self


@pytest.mark.parametrize(
    "bad",
    [IndexSelf(), IndexRaises(), FloatSelf(), 2.0, "3", None, [1], True, False, np.bool_(True)],
)
@pytest.mark.parametrize("field", ["substeps", "seed"])
def test_integer_fields_take_operator_index_semantics(field: str, bad: Any) -> None:
    s = S()
    before = getattr(s, field)
    with pytest.raises(cr.FieldTypeError) as e:
        setattr(s, field, bad)
    assert (
        e.value.field == field
        and isinstance(e.value, TypeError)
        and isinstance(e.value, ValueError)
    )
    with pytest.raises(cr.FieldTypeError):
        S(**{field: bad})
    assert getattr(s, field) == before


def test_integer_fields_accept_index_objects() -> None:
    s = S(substeps=IndexSeven(), seed=np.uint64(2**64 - 1))
    assert s.substeps == 7 and s.seed == 2**64 - 1
    s.substeps = np.int32(12)
    assert s.substeps == 12 and type(s.substeps) is int


@pytest.mark.parametrize("n", [10_001, 2**31, 2**32 - 1, 2**32, 2**64 - 1])
def test_substeps_are_bounded(n: int) -> None:
    with pytest.raises(cr.OutOfRangeError, match=r"substeps = \d+: must be at most 10000") as e:
        S(substeps=n)
    assert e.value.field == "substeps" and e.value.value == n
    S(substeps=10_000).validate()


@pytest.mark.parametrize("n", [-1, -(2**70), 2**64, 10**400])
def test_integers_outside_u64_are_out_of_range(n: int) -> None:
    with pytest.raises(cr.OutOfRangeError) as e:
        S(seed=n)
    assert e.value.field == "seed"
    assert len(str(e.value)) < 200, "a huge value is cut short in the message"


@pytest.mark.parametrize("bad", [True, np.bool_(False), "1.0", FloatSelf(), 1j, None])
def test_float_fields_refuse_bools_strings_and_odd_floats(bad: Any) -> None:
    with pytest.raises(cr.FieldTypeError) as e:
        S(k_e=bad)
    assert e.value.field == "k_e"


def test_huge_integer_for_a_float_field_is_out_of_range() -> None:
    with pytest.raises(cr.OutOfRangeError) as e:
        S(k_e=10**400)
    assert e.value.field == "k_e"


def test_setter_running_python_that_reads_the_scenario() -> None:
    s = S()
    s.g_f = ((x for x in [48.0 * s.dt / s.dt]), [1.0, 0.0])
    assert s.g_f == ((48.0,), (1.0, 0.0))

    def writes_back() -> Iterator[float]:
        s.dt = 2e-3  # runs while `s.g_f = ...` converts its value
        yield 24.0

    s.g_f = (writes_back(), [1.0, 0.0])
    assert s.dt == 2e-3 and s.g_f == ((24.0,), (1.0, 0.0))
    # The same through the property object and through replace().
    type(s).g_v.__set__(s, ([x for x in [4100.0 + s.dt * 0]], [1.0, 75.0]))
    assert s.g_v == ((4100.0,), (1.0, 75.0))
    t = s.replace(g_f=(writes_back(), [1.0, 0.0]))
    assert t.g_f == ((24.0,), (1.0, 0.0))


class Sneaky(float):
    """A float whose conversion edits the scenario it is being assigned to."""

    target: cr.Scenario | None = None

    def __float__(self) -> float:
        if Sneaky.target is not None:
            Sneaky.target.f_d = 1.0
        return 3.0


def test_float_conversion_may_edit_the_scenario() -> None:
    s = S()
    Sneaky.target = s
    try:
        s.k_e = Sneaky(3.0)
        s.validate()
    finally:
        Sneaky.target = None


@pytest.mark.parametrize(
    "bad",
    [
        (itertools.count(), [1.0, 0.0]),
        itertools.repeat([1.0]),
        ([1.0] * 10, [1.0] * 10),
        "ab",
        ([1.0], [True, 0.0]),
        ([1.0], "10"),
    ],
)
def test_endless_or_odd_transfer_functions_are_refused(bad: Any) -> None:
    with pytest.raises(cr.FieldTypeError) as e:
        S(g_f=bad)
    assert e.value.field == "g_f"


def test_repr_evaluates_back_with_nan_and_inf() -> None:
    s = S(
        k_e=math.nan,
        command_min=-math.inf,
        command_max=math.inf,
        disturbance_amplitude=math.inf,
        f_d=math.nan,
        g_f=([48.0], [1.0, 0.0]),
    )
    r = repr(s)
    assert "float('nan')" in r and "float('inf')" in r
    back = eval(r, {"Scenario": cr.Scenario})
    assert repr(back) == r
    assert math.isnan(back.k_e) and back.disturbance_amplitude == math.inf
    t = S(torque_limit=math.inf, b_e=5e-324, k_e=1e308, g_v=([1e-300], [1.0, 75.0]))
    assert eval(repr(t), {"Scenario": cr.Scenario}) == t


@pytest.mark.parametrize(
    "fields,cls,field",
    [
        ({"tachometer_gain": 0.0}, cr.NotPositiveError, "tachometer_gain"),
        ({"tachometer_gain": -1.0}, cr.NotPositiveError, "tachometer_gain"),
        ({"dt": math.nan}, cr.NonFiniteError, "dt"),
        ({"substeps": 0}, cr.NotPositiveError, "substeps"),
    ],
)
@pytest.mark.parametrize(
    "loop", ["velocity", "acceleration", "velocity_with_acceleration", "force"]
)
def test_analysis_validates_like_simulate(
    fields: dict[str, Any], cls: type[cr.ConfigError], field: str, loop: str
) -> None:
    s = S(**fields)
    for call in (
        s.validate,
        lambda: cr.frequency_response(s, loop),
        lambda: cr.loop_bandwidth_hz(s, loop),
    ):
        with pytest.raises(cls) as e:
            call()
        assert e.value.field == field


def test_analysis_of_a_valid_scenario_is_finite() -> None:
    for loop in ["velocity", "acceleration", "velocity_with_acceleration", "force"]:
        f, mag, phase = cr.frequency_response(S(), loop)
        assert np.isfinite(mag).all() and np.isfinite(phase).all(), loop


@pytest.mark.parametrize(
    "fields,field",
    [
        ({"command_max": -math.inf}, "command_max"),
        ({"command_min": math.inf}, "command_min"),
        ({"command_min": 5.0, "command_max": 1.0}, "command_min"),
        ({"command_min": -math.inf, "command_max": -math.inf}, "command_max"),
    ],
)
def test_command_limit_errors_name_the_limit_set(fields: dict[str, float], field: str) -> None:
    with pytest.raises((cr.UnorderedError, cr.OutOfRangeError)) as e:
        S(**fields).validate()
    assert e.value.field == field and str(e.value).startswith(f"{field} = "), str(e.value)


def test_tustin_overflow_names_the_coefficients() -> None:
    with pytest.raises(cr.NonFiniteError, match="overflow") as e:
        cr.tustin([1e308, 1e308], [1.0, 1e308], 1e-3)
    assert e.value.field == "num"
    with pytest.raises(cr.NonFiniteError) as e:
        cr.tustin([1.0], [1e308, 1.0], 1e-3)
    assert e.value.field == "den"
    with pytest.raises(cr.NonFiniteError) as e:
        S(g_f=([1e308, 1e308], [1.0, 1e308])).validate()
    assert e.value.field == "g_f"


@pytest.mark.parametrize(
    "fields,field",
    [
        ({"inertia": 1e-300}, "inertia"),
        ({"link_length": 1e308}, "link_length"),
        ({"k_e": 1e308}, "k_e"),
        ({"dt": 0.5}, "dt"),
    ],
)
def test_errors_name_the_field_set_not_the_one_core_reports(
    fields: dict[str, float], field: str
) -> None:
    # contact-core may report a consequence (too few sub-steps for a stiffer plant, an
    # accelerometer above Nyquist at a longer period) on a field still at its preset value;
    # the error names the field that was set, the only change whose preset value works.
    s = S(**fields)
    for call in (s.validate, lambda: cr.simulate(s), lambda: cr.loop_bandwidth_hz(s, "velocity")):
        with pytest.raises(cr.ConfigError) as e:
            call()
        assert e.value.field == field and str(e.value).startswith(f"{field} = "), str(e.value)
        assert e.value.value == fields[field]


def test_a_field_set_wrong_is_named_even_beside_others() -> None:
    with pytest.raises(cr.NotPositiveError) as e:
        S(inertia=-1.0, k_e=2e5, seed=3).validate()
    assert e.value.field == "inertia"


@pytest.mark.parametrize("bad", [-1, 0, -(2**70), True])
def test_threads_out_of_range_is_a_value_error(bad: Any) -> None:
    with pytest.raises(cr.ConfigError) as e:
        cr.sweep(S(duration=0.01), {"seed": [1]}, threads=bad)
    assert e.value.field == "threads" and isinstance(e.value, ValueError)


def test_sweep_values_and_progress_may_edit_the_scenario() -> None:
    s = S(duration=0.05)

    def seeds() -> Iterator[int]:
        s.f_d = 2.0  # runs while sweep reads its grid
        yield from (1, 2)

    def progress(done: int, total: int) -> None:
        s.seed = done  # runs while the sweep is in progress

    r = cr.sweep(s, {"seed": list(seeds())}, progress=progress)
    assert len(r) == 2 and s.f_d == 2.0

    class Writes:
        """A sequence whose items edit the scenario being swept."""

        def __len__(self) -> int:
            return 2

        def __getitem__(self, i: int) -> int:
            if not 0 <= i < 2:
                raise IndexError(i)
            s.duration = 0.04
            return i + 3

    r = cr.sweep(s, {"seed": Writes()}, progress=progress)
    assert len(r) == 2 and s.duration == 0.04


def test_a_subnormal_period_is_blamed_not_the_laws() -> None:
    # At dt = 5e-324 every law's Tustin image overflows; the field set is dt.
    with pytest.raises(cr.ConfigError) as e:
        cr.simulate(cr.Scenario.paper("cardboard", "velocity", dt=5e-324))
    assert e.value.field == "dt", str(e.value)
