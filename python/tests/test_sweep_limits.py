"""Sweeps under hostile grids and arguments: the run count is checked before anything is built,
unbounded iterators are refused, threads are bounded, and Ctrl-C stops runs in progress."""

from __future__ import annotations

import itertools
import os
import pickle
import signal
import threading
import time
from typing import Any

import contact_rs as cr
import numpy as np
import pytest

S = lambda **kw: cr.Scenario.paper("steel", "accel_velocity", **kw)  # noqa: E731


def test_a_grid_whose_run_count_would_wrap_is_refused_at_once() -> None:
    start = time.monotonic()
    grid = {
        "seed": range(2**16),
        "substeps": range(1, 2**16 + 1),
        "k_e": np.linspace(1e4, 1e6, 2**16),
        "b_e": np.linspace(1.0, 10.0, 2**16),
    }
    with pytest.raises(cr.OutOfRangeError, match="more than 10000000 runs") as e:
        cr.sweep(S(), grid)
    assert e.value.field == "grid"
    five = {name: range(10**4) for name in ["seed", "substeps"]} | {
        name: np.ones(10**4) for name in ["k_e", "b_e", "f_d"]
    }
    with pytest.raises(cr.OutOfRangeError, match="seed: 10000"):
        cr.sweep(S(), five)
    with pytest.raises(cr.OutOfRangeError):
        cr.check_grid(S(), {"seed": range(10**7 + 1)})
    with pytest.raises(cr.OutOfRangeError):
        cr.sweep(S(), {"seed": range(10**7), "f_d": [1.0, 2.0]})
    assert time.monotonic() - start < 5.0  # nothing was built


def test_iterators_without_a_length_are_refused() -> None:
    with pytest.raises(
        cr.FieldTypeError, match=r"grid\[.seed.\] must be a sized sequence.*count"
    ) as e:
        cr.sweep(S(), {"seed": itertools.count()})
    assert e.value.field == "seed"
    with pytest.raises(cr.FieldTypeError, match="generator"):
        cr.sweep(S(), {"seed": (i for i in range(3))})
    # A finite iterator made into a list is fine; ranges, tuples and arrays are sized.
    res = cr.sweep(
        S(duration=0.05),
        {"seed": list(i for i in range(2)), "k_e": np.array([1e5, 2e5]), "f_d": (2.9,)},
    )
    assert len(res) == 4


def test_a_large_range_axis_is_not_built_row_by_row() -> None:
    # Rows are counted and validated on worker threads (GIL released) one at a time, never
    # held all at once; a range axis is generated without a Python call per value.
    assert cr.check_grid(S(duration=0.01), {"seed": range(10**5), "f_d": [2.0, 3.0]}) == 2 * 10**5
    res = cr.sweep(S(duration=0.01), {"seed": range(10**6)}, rows=range(999_998, 10**6))
    assert len(res) == 2 and res.columns["seed"].tolist() == [999_998, 999_999]
    assert res.scenario(1).seed == 999_999 and res.rows == range(999_998, 10**6)


@pytest.mark.parametrize(
    "bad, exc",
    [
        (-1, cr.NotPositiveError),
        (0, cr.NotPositiveError),
        (-(2**100), cr.NotPositiveError),
        (100_000, cr.OutOfRangeError),
        (2**100, cr.OutOfRangeError),
        (True, cr.FieldTypeError),
        (1.5, cr.FieldTypeError),
        ("2", cr.FieldTypeError),
    ],
)
def test_threads_is_bounded(bad: Any, exc: type[Exception]) -> None:
    with pytest.raises(exc) as e:
        cr.sweep(S(duration=0.05), {"seed": [0]}, threads=bad)
    assert isinstance(e.value, ValueError) and e.value.field == "threads"  # type: ignore[attr-defined]


def test_threads_above_the_run_count_and_numpy_integers_are_fine() -> None:
    a = cr.sweep(S(duration=0.05), {"seed": [0, 1]}, threads=1024)
    b = cr.sweep(S(duration=0.05), {"seed": [0, 1]}, threads=np.int64(2))
    assert a.columns["peak_force"].tobytes() == b.columns["peak_force"].tobytes()


