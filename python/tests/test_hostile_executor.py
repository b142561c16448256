"""Executors that break the contract: a pool shut down with ``cancel_futures=True`` from
another thread mid-sweep, and workers whose chunk result is not the result of their rows
(another chunk's rows, other lengths, dtypes or column names, verdict codes out of range,
another scenario's runs). The sweep ends with a ``ChunkError`` naming the chunk, never a wait
forever or a silently joined wrong result. Each case runs in a child interpreter of its own
process group under a time limit (see hostile_child.py)."""

from __future__ import annotations

import pytest
from hostile_child import ok_json

PRELUDE = """
    import json, threading, time, multiprocessing, warnings
    import concurrent.futures as cf
    import numpy as np, contact_rs as cr
    from contact_rs import _executor
    warnings.simplefilter("ignore", DeprecationWarning)
    S = cr.Scenario.paper("steel", "accel_velocity", duration=0.05, force_noise=0.01)
    GRID = {"seed": range(12)}

    class Tampering(cf.Executor):
        '''Runs every chunk at once on the calling thread, then hands chunk 1's result (and
        its arguments) to `tamper`.'''
        def __init__(self, tamper):
            self.tamper = tamper
        def submit(self, fn, /, *args, **kwargs):
            scenario, grid, rows, traces, threads = args
            fut = cf.Future()
            result = fn(*args)
            if rows.start == 4:
                result = self.tamper(result, scenario, grid, rows, traces)
            fut.set_result(result)
            return fut

    def again(scenario, grid, rows, traces, **changes):
        return _executor.run_chunk(scenario, grid, rows, traces, 1)

    def column(name, fn):
        def tamper(r, *a):
            r["columns"][name] = fn(r["columns"][name])
            return r
        return tamper

    def outcome(fn):
        try:
            fn()
        except cr.ChunkError as e:
            return {"class": "ChunkError", "chunk": e.chunk, "message": str(e)}
        except BaseException as e:
            return {"class": type(e).__name__, "message": str(e)}
        return {"class": None}

    def tampered(tamper, traces=False):
        return outcome(lambda: cr.sweep(S, GRID, executor=Tampering(tamper), chunk_size=4,
                                        traces=traces))
"""


def case(code: str, timeout: float = 90.0) -> dict[str, object]:
    return ok_json(PRELUDE + f"\n    print(json.dumps({code}))\n", timeout=timeout)


TAMPERS = {
    # Chunk 0's result, as it is, for chunk 1.
    "another_chunks_result": (
        "lambda r, s, g, rows, t: _executor.run_chunk(s, g, range(0, 4), t, 1)",
        "ran rows",
    ),
    # Chunk 0's result labelled as chunk 1's.
    "another_chunks_rows_relabelled": (
        "lambda r, s, g, rows, t: {**_executor.run_chunk(s, g, range(0, 4), t, 1), 'rows': (4, 8)}",
        "grid values",
    ),
    "another_scenario": (
        "lambda r, s, g, rows, t: _executor.run_chunk(s.replace(k_e=3e5), g, rows, t, 1)",
        "digest",
    ),
    "another_grid": (
        "lambda r, s, g, rows, t: _executor.run_chunk(s, {'seed': range(100, 112)}, rows, t, 1)",
        "digest",
    ),
    "a_short_column": ("column('rms_error', lambda c: c[:-1])", "shape"),
    "a_long_column": ("column('bounces', lambda c: np.append(c, c[:1]))", "shape"),
    "a_2d_column": ("column('rms_error', lambda c: c.reshape(2, 2))", "shape"),
    "a_list_column": ("column('rms_error', lambda c: c.tolist())", "list"),
    "a_float32_column": ("column('rms_error', lambda c: c.astype(np.float32))", "dtype"),
    "an_int64_count": ("column('bounces', lambda c: c.astype(np.int64))", "dtype"),
    "an_object_column": ("column('rms_error', lambda c: c.astype(object))", "dtype"),
    "a_wide_verdict_code": ("column('verdict_code', lambda c: c.astype(np.int64))", "dtype"),
    "a_verdict_code_out_of_range": (
        "column('verdict_code', lambda c: np.full_like(c, 200))",
        "verdict code",
    ),
    "a_verdict_that_disagrees": (
        "column('verdict', lambda c: np.asarray(['fault'] * len(c)))",
        "verdict",
    ),
    "another_seed_column": ("column('seed', lambda c: c + 1)", "grid values"),
    "a_missing_column": (
        "lambda r, *a: {**r, 'columns': {k: v for k, v in r['columns'].items()"
        " if k != 'settling_time'}}",
        "columns",
    ),
    "an_extra_column": (
        "lambda r, *a: {**r, 'columns': {**r['columns'], 'extra': r['columns']['seed']}}",
        "columns",
    ),
    "columns_in_another_order": (
        "lambda r, *a: {**r, 'columns': dict(reversed(list(r['columns'].items())))}",
        "columns",
    ),
    "the_old_tuple": ("lambda r, *a: (r['columns'], r['traces'])", "dict"),
    "an_extra_key": ("lambda r, *a: {**r, 'more': 1}", "dict"),
    "traces_not_asked_for": (
        "lambda r, s, g, rows, t: {**r, 'traces': _executor.run_chunk(s, g, rows, True, 1)"
        "['traces']}",
        "traces",
    ),
}

