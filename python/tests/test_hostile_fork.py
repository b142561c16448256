"""Every entry point in an ``os.fork()`` child of a process that has run sweeps on all its
cores (the parent's thread pool does not exist in the child): the same results as in the
parent, never a hang. Each case runs in a child interpreter of its own process group under a
time limit (see hostile_child.py), which forks again."""

from __future__ import annotations

import pytest
from hostile_child import ok, run

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

PRELUDE = """
    import os, sys, json, signal, traceback, warnings, tempfile
    import multiprocessing, concurrent.futures as cf, threading
    import numpy as np, contact_rs as cr
    warnings.simplefilter("ignore", DeprecationWarning)  # 3.12+: fork with threads
    S = cr.Scenario.paper("steel", "accel_velocity", duration=0.05, force_noise=0.01)
    GRID = {"seed": range(6), "k_e": [1e5, 2e5]}

    def summary(res):
        # JSON text: NaN compares equal as text.
        return json.dumps({k: v.tolist() for k, v in res.columns.items()})

    def in_child(fn):
        '''fn() in a forked child: its JSON result, or the child's exception as a string.'''
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(r)
            try:
                out = json.dumps({"ok": fn()})
            except BaseException as e:
                tb = traceback.format_exc()
                out = json.dumps({"error": f"{type(e).__name__}: {e}", "tb": tb})
            os.write(w, out.encode() + b"\\n")
            os._exit(0)
        os.close(w)
        # Up to the newline: a worker process the child forked may hold the pipe open.
        data = b""
        while not data.endswith(b"\\n") and (chunk := os.read(r, 1 << 16)):
            data += chunk
        os.waitpid(pid, 0)
        return json.loads(data)

    def catch(fn):
        try:
            fn()
        except Exception as e:
            return e
        return None

    def on(executor):
        with executor:  # shut down before the child exits: its workers hold its pipes
            return summary(cr.sweep(S, GRID, executor=executor, chunk_size=5))

    def recorded():
        path = os.path.join(tempfile.mkdtemp(), "run.mcap")
        sim = cr.simulate(S, record=path)
        back = cr.read_run(path)
        return back.info["complete"] and back.force.tobytes() == sim.force.tobytes()

    # The parent's default pool runs first, so it exists (and has threads) when forking.
    PARENT = summary(cr.sweep(S, GRID))
    assert cr.check_grid(S, GRID) == 12
"""

CASES = {
    "sweep": "summary(cr.sweep(S, GRID)) == PARENT",
    "sweep_threads_2": "summary(cr.sweep(S, GRID, threads=2)) == PARENT",
    "sweep_traces": "len(cr.sweep(S, GRID, traces=True).traces) == 12",
    "sweep_progress": "summary(cr.sweep(S, GRID, progress=lambda d, n: None)) == PARENT",
    "sweep_rows": "len(cr.sweep(S, GRID, rows=range(3, 9))) == 6",
    "check_grid": "cr.check_grid(S, GRID) == 12",
    "check_grid_bad_row": (
        "isinstance(catch(lambda: cr.check_grid(S, {'k_e': [1e5, -1.0]})), cr.NegativeError)"
    ),
    "simulate": "len(cr.simulate(S)) == 50",
    "simulate_record": "recorded()",
    "analysis": (
        "len(cr.frequency_response(S, 'force')[0]) > 0 and cr.loop_bandwidth_hz(S, 'velocity') > 0"
    ),
    "thread_executor": "on(cf.ThreadPoolExecutor(2)) == PARENT",
    "fork_process_executor": (
        "on(cf.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context('fork'))) == PARENT"
    ),
    "grandchild": "in_child(lambda: summary(cr.sweep(S, GRID)) == PARENT) == {'ok': True}",
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_an_entry_point_works_in_a_forked_child(case: str) -> None:
    code = PRELUDE + f"\n    print(json.dumps(in_child(lambda: {CASES[case]})))\n"
    out = ok(code, timeout=120)
    assert out.strip().splitlines()[-1] == '{"ok": true}', out


def test_a_fork_pool_whose_workers_sweep() -> None:
    code = (
        PRELUDE
        + """
    def work(seed):
        res = cr.sweep(S, {"seed": [seed], "k_e": [1e5, 2e5]})
        return res.columns["rms_error"].tobytes()
    with multiprocessing.get_context("fork").Pool(2) as pool:
        got = pool.map(work, range(6))
    whole = cr.sweep(S, GRID).columns["rms_error"]
    want = [whole[2 * i: 2 * i + 2].tobytes() for i in range(6)]
    print(got == want)
"""
    )
    assert ok(code, timeout=120).strip().splitlines()[-1] == "True"


def test_fork_while_another_thread_sweeps() -> None:
    # The parent's pool is busy at the fork; the child's sweep must not wait for its threads.
    code = (
        PRELUDE
        + """
    long = S.replace(duration=30.0)
    t = threading.Thread(target=lambda: catch(lambda: cr.sweep(long, {"seed": range(64)})))
    t.daemon = True
    t.start()
    import time; time.sleep(0.5)
    print(json.dumps(in_child(lambda: summary(cr.sweep(S, GRID)) == PARENT)))
    os._exit(0)  # the thread's sweep is not waited for
"""
    )
    assert ok(code, timeout=120).strip().splitlines()[-1] == '{"ok": true}'


def test_ctrl_c_ends_a_sweep_in_a_forked_child() -> None:
    code = (
        PRELUDE
        + """
    import time
    pid = os.fork()
    if pid == 0:
        try:
            cr.sweep(S.replace(duration=1e3), {"seed": range(64)})
            os._exit(3)
        except KeyboardInterrupt:
            os._exit(0)
    time.sleep(1.5)
    os.kill(pid, signal.SIGINT)
    _, status = os.waitpid(pid, 0)
    print(os.waitstatus_to_exitcode(status))
"""
    )
    o = run(code, timeout=90)
    assert not o.hung and o.code == 0 and o.out.strip().splitlines()[-1] == "0", o.explain()