def test_rows_select_consecutive_rows_of_the_grid() -> None:
    grid = {"environment": ["sponge", "steel"], "seed": range(3)}
    whole = cr.sweep(S(duration=0.2), grid)
    part = cr.sweep(S(duration=0.2), grid, rows=(2, 5))
    assert part.rows == range(2, 5) and len(part) == 3
    for k, col in part.columns.items():
        assert col.tolist() == whole.columns[k][2:5].tolist() or np.array_equal(
            col, whole.columns[k][2:5], equal_nan=True
        ), k
    assert part.scenario(0) == whole.scenario(2)
    for bad in [(4, 2), (0, 7), range(0, 6, 2), (-1, 2)]:
        with pytest.raises(cr.OutOfRangeError):
            cr.sweep(S(duration=0.2), grid, rows=bad)


def test_concat_and_pickle_give_back_the_whole_sweep() -> None:
    grid = {"k_e": [5e4, 1e5, 2e5], "seed": range(2), "g_f": [([48.0], [1.0, 0.0])]}
    whole = cr.sweep(S(duration=0.2), grid)
    parts = [cr.sweep(S(duration=0.2), grid, rows=r) for r in [(0, 1), (1, 4), (4, 6)]]
    joined = cr.SweepResult.concat(parts)
    back = pickle.loads(pickle.dumps(joined))
    for res in (joined, back):
        assert len(res) == 6 and res.axes == whole.axes and res.rows == range(6)
        for k, col in whole.columns.items():
            assert res.columns[k].dtype == col.dtype, k
            if col.dtype != object:
                assert res.columns[k].tobytes() == col.tobytes(), k
            else:
                assert res.columns[k].tolist() == col.tolist(), k
        assert [res.scenario(i) for i in range(6)] == [whole.scenario(i) for i in range(6)]
    with pytest.raises(ValueError, match="consecutive"):
        cr.SweepResult.concat([parts[0], parts[2]])
    with pytest.raises(ValueError, match="different grids"):
        cr.SweepResult.concat([parts[0], cr.sweep(S(duration=0.3), grid, rows=(1, 4))])


class SigintAfter:
    """Sends this process a real SIGINT after ``seconds``; ``latency()`` is the time from the
    signal to now."""

    def __init__(self, seconds: float) -> None:
        self.sent: float | None = None
        self.timer = threading.Timer(seconds, self._send)
        self.timer.start()

    def _send(self) -> None:
        self.sent = time.monotonic()
        os.kill(os.getpid(), signal.SIGINT)

    def latency(self) -> float:
        self.timer.cancel()
        assert self.sent is not None, "the signal was not sent"
        return time.monotonic() - self.sent


def test_ctrl_c_stops_runs_in_progress() -> None:
    # Two runs of 10^6 simulated seconds each (weeks of CPU): a real SIGINT ends the call after
    # at most a poll (10 ms) and a few hundred control periods; allow for a loaded machine.
    sigint = SigintAfter(0.5)
    with pytest.raises(KeyboardInterrupt):
        cr.sweep(S(duration=1e6), {"seed": range(2)})
    assert sigint.latency() < 1.0


def test_ctrl_c_stops_a_long_validation() -> None:
    # A million designs (f_d changes the design; a seed axis would be validated once per
    # design, in well under the signal's delay): seconds of validation on one thread.
    sigint = SigintAfter(0.3)
    with pytest.raises(KeyboardInterrupt):
        cr.check_grid(S(), {"f_d": np.linspace(1.0, 3.0, 10**6)}, threads=1)
    assert sigint.latency() < 1.0


def test_the_first_invalid_row_is_named_whatever_the_threads() -> None:
    grid = {"seed": range(5000), "k_e": [1e5, -1.0]}
    for threads in (1, 2, 8):
        with pytest.raises(cr.NegativeError, match=r"sweep row 1: seed=0, k_e=-1\.0"):
            cr.sweep(S(duration=0.05), grid, threads=threads)