TRACED = {
    "traces_of_another_scenario": (
        "lambda r, s, g, rows, t: {**r, 'traces': _executor.run_chunk(s.replace(f_d=4.0), g,"
        " rows, t, 1)['traces']}",
        "trace of row 4",
    ),
    "traces_of_other_rows": (
        "lambda r, s, g, rows, t: {**r, 'traces': _executor.run_chunk(s, g, range(0, 4), t, 1)"
        "['traces']}",
        "trace of row 4",
    ),
    "a_missing_trace": ("lambda r, *a: {**r, 'traces': r['traces'][:-1]}", "3 traces"),
    "a_trace_that_is_not_a_run": ("lambda r, *a: {**r, 'traces': ['run'] * 4}", "trace of row"),
    "no_traces": ("lambda r, *a: {**r, 'traces': None}", "traces"),
}


@pytest.mark.parametrize("name", sorted(TAMPERS))
def test_a_chunk_result_that_is_not_its_rows_is_refused_naming_the_chunk(name: str) -> None:
    tamper, why = TAMPERS[name]
    r = case(f"tampered({tamper})")
    assert r["class"] == "ChunkError" and r["chunk"] == 1, r
    assert "chunk 1 (rows 4..7)" in str(r["message"]) and why in str(r["message"]), r


@pytest.mark.parametrize("name", sorted(TRACED))
def test_traces_that_are_not_the_chunks_runs_are_refused(name: str) -> None:
    tamper, why = TRACED[name]
    r = case(f"tampered({tamper}, traces=True)")
    assert r["class"] == "ChunkError" and r["chunk"] == 1, r
    assert why in str(r["message"]), r


def test_an_untampered_chunk_is_joined() -> None:
    r = case(
        "outcome(lambda: cr.sweep(S, GRID, executor=Tampering(lambda r, *a: r), chunk_size=4,"
        " traces=True).columns['rms_error'].tobytes() == cr.sweep(S, GRID).columns['rms_error']"
        ".tobytes() or 1 / 0)"
    )
    assert r["class"] is None, r


SHUTDOWN = """
    def shut_down_from_another_thread(pool):
        # A progress callback: once a chunk is done, another thread shuts the pool down.
        def progress(done, total):
            if done > 0 and not getattr(pool, "_hostile_shut", False):
                pool._hostile_shut = True
                t = threading.Thread(target=lambda: pool.shutdown(wait=False, cancel_futures=True))
                t.start()
                t.join()
        return progress
"""


@pytest.mark.parametrize(
    "pool",
    [
        "cf.ThreadPoolExecutor(1)",
        "cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context('spawn'))",
        "cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context('fork'))",
    ],
)
def test_a_pool_shut_down_with_cancel_futures_ends_the_sweep(pool: str) -> None:
    code = (
        SHUTDOWN
        + "\n    long = S.replace(duration=1.0)"
        + f"\n    pool = {pool}"
        + "\n    r = outcome(lambda: cr.sweep(long, {'seed': range(400)}, executor=pool,"
        " chunk_size=2, progress=shut_down_from_another_thread(pool)))"
        "\n    pool.shutdown(wait=True)"
    )
    r = ok_json(PRELUDE + code + "\n    print(json.dumps(r))\n", timeout=120)
    assert r["class"] == "ChunkError" and "cancelled by the executor" in r["message"], r


def test_a_pool_shut_down_before_the_sweep_is_named() -> None:
    r = case(
        "(lambda p: (p.shutdown(), outcome(lambda: cr.sweep(S, GRID, executor=p)))[1])"
        "(cf.ThreadPoolExecutor(1))"
    )
    assert r["class"] == "ChunkError" and "could not be submitted" in str(r["message"]), r
