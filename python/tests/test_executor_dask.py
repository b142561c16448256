"""A sweep on a real Dask cluster: a LocalCluster of two worker processes on 127.0.0.1 (the
``dask`` extra: ``pip install './python[dask]'``). The result equals the local sweep bit for bit,
also when a worker process is killed in the middle of the sweep."""

from __future__ import annotations

import os
import signal
from typing import Any

import contact_rs as cr
import pytest

distributed = pytest.importorskip("distributed")

from test_executor import GRID, assert_same, noisy  # noqa: E402


@pytest.fixture(scope="module")
def client() -> Any:
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=":0",
        silence_logs=40,
    )
    with cluster, distributed.Client(cluster) as c:
        c.wait_for_workers(2, timeout=60)
        yield c


def test_two_worker_processes_give_the_local_sweep_bit_for_bit(client: Any) -> None:
    workers = client.scheduler_info()["workers"]
    assert len(workers) == 2 and all(addr.startswith("tcp://127.0.0.1:") for addr in workers)
    pids = set(client.run(os.getpid).values())
    assert len(pids) == 2 and os.getpid() not in pids  # two processes, not this one
    seen: list[tuple[int, int]] = []
    remote = cr.sweep(
        noisy(),
        GRID,
        executor=client.get_executor(),
        chunk_size=3,
        progress=lambda d, n: seen.append((d, n)),
    )
    assert_same(cr.sweep(noisy(), GRID), remote)
    assert seen[-1] == (24, 24) and len(seen) == 1 + 8


def test_a_worker_killed_mid_sweep_loses_nothing(client: Any) -> None:
    victim = next(iter(client.run(os.getpid).values()))
    killed: list[int] = []

    def progress(done: int, total: int) -> None:
        if done > 0 and not killed:
            os.kill(victim, signal.SIGKILL)  # the nanny restarts it; its chunk runs again
            killed.append(victim)

    grid = {"seed": range(40), "f_d": [2.0, 2.9]}
    remote = cr.sweep(
        noisy(duration=0.5), grid, executor=client.get_executor(), chunk_size=4, progress=progress
    )
    assert killed
    assert_same(cr.sweep(noisy(duration=0.5), grid), remote)
    client.wait_for_workers(2, timeout=60)
