"""A sweep on Ray: Ray tasks behind a ``concurrent.futures.Executor``, so ``contact_rs.sweep``
cuts the grid into chunks and runs each as a Ray task, with the same result as the local sweep,
bit for bit.

    pip install './python[ray]'                          # from the clone: the package with Ray
    python examples/python/sweep_ray.py                  # a local Ray instance (ray.init())
    python examples/python/sweep_ray.py --address auto   # an existing Ray cluster
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
from collections.abc import Callable
from typing import Any

import contact_rs as cr
from contact_rs.cli import at_least


class RayExecutor(cf.Executor):
    """``submit(fn, *args)`` runs ``fn(*args)`` as a Ray task; ``cancel()`` on its future
    cancels the task (``ray.cancel``)."""

    def __init__(self, **remote_options: Any) -> None:
        import ray

        self._ray = ray
        self._options = remote_options
        self._tasks: dict[Callable[..., Any], Any] = {}

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        task = self._tasks.get(fn)
        if task is None:
            task = self._tasks[fn] = (
                self._ray.remote(**self._options)(fn) if self._options else self._ray.remote(fn)
            )
        ref = task.remote(*args, **kwargs)
        ray = self._ray

        class RayFuture(cf.Future[Any]):
            def cancel(self) -> bool:
                ray.cancel(ref)
                return super().cancel()

        fut: cf.Future[Any] = RayFuture()
        fut.set_running_or_notify_cancel()

        def copy(done: cf.Future[Any]) -> None:
            if fut.done():
                return
            try:
                fut.set_result(done.result())
            except BaseException as e:  # the task's exception, or its cancellation
                fut.set_exception(e)

        ref.future().add_done_callback(copy)
        return fut


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--address", default=None, help="Ray cluster address (default: start one here)")
    ap.add_argument("--cpus", type=at_least(1), default=2, help="CPUs of the local Ray instance")
    ap.add_argument("--seeds", type=at_least(1), default=16, help="seeds per feedback")
    ap.add_argument("--chunk-size", type=at_least(1), default=8, help="runs per Ray task")
    args = ap.parse_args()

    try:
        import ray
    except ModuleNotFoundError:
        raise SystemExit(
            "sweep_ray.py needs Ray: pip install './python[ray]' from the clone (or pip install ray)"
        ) from None

    if args.address:
        ray.init(address=args.address)
    else:
        ray.init(num_cpus=args.cpus, include_dashboard=False)
    try:
        s = cr.Scenario.paper("steel", "accel_velocity", duration=0.5, force_noise=0.02)
        grid = {"feedback": ["integral", "accel_velocity"], "seed": range(args.seeds)}
        res = cr.sweep(s, grid, executor=RayExecutor(), chunk_size=args.chunk_size)
        local = cr.sweep(s, grid)
        same = all(
            res.columns[k].tobytes() == local.columns[k].tobytes()
            for k in res.columns
            if res.columns[k].dtype != object
        )
        print(
            f"{len(res)} runs on Ray in chunks of {args.chunk_size}; equal to the local sweep: {same}"
        )
        print(res.to_pandas().groupby("feedback")["peak_force"].describe())
        if not same:
            raise SystemExit("the Ray sweep differs from the local sweep")
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
