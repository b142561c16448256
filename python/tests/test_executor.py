"""Sweeps in chunks on a concurrent.futures executor: the result equals the local sweep bit for
bit, progress counts across chunks, a failed chunk is retried once and then named, Ctrl-C
cancels the chunks not finished."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable
from typing import Any

import contact_rs as cr
import numpy as np
import pytest
from contact_rs import _executor


def noisy(**kw: Any) -> cr.Scenario:
    return cr.Scenario.paper(
        "steel", "accel_velocity", **({"duration": 0.3, "force_noise": 0.02} | kw)
    )


GRID: dict[str, Any] = {
    "environment": ["sponge", "cardboard", "steel"],
    "feedback": ["integral", "accel_velocity"],
    "seed": range(4),
}


def assert_same(a: cr.SweepResult, b: cr.SweepResult) -> None:
    """Column for column, bit for bit (NaNs included), dtypes included."""
    assert len(a) == len(b) and a.axes == b.axes and list(a.columns) == list(b.columns)
    for k, col in a.columns.items():
        other = b.columns[k]
        assert col.dtype == other.dtype, k
        if col.dtype == object:
            assert col.tolist() == other.tolist(), k
        else:
            assert col.tobytes() == other.tobytes(), k
    assert [a.scenario(i) for i in range(len(a))] == [b.scenario(i) for i in range(len(b))]


@pytest.fixture(scope="module")
def processes() -> Any:
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")) as pool:
        yield pool


@pytest.mark.parametrize("chunk_size", [None, 1, 5, 24, 1000])
def test_a_process_pool_gives_the_local_sweep_bit_for_bit(
    processes: cf.ProcessPoolExecutor, chunk_size: int | None
) -> None:
    local = cr.sweep(noisy(), GRID)
    assert len(set(local.columns["peak_force"].tolist())) > 6  # the seeds vary the runs
    remote = cr.sweep(noisy(), GRID, executor=processes, chunk_size=chunk_size)
    assert_same(local, remote)


@pytest.mark.filterwarnings("ignore::DeprecationWarning")  # 3.12+ warns about fork with threads
def test_a_forked_process_pool_works_after_local_sweeps() -> None:
    local = cr.sweep(noisy(), GRID)  # this process now has rayon's global pool running
    with cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("fork")) as pool:
        assert_same(local, cr.sweep(noisy(), GRID, executor=pool, chunk_size=7))


def test_traces_come_back_from_the_workers(processes: cf.ProcessPoolExecutor) -> None:
    grid = {"seed": range(3)}
    local = cr.sweep(noisy(), grid, traces=True)
    remote = cr.sweep(noisy(), grid, traces=True, executor=processes, chunk_size=2)
    assert remote.traces is not None and local.traces is not None and len(remote.traces) == 3
    for a, b in zip(local.traces, remote.traces):
        assert a.force.tobytes() == b.force.tobytes() and a.metrics == b.metrics


def test_progress_counts_runs_across_chunks() -> None:
    seen: list[tuple[int, int]] = []
    with cf.ThreadPoolExecutor(2) as pool:
        cr.sweep(
            noisy(), GRID, executor=pool, chunk_size=5, progress=lambda d, n: seen.append((d, n))
        )
    assert seen[0] == (0, 24) and seen[-1] == (24, 24)
    assert all(n == 24 for _, n in seen) and [d for d, _ in seen] == sorted(d for d, _ in seen)
    assert len(seen) == 1 + 5  # the start, then one call per chunk of 5, 5, 5, 5, 4


class Flaky(cf.Executor):
    """A thread pool whose chosen chunks fail (as a lost worker would) a given number of times."""

    def __init__(
        self,
        fail: dict[int, int],
        error: Callable[[], BaseException] = lambda: RuntimeError("worker lost"),
    ) -> None:
        self.pool = cf.ThreadPoolExecutor(2)
        self.fail = dict(fail)
        self.error = error
        self.submitted: list[int] = []

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        rows: range = args[2]
        self.submitted.append(rows.start)
        if self.fail.get(rows.start, 0) > 0:
            self.fail[rows.start] -= 1
            fut: cf.Future[Any] = cf.Future()
            fut.set_exception(self.error())
            return fut
        return self.pool.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.pool.shutdown(wait, cancel_futures=cancel_futures)


def test_a_failed_chunk_is_retried_once() -> None:
    flaky = Flaky({5: 1})
    with flaky:
        res = cr.sweep(noisy(), GRID, executor=flaky, chunk_size=5)
    assert sorted(flaky.submitted) == [0, 5, 5, 10, 15, 20]
    assert_same(cr.sweep(noisy(), GRID), res)


def test_a_chunk_that_fails_twice_is_named_with_the_workers_exception() -> None:
    with Flaky({10: 2}, lambda: MemoryError("out of memory on worker 3")) as flaky:
        with pytest.raises(
            cr.ChunkError,
            match=r"chunk 2 \(rows 10\.\.14\).*MemoryError: out of memory on worker 3",
        ) as e:
            cr.sweep(noisy(), GRID, executor=flaky, chunk_size=5)
    assert e.value.chunk == 2 and e.value.rows == range(10, 15)
    assert isinstance(e.value.__cause__, MemoryError) and isinstance(e.value, cr.ContactError)


def _die(*args: Any) -> Any:
    os._exit(3)


class Deadly(cf.Executor):
    """A real process pool whose worker dies (os._exit) on the chunk starting at row 5."""

    def __init__(self) -> None:
        self.pool = cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        return self.pool.submit(_die if args[2].start == 5 else fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        self.pool.shutdown(wait, cancel_futures=cancel_futures)


def test_a_worker_process_that_dies_fails_the_sweep_naming_the_chunk() -> None:
    with Deadly() as deadly:
        with pytest.raises(
            cr.ChunkError, match=r"chunk \d+ \(rows \d+\.\.\d+\).*BrokenProcessPool"
        ) as e:
            cr.sweep(noisy(), GRID, executor=deadly, chunk_size=5)
    assert isinstance(e.value.__cause__, cf.process.BrokenProcessPool)


def test_ctrl_c_cancels_the_chunks_not_finished() -> None:
    started: list[int] = []
    pool = cf.ThreadPoolExecutor(1)

    class Counting(cf.Executor):
        def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
            def run(*a: Any) -> Any:
                started.append(a[2].start)
                return fn(*a)

            return pool.submit(run, *args, **kwargs)

    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        cr.sweep(noisy(duration=0.5), {"seed": range(4000)}, executor=Counting(), chunk_size=20)
    elapsed = time.monotonic() - start
    timer.cancel()
    pool.shutdown(wait=True)
    assert elapsed < 5.0, elapsed
    assert 0 < len(started) < 200, len(started)  # the 200 chunks did not all start


def test_bad_arguments_are_refused_before_anything_is_submitted() -> None:
    flaky = Flaky({})
    with flaky:
        with pytest.raises(cr.NegativeError, match="sweep row 1"):
            cr.sweep(noisy(), {"k_e": [1e5, -1.0]}, executor=flaky)
        with pytest.raises(cr.NotPositiveError):
            cr.sweep(noisy(), GRID, executor=flaky, chunk_size=0)
        with pytest.raises(cr.FieldTypeError):
            cr.sweep(noisy(), GRID, executor=flaky, chunk_size=2.5)  # type: ignore[arg-type]
        with pytest.raises(cr.FieldTypeError):
            cr.sweep(noisy(), GRID, executor="dask")  # type: ignore[arg-type]
        with pytest.raises(cr.FieldTypeError):
            cr.sweep(noisy(), GRID, chunk_size=10)
    assert flaky.submitted == []
    assert len(cr.sweep(noisy(), {"seed": []}, executor=flaky)) == 0


def test_default_chunks_cover_the_grid_in_order() -> None:
    for runs in (1, 15, 16, 17, 1000, 10**6):
        size = _executor.default_chunk_size(runs)
        parts = _executor.chunks(runs, size)
        assert parts[0].start == 0 and parts[-1].stop == runs
        assert all(a.stop == b.start for a, b in zip(parts, parts[1:]))
        assert _executor.MIN_CHUNK <= size <= _executor.MAX_CHUNK
        assert len(parts) <= max(_executor.TARGET_CHUNKS, runs // _executor.MAX_CHUNK + 1)
    assert np.array_equal(
        np.concatenate([np.arange(r.start, r.stop) for r in _executor.chunks(100, 7)]),
        np.arange(100),
    )
