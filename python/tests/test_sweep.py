"""Sweeps - cartesian product, parallel and deterministic, columns, pandas, traces,
progress, Ctrl-C."""

from __future__ import annotations

import itertools
import os
import signal
import sys
import threading
import time
import types
from typing import Any

import contact_rs as cr
import numpy as np
import pytest


def test_grid_is_the_cartesian_product_in_order(short: cr.Scenario) -> None:
    grid: dict[str, list[Any]] = {
        "environment": ["sponge", "steel"],
        "feedback": ["integral", "accel_velocity"],
        "seed": [0, 1, 2],
    }
    res = cr.sweep(short, grid)
    assert len(res) == 12 and res.axes == ["environment", "feedback", "seed"]
    rows = list(itertools.product(*grid.values()))
    assert [tuple(x) for x in zip(*(res.columns[k].tolist() for k in grid))] == rows
    assert res.columns["seed"].dtype == np.uint64
    assert res.columns["environment"].dtype.kind == "U"
    # Each row equals the same scenario run on its own.
    for i in (0, 5, 11):
        env, fb, seed = rows[i]
        one = cr.simulate(short.replace(environment=env, feedback=fb, seed=seed)).metrics
        assert res.scenario(i) == short.replace(environment=env, feedback=fb, seed=seed)
        for k, v in one.items():
            col = res.columns[k][i]
            if v is None:
                assert np.isnan(col), k
            elif k == "verdict":
                assert col == v and res.columns["verdict_code"][i] == cr.VERDICTS.index(v)
            else:
                assert col == v, k


def test_columns_hold_every_metric(short: cr.Scenario) -> None:
    res = cr.sweep(short, {"k_e": [1e5, 2e5]})
    metrics = set(cr.simulate(short).metrics)
    assert set(res.columns) == {"k_e", "verdict_code"} | metrics
    for k, col in res.columns.items():
        assert isinstance(col, np.ndarray) and col.shape == (2,), k
    assert res.columns["k_e"].tolist() == [1e5, 2e5]


def test_results_do_not_depend_on_threads(short: cr.Scenario) -> None:
    grid = {"k_e": [5e4, 1e5, 2e5], "force_noise": [0.0, 0.02], "seed": [1, 2]}
    one = cr.sweep(short, grid, threads=1)
    two = cr.sweep(short, grid, threads=2)
    auto = cr.sweep(short, grid)
    for k in one.columns:
        for other in (two, auto):
            a, b = one.columns[k], other.columns[k]
            if a.dtype.kind == "f":
                assert a.tobytes() == b.tobytes(), k  # bit-identical, NaNs included
            else:
                np.testing.assert_array_equal(a, b, err_msg=k)


def test_transfer_function_and_bool_axes(short: cr.Scenario) -> None:
    res = cr.sweep(
        short, {"g_f": [([24.0], [1.0, 0.0]), ([96.0], [1.0, 0.0])], "unilateral": [True, False]}
    )
    assert res.columns["g_f"].dtype == object and res.columns["g_f"][3] == ((96.0,), (1.0, 0.0))
    assert res.columns["unilateral"].tolist() == [True, False, True, False]


def test_explicit_field_wins_over_environment_whatever_the_grid_order(short: cr.Scenario) -> None:
    res = cr.sweep(short, {"k_e": [3e5], "environment": ["sponge"]})
    assert (
        res.scenario(0).k_e == 3e5
        and res.scenario(0).b_e == cr.Scenario.paper("sponge", "integral").b_e
    )


def test_traces_are_full_runs(short: cr.Scenario) -> None:
    res = cr.sweep(short, {"seed": [0, 1]}, traces=True)
    assert res.traces is not None and len(res.traces) == 2
    run = res.traces[1]
    np.testing.assert_array_equal(run.force, cr.simulate(short.replace(seed=1)).force)
    assert cr.sweep(short, {"seed": [0]}).traces is None


def test_to_pandas(short: cr.Scenario) -> None:
    pd = pytest.importorskip("pandas")
    df = cr.sweep(short, {"environment": ["sponge", "steel"]}).to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 2
    assert list(df["environment"]) == ["sponge", "steel"] and "settling_time" in df


def test_progress_callback_sees_the_whole_sweep(short: cr.Scenario) -> None:
    seen: list[tuple[int, int]] = []
    cr.sweep(
        short.replace(duration=1.0),
        {"seed": list(range(40))},
        progress=lambda d, n: seen.append((d, n)),
    )
    assert seen and seen[-1] == (40, 40)
    assert all(n == 40 for _, n in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert threading.current_thread() is threading.main_thread()


def test_progress_true_uses_tqdm_when_installed(
    short: cr.Scenario, monkeypatch: pytest.MonkeyPatch
) -> None:
    bars: list[Any] = []

    class FakeBar:
        def __init__(self, total: int, **_: Any) -> None:
            self.total, self.n, self.closed = total, 0, False
            bars.append(self)

        def update(self, k: int) -> None:
            self.n += k

        def close(self) -> None:
            self.closed = True

    auto = types.ModuleType("tqdm.auto")
    auto.tqdm = FakeBar  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "tqdm", types.ModuleType("tqdm"))
    monkeypatch.setitem(sys.modules, "tqdm.auto", auto)
    cr.sweep(short, {"seed": [0, 1, 2]}, progress=True)
    assert len(bars) == 1 and bars[0].n == 3 and bars[0].total == 3 and bars[0].closed


def test_progress_true_without_tqdm_prints_a_line(
    short: cr.Scenario, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setitem(sys.modules, "tqdm", None)
    monkeypatch.setitem(sys.modules, "tqdm.auto", None)
    cr.sweep(short, {"seed": [0, 1]}, progress=True)
    assert "2/2 runs" in capsys.readouterr().err


def test_ctrl_c_interrupts_a_long_sweep(short: cr.Scenario) -> None:
    long = short.replace(duration=2.0)
    grid = {"seed": list(range(5000))}  # minutes of work
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        cr.sweep(long, grid)
    elapsed = time.monotonic() - start
    timer.cancel()
    assert elapsed < 5.0, elapsed


def test_an_exception_in_progress_stops_the_sweep(short: cr.Scenario) -> None:
    def boom(done: int, total: int) -> None:
        raise RuntimeError("stop")

    start = time.monotonic()
    with pytest.raises(RuntimeError, match="stop"):
        cr.sweep(short.replace(duration=2.0), {"seed": list(range(5000))}, progress=boom)
    assert time.monotonic() - start < 5.0


def test_invalid_grid_values_name_the_row(short: cr.Scenario) -> None:
    with pytest.raises(cr.NegativeError, match=r"k_e = -1\.0.*sweep row 1: k_e=-1\.0") as e:
        cr.sweep(short, {"k_e": [1e5, -1.0]})
    assert e.value.field == "k_e"
    with pytest.raises(cr.UnknownFieldError):
        cr.sweep(short, {"k_ee": [1.0]})
    with pytest.raises(cr.UnknownNameError, match="glass"):
        cr.sweep(short, {"environment": ["steel", "glass"]})
    with pytest.raises(cr.FieldTypeError):
        cr.sweep(short, {"environment": "steel"})
    with pytest.raises(cr.NotPositiveError):
        cr.sweep(short, {"seed": [0]}, threads=0)


def test_empty_axis_gives_empty_columns(short: cr.Scenario) -> None:
    res = cr.sweep(short, {"seed": []})
    assert len(res) == 0 and res.columns["peak_force"].shape == (0,)


def _ticks_per_second(seconds: float, during: Any = None) -> tuple[float, float]:
    """How often a Python thread that sleeps 1 ms gets to run, alone or while ``during()``
    runs; returns (rate, elapsed)."""
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    t = threading.Thread(target=count)
    start = time.monotonic()
    t.start()
    if during is None:
        time.sleep(seconds)
    else:
        during()
    elapsed = time.monotonic() - start
    stop.set()
    t.join()
    return ticks / elapsed, elapsed


def test_the_gil_is_released_while_runs_execute(short: cr.Scenario) -> None:
    # The machine may be loaded: compare with the same thread's rate when nothing else runs.
    idle, _ = _ticks_per_second(0.3)
    # Enough runs to last well over 50 ms however fast the plant gets.
    busy, elapsed = _ticks_per_second(
        0, lambda: cr.sweep(short.replace(duration=1.0), {"seed": list(range(1000))}, threads=1)
    )
    # With the GIL held throughout the sweep the thread would barely run at all.
    assert elapsed > 0.05 and busy > 0.3 * idle, (busy, idle, elapsed)


def test_paper_analytic_uses_the_laws_of_eq_15() -> None:
    s = cr.Scenario.paper_analytic("steel", "accel_velocity", duration=0.5)
    assert s.g_f == ((48.0,), (1.0, 0.0))
    assert s.g_v == ((4100.0 / 75.0,), (1.0,))
    assert s.g_a == ((3.96e6 / 219.0,), (1.0, 0.0))
    assert s.g_p == cr.Scenario.paper("steel", "accel_velocity").g_p
    assert s.duration == 0.5 and eval("cr." + repr(s)) == s
    # Everything but the laws is the paper preset.
    paper = cr.Scenario.paper("steel", "accel_velocity", duration=0.5)
    assert s.replace(g_a=paper.g_a, g_v=paper.g_v) == paper
    res = cr.sweep(
        s,
        {
            "environment": ["sponge", "cardboard", "steel"],
            "feedback": ["integral", "accel_velocity"],
        },
    )
    assert set(res.columns["verdict"]) <= set(cr.VERDICTS) and len(res) == 6
    assert res.scenario(5).g_a == s.g_a
